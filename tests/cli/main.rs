//! The real binary, run in a temporary folder: what it writes, what it
//! prints, its exit codes and how it stops on a signal. Checks that need no
//! process (what a scenario file is read into, which bad inputs it refuses)
//! call the library in the same modules.

#[path = "../common/mod.rs"]
mod common;

mod cli;
mod controller_cli;
mod crazyflie_cli;
mod environment_cli;
mod frames_cli;
mod hostile_cli;
mod hostile_input_cli;
mod hostile_replay_cli;
mod hostile_scenario_cli;
mod hostile_sweep_cli;
mod pipeline_cli;
mod relaxed_cli;
mod replay_cli;
mod scenario_cli;
mod scenario_fuzz;
mod signals_cli;
mod sweep_cli;
mod world_scenario_cli;
