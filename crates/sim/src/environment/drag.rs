//! Aerodynamic drag relative to the air: rotor drag (the H-force) and
//! body drag, linear and quadratic.
//!
//! Everything uses the airspeed in the body frame, `v_b = R^T (v - wind)`,
//! with v the inertial velocity and wind the air's inertial velocity.
//!
//! Rotor drag (RotorPy, Folk et al. 2023, `multirotor.py`, after
//! Kai et al. 2017): at hub i, at `r_i` in the body frame, spinning at
//! `Omega_i` rad/s, `H_i = -|Omega_i| K (v_b + w x r_i)` with
//! `K = diag(kd, kd, kz)`. Its moment about the centre of mass is
//! `sum r_i x H_i`. RotorPy's Crazyflie values (`crazyflie_params.py`,
//! after Förster 2015, "System identification of the Crazyflie 2.0"):
//! `k_d = 10.2506e-7`, `k_z = 7.553e-7` N s/(m rad), with Omega in rad/s;
//! the crate's rpm convert exactly as `Omega = rpm 2 pi / 60`.
//!
//! Body drag: `F = -C_lin v_b - C_quad |v_b| v_b` in the body frame, with
//! per-axis coefficients `C_lin = diag(c)` N s/m and `C_quad = diag(c)`
//! N s^2/m^2 (RotorPy's form of the quadratic term: the magnitude is the
//! airspeed's norm, so the force on a straight path grows as its square).
//! Both default to zero (off), as RotorPy's Crazyflie `c_Dx, c_Dy, c_Dz` do.

use nalgebra::{Matrix3, Vector3};

use crate::RotorLayout;

/// rad/s per rpm: `2 pi / 60`.
pub const RAD_PER_S_PER_RPM: f64 = std::f64::consts::TAU / 60.0;

/// RotorPy's Crazyflie rotor drag in the rotor plane, kd, N s/(m rad).
pub const CRAZYFLIE_ROTOR_DRAG_INPLANE: f64 = 10.2506e-7;
/// RotorPy's Crazyflie rotor drag along the rotor axis, kz, N s/(m rad).
pub const CRAZYFLIE_ROTOR_DRAG_AXIAL: f64 = 7.553e-7;

/// A drag coefficient that is negative or not finite.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("drag coefficient {name} = {value}: expected a finite number >= 0")]
pub struct BadDragCoefficient {
    /// Which coefficient.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
}

/// Drag coefficients, body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drag {
    /// Rotor drag kd in the rotor plane (body e1, e2), N s/(m rad).
    pub rotor_inplane: f64,
    /// Rotor drag kz along the rotor axis (body e3), N s/(m rad).
    pub rotor_axial: f64,
    /// Linear body drag per body axis, N s/m.
    pub body_linear: [f64; 3],
    /// Quadratic body drag per body axis, N s^2/m^2.
    pub body_quadratic: [f64; 3],
}

/// Drag force and moment on the body, body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragWrench {
    /// Force, N, body frame.
    pub force: Vector3<f64>,
    /// Moment about the centre of mass, N m, body frame.
    pub moment: Vector3<f64>,
}

impl Drag {
    /// No drag at all.
    pub const NONE: Drag = Drag {
        rotor_inplane: 0.0,
        rotor_axial: 0.0,
        body_linear: [0.0; 3],
        body_quadratic: [0.0; 3],
    };

    /// RotorPy's Crazyflie rotor drag, no body drag.
    pub const CRAZYFLIE_ROTORS: Drag = Drag {
        rotor_inplane: CRAZYFLIE_ROTOR_DRAG_INPLANE,
        rotor_axial: CRAZYFLIE_ROTOR_DRAG_AXIAL,
        body_linear: [0.0; 3],
        body_quadratic: [0.0; 3],
    };

    /// Checks every coefficient is finite and `>= 0`.
    pub fn validate(&self) -> Result<(), BadDragCoefficient> {
        let named = [
            ("rotor_inplane", self.rotor_inplane),
            ("rotor_axial", self.rotor_axial),
            ("body_linear[0]", self.body_linear[0]),
            ("body_linear[1]", self.body_linear[1]),
            ("body_linear[2]", self.body_linear[2]),
            ("body_quadratic[0]", self.body_quadratic[0]),
            ("body_quadratic[1]", self.body_quadratic[1]),
            ("body_quadratic[2]", self.body_quadratic[2]),
        ];
        match named.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            Some(&(name, value)) => Err(BadDragCoefficient { name, value }),
            None => Ok(()),
        }
    }

    /// Body drag `-C_lin v_b - C_quad |v_b| v_b`, N, body frame, at body
    /// airspeed `v_b` m/s.
    pub fn body_force(&self, airspeed_body: &Vector3<f64>) -> Vector3<f64> {
        let speed = airspeed_body.norm();
        Vector3::from_fn(|i, _| {
            let v = airspeed_body[i];
            -self.body_linear[i] * v - self.body_quadratic[i] * speed * v
        })
    }

    /// Rotor H-forces and their moment, plus body drag: the whole drag
    /// wrench at body airspeed `v_b` m/s, body rate `w` rad/s and rotor
    /// speeds `rpm` (body frame throughout).
    pub fn wrench(
        &self,
        layout: &RotorLayout,
        rpm: &[f64; 4],
        airspeed_body: &Vector3<f64>,
        body_rate: &Vector3<f64>,
    ) -> DragWrench {
        let k = Matrix3::from_diagonal(&Vector3::new(
            self.rotor_inplane,
            self.rotor_inplane,
            self.rotor_axial,
        ));
        let mut force = self.body_force(airspeed_body);
        let mut moment = Vector3::zeros();
        for (speed, r) in rpm.iter().zip(&layout.positions) {
            let omega = speed.abs() * RAD_PER_S_PER_RPM;
            let hub_airspeed = airspeed_body + body_rate.cross(r);
            let h = -(k * hub_airspeed) * omega;
            force += h;
            moment += r.cross(&h);
        }
        DragWrench { force, moment }
    }
}

/// Body-frame airspeed `v_b = R^T (v - wind)`, m/s, from the rotation R
/// (body to inertial), the inertial velocity and the wind, m/s.
pub fn airspeed_body(
    rotation: &Matrix3<f64>,
    velocity: &Vector3<f64>,
    wind: &Vector3<f64>,
) -> Vector3<f64> {
    rotation.transpose() * (velocity - wind)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::VehicleParams;

    const M: f64 = 0.027;
    const G: f64 = 9.81;

    /// One classical RK4 step of `dv/dt = f(v)`.
    fn rk4(v: f64, h: f64, f: &impl Fn(f64) -> f64) -> f64 {
        let k1 = f(v);
        let k2 = f(v + 0.5 * h * k1);
        let k3 = f(v + 0.5 * h * k2);
        let k4 = f(v + h * k3);
        v + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    }

    /// Falls along NED +z for `n` steps of `h` s from rest, the drag from
    /// `Drag::body_force` (level body, still air), and returns the largest
    /// error against `exact(t)`.
    fn fall_error(drag: &Drag, h: f64, n: usize, exact: impl Fn(f64) -> f64) -> (f64, f64) {
        let accel = |v: f64| G + drag.body_force(&Vector3::new(0.0, 0.0, v)).z / M;
        let (mut v, mut worst) = (0.0, 0.0_f64);
        for k in 1..=n {
            v = rk4(v, h, &accel);
            worst = worst.max((v - exact(k as f64 * h)).abs());
        }
        (v, worst)
    }

    #[test]
    fn a_linear_drag_fall_approaches_m_g_over_k_exponentially() {
        let k = 0.01; // N s/m
        let drag = Drag {
            body_linear: [0.0, 0.0, k],
            ..Drag::NONE
        };
        let terminal = M * G / k; // 26.487 m/s
        let tau = M / k; // 2.7 s
        let exact = |t: f64| terminal * -(-t / tau).exp_m1();
        // RK4 on a linear law: local error (h/tau)^5/120 relative; 10^4
        // steps of 1 ms over 10 s sum to about 1e-14 of terminal; roundoff
        // dominates (a few ulp of 26 m/s a step). Bound 1e-12 m/s.
        let (v, worst) = fall_error(&drag, 1e-3, 10_000, exact);
        eprintln!("linear drag: v(10 s) = {v} m/s, worst error {worst:e} m/s, terminal {terminal}");
        assert!(worst < 1e-12, "{worst}"); // measured 7.5e-14
        // At terminal speed the drag balances the weight exactly.
        let f = drag.body_force(&Vector3::new(0.0, 0.0, terminal));
        assert!((f.z + M * G).abs() < 1e-15, "{f}");
    }

    #[test]
    fn a_quadratic_drag_fall_follows_vt_tanh_g_t_over_vt() {
        let c = 1e-3; // N s^2/m^2
        let drag = Drag {
            body_quadratic: [0.0, 0.0, c],
            ..Drag::NONE
        };
        let vt = (M * G / c).sqrt(); // 16.27 m/s
        let exact = |t: f64| vt * (G * t / vt).tanh();
        let (v, worst) = fall_error(&drag, 1e-3, 10_000, exact);
        eprintln!("quadratic drag: v(10 s) = {v} m/s, worst error {worst:e} m/s, vt {vt}");
        assert!(worst < 1e-12, "{worst}"); // measured 4.6e-14
        assert!((v - vt).abs() < 1e-3 * vt);
    }

    #[test]
    fn no_rotor_drag_at_zero_airspeed_and_rates() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let rpm = [p.hover_rpm(), 20_000.0, 5_000.0, 21_702.0];
        let w = Drag::CRAZYFLIE_ROTORS.wrench(&layout, &rpm, &Vector3::zeros(), &Vector3::zeros());
        assert_eq!(w.force, Vector3::zeros());
        assert_eq!(w.moment, Vector3::zeros());
    }

    #[test]
    fn a_symmetric_x_layout_in_a_pure_climb_feels_axial_drag_and_no_moment() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let rpm = [p.hover_rpm(); 4];
        let climb = Vector3::new(0.0, 0.0, -2.0); // 2 m/s up, NED
        let w = Drag::CRAZYFLIE_ROTORS.wrench(&layout, &rpm, &climb, &Vector3::zeros());
        // Each hub: H = -|Omega| kz v_z e3, Omega in rad/s, along +e3 (down).
        let omega = p.hover_rpm() * std::f64::consts::PI / 30.0;
        let expected = 4.0 * omega * CRAZYFLIE_ROTOR_DRAG_AXIAL * 2.0;
        eprintln!(
            "rotor drag in a 2 m/s climb at hover: {} N (weight {} N)",
            w.force.z,
            M * G
        );
        assert_eq!(w.force.x, 0.0);
        assert_eq!(w.force.y, 0.0);
        assert!(
            (w.force.z - expected).abs() < 1e-16,
            "{} {expected}",
            w.force.z
        );
        assert!(w.moment.norm() < 1e-20, "{}", w.moment);
    }

    #[test]
    fn forward_flight_rotor_drag_opposes_the_airspeed_and_yaw_rate_drag_opposes_the_yaw() {
        let p = VehicleParams::default();
        let layout = RotorLayout::of(&p);
        let rpm = [p.hover_rpm(); 4];
        let omega = p.hover_rpm() * RAD_PER_S_PER_RPM;
        let forward = Vector3::new(3.0, 0.0, 0.0);
        let w = Drag::CRAZYFLIE_ROTORS.wrench(&layout, &rpm, &forward, &Vector3::zeros());
        let expected = -4.0 * omega * CRAZYFLIE_ROTOR_DRAG_INPLANE * 3.0;
        assert!((w.force.x - expected).abs() < 1e-16);
        assert!(w.moment.norm() < 1e-20, "{}", w.moment);
        // A yaw rate: each hub moves tangentially, the H-forces give -w3 kd d^2 |Omega| 4.
        let yaw = Vector3::new(0.0, 0.0, 1.0);
        let w = Drag::CRAZYFLIE_ROTORS.wrench(&layout, &rpm, &Vector3::zeros(), &yaw);
        let d = p.arm_length;
        let expected = -4.0 * omega * CRAZYFLIE_ROTOR_DRAG_INPLANE * d * d;
        assert!(
            (w.moment.z - expected).abs() < 1e-20,
            "{} {expected}",
            w.moment.z
        );
        assert!(w.force.norm() < 1e-18, "{}", w.force);
    }

    #[test]
    fn airspeed_is_relative_to_the_wind_in_the_body_frame() {
        // Yawed 90 degrees: body e1 points east (inertial y).
        let r = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let v = airspeed_body(
            &r,
            &Vector3::new(0.0, 5.0, 0.0),
            &Vector3::new(0.0, 5.0, 1.0),
        );
        assert_eq!(v, Vector3::new(0.0, 0.0, -1.0));
        let v = airspeed_body(&r, &Vector3::new(0.0, 2.0, 0.0), &Vector3::zeros());
        assert_eq!(v, Vector3::new(2.0, 0.0, 0.0));
    }

    #[test]
    fn negative_or_non_finite_coefficients_are_refused() {
        assert_eq!(Drag::NONE.validate(), Ok(()));
        assert_eq!(Drag::CRAZYFLIE_ROTORS.validate(), Ok(()));
        let bad = Drag {
            body_quadratic: [0.0, f64::NAN, 0.0],
            ..Drag::NONE
        };
        assert_eq!(bad.validate().unwrap_err().name, "body_quadratic[1]");
        let bad = Drag {
            rotor_axial: -1e-7,
            ..Drag::NONE
        };
        assert_eq!(bad.validate().unwrap_err().name, "rotor_axial");
    }
}
