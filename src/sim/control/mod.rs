//! Closed-loop control: the geometric tracking controller on SE(3) and the
//! flat reference trajectories it follows. Pure functions of the state and
//! the reference, no I/O and no allocation.

pub mod geometric;
pub mod reference;

pub use geometric::{Command, Flat, GeometricGains, TrackingErrors, geometric};
pub use reference::{Reference, YawLaw};
