//! Video output: MP4 and WebM through an `ffmpeg` child process fed raw
//! RGBA frames on its stdin, and GIF in pure Rust (nothing to install).
//!
//! Either way the file is written under a temporary name beside its
//! destination and renamed into place by [`VideoWriter::finish`]: a run that
//! fails leaves nothing under the final name, and a run that is stopped can
//! still finish the frames it has into a valid file.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use super::{AtomicFile, OutputError};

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
    /// The size cannot be encoded.
    #[error("{reason}")]
    Size {
        /// Why.
        reason: String,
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
        /// Its exit status.
        status: String,
        /// What it printed.
        stderr: String,
    },
    /// The GIF encoder failed.
    #[error("cannot encode GIF {}: {message}", .path.display())]
    Gif {
        /// The video.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl VideoError {
    /// True where the user asked for something impossible (exit code 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            VideoError::Extension(_) | VideoError::FfmpegMissing(_) | VideoError::Size { .. }
        )
    }
}

/// The `ffmpeg` executable on PATH, if any.
pub fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("ffmpeg"))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path)
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

/// Check, before any work starts, that `path` can be written as a video of
/// `width` x `height`: a known extension, ffmpeg present where needed, a
/// size the codec takes.
pub fn check(path: &Path, width: u32, height: u32) -> Result<VideoKind, VideoError> {
    let kind = VideoKind::of_path(path)?;
    if kind.needs_ffmpeg() {
        if find_ffmpeg().is_none() {
            return Err(VideoError::FfmpegMissing(path.to_path_buf()));
        }
        if !width.is_multiple_of(2) || !height.is_multiple_of(2) {
            return Err(VideoError::Size {
                reason: format!(
                    "{} needs an even width and height for yuv420p, got {width}x{height}",
                    path.display()
                ),
            });
        }
    } else if width > u32::from(u16::MAX) || height > u32::from(u16::MAX) {
        return Err(VideoError::Size {
            reason: format!("a GIF is at most 65535 pixels a side, got {width}x{height}"),
        });
    }
    Ok(kind)
}

/// Largest GIF frame rate written: browsers slow GIFs with frame delays
/// under 2 centiseconds down to 10, so faster runs keep one frame in
/// `ceil(fps / 50)` for the GIF (60 fps: every second frame, at 30 fps).
pub const GIF_MAX_FPS: f64 = 50.0;

/// A video being written, one RGBA frame at a time, in order.
pub struct VideoWriter {
    path: PathBuf,
    width: u32,
    height: u32,
    frames: u64,
    inner: Inner,
}

enum Inner {
    Ffmpeg {
        child: Child,
        stdin: Option<ChildStdin>,
        stderr: Option<JoinHandle<String>>,
        temporary: PathBuf,
    },
    /// Taken by [`VideoWriter::finish`].
    Gif(Option<Box<GifState>>),
}

struct GifState {
    encoder: gif::Encoder<AtomicFile>,
    /// Centiseconds of the last frame written, and of the run's first.
    last_centis: Option<i64>,
    start_t: Option<f64>,
    /// Keep one frame in `stride`, so that the GIF stays at or under
    /// [`GIF_MAX_FPS`]; `offered` counts the frames handed in.
    stride: u64,
    offered: u64,
    /// Frame kept back until the next one tells its delay.
    pending: Option<gif::Frame<'static>>,
    /// Delay of the last frame, centiseconds: one frame interval.
    final_delay: u16,
    index_buffer: Vec<u8>,
}

impl VideoWriter {
    /// Start a video of `width` x `height` at `fps` frames per second.
    pub fn create(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, VideoError> {
        let kind = check(path, width, height)?;
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
        }
        let inner = match kind {
            VideoKind::Gif => {
                Inner::Gif(Some(Box::new(GifState::create(path, width, height, fps)?)))
            }
            VideoKind::Mp4 | VideoKind::Webm => spawn_ffmpeg(path, kind, width, height, fps)?,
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
            Inner::Ffmpeg { stdin, .. } => {
                let pipe = stdin.as_mut().expect("stdin open until finish");
                if pipe.write_all(rgba).is_err() {
                    // ffmpeg went away: its own words say why.
                    return Err(self.ffmpeg_failure());
                }
            }
            Inner::Gif(state) => state.as_mut().expect("GIF open until finish").write(
                &self.path,
                self.width,
                self.height,
                t,
                rgba,
            )?,
        }
        self.frames += 1;
        Ok(())
    }

    fn ffmpeg_failure(&mut self) -> VideoError {
        let Inner::Ffmpeg {
            child,
            stdin,
            stderr,
            ..
        } = &mut self.inner
        else {
            unreachable!("only ffmpeg videos fail this way")
        };
        drop(stdin.take());
        let status = child
            .wait()
            .map(|s| s.to_string())
            .unwrap_or_else(|e| e.to_string());
        let stderr = stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        VideoError::Ffmpeg {
            path: self.path.clone(),
            status,
            stderr: stderr.trim().to_string(),
        }
    }

    /// Finish the file (ffmpeg is told the input has ended and writes its
    /// index) and move it into place. Also right after an interruption: the
    /// frames so far make a complete, playable video.
    pub fn finish(mut self) -> Result<PathBuf, VideoError> {
        match &mut self.inner {
            Inner::Ffmpeg {
                child,
                stdin,
                temporary,
                ..
            } => {
                drop(stdin.take());
                let status = child.wait().map_err(|e| OutputError::new(&self.path, e))?;
                if !status.success() {
                    return Err(self.ffmpeg_failure());
                }
                std::fs::rename(&*temporary, &self.path)
                    .map_err(|e| OutputError::new(&self.path, e))?;
                *temporary = PathBuf::new();
                Ok(self.path.clone())
            }
            Inner::Gif(state) => state
                .take()
                .expect("GIF open until finish")
                .finish(&self.path),
        }
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        // Dropped unfinished: stop ffmpeg and remove its partial output (a
        // GIF's AtomicFile removes itself).
        if let Inner::Ffmpeg {
            child,
            stdin,
            temporary,
            ..
        } = &mut self.inner
            && !temporary.as_os_str().is_empty()
        {
            drop(stdin.take());
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&*temporary);
        }
    }
}

fn spawn_ffmpeg(
    path: &Path,
    kind: VideoKind,
    width: u32,
    height: u32,
    fps: f64,
) -> Result<Inner, VideoError> {
    use std::os::unix::process::CommandExt;

    let ffmpeg = find_ffmpeg().ok_or_else(|| VideoError::FfmpegMissing(path.to_path_buf()))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = path.with_file_name(format!(".{name}.partial"));
    let (format, codec): (&str, &[&str]) = match kind {
        VideoKind::Mp4 => (
            "mp4",
            &[
                "-c:v",
                "libx264",
                "-preset",
                "veryfast",
                "-crf",
                "20",
                "-pix_fmt",
                "yuv420p",
                "-movflags",
                "+faststart",
            ],
        ),
        _ => (
            "webm",
            &[
                "-c:v",
                "libvpx-vp9",
                "-b:v",
                "0",
                "-crf",
                "32",
                "-deadline",
                "realtime",
                "-cpu-used",
                "8",
                "-row-mt",
                "1",
                "-pix_fmt",
                "yuv420p",
            ],
        ),
    };
    let size = format!("{width}x{height}");
    let rate = format!("{fps}");
    let mut child = Command::new(ffmpeg)
        .args(["-hide_banner", "-loglevel", "error", "-nostats", "-y"])
        .args([
            "-f", "rawvideo", "-pix_fmt", "rgba", "-s", &size, "-r", &rate, "-i", "-",
        ])
        .args(codec)
        .args(["-r", &rate, "-f", format])
        .arg(&temporary)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        // Its own process group: a Ctrl-C at the terminal reaches quadframe
        // only, which then closes ffmpeg's input so that it finishes the file.
        .process_group(0)
        .spawn()
        .map_err(|source| VideoError::Spawn {
            path: path.to_path_buf(),
            source,
        })?;
    let stdin = child.stdin.take();
    let stderr = child.stderr.take().map(|mut pipe| {
        std::thread::spawn(move || {
            let mut text = String::new();
            let _ = pipe.read_to_string(&mut text);
            text
        })
    });
    Ok(Inner::Ffmpeg {
        child,
        stdin,
        stderr,
        temporary,
    })
}

impl GifState {
    fn create(path: &Path, width: u32, height: u32, fps: f64) -> Result<Self, VideoError> {
        let file = AtomicFile::create(path)?;
        let gif_error = |e: gif::EncodingError| VideoError::Gif {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut encoder =
            gif::Encoder::new(file, width as u16, height as u16, &[]).map_err(gif_error)?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(gif_error)?;
        Ok(GifState {
            encoder,
            last_centis: None,
            start_t: None,
            stride: (fps / GIF_MAX_FPS).ceil().max(1.0) as u64,
            offered: 0,
            pending: None,
            final_delay: (100.0 * (fps / GIF_MAX_FPS).ceil().max(1.0) / fps).round() as u16,
            index_buffer: Vec::new(),
        })
    }

    fn write(
        &mut self,
        path: &Path,
        width: u32,
        height: u32,
        t: f64,
        rgba: &[u8],
    ) -> Result<(), VideoError> {
        let keep = self.offered.is_multiple_of(self.stride);
        self.offered += 1;
        if !keep {
            return Ok(());
        }
        // Delays in whole centiseconds from the frame times, so that
        // rounding does not add up over the run (30 fps: 3, 3, 4, ...).
        let start = *self.start_t.get_or_insert(t);
        let centis = ((t - start) * 100.0).round() as i64;
        if let Some(last) = self.last_centis {
            self.flush_pending(path, (centis - last) as u16)?;
        }
        self.last_centis = Some(centis);
        self.pending = Some(quantize(width, height, rgba, &mut self.index_buffer));
        Ok(())
    }

    fn flush_pending(&mut self, path: &Path, delay: u16) -> Result<(), VideoError> {
        if let Some(mut frame) = self.pending.take() {
            frame.delay = delay.max(2);
            self.encoder
                .write_frame(&frame)
                .map_err(|e| VideoError::Gif {
                    path: path.to_path_buf(),
                    message: e.to_string(),
                })?;
        }
        Ok(())
    }

    fn finish(mut self, path: &Path) -> Result<PathBuf, VideoError> {
        self.flush_pending(path, self.final_delay)?;
        let file = self.encoder.into_inner().map_err(|e| VideoError::Gif {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(file.commit()?)
    }
}

/// One GIF frame with its own 256-colour palette: NeuQuant learns the
/// palette from a sample of the pixels, and a 15-bit colour lookup table
/// maps every pixel to it (one table read a pixel instead of a search).
fn quantize(width: u32, height: u32, rgba: &[u8], indices: &mut Vec<u8>) -> gif::Frame<'static> {
    // Sampling factor 10: one pixel in ten trains the network.
    let quantizer = color_quant::NeuQuant::new(10, 256, rgba);
    let mut table = vec![0u8; 1 << 15];
    for (key, slot) in table.iter_mut().enumerate() {
        let channel = |shift: usize| (((key >> shift) & 31) << 3 | 4) as u8;
        *slot = quantizer.index_of(&[channel(10), channel(5), channel(0), 255]) as u8;
    }
    indices.clear();
    indices.extend(rgba.chunks_exact(4).map(|p| {
        let key =
            (usize::from(p[0]) >> 3) << 10 | (usize::from(p[1]) >> 3) << 5 | usize::from(p[2]) >> 3;
        table[key]
    }));
    gif::Frame {
        width: width as u16,
        height: height as u16,
        buffer: std::borrow::Cow::Owned(indices.clone()),
        palette: Some(quantizer.color_map_rgb()),
        ..gif::Frame::default()
    }
}
