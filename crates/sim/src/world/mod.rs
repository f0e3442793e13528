//! A world of bodies: drones, point-mass loads and the cables
//! between them, stepped together and sampled as one [`WorldSample`] per
//! output time. [`WorldSpec`] holds what is the world's (timing, gravity,
//! ground, wind) once, and each [`Vehicle`] what is its own.
//!
//! A vehicle that no cable joins to anything flies its own run
//! ([`WorldSpec::run`]) in its own [`Simulation`](super::Simulation), in
//! lock step with the others: its samples are those of it flying alone.
//!
//! Bodies that cables join form a *rig* ([`RigMembers`]), stepped as one
//! system by one RKMK4 over all its bodies, with the taut cables' tensions
//! solved together and the cable events located inside the step: see
//! `docs/world.md`.
//!
//! Files: `run.rs` (the world's iterator, [`WorldSimulation`]), `rig.rs`
//! (a rig: its bodies, grid and samples), `rig_step.rs` (a rig's stepping
//! and its events), `drive.rs` (what drives its bodies: rotors and the
//! environment), `stages.rs` (the coupled RKMK4), `accel.rs` (the
//! accelerations and tensions at a stage),
//! `solve.rs` (their small dense solve),
//! `impulse.rs` (the joint slack-to-taut impulse), `members.rs` (finding
//! the rigs, the checks a scenario reader makes), `energy.rs` (the world's
//! energy and momenta), `watch.rs` (what a world tells of every step
//! between two samples, for the plots).

mod accel;
mod drive;
pub mod energy;
mod impulse;
mod members;
mod rig;
mod rig_step;
mod run;
mod solve;
mod stages;
mod watch;

use nalgebra::Vector3;

pub use members::{MAX_RIG_GRID_HZ, RigError, RigMembers};
pub use run::{Prescribed, WorldSimulation, WorldStats};
pub use watch::{CableStep, StepWatch};

use super::cable::Cable;
use super::control::ClosedLoop;
use super::environment::drag::Drag;
use super::environment::failure::RotorHealth;
use super::environment::ground_effect::GroundEffect;
use super::environment::{Environment, Ground, Wind};
use super::grid::sample_count;
use super::integrator::Integrator;
use super::params::VehicleParams;
use super::rotors::RotorCommand;
use super::run::RunSpec;
use super::state::{Sample, State};

/// Most cables in one rig (a group of bodies that cables join): the
/// taut cables' tensions are solved in fixed-size arrays of this size.
/// A scenario reader checks it ([`WorldSpec::check_rigs`]).
pub const MAX_CABLES_PER_RIG: usize = 16;

/// Relative band around an inextensible cable's length within which a
/// state counts as at the length: an initial state farther past it than
/// `L (1 + LENGTH_TOLERANCE)` is stretched past its length (a scenario
/// reader refuses it); a cable at its length at t = 0, neither closing
/// nor separating, starts taut.
pub const LENGTH_TOLERANCE: f64 = 1e-9;

/// Most vehicles in a world.
pub const MAX_VEHICLES: usize = 256;
/// Most loads in a world.
pub const MAX_LOADS: usize = 256;
/// Most cables in a world.
pub const MAX_CABLES: usize = 256;

/// The timing every body of a world shares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Integration scheme.
    pub integrator: Integrator,
    /// Simulated span, s (see [`RunSpec::duration`]).
    pub duration: f64,
    /// Largest integration step, s (see [`RunSpec::dt`]).
    pub dt: f64,
    /// Output samples per second of simulated time.
    pub fps: u32,
}

/// One vehicle of a world: its name and what is its own (parameters,
/// start, rotors or controller, and the parts of the environment that act
/// on it alone). The world's timing, gravity, ground and wind are the
/// world's ([`WorldSpec`]); [`WorldSpec::run`] joins the two into the run
/// the vehicle flies.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Name, unique in the world (labels, the CSV's `body` column).
    pub name: String,
    /// Its parameters. Their `gravity` is not read: a vehicle falls in
    /// the world's [`WorldSpec::gravity`], which [`WorldSpec::run`] and
    /// [`WorldSpec::params`] put in its place.
    pub params: VehicleParams,
    /// State at t = 0.
    pub initial: State,
    /// Rotor speeds over the run, open loop (unused where `controller`
    /// flies it).
    pub rotors: RotorCommand,
    /// The closed loop that flies it, if any.
    pub controller: Option<ClosedLoop>,
    /// Ground effect on its rotors' thrust (needs the world's ground).
    pub ground_effect: Option<GroundEffect>,
    /// Its rotor and body drag, relative to the world's air.
    pub drag: Option<Drag>,
    /// Its rotors' efficiency schedule; every rotor healthy where `None`.
    pub health: Option<RotorHealth>,
}

impl Vehicle {
    /// The vehicle named `name` that flies `run`: its own parts of it.
    pub fn new(name: &str, run: &RunSpec) -> Self {
        Vehicle {
            name: name.to_string(),
            params: run.params,
            initial: run.initial,
            rotors: run.rotors.clone(),
            controller: run.controller.clone(),
            ground_effect: run.environment.ground_effect,
            drag: run.environment.drag,
            health: run.environment.health.clone(),
        }
    }
}

/// A point-mass load.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadSpec {
    /// Name, unique among the world's bodies.
    pub name: String,
    /// Mass mL, kg.
    pub mass: f64,
    /// Radius it is drawn with, m (the physics takes it as a point).
    pub radius: f64,
    /// Position at t = 0, m, inertial NED.
    pub position: Vector3<f64>,
    /// Velocity at t = 0, m/s, inertial NED.
    pub velocity: Vector3<f64>,
}

/// A massless cable from a vehicle's centre of mass to a load.
#[derive(Debug, Clone, PartialEq)]
pub struct CableSpec {
    /// Name, unique among the world's cables (the CSV, the plots); the
    /// scenario gives `<vehicle>-<load>` where the file names none.
    pub name: String,
    /// Index of the vehicle in [`WorldSpec::vehicles`].
    pub vehicle: usize,
    /// Index of the load in [`WorldSpec::loads`].
    pub load: usize,
    /// Rest length L, m.
    pub length: f64,
    /// Its law: inextensible or elastic.
    pub law: Cable,
}

/// What a world run needs: each world-level fact once (the timing,
/// gravity, ground and wind), then its bodies and cables. `vehicles` is
/// never empty; a world of one vehicle and nothing else is a single-drone
/// run.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSpec {
    /// Integrator, duration, dt and fps of every body.
    pub timing: Timing,
    /// Gravity g, m/s^2, along +e3.
    pub gravity: f64,
    /// A level ground plane with contact, if any.
    pub ground: Option<Ground>,
    /// The air's motion; still air where `None`.
    pub wind: Option<Wind>,
    /// The vehicles, in the order of the file.
    pub vehicles: Vec<Vehicle>,
    /// The loads.
    pub loads: Vec<LoadSpec>,
    /// The cables.
    pub cables: Vec<CableSpec>,
}

impl WorldSpec {
    /// A world of one vehicle named `name`, flying `run`.
    pub fn single(name: &str, run: RunSpec) -> Self {
        WorldSpec::of_runs(&[(name, run)], Vec::new(), Vec::new())
    }

    /// A world of the vehicles that fly `runs` (each named), `loads` and
    /// `cables`: its timing, gravity, ground and wind are the first run's.
    pub fn of_runs<N: AsRef<str>>(
        runs: &[(N, RunSpec)],
        loads: Vec<LoadSpec>,
        cables: Vec<CableSpec>,
    ) -> Self {
        let first = &runs[0].1;
        WorldSpec {
            timing: Timing {
                integrator: first.integrator,
                duration: first.duration,
                dt: first.dt,
                fps: first.fps,
            },
            gravity: first.params.gravity,
            ground: first.environment.ground,
            wind: first.environment.wind.clone(),
            vehicles: runs
                .iter()
                .map(|(n, r)| Vehicle::new(n.as_ref(), r))
                .collect(),
            loads,
            cables,
        }
    }

    /// The run vehicle `i` flies: its own parts and the world's.
    pub fn run(&self, i: usize) -> RunSpec {
        let v = &self.vehicles[i];
        RunSpec {
            params: self.params(i),
            initial: v.initial,
            rotors: v.rotors.clone(),
            controller: v.controller.clone(),
            integrator: self.timing.integrator,
            duration: self.timing.duration,
            dt: self.timing.dt,
            fps: self.timing.fps,
            environment: Environment {
                ground: self.ground,
                ground_effect: v.ground_effect,
                drag: v.drag,
                wind: self.wind.clone(),
                health: v.health.clone(),
            },
        }
    }

    /// Give vehicle `i` the parts of `environment` that are its own (drag,
    /// ground effect, rotor health), and the world its ground and wind.
    pub fn set_environment(&mut self, i: usize, environment: Environment) {
        (self.ground, self.wind) = (environment.ground, environment.wind);
        let v = &mut self.vehicles[i];
        v.ground_effect = environment.ground_effect;
        v.drag = environment.drag;
        v.health = environment.health;
    }

    /// Vehicle `i`'s parameters, in the world's gravity.
    pub fn params(&self, i: usize) -> VehicleParams {
        VehicleParams {
            gravity: self.gravity,
            ..self.vehicles[i].params
        }
    }

    /// True for one vehicle with no load: a single-drone run, whose
    /// outputs keep their single-body form.
    pub fn is_single(&self) -> bool {
        self.vehicles.len() == 1 && self.loads.is_empty()
    }

    /// Number of output samples, counting t = 0.
    pub fn sample_count(&self) -> u64 {
        sample_count(self.timing.duration, self.timing.fps)
    }

    /// Names of the vehicles, in order.
    pub fn vehicle_names(&self) -> Vec<&str> {
        self.vehicles.iter().map(|v| v.name.as_str()).collect()
    }

    /// Names of the bodies: the vehicles, then the loads.
    pub fn body_names(&self) -> impl Iterator<Item = &str> {
        let vehicles = self.vehicles.iter().map(|v| v.name.as_str());
        vehicles.chain(self.loads.iter().map(|l| l.name.as_str()))
    }
}

/// A load at one output time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadSample {
    /// Position, m, inertial NED.
    pub position: Vector3<f64>,
    /// Velocity, m/s, inertial NED.
    pub velocity: Vector3<f64>,
}

/// A cable at one output time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableSample {
    /// Tension T, N (0 when slack).
    pub tension: f64,
    /// Taut: an inextensible cable held at its length, or an elastic one
    /// stretched past it.
    pub taut: bool,
}

/// The world at one output time `t = k / fps`: what crosses from the
/// simulation to the renderer and the writers.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSample {
    /// Index k of the sample.
    pub index: u64,
    /// Simulated time, s.
    pub t: f64,
    /// Each vehicle's sample, in the order of [`WorldSpec::vehicles`].
    pub vehicles: Vec<Sample>,
    /// Each load, in the order of [`WorldSpec::loads`].
    pub loads: Vec<LoadSample>,
    /// Each cable, in the order of [`WorldSpec::cables`].
    pub cables: Vec<CableSample>,
    /// Energy removed by every slack-to-taut jerk from t = 0 to `t`, J:
    /// [`energy::energy`] plus this is what holds where energy is kept.
    pub energy_lost: f64,
}

impl WorldSample {
    /// An empty sample to pass to [`WorldSimulation::advance_into`] (its
    /// buffers take their size on the first call and are reused).
    pub fn empty() -> Self {
        WorldSample {
            index: 0,
            t: 0.0,
            vehicles: Vec::new(),
            loads: Vec::new(),
            cables: Vec::new(),
            energy_lost: 0.0,
        }
    }

    /// The first vehicle's sample (the only one of a single-drone run).
    pub fn first(&self) -> &Sample {
        &self.vehicles[0]
    }
}
