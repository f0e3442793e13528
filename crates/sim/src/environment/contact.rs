//! Ground contact at one point: a spring-damper normal force and
//! regularised Coulomb friction, against a level plane.
//!
//! The ground is the plane `z = z_g` of the inertial NED frame (z down, so
//! it lies below the start at a positive z). A point at `p` with velocity
//! `v` penetrates by `delta = p_z - z_g`; while `delta > 0`:
//! - normal force (along -e3, up): `N = max(0, k delta + c v_z)`. The clamp
//!   keeps the ground from pulling (a damper alone would pull on the way
//!   out); it never adds energy: with `E = m v^2/2 - m g z + k delta^2/2`,
//!   `dE/dt = -c v_z^2` where the force acts and `k delta v_z < 0` where it
//!   is clamped (there `k delta + c v_z < 0` forces `v_z < 0`).
//! - friction in the plane: `F_t = -mu N v_t / max(|v_t|, v_s)`: Coulomb
//!   (`mu N` against the slip) above the slip speed v_s, viscous below it,
//!   so it is continuous and always dissipative (`F_t . v_t <= 0`).
//!
//! Default values ([`GroundContact::CRAZYFLIE`]) are chosen here, not
//! measured: stiffness so that the Crazyflie (0.027 kg) resting on four
//! arm points sinks 0.1 mm (`k = m g / (4 * 1e-4 m)` = 662.2 N/m per point);
//! damping for a damping ratio of 0.5 of one point carrying a quarter of
//! the mass (`c = 2 * 0.5 * sqrt(k m / 4)` = 2.114 N s/m); friction
//! coefficient 0.5 (plastic on a floor, order of magnitude); slip speed
//! 1 cm/s. The contact period `2 pi sqrt(m / (4 k))` is 20 ms: a step must
//! resolve it (about 1 ms or less). Below the slip speed friction is a
//! damper of rate `mu N / (m v_s)`, and an impact makes N large (a 1 m drop
//! peaks near 75 N on the whole body): RK4 needs that rate times the step
//! under about 2.8, or the slip chatters around zero and gains energy of
//! order `m v_s^2` (seen with v_s = 1 mm/s at a 10 us step, hence 1 cm/s).

use nalgebra::{Matrix3, Vector3};

use crate::{RotorLayout, State};

/// Contact force and moment on the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactWrench {
    /// Sum of the contact forces, N, inertial NED.
    pub force: Vector3<f64>,
    /// Their moment about the centre of mass, N m, body frame.
    pub moment: Vector3<f64>,
}

/// The body points that touch the ground, relative to the centre of mass,
/// m, body frame: the four rotor hubs, then the centre itself.
pub fn contact_points(layout: &RotorLayout) -> [Vector3<f64>; 5] {
    let p = layout.positions;
    [p[0], p[1], p[2], p[3], Vector3::zeros()]
}

/// A contact parameter out of range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("ground contact {name} = {value}: expected a positive finite number")]
pub struct BadContact {
    /// Which parameter.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
}

/// Spring-damper contact with regularised Coulomb friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundContact {
    /// Normal stiffness k, N/m, per contact point.
    pub stiffness: f64,
    /// Normal damping c, N s/m, per contact point.
    pub damping: f64,
    /// Coulomb friction coefficient mu (unitless).
    pub friction: f64,
    /// Slip speed v_s below which friction is viscous, m/s.
    pub slip_speed: f64,
}

impl GroundContact {
    /// The defaults for the Crazyflie (module docs).
    pub const CRAZYFLIE: GroundContact = GroundContact {
        stiffness: 662.175,
        damping: 2.114_178,
        friction: 0.5,
        slip_speed: 1e-2,
    };

    /// Checks every parameter is positive and finite (friction may be 0).
    pub fn validate(&self) -> Result<(), BadContact> {
        let named = [
            ("stiffness", self.stiffness, false),
            ("damping", self.damping, true),
            ("friction", self.friction, true),
            ("slip_speed", self.slip_speed, false),
        ];
        for (name, value, zero_ok) in named {
            let ok = value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0));
            if !ok {
                return Err(BadContact { name, value });
            }
        }
        Ok(())
    }

    /// Contact force, N, inertial NED, on a point at `position` m moving
    /// at `velocity` m/s, against the ground plane `z = ground_z` m. Zero
    /// (exactly) while the point is above the ground or on its surface.
    pub fn force(
        &self,
        ground_z: f64,
        position: &Vector3<f64>,
        velocity: &Vector3<f64>,
    ) -> Vector3<f64> {
        let depth = position.z - ground_z;
        if depth.is_nan() || depth <= 0.0 {
            return Vector3::zeros();
        }
        let normal = (self.stiffness * depth + self.damping * velocity.z).max(0.0);
        let slip = Vector3::new(velocity.x, velocity.y, 0.0);
        let friction = -slip * (self.friction * normal / slip.norm().max(self.slip_speed));
        Vector3::new(friction.x, friction.y, -normal)
    }
}

impl GroundContact {
    /// The contact wrench of the body points `points` (body frame, m) of a
    /// vehicle in `state` against the ground `z = ground_z`: each point is
    /// at `x + R r` moving at `xdot + R (w x r)`; the moment is
    /// `sum r x R^T F`, body frame.
    pub fn wrench(&self, ground_z: f64, state: &State, points: &[Vector3<f64>]) -> ContactWrench {
        let rotation: &Matrix3<f64> = &state.rotation;
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        for r in points {
            let at = state.position + rotation * r;
            let moving = state.velocity + rotation * state.body_rate.cross(r);
            let f = self.force(ground_z, &at, &moving);
            force += f;
            moment += r.cross(&(rotation.transpose() * f));
        }
        ContactWrench { force, moment }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::VehicleParams;

    const M: f64 = 0.027;
    const G: f64 = 9.81;

    /// One point carrying the whole mass: four Crazyflie points in parallel.
    fn whole_body() -> GroundContact {
        GroundContact {
            stiffness: 4.0 * GroundContact::CRAZYFLIE.stiffness,
            damping: 4.0 * GroundContact::CRAZYFLIE.damping,
            ..GroundContact::CRAZYFLIE
        }
    }

    /// RK4 step of a point mass under gravity and contact, state (p, v).
    fn step(
        c: &GroundContact,
        p: Vector3<f64>,
        v: Vector3<f64>,
        h: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let accel =
            |p: &Vector3<f64>, v: &Vector3<f64>| Vector3::new(0.0, 0.0, G) + c.force(0.0, p, v) / M;
        let (k1p, k1v) = (v, accel(&p, &v));
        let (p2, v2) = (p + k1p * (h / 2.0), v + k1v * (h / 2.0));
        let (k2p, k2v) = (v2, accel(&p2, &v2));
        let (p3, v3) = (p + k2p * (h / 2.0), v + k2v * (h / 2.0));
        let (k3p, k3v) = (v3, accel(&p3, &v3));
        let (p4, v4) = (p + k3p * h, v + k3v * h);
        let (k4p, k4v) = (v4, accel(&p4, &v4));
        (
            p + (k1p + k2p * 2.0 + k3p * 2.0 + k4p) * (h / 6.0),
            v + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0),
        )
    }

    /// Mechanical energy: kinetic, gravity (NED: -m g z) and spring, J.
    fn energy(c: &GroundContact, p: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let depth = p.z.max(0.0);
        0.5 * M * v.norm_squared() - M * G * p.z + 0.5 * c.stiffness * depth * depth
    }

    #[test]
    fn a_point_resting_at_equilibrium_stays_within_1e_9_m_for_60_s() {
        let c = whole_body();
        let rest = M * G / c.stiffness; // 0.1 mm into the ground
        let (mut p, mut v) = (Vector3::new(0.0, 0.0, rest), Vector3::zeros());
        let mut worst = 0.0_f64;
        for _ in 0..60_000 {
            (p, v) = step(&c, p, v, 1e-3);
            worst = worst.max((p - Vector3::new(0.0, 0.0, rest)).abs().max());
        }
        eprintln!(
            "resting contact: worst displacement over 60 s {worst:e} m (rest depth {rest:e} m)"
        );
        assert!(worst < 1e-9, "{worst}");
    }

    #[test]
    fn a_drop_from_1_m_bounces_loses_energy_across_each_contact_and_comes_to_rest() {
        let c = whole_body();
        let h = 1e-5;
        let (mut p, mut v) = (Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.3, 0.0, 0.0));
        let mut in_contact = false;
        let (mut at_touch, mut bounces) = (energy(&c, &p, &v), 0);
        let (mut worst_smooth, mut worst_kink) = (0.0_f64, 0.0_f64);
        // Inside the contact with the spring-damper pushing, and the slip on one
        // side of the slip speed: the force is smooth there.
        let pushing = |p: &Vector3<f64>, v: &Vector3<f64>| {
            p.z > 0.0 && c.stiffness * p.z + c.damping * v.z > 0.0
        };
        let sliding = |v: &Vector3<f64>| v.x.hypot(v.y) > c.slip_speed;
        for _ in 0..300_000 {
            let before = energy(&c, &p, &v);
            let smooth_before = pushing(&p, &v);
            let sliding_before = sliding(&v);
            (p, v) = step(&c, p, v, h);
            let after = energy(&c, &p, &v);
            let touching = p.z > 0.0;
            if smooth_before && pushing(&p, &v) && sliding_before == sliding(&v) {
                worst_smooth = worst_smooth.max(after - before);
            } else if touching || in_contact {
                worst_kink = worst_kink.max(after - before);
            }
            if touching && !in_contact {
                at_touch = before;
            }
            if !touching && in_contact {
                bounces += 1;
                // The claim itself: each contact leaves less energy than it found.
                assert!(
                    after < at_touch,
                    "bounce {bounces}: {after} J after, {at_touch} J before"
                );
            }
            in_contact = touching;
        }
        let rest = M * G / c.stiffness;
        eprintln!(
            "drop from 1 m: {bounces} bounces; worst energy rise in a step: {worst_smooth:e} J \
             where the force is smooth, {worst_kink:e} J in steps across the surface or the \
             clamp; final z {:e} m (rest {rest:e}), speed {:e} m/s",
            p.z,
            v.norm()
        );
        assert!(bounces >= 1);
        // Smooth steps: RK4 on a damped oscillator at omega h = 3e-3 loses energy each step;
        // only roundoff on ~0.27 J remains (measured 6.8e-21 J).
        assert!(worst_smooth < 1e-15, "{worst_smooth}");
        // Steps across a kink are only first order there (measured 0 J here); the run must
        // still split its step at the contact instant.
        assert!(worst_kink < 1e-12, "{worst_kink}");
        assert!((p.z - rest).abs() < 1e-9 && v.norm() < 1e-6, "{p} {v}");
    }

    #[test]
    fn no_force_above_the_ground_and_no_pull_or_push_along_the_slip() {
        let c = GroundContact::CRAZYFLIE;
        let above = c.force(
            0.5,
            &Vector3::new(0.0, 0.0, 0.5),
            &Vector3::new(1.0, 0.0, 5.0),
        );
        assert_eq!(above, Vector3::zeros());
        // Leaving fast: the damper would pull; the clamp gives zero.
        let leaving = c.force(
            0.0,
            &Vector3::new(0.0, 0.0, 1e-4),
            &Vector3::new(0.0, 0.0, -1.0),
        );
        assert_eq!(leaving, Vector3::zeros());
        // Sliding: friction mu N against the slip, above the slip speed.
        let f = c.force(
            0.0,
            &Vector3::new(0.0, 0.0, 1e-4),
            &Vector3::new(0.3, -0.4, 0.0),
        );
        let normal = c.stiffness * 1e-4;
        assert!((f.z + normal).abs() < 1e-15);
        let expected = Vector3::new(-0.6, 0.8, 0.0) * (c.friction * normal);
        assert!(
            (Vector3::new(f.x, f.y, 0.0) - expected).norm() < 1e-15,
            "{f}"
        );
    }

    #[test]
    fn a_level_drone_resting_on_its_arms_carries_its_weight_with_no_moment_and_a_tilt_is_righted() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let c = GroundContact::CRAZYFLIE;
        // Level, the four hubs and the centre sink alike and share the weight:
        // the depth is m g / (5 k).
        let depth = p.mass * p.gravity / (5.0 * c.stiffness);
        let mut state = State::at_rest();
        state.position.z = depth; // ground at z = 0: no cancellation in the depth
        let w = c.wrench(0.0, &state, &contact_points(&layout));
        assert!(
            (w.force.z + p.mass * p.gravity).abs() < 1e-15,
            "{}",
            w.force
        );
        assert!(w.moment.norm() < 1e-18, "{}", w.moment);
        // Rolled a little right (starboard down): starboard hubs sink deeper and the
        // moment about e1 is negative, rolling it back.
        let angle: f64 = 0.01;
        state.rotation = Matrix3::new(
            1.0,
            0.0,
            0.0,
            0.0,
            angle.cos(),
            -angle.sin(),
            0.0,
            angle.sin(),
            angle.cos(),
        );
        let w = c.wrench(0.0, &state, &contact_points(&layout));
        assert!(w.moment.x < 0.0, "{}", w.moment);
    }

    #[test]
    fn out_of_range_contact_parameters_are_refused() {
        assert_eq!(GroundContact::CRAZYFLIE.validate(), Ok(()));
        let bad = GroundContact {
            stiffness: 0.0,
            ..GroundContact::CRAZYFLIE
        };
        assert_eq!(bad.validate().unwrap_err().name, "stiffness");
        let bad = GroundContact {
            friction: -0.1,
            ..GroundContact::CRAZYFLIE
        };
        assert_eq!(bad.validate().unwrap_err().name, "friction");
        let bad = GroundContact {
            slip_speed: f64::NAN,
            ..GroundContact::CRAZYFLIE
        };
        assert_eq!(bad.validate().unwrap_err().name, "slip_speed");
    }
}
