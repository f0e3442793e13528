//! What the columns of a recorded CSV mean: a [`Mapping`], written by
//! hand in a TOML file (`--replay-map`, format in docs/replay.md) or taken
//! from a [`Preset`] named after the tool that writes the file.

use serde::Deserialize;

use super::ReplayError;
use crate::scenario::Origin;
use crate::scenario::text::line_column;

/// Longest mapping file read, bytes.
pub const MAX_MAP_BYTES: u64 = 64 << 10;

/// Longest column name accepted in a mapping, bytes.
pub const MAX_NAME: usize = 256;

/// The frames a recording's numbers are given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Frame {
    /// Inertial north-east-down, body forward-right-down: quadframe's own.
    Ned,
    /// Inertial east-north-up, body forward-left-up: the Crazyflie
    /// firmware's, RotorPy's, gym-pybullet-drones'.
    Enu,
}

/// The unit of the time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeUnit {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
}

impl TimeUnit {
    /// Units per second: a time in this unit divided by it is in seconds
    /// (a division, so that whole milliseconds give the nearest double).
    pub fn per_second(self) -> f64 {
        match self {
            TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e3,
            TimeUnit::Us => 1e6,
        }
    }
}

/// The unit of Euler angles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AngleUnit {
    /// Degrees.
    Deg,
    /// Radians.
    Rad,
}

impl AngleUnit {
    /// As messages print it.
    pub fn name(self) -> &'static str {
        match self {
            AngleUnit::Deg => "deg",
            AngleUnit::Rad => "rad",
        }
    }
}

/// The order of a quaternion's four columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum QuaternionOrder {
    /// Scalar first: w, x, y, z.
    Wxyz,
    /// Scalar last: x, y, z, w (SciPy's, RotorPy's).
    Xyzw,
}

impl QuaternionOrder {
    /// The four values, in this order, as (w, x, y, z).
    pub fn to_wxyz(self, q: [f64; 4]) -> [f64; 4] {
        match self {
            QuaternionOrder::Wxyz => q,
            QuaternionOrder::Xyzw => [q[3], q[0], q[1], q[2]],
        }
    }
}

/// Where a recording's attitude is, and in what form.
#[derive(Debug, Clone, PartialEq)]
pub enum AttitudeColumns {
    /// No attitude column: the vehicle is drawn level, nose north (NED)
    /// or east (ENU).
    Level,
    /// A unit quaternion (Hamilton, body to inertial), four columns in
    /// `order`.
    Quaternion {
        /// The columns, in `order`.
        columns: [String; 4],
        /// Scalar first or last.
        order: QuaternionOrder,
    },
    /// ZYX Euler angles: roll, pitch, yaw columns, `R = Rz(yaw) Ry(pitch)
    /// Rx(roll)`; `pitch_inverted` negates the pitch column first (the
    /// Crazyflie's `stateEstimate.pitch`, logged with its sign flipped).
    Euler {
        /// Roll, pitch, yaw.
        columns: [String; 3],
        /// Degrees or radians.
        unit: AngleUnit,
        /// Negate the pitch column before use.
        pitch_inverted: bool,
    },
    /// The rotation matrix body to inertial, nine columns row by row.
    Matrix(Box<[String; 9]>),
}

/// Which columns hold time, position and attitude, in what units and frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Mapping {
    /// The time column.
    pub time: String,
    /// Its unit.
    pub time_unit: TimeUnit,
    /// The x, y, z position columns, m.
    pub position: [String; 3],
    /// The attitude.
    pub attitude: AttitudeColumns,
    /// The frame of position and attitude.
    pub frame: Frame,
}

/// The built-in mappings, named after the tool that writes the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// The Crazyflie client's (cfclient) log of `stateEstimate`.
    Crazyflie,
    /// RotorPy's `save_sim_data` CSV.
    Rotorpy,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 2] = [Preset::Crazyflie, Preset::Rotorpy];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Crazyflie => "crazyflie",
            Preset::Rotorpy => "rotorpy",
        }
    }

    /// The preset of this name.
    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Its mapping (the columns are listed in docs/replay.md).
    pub fn mapping(self) -> Mapping {
        let names = |n: [&str; 3]| n.map(str::to_string);
        match self {
            // cfclient writes `Timestamp` (ms, the firmware's clock) and
            // each logged variable under its full name. The firmware logs
            // roll and yaw of its ENU/FLU attitude, and pitch negated
            // ("legacy CF2 body coordinate system", kalman_core.c).
            Preset::Crazyflie => Mapping {
                time: "Timestamp".to_string(),
                time_unit: TimeUnit::Ms,
                position: names(["stateEstimate.x", "stateEstimate.y", "stateEstimate.z"]),
                attitude: AttitudeColumns::Euler {
                    columns: names([
                        "stateEstimate.roll",
                        "stateEstimate.pitch",
                        "stateEstimate.yaw",
                    ]),
                    unit: AngleUnit::Deg,
                    pitch_inverted: true,
                },
                frame: Frame::Enu,
            },
            // rotorpy/utils/postprocessing.py: `time`, `x`, `y`, `z`, ...,
            // `qx`, `qy`, `qz`, `qw` (SciPy's scalar-last order), ENU.
            Preset::Rotorpy => Mapping {
                time: "time".to_string(),
                time_unit: TimeUnit::S,
                position: names(["x", "y", "z"]),
                attitude: AttitudeColumns::Quaternion {
                    columns: ["qx", "qy", "qz", "qw"].map(str::to_string),
                    order: QuaternionOrder::Xyzw,
                },
                frame: Frame::Enu,
            },
        }
    }
}

/// A mapping file, as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    time: String,
    time_unit: Option<TimeUnit>,
    position: [String; 3],
    frame: Option<Frame>,
    quaternion: Option<[String; 4]>,
    quaternion_order: Option<QuaternionOrder>,
    euler: Option<[String; 3]>,
    euler_unit: Option<AngleUnit>,
    pitch_inverted: Option<bool>,
    matrix: Option<[String; 9]>,
}

impl Mapping {
    /// Read a mapping from TOML `text`; `path` names it in errors.
    pub fn from_toml(path: &str, text: &str) -> Result<Mapping, ReplayError> {
        let invalid = |position, message: String| ReplayError::Invalid {
            origin: Origin::File {
                path: path.to_string(),
                position,
            },
            message,
        };
        let file: MapFile = toml::from_str(text).map_err(|e| {
            let position = e.span().map(|s| line_column(text, s.start));
            // Cut as the scenario reader cuts its own: the parser echoes a
            // hostile key, which must not make the message as large as the
            // input.
            invalid(position, crate::scenario::capped(e.message().trim()))
        })?;
        let given = [
            file.quaternion.is_some(),
            file.euler.is_some(),
            file.matrix.is_some(),
        ];
        if given.iter().filter(|&&g| g).count() > 1 {
            return Err(invalid(
                None,
                "give at most one of `quaternion`, `euler` and `matrix`".to_string(),
            ));
        }
        let stray = [
            (
                file.quaternion_order.is_some() && file.quaternion.is_none(),
                "quaternion_order",
                "quaternion",
            ),
            (
                file.euler_unit.is_some() && file.euler.is_none(),
                "euler_unit",
                "euler",
            ),
            (
                file.pitch_inverted.is_some() && file.euler.is_none(),
                "pitch_inverted",
                "euler",
            ),
        ];
        if let Some((_, key, needs)) = stray.iter().find(|s| s.0) {
            return Err(invalid(
                None,
                format!("`{key}` applies to `{needs}`, which is not given"),
            ));
        }
        let attitude = if let Some(columns) = file.quaternion {
            AttitudeColumns::Quaternion {
                columns,
                order: file.quaternion_order.unwrap_or(QuaternionOrder::Wxyz),
            }
        } else if let Some(columns) = file.euler {
            AttitudeColumns::Euler {
                columns,
                unit: file.euler_unit.unwrap_or(AngleUnit::Rad),
                pitch_inverted: file.pitch_inverted.unwrap_or(false),
            }
        } else if let Some(columns) = file.matrix {
            AttitudeColumns::Matrix(Box::new(columns))
        } else {
            AttitudeColumns::Level
        };
        let mapping = Mapping {
            time: file.time,
            time_unit: file.time_unit.unwrap_or(TimeUnit::S),
            position: file.position,
            attitude,
            frame: file.frame.unwrap_or(Frame::Ned),
        };
        if let Some(long) = mapping
            .columns()
            .find(|c| c.len() > MAX_NAME || c.is_empty())
        {
            return Err(invalid(
                None,
                format!(
                    "a column name must be 1 to {MAX_NAME} bytes long, got one of {} bytes",
                    long.len()
                ),
            ));
        }
        Ok(mapping)
    }

    /// Every column the mapping reads.
    pub fn columns(&self) -> impl Iterator<Item = &str> {
        let attitude: Vec<&str> = match &self.attitude {
            AttitudeColumns::Level => Vec::new(),
            AttitudeColumns::Quaternion { columns, .. } => {
                columns.iter().map(String::as_str).collect()
            }
            AttitudeColumns::Euler { columns, .. } => columns.iter().map(String::as_str).collect(),
            AttitudeColumns::Matrix(columns) => columns.iter().map(String::as_str).collect(),
        };
        std::iter::once(self.time.as_str())
            .chain(self.position.iter().map(String::as_str))
            .chain(attitude)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mapping_file_reads_with_its_defaults() {
        let m = Mapping::from_toml("m.toml", "time = \"t\"\nposition = [\"a\", \"b\", \"c\"]\n")
            .unwrap();
        assert_eq!(m.time_unit, TimeUnit::S);
        assert_eq!(m.frame, Frame::Ned);
        assert_eq!(m.attitude, AttitudeColumns::Level);
        let text = "time = \"ts\"\ntime_unit = \"us\"\nposition = [\"a\", \"b\", \"c\"]\nframe = \"enu\"\nquaternion = [\"i\", \"j\", \"k\", \"r\"]\nquaternion_order = \"xyzw\"\n";
        let m = Mapping::from_toml("m.toml", text).unwrap();
        assert_eq!(m.frame, Frame::Enu);
        assert_eq!(m.time_unit, TimeUnit::Us);
        assert!(matches!(
            m.attitude,
            AttitudeColumns::Quaternion {
                order: QuaternionOrder::Xyzw,
                ..
            }
        ));
    }

    #[test]
    fn a_bad_mapping_file_names_its_line_and_column() {
        let e =
            Mapping::from_toml("m.toml", "time = \"t\"\nposition = [\"a\", \"b\"]\n").unwrap_err();
        assert!(e.to_string().starts_with("m.toml:2:"), "{e}");
        let e = Mapping::from_toml(
            "m.toml",
            "time = \"t\"\nposition = [\"a\",\"b\",\"c\"]\nframe = \"nwu\"\n",
        )
        .unwrap_err();
        assert!(e.to_string().contains("m.toml:3:"), "{e}");
        let both = "time = \"t\"\nposition = [\"a\",\"b\",\"c\"]\neuler = [\"r\",\"p\",\"y\"]\nmatrix = [\"1\",\"2\",\"3\",\"4\",\"5\",\"6\",\"7\",\"8\",\"9\"]\n";
        assert!(
            Mapping::from_toml("m.toml", both)
                .unwrap_err()
                .to_string()
                .contains("at most one")
        );
    }

    #[test]
    fn presets_have_names() {
        for p in Preset::ALL {
            assert_eq!(Preset::from_name(p.name()), Some(p));
        }
    }
}
