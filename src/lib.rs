//! quadframe: a quadrotor simulated from first principles and rendered
//! headless.
//!
//! Data flows one way: [`scenario`] -> [`sim`] (samples) -> [`output`]
//! (files); [`cli`] wires the parts together for the binary.

pub mod assets;
pub mod cli;
pub mod diag;
pub mod error;
pub mod interrupt;
pub mod output;
pub mod palette;
pub mod pipeline;
pub mod print;
pub mod progress;
pub mod render;
pub mod replay;
pub mod scenario;
pub mod sim;
pub mod still;
pub mod stop;
pub mod sweep;
