//! The scenario file format (TOML) and its validation.
//!
//! Every field is read with its position in the file, so that a value out
//! of range is reported at its own line and column.

use std::ops::Range;

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use toml::Spanned;

use super::error::{Origin, ScenarioError};
use super::{Scenario, limits};
use crate::sim::rotors::SchedulePoint;
use crate::sim::{Integrator, RotorCommand, State, VehicleParams, run::RunSpec, so3};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileScenario {
    name: Option<String>,
    description: Option<String>,
    duration: Spanned<f64>,
    dt: Option<Spanned<f64>>,
    fps: Option<Spanned<i64>>,
    integrator: Option<Spanned<String>>,
    vehicle: Option<FileVehicle>,
    initial: Option<FileInitial>,
    rotors: Option<FileRotors>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileVehicle {
    mass: Option<Spanned<f64>>,
    arm_length: Option<Spanned<f64>>,
    inertia: Option<Spanned<[f64; 3]>>,
    thrust_coefficient: Option<Spanned<f64>>,
    moment_coefficient: Option<Spanned<f64>>,
    gravity: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileInitial {
    position: Option<Spanned<[f64; 3]>>,
    velocity: Option<Spanned<[f64; 3]>>,
    rotation: Option<Spanned<[[f64; 3]; 3]>>,
    euler_deg: Option<Spanned<[f64; 3]>>,
    angular_velocity: Option<Spanned<[f64; 3]>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRotors {
    rpm: Option<Spanned<[f64; 4]>>,
    schedule: Option<Spanned<Vec<FileSchedulePoint>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSchedulePoint {
    t: Spanned<f64>,
    rpm: Spanned<[f64; 4]>,
}

/// A scalar vehicle field: its value in the file, name, slot and check.
type ScalarField<'v> = (
    &'v Option<Spanned<f64>>,
    &'static str,
    &'v mut f64,
    fn(f64) -> Result<(), String>,
);

/// Reads and checks scenario text. `path` names it in errors.
pub(super) struct Reader<'a> {
    path: &'a str,
    text: &'a str,
}

impl<'a> Reader<'a> {
    pub(super) fn new(path: &'a str, text: &'a str) -> Self {
        Reader { path, text }
    }

    fn origin(&self, span: Option<Range<usize>>) -> Origin {
        Origin::File {
            path: self.path.to_string(),
            position: span.map(|s| line_column(self.text, s.start)),
        }
    }

    fn invalid(&self, span: Option<Range<usize>>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin(span),
            message: message.into(),
        }
    }

    /// Check a field with `check`, reporting at the field's position.
    fn field<T: Copy>(
        &self,
        value: &Spanned<T>,
        name: &str,
        check: impl Fn(T) -> Result<(), String>,
    ) -> Result<T, ScenarioError> {
        let v = *value.get_ref();
        check(v).map_err(|m| self.invalid(Some(value.span()), format!("`{name}` {m}")))?;
        Ok(v)
    }

    pub(super) fn read(&self, fallback_name: &str) -> Result<Scenario, ScenarioError> {
        let file: FileScenario = toml::from_str(self.text)
            .map_err(|e| self.invalid(e.span(), e.message().trim_end().to_string()))?;

        let duration = self.field(&file.duration, "duration", limits::duration)?;
        let dt = match &file.dt {
            Some(v) => self.field(v, "dt", limits::dt)?,
            None => limits::DEFAULT_DT,
        };
        let fps = match &file.fps {
            Some(v) => self.field(v, "fps", limits::fps)? as u32,
            None => limits::DEFAULT_FPS,
        };
        let integrator = match &file.integrator {
            Some(v) => v
                .get_ref()
                .parse::<Integrator>()
                .map_err(|e| self.invalid(Some(v.span()), format!("`integrator`: {e}")))?,
            None => Integrator::default(),
        };
        let params = self.vehicle(file.vehicle.as_ref())?;
        let initial = self.initial(file.initial.as_ref())?;
        let rotors = self.rotors(file.rotors.as_ref())?;

        Ok(Scenario {
            name: file.name.unwrap_or_else(|| fallback_name.to_string()),
            description: file.description.unwrap_or_default(),
            spec: RunSpec {
                params,
                initial,
                rotors,
                integrator,
                duration,
                dt,
                fps,
            },
        })
    }

    fn vehicle(&self, file: Option<&FileVehicle>) -> Result<VehicleParams, ScenarioError> {
        let mut p = VehicleParams::default();
        let Some(v) = file else { return Ok(p) };
        let scalars: [ScalarField; 5] = [
            (&v.mass, "mass", &mut p.mass, limits::positive),
            (
                &v.arm_length,
                "arm_length",
                &mut p.arm_length,
                limits::positive,
            ),
            (
                &v.thrust_coefficient,
                "thrust_coefficient",
                &mut p.thrust_coefficient,
                limits::non_negative,
            ),
            (
                &v.moment_coefficient,
                "moment_coefficient",
                &mut p.moment_coefficient,
                limits::non_negative,
            ),
            (&v.gravity, "gravity", &mut p.gravity, limits::non_negative),
        ];
        for (value, name, slot, check) in scalars {
            if let Some(value) = value {
                *slot = self.field(value, &format!("vehicle.{name}"), check)?;
            }
        }
        if let Some(inertia) = &v.inertia {
            p.inertia = self.field(inertia, "vehicle.inertia", limits::inertia)?;
        }
        Ok(p)
    }

    fn initial(&self, file: Option<&FileInitial>) -> Result<State, ScenarioError> {
        let mut s = State::at_rest();
        let Some(i) = file else { return Ok(s) };
        let vectors = [
            (&i.position, "initial.position", &mut s.position),
            (&i.velocity, "initial.velocity", &mut s.velocity),
            (
                &i.angular_velocity,
                "initial.angular_velocity",
                &mut s.body_rate,
            ),
        ];
        for (value, name, slot) in vectors {
            if let Some(value) = value {
                *slot = Vector3::from(self.field(value, name, limits::finite_all)?);
            }
        }
        match (&i.rotation, &i.euler_deg) {
            (Some(r), Some(_)) => {
                return Err(self.invalid(
                    Some(r.span()),
                    "give either `initial.rotation` or `initial.euler_deg`, not both",
                ));
            }
            (Some(r), None) => {
                let rows = self.field(r, "initial.rotation", |rows| {
                    limits::finite_all(rows.concat().try_into().unwrap_or([0.0; 9]))
                })?;
                let m = Matrix3::from_fn(|i, j| rows[i][j]);
                s.rotation = limits::proper_rotation(&m)
                    .map_err(|e| self.invalid(Some(r.span()), format!("`initial.rotation` {e}")))?;
            }
            (None, Some(e)) => {
                let [roll, pitch, yaw] = self.field(e, "initial.euler_deg", limits::finite_all)?;
                s.rotation =
                    so3::from_euler_zyx(roll.to_radians(), pitch.to_radians(), yaw.to_radians());
            }
            (None, None) => {}
        }
        Ok(s)
    }

    fn rotors(&self, file: Option<&FileRotors>) -> Result<RotorCommand, ScenarioError> {
        let Some(r) = file else {
            return Ok(RotorCommand::Constant([0.0; 4]));
        };
        match (&r.rpm, &r.schedule) {
            (Some(rpm), Some(_)) => Err(self.invalid(
                Some(rpm.span()),
                "give either `rotors.rpm` or `[[rotors.schedule]]` entries, not both",
            )),
            (Some(rpm), None) => Ok(RotorCommand::Constant(self.field(
                rpm,
                "rotors.rpm",
                limits::rpm,
            )?)),
            (None, Some(schedule)) => {
                let entries = schedule.get_ref();
                if entries.is_empty() {
                    return Err(self.invalid(
                        Some(schedule.span()),
                        "`rotors.schedule` is empty; expected at least one entry with `t` and `rpm`",
                    ));
                }
                let mut points = Vec::with_capacity(entries.len());
                for (n, entry) in entries.iter().enumerate() {
                    let t = self.field(&entry.t, "rotors.schedule.t", limits::non_negative)?;
                    if let Some(prev) = points.last().map(|p: &SchedulePoint| p.t)
                        && t <= prev
                    {
                        return Err(self.invalid(
                            Some(entry.t.span()),
                            format!(
                                "`rotors.schedule.t` of entry {} is {t} s, not after the previous entry's {prev} s; entries must be in increasing time",
                                n + 1
                            ),
                        ));
                    }
                    let rpm = self.field(&entry.rpm, "rotors.schedule.rpm", limits::rpm)?;
                    points.push(SchedulePoint { t, rpm });
                }
                Ok(RotorCommand::Schedule(points))
            }
            (None, None) => Ok(RotorCommand::Constant([0.0; 4])),
        }
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::line_column;

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbb = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 11), (2, 6));
    }
}
