//! The pictures: the renderer's frames and their marks, the framing of
//! the scene it builds, stills (raster and vector), the video writers, the
//! shaders, and the golden frames of every built-in scenario. Tests that
//! render fail, saying what to install, where no graphics adapter exists.

#[path = "../common/mod.rs"]
mod common;

mod framing;
mod golden;
mod render;
mod render_control;
mod render_marks;
mod render_world;
mod shaders;
mod still;
mod still_world;
mod vector_still;
mod video;
