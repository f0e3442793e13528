//! A point-mass load on a massless cable attached at the drone's centre of
//! mass, translational part only: the drone's attitude is given,
//! so its rotor force `FQ = -f R e3` is an input held over a step, as the
//! run holds the wrench. Pure functions, no I/O, no allocation.
//!
//! The one-pair physics, tested exactly (`tests.rs`); the world's rigs
//! ([`crate::world`]) generalise it to several cables and bodies
//! and use its tension law, its closed-form slack-to-taut instant and its
//! event bounds.
//!
//! Equations (NED, gravity `+g e3`, `q` the unit vector from drone to load):
//!
//! ```text
//! mQ v'  = mQ g e3 + FQ + T q          xQ' = v
//! mL vL' = mL g e3 + FL - T q          xL' = vL
//! q = (xL - x) / |xL - x|
//! ```
//!
//! The cable puts no moment on the drone. `T >= 0` always: a cable cannot
//! push. How `T` is found depends on the cable ([`Cable`]) and, for an
//! inextensible one, on its phase ([`Phase`]): see [`tension`].
//!
//! Files: `tension.rs` (taut and elastic tension, the slack-to-taut jerk),
//! `event.rs` (the instants a cable comes taut, closed form over a slack
//! step, and goes slack, where the tension falls to zero), `hybrid.rs` (one
//! step of the inextensible cable's hybrid system, and the RK4 of
//! [`pair_rhs`]); `tests.rs` and `tests_hybrid.rs` check them exactly.
//! An elastic cable needs no events: [`pair_rhs`] with [`Cable::Elastic`]
//! and any integrator (its tension's kink at `delta = 0` costs RK4 its
//! order in that one step; `E + k delta^2/2` still holds to 2.4e-10 with
//! `h = 1e-5` s through slack and taut). A world's rig splits the step at
//! the kink instead (`docs/world.md`).

mod event;
mod hybrid;
mod tension;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_hybrid;

pub use event::{
    EVENT_MAX_ITERATIONS, EVENT_TOLERANCE, bracketed_root, slack_instant, slack_motion,
    taut_instant,
};
pub use hybrid::{HybridStep, MAX_EVENTS_PER_STEP, hybrid_step, rk4_step};
pub use tension::{Jerk, elastic_tension, jerk, jerk_energy_loss, reduced_mass, taut_tension};

use nalgebra::Vector3;

/// The drone and its load: positions and velocities, inertial NED, m and
/// m/s. The same shape holds a time derivative (see [`pair_rhs`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairState {
    /// Drone centre of mass x.
    pub drone_position: Vector3<f64>,
    /// Drone velocity v.
    pub drone_velocity: Vector3<f64>,
    /// Load position xL.
    pub load_position: Vector3<f64>,
    /// Load velocity vL.
    pub load_velocity: Vector3<f64>,
}

impl PairState {
    /// `self + h * rate`, component by component (for a Runge-Kutta stage).
    pub fn add_scaled(&self, rate: &PairState, h: f64) -> PairState {
        PairState {
            drone_position: self.drone_position + rate.drone_position * h,
            drone_velocity: self.drone_velocity + rate.drone_velocity * h,
            load_position: self.load_position + rate.load_position * h,
            load_velocity: self.load_velocity + rate.load_velocity * h,
        }
    }

    /// `xL - x`, from drone to load.
    pub fn relative_position(&self) -> Vector3<f64> {
        self.load_position - self.drone_position
    }

    /// `vL - v`.
    pub fn relative_velocity(&self) -> Vector3<f64> {
        self.load_velocity - self.drone_velocity
    }

    /// `|xL - x|`.
    pub fn distance(&self) -> f64 {
        self.relative_position().norm()
    }

    /// `delta = |xL - x| - L`: the stretch (negative when slack).
    pub fn stretch(&self, length: f64) -> f64 {
        self.distance() - length
    }

    /// `delta' = q . (vL - v)`: the rate of stretch.
    pub fn stretch_rate(&self) -> f64 {
        let r = self.relative_position();
        r.dot(&self.relative_velocity()) / r.norm()
    }
}

/// Masses (kg), the cable's rest length `L` (m) and `g` (m/s^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// Drone mass mQ.
    pub drone_mass: f64,
    /// Load mass mL.
    pub load_mass: f64,
    /// Rest length L.
    pub length: f64,
    /// Gravity g, along +e3.
    pub gravity: f64,
}

impl PairParams {
    /// `mu = mQ mL / (mQ + mL)`.
    pub fn reduced_mass(&self) -> f64 {
        reduced_mass(self.drone_mass, self.load_mass)
    }
}

/// The cable's law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cable {
    /// Inextensible: a hybrid system, slack or taut ([`Phase`]).
    Inextensible,
    /// Elastic: `T = max(0, k delta + c delta')`.
    Elastic {
        /// Stiffness k, N/m.
        stiffness: f64,
        /// Damping c, N s/m.
        damping: f64,
    },
}

/// The phase of an inextensible cable. An elastic cable ignores it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// `|xL - x| < L`: two free bodies, `T = 0`.
    Slack,
    /// `|xL - x| = L` held by the tension of [`taut_tension`].
    Taut,
}

/// The forces other than gravity and the cable, N, held over a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// On the drone: its rotor force `FQ = -f R e3`.
    pub drone: Vector3<f64>,
    /// On the load: `FL` (the load's own drag, which is not modelled: zero).
    pub load: Vector3<f64>,
}

/// The cable tension `T`, N, in `state`:
/// - inextensible, slack: 0;
/// - inextensible, taut: [`taut_tension`], which may come out negative: that
///   is the sign that the cable goes slack (a caller switches phase; this
///   function does not clamp it, so that the constraint holds while taut);
/// - elastic: [`elastic_tension`], never negative.
pub fn tension(
    params: &PairParams,
    cable: Cable,
    phase: Phase,
    state: &PairState,
    forces: &Forces,
) -> f64 {
    match (cable, phase) {
        (Cable::Inextensible, Phase::Slack) => 0.0,
        (Cable::Inextensible, Phase::Taut) => taut_tension(params, state, forces),
        (Cable::Elastic { stiffness, damping }, _) => elastic_tension(
            stiffness,
            damping,
            state.stretch(params.length),
            state.stretch_rate(),
        ),
    }
}

/// The pair's time derivative and the tension used, for an explicit
/// integrator: `(x', v', xL', vL')` from the equations above.
pub fn pair_rhs(
    params: &PairParams,
    cable: Cable,
    phase: Phase,
    state: &PairState,
    forces: &Forces,
) -> (PairState, f64) {
    let t = tension(params, cable, phase, state, forces);
    let g = Vector3::new(0.0, 0.0, params.gravity);
    let q = state.relative_position().normalize();
    let rate = PairState {
        drone_position: state.drone_velocity,
        drone_velocity: g + (forces.drone + q * t) / params.drone_mass,
        load_position: state.load_velocity,
        load_velocity: g + (forces.load - q * t) / params.load_mass,
    };
    (rate, t)
}

/// Linear momentum `mQ v + mL vL`, kg m/s.
pub fn momentum(params: &PairParams, state: &PairState) -> Vector3<f64> {
    state.drone_velocity * params.drone_mass + state.load_velocity * params.load_mass
}

/// Centre of mass `(mQ x + mL xL) / (mQ + mL)`, m.
pub fn centre_of_mass(params: &PairParams, state: &PairState) -> Vector3<f64> {
    (state.drone_position * params.drone_mass + state.load_position * params.load_mass)
        / (params.drone_mass + params.load_mass)
}

/// Mechanical energy, J, where the forces are constant: kinetic, plus
/// gravity's potential `-m g z` for each body (z down), plus the potential
/// `-F . x` of each constant force (the drone's thrust, `FL`), plus the
/// elastic cable's `k delta^2 / 2` while stretched (`delta > 0`). Conserved
/// by a taut inextensible cable (its tension does no net work), by an
/// elastic one with `c = 0`, and by two free bodies; the jerk removes
/// [`jerk_energy_loss`].
pub fn energy(params: &PairParams, cable: Cable, state: &PairState, forces: &Forces) -> f64 {
    let (mq, ml, g) = (params.drone_mass, params.load_mass, params.gravity);
    let kinetic = 0.5 * mq * state.drone_velocity.norm_squared()
        + 0.5 * ml * state.load_velocity.norm_squared();
    let gravity = -g * (mq * state.drone_position.z + ml * state.load_position.z);
    let applied = -forces.drone.dot(&state.drone_position) - forces.load.dot(&state.load_position);
    let elastic = match cable {
        Cable::Elastic { stiffness, .. } => {
            let delta = state.stretch(params.length).max(0.0);
            0.5 * stiffness * delta * delta
        }
        Cable::Inextensible => 0.0,
    };
    kinetic + gravity + applied + elastic
}
