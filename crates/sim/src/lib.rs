//! Pure physics: vehicle parameters, SO(3) maths, the rigid-body dynamics,
//! the integrators and the sampled run loop. Nothing here does I/O.

pub mod cable;
pub mod compare;
pub mod control;
pub mod dynamics;
pub mod elliptic;
pub mod environment;
pub mod exact;
pub(crate) mod grid;
pub mod integrator;
pub mod params;
pub mod rng;
pub mod rotors;
pub mod run;
pub mod so3;
pub mod state;
pub mod stats;
#[cfg(test)]
mod test_specs;
pub mod world;

pub use dynamics::Wrench;
pub use exact::ExactSolution;
pub use integrator::Integrator;
pub use params::{RotorSpin, VehicleParams};
pub use rotors::{RotorCommand, RotorLayout};
pub use run::{Invariants, RunStats, SimError, Simulation};
pub use state::{Sample, State, StepSample};
pub use world::{WorldSample, WorldSimulation, WorldSpec};
