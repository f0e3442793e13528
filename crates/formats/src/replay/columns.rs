//! Which columns of a recorded CSV's header the reader takes: quadframe's
//! own, or those a mapping (a preset's, or the user's) names.

use super::RecordedGroups;
use super::mapping::{AttitudeColumns, Frame, Mapping, TimeUnit};
use super::reader::{Attitude, Columns, OwnExtras, Reader};
use super::{OWN_COLUMNS, OWN_ENVIRONMENT_GROUPS, OWN_STATE_COLUMNS, ReplayError, Source};

impl Reader<'_> {
    /// The index of column `name`: the exact name, else the one name that
    /// matches it ignoring ASCII case.
    pub(super) fn find(&self, name: &str, role: &str) -> Result<usize, ReplayError> {
        if let Some(i) = self.headers.iter().position(|h| h == name) {
            return Ok(i);
        }
        let folded: Vec<usize> = (0..self.headers.len())
            .filter(|&i| self.headers[i].eq_ignore_ascii_case(name))
            .collect();
        if let [i] = folded[..] {
            return Ok(i);
        }
        let shown: Vec<&str> = self.headers.iter().take(24).collect();
        let more = if self.headers.len() > 24 { ", ..." } else { "" };
        Err(self.invalid(
            Some((1, 1)),
            format!(
                "no column `{name}` (the {role}) in the header; it has: {}{more}",
                shown.join(", ")
            ),
        ))
    }

    fn find_all<const N: usize>(
        &self,
        names: &[String; N],
        role: &str,
    ) -> Result<[usize; N], ReplayError> {
        let mut out = [0; N];
        for (slot, name) in out.iter_mut().zip(names) {
            *slot = self.find(name, role)?;
        }
        Ok(out)
    }

    pub(super) fn columns(&self, source: &Source) -> Result<Columns, ReplayError> {
        let mapping = match source {
            Source::Own => return self.own_columns(),
            Source::Preset(preset) => &preset.mapping(),
            Source::Mapping(mapping) => mapping,
        };
        self.mapped(mapping)
    }

    fn mapped(&self, m: &Mapping) -> Result<Columns, ReplayError> {
        let time = self.find(&m.time, "time")?;
        let position = self.find_all(&m.position, "position")?;
        let attitude = match &m.attitude {
            AttitudeColumns::Level => Attitude::Level,
            AttitudeColumns::Quaternion { columns, order } => {
                Attitude::Quaternion(self.find_all(columns, "quaternion")?, *order)
            }
            AttitudeColumns::Euler {
                columns,
                unit,
                pitch_inverted,
            } => Attitude::Euler(
                self.find_all(columns, "roll, pitch, yaw")?,
                *unit,
                *pitch_inverted,
            ),
            AttitudeColumns::Matrix(columns) => {
                Attitude::Matrix(self.find_all(columns, "rotation matrix")?)
            }
        };
        Ok(Columns {
            time,
            time_unit: m.time_unit,
            position,
            attitude,
            frame: m.frame,
            extras: None,
        })
    }

    /// quadframe's own CSV: its header starts with `t,x,...,r33`.
    fn own_columns(&self) -> Result<Columns, ReplayError> {
        let own = self.headers.len() >= OWN_STATE_COLUMNS
            && self.headers.iter().zip(OWN_COLUMNS).all(|(h, c)| h == c);
        if !own {
            let world = self.headers.iter().take(3).eq(["t", "body", "kind"]);
            let message = if world {
                "is a world's CSV (one row per body): replay reads one vehicle's run; write the CSV of a single-drone scenario, or give a mapping (--replay-map) of one vehicle's columns".to_string()
            } else {
                format!(
                    "is not a quadframe CSV (its header does not start with {}): say what its columns are with --replay-preset ({}) or --replay-map FILE.toml (docs/replay.md)",
                    OWN_COLUMNS[..4].join(","),
                    super::Preset::ALL.map(|p| p.name()).join(", ")
                )
            };
            return Err(self.invalid(Some((1, 1)), message));
        }
        let at = |names: &[&str]| -> [usize; 3] {
            std::array::from_fn(|k| OWN_COLUMNS.iter().position(|c| *c == names[k]).unwrap_or(0))
        };
        // rpm1..rpm4, thrust, mx, my, mz: after t..r33 and xd, yd, zd.
        let rotors = (self.headers.len() >= OWN_COLUMNS.len()
            && self.headers.iter().zip(OWN_COLUMNS).all(|(h, c)| h == c))
        .then(|| std::array::from_fn(|k| OWN_STATE_COLUMNS + 3 + k));
        // xd, yd, zd right after r33; then the environment's groups.
        let reference = rotors.map(|_| std::array::from_fn(|k| OWN_STATE_COLUMNS + k));
        let environment = rotors.and_then(|_| self.own_environment());
        Ok(Columns {
            time: 0,
            time_unit: TimeUnit::S,
            position: [1, 2, 3],
            attitude: Attitude::Matrix(std::array::from_fn(|k| 10 + k)),
            frame: Frame::Ned,
            extras: Some(OwnExtras {
                velocity: at(&["vx", "vy", "vz"]),
                body_rate: at(&["wx", "wy", "wz"]),
                rotors,
                reference,
                environment,
            }),
        })
    }

    /// The environment groups after quadframe's 30 columns, each where
    /// its names come next in the header, in the writer's order; `None`
    /// where there is none. Columns past the last group found are not read.
    fn own_environment(&self) -> Option<(RecordedGroups, [Option<usize>; 4])> {
        let mut at = OWN_COLUMNS.len();
        let mut starts = [None; 4];
        for (slot, names) in starts.iter_mut().zip(OWN_ENVIRONMENT_GROUPS) {
            let here = names
                .iter()
                .enumerate()
                .all(|(k, name)| self.headers.get(at + k) == Some(*name));
            if here {
                *slot = Some(at);
                at += names.len();
            }
        }
        let groups = RecordedGroups {
            wind: starts[0].is_some(),
            efficiency: starts[1].is_some(),
            ground_effect: starts[2].is_some(),
            ground: starts[3].is_some(),
        };
        starts
            .iter()
            .any(Option::is_some)
            .then_some((groups, starts))
    }
}
