//! The bounds of the environment's tables: the ground, its
//! contact, ground effect, drag, wind and turbulence, rotor failure;
//! re-exported by `limits`. docs/scenario-format.md tabulates them.

use super::{Bound, DURATION, Min};

/// z of the ground plane, m, NED: as `initial.position`.
pub const GROUND_HEIGHT: Bound = super::POSITION;
/// Contact stiffness k per contact point, N/m (the Crazyflie default is
/// 662 N/m), and the step check of [`MAX_CONTACT_MODE_STEP`].
pub const CONTACT_STIFFNESS: Bound = Bound {
    min: Min::Positive,
    max: 1e9,
    unit: "N/m",
    why: "as a cable's: a steel rod's, a centimetre thick and a metre long, is 1e7",
};
/// Contact damping c per contact point, N s/m (default 2.114).
pub const CONTACT_DAMPING: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e6,
    unit: "N s/m",
    why: "as a cable's",
};
/// Coulomb friction coefficient mu (default 0.5).
pub const CONTACT_FRICTION: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 10.0,
    unit: "",
    why: "rubber on dry concrete is about 1",
};
/// Slip speed below which friction is viscous, m/s (default 0.01).
pub const CONTACT_SLIP_SPEED: Bound = Bound {
    min: Min::AtLeast(1e-6),
    max: 10.0,
    unit: "m/s",
    why: "from a micrometre a second, where the slip chatters at any step, to a fast slide",
};
/// Largest `|s| h` of one contact point's mode, `(m/4) s^2 + c s + k = 0`
/// (a quarter of the vehicle on each of four arm points), for the step h:
/// at 1 a bounce takes 2 pi steps; RK4 is unstable past 2.8. The
/// Crazyflie defaults at the default step give 0.31.
pub const MAX_CONTACT_MODE_STEP: f64 = 1.0;

/// Ground-effect coefficient C of the gym law (11.37 for the Crazyflie).
pub const GROUND_EFFECT_COEFFICIENT: Bound = Bound {
    min: Min::Positive,
    max: 1e3,
    unit: "",
    why: "a hundred times the Crazyflie's fitted 11.37",
};
/// Rotor radius, m (0.0231 for the Crazyflie): as `vehicle.arm_length`.
pub const ROTOR_RADIUS: Bound = super::ARM_LENGTH;
/// Ground-effect clipping height, m: positive (above r/4 for
/// Cheeseman-Bennett, checked with the radius), at most as an arm.
pub const CLIP_HEIGHT: Bound = Bound {
    min: Min::Positive,
    max: 100.0,
    unit: "m",
    why: "as vehicle.arm_length: the effect is gone a few radii up",
};

/// Rotor drag kd, kz, N s/(m rad) (RotorPy's Crazyflie: about 1e-6).
pub const ROTOR_DRAG: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e-2,
    unit: "N s/(m rad)",
    why: "ten thousand times the Crazyflie's",
};
/// Linear body drag per body axis, N s/m.
pub const BODY_LINEAR_DRAG: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e6,
    unit: "N s/m",
    why: "a hundred-tonne body stopped in a tenth of a second",
};
/// Quadratic body drag per body axis, N s^2/m^2.
pub const BODY_QUADRATIC_DRAG: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e6,
    unit: "N s^2/m^2",
    why: "a flat plate of some million square metres in air",
};

/// Each component of the mean wind, m/s, NED.
pub const WIND: Bound = Bound::symmetric(300.0, "m/s", "past the fastest gust measured, 113 m/s");
/// A wind schedule point's time, s.
pub const WIND_T: Bound = super::SCHEDULE_T;
/// Most points of a wind schedule: the model's.
pub const MAX_WIND_POINTS: usize = crate::sim::environment::wind::MAX_WIND_POINTS;
/// MIL-F-8785C's wind speed at 20 ft, m/s (severe: 45 kt, 23 m/s).
pub const W20: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 100.0,
    unit: "m/s",
    why: "over four times the standard's severe 45 kt",
};
/// A Dryden scale length, m (MIL-F-8785C: 3 m to 533 m at low altitude).
pub const SCALE_LENGTH: Bound = Bound {
    min: Min::AtLeast(1e-3),
    max: 1e5,
    unit: "m",
    why: "from a millimetre to a hundred kilometres",
};
/// A Dryden intensity sigma, m/s.
pub const INTENSITY: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 100.0,
    unit: "m/s",
    why: "as w20",
};
/// The slowest airspeed of the Dryden filters, m/s.
pub const MIN_AIRSPEED: f64 = 1e-3;
/// The airspeed of the Dryden filters, m/s.
pub const AIRSPEED: Bound = Bound {
    min: Min::AtLeast(MIN_AIRSPEED),
    max: 1e3,
    unit: "m/s",
    why: "from a millimetre a second to three times the speed of sound",
};
/// Largest turbulence seed: the largest TOML integer.
pub const MAX_SEED: i64 = i64::MAX;

/// A rotor failure's time, s.
pub const FAILURE_T: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: DURATION.max,
    unit: "s",
    why: "the longest run",
};
/// A rotor's efficiency: 0 (lost) to 1 (healthy).
pub const EFFICIENCY: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1.0,
    unit: "",
    why: "1 is a healthy rotor",
};
/// Most `[[rotor_failure]]` entries: the model's.
pub const MAX_FAILURES: usize = crate::sim::environment::failure::MAX_EFFICIENCY_POINTS;

/// The fastest rate `|s|` of `mu s^2 + c s + k = 0`, 1/s.
pub fn mode_rate(mu: f64, stiffness: f64, damping: f64) -> f64 {
    let disc = damping * damping - 4.0 * stiffness * mu;
    match disc >= 0.0 {
        true => (damping + disc.sqrt()) / (2.0 * mu),
        false => (stiffness / mu).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::environment::contact::GroundContact;

    #[test]
    fn the_crazyflie_contact_is_well_within_the_step_check() {
        let c = GroundContact::CRAZYFLIE;
        let rate = mode_rate(0.027 / 4.0, c.stiffness, c.damping);
        assert!((rate * 1e-3 - 0.313).abs() < 1e-3, "{}", rate * 1e-3);
        assert!(CONTACT_STIFFNESS.contains(c.stiffness));
        assert!(CONTACT_DAMPING.contains(c.damping));
        assert!(CONTACT_FRICTION.contains(c.friction));
        assert!(CONTACT_SLIP_SPEED.contains(c.slip_speed));
    }
}
