//! The geometric tracking controller on SE(3) of Lee, Leok & McClamroch
//! (2010), "Geometric tracking control of a quadrotor UAV on SE(3)", with
//! e3 down and thrust along `-R e3` (the conventions of `shared/physics.md`
//! and [`crate::dynamics`]):
//!
//! ```text
//! ex = x - xd,  ev = v - vd
//! A  = -kx ex - kv ev - m g e3 + m xdd_d,          f = -A . (R e3)
//! b3d = -A/|A|,  b2d = (b3d x b1d)/|b3d x b1d|,    Rd = [b2d x b3d, b2d, b3d]
//! eR = vee(Rd^T R - R^T Rd)/2,                     eW = w - R^T Rd wd
//! M  = -kR eR - kW eW + w x J w - J (hat(w) R^T Rd wd - R^T Rd wd_dot)
//! ```
//!
//! with `b1d = (cos psi_d, sin psi_d, 0)`. The desired body rate `wd` and its
//! derivative `wd_dot` are the full feedforward: `hat(wd) = Rd^T Rd_dot`,
//! `hat(wd_dot) = Rd^T Rd_ddot - hat(wd)^2`, with `Rd_dot`, `Rd_ddot` from the
//! analytic first and second derivatives of `A`, `b3d`, `b2d` and `b1d`, as
//! in the paper's appendix (arXiv:1003.2005): `A_dot` and `A_ddot` use the
//! reference's jerk and snap and the error derivatives predicted by the
//! model (`ev_dot = g e3 - f/m R e3 - xdd_d`, and its derivative through
//! `f_dot`). On the reference (zero errors) this is the differential
//! flatness map. Without the feedforward (`wd = wd_dot = 0`) the attitude
//! loop has to chase a moving `Rd` by feedback alone: on a 1 m, 4 s circle
//! it lags by 4.6 cm instead of tracking to roundoff, and by 9.4 cm on a
//! 1 m x 0.6 m, 5 s figure eight (where, with the feedforward, the error
//! left is the command's zero-order hold: 5.9e-5 m at 500 Hz, first order
//! in the step). See the tests.
//!
//! Gains are per axis (diagonal matrices stored as vectors); the stability
//! proof and the Lyapunov identity in the tests are for scalar gains.

use nalgebra::{Matrix3, Vector3};

use super::law::{Actuation, ControlLaw, Gain, LawSample};
use crate::dynamics::Wrench;
use crate::params::VehicleParams;
use crate::so3::vee;
use crate::state::State;

/// Gains of the geometric controller, per axis: the diagonals of the gain
/// matrices of the law above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometricGains {
    /// Position gain kx, N/m, inertial axes.
    pub kx: Vector3<f64>,
    /// Velocity gain kv, N s/m, inertial axes.
    pub kv: Vector3<f64>,
    /// Attitude gain kR, N m, body axes.
    pub kr: Vector3<f64>,
    /// Body-rate gain kW, N m s, body axes.
    pub kw: Vector3<f64>,
}

impl GeometricGains {
    /// The published starting point: `kx = m (6.5, 6.5, 15)`,
    /// `kv = m (4, 4, 9)`, `kR = 544 J`, `kW = 46.64 J` (J the principal
    /// inertia, per axis). The attitude loop `J th'' + kW th' + kR th = 0`
    /// is then critically damped at `sqrt(544) = 23.3 rad/s`.
    pub fn default_for(params: &VehicleParams) -> Self {
        let m = params.mass;
        let j = Vector3::from(params.inertia);
        GeometricGains {
            kx: Vector3::new(6.5, 6.5, 15.0) * m,
            kv: Vector3::new(4.0, 4.0, 9.0) * m,
            kr: j * 544.0,
            kw: j * 46.64,
        }
    }
}

/// The geometric law as a [`ControlLaw`]: its state is its gains alone.
impl ControlLaw for GeometricGains {
    const NAME: &'static str = "geometric";
    const GAINS: &'static [Gain] = &[
        Gain::three("kx"),
        Gain::three("kv"),
        Gain::three("kr"),
        Gain::three("kw"),
    ];

    fn default_for(params: &VehicleParams) -> Self {
        GeometricGains::default_for(params)
    }

    fn gain(&self, name: &str) -> Option<Vector3<f64>> {
        match name {
            "kx" => Some(self.kx),
            "kv" => Some(self.kv),
            "kr" => Some(self.kr),
            "kw" => Some(self.kw),
            _ => None,
        }
    }

    fn set_gain(&mut self, name: &str, value: Vector3<f64>) -> bool {
        let slot = match name {
            "kx" => &mut self.kx,
            "kv" => &mut self.kv,
            "kr" => &mut self.kr,
            "kw" => &mut self.kw,
            _ => return false,
        };
        *slot = value;
        true
    }

    #[inline]
    fn command(&mut self, params: &VehicleParams, state: &State, reference: &Flat) -> Actuation {
        Actuation::Wrench(geometric(params, self, state, reference).wrench())
    }

    fn sample(&self, params: &VehicleParams, state: &State, reference: &Flat) -> LawSample {
        let command = geometric(params, self, state, reference);
        LawSample {
            desired_rotation: command.desired,
            position_error: command.errors.position,
            attitude_error: command.errors.attitude,
        }
    }
}

/// One sample of a flat reference trajectory: the flat outputs (position
/// and yaw) and their derivatives, at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flat {
    /// Desired position xd, m, inertial NED.
    pub position: Vector3<f64>,
    /// Its first derivative, m/s.
    pub velocity: Vector3<f64>,
    /// Second derivative, m/s^2.
    pub acceleration: Vector3<f64>,
    /// Third derivative, m/s^3.
    pub jerk: Vector3<f64>,
    /// Fourth derivative, m/s^4.
    pub snap: Vector3<f64>,
    /// Desired yaw psi_d, rad, about inertial e3 (down), from north to east.
    pub yaw: f64,
    /// Its first derivative, rad/s.
    pub yaw_rate: f64,
    /// Second derivative, rad/s^2.
    pub yaw_acceleration: f64,
}

impl Flat {
    /// Standing still at `position` with heading `yaw`.
    pub fn hold(position: Vector3<f64>, yaw: f64) -> Self {
        Flat {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
            jerk: Vector3::zeros(),
            snap: Vector3::zeros(),
            yaw,
            yaw_rate: 0.0,
            yaw_acceleration: 0.0,
        }
    }
}

/// The tracking errors of the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingErrors {
    /// Position error ex = x - xd, m, inertial.
    pub position: Vector3<f64>,
    /// Velocity error ev = v - vd, m/s, inertial.
    pub velocity: Vector3<f64>,
    /// Attitude error eR = vee(Rd^T R - R^T Rd)/2, dimensionless, body.
    pub attitude: Vector3<f64>,
    /// Body-rate error eW = w - R^T Rd wd, rad/s, body.
    pub body_rate: Vector3<f64>,
}

/// The controller's output at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Collective thrust f, N, along body `-e3`. Negative where the law asks
    /// for a downward pull that rotors cannot give (left to the mixer).
    pub thrust: f64,
    /// Moment M, N m, body frame.
    pub moment: Vector3<f64>,
    /// Desired attitude Rd, body to inertial.
    pub desired: Matrix3<f64>,
    /// Desired body rate wd, rad/s (in the desired frame).
    pub desired_rate: Vector3<f64>,
    /// Its derivative wd_dot, rad/s^2.
    pub desired_rate_dot: Vector3<f64>,
    /// The tracking errors.
    pub errors: TrackingErrors,
}

impl Command {
    /// The wrench this command asks the rotors for.
    pub fn wrench(&self) -> Wrench {
        Wrench {
            thrust_total: self.thrust,
            torque: self.moment,
        }
    }
}

impl From<Command> for Wrench {
    fn from(command: Command) -> Wrench {
        command.wrench()
    }
}

/// Below this `|A|` (N) the desired thrust direction is undefined (the law
/// asks for free fall); the current body axis `R e3` stands in for `b3d`.
const MIN_FORCE: f64 = 1e-12;

/// Below this `|b3d x b1d|` the heading is undefined (`b3d` horizontal and
/// along `b1d`); the current nose `R e1` (or, failing that, `R e2`) stands
/// in for `b1d`, held still.
const MIN_HEADING: f64 = 1e-9;

/// The geometric tracking law with full feedforward, evaluated at `state`
/// for the reference sample `reference`. Pure, no allocation.
pub fn geometric(
    params: &VehicleParams,
    gains: &GeometricGains,
    state: &State,
    reference: &Flat,
) -> Command {
    let m = params.mass;
    let e3 = Vector3::z();
    let r = &state.rotation;
    let w = state.body_rate;
    let re3 = r.column(2).into_owned();
    let r_hat_w_e3 = r * w.cross(&e3); // d/dt (R e3) = R hat(w) e3

    let ex = state.position - reference.position;
    let ev = state.velocity - reference.velocity;
    let a = -gains.kx.component_mul(&ex) - gains.kv.component_mul(&ev) - e3 * (m * params.gravity)
        + reference.acceleration * m;
    let thrust = -a.dot(&re3);

    // Derivatives of A through the model: m ev_dot = m g e3 - f R e3 - m xdd_d.
    let ev_dot = e3 * params.gravity - re3 * (thrust / m) - reference.acceleration;
    let a_dot = -gains.kx.component_mul(&ev) - gains.kv.component_mul(&ev_dot) + reference.jerk * m;
    let thrust_dot = -a_dot.dot(&re3) - a.dot(&r_hat_w_e3);
    let ev_ddot = -(re3 * thrust_dot + r_hat_w_e3 * thrust) / m - reference.jerk;
    let a_ddot =
        -gains.kx.component_mul(&ev_dot) - gains.kv.component_mul(&ev_ddot) + reference.snap * m;

    let (b3d, b3d_dot, b3d_ddot) = if a.norm() > MIN_FORCE {
        let (u, u1, u2) = unit_with_derivatives(&a, &a_dot, &a_ddot);
        (-u, -u1, -u2)
    } else {
        (re3, Vector3::zeros(), Vector3::zeros())
    };

    let (s, c) = reference.yaw.sin_cos();
    let rate = reference.yaw_rate;
    let mut b1d = Vector3::new(c, s, 0.0);
    let mut b1d_dot = Vector3::new(-s, c, 0.0) * rate;
    let mut b1d_ddot = Vector3::new(-s, c, 0.0) * reference.yaw_acceleration
        - Vector3::new(c, s, 0.0) * (rate * rate);
    if b3d.cross(&b1d).norm() < MIN_HEADING {
        // R e1 and R e2 cannot both be along b3d: one of them gives a heading.
        b1d = r.column(0).into_owned();
        if b3d.cross(&b1d).norm() < MIN_HEADING {
            b1d = r.column(1).into_owned();
        }
        b1d_dot = Vector3::zeros();
        b1d_ddot = Vector3::zeros();
    }

    let cross = b3d.cross(&b1d);
    let cross_dot = b3d_dot.cross(&b1d) + b3d.cross(&b1d_dot);
    let cross_ddot = b3d_ddot.cross(&b1d) + b3d_dot.cross(&b1d_dot) * 2.0 + b3d.cross(&b1d_ddot);
    let (b2d, b2d_dot, b2d_ddot) = unit_with_derivatives(&cross, &cross_dot, &cross_ddot);

    let b1c = b2d.cross(&b3d);
    let b1c_dot = b2d_dot.cross(&b3d) + b2d.cross(&b3d_dot);
    let b1c_ddot = b2d_ddot.cross(&b3d) + b2d_dot.cross(&b3d_dot) * 2.0 + b2d.cross(&b3d_ddot);

    let rd = Matrix3::from_columns(&[b1c, b2d, b3d]);
    // wd = vee(Rd^T Rd_dot) and wd_dot = vee(Rd^T Rd_ddot), where entry
    // (i, j) of Rd^T X is b_i . x_j: six dot products each, not two matrix
    // products. vee takes the skew part, so the symmetric hat(wd)^2 drops
    // out of wd_dot.
    let skew = |x1: &Vector3<f64>, x2: &Vector3<f64>, x3: &Vector3<f64>| {
        Vector3::new(
            0.5 * (b3d.dot(x2) - b2d.dot(x3)),
            0.5 * (b1c.dot(x3) - b3d.dot(x1)),
            0.5 * (b2d.dot(x1) - b1c.dot(x2)),
        )
    };
    let wd = skew(&b1c_dot, &b2d_dot, &b3d_dot);
    let wd_dot = skew(&b1c_ddot, &b2d_ddot, &b3d_ddot);

    let (moment, attitude, body_rate) = attitude_moment(params, gains, r, &w, &rd, &wd, &wd_dot);
    Command {
        thrust,
        moment,
        desired: rd,
        desired_rate: wd,
        desired_rate_dot: wd_dot,
        errors: TrackingErrors {
            position: ex,
            velocity: ev,
            attitude,
            body_rate,
        },
    }
}

/// The attitude half of the law, for a given desired attitude `rd`, rate
/// `wd` and rate derivative `wd_dot`: returns `(M, eR, eW)`, with
/// `M = -kR eR - kW eW + w x J w - J (hat(w) R^T Rd wd - R^T Rd wd_dot)`.
pub fn attitude_moment(
    params: &VehicleParams,
    gains: &GeometricGains,
    rotation: &Matrix3<f64>,
    body_rate: &Vector3<f64>,
    rd: &Matrix3<f64>,
    wd: &Vector3<f64>,
    wd_dot: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let j = Vector3::from(params.inertia);
    let rtrd = rotation.transpose() * rd;
    let e_r = vee(&(rtrd.transpose() - rtrd)) * 0.5; // Rd^T R = (R^T Rd)^T
    let wd_body = rtrd * wd;
    let e_w = body_rate - wd_body;
    let jw = j.component_mul(body_rate);
    let feedforward = j.component_mul(&(body_rate.cross(&wd_body) - rtrd * wd_dot));
    let moment = -gains.kr.component_mul(&e_r) - gains.kw.component_mul(&e_w)
        + body_rate.cross(&jw)
        - feedforward;
    (moment, e_r, e_w)
}

/// The unit vector `u = a/|a|` and its first two time derivatives, from
/// those of `a` (`n = |a|`):
/// `u' = a'/n - a (a.a')/n^3`,
/// `u'' = a''/n - (2 a' (a.a') + a (|a'|^2 + a.a''))/n^3 + 3 a (a.a')^2/n^5`.
fn unit_with_derivatives(
    a: &Vector3<f64>,
    a1: &Vector3<f64>,
    a2: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    // u itself by division (a unit axis stays exactly one: Rd = I at
    // hover); its derivatives by products with 1/n and its powers.
    let n = a.norm();
    let inv = 1.0 / n;
    let inv3 = inv * inv * inv;
    let p = a.dot(a1);
    let u = a / n;
    let u1 = a1 * inv - a * (p * inv3);
    let u2 = a2 * inv - (a1 * (2.0 * p) + a * (a1.norm_squared() + a.dot(a2))) * inv3
        + a * (3.0 * p * p * inv3 * inv * inv);
    (u, u1, u2)
}

#[cfg(test)]
#[path = "geometric_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "geometric_tracking_tests.rs"]
mod tracking_tests;
