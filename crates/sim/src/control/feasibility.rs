//! What a reference asks of the rotors on its own: the collective thrust
//! and tilt that flying it exactly needs, before any tracking error.
//!
//! On the reference (zero errors) the geometric law's desired force is
//! `A = m (xdd_d - g e3)`, so the thrust is `f = m |g e3 - xdd_d|` along the
//! desired body `-e3`, `b3d = (g e3 - xdd_d)/|g e3 - xdd_d|`, and the tilt
//! from level is the angle between `b3d` and `e3` (down). A reference whose
//! peak thrust exceeds what the rotors give (`4 c_T max_rpm^2`) cannot be
//! flown; one whose tilt passes 90 degrees needs the drone upside down.
//! The moment the attitude loop needs on top is not counted.

use nalgebra::Vector3;

use super::reference::Reference;
use crate::params::VehicleParams;

/// Uniform samples over `[0, duration]` (and every knot of a spline in it).
pub const SAMPLES: usize = 20_001;

/// Points inside each leg of a spline at which it is also sampled, less
/// one: `LEG_SAMPLES - 1` interior points a leg (at most
/// [`super::spline::MAX_KNOTS`] legs, so at most ~160,000 evaluations).
pub const LEG_SAMPLES: usize = 16;

/// The largest demands found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The largest collective thrust needed, `m |g e3 - xdd_d|`, N.
    pub thrust: f64,
    /// When it is needed, s.
    pub thrust_time: f64,
    /// The largest tilt from level needed, rad, in `[0, pi]`.
    pub tilt: f64,
    /// When it is needed, s.
    pub tilt_time: f64,
}

impl Peak {
    /// The speed each rotor needs for the peak thrust shared equally,
    /// `sqrt(f / (4 c_T))`, rpm: a lower bound on the largest rotor speed
    /// the reference needs.
    pub fn equal_share_rpm(&self, params: &VehicleParams) -> f64 {
        (self.thrust / (4.0 * params.thrust_coefficient)).sqrt()
    }
}

/// The thrust and tilt `reference` needs, sampled at [`SAMPLES`] evenly
/// spaced times over `[0, duration]`, and at every spline knot inside it
/// and [`LEG_SAMPLES`] - 1 points inside every leg. A `duration` that is not a
/// positive finite number samples `t = 0` only. Between samples a short
/// burst of acceleration can be missed; on the built-in references (a few
/// seconds, periods of seconds) the samples are milliseconds apart.
pub fn peak_thrust(reference: &Reference, params: &VehicleParams, duration: f64) -> Peak {
    let mut peak = Peak {
        thrust: f64::NEG_INFINITY,
        thrust_time: 0.0,
        tilt: f64::NEG_INFINITY,
        tilt_time: 0.0,
    };
    let gravity = Vector3::new(0.0, 0.0, params.gravity);
    let mut visit = |t: f64| {
        let need = gravity - reference.at(t).acceleration;
        let thrust = params.mass * need.norm();
        let tilt = need.xy().norm().atan2(need.z);
        if thrust > peak.thrust {
            (peak.thrust, peak.thrust_time) = (thrust, t);
        }
        if tilt > peak.tilt {
            (peak.tilt, peak.tilt_time) = (tilt, t);
        }
    };
    if !(duration.is_finite() && duration > 0.0) {
        visit(0.0);
        return peak;
    }
    for n in 0..SAMPLES {
        visit(duration * n as f64 / (SAMPLES - 1) as f64);
    }
    if let Reference::Spline(spline) = reference {
        for knot in spline.knots() {
            if (0.0..=duration).contains(&knot.t) {
                visit(knot.t);
            }
        }
        // And inside every leg, however short: a leg far shorter than the
        // uniform spacing (a metre in a microsecond) falls between the
        // uniform samples. Its acceleration is a quintic, so a few points a
        // leg find its peak to within a few per cent.
        for leg in spline.knots().windows(2) {
            let (t0, t1) = (leg[0].t, leg[1].t);
            for n in 1..LEG_SAMPLES {
                let t = t0 + (t1 - t0) * n as f64 / LEG_SAMPLES as f64;
                if (0.0..=duration).contains(&t) {
                    visit(t);
                }
            }
        }
    }
    peak
}

#[cfg(test)]
mod tests {
    use std::f64::consts::{PI, TAU};

    use super::*;
    use crate::control::reference::YawLaw;
    use crate::control::spline::{Knot, Spline};

    #[test]
    fn circle_needs_the_closed_form_thrust_and_bank_all_the_way_round() {
        // |xdd_d| = r w^2 throughout, horizontal: f = m sqrt(g^2 + (r w^2)^2),
        // tilt = atan(r w^2 / g).
        let params = VehicleParams::default();
        for (radius, period) in [(1.0, 4.0), (0.5, 1.5), (2.0, 2.0)] {
            let circle = Reference::Circle {
                centre: [0.2, -0.1],
                radius,
                period,
                z: -1.0,
                yaw: YawLaw::Tangent,
            };
            let centripetal = radius * (TAU / period).powi(2);
            let thrust = params.mass * params.gravity.hypot(centripetal);
            let tilt = (centripetal / params.gravity).atan();
            let peak = peak_thrust(&circle, &params, 5.0);
            assert!((peak.thrust - thrust).abs() < 1e-15, "{peak:?} vs {thrust}");
            assert!((peak.tilt - tilt).abs() < 1e-14, "{peak:?} vs {tilt}");
            assert!((0.0..=5.0).contains(&peak.thrust_time));
        }
    }

    #[test]
    fn setpoint_needs_the_weight_level_and_hover_speed() {
        let params = VehicleParams::default();
        let hold = Reference::Setpoint {
            position: Vector3::new(0.0, 0.0, -1.0),
            yaw: 0.3,
        };
        let peak = peak_thrust(&hold, &params, 3.0);
        assert_eq!(peak.thrust, params.mass * params.gravity);
        assert_eq!(peak.tilt, 0.0);
        assert!((peak.equal_share_rpm(&params) - params.hover_rpm()).abs() < 1e-9);
        // No positive duration: t = 0 alone.
        assert_eq!(peak_thrust(&hold, &params, f64::NAN), peak);
    }

    #[test]
    fn dropping_faster_than_gravity_needs_the_drone_upside_down() {
        // Knots of z = 1.5 g t^2 (down) give xdd = 3 g e3 at interior knots:
        // the thrust needed is 2 m g, pulling down, tilt pi.
        let params = VehicleParams::default();
        let g = params.gravity;
        let knots: Vec<Knot> = [0.0, 0.3, 0.5, 0.9, 1.2]
            .iter()
            .map(|&t| Knot {
                t,
                position: Vector3::new(0.0, 0.0, 1.5 * g * t * t),
                yaw: 0.0,
            })
            .collect();
        let spline = Reference::Spline(Spline::through(&knots).expect("valid knots"));
        let peak = peak_thrust(&spline, &params, 1.2);
        assert!(
            peak.thrust >= 2.0 * params.mass * g * (1.0 - 1e-12),
            "{peak:?}"
        );
        assert!((peak.tilt - PI).abs() < 1e-12, "{peak:?}");
    }
}
