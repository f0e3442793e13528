//! The environment around the vehicle: ground contact, ground
//! effect, drag, wind and rotor failure.
//!
//! [`Environment`] is what a run's spec holds of all this (every part off
//! by default, and a run with all of it off steps through the no-op hooks
//! `()` of [`hooks`], the arithmetic of the plain rigid body bit for bit);
//! [`EnvironmentSample`] is what each output sample carries of it where
//! any part is on. Each model is a plain function of the state it needs
//! (heights, velocities, rotor speeds, time) and returns a factor, a force
//! or a moment:
//! - [`contact`]: spring-damper normal force and regularised Coulomb
//!   friction at the four hubs and the centre (defaults and why there);
//! - [`ground_effect`]: Cheeseman & Bennett's `1 / (1 - (r/4h)^2)` and
//!   gym-pybullet-drones' `1 + C (r/4h)^2`, clipped, per hub height;
//! - [`drag`]: RotorPy's rotor H-force and linear/quadratic body drag,
//!   relative to the air;
//! - [`wind`]: mean wind (constant or piecewise linear) and the Dryden
//!   filters of MIL-F-8785C, sampled exactly; [`gusts`] makes them a
//!   deterministic function of time on a fixed grid (the grid and why);
//! - [`failure`]: the per-rotor efficiency schedule.
//!
//! How a run uses them: [`hooks`] (the one stepping protocol: rotors
//! through the environment), [`surroundings`] (the right-hand side per stage:
//! `T_i = c_T Omega_i^2 e_i k_i`, `M_i = c_M Omega_i^2 e_i`, ground effect
//! on thrust only, drag and contact as a force besides thrust and gravity;
//! the wind acts only through drag) and [`split`] (steps split at
//! efficiency changes and at first contact, located by bisection).
//! Closed loop, the controller does not know any of it: it mixes as if
//! every rotor were healthy, out of ground effect, in still air, and the
//! environment scales its rotors' thrust after it. So a lost rotor leaves
//! the law commanding a wrench the three others cannot give: it tilts,
//! yaws away and falls (`tests/physics/environment.rs`).
//!
//! A ground effect needs a ground (the heights are measured from it);
//! without one its factor is 1. Efficiency also scales the rotor's
//! H-force (a lost propeller makes no drag). With LGVI, a state-dependent
//! forcing (contact, drag, ground effect) uses the start-of-step wrench
//! for both half kicks (first order in it); RKMK4 evaluates it at every
//! stage. A rig's vehicles (joined by cables) carry theirs through the
//! same hooks at every stage of the rig's integrator, and their loads feel
//! its ground, wind and body drag (`world/drive.rs`, `docs/world.md`).
//!
//! Frames and units follow `shared/physics.md`: inertial NED (z down, so
//! the ground lies at a positive z below the start), body frame e1 nose,
//! e2 starboard, e3 down; rotor speeds in rpm as everywhere else in the
//! crate unless a model says rad/s (and converts exactly).
//!
//! Suggested defaults for the scenario format: the gym-pybullet-drones
//! ground-effect law ([`ground_effect::GroundEffect::gym_crazyflie`]),
//! since its coefficient was fitted to the Crazyflie itself, while
//! Cheeseman & Bennett's is single-rotor helicopter theory; RotorPy's
//! rotor drag ([`drag::Drag::CRAZYFLIE_ROTORS`]);
//! [`contact::GroundContact::CRAZYFLIE`] (its contact period is 20 ms: a
//! step of about 1 ms or less resolves it).

pub mod contact;
pub mod drag;
pub mod failure;
pub mod ground_effect;
pub mod gusts;
pub mod hooks;
pub mod relaxed;
pub mod split;
pub mod surroundings;
pub mod wind;

use nalgebra::Vector3;

use contact::GroundContact;
use drag::Drag;
use failure::RotorHealth;
use ground_effect::GroundEffect;
use wind::{DrydenParams, MeanWind};

/// The surroundings of one vehicle's run. Every part is optional and off
/// by default ([`Environment::default`]); with all of them off the run is
/// the plain rigid-body run, bit for bit.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Environment {
    /// A level ground plane with contact, if any.
    pub ground: Option<Ground>,
    /// Ground effect on each rotor's thrust (needs `ground`: the height of
    /// each hub is measured from it).
    pub ground_effect: Option<GroundEffect>,
    /// Rotor and body drag, relative to the air.
    pub drag: Option<Drag>,
    /// The air's motion; still air where `None`.
    pub wind: Option<Wind>,
    /// A schedule of rotor efficiencies (failure and degradation); every
    /// rotor healthy where `None`.
    pub health: Option<RotorHealth>,
}

impl Environment {
    /// True where every part is off: the run is the plain rigid body.
    pub fn is_off(&self) -> bool {
        self == &Environment::default()
    }
}

/// The ground: the plane `z = height` of the inertial NED frame (z down,
/// so a ground below the start has a positive `height`), and its contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// z of the plane, m, inertial NED.
    pub height: f64,
    /// The contact law at the hubs and the centre.
    pub contact: GroundContact,
}

/// The air's velocity over a run: a mean and, optionally, Dryden
/// turbulence on top of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Wind {
    /// The mean wind (constant or a schedule), m/s, NED.
    pub mean: MeanWind,
    /// Turbulence, if any.
    pub turbulence: Option<Turbulence>,
}

/// Dryden turbulence: its scale lengths and intensities, the airspeed its
/// time constants `L / V` are taken at, and the seed of its noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turbulence {
    /// Scale lengths and intensities per turbulence axis.
    pub params: DrydenParams,
    /// Airspeed V of the filters, m/s (> 0).
    pub airspeed: f64,
    /// Seed of the noise: the same seed repeats the run bit for bit.
    pub seed: u64,
}

/// What one output sample shows of the environment, where any part of it
/// is on (`Sample::environment`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvironmentSample {
    /// The wind at the body's centre, m/s, inertial NED (zero in still air).
    pub wind: Vector3<f64>,
    /// Efficiency of rotors 1..4 in force, each in [0, 1] (1 = healthy).
    pub efficiency: [f64; 4],
    /// Ground-effect thrust factor of rotors 1..4 (1 out of ground effect
    /// or without it).
    pub ground_effect: [f64; 4],
    /// Sum of the ground's contact forces on the body, N, inertial NED.
    pub contact_force: Vector3<f64>,
    /// Height of the centre of mass above the ground, m (`ground.height -
    /// z`), where there is a ground.
    pub height: Option<f64>,
}

impl EnvironmentSample {
    /// Still air, healthy rotors, no ground effect, no contact.
    pub const CALM: EnvironmentSample = EnvironmentSample {
        wind: Vector3::new(0.0, 0.0, 0.0),
        efficiency: [1.0; 4],
        ground_effect: [1.0; 4],
        contact_force: Vector3::new(0.0, 0.0, 0.0),
        height: None,
    };
}
