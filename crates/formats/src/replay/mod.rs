//! Replay: a trajectory quadframe did not simulate, read from a
//! CSV ([`read_csv`]) or given as arrays ([`from_poses`]), made a
//! [`Scenario`] ([`scenario`]) whose run yields the recorded poses at the
//! output times `k / fps`, so that every output (frames, video, still,
//! plots, CSV) draws it unchanged. docs/replay.md is the user's page.
//!
//! Files: `mapping.rs` (which columns mean what; the presets; the TOML
//! mapping file), `convert.rs` (one pose into NED/FRD, exactly; the
//! attitude forms, checked), `columns.rs` (which columns of the header
//! are read), `reader.rs` (the CSV, row by row). The poses read, and the
//! motion between them, are a [`Recording`] (`crate::recording`).

mod columns;
mod convert;
mod mapping;
mod reader;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

pub use crate::recording::{
    Extras, RECORDING_ROTATION_TOLERANCE, RecordedEnvironment, RecordedGroups, Recording,
    RecordingError,
};
pub use convert::{
    EXACT_ROTATION, MATRIX_TOLERANCE, MAX_EULER_DEG, MAX_POSITION, QUATERNION_TOLERANCE, euler_zyx,
    position_to_ned, rotation_to_ned,
};
pub use mapping::{
    AngleUnit, AttitudeColumns, Frame, MAX_MAP_BYTES, MAX_NAME, Mapping, Preset, QuaternionOrder,
    TimeUnit,
};
pub use reader::read_csv;

use crate::scenario::{Origin, Scenario, ScenarioError, limits};

/// Largest CSV read, bytes.
pub const MAX_CSV_BYTES: u64 = 1 << 30;
/// Most rows of data a recording may have.
pub const MAX_ROWS: usize = 10_000_000;
/// Most columns a recorded CSV may have.
pub const MAX_COLUMNS: usize = 4096;
/// Longest number field read, bytes.
pub const MAX_FIELD: usize = 256;
/// Longest recording, s: the scenario's longest run, one day.
pub const MAX_DURATION: f64 = limits::DURATION.bound.max;
/// An interval between two rows longer than this many times the file's
/// median interval is a gap (reported; the poses are interpolated across).
pub const GAP_FACTOR: f64 = 10.0;
/// Output samples per second where none is asked for.
pub const DEFAULT_FPS: u32 = limits::DEFAULT_FPS;

/// The header of quadframe's own CSV (`output::csv::COLUMNS`, which this
/// layer may not import; tests/cli/replay_cli.rs checks they agree).
pub const OWN_COLUMNS: [&str; 30] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "r11", "r12", "r13", "r21", "r22",
    "r23", "r31", "r32", "r33", "xd", "yd", "zd", "rpm1", "rpm2", "rpm3", "rpm4", "thrust", "mx",
    "my", "mz",
];
/// Columns `t` to `r33`: what a quadframe CSV must start with.
pub const OWN_STATE_COLUMNS: usize = 19;

/// The groups of environment columns that may follow [`OWN_COLUMNS`] in
/// quadframe's own CSV, in their order there: wind, efficiency, ground
/// effect, ground (`output::csv`'s groups; tests/cli/hostile_replay_cli.rs
/// checks they agree).
pub const OWN_ENVIRONMENT_GROUPS: [&[&str]; 4] = [
    &["wind_n", "wind_e", "wind_d"],
    &["eff1", "eff2", "eff3", "eff4"],
    &["ge1", "ge2", "ge3", "ge4"],
    &["contact_n", "contact_e", "contact_d", "height"],
];

/// What a CSV's columns are.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per file read: a box would buy nothing
pub enum Source {
    /// quadframe's own CSV, read as it is (position, R, velocity, body
    /// rate, and rotor speeds and command where present).
    Own,
    /// A built-in mapping.
    Preset(Preset),
    /// A mapping given by the user.
    Mapping(Mapping),
}

/// An interval between two rows longer than [`GAP_FACTOR`] times the
/// median: the poses are interpolated across it, and it is reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Line of the row after the gap.
    pub line: usize,
    /// Line of the row before it.
    pub previous_line: usize,
    /// Time of the row before it, s from the first row.
    pub from: f64,
    /// Time of the row after it, s.
    pub to: f64,
}

/// A recording read from a file, with what the reader found.
#[derive(Debug, Clone, PartialEq)]
pub struct Replayed {
    /// The poses, in NED.
    pub recording: Recording,
    /// Rows of data read.
    pub rows: usize,
    /// The gaps, in order.
    pub gaps: Vec<Gap>,
    /// The median interval between rows, s.
    pub median_interval: f64,
}

/// A recording that cannot be read or used.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A file could not be read.
    #[error("cannot read {}: {source}", .path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A bad value or shape, in a file (with its line and column where
    /// known: the column is the field's number, 1-based) or a setting.
    #[error("{origin}: {message}")]
    Invalid {
        /// Where.
        origin: Origin,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A bad pose given as arrays ([`from_poses`]).
    #[error("pose {index}: {message}")]
    Pose {
        /// Which pose, 0-based.
        index: usize,
        /// What is wrong and what was expected.
        message: String,
    },
}

impl From<ReplayError> for ScenarioError {
    /// Bad input, as the command line reports it (exit code 2).
    fn from(e: ReplayError) -> Self {
        match e {
            ReplayError::Invalid { origin, message } => ScenarioError::Invalid { origin, message },
            other => ScenarioError::flag("--replay", other.to_string()),
        }
    }
}

/// Read a mapping file (`--replay-map`).
pub fn read_mapping(path: &Path) -> Result<Mapping, ReplayError> {
    use std::io::Read;
    let read_error = |source| ReplayError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = crate::stop::open_input(path).map_err(read_error)?;
    let mut text = String::new();
    file.take(MAX_MAP_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(read_error)?;
    let shown = path.display().to_string();
    if text.len() as u64 > MAX_MAP_BYTES {
        return Err(ReplayError::Invalid {
            origin: Origin::File {
                path: shown,
                position: None,
            },
            message: format!(
                "is more than the {} KiB a mapping may take",
                MAX_MAP_BYTES >> 10
            ),
        });
    }
    Mapping::from_toml(&shown, &text)
}

/// Attitudes given as arrays, one per pose.
#[derive(Debug, Clone, Copy)]
pub enum Attitudes<'a> {
    /// None: level, nose along the frame's x.
    Level,
    /// Unit quaternions in `order`.
    Quaternions(&'a [[f64; 4]], QuaternionOrder),
    /// ZYX roll, pitch, yaw.
    Euler(&'a [[f64; 3]], AngleUnit),
    /// Rotation matrices, body to inertial, row by row.
    Matrices(&'a [[f64; 9]]),
}

/// A recording of poses given as arrays (times in s, any start,
/// increasing; positions in m) in `frame`.
pub fn from_poses(
    times: &[f64],
    positions: &[[f64; 3]],
    attitudes: Attitudes<'_>,
    frame: Frame,
) -> Result<Recording, ReplayError> {
    let n = times.len();
    let pose = |index, message: String| ReplayError::Pose { index, message };
    let given = match attitudes {
        Attitudes::Level => n,
        Attitudes::Quaternions(q, _) => q.len(),
        Attitudes::Euler(e, _) => e.len(),
        Attitudes::Matrices(m) => m.len(),
    };
    if positions.len() != n || given != n {
        let message = format!(
            "{n} times, {} positions and {given} attitudes: expected one of each per pose",
            positions.len()
        );
        return Err(pose(0, message));
    }
    if !(2..=MAX_ROWS).contains(&n) {
        return Err(pose(0, format!("{n} poses: expected 2 to {MAX_ROWS}")));
    }
    let mut out_times = Vec::with_capacity(n);
    let mut out_positions = Vec::with_capacity(n);
    let mut rotations = Vec::with_capacity(n);
    for k in 0..n {
        let all_finite = times[k].is_finite() && positions[k].iter().all(|v| v.is_finite());
        if !all_finite {
            return Err(pose(
                k,
                "a time or position is not a finite number".to_string(),
            ));
        }
        let t = times[k] - times[0];
        if k > 0 && t <= out_times[k - 1] {
            return Err(pose(
                k,
                format!(
                    "time {} s is not after the previous one, {} s",
                    times[k],
                    times[k - 1]
                ),
            ));
        }
        if t > MAX_DURATION {
            return Err(pose(
                k,
                format!(
                    "{t} s after the first pose, longer than the {MAX_DURATION} s a recording may last"
                ),
            ));
        }
        if positions[k].iter().any(|v| v.abs() > MAX_POSITION) {
            return Err(pose(
                k,
                format!("a coordinate farther than the {MAX_POSITION} m accepted"),
            ));
        }
        let rotation: Matrix3<f64> = match attitudes {
            Attitudes::Level => Ok(Matrix3::identity()),
            Attitudes::Quaternions(q, order) => convert::quaternion(order.to_wxyz(q[k])),
            Attitudes::Euler(e, unit) => convert::euler_zyx(e[k], unit).map_err(|(_, m)| m),
            Attitudes::Matrices(m) => convert::matrix(m[k]),
        }
        .map_err(|m| pose(k, m))?;
        out_times.push(t);
        out_positions.push(position_to_ned(frame, Vector3::from(positions[k])));
        rotations.push(rotation_to_ned(frame, rotation));
    }
    Recording::new(out_times, out_positions, rotations, None).map_err(|e| pose(0, e.to_string()))
}

/// A scenario that draws `recording` at `fps` output samples a second:
/// one vehicle of the default (Crazyflie) geometry, named `name` (made a
/// safe folder name), lasting the recording, rotor speeds and commands
/// zero unless recorded.
pub fn scenario(
    name: &str,
    description: &str,
    recording: Recording,
    fps: u32,
) -> Result<Scenario, ReplayError> {
    if fps == 0 || i64::from(fps) > limits::MAX_FPS {
        return Err(ReplayError::Invalid {
            origin: Origin::Flag("--fps"),
            message: format!(
                "expected 1 to {} samples a second, got {fps}",
                limits::MAX_FPS
            ),
        });
    }
    let name = crate::scenario::text::name_from_stem(name);
    // Output samples at k / fps up to the last row's time: the run lasts
    // the whole intervals within the recording.
    let intervals = (recording.duration() * f64::from(fps) * (1.0 + 1e-12)).floor();
    if intervals < 1.0 {
        return Err(ReplayError::Invalid {
            origin: Origin::Flag("--fps"),
            message: format!(
                "the recording lasts {} s, less than one output interval (1/{fps} s): give a higher --fps",
                recording.duration()
            ),
        });
    }
    // Written in Rust's shortest round-trip form.
    let text = format!(
        "duration = {:?}\nfps = {fps}\n[rotors]\nrpm = [0.0, 0.0, 0.0, 0.0]\n",
        intervals / f64::from(fps)
    );
    let mut scenario =
        Scenario::parse("replay", &text, &name).map_err(|e| ReplayError::Invalid {
            origin: Origin::Flag("--replay"),
            message: e.to_string(),
        })?;
    scenario.description = description.to_string();
    let mut initial = recording.first_state();
    // No torque-free drift is measured of a recorded motion.
    initial.body_rate = Vector3::zeros();
    scenario.world.vehicles[0].initial = initial;
    scenario.recording = Some(Arc::new(recording));
    Ok(scenario)
}

/// The gaps of `times` (rows' lines from `line`), and the median interval.
fn gaps(times: &[f64], line: impl Fn(usize) -> usize) -> (Vec<Gap>, f64) {
    let mut intervals: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let middle = intervals.len() / 2;
    let median = match intervals.is_empty() {
        true => 0.0,
        false => *intervals.select_nth_unstable_by(middle, f64::total_cmp).1,
    };
    let gaps = (1..times.len())
        .filter(|&k| times[k] - times[k - 1] > GAP_FACTOR * median)
        .map(|k| Gap {
            line: line(k),
            previous_line: line(k - 1),
            from: times[k - 1],
            to: times[k],
        })
        .collect();
    (gaps, median)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_replay_as_a_scenario_whose_run_yields_them() {
        // ENU, quaternions scalar last, times starting at 5 s.
        let times = [5.0, 5.5, 6.0];
        let positions = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [2.0, 0.0, 1.0]];
        let level = [[0.0, 0.0, 0.0, 1.0]; 3];
        let attitudes = Attitudes::Quaternions(&level, QuaternionOrder::Xyzw);
        let recording = from_poses(&times, &positions, attitudes, Frame::Enu).unwrap();
        let scenario = scenario("my flight", "arrays", recording, 4).unwrap();
        assert_eq!(scenario.name, "my_flight");
        assert_eq!(scenario.spec().sample_count(), 5);
        let samples: Vec<_> = scenario.simulation().map(Result::unwrap).collect();
        assert_eq!(samples.len(), 5);
        for (k, sample) in samples.iter().enumerate() {
            let t = k as f64 / 4.0;
            assert_eq!(sample.t, t);
            // ENU (2t, 0, 1) is NED (0, 2t, -1); ENU's level pose is NED yaw 90.
            let state = &sample.first().state;
            assert_eq!(state.position, Vector3::new(0.0, 2.0 * t, -1.0));
            assert_eq!(
                state.rotation,
                rotation_to_ned(Frame::Enu, Matrix3::identity())
            );
            assert_eq!(state.velocity, Vector3::new(0.0, 2.0, 0.0));
        }
        assert_eq!(scenario.simulation().stats().steps, 0);
    }

    #[test]
    fn bad_arrays_are_refused_with_their_index() {
        let p = [[0.0; 3]; 3];
        let e = from_poses(&[0.0, 1.0, 1.0], &p, Attitudes::Level, Frame::Ned).unwrap_err();
        assert!(matches!(e, ReplayError::Pose { index: 2, .. }), "{e}");
        let zero = [[0.0; 4]; 3];
        let attitudes = Attitudes::Quaternions(&zero, QuaternionOrder::Wxyz);
        let e = from_poses(&[0.0, 1.0, 2.0], &p, attitudes, Frame::Ned).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("pose 0: a quaternion of zero length"),
            "{e}"
        );
        let e = from_poses(&[0.0, 1.0], &p, Attitudes::Level, Frame::Ned).unwrap_err();
        assert!(e.to_string().contains("2 times, 3 positions"), "{e}");
        let recording = from_poses(&[0.0, 1.0], &p[..2], Attitudes::Level, Frame::Ned).unwrap();
        assert!(scenario("x", "", recording, 0).is_err());
    }

    #[test]
    fn a_gap_is_an_interval_past_ten_medians() {
        let times = [0.0, 0.1, 0.2, 0.3, 1.4, 1.5];
        let (gaps, median) = gaps(&times, |k| k + 2);
        assert!((median - 0.1).abs() < 1e-12);
        assert_eq!(gaps.len(), 1);
        assert_eq!((gaps[0].previous_line, gaps[0].line), (5, 6));
    }
}
