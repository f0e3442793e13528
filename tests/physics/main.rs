//! The physics against the exact solutions of `shared/physics.md`, through
//! the public API. Each tolerance says why it is what it is.

mod closed_loop;
mod closed_loop_run;
mod crazyflie;
mod environment;
mod environment_contact;
mod exact_motions;
mod free_body;
mod relaxed;
mod schemes;
mod world;
mod world_cables;
mod world_control;
mod world_environment;

use quadframe::scenario::Scenario;
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, RotorCommand, Sample, Simulation, State, VehicleParams};

/// Every sample of a run; panics if the run fails.
fn samples(spec: &RunSpec) -> Vec<Sample> {
    Simulation::new(spec)
        .collect::<Result<Vec<_>, _>>()
        .expect("run stays finite")
}

fn built_in(name: &str) -> Scenario {
    Scenario::built_in(name)
        .expect("built-in exists")
        .expect("built-in parses")
}

fn spec_with(initial: State, rotors: [f64; 4], params: VehicleParams) -> RunSpec {
    RunSpec {
        params,
        initial,
        rotors: RotorCommand::Constant(rotors),
        integrator: Integrator::Rkmk4,
        duration: 2.0,
        dt: 0.001,
        fps: 50,
        controller: None,
        environment: Default::default(),
    }
}
