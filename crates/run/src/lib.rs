//! quadframe's run layer: one run ([`pipeline`], [`still`]), many
//! ([`sweep`]), their errors ([`error`]) and the progress bar
//! ([`progress`]). It re-exports the layers below under the names the
//! faces use (`sim`, `scenario`, `render`, ...), so the command line and
//! the Python package reach every layer through this crate.

pub mod error;
pub mod pipeline;
pub mod progress;
pub mod still;
pub mod sweep;

pub use quadframe_base::{assets, diag, note, note_inline, palette, print, stop};
pub use quadframe_formats::{replay, scenario};
pub use quadframe_output as output;
pub use quadframe_render as render;
pub use quadframe_sim as sim;
