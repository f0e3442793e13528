//! The `[controller]` and `[reference]` tables: a closed-loop flight, read
//! and checked as strictly as the rest of the file. Default gains come
//! from the `[vehicle]` table (mass and inertia), so they are read after it.

use nalgebra::Vector3;
use toml::Spanned;

use super::Overrides;
use super::error::{LimitError, Origin, ScenarioError};
use super::file::{Flight, Reader};
use super::format::{FileController, FileReference};
use super::limits::{self, Bound, Field, Min};
use super::values::{RateValue, Spread, quote};
use crate::sim::control::mixer::{MixerError, RotorLimits};
use crate::sim::control::motor::MotorLag;
use crate::sim::control::{
    Axes, ClosedLoop, ControlRate, ControllerError, Gain, GainBound, Law, Reference, peak_thrust,
};
use crate::sim::run::RunSpec;
use crate::sim::{Integrator, VehicleParams};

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
    /// The closed loop of `file` (one vehicle's tables), if it has a
    /// `[controller]`, for a vehicle `params` flown with `integrator`.
    pub(super) fn closed_loop(
        &self,
        file: &Flight<'_>,
        params: &VehicleParams,
        integrator: Integrator,
        integrator_from: IntegratorFrom<'_>,
        duration: f64,
    ) -> Result<Option<ClosedLoop>, ScenarioError> {
        let (c, r) = match (file.controller, file.reference) {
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
        if let Some(rotors) = file.rotors {
            let line = self.line(rotors.span().start);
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

    /// Where the run is refused (`whole`) only because the controller's
    /// updates make the step grid finer (`1/lcm(fps, rate)`), the error
    /// names `controller.rate` (or the `[controller]` table, for the
    /// default rate).
    pub(super) fn check_rate_grid(
        &self,
        controller: Option<&Spanned<FileController>>,
        spec: &RunSpec,
        overrides: &Overrides,
        whole: &Result<(), LimitError>,
    ) -> Result<(), ScenarioError> {
        let (Err(problem), Some(c)) = (whole, controller) else {
            return Ok(());
        };
        let open_loop = RunSpec {
            controller: None,
            ..spec.clone()
        };
        if limits::run_length(&open_loop, overrides.allow_long_run).is_err() {
            return Ok(());
        }
        let (span, field) = match &c.get_ref().rate {
            Some(rate) => (rate.span(), "controller.rate".to_string()),
            // The law's own rate where it has one, else the default.
            None => match spec
                .controller
                .as_ref()
                .map_or(ControlRate::DEFAULT, |c| c.rate)
            {
                ControlRate::Hz(hz) => (c.span(), format!("controller.rate (default {hz} Hz)")),
                ControlRate::Continuous => (c.span(), "controller.rate".to_string()),
            },
        };
        self.at(span, &field, Err(problem.clone()))
    }

    /// The `[controller]` table, with a still reference at the origin (the
    /// caller sets the one to follow).
    fn controller(
        &self,
        c: &FileController,
        params: &VehicleParams,
    ) -> Result<ClosedLoop, ScenarioError> {
        let kind = c.kind.get_ref();
        let Some(mut law) = Law::default_named(kind, params) else {
            return Err(self.invalid(
                Some(c.kind.span()),
                format!(
                    "`controller.type`: unknown controller type {}; expected one of: {}",
                    quote(kind),
                    Law::NAMES.join(", ")
                ),
            ));
        };
        let fields = [
            (&c.kx, &limits::KX),
            (&c.kv, &limits::KV),
            (&c.kr, &limits::KR),
            (&c.kw, &limits::KW),
        ];
        for (value, field) in fields {
            let Some(value) = value else { continue };
            let gain = Vector3::from(self.gain(value, field)?);
            let (field, name) = (field.name, field.name.trim_start_matches("controller."));
            if !law.set_gain(name, gain) {
                return Err(self.invalid(
                    Some(value.span()),
                    format!(
                        "`{field}`: the {} controller has no gain {name}; its gains: {}",
                        quote(kind),
                        gain_names(law.gains()).join(", ")
                    ),
                ));
            }
        }
        self.law_keys(&mut law, kind, &c.law_keys)?;
        let rate = self.law_rate(c.rate.as_ref(), law.rate(), kind)?;
        let limits = self.rotor_limits(c)?;
        let motor = match &c.motor_time_constant {
            None => MotorLag::INSTANT,
            Some(given) => {
                let field = &limits::MOTOR_TIME_CONSTANT;
                let tau = self.scalar(given, field)?;
                MotorLag::new(Some(tau)).map_err(|e| {
                    self.invalid(Some(given.span()), format!("`{}`: {e}", field.name))
                })?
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
                let mut within = limits::INITIAL_RPM;
                within.bound = Bound {
                    min: Min::AtLeast(limits.min_rpm),
                    max: limits.max_rpm,
                    unit: "rpm",
                    why: "the rotor limits min_rpm to max_rpm",
                };
                Some(self.vector(rpm, &within)?)
            }
        };
        Ok(ClosedLoop {
            law,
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

    /// The rate of a law named `kind` from `given` (`controller.rate`): a
    /// law that runs at one rate only (`fixed`) gets it by default and
    /// refuses any other; another law defaults to [`ControlRate::DEFAULT`].
    pub(super) fn law_rate(
        &self,
        given: Option<&Spanned<RateValue>>,
        fixed: Option<u32>,
        kind: &str,
    ) -> Result<ControlRate, ScenarioError> {
        let Some(given) = given else {
            return Ok(fixed.map_or(ControlRate::DEFAULT, ControlRate::Hz));
        };
        let rate = self.rate(given)?;
        match fixed {
            Some(hz) if rate != ControlRate::Hz(hz) => Err(self.invalid(
                Some(given.span()),
                format!(
                    "`controller.rate`: the {} controller runs at {hz} Hz only (its main loop, whose ticks its inner loops count); give rate = {hz} or leave it out",
                    quote(kind)
                ),
            )),
            _ => Ok(rate),
        }
    }

    /// Sets the law's own gains and settings from the `[controller]` keys
    /// `keys` (those that are not common to every law nor the geometric
    /// law's): each must be one of the law's, of its shape (one number; or
    /// one number or three for a three-axis one), finite, and within the
    /// law's bound where it has one.
    pub(super) fn law_keys<L: LawKeys>(
        &self,
        law: &mut L,
        kind: &str,
        keys: &[(String, Spanned<toml::Value>)],
    ) -> Result<(), ScenarioError> {
        for (key, value) in keys {
            let field = format!("controller.{key}");
            let span = value.span();
            let Some(gain) = law
                .gains()
                .iter()
                .chain(law.settings())
                .find(|g| g.name == key)
            else {
                let mut known: Vec<&str> = FileController::COMMON.to_vec();
                known.extend(gain_names(law.gains()));
                known.extend(gain_names(law.settings()));
                return Err(self.invalid(
                    Some(span),
                    format!(
                        "`{field}`: unknown field {} for the {} controller; its fields: {}",
                        quote(key),
                        quote(kind),
                        known.join(", ")
                    ),
                ));
            };
            let expected = match gain.axes {
                Axes::One => "a number",
                Axes::Three => "a number or an array of 3 numbers",
            };
            let wrong = |found: String| {
                self.invalid(
                    Some(span.clone()),
                    format!("`{field}`: expected {expected}, found {found}"),
                )
            };
            let number = |v: &toml::Value| match v {
                toml::Value::Integer(i) => Some(*i as f64),
                toml::Value::Float(f) => Some(*f),
                _ => None,
            };
            let values: Vec<f64> = match value.get_ref() {
                toml::Value::Array(items) => {
                    let numbers: Option<Vec<f64>> = items.iter().map(number).collect();
                    let Some(numbers) = numbers else {
                        return Err(wrong("an array with an entry that is not a number".into()));
                    };
                    match (gain.axes, numbers.len()) {
                        (Axes::Three, 3) => numbers,
                        (_, n) => return Err(wrong(format!("an array of {n} entries"))),
                    }
                }
                other => match number(other) {
                    Some(v) => vec![v],
                    None => return Err(wrong(format!("{} {}", article(other), other.type_str()))),
                },
            };
            let bound = match law.gain_bound(key) {
                Some(b) => Bound {
                    min: Min::AtLeast(b.min),
                    max: b.max,
                    unit: b.unit,
                    why: "the range the controller takes",
                },
                None => Bound {
                    min: Min::AtLeast(f64::MIN),
                    max: f64::MAX,
                    unit: "",
                    why: "the largest number",
                },
            };
            let checked = if values.len() == 1 {
                bound.check(values[0])
            } else {
                bound.check_all(&values, "axis ")
            };
            self.at(span.clone(), &field, checked)?;
            let v = match values[..] {
                [x, y, z] => Vector3::new(x, y, z),
                _ => Vector3::repeat(values[0]),
            };
            if !law.set_gain(key, v) {
                return Err(self.invalid(
                    Some(span),
                    format!("`{field}`: the {} controller did not take it", quote(kind)),
                ));
            }
        }
        Ok(())
    }

    fn gain(&self, value: &Spanned<Spread<3>>, field: &Field) -> Result<[f64; 3], ScenarioError> {
        let gain = *value.get_ref();
        let checked = match gain {
            Spread::All(v) => field.bound.check(v),
            Spread::Each(v) => field.check(&v),
        };
        self.at(value.span(), field.name, checked.map(|()| gain.values()))
    }

    fn rate(&self, rate: &Spanned<RateValue>) -> Result<ControlRate, ScenarioError> {
        match rate.get_ref() {
            RateValue::Whole(v) => {
                let checked = limits::control_rate(*v).map(ControlRate::Hz);
                self.at(rate.span(), limits::CONTROL_RATE.name, checked)
            }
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
        limits.min_rpm = self.or_default(c.min_rpm.as_ref(), &limits::MIN_RPM, limits.min_rpm)?;
        limits.max_rpm = self.or_default(c.max_rpm.as_ref(), &limits::MAX_RPM, limits.max_rpm)?;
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
                    self.line(t.span().start),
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
                significant(peak.thrust_time),
                significant(peak.thrust),
                significant(available),
                limits::Num(max_rpm)
            ),
        ))
    }
}

/// What the reader asks of a law to set its own `[controller]` keys (a
/// trait, so that the tests can give it a law of their own).
pub(super) trait LawKeys {
    /// The law's gains.
    fn gains(&self) -> &'static [Gain];
    /// The settings of the loop around it.
    fn settings(&self) -> &'static [Gain];
    /// What a gain or setting accepts besides a finite value.
    fn gain_bound(&self, name: &str) -> Option<GainBound>;
    /// Sets one; false where the law has none of that name.
    fn set_gain(&mut self, name: &str, value: Vector3<f64>) -> bool;
}

impl LawKeys for Law {
    fn gains(&self) -> &'static [Gain] {
        Law::gains(self)
    }
    fn settings(&self) -> &'static [Gain] {
        Law::settings(self)
    }
    fn gain_bound(&self, name: &str) -> Option<GainBound> {
        Law::gain_bound(self, name)
    }
    fn set_gain(&mut self, name: &str, value: Vector3<f64>) -> bool {
        Law::set_gain(self, name, value)
    }
}

fn gain_names(gains: &[Gain]) -> Vec<&'static str> {
    gains.iter().map(|g| g.name).collect()
}

/// "a" or "an" before a TOML type's name.
fn article(v: &toml::Value) -> &'static str {
    if matches!(v, toml::Value::Integer(_) | toml::Value::Array(_)) {
        "an"
    } else {
        "a"
    }
}

/// `v` to four significant figures (a thrust of 0.59497557695712 N reads
/// 0.5950, one of 2.0003760000000004e7 N reads 2.000e7): a message's
/// figure, not a value to read back.
pub(super) fn significant(v: f64) -> String {
    let magnitude = v.abs();
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    if !(1e-3..1e6).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    let decimals = (3 - magnitude.log10().floor() as i64).clamp(0, 6) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
#[path = "control_tests.rs"]
mod tests;
