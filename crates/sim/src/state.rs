//! The simulated state and the plain snapshot sent to the renderer and writers.

use nalgebra::{Matrix3, Vector3};

use super::control::ControlSample;
use super::dynamics::Wrench;

/// Full rigid-body state of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Centre-of-mass position x, m, inertial NED frame.
    pub position: Vector3<f64>,
    /// Centre-of-mass velocity xdot, m/s, inertial NED frame.
    pub velocity: Vector3<f64>,
    /// Rotation R from body to inertial coordinates (`x_I = R x_B`): column j
    /// is body axis j written in the inertial frame.
    pub rotation: Matrix3<f64>,
    /// Body angular velocity w, rad/s, body frame.
    pub body_rate: Vector3<f64>,
}

impl State {
    /// At rest at the origin, level, nose north.
    pub fn at_rest() -> Self {
        State {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            rotation: Matrix3::identity(),
            body_rate: Vector3::zeros(),
        }
    }

    /// True when every component is a finite number.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.velocity.iter().all(|v| v.is_finite())
            && self.rotation.iter().all(|v| v.is_finite())
            && self.body_rate.iter().all(|v| v.is_finite())
    }

    /// The state's 18 numbers in the CSV's order: position, velocity, body
    /// rate, then R row by row.
    pub fn components(&self) -> [f64; 18] {
        let (x, v, w, r) = (
            &self.position,
            &self.velocity,
            &self.body_rate,
            &self.rotation,
        );
        [
            x.x,
            x.y,
            x.z,
            v.x,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z,
            r[(0, 0)],
            r[(0, 1)],
            r[(0, 2)],
            r[(1, 0)],
            r[(1, 1)],
            r[(1, 2)],
            r[(2, 0)],
            r[(2, 1)],
            r[(2, 2)],
        ]
    }

    /// Orthogonality defect `max |R^T R - I|` (largest entry), dimensionless.
    pub fn orthogonality_error(&self) -> f64 {
        (self.rotation.transpose() * self.rotation - Matrix3::identity()).amax()
    }
}

/// The state after one integration step between two output samples, for
/// what must see every step ([`super::Simulation::next_observed`]): the
/// plots, so that an event shorter than a sample interval (a touchdown)
/// is not lost between two samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSample {
    /// Simulated time at the end of the step, s.
    pub t: f64,
    /// State at time `t`.
    pub state: State,
    /// Rotor speeds at time `t`, rpm, rotors 1..4: the commanded ones of
    /// an open-loop run, the actual (lagged) ones of a closed-loop run.
    pub rotor_rpm: [f64; 4],
    /// Thrust and moment in force up to time `t`: the controller's
    /// `(f, M)` (an update due at `t` is made as the next step begins),
    /// or, open loop, the wrench of the commanded rotor speeds.
    pub command: Wrench,
    /// What the controller was doing at `t`, where one flies the run
    /// (the command in force up to `t`, as `command`).
    pub control: Option<ControlSample>,
    /// The environment at time `t`, where any part of it is on.
    pub environment: Option<super::environment::EnvironmentSample>,
}

/// One output sample: a plain `Copy` snapshot of the run at time `t`, the
/// only thing that crosses from the simulation to the renderer and writers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Index of the sample in the run, k in `t = k / fps`.
    pub index: u64,
    /// Simulated time, s.
    pub t: f64,
    /// State at time `t`.
    pub state: State,
    /// Rotor speeds at time `t`, rpm, rotors 1..4: the commanded ones of
    /// an open-loop run, the actual (lagged) ones of a closed-loop run.
    pub rotor_rpm: [f64; 4],
    /// Thrust and moment commanded at time `t`: the controller's `(f, M)`
    /// in force, or, open loop, the wrench of the commanded rotor speeds.
    pub command: Wrench,
    /// What the controller was doing, where one flies the run.
    pub control: Option<ControlSample>,
    /// The environment at time `t`, where any part of it is on.
    pub environment: Option<super::environment::EnvironmentSample>,
}

impl Sample {
    /// What this sample shows of the run at `t`, as a step that ends at
    /// it would.
    pub fn step(&self) -> StepSample {
        StepSample {
            t: self.t,
            state: self.state,
            rotor_rpm: self.rotor_rpm,
            command: self.command,
            control: self.control,
            environment: self.environment,
        }
    }
}
