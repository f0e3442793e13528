//! What a valid scenario value is: one bound per field, used both for
//! scenario files and for the command-line flags that override them.
//! docs/scenario-format.md lists each bound and why it is where it is.
//!
//! Every check returns a [`LimitError`], the end of a sentence that starts
//! with the field's name ("`vehicle.mass` must be greater than zero, got 0").

use nalgebra::Matrix3;

pub use super::error::{LimitError, Num};
use crate::sim::RotorCommand;
use crate::sim::run::RunSpec;

mod environment;
mod frames;
mod world;
pub use environment::*;
pub use frames::{WHOLE_FRAMES_TOLERANCE, whole_frames};
pub use world::{
    CABLE_LENGTH, DAMPING, DEFAULT_LOAD_RADIUS, LOAD_MASS, LOAD_RADIUS, MAX_CABLE_MODE_STEP,
    MAX_CABLES_PER_RIG, MIN_LOAD_DISTANCE, STIFFNESS, STRETCH_TOLERANCE, body_steps, world_length,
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
/// ~5e6 steps/s a run makes today.
pub const MAX_STEPS: f64 = 1e10;

/// Largest ground-effect thrust factor `T_IGE / T_OGE` a clipping height
/// may allow (at the clip): measured ground effect stays under 2; the
/// default clips give 1.27 (gym) and 1.33 (Cheeseman & Bennett).
pub const MAX_GROUND_EFFECT_FACTOR: f64 = 4.0;
/// Longest scenario file read, bytes.
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// Most points in a rotor schedule.
pub const MAX_SCHEDULE_POINTS: usize = 100_000;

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
    const fn symmetric(max: f64, unit: &'static str, why: &'static str) -> Bound {
        Bound {
            min: Min::AtLeast(-max),
            max,
            unit,
            why,
        }
    }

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

/// Simulated span, s: one day is far past any battery.
pub const DURATION: Bound = Bound {
    min: Min::Positive,
    max: 86_400.0,
    unit: "s",
    why: "one day",
};
/// Largest integration step, s.
pub const DT: Bound = Bound {
    min: Min::Positive,
    max: 1.0,
    unit: "s",
    why: "a step longer than a second resolves no motion of a drone",
};
/// Mass, kg: from a gram-scale flapping robot to a heavy-lift helicopter.
pub const MASS: Bound = Bound {
    min: Min::AtLeast(1e-6),
    max: 1e5,
    unit: "kg",
    why: "from a milligram to a hundred tonnes",
};
/// Centre of mass to each rotor axis, m.
pub const ARM_LENGTH: Bound = Bound {
    min: Min::AtLeast(1e-4),
    max: 100.0,
    unit: "m",
    why: "from a tenth of a millimetre to a hundred metres",
};
/// Each principal moment of inertia, kg m^2.
pub const INERTIA: Bound = Bound {
    min: Min::AtLeast(1e-12),
    max: 1e7,
    unit: "kg m^2",
    why: "a milligram at a millimetre to a hundred tonnes at ten metres",
};
/// Thrust per rpm squared, N/rpm^2 (the Crazyflie's is 3.2e-10).
pub const THRUST_COEFFICIENT: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e-3,
    unit: "N/rpm^2",
    why: "a thousand times a heavy-lift rotor's",
};
/// Reaction moment per rpm squared, N m/rpm^2 (the Crazyflie's is 7.9e-12).
pub const MOMENT_COEFFICIENT: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e-3,
    unit: "N m/rpm^2",
    why: "a thousand times a heavy-lift rotor's",
};
/// Gravity, m/s^2: the Sun's surface has 274.
pub const GRAVITY: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e3,
    unit: "m/s^2",
    why: "more than three times the Sun's surface gravity",
};
/// Each initial position component, m.
pub const POSITION: Bound = Bound::symmetric(1e6, "m", "a thousand kilometres from the origin");
/// Each initial velocity component, m/s.
pub const VELOCITY: Bound = Bound::symmetric(1e4, "m/s", "faster than an orbiting satellite");
/// Each initial body rate component, rad/s.
pub const ANGULAR_VELOCITY: Bound = Bound::symmetric(1e4, "rad/s", "about 95,000 rpm of tumbling");
/// Each initial Euler angle, degrees.
pub const EULER_DEG: Bound = Bound::symmetric(1e4, "deg", "about 28 turns");
/// Each entry of a given initial rotation: orthonormal rows have
/// entries within [-1, 1]; the orthonormality check does the rest.
pub const ROTATION_ENTRY: Bound =
    Bound::symmetric(2.0, "", "an orthonormal matrix has no entry beyond 1");
/// Each rotor speed, rpm (a Crazyflie reaches 21,666).
pub const RPM: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e6,
    unit: "rpm",
    why: "ten times the fastest small motor",
};
/// A rotor schedule point's time, s.
pub const SCHEDULE_T: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: DURATION.max,
    unit: "s",
    why: "the longest run",
};

/// Largest controller rate, updates per second (the output rate's bound).
pub const MAX_CONTROL_RATE: i64 = 10_000;
/// Fewest waypoints or samples a spline reference is given.
pub const MIN_KNOTS: usize = 2;
/// Most waypoints or samples a spline reference is given.
pub const MAX_KNOTS: usize = crate::sim::control::MAX_KNOTS;

/// Position gain kx, each axis, N/m. The default is `m (6.5, 6.5, 15)`,
/// 1.5e6 N/m for the heaviest vehicle accepted (1e5 kg).
pub const KX: Bound = Bound {
    min: Min::Positive,
    max: 1e9,
    unit: "N/m",
    why: "over 600 times the default gain of the heaviest vehicle accepted",
};
/// Velocity gain kv, each axis, N s/m (default `m (4, 4, 9)`, at most 9e5).
pub const KV: Bound = Bound {
    min: Min::Positive,
    max: 1e9,
    unit: "N s/m",
    why: "over 1000 times the default gain of the heaviest vehicle accepted",
};
/// Attitude gain kR, each axis, N m (default `544 J`, at most 5.44e9).
pub const KR: Bound = Bound {
    min: Min::Positive,
    max: 1e12,
    unit: "N m",
    why: "over 180 times the default gain of the largest inertia accepted",
};
/// Body-rate gain kW, each axis, N m s (default `46.64 J`, at most 4.7e8).
pub const KW: Bound = Bound {
    min: Min::Positive,
    max: 1e12,
    unit: "N m s",
    why: "over 2000 times the default gain of the largest inertia accepted",
};
/// Motor time constant tau, s (a Crazyflie's is 0.03 to 0.07 s).
pub const MOTOR_TIME_CONSTANT: Bound = Bound {
    min: Min::Positive,
    max: 10.0,
    unit: "s",
    why: "a rotor that takes longer than that to spin up cannot fly",
};
/// A reference's size: a circle's radius, a figure eight's half length and
/// half width, m.
pub const REFERENCE_SIZE: Bound = Bound {
    min: Min::Positive,
    max: 1e4,
    unit: "m",
    why: "ten kilometres",
};
/// A periodic reference's period, s.
pub const PERIOD: Bound = Bound {
    min: Min::AtLeast(1e-3),
    max: DURATION.max,
    unit: "s",
    why: "from a millisecond to the longest run",
};
/// A waypoint's or sample's time, s.
pub const KNOT_T: Bound = SCHEDULE_T;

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
    INERTIA.check_all(&j, "J")?;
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
    in_entries(rows, "row ", |row| ROTATION_ENTRY.check_all(row, "column "))?;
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
        assert_eq!(MASS.check(0.0), Err(LimitError::NotPositive(0.0)));
        assert!(matches!(MASS.check(1e-9), Err(LimitError::TooSmall { .. })));
        assert!(matches!(MASS.check(1e9), Err(LimitError::TooLarge { .. })));
        assert_eq!(RPM.check(-1.0), Err(LimitError::Negative(-1.0)));
        assert!(matches!(
            POSITION.check(-2e6),
            Err(LimitError::TooSmall { .. })
        ));
        assert!(POSITION.contains(-1e6) && POSITION.contains(1e6));
        assert_eq!(
            DT.check(f64::INFINITY),
            Err(LimitError::NotFinite(f64::INFINITY))
        );
    }
}
