//! quadframe: a quadrotor simulated from first principles and rendered
//! headless.
//!
//! Data flows one way: [`scenario`] -> [`sim`] (samples) -> [`render`]
//! (pictures) and [`output`] (files); the run ([`pipeline`], [`still`],
//! [`sweep`]) wires them together, and the face ([`cli`] and the binary)
//! alone reads the command line. The Python package (`python/`) is a second
//! face, on the library and never on the [`cli`].
//!
//! # Layers
//!
//! Top to bottom, one layer a line. A module imports only from its own
//! group and from the layers below its own: never from a layer above, nor
//! from a group beside its own on the same line (`|`), and no modules
//! import each other round a circle. `tests/architecture.rs` reads this
//! table and checks every file of `src/` and `python/src/` against it; the
//! README's Layout section repeats it.
//!
//! ```text
//! face:     cli main | python
//! run:      sweep still pipeline error progress
//! pictures: render | output
//! formats:  scenario replay
//! physics:  sim
//! base:     assets diag palette print stop
//! ```
//!
//! - base: the embedded font, stderr diagnostics, colours, print sizes,
//!   the stop signals' flag and the opening of paths that may block;
//! - physics: the simulation, with no I/O;
//! - formats: scenario files and recorded trajectories;
//! - pictures: the renderer (pixels) and the writers (files), neither of
//!   which knows the other;
//! - run: one run (the pipeline, the still), many (sweeps), their errors,
//!   the progress bar;
//! - face: the command line and the binary; the Python module.

pub mod assets;
pub mod cli;
pub mod diag;
pub mod error;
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
