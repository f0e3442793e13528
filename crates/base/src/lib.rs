//! quadframe's base layer: what every other layer may use and which uses
//! nothing of theirs.
//!
//! - [`assets`]: the embedded font;
//! - [`diag`]: diagnostics on stderr ([`note!`], [`note_inline!`]);
//! - [`palette`]: the colours, and colour-vision checks;
//! - [`print`]: print widths;
//! - [`stop`]: the stop signals' flag, and the opening of paths that may
//!   block.

pub mod assets;
pub mod diag;
pub mod palette;
pub mod print;
pub mod stop;
