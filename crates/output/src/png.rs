//! The one PNG writer: every PNG quadframe writes (frames, the still,
//! figures) goes through [`write_png`] and the atomic file.

use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::{AtomicFile, OutputError};

/// Bytes a pixel, and their meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channels {
    /// Red, green, blue: 3 bytes a pixel.
    Rgb,
    /// Red, green, blue, alpha: 4 bytes a pixel.
    Rgba,
}

impl Channels {
    /// Bytes a pixel.
    pub fn bytes(self) -> usize {
        match self {
            Channels::Rgb => 3,
            Channels::Rgba => 4,
        }
    }
}

/// How hard to compress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Speed {
    /// For frame sequences: fast deflate with the Up filter, and no sync
    /// before the rename. Measured on spin at 1280x720, Up encodes in 9 ms
    /// a frame against 12-14 ms for Sub, Paeth or adaptive, at about the
    /// same size (300 kB); no filter is slower and ten times larger, since
    /// fast deflate relies on the filter's zero runs.
    Fast,
    /// For single pictures (the still, figures): default deflate with
    /// adaptive filtering, synced before the rename.
    Best,
}

/// Encode `width` x `height` pixels (rows top to bottom, no padding) as
/// PNG into `path` (see [`AtomicFile`] for how each kind of path is
/// written). Returns the bytes written.
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[u8],
    channels: Channels,
    speed: Speed,
) -> Result<u64, OutputError> {
    let expected = width as usize * height as usize * channels.bytes();
    if pixels.len() != expected {
        return Err(OutputError::new(
            path,
            std::io::Error::other(format!(
                "{} bytes of pixels for {width}x{height}, expected {expected}",
                pixels.len()
            )),
        ));
    }
    let mut file = AtomicFile::create(path)?;
    let (compression, filter) = match speed {
        Speed::Fast => {
            file = file.without_sync();
            (CompressionType::Fast, FilterType::Up)
        }
        Speed::Best => (CompressionType::Default, FilterType::Adaptive),
    };
    let colour = match channels {
        Channels::Rgb => image::ExtendedColorType::Rgb8,
        Channels::Rgba => image::ExtendedColorType::Rgba8,
    };
    PngEncoder::new_with_quality(&mut file, compression, filter)
        .write_image(pixels, width, height, colour)
        .map_err(|e| match e {
            image::ImageError::IoError(e) => OutputError::new(path, e),
            e => OutputError::new(path, std::io::Error::other(e)),
        })?;
    let bytes = file.bytes_written();
    file.commit()?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_speeds_and_layouts_read_back_exactly() {
        let dir = tempfile::tempdir().unwrap();
        for (channels, speed) in [(Channels::Rgb, Speed::Best), (Channels::Rgba, Speed::Fast)] {
            let n = 5 * 3 * channels.bytes();
            let pixels: Vec<u8> = (0..n).map(|i| (i * 7 % 256) as u8).collect();
            let path = dir.path().join(format!("{channels:?}.png"));
            let bytes = write_png(&path, 5, 3, &pixels, channels, speed).unwrap();
            assert_eq!(bytes, std::fs::metadata(&path).unwrap().len());
            let img = image::open(&path).unwrap();
            let back = match channels {
                Channels::Rgb => img.to_rgb8().into_raw(),
                Channels::Rgba => img.to_rgba8().into_raw(),
            };
            assert_eq!(back, pixels);
        }
    }

    #[test]
    fn a_wrong_pixel_count_is_an_error_not_a_panic() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.png");
        let e = write_png(&path, 4, 4, &[0; 10], Channels::Rgb, Speed::Best).unwrap_err();
        assert!(format!("{:?}", e).contains("expected 48"), "{e:?}");
        assert!(!path.exists());
    }
}
