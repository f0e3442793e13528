//! Closed-form motions (`shared/physics.md`, "Exact solutions"), found from
//! a run's spec rather than its name, so that a scenario file with the same
//! physics gets the same reference as the built-in it copies.
//!
//! Two laws for the centre of mass and two for the attitude are known:
//!
//! - **Constant acceleration**: where the thrust is zero throughout (free
//!   fall, any tumbling) `x = x0 + v0 t + g e3 t^2/2`; where the attitude is
//!   a spin about body e3 (below), the thrust direction `R e3 = R0 e3` is
//!   fixed too and `x = x0 + v0 t + (g e3 - T/m R0 e3) t^2/2` (hover, ascent,
//!   constant yaw torque).
//! - **Spin about body e3** under constant rotor speeds whose torque lies
//!   along body e3, from a body rate along e3: `w = (0, 0, w30 + tau3 t/J3)`,
//!   `R = R0 Rz(w30 t + tau3 t^2/(2 J3))`, since `w x Jw = 0` for such `w`.
//! - **Torque-free axisymmetric body** (`J1 = J2 = Ip`):
//!   `R(t) = exp(t hat(L)/Ip) R0 exp(-t Omega_b hat(e3))` with the inertial
//!   angular momentum `L = R0 J w0` and `Omega_b = (J3 - Ip) w30 / Ip`;
//!   differentiating gives `R^T Rdot = hat(J w/Ip - Omega_b e3) = hat(w)`.
//!
//! Nothing here does I/O.

use nalgebra::{Matrix3, Vector3};

use super::dynamics::Wrench;
use super::rotors::{RotorCommand, RotorLayout};
use super::run::RunSpec;
use super::so3::exp;

/// Largest in-plane torque, relative to `d T + |tau3|`, still taken as
/// zero: rotor pairs that balance exactly in real numbers (yaw: rotors 1, 3
/// at one speed and 2, 4 at another) leave a few ulps of roll and pitch
/// torque after the floating-point sum over the rotors.
const IN_PLANE_TORQUE_TOLERANCE: f64 = 1e-12;

/// The centre-of-mass law: `x = x0 + v0 t + a t^2 / 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ConstantAcceleration {
    what: &'static str,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    acceleration: Vector3<f64>,
}

/// The attitude laws.
#[derive(Debug, Clone, Copy, PartialEq)]
enum AttitudeLaw {
    /// `R = R0 Rz(w30 t + alpha t^2/2)`, `w = (0, 0, w30 + alpha t)`.
    SpinAboutBodyE3 {
        rotation: Matrix3<f64>,
        rate: f64,
        /// Angular acceleration `tau3 / J3`, rad/s^2.
        acceleration: f64,
    },
    /// `R = exp(t hat(L)/Ip) R0 exp(-t Omega_b hat(e3))`.
    AxisymmetricFree {
        rotation: Matrix3<f64>,
        /// `L / Ip`, inertial, rad/s.
        momentum_over_inertia: Vector3<f64>,
        /// `Omega_b`, rad/s.
        body_precession: f64,
    },
}

/// What is known in closed form about a run: its centre of mass, its
/// attitude, both or neither.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactSolution {
    position: Option<ConstantAcceleration>,
    attitude: Option<AttitudeLaw>,
}

impl ExactSolution {
    /// The exact motion of `spec`, where one of the laws in the module
    /// documentation applies.
    pub fn of(spec: &RunSpec) -> ExactSolution {
        let params = &spec.params;
        let initial = &spec.initial;
        let layout = RotorLayout::of(params);
        let no_thrust = params.thrust_coefficient == 0.0
            || spec.rotors.all_speeds().iter().all(|&rpm| rpm == 0.0);

        let mut attitude = None;
        let mut thrust_along_fixed_e3 = None;
        if let RotorCommand::Constant(rpm) = &spec.rotors {
            let wrench = Wrench::from_rotors(params, &layout, rpm);
            let scale = params.arm_length * wrench.thrust_total + wrench.torque.z.abs();
            let in_plane = wrench.torque.x.hypot(wrench.torque.y);
            let w = initial.body_rate;
            if in_plane <= IN_PLANE_TORQUE_TOLERANCE * scale && w.x == 0.0 && w.y == 0.0 {
                attitude = Some(AttitudeLaw::SpinAboutBodyE3 {
                    rotation: initial.rotation,
                    rate: w.z,
                    acceleration: wrench.torque.z / params.inertia[2],
                });
                thrust_along_fixed_e3 = Some(wrench.thrust_total);
            }
        }
        let [j1, j2, j3] = params.inertia;
        if attitude.is_none() && j1 == j2 && spec.is_torque_free() {
            let w = initial.body_rate;
            let momentum = initial.rotation * (params.inertia_matrix() * w);
            attitude = Some(AttitudeLaw::AxisymmetricFree {
                rotation: initial.rotation,
                momentum_over_inertia: momentum / j1,
                body_precession: (j3 - j1) * w.z / j1,
            });
        }

        let gravity = Vector3::new(0.0, 0.0, params.gravity);
        let position = if no_thrust {
            Some(("free fall", gravity))
        } else {
            thrust_along_fixed_e3.map(|thrust| {
                let down = initial.rotation.column(2).into_owned();
                (
                    "constant thrust along a fixed axis",
                    gravity - down * (thrust / params.mass),
                )
            })
        }
        .map(|(what, acceleration)| ConstantAcceleration {
            what,
            position: initial.position,
            velocity: initial.velocity,
            acceleration,
        });
        ExactSolution { position, attitude }
    }

    /// Centre-of-mass position at `t`, m, inertial NED, where known.
    pub fn position(&self, t: f64) -> Option<Vector3<f64>> {
        self.position
            .map(|p| p.position + p.velocity * t + p.acceleration * (0.5 * t * t))
    }

    /// Rotation body to inertial at `t`, where known.
    pub fn rotation(&self, t: f64) -> Option<Matrix3<f64>> {
        self.attitude.map(|law| match law {
            AttitudeLaw::SpinAboutBodyE3 {
                rotation,
                rate,
                acceleration,
            } => {
                rotation
                    * exp(&Vector3::new(
                        0.0,
                        0.0,
                        rate * t + 0.5 * acceleration * t * t,
                    ))
            }
            AttitudeLaw::AxisymmetricFree {
                rotation,
                momentum_over_inertia,
                body_precession,
            } => {
                exp(&(momentum_over_inertia * t))
                    * rotation
                    * exp(&Vector3::new(0.0, 0.0, -body_precession * t))
            }
        })
    }

    /// Body angular velocity at `t`, rad/s, body frame, where known.
    pub fn body_rate(&self, t: f64) -> Option<Vector3<f64>> {
        match self.attitude? {
            AttitudeLaw::SpinAboutBodyE3 {
                rate, acceleration, ..
            } => Some(Vector3::new(0.0, 0.0, rate + acceleration * t)),
            AttitudeLaw::AxisymmetricFree {
                momentum_over_inertia,
                body_precession,
                ..
            } => {
                // vee(R^T Rdot) of the law: R^T L/Ip - Omega_b e3.
                let r = self.rotation(t)?;
                Some(
                    r.transpose() * momentum_over_inertia - Vector3::new(0.0, 0.0, body_precession),
                )
            }
        }
    }

    /// One line naming the centre-of-mass law, where there is one.
    pub fn position_law(&self) -> Option<&'static str> {
        self.position.map(|p| p.what)
    }

    /// One line naming the attitude law, where there is one.
    pub fn attitude_law(&self) -> Option<&'static str> {
        self.attitude.map(|law| match law {
            AttitudeLaw::SpinAboutBodyE3 { .. } => "spin about body e3 under constant torque",
            AttitudeLaw::AxisymmetricFree { .. } => "torque-free axisymmetric precession",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::sim::so3::hat as skew;
    use crate::sim::{Integrator, Simulation, so3};

    fn built_in(name: &str) -> RunSpec {
        Scenario::built_in(name).unwrap().unwrap().spec
    }

    #[test]
    fn laws_found_for_the_built_ins() {
        let law = |n| {
            let e = ExactSolution::of(&built_in(n));
            (e.position_law(), e.attitude_law())
        };
        let spin_e3 = Some("spin about body e3 under constant torque");
        let fixed = Some("constant thrust along a fixed axis");
        assert_eq!(law("yaw"), (fixed, spin_e3));
        assert_eq!(law("ascend"), (fixed, spin_e3));
        assert_eq!(law("hover"), (fixed, spin_e3));
        assert_eq!(law("tumble"), (Some("free fall"), None));
        assert_eq!(law("spin"), (Some("free fall"), None));
        assert_eq!(law("flip"), (Some("free fall"), None));
    }

    #[test]
    fn yaw_law_matches_physics_md() {
        // w = (0, 0, tau3 t / J3), yaw angle tau3 t^2 / (2 J3), x constant.
        let spec = built_in("yaw");
        let e = ExactSolution::of(&spec);
        let layout = RotorLayout::of(&spec.params);
        let RotorCommand::Constant(rpm) = spec.rotors else {
            panic!("yaw has constant rotors")
        };
        let tau3 = Wrench::from_rotors(&spec.params, &layout, &rpm).torque.z;
        let j3 = spec.params.inertia[2];
        let t = 2.5;
        let yaw = so3::to_euler_zyx(&e.rotation(t).unwrap())[2];
        let expected = (tau3 * t * t / (2.0 * j3) + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!((yaw - expected).abs() < 1e-12, "{yaw} vs {expected}");
        assert_eq!(
            e.body_rate(t).unwrap(),
            Vector3::new(0.0, 0.0, tau3 * t / j3)
        );
        let drift = (e.position(t).unwrap() - spec.initial.position).norm();
        assert!(drift < 1e-12, "{drift}");
    }

    #[test]
    fn ascent_climbs_at_g_minus_thrust_over_mass() {
        let spec = built_in("ascend");
        let p = &spec.params;
        let zddot = p.gravity - 4.0 * p.thrust_coefficient * 16000.0f64.powi(2) / p.mass;
        let z = ExactSolution::of(&spec).position(2.0).unwrap().z;
        assert!((z - 0.5 * zddot * 4.0).abs() < 1e-12, "{z}");
        assert!(zddot < -2.0, "climbs: {zddot}");
    }

    #[test]
    fn free_fall_is_the_parabola() {
        let spec = built_in("tumble");
        let t = 0.7;
        let expected = spec.initial.position
            + spec.initial.velocity * t
            + Vector3::new(0.0, 0.0, spec.params.gravity) * (0.5 * t * t);
        assert_eq!(ExactSolution::of(&spec).position(t), Some(expected));
    }

    #[test]
    fn rkmk4_matches_the_laws_it_should() {
        for name in ["yaw", "ascend", "tumble"] {
            let spec = built_in(name);
            let e = ExactSolution::of(&spec);
            for s in Simulation::new(&spec) {
                let s = s.unwrap();
                let dx = (s.state.position - e.position(s.t).unwrap()).norm();
                assert!(dx < 1e-9, "{name} t={} dx={dx}", s.t);
                if let Some(r) = e.rotation(s.t) {
                    let da = so3::angle(&(r.transpose() * s.state.rotation));
                    assert!(da < 1e-9, "{name} t={} da={da}", s.t);
                }
            }
        }
    }

    #[test]
    fn axisymmetric_precession_satisfies_the_equations() {
        let mut spec = built_in("spin");
        spec.params.inertia = [1.4e-5, 1.4e-5, 2.2e-5];
        let e = ExactSolution::of(&spec);
        assert_eq!(
            e.attitude_law(),
            Some("torque-free axisymmetric precession")
        );
        // At t = 0 the law starts where the run does.
        assert!((e.rotation(0.0).unwrap() - spec.initial.rotation).amax() < 1e-15);
        assert!((e.body_rate(0.0).unwrap() - spec.initial.body_rate).norm() < 1e-12);
        // Rdot = R hat(w), by central differences.
        let (t, h) = (1.3, 1e-5);
        let rdot = (e.rotation(t + h).unwrap() - e.rotation(t - h).unwrap()) / (2.0 * h);
        let rhs = e.rotation(t).unwrap() * skew(&e.body_rate(t).unwrap());
        assert!((rdot - rhs).amax() < 1e-7, "{}", (rdot - rhs).amax());
        // And a fine rkmk4 run follows it.
        spec.integrator = Integrator::Rkmk4;
        for s in Simulation::new(&spec) {
            let s = s.unwrap();
            let da = so3::angle(&(e.rotation(s.t).unwrap().transpose() * s.state.rotation));
            assert!(da < 1e-9, "t={} da={da}", s.t);
        }
    }
}
