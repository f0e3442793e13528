//! The `[controller]` and `[reference]` tables: a closed-loop flight, read
//! and checked as strictly as the rest of the file. Default gains come
//! from the `[vehicle]` table (mass and inertia), so they are read after it.

use std::ops::Range;

use nalgebra::Vector3;
use toml::Spanned;

use super::error::{LimitError, Origin, ScenarioError};
use super::file::Reader;
use super::format::{FileController, FileReference, FileScenario, FileWaypoint};
use super::limits::{self, Bound, Min};
use super::values::{Gain, List, Number, RateValue, Rows, quote};
use crate::sim::control::mixer::{MixerError, RotorLimits};
use crate::sim::control::motor::MotorLag;
use crate::sim::control::{
    ClosedLoop, ControlRate, ControllerError, GeometricGains, Knot, Reference, Spline, SplineError,
    YawLaw, peak_thrust,
};
use crate::sim::{Integrator, VehicleParams};

/// The controller types a `[controller]` table may name.
const CONTROLLERS: [&str; 1] = ["geometric"];

/// The reference types, and the fields each takes besides `type`.
const REFERENCES: [(&str, &[&str]); 5] = [
    ("setpoint", &["position", "yaw_deg"]),
    (
        "circle",
        &["centre", "radius", "period", "altitude", "yaw_deg", "yaw"],
    ),
    (
        "figure-eight",
        &[
            "centre",
            "half_length",
            "half_width",
            "period",
            "altitude",
            "yaw_deg",
            "yaw",
        ],
    ),
    ("waypoints", &["waypoint"]),
    ("samples", &["samples"]),
];

/// Where the integrator of the run was chosen, for the checks that
/// depend on it.
#[derive(Debug, Clone, Copy)]
pub(super) enum IntegratorFrom<'a> {
    /// The file's `integrator` field, if it has one.
    File(Option<&'a Spanned<String>>),
    /// `--integrator`.
    Flag,
}

impl Reader<'_> {
    /// The closed loop of `file`, if it has a `[controller]`, for a
    /// vehicle `params` flown with `integrator`.
    pub(super) fn closed_loop(
        &self,
        file: &FileScenario,
        params: &VehicleParams,
        integrator: Integrator,
        integrator_from: IntegratorFrom<'_>,
        duration: f64,
    ) -> Result<Option<ClosedLoop>, ScenarioError> {
        let (c, r) = match (&file.controller, &file.reference) {
            (None, None) => return Ok(None),
            (Some(c), None) => {
                return Err(self.invalid(
                    Some(c.span()),
                    "`controller`: a `[controller]` needs a `[reference]` table to follow (type = \"setpoint\", \"circle\", \"figure-eight\", ...)",
                ));
            }
            (None, Some(r)) => {
                return Err(self.invalid(
                    Some(r.span()),
                    "`reference`: a `[reference]` is flown by a `[controller]`; add one (type = \"geometric\") or remove the `[reference]`",
                ));
            }
            (Some(c), Some(r)) => (c, r),
        };
        if let Some(rotors) = &file.rotors {
            let (line, _) = self.position(rotors.span().start);
            return Err(self.invalid(
                Some(c.span()),
                format!(
                    "`controller`: give either `[rotors]` (open-loop speeds, line {line}) or `[controller]` (closed loop), not both"
                ),
            ));
        }
        let mut closed = self.controller(c.get_ref(), params)?;
        self.check_continuous(c.get_ref(), &closed, integrator, integrator_from)?;
        closed.mixer(params).map_err(|e| {
            let why = match e {
                ControllerError::Mixer(MixerError::Coefficients { .. }) => format!(
                    "rotors with c_T = {} N/rpm^2 and c_M = {} N m/rpm^2 (`vehicle.thrust_coefficient`, `vehicle.moment_coefficient`) give no thrust or no yaw moment to mix; both must be positive",
                    limits::Num(params.thrust_coefficient),
                    limits::Num(params.moment_coefficient)
                ),
                other => other.to_string(),
            };
            self.invalid(
                Some(c.span()),
                format!("`controller`: the mixer cannot be built for this vehicle: {why}"),
            )
        })?;
        closed.reference = self.reference(r.get_ref())?;
        self.check_thrust(r, &closed, params, duration)?;
        Ok(Some(closed))
    }

    /// The `[controller]` table, with a still reference at the origin (the
    /// caller sets the one to follow).
    fn controller(
        &self,
        c: &FileController,
        params: &VehicleParams,
    ) -> Result<ClosedLoop, ScenarioError> {
        if !CONTROLLERS.contains(&c.kind.get_ref().as_str()) {
            return Err(self.invalid(
                Some(c.kind.span()),
                format!(
                    "`controller.type`: unknown controller type {}; expected one of: {}",
                    quote(c.kind.get_ref()),
                    CONTROLLERS.join(", ")
                ),
            ));
        }
        let mut gains = GeometricGains::default_for(params);
        let fields = [
            (&c.kx, "controller.kx", &limits::KX, &mut gains.kx),
            (&c.kv, "controller.kv", &limits::KV, &mut gains.kv),
            (&c.kr, "controller.kr", &limits::KR, &mut gains.kr),
            (&c.kw, "controller.kw", &limits::KW, &mut gains.kw),
        ];
        for (value, field, bound, slot) in fields {
            if let Some(value) = value {
                *slot = Vector3::from(self.gain(value, field, bound)?);
            }
        }
        let rate = match &c.rate {
            None => ControlRate::DEFAULT,
            Some(rate) => self.rate(rate)?,
        };
        let limits = self.rotor_limits(c)?;
        let motor = match &c.motor_time_constant {
            None => MotorLag::INSTANT,
            Some(given) => {
                let field = "controller.motor_time_constant";
                let tau = self.scalar(given, field, &limits::MOTOR_TIME_CONSTANT)?;
                MotorLag::new(Some(tau))
                    .map_err(|e| self.invalid(Some(given.span()), format!("`{field}`: {e}")))?
            }
        };
        let initial_rpm = match &c.initial_rpm {
            None => None,
            Some(rpm) if motor.time_constant().is_none() => {
                return Err(self.invalid(
                    Some(rpm.span()),
                    "`controller.initial_rpm` is the rotors' speed at t = 0 where they lag; it needs `controller.motor_time_constant` (instant motors start at their first command)",
                ));
            }
            Some(rpm) => {
                let within = Bound {
                    min: Min::AtLeast(limits.min_rpm),
                    max: limits.max_rpm,
                    unit: "rpm",
                    why: "the rotor limits min_rpm to max_rpm",
                };
                Some(self.vector(rpm, "controller.initial_rpm", &within, "rotor ")?)
            }
        };
        Ok(ClosedLoop {
            gains,
            rate,
            limits,
            motor,
            initial_rpm,
            reference: Reference::Setpoint {
                position: Vector3::zeros(),
                yaw: 0.0,
            },
        })
    }

    fn gain(
        &self,
        value: &Spanned<Gain>,
        field: &str,
        bound: &Bound,
    ) -> Result<[f64; 3], ScenarioError> {
        let gain = *value.get_ref();
        let checked = match gain {
            Gain::All(v) => bound.check(v),
            Gain::PerAxis(v) => bound.check_all(&v, "axis "),
        };
        self.at(value.span(), field, checked.map(|()| gain.values()))
    }

    fn rate(&self, rate: &Spanned<RateValue>) -> Result<ControlRate, ScenarioError> {
        match rate.get_ref() {
            RateValue::Whole(v) => self.at(
                rate.span(),
                "controller.rate",
                limits::control_rate(*v).map(ControlRate::Hz),
            ),
            RateValue::Word(w) if w == "continuous" => Ok(ControlRate::Continuous),
            RateValue::Word(w) => Err(self.invalid(
                Some(rate.span()),
                format!(
                    "`controller.rate`: expected a whole number of updates per second from 1 to {} or \"continuous\", found the string {}",
                    limits::MAX_CONTROL_RATE,
                    quote(w)
                ),
            )),
        }
    }

    fn rotor_limits(&self, c: &FileController) -> Result<RotorLimits, ScenarioError> {
        let mut limits = RotorLimits::default();
        if let Some(v) = &c.min_rpm {
            limits.min_rpm = self.scalar(v, "controller.min_rpm", &limits::RPM)?;
        }
        if let Some(v) = &c.max_rpm {
            limits.max_rpm = self.scalar(v, "controller.max_rpm", &limits::RPM)?;
        }
        if limits.min_rpm >= limits.max_rpm {
            let span = c.max_rpm.as_ref().or(c.min_rpm.as_ref()).map(|v| v.span());
            return Err(self.invalid(
                span,
                format!(
                    "`controller.max_rpm` ({} rpm) must be more than `controller.min_rpm` ({} rpm)",
                    limits::Num(limits.max_rpm),
                    limits::Num(limits.min_rpm)
                ),
            ));
        }
        Ok(limits)
    }

    /// A continuous-time law is evaluated at every integrator stage: it
    /// needs instant motors and an integrator that takes a stage's force.
    fn check_continuous(
        &self,
        c: &FileController,
        closed: &ClosedLoop,
        integrator: Integrator,
        integrator_from: IntegratorFrom<'_>,
    ) -> Result<(), ScenarioError> {
        let Some(rate) = c
            .rate
            .as_ref()
            .filter(|_| closed.rate == ControlRate::Continuous)
        else {
            return Ok(());
        };
        if let (Some(tau), Some(t)) = (closed.motor.time_constant(), &c.motor_time_constant) {
            return Err(self.invalid(
                Some(rate.span()),
                format!(
                    "`controller.rate`: a \"continuous\" law needs instant motors, but `controller.motor_time_constant` (line {}) is {} s; give a rate in Hz or remove the motor lag",
                    self.position(t.span().start).0,
                    limits::Num(tau)
                ),
            ));
        }
        if integrator != Integrator::Lgvi {
            return Ok(());
        }
        let message = "a \"continuous\" controller rate cannot be flown with the lgvi integrator (its step holds the torque); use rkmk4 or lie-euler, or give a rate in Hz";
        match integrator_from {
            IntegratorFrom::Flag => Err(ScenarioError::Invalid {
                origin: Origin::Flag("--integrator"),
                message: message.to_string(),
            }),
            IntegratorFrom::File(given) => Err(self.invalid(
                Some(given.map_or(rate.span(), |g| g.span())),
                format!("`integrator`: {message} (`controller.rate` is \"continuous\")"),
            )),
        }
    }

    /// The reference must not need more collective thrust than the rotors
    /// give at full speed, `4 c_T max_rpm^2`, at any time of the run.
    fn check_thrust(
        &self,
        r: &Spanned<FileReference>,
        closed: &ClosedLoop,
        params: &VehicleParams,
        duration: f64,
    ) -> Result<(), ScenarioError> {
        let peak = peak_thrust(&closed.reference, params, duration);
        let max_rpm = closed.limits.max_rpm;
        let available = 4.0 * params.thrust_coefficient * max_rpm * max_rpm;
        // Not `peak.thrust > available`: a NaN thrust is refused too.
        if peak.thrust <= available {
            return Ok(());
        }
        Err(self.invalid(
            Some(r.span()),
            format!(
                "`reference`: at t = {} s the reference needs a collective thrust of {} N (m |g e3 - xdd_d|), more than the {} N the four rotors give at `controller.max_rpm` = {} rpm (4 c_T max_rpm^2); make it slower or gentler, or the vehicle lighter",
                limits::Num(peak.thrust_time),
                limits::Num(peak.thrust),
                limits::Num(available),
                limits::Num(max_rpm)
            ),
        ))
    }

    /// The `[reference]` table.
    fn reference(&self, r: &FileReference) -> Result<Reference, ScenarioError> {
        let kind = r.kind.get_ref().as_str();
        let Some((_, takes)) = REFERENCES.iter().find(|(name, _)| *name == kind) else {
            let names: Vec<&str> = REFERENCES.iter().map(|(n, _)| *n).collect();
            return Err(self.invalid(
                Some(r.kind.span()),
                format!(
                    "`reference.type`: unknown reference type {}; expected one of: {}",
                    quote(kind),
                    names.join(", ")
                ),
            ));
        };
        for (name, span) in given_fields(r) {
            if !takes.contains(&name) {
                return Err(self.invalid(
                    Some(span),
                    format!(
                        "`reference.{name}` is not a field of a {kind} reference; it takes: {}",
                        takes.join(", ")
                    ),
                ));
            }
        }
        let fixed_yaw = match &r.yaw_deg {
            Some(y) => self
                .scalar(y, "reference.yaw_deg", &limits::EULER_DEG)?
                .to_radians(),
            None => 0.0,
        };
        match kind {
            "setpoint" => {
                let position = self.required(&r.position, "position", kind, &r.kind)?;
                Ok(Reference::Setpoint {
                    position: Vector3::from(self.vector(
                        position,
                        "reference.position",
                        &limits::POSITION,
                        "entry ",
                    )?),
                    yaw: fixed_yaw,
                })
            }
            "circle" => Ok(Reference::Circle {
                centre: self.centre(r)?,
                radius: self.size(r, &r.radius, "radius")?,
                period: self.period(r)?,
                z: -self.altitude(r)?,
                yaw: self.yaw_law(r, fixed_yaw)?,
            }),
            "waypoints" => {
                let list = self.required(&r.waypoint, "waypoint", kind, &r.kind)?;
                self.spline(list.span(), "reference.waypoint", &self.waypoints(list)?)
            }
            "samples" => {
                let rows = self.required(&r.samples, "samples", kind, &r.kind)?;
                self.spline(rows.span(), "reference.samples", &self.samples(rows)?)
            }
            _ => Ok(Reference::FigureEight {
                centre: self.centre(r)?,
                half_length: self.size(r, &r.half_length, "half_length")?,
                half_width: self.size(r, &r.half_width, "half_width")?,
                period: self.period(r)?,
                z: -self.altitude(r)?,
                yaw: self.yaw_law(r, fixed_yaw)?,
            }),
        }
    }

    fn knot_count(
        &self,
        span: Range<usize>,
        field: &str,
        count: usize,
    ) -> Result<(), ScenarioError> {
        if count < limits::MIN_KNOTS {
            return Err(self.invalid(
                Some(span),
                format!(
                    "`{field}` has {count} entries; a path needs at least {} (the start and the end)",
                    limits::MIN_KNOTS
                ),
            ));
        }
        if count > limits::MAX_KNOTS {
            return self.at(
                span,
                field,
                Err(LimitError::TooMany {
                    count,
                    max: limits::MAX_KNOTS,
                }),
            );
        }
        Ok(())
    }

    /// `t` of entry `n` (from 0) after the previous knot's, or an error at `span`.
    fn increasing(
        &self,
        knots: &[Knot],
        t: f64,
        n: usize,
        span: Range<usize>,
        field: &str,
    ) -> Result<(), ScenarioError> {
        match knots.last() {
            Some(prev) if t <= prev.t => Err(self.invalid(
                Some(span),
                format!(
                    "`{field}` entry {}: t = {} s is not after the previous entry's {} s; entries must be in increasing time",
                    n + 1,
                    limits::Num(t),
                    limits::Num(prev.t)
                ),
            )),
            _ => Ok(()),
        }
    }

    fn waypoints(&self, list: &Spanned<List<FileWaypoint>>) -> Result<Vec<Knot>, ScenarioError> {
        let entries = &list.get_ref().0;
        self.knot_count(list.span(), "reference.waypoint", entries.len())?;
        let mut knots = Vec::with_capacity(entries.len());
        for (n, w) in entries.iter().enumerate() {
            let t = self.scalar(&w.t, "reference.waypoint.t", &limits::KNOT_T)?;
            self.increasing(&knots, t, n, w.t.span(), "reference.waypoint")?;
            let position = self.vector(
                &w.position,
                "reference.waypoint.position",
                &limits::POSITION,
                "entry ",
            )?;
            let yaw = match &w.yaw_deg {
                Some(y) => self.scalar(y, "reference.waypoint.yaw_deg", &limits::EULER_DEG)?,
                None => 0.0,
            };
            knots.push(Knot {
                t,
                position: Vector3::from(position),
                yaw: yaw.to_radians(),
            });
        }
        Ok(knots)
    }

    fn samples(&self, rows: &Spanned<Rows<5>>) -> Result<Vec<Knot>, ScenarioError> {
        let entries = &rows.get_ref().0;
        let field = "reference.samples";
        self.knot_count(rows.span(), field, entries.len())?;
        let mut knots = Vec::with_capacity(entries.len());
        for (n, row) in entries.iter().enumerate() {
            let [t, north, east, down, yaw] = row.get_ref().values();
            let bounds = [
                &limits::KNOT_T,
                &limits::POSITION,
                &limits::POSITION,
                &limits::POSITION,
                &limits::EULER_DEG,
            ];
            for (column, (v, bound)) in [t, north, east, down, yaw].iter().zip(bounds).enumerate() {
                let checked = bound.check(*v).map_err(|problem| LimitError::Entry {
                    label: "row ",
                    entry: n + 1,
                    problem: Box::new(LimitError::Entry {
                        label: "column ",
                        entry: column + 1,
                        problem: Box::new(problem),
                    }),
                });
                self.at(row.span(), field, checked)?;
            }
            self.increasing(&knots, t, n, row.span(), field)?;
            knots.push(Knot {
                t,
                position: Vector3::new(north, east, down),
                yaw: yaw.to_radians(),
            });
        }
        Ok(knots)
    }

    /// The spline through `knots` (counted, bounded and increasing).
    fn spline(
        &self,
        span: Range<usize>,
        field: &str,
        knots: &[Knot],
    ) -> Result<Reference, ScenarioError> {
        Spline::through(knots).map(Reference::Spline).map_err(|e| {
            let message = match e {
                SplineError::Overflow { index } => format!(
                    "`{field}`: the leg from entry {} to entry {} is too short for its change in position or yaw (its derivatives overflow)",
                    index + 1,
                    index + 2
                ),
                other => format!("`{field}`: {other}"),
            };
            self.invalid(Some(span), message)
        })
    }

    /// `value`, or an error at the reference's `type` saying it is needed.
    fn required<'v, T>(
        &self,
        value: &'v Option<T>,
        name: &str,
        kind: &str,
        at: &Spanned<String>,
    ) -> Result<&'v T, ScenarioError> {
        value.as_ref().ok_or_else(|| {
            self.invalid(
                Some(at.span()),
                format!("`reference.{name}` is missing: a {kind} reference needs it"),
            )
        })
    }

    fn centre(&self, r: &FileReference) -> Result<[f64; 2], ScenarioError> {
        match &r.centre {
            Some(c) => self.vector(c, "reference.centre", &limits::POSITION, "entry "),
            None => Ok([0.0; 2]),
        }
    }

    fn size(
        &self,
        r: &FileReference,
        value: &Option<Spanned<Number>>,
        name: &str,
    ) -> Result<f64, ScenarioError> {
        let value = self.required(value, name, r.kind.get_ref(), &r.kind)?;
        self.scalar(value, &format!("reference.{name}"), &limits::REFERENCE_SIZE)
    }

    fn period(&self, r: &FileReference) -> Result<f64, ScenarioError> {
        let value = self.required(&r.period, "period", r.kind.get_ref(), &r.kind)?;
        self.scalar(value, "reference.period", &limits::PERIOD)
    }

    fn altitude(&self, r: &FileReference) -> Result<f64, ScenarioError> {
        let value = self.required(&r.altitude, "altitude", r.kind.get_ref(), &r.kind)?;
        self.scalar(value, "reference.altitude", &limits::POSITION)
    }

    fn yaw_law(&self, r: &FileReference, fixed: f64) -> Result<YawLaw, ScenarioError> {
        match (&r.yaw, &r.yaw_deg) {
            (Some(y), Some(_)) => Err(self.invalid(
                Some(y.span()),
                "give either `reference.yaw` (\"tangent\") or `reference.yaw_deg` (a fixed heading), not both",
            )),
            (Some(y), None) if y.get_ref() == "tangent" => Ok(YawLaw::Tangent),
            (Some(y), None) => Err(self.invalid(
                Some(y.span()),
                format!(
                    "`reference.yaw`: expected \"tangent\" (the nose along the path; or give `yaw_deg` for a fixed heading), found the string {}",
                    quote(y.get_ref())
                ),
            )),
            (None, _) => Ok(YawLaw::Fixed(fixed)),
        }
    }
}

/// The optional fields `r` gives, each with its span.
fn given_fields(r: &FileReference) -> Vec<(&'static str, Range<usize>)> {
    let spans = [
        ("position", r.position.as_ref().map(Spanned::span)),
        ("yaw_deg", r.yaw_deg.as_ref().map(Spanned::span)),
        ("yaw", r.yaw.as_ref().map(Spanned::span)),
        ("centre", r.centre.as_ref().map(Spanned::span)),
        ("radius", r.radius.as_ref().map(Spanned::span)),
        ("half_length", r.half_length.as_ref().map(Spanned::span)),
        ("half_width", r.half_width.as_ref().map(Spanned::span)),
        ("period", r.period.as_ref().map(Spanned::span)),
        ("altitude", r.altitude.as_ref().map(Spanned::span)),
        ("waypoint", r.waypoint.as_ref().map(Spanned::span)),
        ("samples", r.samples.as_ref().map(Spanned::span)),
    ];
    spans
        .into_iter()
        .filter_map(|(name, span)| span.map(|s| (name, s)))
        .collect()
}
