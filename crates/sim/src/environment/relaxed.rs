//! The relaxed hover on three rotors (Mueller & D'Andrea, 2014): the exact
//! steady state in which a quadrotor that has lost one rotor stays at a
//! constant altitude by spinning at a constant rate about a tilted axis.
//!
//! In a steady relaxed hover the body rate is constant, `w = omega n`, and
//! `n = R^T e3`, the inertial vertical (down) in body coordinates, stays
//! constant too (`d/dt R^T e3 = -w x R^T e3 = 0`): the body turns about the
//! inertial vertical. Euler's law with `wdot = 0` asks for the torque
//! balance `tau = w x J w`, and the vertical balance is `F n_3 = m g` (NED:
//! the thrust `-F e3_B` has the vertical component `-F n_3`). The
//! horizontal thrust `F sqrt(1 - n_3^2)` turns with the body, so the centre
//! of mass runs on a horizontal circle of radius `F_h / (m omega^2)` at
//! speed `F_h / (m omega)`.
//!
//! Our model has no rotor inertia and, with drag off, no aerodynamic torque,
//! so the only thing that can balance the rotors' torque is the gyroscopic
//! term. With the rotors beside the lost one at thrust `T` each and the
//! opposite one at `rho T` (the ratio), the torque is `T c(rho)`, and
//! `n . (w x J w) = Jn . (w x J w) = 0` give `n . c = Jn . c = 0`: so `n` is
//! along `c x Jc`, in closed form, and then `T = m g / ((2 + rho) n_3)` and
//! `omega^2 = T |c|^2 / ((n x Jn) . c)`. No Newton iteration is needed; the
//! residuals of the rotor speeds actually used are checked instead. The
//! yaw torque must come from the small difference `J2 - J1`, so for the
//! near-symmetric Crazyflie `rho` lies close to 2 (the opposite rotor,
//! which turns the same way as the lost one, cancels most of the yaw
//! torque of the two beside it); docs/relaxed-hover.md has the numbers.

use nalgebra::{Matrix3, Vector3};

use crate::dynamics::Wrench;
use crate::environment::failure::RotorHealth;
use crate::{RotorLayout, State, VehicleParams};

/// Default thrust ratio of the rotor opposite the lost one to each rotor
/// beside it: the Crazyflie's relaxed hover at about 20 degrees of tilt.
pub const DEFAULT_RATIO: f64 = 1.97;
/// Largest ratio accepted (beyond it no thrust split is meaningful).
pub const MAX_RATIO: f64 = 100.0;
/// Default top rotor speed as a multiple of the hover speed: 1.5, a
/// thrust of 2.25 times hover's (gym-pybullet-drones' Crazyflie limit,
/// 21,720 rpm at the default parameters).
pub const DEFAULT_MAX_RPM_FACTOR: f64 = 1.5;
/// Largest relative residual of the torque and vertical balances accepted.
pub const RESIDUAL_TOLERANCE: f64 = 1e-12;

/// Why no relaxed hover is found.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum RelaxedHoverError {
    /// A lost rotor outside 1..4.
    #[error("lost rotor {0}: expected 1 to 4")]
    Rotor(usize),
    /// A ratio that is negative (a negative thrust), not finite, or too large.
    #[error(
        "thrust ratio {0} of the opposite rotor to those beside the lost one: expected a number from 0 to {MAX_RATIO} (a rotor cannot pull downwards)"
    )]
    Ratio(f64),
    /// A maximum rotor speed that is not positive and finite.
    #[error("maximum rotor speed {0} rpm: expected a positive number")]
    MaxRpm(f64),
    /// The torque of this thrust split cannot be balanced by a steady spin.
    #[error(
        "no relaxed hover at thrust ratio {ratio}: the torque of the three rotors cannot be balanced by a steady spin of this body (try a ratio nearer 2 for a near-symmetric body)"
    )]
    NoBalance {
        /// The ratio asked for.
        ratio: f64,
    },
    /// A rotor would have to turn faster than the vehicle can.
    #[error(
        "no relaxed hover at thrust ratio {ratio}: rotor {rotor} would need {rpm:.0} rpm, more than the {max:.0} rpm the vehicle reaches (tilt {tilt_deg:.1} deg)"
    )]
    TooFast {
        /// The ratio asked for.
        ratio: f64,
        /// The rotor, 1..4.
        rotor: usize,
        /// The speed it would need, rpm.
        rpm: f64,
        /// The top speed, rpm.
        max: f64,
        /// The tilt of the spin axis from the vertical, degrees.
        tilt_deg: f64,
    },
    /// The balances are off by more than [`RESIDUAL_TOLERANCE`].
    #[error(
        "relaxed hover at thrust ratio {ratio}: residuals torque {torque:e}, vertical {vertical:e} exceed {RESIDUAL_TOLERANCE:e}"
    )]
    Residual {
        /// The ratio asked for.
        ratio: f64,
        /// Relative torque residual.
        torque: f64,
        /// Relative vertical residual.
        vertical: f64,
    },
}

/// The residuals of a relaxed hover, each relative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residuals {
    /// `|tau - w x J w| / |tau|`, tau from the rotor speeds as the run
    /// computes it.
    pub torque: f64,
    /// `|F n_3 - m g| / (m g)`, F from the rotor speeds as the run computes it.
    pub vertical: f64,
}

/// A relaxed hover: constant rotor speeds and the state that keeps them
/// in balance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxedHover {
    /// The lost rotor, 1..4 (its speed is 0).
    pub lost_rotor: usize,
    /// Thrust of the opposite rotor over that of each rotor beside the lost one.
    pub ratio: f64,
    /// Constant rotor speeds, rpm, rotors 1..4.
    pub rpm: [f64; 4],
    /// Spin rate about `axis`, rad/s (its sign: see [`RelaxedHover::solve`]).
    pub omega: f64,
    /// The spin axis `n = R^T e3`: the inertial down direction in the body frame.
    pub axis: Vector3<f64>,
    /// Radius of the centre of mass's horizontal circle, m.
    pub radius: f64,
    /// Speed along that circle, m/s.
    pub speed: f64,
    /// Rotation at t = 0 (row 3 is `axis`; the nose's horizontal projection
    /// points north).
    pub rotation: Matrix3<f64>,
    /// Initial velocity, m/s, NED: tangent to the circle.
    pub velocity: Vector3<f64>,
    /// From the start position to the circle's centre, m, NED (horizontal).
    pub to_centre: Vector3<f64>,
}

impl RelaxedHover {
    /// The relaxed hover with rotor `lost_rotor` (1..4) lost, the two rotors
    /// beside it (its neighbours around the X: 1 and 3 for rotor 2) at equal
    /// thrust and the opposite one (4 for rotor 2) at `ratio` times theirs,
    /// the rotors no faster than [`DEFAULT_MAX_RPM_FACTOR`] times the hover
    /// speed.
    ///
    /// The balances fix `omega^2`; of the two senses of spin, the one taken
    /// is that whose linearised Euler equations have a negative determinant:
    /// for a complex pair of eigenvalues (the Crazyflie's case) the less
    /// unstable of the two, growth rate `|lambda_real| / 2` instead of
    /// `|lambda_real|`.
    pub fn solve(
        params: &VehicleParams,
        lost_rotor: usize,
        ratio: f64,
    ) -> Result<Self, RelaxedHoverError> {
        let max_rpm = DEFAULT_MAX_RPM_FACTOR * params.hover_rpm();
        Self::solve_within(params, lost_rotor, ratio, max_rpm)
    }

    /// [`RelaxedHover::solve`] with the top rotor speed `max_rpm`, rpm.
    pub fn solve_within(
        params: &VehicleParams,
        lost_rotor: usize,
        ratio: f64,
        max_rpm: f64,
    ) -> Result<Self, RelaxedHoverError> {
        if !(1..=4).contains(&lost_rotor) {
            return Err(RelaxedHoverError::Rotor(lost_rotor));
        }
        if !(0.0..=MAX_RATIO).contains(&ratio) {
            return Err(RelaxedHoverError::Ratio(ratio));
        }
        if !(max_rpm.is_finite() && max_rpm > 0.0) {
            return Err(RelaxedHoverError::MaxRpm(max_rpm));
        }
        let no_balance = RelaxedHoverError::NoBalance { ratio };
        let shares = thrust_shares(lost_rotor, ratio);
        let layout = RotorLayout::of(params);
        // Torque per unit thrust T of the rotors beside the lost one.
        let kappa = params.moment_coefficient / params.thrust_coefficient;
        let mut c = Vector3::zeros();
        let rotors = layout.positions.iter().zip(&layout.spin_signs);
        for (share, (position, spin)) in shares.iter().zip(rotors) {
            let arm = position.cross(&Vector3::new(0.0, 0.0, -1.0));
            c += *share * (arm + Vector3::new(0.0, 0.0, spin * kappa));
        }
        let j = params.inertia_matrix();
        let along = c.cross(&(j * c));
        if along.norm() <= 1e-12 * c.norm() * (j * c).norm() {
            return Err(no_balance);
        }
        let mut axis = along.normalize();
        if axis.z < 0.0 {
            axis = -axis;
        }
        let gyro = axis.cross(&(j * axis)).dot(&c);
        if !(axis.z > 0.0 && gyro > 0.0) {
            return Err(no_balance);
        }
        let total_share: f64 = shares.iter().sum();
        let thrust = params.mass * params.gravity / (total_share * axis.z);
        let omega2 = thrust * c.norm_squared() / gyro;
        let rpm = shares.map(|s| (s * thrust / params.thrust_coefficient).sqrt());
        let tilt_deg = axis.z.clamp(-1.0, 1.0).acos().to_degrees();
        if let Some(i) = (0..4).find(|&i| rpm[i].is_nan() || rpm[i] > max_rpm) {
            return Err(RelaxedHoverError::TooFast {
                ratio,
                rotor: i + 1,
                rpm: rpm[i],
                max: max_rpm,
                tilt_deg,
            });
        }
        let magnitude = omega2.sqrt();
        let omega = if euler_determinant(&j, &(magnitude * axis)) < 0.0 {
            magnitude
        } else {
            -magnitude
        };
        let rotation = rotation_with_down(&axis);
        let force = Wrench::from_rotors(params, &layout, &rpm).thrust_total;
        // Horizontal thrust, inertial: -F R e3 without its vertical part.
        let column = rotation.column(2);
        let horizontal = Vector3::new(-force * column.x, -force * column.y, 0.0);
        let m = params.mass;
        let velocity = Vector3::new(horizontal.y, -horizontal.x, 0.0) / (m * omega);
        let hover = RelaxedHover {
            lost_rotor,
            ratio,
            rpm,
            omega,
            axis,
            radius: horizontal.norm() / (m * omega2),
            speed: horizontal.norm() / (m * magnitude),
            rotation,
            velocity,
            to_centre: horizontal / (m * omega2),
        };
        let r = hover.residuals(params);
        if !(r.torque < RESIDUAL_TOLERANCE && r.vertical < RESIDUAL_TOLERANCE) {
            return Err(RelaxedHoverError::Residual {
                ratio,
                torque: r.torque,
                vertical: r.vertical,
            });
        }
        Ok(hover)
    }

    /// The steady state starting with the centre of mass at `position`
    /// (m, NED): the circle's centre is `position + to_centre`.
    pub fn state_at(&self, position: Vector3<f64>) -> State {
        State {
            position,
            velocity: self.velocity,
            rotation: self.rotation,
            body_rate: self.body_rate(),
        }
    }

    /// The constant body rate `omega n`, rad/s, body frame.
    pub fn body_rate(&self) -> Vector3<f64> {
        self.omega * self.axis
    }

    /// Tilt of the spin axis from the vertical, degrees.
    pub fn tilt_deg(&self) -> f64 {
        self.axis.z.clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// The health of the rotors: the lost one at efficiency 0 from t = 0.
    pub fn health(&self) -> RotorHealth {
        RotorHealth::rotor_lost_at(self.lost_rotor, 0.0)
            .expect("a lost rotor in 1..4 at t = 0 is a valid schedule")
    }

    /// The balances' residuals, with the wrench the run computes from
    /// [`RelaxedHover::rpm`] and the rotation's own third row.
    pub fn residuals(&self, params: &VehicleParams) -> Residuals {
        let layout = RotorLayout::of(params);
        let wrench = Wrench::from_rotors(params, &layout, &self.rpm);
        let w = self.body_rate();
        let gyro = w.cross(&(params.inertia_matrix() * w));
        let weight = params.mass * params.gravity;
        Residuals {
            torque: (wrench.torque - gyro).norm() / wrench.torque.norm(),
            vertical: (wrench.thrust_total * self.rotation[(2, 2)] - weight).abs() / weight,
        }
    }

    /// The growth rate of the fastest-growing small disturbance of the body
    /// rate, 1/s (the largest real part of the linearised Euler equations'
    /// eigenvalues): the steady state is unstable open loop where positive.
    pub fn growth_rate(&self, params: &VehicleParams) -> f64 {
        let a = euler_linearised(&params.inertia_matrix(), &self.body_rate());
        a.complex_eigenvalues()
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Thrust of each rotor over that of a rotor beside the lost one: 0 for
/// the lost one, `ratio` for the one opposite (two places on around the X),
/// 1 for the two beside it.
pub fn thrust_shares(lost_rotor: usize, ratio: f64) -> [f64; 4] {
    let lost = lost_rotor - 1;
    let mut shares = [1.0; 4];
    shares[lost] = 0.0;
    shares[(lost + 2) % 4] = ratio;
    shares
}

/// The rotation whose third row is `down` (unit): rows are the inertial
/// axes in body coordinates, north the horizontal projection of the nose
/// (of body e2 where the nose is vertical), east `down x north`.
fn rotation_with_down(down: &Vector3<f64>) -> Matrix3<f64> {
    let nose = Vector3::x();
    let flat = nose - down.dot(&nose) * down;
    let flat = if flat.norm() > 1e-6 {
        flat
    } else {
        Vector3::y() - down.y * down
    };
    let north = flat.normalize();
    let east = down.cross(&north);
    Matrix3::from_rows(&[north.transpose(), east.transpose(), down.transpose()])
}

/// Jacobian of `wdot = J^-1 (tau - w x J w)` in w at `w`.
fn euler_linearised(j: &Matrix3<f64>, w: &Vector3<f64>) -> Matrix3<f64> {
    let inverse = Matrix3::from_diagonal(&j.diagonal().map(|v| 1.0 / v));
    let hat = |v: &Vector3<f64>| v.cross_matrix();
    -inverse * (hat(w) * j - hat(&(j * w)))
}

fn euler_determinant(j: &Matrix3<f64>, w: &Vector3<f64>) -> f64 {
    euler_linearised(j, w).determinant()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crazyflie_solution_balances_and_rotor_2_is_off() {
        let p = VehicleParams::default();
        let h = RelaxedHover::solve(&p, 2, DEFAULT_RATIO).unwrap();
        assert_eq!(h.rpm[1], 0.0);
        assert_eq!(h.rpm[0], h.rpm[2]);
        let r = h.residuals(&p);
        assert!(r.torque < 1e-14 && r.vertical < 1e-14, "{r:?}");
        let rt = h.rotation.transpose() * h.rotation - Matrix3::identity();
        assert!(rt.amax() < 1e-15 && (h.rotation.determinant() - 1.0).abs() < 1e-15);
        assert_eq!(h.rotation.transpose() * Vector3::z(), h.axis);
        // The linearisation is the derivative of the right-hand side.
        let j = p.inertia_matrix();
        let f = |w: Vector3<f64>| -(j.try_inverse().unwrap() * w.cross(&(j * w)));
        let (w, e) = (h.body_rate(), 1e-6);
        let a = euler_linearised(&j, &w);
        for k in 0..3 {
            let dw = Vector3::ith(k, e);
            let numeric = (f(w + dw) - f(w - dw)) / (2.0 * e);
            assert!(
                (numeric - a.column(k)).amax() < 1e-6 * a.amax(),
                "{numeric} {a}"
            );
        }
        eprintln!("{h:?}, growth {} 1/s", h.growth_rate(&p));
    }
}
