//! The values of the flags that clap cannot check alone, each with a
//! typed error that says what was expected.

use std::fmt;
use std::path::PathBuf;

use crate::render::RenderOptions;
use crate::still::{MAX_COUNT, StillFormat};

/// A flag's value that is not of the form expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FlagError {
    /// Not a whole number of frames per second.
    #[error("expected a whole number of frames per second, such as 60, not {0:?}")]
    Fps(String),
    /// Not `WIDTHxHEIGHT`.
    #[error("expected WIDTHxHEIGHT in pixels, such as 1280x720, not {0:?}")]
    Size(String),
    /// The still is not a `.png`, `.svg` or `.pdf` file name.
    #[error(
        "the still is written as PNG, SVG or PDF: give a file name ending in .png, .svg or .pdf, not {0:?}"
    )]
    StillPath(String),
    /// Not a number of poses the still can draw.
    #[error("expected a whole number of poses from 1 to {MAX_COUNT}, not {0:?}")]
    StillCount(String),
    /// A side of no pixels.
    #[error("width and height must be at least 1 pixel, not {0:?}")]
    EmptySize(String),
}

/// An image size, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
}

impl Size {
    /// The frames' default size, the renderer's own.
    pub const FRAMES: Size = Size {
        width: RenderOptions::DEFAULT.width,
        height: RenderOptions::DEFAULT.height,
    };
    /// The still's default size.
    pub const STILL: Size = Size {
        width: crate::still::DEFAULT_SIZE.0,
        height: crate::still::DEFAULT_SIZE.1,
    };
}

impl fmt::Display for Size {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}x{}", self.width, self.height)
    }
}

/// Parse `--fps`: a whole number (the range is checked with the
/// scenario's own `fps`, so that both say the same).
pub fn parse_whole_fps(text: &str) -> Result<i64, FlagError> {
    text.trim()
        .parse()
        .map_err(|_| FlagError::Fps(text.to_string()))
}

/// Parse `--still`'s path: it must end in `.png`, `.svg` or `.pdf`
/// ([`StillFormat`], any case).
pub fn parse_still_path(text: &str) -> Result<PathBuf, FlagError> {
    let path = PathBuf::from(text);
    if StillFormat::of(&path).is_none() || path.file_stem().is_none() {
        return Err(FlagError::StillPath(text.to_string()));
    }
    Ok(path)
}

/// Parse `--still-count`: a whole number from 1 to [`MAX_COUNT`].
pub fn parse_still_count(text: &str) -> Result<usize, FlagError> {
    match text.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_COUNT).contains(&n) => Ok(n),
        _ => Err(FlagError::StillCount(text.to_string())),
    }
}

/// A whole number with no sign or decimal point, the first step of the
/// flags whose range the library checks (`--every`, `--msaa`).
pub fn parse_whole<T: std::str::FromStr>(text: &str) -> Result<T, String> {
    text.trim().parse().map_err(|_| {
        format!(
            "expected a whole number (no sign, no decimal point), not `{}`",
            crate::scenario::capped(text)
        )
    })
}

/// Parse `WIDTHxHEIGHT`, both positive whole numbers of pixels.
pub fn parse_size(text: &str) -> Result<Size, FlagError> {
    let (width, height) =
        crate::output::parse_wxh(text).ok_or_else(|| FlagError::Size(text.to_string()))?;
    if width == 0 || height == 0 {
        return Err(FlagError::EmptySize(text.to_string()));
    }
    Ok(Size { width, height })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_checked_with_what_was_expected() {
        assert_eq!(
            parse_size("320x180"),
            Ok(Size {
                width: 320,
                height: 180
            })
        );
        assert_eq!(
            parse_size("0x180"),
            Err(FlagError::EmptySize("0x180".into()))
        );
        assert!(
            parse_size("big")
                .unwrap_err()
                .to_string()
                .contains("WIDTHxHEIGHT")
        );
        assert_eq!(parse_whole_fps("-3"), Ok(-3)); // the range is the scenario's check
        assert!(
            parse_whole_fps("2.5")
                .unwrap_err()
                .to_string()
                .contains("whole number")
        );
        assert_eq!(
            Size {
                width: 2,
                height: 3
            }
            .to_string(),
            "2x3"
        );
    }
}
