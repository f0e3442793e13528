//! The scenario file format (TOML) and its validation.
//!
//! Every field is read with its position in the file, so that a value out
//! of range is reported at its own line and column; the command-line
//! overrides are applied and checked here too, so that the whole run can
//! be checked once, naming whichever value makes it unrunnable.

use std::ops::Range;

use nalgebra::Vector3;
use toml::Spanned;

use super::control::IntegratorFrom;
use super::error::{LimitError, Origin, ScenarioError};
use super::format::{FileInitial, FileRotors, FileScenario, FileSchedulePoint, FileVehicle};
use super::limits::{self, Bound};
use super::values::{Array, List, Number, quote};
use super::{Overrides, Scenario, keys, text};
use crate::sim::rotors::SchedulePoint;
use crate::sim::{Integrator, RotorCommand, State, VehicleParams, WorldSpec, run::RunSpec, so3};

/// Longest message of the TOML parser passed on, characters (an unknown
/// key is quoted in it, and a key can be megabytes long).
const MAX_MESSAGE_CHARS: usize = 400;

/// Reads and checks scenario text. `path` names it in errors.
pub(super) struct Reader<'a> {
    path: &'a str,
    text: &'a str,
}

impl<'a> Reader<'a> {
    pub(super) fn new(path: &'a str, text: &'a str) -> Self {
        Reader { path, text }
    }

    /// 1-based line and column of byte `offset`.
    pub(super) fn position(&self, offset: usize) -> (usize, usize) {
        line_column(self.text, offset)
    }

    fn origin(&self, span: Option<Range<usize>>) -> Origin {
        Origin::File {
            path: self.path.to_string(),
            position: span.map(|s| line_column(self.text, s.start)),
        }
    }

    pub(super) fn invalid(
        &self,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin(span),
            message: message.into(),
        }
    }

    /// `result` for field `field` at `span`.
    pub(super) fn at<T>(
        &self,
        span: Range<usize>,
        field: &str,
        result: Result<T, LimitError>,
    ) -> Result<T, ScenarioError> {
        result.map_err(|problem| ScenarioError::Field {
            origin: self.origin(Some(span)),
            field: field.to_string(),
            problem: Box::new(problem),
        })
    }

    pub(super) fn scalar(
        &self,
        value: &Spanned<Number>,
        field: &str,
        bound: &Bound,
    ) -> Result<f64, ScenarioError> {
        let v = value.get_ref().0;
        self.at(value.span(), field, bound.check(v).map(|()| v))
    }

    pub(super) fn vector<const N: usize>(
        &self,
        value: &Spanned<Array<Number, N>>,
        field: &str,
        bound: &Bound,
        label: &'static str,
    ) -> Result<[f64; N], ScenarioError> {
        let v = value.get_ref().values();
        self.at(value.span(), field, bound.check_all(&v, label).map(|()| v))
    }

    pub(super) fn read(
        &self,
        fallback_name: &str,
        overrides: &Overrides,
    ) -> Result<Scenario, ScenarioError> {
        let file: FileScenario = toml::from_str(self.text).map_err(|e| {
            let message = capped(&compact_numbers(e.message().trim_end()));
            let tables_only = message.starts_with("missing field");
            let field = e
                .span()
                .and_then(|s| keys::field_at(self.text, &s, tables_only));
            match (field, e.span()) {
                (Some(f), span) => self.invalid(span, format!("`{}`: {message}", capped(&f))),
                // The parser names no key in this one.
                (None, Some(span)) if message == "duplicate key" => {
                    let key = self.text.get(span.clone()).unwrap_or_default();
                    self.invalid(Some(span), format!("duplicate key `{}`", capped(key)))
                }
                (None, span) => self.invalid(span, message),
            }
        })?;

        let name = match &file.name {
            Some(n) => {
                let v = n.get_ref();
                self.at(n.span(), "name", text::name(v).map(|()| v.clone()))?
            }
            None => text::name_from_stem(fallback_name),
        };
        let description = match &file.description {
            Some(d) => {
                let v = d.get_ref();
                self.at(
                    d.span(),
                    "description",
                    text::description(v).map(|()| v.clone()),
                )?
            }
            None => String::new(),
        };
        let mut duration = self.scalar(&file.duration, "duration", &limits::DURATION)?;
        let mut dt = match &file.dt {
            Some(v) => self.scalar(v, "dt", &limits::DT)?,
            None => limits::DEFAULT_DT,
        };
        let mut fps = match &file.fps {
            Some(v) => self.at(v.span(), "fps", limits::fps(v.get_ref().0))?,
            None => limits::DEFAULT_FPS,
        };
        let mut integrator = match &file.integrator {
            Some(v) => v
                .get_ref()
                .parse::<Integrator>()
                .map_err(|_| self.unknown_integrator(v))?,
            None => Integrator::default(),
        };
        let params = self.vehicle(file.vehicle.as_ref())?;
        let initial = self.initial(file.initial.as_ref())?;
        let rotors = self.rotors(file.rotors.as_ref().map(Spanned::get_ref))?;

        if let Some(v) = overrides.duration {
            duration = from_flag(
                "--duration",
                "duration",
                limits::DURATION.check(v).map(|()| v),
            )?;
        }
        if let Some(v) = overrides.dt {
            dt = from_flag("--dt", "dt", limits::DT.check(v).map(|()| v))?;
        }
        if let Some(v) = overrides.fps {
            fps = from_flag("--fps", "fps", limits::fps(v))?;
        }
        if let Some(v) = overrides.integrator {
            integrator = v;
        }
        let integrator_from = match overrides.integrator {
            Some(_) => IntegratorFrom::Flag,
            None => IntegratorFrom::File(file.integrator.as_ref()),
        };
        let controller = self.closed_loop(&file, &params, integrator, integrator_from, duration)?;
        let spec = RunSpec {
            params,
            initial,
            rotors,
            integrator,
            duration,
            dt,
            fps,
            controller,
        };
        // The whole run, blamed on the controller's rate where that is
        // what makes it too long, else on the value the user gave last.
        let whole = limits::run_length(&spec, overrides.allow_long_run);
        self.check_rate_grid(&file, &spec, overrides, &whole)?;
        match (overrides.dt, overrides.duration, &file.dt) {
            (Some(_), _, _) => from_flag("--dt", "dt", whole)?,
            (None, Some(_), _) => from_flag("--duration", "duration", whole)?,
            (None, None, Some(v)) => self.at(v.span(), "dt", whole)?,
            (None, None, None) => self.at(file.duration.span(), "duration", whole)?,
        }
        Ok(Scenario {
            name,
            description,
            world: WorldSpec::single("drone", spec),
        })
    }

    /// The integrator's own message quotes all it was given; this one
    /// quotes a bounded piece.
    fn unknown_integrator(&self, given: &Spanned<String>) -> ScenarioError {
        let names: Vec<&str> = Integrator::ALL.iter().map(|i| i.name()).collect();
        self.invalid(
            Some(given.span()),
            format!(
                "`integrator`: unknown integrator {}; expected one of: {}",
                quote(given.get_ref()),
                names.join(", ")
            ),
        )
    }

    fn vehicle(&self, file: Option<&FileVehicle>) -> Result<VehicleParams, ScenarioError> {
        let mut p = VehicleParams::default();
        let Some(v) = file else { return Ok(p) };
        let scalars = [
            (&v.mass, "mass", &mut p.mass, &limits::MASS),
            (
                &v.arm_length,
                "arm_length",
                &mut p.arm_length,
                &limits::ARM_LENGTH,
            ),
            (
                &v.thrust_coefficient,
                "thrust_coefficient",
                &mut p.thrust_coefficient,
                &limits::THRUST_COEFFICIENT,
            ),
            (
                &v.moment_coefficient,
                "moment_coefficient",
                &mut p.moment_coefficient,
                &limits::MOMENT_COEFFICIENT,
            ),
            (&v.gravity, "gravity", &mut p.gravity, &limits::GRAVITY),
        ];
        for (value, name, slot, bound) in scalars {
            if let Some(value) = value {
                *slot = self.scalar(value, &format!("vehicle.{name}"), bound)?;
            }
        }
        if let Some(j) = &v.inertia {
            p.inertia = self.at(
                j.span(),
                "vehicle.inertia",
                limits::inertia(j.get_ref().values()).map(|()| j.get_ref().values()),
            )?;
        }
        Ok(p)
    }

    fn initial(&self, file: Option<&FileInitial>) -> Result<State, ScenarioError> {
        let mut s = State::at_rest();
        let Some(i) = file else { return Ok(s) };
        let vectors = [
            (
                &i.position,
                "initial.position",
                &mut s.position,
                &limits::POSITION,
            ),
            (
                &i.velocity,
                "initial.velocity",
                &mut s.velocity,
                &limits::VELOCITY,
            ),
            (
                &i.angular_velocity,
                "initial.angular_velocity",
                &mut s.body_rate,
                &limits::ANGULAR_VELOCITY,
            ),
        ];
        for (value, name, slot, bound) in vectors {
            if let Some(value) = value {
                *slot = Vector3::from(self.vector(value, name, bound, "entry ")?);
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
                let rows = r.get_ref().0.map(|row| row.values());
                s.rotation =
                    self.at(r.span(), "initial.rotation", limits::proper_rotation(&rows))?;
            }
            (None, Some(e)) => {
                let [roll, pitch, yaw] =
                    self.vector(e, "initial.euler_deg", &limits::EULER_DEG, "entry ")?;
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
            (Some(rpm), None) => Ok(RotorCommand::Constant(self.vector(
                rpm,
                "rotors.rpm",
                &limits::RPM,
                "rotor ",
            )?)),
            (None, Some(schedule)) => self.schedule(schedule),
            (None, None) => Ok(RotorCommand::Constant([0.0; 4])),
        }
    }

    fn schedule(
        &self,
        schedule: &Spanned<List<FileSchedulePoint>>,
    ) -> Result<RotorCommand, ScenarioError> {
        let entries = &schedule.get_ref().0;
        if entries.is_empty() {
            return Err(self.invalid(
                Some(schedule.span()),
                "`rotors.schedule` is empty; expected at least one entry with `t` and `rpm`",
            ));
        }
        if entries.len() > limits::MAX_SCHEDULE_POINTS {
            return Err(self.at(
                schedule.span(),
                "rotors.schedule",
                Err(LimitError::TooMany {
                    count: entries.len(),
                    max: limits::MAX_SCHEDULE_POINTS,
                }),
            )?);
        }
        let mut points = Vec::with_capacity(entries.len());
        for (n, entry) in entries.iter().enumerate() {
            let t = self.scalar(&entry.t, "rotors.schedule.t", &limits::SCHEDULE_T)?;
            if let Some(prev) = points.last().map(|p: &SchedulePoint| p.t)
                && t <= prev
            {
                return Err(self.invalid(
                    Some(entry.t.span()),
                    format!(
                        "`rotors.schedule.t` of entry {} is {} s, not after the previous entry's {} s; entries must be in increasing time",
                        n + 1,
                        limits::Num(t),
                        limits::Num(prev)
                    ),
                ));
            }
            let rpm = self.vector(&entry.rpm, "rotors.schedule.rpm", &limits::RPM, "rotor ")?;
            points.push(SchedulePoint { t, rpm });
        }
        Ok(RotorCommand::Schedule(points))
    }
}

/// `result` for the flag `flag` that overrides `field`.
fn from_flag<T>(
    flag: &'static str,
    field: &str,
    result: Result<T, LimitError>,
) -> Result<T, ScenarioError> {
    result.map_err(|problem| ScenarioError::Field {
        origin: Origin::Flag(flag),
        field: field.to_string(),
        problem: Box::new(problem),
    })
}

/// `message` with every long number it quotes in backticks (serde writes
/// 1e308 as `100000...0`, 309 digits) written as [`limits::Num`] writes it.
fn compact_numbers(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    for (i, piece) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        match piece.parse::<f64>() {
            // Odd pieces are the quoted ones.
            Ok(v) if i % 2 == 1 && piece.len() > 12 => out.push_str(&limits::Num(v).to_string()),
            _ => out.push_str(piece),
        }
    }
    out
}

/// `message` cut to [`MAX_MESSAGE_CHARS`] characters.
fn capped(message: &str) -> String {
    let mut chars = message.chars();
    let head: String = chars.by_ref().take(MAX_MESSAGE_CHARS).collect();
    match chars.count() {
        0 => head,
        more => format!("{head}... ({more} more characters)"),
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
#[path = "file_tests.rs"]
mod tests;
