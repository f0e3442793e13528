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
    quantizer: Quantizer,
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
            quantizer: Quantizer::new(),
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
        let palette = self.quantizer.quantize(rgba, &mut self.index_buffer);
        self.pending = Some(gif::Frame {
            width: width as u16,
            height: height as u16,
            buffer: std::borrow::Cow::Owned(self.index_buffer.clone()),
            palette: Some(palette),
            ..gif::Frame::default()
        });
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

/// Colours in a 5-bit-a-channel histogram.
const BINS: usize = 1 << 15;

/// Bin of an RGBA pixel: 5 bits of red, green and blue.
#[inline]
fn bin(p: &[u8]) -> usize {
    (usize::from(p[0]) >> 3) << 10 | (usize::from(p[1]) >> 3) << 5 | usize::from(p[2]) >> 3
}

/// Median-cut colour quantiser with buffers kept from frame to frame.
///
/// A 15-bit histogram of the frame is cut into at most 256 boxes, each time
/// splitting the box whose longest side, weighted by the square root of its
/// pixel count, is largest, at its pixel median. Each box's colour is the
/// mean of its pixels, and every pixel takes the colour of its box: one
/// histogram pass, one mapping pass. The scenes are mostly flat background
/// with a few saturated marks, which this keeps apart: about 1 ms a frame
/// of 1280x720 against 60 ms for NeuQuant at sampling factor 10.
pub(crate) struct Quantizer {
    count: Vec<u32>,
    sum: Vec<[u64; 3]>,
    table: Vec<u8>,
    bins: Vec<u16>,
}

impl Quantizer {
    pub(crate) fn new() -> Self {
        Quantizer {
            count: vec![0; BINS],
            sum: vec![[0; 3]; BINS],
            table: vec![0; BINS],
            bins: Vec::new(),
        }
    }

    /// Palette (RGB triplets, at most 256) and one palette index a pixel.
    pub(crate) fn quantize(&mut self, rgba: &[u8], indices: &mut Vec<u8>) -> Vec<u8> {
        self.count.fill(0);
        self.sum.fill([0; 3]);
        for p in rgba.chunks_exact(4) {
            let b = bin(p);
            self.count[b] += 1;
            let s = &mut self.sum[b];
            s[0] += u64::from(p[0]);
            s[1] += u64::from(p[1]);
            s[2] += u64::from(p[2]);
        }
        self.bins.clear();
        self.bins
            .extend((0..BINS as u16).filter(|&b| self.count[usize::from(b)] > 0));

        let channel = |b: u16, axis: usize| (b >> (10 - 5 * axis)) & 31;
        // Boxes as ranges of `bins`, with their split priority.
        let mut boxes: Vec<(usize, usize)> = vec![(0, self.bins.len())];
        while boxes.len() < 256 {
            let mut best: Option<(usize, usize, f64)> = None; // box, axis, priority
            for (n, &(start, end)) in boxes.iter().enumerate() {
                if end - start < 2 {
                    continue;
                }
                let members = &self.bins[start..end];
                let (axis, extent) = (0..3)
                    .map(|axis| {
                        let (lo, hi) = members.iter().fold((31, 0), |(lo, hi), &b| {
                            let c = channel(b, axis);
                            (lo.min(c), hi.max(c))
                        });
                        (axis, hi - lo)
                    })
                    .max_by_key(|&(_, extent)| extent)
                    .unwrap_or((0, 0));
                let pixels: u64 = members
                    .iter()
                    .map(|&b| u64::from(self.count[usize::from(b)]))
                    .sum();
                let priority = f64::from(extent) * (pixels as f64).sqrt();
                if best.is_none_or(|(_, _, p)| priority > p) {
                    best = Some((n, axis, priority));
                }
            }
            let Some((n, axis, _)) = best else { break };
            let (start, end) = boxes[n];
            let count = &self.count;
            let members = &mut self.bins[start..end];
            members.sort_unstable_by_key(|&b| channel(b, axis));
            let total: u64 = members
                .iter()
                .map(|&b| u64::from(count[usize::from(b)]))
                .sum();
            let mut seen = 0;
            let mut split = members.len() / 2;
            for (i, &b) in members.iter().enumerate() {
                seen += u64::from(count[usize::from(b)]);
                if 2 * seen >= total {
                    split = i + 1;
                    break;
                }
            }
            let split = start + split.clamp(1, members.len() - 1);
            boxes[n] = (start, split);
            boxes.push((split, end));
        }

        let mut palette = Vec::with_capacity(3 * boxes.len());
        for (index, &(start, end)) in boxes.iter().enumerate() {
            let (mut n, mut s) = (0u64, [0u64; 3]);
            for &b in &self.bins[start..end] {
                let b = usize::from(b);
                n += u64::from(self.count[b]);
                for (total, part) in s.iter_mut().zip(self.sum[b]) {
                    *total += part;
                }
                self.table[b] = index as u8;
            }
            let n = n.max(1);
            palette.extend(s.map(|v| ((v + n / 2) / n) as u8));
        }
        if palette.is_empty() {
            palette.extend([0, 0, 0]);
        }
        indices.clear();
        indices.extend(rgba.chunks_exact(4).map(|p| self.table[bin(p)]));
        palette
    }
}

#[cfg(test)]
mod tests {
    use super::Quantizer;

    #[test]
    fn few_colours_come_back_exactly() {
        // 200 distinct colours (fewer than 256): each keeps its own entry.
        let colours: Vec<[u8; 4]> = (0..200u32)
            .map(|i| {
                [
                    (i * 37 % 256) as u8,
                    (i * 91 % 256) as u8,
                    (i * 13 % 256) as u8,
                    255,
                ]
            })
            .collect();
        let rgba: Vec<u8> = colours
            .iter()
            .cycle()
            .take(200 * 50)
            .flatten()
            .copied()
            .collect();
        let mut indices = Vec::new();
        let palette = Quantizer::new().quantize(&rgba, &mut indices);
        for (p, &i) in rgba.chunks_exact(4).zip(&indices) {
            let entry = &palette[3 * usize::from(i)..3 * usize::from(i) + 3];
            assert_eq!(entry, &p[..3]);
        }
    }

    #[test]
    fn a_rare_saturated_mark_keeps_its_colour_on_a_gradient() {
        // A grey gradient with 1,000 levels of anti-aliasing-like shades and
        // a few pure red pixels: red must not be merged into the greys.
        let mut rgba = Vec::new();
        for i in 0..100_000u32 {
            let v = (i % 1000 * 255 / 999) as u8;
            rgba.extend([v, v, v.saturating_sub(3), 255]);
        }
        rgba.extend([255, 0, 0, 255].repeat(20));
        let mut indices = Vec::new();
        let palette = Quantizer::new().quantize(&rgba, &mut indices);
        assert!(palette.len() <= 3 * 256);
        let red = &palette[3 * usize::from(*indices.last().unwrap())..][..3];
        assert_eq!(red, [255, 0, 0]);
    }
}
