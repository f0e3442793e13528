//! An exclusive lock on a folder, so that two runs never write frames into
//! the same one: a lock file `.quadframe.lock` in the folder, held with
//! `flock(LOCK_EX | LOCK_NB)` for the writer's life. The file says who
//! holds it (pid and scenario), for the message the second run gives. It
//! is removed when the lock is let go; a run that was killed leaves it,
//! unlocked, and the next run takes it over.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use super::OutputError;

/// Name of the lock file in a locked folder.
pub const LOCK_NAME: &str = ".quadframe.lock";

/// Tries at taking the lock when the lock file is replaced under us (a
/// holder removing it as we open it).
const TRIES: usize = 8;

/// Longest holder text read back from a lock file, bytes.
const MAX_HOLDER: u64 = 512;

/// A held lock on a folder; let go when dropped.
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    path: PathBuf,
}

impl FolderLock {
    /// Lock `dir` (which must exist) for a run of `scenario`, or say who
    /// holds it ([`OutputError::Locked`]).
    pub fn acquire(dir: &Path, scenario: &str) -> Result<FolderLock, OutputError> {
        Self::acquire_named(
            dir,
            LOCK_NAME,
            &format!("scenario {}", scenario.escape_debug()),
        )
    }

    /// Lock `dir` (which must exist) with the lock file `name` in it, for
    /// the run `what` describes (after its pid, in the file and in the
    /// second run's message): a sweep locks its table's own name, so that
    /// shards share a folder but two runs of one table do not.
    pub fn acquire_named(dir: &Path, name: &str, what: &str) -> Result<FolderLock, OutputError> {
        let path = dir.join(name);
        let err = |e| OutputError::new(&path, e);
        for _ in 0..TRIES {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(err)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let mut holder = String::new();
                    let _ = (&mut file).take(MAX_HOLDER).read_to_string(&mut holder);
                    let holder = holder.trim();
                    return Err(OutputError::Locked {
                        dir: dir.to_path_buf(),
                        holder: if holder.is_empty() {
                            "which has not yet said who it is".to_string()
                        } else {
                            holder.to_string()
                        },
                    });
                }
                Err(TryLockError::Error(e)) => return Err(err(e)),
            }
            // The holder before us may have removed the file between our
            // open and our lock: then we hold a lock on a file no one else
            // can see, so start again on the one at the path now.
            let same = match std::fs::metadata(&path) {
                Ok(on_disk) => {
                    let ours = file.metadata().map_err(err)?;
                    on_disk.dev() == ours.dev() && on_disk.ino() == ours.ino()
                }
                Err(_) => false,
            };
            if !same {
                continue;
            }
            file.set_len(0).map_err(err)?;
            file.rewind().map_err(err)?;
            writeln!(file, "pid {}, {what}", std::process::id()).map_err(err)?;
            return Ok(FolderLock { file, path });
        }
        Err(err(std::io::Error::other(
            "the lock file kept changing under this run",
        )))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Remove while still holding the lock (see `acquire` for why that
        // is safe), then let go by closing.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}
