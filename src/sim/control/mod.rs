//! Closed-loop flight, the sim-layer parts: the geometric tracking
//! controller on SE(3) and the flat reference trajectories it follows
//! (closed forms and splines through timed knots), the mixer from a
//! commanded thrust and moment to rotor speeds within their limits, the
//! first-order lag of each rotor's speed behind its command, and the
//! per-run flight state the run ([`crate::sim::Simulation`]) steps with.
//! No I/O; nothing allocates once a run has started (a spline allocates its
//! legs when it is built).

pub mod closed_loop;
pub mod feasibility;
mod flight;
pub mod geometric;
pub mod mixer;
pub mod motor;
pub mod reference;
pub mod spline;

pub use closed_loop::{ClosedLoop, ControlRate, ControlSample, ControlStats, ControllerError};
pub use feasibility::{Peak, peak_thrust};
pub(crate) use flight::{Flight, StepForcing};
pub use geometric::{Command, Flat, GeometricGains, TrackingErrors, geometric};
pub use reference::{Reference, YawLaw};
pub use spline::{Knot, MAX_KNOTS, Spline, SplineError};
