//! Writers of what a run produces. Each writes under a temporary name and
//! renames into place, so a file under its final name is always complete.

pub mod atomic;
pub mod csv;
pub mod frames;
pub mod plots;
pub mod video;

pub use atomic::AtomicFile;

use std::path::PathBuf;

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}", .path.display())]
pub struct OutputError {
    /// The file or folder concerned.
    pub path: PathBuf,
    /// Why.
    #[source]
    pub source: std::io::Error,
}

impl OutputError {
    /// Wrap an I/O error with the path it concerns.
    pub fn new(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError {
            path: path.into(),
            source,
        }
    }
}

/// `WIDTHxHEIGHT` in whole pixels (`x` or `X`, spaces allowed around the
/// numbers), or `None` when the text is not of that form.
pub fn parse_wxh(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    Some((w.trim().parse().ok()?, h.trim().parse().ok()?))
}
