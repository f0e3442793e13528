//! The trajectory as CSV: one row per output sample. What each column is,
//! with its unit, is in `docs/files.md`.

use std::path::Path;

use super::{AtomicFile, OutputError};
use crate::sim::Sample;

/// Column names, in order: time, inertial position and velocity, body
/// angular velocity, R row by row; then the reference position (0 where
/// no controller flies the run), the four rotor speeds, and the commanded
/// thrust and moment.
pub const COLUMNS: [&str; 30] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "r11", "r12", "r13", "r21", "r22",
    "r23", "r31", "r32", "r33", "xd", "yd", "zd", "rpm1", "rpm2", "rpm3", "rpm4", "thrust", "mx",
    "my", "mz",
];

/// The columns of every run before issue 10 (`t` to `r33`): these come
/// first, unchanged.
pub const STATE_COLUMNS: usize = 19;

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
        let reference = sample.control.map_or([0.0; 3], |c| c.reference.into());
        let [rpm1, rpm2, rpm3, rpm4] = sample.rotor_rpm;
        let command = &sample.command;
        let values: [f64; COLUMNS.len()] = [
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
            reference[0],
            reference[1],
            reference[2],
            rpm1,
            rpm2,
            rpm3,
            rpm4,
            command.thrust_total,
            command.torque.x,
            command.torque.y,
            command.torque.z,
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

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Vector3};

    use super::*;
    use crate::sim::State;
    use crate::sim::control::ControlSample;
    use crate::sim::dynamics::Wrench;

    fn sample(control: Option<ControlSample>) -> Sample {
        Sample {
            index: 3,
            t: 0.1,
            state: State {
                position: Vector3::new(0.1, -0.2, -1.0 / 3.0),
                ..State::at_rest()
            },
            rotor_rpm: [14_000.5, 14_001.25, 13_999.0, 1.0 / 7.0],
            command: Wrench {
                thrust_total: 0.294_3,
                torque: Vector3::new(1e-5, -2e-5, 1.0 / 3e5),
            },
            control,
        }
    }

    fn written(samples: &[Sample]) -> Vec<Vec<f64>> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.csv");
        let mut writer = CsvWriter::create(&path).unwrap();
        for s in samples {
            writer.write(s).unwrap();
        }
        assert_eq!(writer.rows(), samples.len() as u64);
        writer.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
        lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect()
    }

    #[test]
    fn the_reference_rotor_speeds_and_wrench_follow_the_state_columns() {
        let control = ControlSample {
            reference: Vector3::new(1.0 / 3.0, 2.5, -1.0),
            desired_rotation: Matrix3::identity(),
            position_error: Vector3::zeros(),
            attitude_error: Vector3::zeros(),
            rpm_command: [0.0; 4],
            saturated: [false; 4],
        };
        let rows = written(&[sample(None), sample(Some(control))]);
        for (row, control) in rows.iter().zip([None, Some(control)]) {
            let s = sample(control);
            assert_eq!(row.len(), COLUMNS.len());
            assert_eq!(row[0], s.t);
            assert_eq!(&row[1..4], s.state.position.as_slice());
            let xd = control.map_or([0.0; 3], |c| c.reference.into());
            // Bit-exact: each number reads back to the same f64.
            assert_eq!(&row[STATE_COLUMNS..STATE_COLUMNS + 3], &xd);
            assert_eq!(&row[STATE_COLUMNS + 3..STATE_COLUMNS + 7], &s.rotor_rpm);
            assert_eq!(row[STATE_COLUMNS + 7], s.command.thrust_total);
            assert_eq!(&row[STATE_COLUMNS + 8..], s.command.torque.as_slice());
        }
    }
}
