//! What a closed-loop run is given: the control law and its rate, the
//! rotor limits the mixer keeps to, the motors' lag and the reference to
//! follow. The run itself ([`crate::Simulation`]) evaluates the law,
//! mixes, holds the command between updates and lags the rotors.

use super::Law;
use super::geometric::GeometricGains;
use super::mixer::{Mixer, MixerError, RotorLimits};
use super::motor::MotorLag;
use super::reference::Reference;
use crate::params::VehicleParams;
use crate::rotors::RotorLayout;

/// How often the controller computes a new command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlRate {
    /// A new command this many times a second, held in between (zero-order
    /// hold). Updates fall exactly on `k / rate` s: the integration step is
    /// chosen so that they lie on its grid.
    Hz(u32),
    /// The law evaluated as a continuous-time feedback at every stage of
    /// the integrator: the idealised loop the stability proofs are about
    /// (and the exact checks use). Needs instant motors: a run given a
    /// motor lag with it flies instant motors (the scenario layer refuses
    /// the pair). With LGVI the end-of-step wrench would be implicit, so
    /// the start-of-step one serves the whole step (the scenario layer
    /// refuses that pair too); see [`crate::Integrator::step_forced`].
    Continuous,
}

impl ControlRate {
    /// The Crazyflie's attitude loop rate, 500 Hz.
    pub const DEFAULT: ControlRate = ControlRate::Hz(500);
}

impl Default for ControlRate {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A closed-loop flight: a control law, flying `reference`.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    /// The law, with its gains.
    pub law: Law,
    /// How often the law runs.
    pub rate: ControlRate,
    /// Rotor speed limits the mixer keeps to.
    pub limits: RotorLimits,
    /// The rotors' lag behind their commanded speeds.
    pub motor: MotorLag,
    /// Rotor speeds at t = 0 where the motors lag, rpm; `None`: the first
    /// command (the rotors already spun up to it). Unused for instant motors.
    pub initial_rpm: Option<[f64; 4]>,
    /// What to follow.
    pub reference: Reference,
}

/// What the controller was doing at one output sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlSample {
    /// Reference position xd at the sample's time, m, inertial NED.
    pub reference: nalgebra::Vector3<f64>,
    /// Desired attitude Rd of the law evaluated at the sample's state and
    /// time (body to inertial).
    pub desired_rotation: nalgebra::Matrix3<f64>,
    /// Position error `ex = x - xd` at the sample, m.
    pub position_error: nalgebra::Vector3<f64>,
    /// Attitude error `eR` at the sample, dimensionless, body.
    pub attitude_error: nalgebra::Vector3<f64>,
    /// Rotor speeds commanded by the mixer and held at the sample, rpm.
    pub rpm_command: [f64; 4],
    /// Rotor `i` was held at a speed limit by the command in force.
    pub saturated: [bool; 4],
}

/// Figures of a closed-loop run, for the summary and the sweep tables.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlStats {
    /// Controller updates made, the one at t = 0 and one at the last
    /// sample (where it falls on an update time) included; for a
    /// continuous law, the law's evaluations at integrator stages.
    pub updates: u64,
    /// Updates whose command held rotor `i` at a limit.
    pub saturated_updates: [u64; 4],
    /// Times rotor `i` went from within its limits to held at one.
    pub saturation_episodes: [u64; 4],
    /// Simulated time rotor `i` spent held at a limit, s: the sum of the
    /// spans a command saturating it was in force (whole steps; so whole
    /// update periods but for the last); for a continuous law, each step's
    /// share of stages that saturated it times the step.
    pub saturated_time: [f64; 4],
    /// Updates whose command the law's own mixer capped (a flight
    /// controller's power distribution); `None` for a law the loop mixes.
    pub capped_updates: Option<u64>,
}

/// Why a closed loop cannot fly a vehicle.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// No mixer can be built for the vehicle and the rotor limits.
    #[error("the controller cannot mix rotor speeds: {0}")]
    Mixer(#[from] MixerError),
    /// A controller rate of 0 Hz.
    #[error("controller rate 0 Hz: expected a whole number of updates a second, at least 1")]
    ZeroRate,
}

impl ClosedLoop {
    /// What a `[controller]` table of type `geometric` and nothing else
    /// flies: the default gains of `params` ([`GeometricGains::default_for`]), 500 Hz, the
    /// Crazyflie's rotor limits and instant motors, following `reference`.
    pub fn with_defaults(params: &VehicleParams, reference: Reference) -> ClosedLoop {
        ClosedLoop {
            law: Law::Geometric(GeometricGains::default_for(params)),
            rate: ControlRate::DEFAULT,
            limits: RotorLimits::default(),
            motor: MotorLag::INSTANT,
            initial_rpm: None,
            reference,
        }
    }

    /// The mixer this loop flies `params` with, or why there is none (a
    /// rate of 0 Hz, rotor limits out of order, `c_T` or `c_M` not positive,
    /// a rotor layout that cannot make every wrench). What
    /// [`crate::Simulation::new`] checks before it starts; the scenario
    /// layer calls it to refuse such a file up front.
    pub fn mixer(&self, params: &VehicleParams) -> Result<Mixer, ControllerError> {
        if self.rate == ControlRate::Hz(0) {
            return Err(ControllerError::ZeroRate);
        }
        Ok(Mixer::new(params, &RotorLayout::of(params), self.limits)?)
    }
}
