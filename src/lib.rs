//! quadframe: a quadrotor simulated from first principles and rendered
//! headless.
//!
//! This crate is the face: the command line ([`cli`]) and the binary. It
//! re-exports the layers, each a crate of its own, under the names below.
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
//! import each other round a circle. Each group is a crate of the
//! workspace, whose dependencies are the layers below it, so Cargo
//! refuses an import upwards: `crates/base`, `crates/sim`,
//! `crates/formats`, `crates/render` | `crates/output`, `crates/run`, and
//! this crate (`src/`, the face) | `python/`. `tests/architecture.rs`
//! reads this table and checks every file of `src/`, `crates/*/src/` and
//! `python/src/` against it, inside each crate too; the README's Layout
//! section repeats it.
//!
//! ```text
//! face:     cli main | python
//! run:      sweep still pipeline error progress
//! pictures: render | output
//! formats:  scenario replay recording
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

pub mod cli;

pub use quadframe_run::{
    assets, diag, error, note, note_inline, output, palette, pipeline, print, progress, render,
    replay, scenario, sim, still, stop, sweep,
};
