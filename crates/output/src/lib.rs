//! Writers of what a run produces. A regular file is written under a
//! unique temporary name beside it and renamed into place, so a file under
//! its final name is always complete; what these promise about files, and
//! the tests that hold them to it, is in `docs/files.md`.

pub mod atomic;
pub mod csv;
pub mod frames;
pub mod lock;
pub mod manifest;
pub mod plots;
pub mod png;
pub mod vector;
pub mod video;

pub use atomic::{AtomicFile, check_output_file};

use std::path::PathBuf;

/// A file or folder that could not be written, removed or used.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Writing (creating, filling, renaming into place) failed.
    #[error("cannot write {}", .path.display())]
    Write {
        /// The file or folder concerned.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Removing an earlier run's file failed.
    #[error("cannot remove {}", .path.display())]
    Remove {
        /// The file concerned.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A file whose projected size is more than the free space of its
    /// disk.
    #[error(
        "{} would take about {} ({rows} rows at the {} a row its first rows took) but its disk has {} free: shorten the run or lower --fps",
        .path.display(), human_bytes(*.needed as f64), human_bytes(*.per_row as f64), human_bytes(*.available as f64)
    )]
    WontFit {
        /// The file.
        path: PathBuf,
        /// Rows the run writes.
        rows: u64,
        /// Bytes a row took, on average, so far.
        per_row: u64,
        /// Bytes projected.
        needed: u64,
        /// Free bytes on its file system.
        available: u64,
    },
    /// Another run holds the frames folder (or the sweep table).
    #[error(
        "{} is in use by another quadframe run ({holder}): wait for it to end, or write into another folder",
        .dir.display()
    )]
    Locked {
        /// The frames (or sweep) folder.
        dir: PathBuf,
        /// Who holds it, as its lock file says (pid and scenario).
        holder: String,
    },
    /// A path that must be a folder (or not yet exist) is something else.
    #[error("{} is {found}, not a folder: frames are written into a folder", .path.display())]
    NotAFolder {
        /// The path.
        path: PathBuf,
        /// What it is ("a regular file", "a symbolic link to a file", ...).
        found: &'static str,
    },
    /// Something in a frames folder that is not a regular file is named
    /// like a frame (a sub-folder `frame_000001.png`, a FIFO, a link).
    #[error(
        "{} is {found} named like a frame, where a frame file would be written: remove it or write the frames into another folder",
        .path.display()
    )]
    NamedLikeAFrame {
        /// The entry.
        path: PathBuf,
        /// What it is.
        found: &'static str,
    },
    /// A path where a file is to be written is an existing folder.
    #[error("{} is an existing folder, where a file is to be written: remove it or choose another name", .path.display())]
    IsAFolder {
        /// The path.
        path: PathBuf,
    },
    /// A folder above a file to be written is not a folder.
    #[error("cannot write {}: {} is {found}, not a folder", .path.display(), .parent.display())]
    ParentNotAFolder {
        /// The file to be written.
        path: PathBuf,
        /// The part of its path that is not a folder.
        parent: PathBuf,
        /// What it is.
        found: &'static str,
    },
}

impl OutputError {
    /// Writing `path` failed with `source`.
    pub fn new(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Write {
            path: path.into(),
            source,
        }
    }

    /// Removing `path` failed with `source`.
    pub fn remove(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Remove {
            path: path.into(),
            source,
        }
    }

    /// True where the user asked for something that cannot be done as
    /// asked (a folder in use, a file where a folder must be): exit code 2.
    /// Failures of a write or a remove under way are not (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, OutputError::Write { .. } | OutputError::Remove { .. })
    }

    /// The file or folder concerned.
    pub fn path(&self) -> &std::path::Path {
        match self {
            OutputError::Write { path, .. }
            | OutputError::Remove { path, .. }
            | OutputError::NotAFolder { path, .. }
            | OutputError::NamedLikeAFrame { path, .. }
            | OutputError::IsAFolder { path }
            | OutputError::ParentNotAFolder { path, .. } => path,
            OutputError::Locked { dir, .. } => dir,
            OutputError::WontFit { path, .. } => path,
        }
    }
}

/// What a path's file type is, in words, for messages.
pub(crate) fn describe(file_type: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if file_type.is_dir() {
        "a folder"
    } else if file_type.is_file() {
        "a regular file"
    } else if file_type.is_symlink() {
        "a symbolic link"
    } else if file_type.is_fifo() {
        "a named pipe (FIFO)"
    } else if file_type.is_char_device() {
        "a character device"
    } else if file_type.is_block_device() {
        "a block device"
    } else if file_type.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// `WIDTHxHEIGHT` in whole pixels (`x` or `X`, spaces allowed around the
/// numbers), or `None` when the text is not of that form.
pub fn parse_wxh(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    Some((w.trim().parse().ok()?, h.trim().parse().ok()?))
}

/// Bytes in a unit a person reads at a glance: 12.3 MB, 4.56 GB.
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut value = bytes.max(0.0);
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    match unit {
        0 => format!("{value:.0} B"),
        _ => format!("{value:.1} {}", UNITS[unit]),
    }
}

use quadframe_base::{assets, palette, print, stop};
use quadframe_formats::{replay, scenario};
use quadframe_sim as sim;
