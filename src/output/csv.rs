//! The trajectory as CSV: one row per output sample.

use std::path::Path;

use super::{AtomicFile, OutputError};
use crate::sim::Sample;

/// Column names, in order: time, inertial position and velocity, body
/// angular velocity, and R row by row.
pub const COLUMNS: [&str; 19] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "r11", "r12", "r13", "r21", "r22",
    "r23", "r31", "r32", "r33",
];

/// Writes samples as CSV rows. Numbers are printed in Rust's shortest
/// round-trip form, so each reads back to the same f64.
pub struct CsvWriter {
    writer: csv::Writer<AtomicFile>,
    rows: u64,
}

impl CsvWriter {
    /// Start a CSV file at `path` (`-`: standard output); a regular file
    /// appears there on [`CsvWriter::finish`] (see [`AtomicFile`]).
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let file = AtomicFile::create(path)?;
        let mut writer = csv::Writer::from_writer(file);
        writer
            .write_record(COLUMNS)
            .map_err(|e| OutputError::new(path, io_error(e)))?;
        Ok(CsvWriter { writer, rows: 0 })
    }

    fn path(&self) -> &Path {
        self.writer.get_ref().destination()
    }

    /// Append one sample's row.
    pub fn write(&mut self, sample: &Sample) -> Result<(), OutputError> {
        let s = &sample.state;
        let r = &s.rotation;
        let values: [f64; 19] = [
            sample.t,
            s.position.x,
            s.position.y,
            s.position.z,
            s.velocity.x,
            s.velocity.y,
            s.velocity.z,
            s.body_rate.x,
            s.body_rate.y,
            s.body_rate.z,
            r[(0, 0)],
            r[(0, 1)],
            r[(0, 2)],
            r[(1, 0)],
            r[(1, 1)],
            r[(1, 2)],
            r[(2, 0)],
            r[(2, 1)],
            r[(2, 2)],
        ];
        // Rust's `Display` for f64 is the shortest text that reads back exactly.
        let result = self.writer.write_record(values.iter().map(f64::to_string));
        result.map_err(|e| OutputError::new(self.path().to_path_buf(), io_error(e)))?;
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flush and move the file into place.
    pub fn finish(self) -> Result<std::path::PathBuf, OutputError> {
        let path = self.path().to_path_buf();
        let file = self
            .writer
            .into_inner()
            .map_err(|e| OutputError::new(&path, e.into_error()))?;
        file.commit()
    }
}

/// A CSV error as an I/O error of the kind inside it, where there is one
/// (so that a broken pipe reads as one).
fn io_error(e: csv::Error) -> std::io::Error {
    let kind = match e.kind() {
        csv::ErrorKind::Io(io) => io.kind(),
        _ => std::io::ErrorKind::Other,
    };
    std::io::Error::new(kind, e)
}
