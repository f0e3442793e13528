//! Vehicle parameters: the Crazyflie 2.0 set by default.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Physical parameters of the quadrotor, as in the report's parameter table
/// (Luis & Le Ny 2016). Every field can be overridden from a scenario file.
///
/// The report prints the mass as 0.33 kg; that is a misprint (the vehicle
/// would need 50,600 rpm to hover against a maximum near 21,700 rpm), and
/// every published copy of this set uses 0.027 kg, which is the default here.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Total mass m, kg. Default 0.027.
    pub mass: f64,
    /// Arm length d: distance from the centre of mass to each rotor axis, m.
    /// Default 39.73e-3.
    pub arm_length: f64,
    /// Principal moments of inertia (J1, J2, J3) about the body axes e1 (nose),
    /// e2 (starboard), e3 (down), kg m^2. Default (1.395e-5, 1.436e-5, 2.173e-5).
    pub inertia: [f64; 3],
    /// Rotor thrust coefficient c_T in T_i = c_T Omega_i^2, N/rpm^2.
    /// Default 3.1582e-10.
    pub thrust_coefficient: f64,
    /// Rotor reaction-moment coefficient c_M in M_i = c_M Omega_i^2, N m/rpm^2.
    /// Default 7.9379e-12.
    pub moment_coefficient: f64,
    /// Gravitational acceleration g along +e3 of the inertial (NED) frame, m/s^2.
    /// Default 9.81.
    pub gravity: f64,
    /// Which way each rotor turns. Default the report's.
    #[serde(skip_serializing_if = "RotorSpin::is_report")]
    pub spin: RotorSpin,
}

/// The senses the four rotors turn in (rotor 1 front-right, 2 front-left,
/// 3 rear-left, 4 rear-right), which set the sign of each rotor's reaction
/// moment `s_i c_M Omega_i^2 e3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RotorSpin {
    /// The report's torque rows: rotors 1 and 3 turn clockwise seen from
    /// above (reaction moment `-e3`), 2 and 4 counter-clockwise (`+e3`).
    #[default]
    Report,
    /// The Crazyflie's, as its firmware's mixers assume: the front-right
    /// and rear-left rotors (its M1 and M3) turn counter-clockwise seen
    /// from above, the others clockwise; the mirror of the report's.
    Crazyflie,
}

impl RotorSpin {
    /// Its name in a scenario file.
    pub fn name(self) -> &'static str {
        match self {
            RotorSpin::Report => "report",
            RotorSpin::Crazyflie => "crazyflie",
        }
    }

    /// The reaction-moment signs `s_i` of rotors 1 to 4.
    pub fn signs(self) -> [f64; 4] {
        match self {
            RotorSpin::Report => [-1.0, 1.0, -1.0, 1.0],
            RotorSpin::Crazyflie => [1.0, -1.0, 1.0, -1.0],
        }
    }

    fn is_report(&self) -> bool {
        *self == RotorSpin::Report
    }
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self::CRAZYFLIE_2
    }
}

impl VehicleParams {
    /// The Crazyflie 2.0 parameter set.
    pub const CRAZYFLIE_2: VehicleParams = VehicleParams {
        mass: 0.027,
        arm_length: 39.73e-3,
        inertia: [1.395e-5, 1.436e-5, 2.173e-5],
        thrust_coefficient: 3.1582e-10,
        moment_coefficient: 7.9379e-12,
        gravity: 9.81,
        spin: RotorSpin::Report,
    };

    /// Inertia tensor J in the body frame, kg m^2 (diagonal: principal axes).
    pub fn inertia_matrix(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::from(self.inertia))
    }

    /// Rotor speed at which the four equal thrusts balance gravity,
    /// `Omega_h = sqrt(m g / (4 c_T))`, rpm.
    pub fn hover_rpm(&self) -> f64 {
        (self.mass * self.gravity / (4.0 * self.thrust_coefficient)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crazyflie_hovers_near_14480_rpm() {
        let rpm = VehicleParams::default().hover_rpm();
        assert!((rpm - 14480.0).abs() < 1.0, "{rpm}");
    }
}
