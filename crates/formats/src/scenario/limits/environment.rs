//! The environment's limits besides its fields' bounds: the ground
//! contact's step check, the sizes of the wind's and rotor failures'
//! schedules; re-exported by `limits`.

/// Largest `|s| h` of one contact point's mode, `(m/4) s^2 + c s + k = 0`
/// (a quarter of the vehicle on each of four arm points), for the step h:
/// at 1 a bounce takes 2 pi steps; RK4 is unstable past 2.8. The
/// Crazyflie defaults at the default step give 0.31.
pub const MAX_CONTACT_MODE_STEP: f64 = 1.0;

/// Most points of a wind schedule: the model's.
pub const MAX_WIND_POINTS: usize = crate::sim::environment::wind::MAX_WIND_POINTS;
/// The slowest airspeed of the Dryden filters, m/s.
pub const MIN_AIRSPEED: f64 = 1e-3;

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
        use super::super::{
            CONTACT_DAMPING, CONTACT_FRICTION, CONTACT_SLIP_SPEED, CONTACT_STIFFNESS,
        };
        assert!(CONTACT_STIFFNESS.bound.contains(c.stiffness));
        assert!(CONTACT_DAMPING.bound.contains(c.damping));
        assert!(CONTACT_FRICTION.bound.contains(c.friction));
        assert!(CONTACT_SLIP_SPEED.bound.contains(c.slip_speed));
    }
}
