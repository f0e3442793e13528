//! Video output: MP4 and WebM through an `ffmpeg` child process fed raw
//! RGBA frames on its stdin ([`ffmpeg`]), and GIF in pure Rust, nothing to
//! install ([`gif`], with its colour quantiser in [`quantise`]). [`sink`]
//! runs a writer on its own thread behind a bounded channel.
//!
//! Either way a regular file is written under a unique temporary name
//! beside its destination and renamed into place by [`VideoWriter::finish`]:
//! a run that fails leaves nothing under the final name, and a run that is
//! stopped can still finish the frames it has into a valid file.

mod ffmpeg;
mod gif;
mod quantise;
pub mod sink;

use std::path::{Path, PathBuf};

pub use ffmpeg::find_ffmpeg;
pub use gif::GIF_MAX_FPS;
pub use sink::VideoSink;

use super::OutputError;

/// The container, from the file name's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoKind {
    /// H.264 in yuv420p, through ffmpeg: opens in every player.
    Mp4,
    /// VP9, through ffmpeg.
    Webm,
    /// Animated GIF, written in pure Rust.
    Gif,
}

impl VideoKind {
    /// The kind a path asks for, by its extension.
    pub fn of_path(path: &Path) -> Result<VideoKind, VideoError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "mp4" => Ok(VideoKind::Mp4),
            "webm" => Ok(VideoKind::Webm),
            "gif" => Ok(VideoKind::Gif),
            _ => Err(VideoError::Extension(path.to_path_buf())),
        }
    }

    /// True for the kinds that need ffmpeg.
    pub fn needs_ffmpeg(self) -> bool {
        self != VideoKind::Gif
    }
}

/// What went wrong with a video.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// The extension names no supported container.
    #[error(
        "cannot tell the video format of {}: use a name ending in .mp4, .webm or .gif",
        .0.display()
    )]
    Extension(PathBuf),
    /// ffmpeg is needed and not on PATH.
    #[error(
        "{} needs ffmpeg, which is not on PATH: install it (Debian/Ubuntu: `apt-get install ffmpeg`), or write a GIF instead (`--video out.gif`), which needs nothing installed",
        .0.display()
    )]
    FfmpegMissing(PathBuf),
    /// yuv420p needs an even width and height.
    #[error("{} needs an even width and height for yuv420p, got {width}x{height}", .path.display())]
    OddSize {
        /// The video.
        path: PathBuf,
        /// Width asked for, px.
        width: u32,
        /// Height asked for, px.
        height: u32,
    },
    /// A GIF's sides are 16-bit numbers.
    #[error("a GIF is at most 65535 pixels a side, got {width}x{height} for {}", .path.display())]
    GifTooLarge {
        /// The video.
        path: PathBuf,
        /// Width asked for, px.
        width: u32,
        /// Height asked for, px.
        height: u32,
    },
    /// ffmpeg could not be started.
    #[error("cannot start ffmpeg for {}", .path.display())]
    Spawn {
        /// The video.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// ffmpeg stopped with an error.
    #[error("ffmpeg failed writing {} ({status}): {stderr}", .path.display())]
    Ffmpeg {
        /// The video.
        path: PathBuf,
        /// How it ended.
        status: std::process::ExitStatus,
        /// What it printed.
        stderr: String,
    },
    /// The GIF encoder failed.
    #[error("cannot encode GIF {}", .path.display())]
    Gif {
        /// The video.
        path: PathBuf,
        /// Why.
        #[source]
        source: ::gif::EncodingError,
    },
    /// The writer's thread stopped without saying why (it panicked).
    #[error("the video writer for {} stopped", .0.display())]
    Stopped(PathBuf),
    /// The file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl VideoError {
    /// True where the user asked for something impossible (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        match self {
            VideoError::Extension(_)
            | VideoError::FfmpegMissing(_)
            | VideoError::OddSize { .. }
            | VideoError::GifTooLarge { .. } => true,
            VideoError::Output(e) => e.is_bad_input(),
            _ => false,
        }
    }
}

/// Check, before any work starts, that `path` can be written as a video of
/// `width` x `height`: a known extension, a path that can be written (not
/// a folder, not under a file), ffmpeg present where needed, a size the
/// codec takes.
pub fn check(path: &Path, width: u32, height: u32) -> Result<VideoKind, VideoError> {
    let kind = VideoKind::of_path(path)?;
    super::check_output_file(path)?;
    if kind.needs_ffmpeg() {
        if find_ffmpeg().is_none() {
            return Err(VideoError::FfmpegMissing(path.to_path_buf()));
        }
        if !width.is_multiple_of(2) || !height.is_multiple_of(2) {
            return Err(VideoError::OddSize {
                path: path.to_path_buf(),
                width,
                height,
            });
        }
    } else if width > u32::from(u16::MAX) || height > u32::from(u16::MAX) {
        return Err(VideoError::GifTooLarge {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    Ok(kind)
}

/// A video being written, one RGBA frame at a time, in order.
pub struct VideoWriter {
    path: PathBuf,
    width: u32,
    height: u32,
    frames: u64,
    inner: Inner,
}

enum Inner {
    Ffmpeg(ffmpeg::FfmpegWriter),
    Gif(Box<gif::GifWriter>),
}

impl VideoWriter {
    /// Start a video of `width` x `height` at `fps` frames per second.
    pub fn create(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, VideoError> {
        let kind = check(path, width, height)?;
        let inner = match kind {
            VideoKind::Gif => {
                Inner::Gif(Box::new(gif::GifWriter::create(path, width, height, fps)?))
            }
            VideoKind::Mp4 | VideoKind::Webm => {
                Inner::Ffmpeg(ffmpeg::FfmpegWriter::spawn(path, kind, width, height, fps)?)
            }
        };
        Ok(VideoWriter {
            path: path.to_path_buf(),
            width,
            height,
            frames: 0,
            inner,
        })
    }

    /// The destination.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Frames handed in so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Append a frame shown at simulated time `t`, s: `width * height * 4`
    /// bytes of RGBA, rows top to bottom.
    pub fn write_frame(&mut self, t: f64, rgba: &[u8]) -> Result<(), VideoError> {
        debug_assert_eq!(rgba.len(), (self.width * self.height * 4) as usize);
        match &mut self.inner {
            Inner::Ffmpeg(writer) => writer.write_frame(rgba)?,
            Inner::Gif(writer) => writer.write_frame(t, rgba)?,
        }
        self.frames += 1;
        Ok(())
    }

    /// Finish the file (ffmpeg is told the input has ended and writes its
    /// index) and move it into place. Also right after an interruption: the
    /// frames so far make a complete, playable video. Returns the path.
    pub fn finish(self) -> Result<PathBuf, VideoError> {
        match self.inner {
            Inner::Ffmpeg(writer) => writer.finish()?,
            Inner::Gif(writer) => writer.finish()?,
        }
        Ok(self.path)
    }
}
