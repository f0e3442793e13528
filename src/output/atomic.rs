//! Files that appear under their final name only when complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::OutputError;

/// A file written under a temporary name beside its destination and
/// renamed into place by [`AtomicFile::commit`]. Dropped uncommitted, it
/// removes the temporary file, so an interrupted or failed write leaves
/// nothing under the final name.
#[derive(Debug)]
pub struct AtomicFile {
    writer: Option<BufWriter<File>>,
    temporary: PathBuf,
    destination: PathBuf,
    bytes: u64,
    committed: bool,
}

impl AtomicFile {
    /// Start writing `destination`, creating its folder if missing.
    pub fn create(destination: &Path) -> Result<Self, OutputError> {
        if let Some(parent) = destination.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| OutputError::new(parent, e))?;
        }
        let name = destination
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temporary = destination.with_file_name(format!(".{name}.partial"));
        let file = File::create(&temporary).map_err(|e| OutputError::new(destination, e))?;
        Ok(AtomicFile {
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
            temporary,
            destination: destination.to_path_buf(),
            bytes: 0,
            committed: false,
        })
    }

    /// The path the file will have once committed.
    pub fn destination(&self) -> &Path {
        &self.destination
    }

    /// Bytes written so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Flush and rename into place. On failure the temporary file is
    /// removed (when `self` drops) and nothing appears under the final name.
    /// (No fsync: the rename already keeps a killed run from leaving a
    /// truncated file, and a sync per frame would cost more than the frame.)
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let writer = self.writer.take().expect("writer present until commit");
        let file = writer
            .into_inner()
            .map_err(|e| OutputError::new(&self.destination, e.into_error()))?;
        drop(file);
        std::fs::rename(&self.temporary, &self.destination)
            .map_err(|e| OutputError::new(&self.destination, e))?;
        self.committed = true;
        Ok(self.destination.clone())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self
            .writer
            .as_mut()
            .expect("writer present until commit")
            .write(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer
            .as_mut()
            .expect("writer present until commit")
            .flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.committed {
            drop(self.writer.take());
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_file_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        {
            let mut f = AtomicFile::create(&path).unwrap();
            f.write_all(b"half").unwrap();
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"whole").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "whole");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
