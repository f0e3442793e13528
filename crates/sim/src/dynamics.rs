//! The report's equations of motion (misprints corrected, `shared/physics.md`).

use nalgebra::{Matrix3, Vector3};

use super::params::VehicleParams;
use super::rotors::RotorLayout;
use super::state::State;

/// Net rotor force and moment, held constant over an integration step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Total thrust `sum T_i`, N, acting along body `-e3`.
    pub thrust_total: f64,
    /// Torque tau about the centre of mass, N m, body frame.
    pub torque: Vector3<f64>,
}

impl Wrench {
    /// No rotor force at all.
    pub const ZERO: Wrench = Wrench {
        thrust_total: 0.0,
        torque: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Wrench of four rotors at `rpm`, built from the rotor geometry:
    /// `T_i = c_T Omega_i^2`, `M_i = c_M Omega_i^2`,
    /// `tau = sum r_i x (-T_i e3) + s_i M_i e3`.
    pub fn from_rotors(params: &VehicleParams, layout: &RotorLayout, rpm: &[f64; 4]) -> Self {
        let mut thrust_total = 0.0;
        let mut torque = Vector3::zeros();
        for ((omega, position), spin) in rpm.iter().zip(&layout.positions).zip(&layout.spin_signs) {
            let omega2 = omega * omega;
            let thrust = params.thrust_coefficient * omega2;
            let moment = params.moment_coefficient * omega2;
            thrust_total += thrust;
            torque += position.cross(&Vector3::new(0.0, 0.0, -thrust));
            torque.z += spin * moment;
        }
        Wrench {
            thrust_total,
            torque,
        }
    }
}

/// Everything the right-hand side needs, precomputed once per run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// Inertia tensor J, kg m^2, body frame.
    pub inertia: Matrix3<f64>,
    /// Its inverse, 1/(kg m^2).
    pub inertia_inv: Matrix3<f64>,
    /// Gravity vector `g e3`, m/s^2, inertial NED.
    pub gravity: Vector3<f64>,
}

impl Model {
    /// The model of a vehicle. The inertia must be positive (checked where
    /// scenarios are read).
    pub fn new(params: VehicleParams) -> Self {
        let j = params.inertia;
        Model {
            params,
            inertia: params.inertia_matrix(),
            inertia_inv: Matrix3::from_diagonal(&Vector3::new(1.0 / j[0], 1.0 / j[1], 1.0 / j[2])),
            gravity: Vector3::new(0.0, 0.0, params.gravity),
        }
    }

    /// Inertial acceleration `xddot = g e3 - (sum T_i / m) R e3`, m/s^2.
    /// (E1L, rewritten for the inertial velocity `xdot = R u`.)
    #[inline]
    pub fn acceleration(&self, rotation: &Matrix3<f64>, wrench: &Wrench) -> Vector3<f64> {
        self.gravity - rotation.column(2) * (wrench.thrust_total / self.params.mass)
    }

    /// Body angular acceleration `wdot = J^-1 (-w x J w + tau)`, rad/s^2. (E2L)
    #[inline]
    pub fn angular_acceleration(&self, body_rate: &Vector3<f64>, wrench: &Wrench) -> Vector3<f64> {
        self.inertia_inv * (wrench.torque - body_rate.cross(&(self.inertia * body_rate)))
    }

    /// Rotational kinetic energy `w.Jw/2`, J.
    pub fn rotational_energy(&self, state: &State) -> f64 {
        0.5 * state.body_rate.dot(&(self.inertia * state.body_rate))
    }

    /// Angular momentum about the centre of mass in the inertial frame,
    /// `R J w`, kg m^2/s. Its norm equals `|J w|`.
    pub fn angular_momentum(&self, state: &State) -> Vector3<f64> {
        state.rotation * (self.inertia * state.body_rate)
    }
}
