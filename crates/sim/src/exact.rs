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
    /// documentation applies (never for a closed-loop run).
    pub fn of(spec: &RunSpec) -> ExactSolution {
        // A controller flies the run: its (unused) open-loop rotors say
        // nothing about the motion.
        if spec.controller.is_some() {
            return ExactSolution {
                position: None,
                attitude: None,
            };
        }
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
    use crate::dynamics::Model;
    use crate::so3::hat as skew;
    use crate::test_specs;
    use crate::{Integrator, Simulation, so3};

    /// Largest mismatch, over `times`, between a law and the equations of
    /// motion of `model` under `wrench`, by central differences of the law
    /// itself: `Rdot - R hat(w)`, `wdot - J^-1 (tau - w x J w)` (both per
    /// second) and `xddot - (g e3 - T/m R e3)` (m/s^2), each relative to
    /// the size of its terms. This is a derivation independent of the
    /// closed forms: it knows only the model's right-hand side.
    fn equation_residuals(e: &ExactSolution, spec: &RunSpec, times: &[f64]) -> [f64; 3] {
        let model = Model::new(spec.params);
        let RotorCommand::Constant(rpm) = spec.rotors else {
            panic!("constant rotors")
        };
        let wrench = Wrench::from_rotors(&spec.params, &RotorLayout::of(&spec.params), &rpm);
        let mut worst = [0.0f64; 3];
        for &t in times {
            // h = 1e-5 s: truncation h^2/6 |w|^2 ~ 4e-9 relative at |w| =
            // 15 rad/s, roundoff ~1e-16 / h ~ 1e-11.
            let h = 1e-5;
            if let Some(r) = e.rotation(t) {
                let w = e.body_rate(t).unwrap();
                let rdot = (e.rotation(t + h).unwrap() - e.rotation(t - h).unwrap()) / (2.0 * h);
                let scale = w.norm().max(1.0);
                worst[0] = worst[0].max((rdot - r * skew(&w)).amax() / scale);
                let wdot = (e.body_rate(t + h).unwrap() - e.body_rate(t - h).unwrap()) / (2.0 * h);
                let expected = model.angular_acceleration(&w, &wrench);
                let scale = expected.norm().max(w.norm_squared()).max(1.0);
                worst[1] = worst[1].max((wdot - expected).norm() / scale);
            }
            if let Some(x) = e.position(t) {
                // x is quadratic in t: the second difference is exact up to
                // roundoff, 1e-16 |x| / h^2 ~ 1e-9 at h = 1e-3 s.
                let h = 1e-3;
                let xddot =
                    (e.position(t + h).unwrap() - x * 2.0 + e.position(t - h).unwrap()) / (h * h);
                let rotation = e.rotation(t).unwrap_or(spec.initial.rotation);
                let expected = model.acceleration(&rotation, &wrench);
                worst[2] = worst[2].max((xddot - expected).norm() / expected.norm().max(1.0));
            }
        }
        worst
    }

    #[test]
    fn each_law_is_found_where_its_conditions_hold() {
        let law = |spec: &RunSpec| {
            let e = ExactSolution::of(spec);
            (e.position_law(), e.attitude_law())
        };
        let spin_e3 = Some("spin about body e3 under constant torque");
        let fixed = Some("constant thrust along a fixed axis");
        assert_eq!(law(&test_specs::yaw()), (fixed, spin_e3));
        assert_eq!(law(&test_specs::ascend()), (fixed, spin_e3));
        assert_eq!(law(&test_specs::tumble()), (Some("free fall"), None));
        assert_eq!(law(&test_specs::spin()), (Some("free fall"), None));
        // A rate off e3 under thrust: neither law holds.
        let mut off_axis = test_specs::ascend();
        off_axis.initial.body_rate.x = 0.1;
        assert_eq!(law(&off_axis), (None, None));
    }

    #[test]
    fn yaw_law_satisfies_the_equations_of_motion() {
        // The law is checked against the model's right-hand side, not
        // against its own formula: Rdot = R hat(w), J wdot = tau - w x Jw,
        // xddot = g e3 - T/m R e3 (= 0 at hover thrust). Tolerances from
        // the difference quotients (see `equation_residuals`): measured
        // 3e-9, 1e-12 and 0; a yaw law off by a factor in t^2 gives ~1.
        let spec = test_specs::yaw();
        let e = ExactSolution::of(&spec);
        let [rotation, rate, position] = equation_residuals(&e, &spec, &[0.5, 1.7, 2.9]);
        assert!(rotation < 1e-8, "Rdot: {rotation:e}");
        assert!(rate < 1e-10, "wdot: {rate:e}");
        assert!(position < 1e-8, "xddot: {position:e}");
        // And it starts where the run does.
        assert_eq!(e.rotation(0.0), Some(spec.initial.rotation));
        assert_eq!(e.position(0.0), Some(spec.initial.position));
        assert_eq!(e.body_rate(0.0), Some(spec.initial.body_rate));
    }

    #[test]
    fn ascent_law_satisfies_the_equations_of_motion() {
        let spec = test_specs::ascend();
        let e = ExactSolution::of(&spec);
        let [rotation, rate, position] = equation_residuals(&e, &spec, &[0.3, 2.0]);
        assert!(rotation == 0.0 && rate == 0.0, "{rotation:e} {rate:e}");
        // Measured 4e-10: roundoff 1e-16 |x| / h^2 on a climb of ~4 m.
        assert!(position < 1e-8, "xddot: {position:e}");
        assert!(e.position(2.0).unwrap().z < -2.0, "it climbs");
    }

    #[test]
    fn free_fall_is_the_parabola() {
        let spec = test_specs::tumble();
        let t = 0.7;
        let expected = spec.initial.position
            + spec.initial.velocity * t
            + Vector3::new(0.0, 0.0, spec.params.gravity) * (0.5 * t * t);
        assert_eq!(ExactSolution::of(&spec).position(t), Some(expected));
    }

    #[test]
    fn rkmk4_matches_the_laws_it_should() {
        // Every case here is integrated exactly by RKMK4 in real numbers
        // (x quadratic in t; w along e3 and linear in t, so the commutator
        // terms vanish), so only roundoff remains, summed over 3,000 steps:
        // measured 9.6e-14 m (on a climb of ~10 m) and 7.3e-13 rad (on a
        // yaw of ~23 rad, whose ulp is 3.6e-15). 1e-12 m and 2e-12 rad hold
        // with margins of ten and three; any truncation error (a first-order
        // term a h t / 2 is 8e-3 rad here) is far above them.
        let mut worst = (0.0f64, 0.0f64);
        for spec in [
            test_specs::yaw(),
            test_specs::ascend(),
            test_specs::tumble(),
        ] {
            let e = ExactSolution::of(&spec);
            for s in Simulation::new(&spec) {
                let s = s.unwrap();
                let dx = (s.state.position - e.position(s.t).unwrap()).norm();
                worst.0 = worst.0.max(dx);
                if let Some(r) = e.rotation(s.t) {
                    let da = so3::angle(&(r.transpose() * s.state.rotation));
                    worst.1 = worst.1.max(da);
                }
            }
        }
        println!(
            "largest position error {:e} m, attitude {:e} rad",
            worst.0, worst.1
        );
        assert!(worst.0 < 1e-12, "position error {:e}", worst.0);
        assert!(worst.1 < 2e-12, "attitude error {:e}", worst.1);
    }

    #[test]
    fn axisymmetric_precession_satisfies_the_equations() {
        let mut spec = test_specs::spin();
        spec.params.inertia = [1.4e-5, 1.4e-5, 2.2e-5];
        let e = ExactSolution::of(&spec);
        assert_eq!(
            e.attitude_law(),
            Some("torque-free axisymmetric precession")
        );
        // At t = 0 the law starts where the run does.
        assert!((e.rotation(0.0).unwrap() - spec.initial.rotation).amax() < 1e-15);
        assert!((e.body_rate(0.0).unwrap() - spec.initial.body_rate).norm() < 1e-12);
        // Rdot = R hat(w) and J wdot = -w x Jw, by central differences:
        // measured 3e-10 and 2e-11 (truncation at h = 1e-5 s).
        let [rotation, rate, position] = equation_residuals(&e, &spec, &[0.4, 1.3, 3.1]);
        assert!(rotation < 1e-8, "Rdot: {rotation:e}");
        assert!(rate < 1e-10, "wdot: {rate:e}");
        assert!(position < 1e-8, "xddot: {position:e}");
        // And a rkmk4 run follows it: its own error at h |w| ~ 0.004,
        // ~(h|w|)^5 a step over 4,000 steps, is ~1e-10.
        spec.integrator = Integrator::Rkmk4;
        for s in Simulation::new(&spec) {
            let s = s.unwrap();
            let da = so3::angle(&(e.rotation(s.t).unwrap().transpose() * s.state.rotation));
            assert!(da < 1e-9, "t={} da={da}", s.t);
        }
    }
}
