//! A world of bodies: drones, point-mass loads and the cables
//! between them, stepped together and sampled as one [`WorldSample`] per
//! output time.
//!
//! One drone with no load is a world of one vehicle: it is stepped by the
//! same [`Simulation`](super::Simulation) as before, so its samples are
//! bit for bit those of a run of that vehicle alone. Vehicles that no
//! cable joins to anything are stepped the same way, each by its own
//! `Simulation`, in lock step.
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
//! energy and momenta), `recording.rs` (a recorded motion that a world
//! replays in place of stepping its vehicle), `watch.rs` (what
//! a world tells of every step between two samples, for the plots).

mod accel;
mod drive;
pub mod energy;
mod impulse;
mod members;
mod recording;
mod rig;
mod rig_step;
mod run;
mod solve;
mod stages;
mod watch;

use nalgebra::Vector3;

pub use members::{MAX_RIG_GRID_HZ, RigError, RigMembers};
pub use recording::{
    Extras, RECORDING_ROTATION_TOLERANCE, RecordedEnvironment, RecordedGroups, Recording,
    RecordingError,
};
pub use run::{WorldSimulation, WorldStats};
pub use watch::{CableStep, StepWatch};

use super::cable::Cable;
use super::run::RunSpec;
use super::state::Sample;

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

/// One vehicle of a world: its name and its own run (parameters, start,
/// rotors or controller). Every vehicle of a world has the same
/// integrator, duration, `dt` and fps (checked where the world is read).
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Name, unique in the world (labels, the CSV's `body` column).
    pub name: String,
    /// Its run, as if it flew alone.
    pub run: RunSpec,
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

/// What a world run needs. `vehicles` is never empty; a world of one
/// vehicle and nothing else is today's single-drone run.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldSpec {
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
        WorldSpec {
            vehicles: vec![Vehicle {
                name: name.to_string(),
                run,
            }],
            loads: Vec::new(),
            cables: Vec::new(),
        }
    }

    /// The first vehicle's run: the whole run of a one-vehicle world, and
    /// the timing (integrator, duration, dt, fps) every vehicle shares.
    pub fn first(&self) -> &RunSpec {
        &self.vehicles[0].run
    }

    /// [`WorldSpec::first`], to change.
    pub fn first_mut(&mut self) -> &mut RunSpec {
        &mut self.vehicles[0].run
    }

    /// True for one vehicle with no load: today's single-drone run, whose
    /// outputs keep their single-body form.
    pub fn is_single(&self) -> bool {
        self.vehicles.len() == 1 && self.loads.is_empty()
    }

    /// Gravity g, m/s^2, along +e3: the first vehicle's (every vehicle of
    /// a world has the same, checked where the world is read).
    pub fn gravity(&self) -> f64 {
        self.first().params.gravity
    }

    /// Number of output samples, counting t = 0.
    pub fn sample_count(&self) -> u64 {
        self.first().sample_count()
    }

    /// Set every vehicle's duration, s.
    pub fn set_duration(&mut self, duration: f64) {
        for vehicle in &mut self.vehicles {
            vehicle.run.duration = duration;
        }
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
