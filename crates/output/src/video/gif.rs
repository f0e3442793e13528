//! Animated GIF in pure Rust: one median-cut palette a frame, delays in
//! whole centiseconds from the frame times, at most [`GIF_MAX_FPS`].

use std::path::{Path, PathBuf};

use super::VideoError;
use super::quantise::Quantizer;
use crate::AtomicFile;

/// Largest GIF frame rate written: browsers slow GIFs with frame delays
/// under 2 centiseconds down to 10, so faster runs keep one frame in
/// `ceil(fps / 50)` for the GIF (60 fps: every second frame, at 30 fps).
pub const GIF_MAX_FPS: f64 = 50.0;

/// A GIF being written (through an [`AtomicFile`]: dropped unfinished, it
/// leaves nothing).
pub(super) struct GifWriter {
    path: PathBuf,
    width: u16,
    height: u16,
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

impl GifWriter {
    /// Start `path`, `width` x `height` (each at most 65535, checked by
    /// [`super::check`]) at `fps`.
    pub(super) fn create(
        path: &Path,
        width: u32,
        height: u32,
        fps: f64,
    ) -> Result<Self, VideoError> {
        let gif_error = |source| VideoError::Gif {
            path: path.to_path_buf(),
            source,
        };
        let (w, h) = (width as u16, height as u16);
        let file = AtomicFile::create(path)?;
        let mut encoder = gif::Encoder::new(file, w, h, &[]).map_err(gif_error)?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(gif_error)?;
        let stride = (fps / GIF_MAX_FPS).ceil().max(1.0);
        Ok(GifWriter {
            path: path.to_path_buf(),
            width: w,
            height: h,
            encoder,
            last_centis: None,
            start_t: None,
            stride: stride as u64,
            offered: 0,
            pending: None,
            final_delay: (100.0 * stride / fps).round() as u16,
            index_buffer: Vec::new(),
            quantizer: Quantizer::new(),
        })
    }

    fn error(&self, source: gif::EncodingError) -> VideoError {
        VideoError::Gif {
            path: self.path.clone(),
            source,
        }
    }

    /// Take the frame shown at `t`, s (kept, or dropped to stay under the
    /// rate).
    pub(super) fn write_frame(&mut self, t: f64, rgba: &[u8]) -> Result<(), VideoError> {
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
            self.flush_pending((centis - last) as u16)?;
        }
        self.last_centis = Some(centis);
        let palette = self.quantizer.quantize(rgba, &mut self.index_buffer);
        self.pending = Some(gif::Frame {
            width: self.width,
            height: self.height,
            buffer: std::borrow::Cow::Owned(self.index_buffer.clone()),
            palette: Some(palette),
            ..gif::Frame::default()
        });
        Ok(())
    }

    fn flush_pending(&mut self, delay: u16) -> Result<(), VideoError> {
        if let Some(mut frame) = self.pending.take() {
            frame.delay = delay.max(2);
            if let Err(e) = self.encoder.write_frame(&frame) {
                return Err(self.error(e));
            }
        }
        Ok(())
    }

    /// Write the last frame and the trailer, and move the file into place.
    pub(super) fn finish(mut self) -> Result<(), VideoError> {
        self.flush_pending(self.final_delay)?;
        let path = self.path;
        let file = self
            .encoder
            .into_inner()
            .map_err(|source| VideoError::Gif {
                path: path.clone(),
                source,
            })?;
        file.commit()?;
        Ok(())
    }
}
