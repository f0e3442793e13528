//! The files a run writes besides pictures: the CSV, the figures (as
//! drawn and as printed), the manifest, a world's outputs, and how the
//! binary writes onto FIFOs, links and standard output.

#[path = "../common/mod.rs"]
mod common;

mod closed_loop_outputs;
mod environment_outputs;
mod figure_print;
mod output_files;
mod plots;
mod world_outputs;
