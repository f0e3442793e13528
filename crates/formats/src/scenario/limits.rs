//! What a valid scenario value is: each number field of the file
//! declared once ([`FIELDS`]: its name, shape, bound, unit and reason),
//! checked both in scenario files and in the command-line flags that
//! override them. The table of bounds in docs/scenario-format.md is
//! [`FIELDS`] (a test keeps it so), and the fuzz test takes its keys from it.
//!
//! Every check returns a [`LimitError`], the end of a sentence that starts
//! with the field's name ("`vehicle.mass` must be greater than zero, got 0").

use nalgebra::Matrix3;

pub use super::error::{LimitError, Num};
use crate::sim::RotorCommand;
use crate::sim::environment::relaxed::MAX_RATIO;
use crate::sim::run::RunSpec;
use Min::{AtLeast, Positive};
use Shape::{Each, One, Whole};

mod environment;
mod frames;
mod world;
pub use environment::*;
pub use frames::{WHOLE_FRAMES_TOLERANCE, whole_frames};
pub use world::{
    DEFAULT_LOAD_RADIUS, MAX_CABLE_MODE_STEP, MAX_CABLES_PER_RIG, MIN_LOAD_DISTANCE,
    STRETCH_TOLERANCE, body_steps, world_length,
};

/// Default integration step, s.
pub const DEFAULT_DT: f64 = 0.001;
/// Default output samples per second.
pub const DEFAULT_FPS: u32 = 60;
/// Largest output rate accepted, samples per second.
pub const MAX_FPS: i64 = 10_000;
/// How far from orthonormal a given initial rotation may be, `max |R^T R - I|`.
pub const ROTATION_TOLERANCE: f64 = 1e-6;
/// Most integration steps a run may take unless the user says they mean it
/// (`Overrides::allow_long_run`): over half an hour of stepping at the
/// ~5e6 steps/s of a run on one core.
pub const MAX_STEPS: f64 = 1e10;

/// Largest ground-effect thrust factor `T_IGE / T_OGE` a clipping height
/// may allow (at the clip): measured ground effect stays under 2; the
/// default clips give 1.27 (gym) and 1.33 (Cheeseman & Bennett).
pub const MAX_GROUND_EFFECT_FACTOR: f64 = 4.0;
/// Longest scenario file read, bytes.
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// Most points in a rotor schedule.
pub const MAX_SCHEDULE_POINTS: usize = 100_000;
/// Largest controller rate, updates per second (the output rate's bound).
pub const MAX_CONTROL_RATE: i64 = 10_000;
/// Fewest waypoints or samples a spline reference is given.
pub const MIN_KNOTS: usize = 2;
/// Most waypoints or samples a spline reference is given.
pub const MAX_KNOTS: usize = crate::sim::control::MAX_KNOTS;

/// The lowest value a field accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Min {
    /// Greater than zero, with no smallest value.
    Positive,
    /// At least this (inclusive).
    AtLeast(f64),
}

/// The values one field accepts, with the unit its messages give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Lowest value.
    pub min: Min,
    /// Highest value, inclusive.
    pub max: f64,
    /// Unit, as printed after a number ("m/s").
    pub unit: &'static str,
    /// Why the limit is there, as printed after it.
    pub why: &'static str,
}

impl Bound {
    /// True when `v` is accepted.
    pub fn contains(&self, v: f64) -> bool {
        self.check(v).is_ok()
    }

    /// Check one value.
    pub fn check(&self, v: f64) -> Result<(), LimitError> {
        if !v.is_finite() {
            return Err(LimitError::NotFinite(v));
        }
        let (unit, why) = (self.unit, self.why);
        match self.min {
            Min::Positive if v <= 0.0 => return Err(LimitError::NotPositive(v)),
            Min::AtLeast(m) if v < m && m == 0.0 => return Err(LimitError::Negative(v)),
            Min::AtLeast(m) if v < m && m > 0.0 && v <= 0.0 => {
                return Err(LimitError::NotPositive(v));
            }
            Min::AtLeast(min) if v < min => {
                return Err(LimitError::TooSmall {
                    value: v,
                    min,
                    unit,
                    why,
                });
            }
            _ => {}
        }
        if v > self.max {
            return Err(LimitError::TooLarge {
                value: v,
                max: self.max,
                unit,
                why,
            });
        }
        Ok(())
    }

    /// Check every entry of an array, naming the first bad one as
    /// `label` and its 1-based index.
    pub fn check_all(&self, v: &[f64], label: &'static str) -> Result<(), LimitError> {
        in_entries(v, label, |x| self.check(*x))
    }
}

/// How many numbers a field holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// One number.
    One,
    /// An array, each entry within the bound; messages name a bad entry
    /// with this label and its 1-based index ("entry 2", "J3").
    Each(&'static str),
    /// One whole number.
    Whole,
}

/// One number field of the scenario file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// Its dotted name, as messages give it (`initial.position`); a
    /// `[[vehicle]]`'s own tables name theirs `vehicle.<name>`.
    pub name: &'static str,
    /// How many numbers it holds.
    pub shape: Shape,
    /// The values each of its numbers accepts, with unit and reason.
    pub bound: Bound,
}

impl Field {
    /// Check `v`, its numbers as the shape says.
    pub fn check(&self, v: &[f64]) -> Result<(), LimitError> {
        match self.shape {
            Each(label) => self.bound.check_all(v, label),
            One | Whole => v.iter().try_for_each(|x| self.bound.check(*x)),
        }
    }
}

fn in_entries<T>(
    v: &[T],
    label: &'static str,
    check: impl Fn(&T) -> Result<(), LimitError>,
) -> Result<(), LimitError> {
    for (i, x) in v.iter().enumerate() {
        check(x).map_err(|e| LimitError::Entry {
            label,
            entry: i + 1,
            problem: Box::new(e),
        })?;
    }
    Ok(())
}

/// Declares each number field of the scenario file as a [`Field`]
/// constant, and [`FIELDS`], every one of them in order.
macro_rules! fields {
    ($($(#[$doc:meta])* $id:ident: $name:literal, $shape:expr, [$($bound:tt)*];)*) => {
        $($(#[$doc])* pub const $id: Field = Field {
            name: $name,
            shape: $shape,
            bound: bound!($($bound)*),
        };)*
        /// Every number field of the scenario file, in the order of the
        /// table of bounds in docs/scenario-format.md.
        pub const FIELDS: &[Field] = &[$($id),*];
    };
}

/// A field's bound: `as OTHER` (another field's), or its own lowest
/// value, highest value, unit and reason.
macro_rules! bound {
    (as $other:ident) => {
        $other.bound
    };
    ($min:expr, $max:expr, $unit:literal, $why:literal) => {
        Bound {
            min: $min,
            max: $max,
            unit: $unit,
            why: $why,
        }
    };
}

fields! {
    DURATION: "duration", One, [Positive, 86_400.0, "s", "one day"];
    DT: "dt", One, [Positive, 1.0, "s", "a step longer than a second resolves no motion of a drone"];
    FPS: "fps", Whole, [AtLeast(1.0), MAX_FPS as f64, "Hz", "a sample every tenth of a millisecond"];
    /// From a gram-scale flapping robot to a heavy-lift helicopter.
    MASS: "vehicle.mass", One, [AtLeast(1e-6), 1e5, "kg", "from a milligram to a hundred tonnes"];
    /// Centre of mass to each rotor axis.
    ARM_LENGTH: "vehicle.arm_length", One,
        [AtLeast(1e-4), 100.0, "m", "from a tenth of a millimetre to a hundred metres"];
    /// Each principal moment of inertia (and the triangle inequality, [`inertia`]).
    INERTIA: "vehicle.inertia", Each("J"),
        [AtLeast(1e-12), 1e7, "kg m^2", "a milligram at a millimetre to a hundred tonnes at ten metres"];
    /// Thrust per rpm squared (the Crazyflie's is 3.2e-10).
    THRUST_COEFFICIENT: "vehicle.thrust_coefficient", One,
        [AtLeast(0.0), 1e-3, "N/rpm^2", "a thousand times a heavy-lift rotor's"];
    /// Reaction moment per rpm squared (the Crazyflie's is 7.9e-12).
    MOMENT_COEFFICIENT: "vehicle.moment_coefficient", One,
        [AtLeast(0.0), 1e-3, "N m/rpm^2", "a thousand times a heavy-lift rotor's"];
    /// The Sun's surface has 274.
    GRAVITY: "vehicle.gravity", One,
        [AtLeast(0.0), 1e3, "m/s^2", "more than three times the Sun's surface gravity"];
    POSITION: "initial.position", Each("entry "),
        [AtLeast(-1e6), 1e6, "m", "a thousand kilometres from the origin"];
    VELOCITY: "initial.velocity", Each("entry "),
        [AtLeast(-1e4), 1e4, "m/s", "faster than an orbiting satellite"];
    ANGULAR_VELOCITY: "initial.angular_velocity", Each("entry "),
        [AtLeast(-1e4), 1e4, "rad/s", "about 95,000 rpm of tumbling"];
    EULER_DEG: "initial.euler_deg", Each("entry "), [AtLeast(-1e4), 1e4, "deg", "about 28 turns"];
    /// Orthonormal rows have entries within [-1, 1]; [`proper_rotation`]
    /// does the rest.
    ROTATION_ENTRY: "initial.rotation", Each("entry "),
        [AtLeast(-2.0), 2.0, "", "an orthonormal matrix has no entry beyond 1"];
    /// A Crazyflie reaches 21,666 rpm.
    RPM: "rotors.rpm", Each("rotor "), [AtLeast(0.0), 1e6, "rpm", "ten times the fastest small motor"];
    SCHEDULE_T: "rotors.schedule.t", One, [AtLeast(0.0), DURATION.bound.max, "s", "the longest run"];
    SCHEDULE_RPM: "rotors.schedule.rpm", Each("rotor "), [as RPM];
    /// Or "continuous" ([`control_rate`]).
    CONTROL_RATE: "controller.rate", Whole,
        [AtLeast(1.0), MAX_CONTROL_RATE as f64, "Hz", "the output rate's bound"];
    /// Position gain kx; the default `m (6.5, 6.5, 15)` is 1.5e6 N/m for
    /// the heaviest vehicle accepted (1e5 kg).
    KX: "controller.kx", Each("axis "),
        [Positive, 1e9, "N/m", "over 600 times the default gain of the heaviest vehicle accepted"];
    /// Velocity gain kv (default `m (4, 4, 9)`, at most 9e5).
    KV: "controller.kv", Each("axis "),
        [Positive, 1e9, "N s/m", "over 1000 times the default gain of the heaviest vehicle accepted"];
    /// Attitude gain kR (default `544 J`, at most 5.44e9).
    KR: "controller.kr", Each("axis "),
        [Positive, 1e12, "N m", "over 180 times the default gain of the largest inertia accepted"];
    /// Body-rate gain kW (default `46.64 J`, at most 4.7e8).
    KW: "controller.kw", Each("axis "),
        [Positive, 1e12, "N m s", "over 2000 times the default gain of the largest inertia accepted"];
    MIN_RPM: "controller.min_rpm", One, [as RPM];
    MAX_RPM: "controller.max_rpm", One, [as RPM];
    /// Motor time constant tau (a Crazyflie's is 0.03 to 0.07 s).
    MOTOR_TIME_CONSTANT: "controller.motor_time_constant", One,
        [Positive, 10.0, "s", "a rotor that takes longer than that to spin up cannot fly"];
    /// Within `min_rpm` to `max_rpm` besides (checked where it is read).
    INITIAL_RPM: "controller.initial_rpm", Each("rotor "), [as RPM];
    REFERENCE_POSITION: "reference.position", Each("entry "), [as POSITION];
    YAW_DEG: "reference.yaw_deg", One, [as EULER_DEG];
    CENTRE: "reference.centre", Each("entry "), [as POSITION];
    /// A circle's radius.
    RADIUS: "reference.radius", One, [Positive, 1e4, "m", "ten kilometres"];
    /// A figure eight's half length.
    HALF_LENGTH: "reference.half_length", One, [as RADIUS];
    HALF_WIDTH: "reference.half_width", One, [as RADIUS];
    PERIOD: "reference.period", One,
        [AtLeast(1e-3), DURATION.bound.max, "s", "from a millisecond to the longest run"];
    ALTITUDE: "reference.altitude", One, [as POSITION];
    /// A waypoint's time, and a sample's (its first column).
    KNOT_T: "reference.waypoint.t", One, [as SCHEDULE_T];
    /// A waypoint's position, and a sample's (its columns 2 to 4).
    WAYPOINT_POSITION: "reference.waypoint.position", Each("entry "), [as POSITION];
    /// A waypoint's yaw, and a sample's (its last column).
    WAYPOINT_YAW_DEG: "reference.waypoint.yaw_deg", One, [as EULER_DEG];
    LOAD_MASS: "load.mass", One, [as MASS];
    /// Drawn only: the physics takes a load as a point.
    LOAD_RADIUS: "load.radius", One,
        [AtLeast(1e-4), 100.0, "m", "from a tenth of a millimetre to a hundred metres, as an arm"];
    LOAD_POSITION: "load.position", Each("entry "), [as POSITION];
    LOAD_VELOCITY: "load.velocity", Each("entry "), [as VELOCITY];
    /// A cable's rest length.
    CABLE_LENGTH: "cable.length", One, [AtLeast(1e-3), 1e3, "m", "from a millimetre to a kilometre"];
    /// An elastic cable's stiffness k (and its step check, [`MAX_CABLE_MODE_STEP`]).
    STIFFNESS: "cable.stiffness", One,
        [Positive, 1e9, "N/m", "a steel rod's, a centimetre thick and a metre long, is 1e7"];
    /// An elastic cable's damping c.
    DAMPING: "cable.damping", One,
        [AtLeast(0.0), 1e6, "N s/m", "past any rope or rod a drone carries"];
    /// z of the ground plane, NED.
    GROUND_HEIGHT: "ground.height", One, [as POSITION];
    /// Contact stiffness k per contact point (the Crazyflie default is
    /// 662 N/m), and the step check of [`MAX_CONTACT_MODE_STEP`].
    CONTACT_STIFFNESS: "ground.stiffness", One, [Positive, 1e9, "N/m",
        "as a cable's: a steel rod's, a centimetre thick and a metre long, is 1e7"];
    /// Contact damping c per contact point (default 2.114).
    CONTACT_DAMPING: "ground.damping", One, [AtLeast(0.0), 1e6, "N s/m", "as a cable's"];
    /// Coulomb friction coefficient mu (default 0.5).
    CONTACT_FRICTION: "ground.friction", One,
        [AtLeast(0.0), 10.0, "", "rubber on dry concrete is about 1"];
    /// Slip speed below which friction is viscous (default 0.01).
    CONTACT_SLIP_SPEED: "ground.slip_speed", One, [AtLeast(1e-6), 10.0, "m/s",
        "from a micrometre a second, where the slip chatters at any step, to a fast slide"];
    /// C of the gym law (11.37 for the Crazyflie).
    GROUND_EFFECT_COEFFICIENT: "ground_effect.coefficient", One,
        [Positive, 1e3, "", "a hundred times the Crazyflie's fitted 11.37"];
    /// 0.0231 m for the Crazyflie.
    ROTOR_RADIUS: "ground_effect.rotor_radius", One, [as ARM_LENGTH];
    /// Above r/4 for Cheeseman-Bennett besides, checked with the radius, and
    /// [`MAX_GROUND_EFFECT_FACTOR`] at the clip.
    CLIP_HEIGHT: "ground_effect.clip_height", One,
        [Positive, 100.0, "m", "as vehicle.arm_length: the effect is gone a few radii up"];
    /// Rotor drag kd (RotorPy's Crazyflie: about 1e-6).
    ROTOR_DRAG: "drag.rotor_inplane", One,
        [AtLeast(0.0), 1e-2, "N s/(m rad)", "ten thousand times the Crazyflie's"];
    /// Rotor drag kz.
    ROTOR_AXIAL_DRAG: "drag.rotor_axial", One, [as ROTOR_DRAG];
    BODY_LINEAR_DRAG: "drag.body_linear", Each("axis "),
        [AtLeast(0.0), 1e6, "N s/m", "a hundred-tonne body stopped in a tenth of a second"];
    BODY_QUADRATIC_DRAG: "drag.body_quadratic", Each("axis "),
        [AtLeast(0.0), 1e6, "N s^2/m^2", "a flat plate of some million square metres in air"];
    /// The mean wind, NED.
    WIND: "wind.velocity", Each("entry "),
        [AtLeast(-300.0), 300.0, "m/s", "past the fastest gust measured, 113 m/s"];
    WIND_T: "wind.point.t", One, [as SCHEDULE_T];
    WIND_POINT_VELOCITY: "wind.point.velocity", Each("entry "), [as WIND];
    /// MIL-F-8785C's wind speed at 20 ft (severe: 45 kt, 23 m/s).
    W20: "wind.turbulence.w20", One,
        [AtLeast(0.0), 100.0, "m/s", "over four times the standard's severe 45 kt"];
    /// Dryden scale lengths (MIL-F-8785C: 3 m to 533 m at low altitude).
    SCALE_LENGTH: "wind.turbulence.scale_lengths", Each("axis "),
        [AtLeast(1e-3), 1e5, "m", "from a millimetre to a hundred kilometres"];
    /// Dryden intensities sigma.
    INTENSITY: "wind.turbulence.intensities", Each("axis "), [AtLeast(0.0), 100.0, "m/s", "as w20"];
    /// The airspeed of the Dryden filters.
    AIRSPEED: "wind.turbulence.airspeed", One, [AtLeast(MIN_AIRSPEED), 1e3, "m/s",
        "from a millimetre a second to three times the speed of sound"];
    /// Past 2^63 - 1 refused, not clamped.
    SEED: "wind.turbulence.seed", Whole,
        [AtLeast(0.0), i64::MAX as f64, "", "the largest TOML integer"];
    FAILURE_T: "rotor_failure.t", One, [as SCHEDULE_T];
    FAILURE_ROTOR: "rotor_failure.rotor", Whole, [AtLeast(1.0), 4.0, "", "the rotors are 1 to 4"];
    /// 0 is a lost rotor.
    EFFICIENCY: "rotor_failure.efficiency", Each("rotor "),
        [AtLeast(0.0), 1.0, "", "1 is a healthy rotor"];
    LOST_ROTOR: "relaxed_hover.lost_rotor", Whole, [as FAILURE_ROTOR];
    /// The opposite rotor's thrust over each beside it's: a rotor cannot pull downwards.
    RELAXED_RATIO: "relaxed_hover.ratio", One, [AtLeast(0.0), MAX_RATIO, "",
        "a hundred times the thrust of the rotors beside the lost one"];
    RELAXED_POSITION: "relaxed_hover.position", Each("entry "), [as POSITION];
    RELAXED_MAX_RPM: "relaxed_hover.max_rpm", One,
        [Positive, RPM.bound.max, "rpm", "ten times the fastest small motor"];
}

/// The fields that are not numbers: names, words and switches, and the
/// rows of `reference.samples` (whose columns are [`KNOT_T`],
/// [`WAYPOINT_POSITION`] and [`WAYPOINT_YAW_DEG`]), each checked where it
/// is read.
pub const OTHER_FIELDS: [&str; 15] = [
    "name",
    "description",
    "integrator",
    "vehicle.name",
    "controller.type",
    "reference.type",
    "reference.yaw",
    "reference.samples",
    "load.name",
    "load.hanging",
    "cable.name",
    "cable.vehicle",
    "cable.load",
    "ground_effect.model",
    "drag.rotor",
];

/// A controller rate: a whole number from 1 to [`MAX_CONTROL_RATE`].
pub fn control_rate(v: i64) -> Result<u32, LimitError> {
    if (1..=MAX_CONTROL_RATE).contains(&v) {
        Ok(v as u32)
    } else {
        Err(LimitError::ControlRate(v))
    }
}

/// An output rate: a whole number from 1 to [`MAX_FPS`].
pub fn fps(v: i64) -> Result<u32, LimitError> {
    if (1..=MAX_FPS).contains(&v) {
        Ok(v as u32)
    } else {
        Err(LimitError::Fps(v))
    }
}

/// Principal moments of inertia: each within [`INERTIA`], and each at most
/// the sum of the other two (the triangle inequality every rigid body satisfies).
pub fn inertia(j: [f64; 3]) -> Result<(), LimitError> {
    INERTIA.check(&j)?;
    for k in 0..3 {
        let others = j[(k + 1) % 3] + j[(k + 2) % 3];
        // A thin plate has J3 = J1 + J2 exactly; allow it within rounding.
        if j[k] > others * (1.0 + 1e-12) {
            return Err(LimitError::Triangle {
                axis: k + 1,
                value: j[k],
                others,
            });
        }
    }
    Ok(())
}

/// A proper rotation within [`ROTATION_TOLERANCE`], given by rows: returns
/// the nearest exact rotation (polar factor) so that the run starts
/// orthogonal to roundoff.
pub fn proper_rotation(rows: &[[f64; 3]; 3]) -> Result<Matrix3<f64>, LimitError> {
    in_entries(rows, "row ", |row| {
        ROTATION_ENTRY.bound.check_all(row, "column ")
    })?;
    let m = Matrix3::from_fn(|i, j| rows[i][j]);
    let defect = (m.transpose() * m - Matrix3::identity()).amax();
    if defect > ROTATION_TOLERANCE {
        return Err(LimitError::NotOrthonormal { defect });
    }
    let det = m.determinant();
    if det < 0.0 {
        return Err(LimitError::Reflection { det });
    }
    if defect <= f64::EPSILON {
        return Ok(m);
    }
    let svd = m.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => Ok(u * v_t),
        _ => Err(LimitError::NotDecomposed),
    }
}

/// Integration steps `spec` takes: every sample interval's steps, plus one
/// more at each rotor schedule point (steps are split there).
pub fn step_count(spec: &RunSpec) -> f64 {
    let schedule = match &spec.rotors {
        RotorCommand::Schedule(points) => points.len(),
        RotorCommand::Constant(_) => 0,
    };
    (spec.sample_count() - 1) as f64 * spec.steps_per_sample() as f64 + schedule as f64
}

/// A whole run: its step advances the clock up to its last sample, and it
/// takes at most [`MAX_STEPS`] steps unless `allow_long_run`.
pub fn run_length(spec: &RunSpec, allow_long_run: bool) -> Result<(), LimitError> {
    let (step, duration) = (spec.step(), spec.duration);
    if !step.is_normal() || duration + step == duration {
        // Where the steps per sample saturate, the step computed from them
        // is larger than the dt asked for: name the dt.
        let step = step.min(spec.dt);
        return Err(LimitError::StepTooSmall { step, duration });
    }
    let steps = step_count(spec);
    if !allow_long_run && steps > MAX_STEPS {
        return Err(LimitError::TooManySteps {
            steps,
            duration,
            step,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_compact_far_from_one() {
        assert_eq!(Num(f64::MAX).to_string(), "1.7976931348623157e308");
        assert_eq!(Num(1e-320).to_string(), "1e-320");
        assert_eq!(Num(86_400.0).to_string(), "86400");
        assert_eq!(Num(-0.5).to_string(), "-0.5");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
    }

    #[test]
    fn a_bound_says_which_side_was_crossed() {
        let (mass, position) = (MASS.bound, POSITION.bound);
        assert_eq!(mass.check(0.0), Err(LimitError::NotPositive(0.0)));
        assert!(matches!(mass.check(1e-9), Err(LimitError::TooSmall { .. })));
        assert!(matches!(mass.check(1e9), Err(LimitError::TooLarge { .. })));
        assert_eq!(RPM.bound.check(-1.0), Err(LimitError::Negative(-1.0)));
        assert!(matches!(
            position.check(-2e6),
            Err(LimitError::TooSmall { .. })
        ));
        assert!(position.contains(-1e6) && position.contains(1e6));
        assert_eq!(
            DT.bound.check(f64::INFINITY),
            Err(LimitError::NotFinite(f64::INFINITY))
        );
    }
}
