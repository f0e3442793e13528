//! Files that appear under their final name only when complete, and the
//! one rule for temporary names.
//!
//! What an output path names decides how it is written ([`Target`]):
//! - `-` is standard output;
//! - a regular file, or nothing yet, is written under a unique temporary
//!   name in the same folder ([`temporary_beside`]) and renamed over the
//!   path when complete, so that a reader never sees half a file and two
//!   writers never share a temporary file;
//! - a symbolic link is followed, and its target written that way (the
//!   temporary file in the target's folder, so the link stays a link);
//! - anything else that exists (a FIFO, a character device) is opened and
//!   written in place, as `cp` and `tee` do: it is never replaced.

use std::fs::{File, Permissions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use super::{OutputError, describe};

/// The output path that means standard output.
pub const STDOUT: &str = "-";

/// Suffix of every temporary file: `.NAME.RANDOM.partial`.
pub const TEMPORARY_SUFFIX: &str = ".partial";

/// Symbolic links followed at most, as the kernel's own limit (40).
const MAX_LINKS: usize = 40;

/// Where the bytes of an output path go.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Standard output (the path `-`).
    Stdout,
    /// An existing file that is not a regular file (a FIFO, a device):
    /// opened and written in place, never replaced.
    InPlace(PathBuf),
    /// A regular file or nothing yet (symbolic links followed): written
    /// under a temporary name in its folder and renamed over this path.
    Replace(PathBuf),
}

impl Target {
    /// What `path` names, following symbolic links. An existing folder, or
    /// a path under something that is not a folder, is refused.
    pub fn of(path: &Path) -> Result<Target, OutputError> {
        if path.as_os_str() == STDOUT {
            return Ok(Target::Stdout);
        }
        let mut current = path.to_path_buf();
        for _ in 0..=MAX_LINKS {
            let meta = match std::fs::symlink_metadata(&current) {
                Ok(meta) => meta,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                    // A link whose text names no path the kernel still
                    // opens (`/dev/stdout` -> `/proc/self/fd/1` ->
                    // `pipe:[...]`): where what the whole path opens is a
                    // special file, write it in place through the path.
                    if current != path
                        && std::fs::metadata(path).is_ok_and(|m| {
                            let kind = m.file_type();
                            !kind.is_file() && !kind.is_dir()
                        })
                    {
                        return Ok(Target::InPlace(path.to_path_buf()));
                    }
                    return Ok(Target::Replace(current));
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotADirectory => {
                    check_parents(path, &current)?;
                    return Err(OutputError::new(path, e));
                }
                Err(e) => return Err(OutputError::new(path, e)),
            };
            let kind = meta.file_type();
            if kind.is_symlink() {
                let link = std::fs::read_link(&current).map_err(|e| OutputError::new(path, e))?;
                current = match current.parent() {
                    Some(parent) if link.is_relative() => parent.join(link),
                    _ => link,
                };
            } else if kind.is_dir() {
                return Err(OutputError::IsAFolder {
                    path: path.to_path_buf(),
                });
            } else if kind.is_file() {
                return Ok(Target::Replace(current));
            } else {
                return Ok(Target::InPlace(current));
            }
        }
        Err(OutputError::new(
            path,
            std::io::Error::other(format!("more than {MAX_LINKS} symbolic links in a row")),
        ))
    }
}

/// Refuse, before any work, an output file that cannot be written as
/// asked: an existing folder, or a path under a regular file. `-`
/// (standard output), a new file, a regular file, a FIFO and a symbolic
/// link to any of these pass.
pub fn check_output_file(path: &Path) -> Result<(), OutputError> {
    match Target::of(path)? {
        Target::Replace(file) => check_parents(path, &file),
        Target::Stdout | Target::InPlace(_) => Ok(()),
    }
}

/// The nearest existing folder above `file` must be a folder (`path` is
/// what the user named, for the message).
pub(crate) fn check_parents(path: &Path, file: &Path) -> Result<(), OutputError> {
    for parent in file.ancestors().skip(1) {
        if parent.as_os_str().is_empty() {
            return Ok(());
        }
        match std::fs::metadata(parent) {
            Ok(meta) if meta.is_dir() => return Ok(()),
            Ok(meta) => {
                return Err(OutputError::ParentNotAFolder {
                    path: path.to_path_buf(),
                    parent: parent.to_path_buf(),
                    found: describe(meta.file_type()),
                });
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory
                ) => {}
            Err(e) => return Err(OutputError::new(path, e)),
        }
    }
    Ok(())
}

/// A new temporary file beside `destination` (in the same folder, so that
/// the rename is atomic), named `.NAME.RANDOM.partial`, unique to this
/// call. It is removed when dropped unless persisted. Its mode is that of
/// the file it will replace, or `0666` less the umask for a new file, as
/// `File::create` gives.
pub fn temporary_beside(destination: &Path) -> std::io::Result<NamedTempFile> {
    use std::os::unix::fs::PermissionsExt;
    let folder = match destination.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = destination
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let existing = std::fs::metadata(destination)
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.permissions());
    let file = tempfile::Builder::new()
        .prefix(&prefix)
        .suffix(TEMPORARY_SUFFIX)
        .permissions(Permissions::from_mode(0o666))
        .tempfile_in(folder)?;
    if let Some(permissions) = existing {
        file.as_file().set_permissions(permissions)?;
    }
    Ok(file)
}

/// The final name a temporary name of [`temporary_beside`] stands for
/// (`.frame_000001.png.Ab3xY9.partial` -> `frame_000001.png`), or `None`
/// when `name` is not one.
pub fn final_name_of_temporary(name: &str) -> Option<&str> {
    let inner = name.strip_prefix('.')?.strip_suffix(TEMPORARY_SUFFIX)?;
    let (name, random) = inner.rsplit_once('.')?;
    (!name.is_empty() && !random.is_empty() && random.bytes().all(|b| b.is_ascii_alphanumeric()))
        .then_some(name)
}

enum Sink {
    Temporary {
        writer: BufWriter<NamedTempFile>,
        /// The regular file it replaces (symbolic links resolved).
        target: PathBuf,
    },
    InPlace(BufWriter<File>),
    Stdout(BufWriter<std::io::Stdout>),
}

/// An output file being written; see the module's opening comment for what
/// each kind of path gets. A regular file appears under its final name on
/// [`AtomicFile::commit`]; dropped uncommitted, the temporary file is
/// removed and nothing appears.
pub struct AtomicFile {
    sink: Sink,
    destination: PathBuf,
    bytes: u64,
    sync: bool,
}

impl std::fmt::Debug for AtomicFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AtomicFile")
            .field("destination", &self.destination)
            .field("bytes", &self.bytes)
            .finish_non_exhaustive()
    }
}

impl AtomicFile {
    /// Start writing `destination`, creating its folder if missing. The
    /// file is synced to disk before it is renamed into place.
    pub fn create(destination: &Path) -> Result<Self, OutputError> {
        let err = |e| OutputError::new(destination, e);
        let sink = match Target::of(destination)? {
            Target::Stdout => Sink::Stdout(BufWriter::new(std::io::stdout())),
            Target::InPlace(path) => {
                // A FIFO with no reader blocks here: opened so that a stop
                // signal can abandon the wait.
                let file = crate::stop::open(&path, std::fs::OpenOptions::new().write(true))
                    .map_err(err)?;
                Sink::InPlace(BufWriter::new(file))
            }
            Target::Replace(target) => {
                if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
                    check_parents(destination, &target)?;
                    std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
                }
                let file = temporary_beside(&target).map_err(err)?;
                Sink::Temporary {
                    writer: BufWriter::with_capacity(1 << 16, file),
                    target,
                }
            }
        };
        Ok(AtomicFile {
            sink,
            destination: destination.to_path_buf(),
            bytes: 0,
            sync: true,
        })
    }

    /// Skip the sync before the rename: for the many small files of a
    /// frame sequence, where a sync per frame would cost more than the
    /// frame. The rename still comes only after every byte is written.
    pub fn without_sync(mut self) -> Self {
        self.sync = false;
        self
    }

    /// The path the file will have once committed, as given.
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// Bytes written so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Flush (and sync, unless [`AtomicFile::without_sync`]) and rename
    /// into place. On failure the temporary file is removed and nothing
    /// appears under the final name. Returns the path as given.
    pub fn commit(self) -> Result<PathBuf, OutputError> {
        let destination = self.destination;
        let err = |e| OutputError::new(&destination, e);
        match self.sink {
            Sink::Temporary { writer, target } => {
                let file = writer.into_inner().map_err(|e| err(e.into_error()))?;
                if self.sync {
                    file.as_file().sync_all().map_err(err)?;
                }
                file.persist(&target).map_err(|e| err(e.error))?;
            }
            Sink::InPlace(mut writer) => writer.flush().map_err(err)?,
            Sink::Stdout(mut writer) => writer.flush().map_err(err)?,
        }
        Ok(destination)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = match &mut self.sink {
            Sink::Temporary { writer, .. } => writer.write(buf)?,
            Sink::InPlace(writer) => writer.write(buf)?,
            Sink::Stdout(writer) => writer.write(buf)?,
        };
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Temporary { writer, .. } => writer.flush(),
            Sink::InPlace(writer) => writer.flush(),
            Sink::Stdout(writer) => writer.flush(),
        }
    }
}

#[cfg(test)]
#[path = "atomic_tests.rs"]
mod tests;
