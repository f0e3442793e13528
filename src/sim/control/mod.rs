//! Closed-loop flight, the sim-layer parts: the geometric tracking
//! controller on SE(3) and the flat reference trajectories it follows, the
//! mixer from a commanded thrust and moment to rotor speeds within their
//! limits, and the first-order lag of each rotor's speed behind its
//! command. Pure functions of the state and the reference: no I/O, no
//! allocation. The run ([`crate::sim::Simulation`]) drives them.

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
pub(crate) use flight::Flight;
pub use geometric::{Command, Flat, GeometricGains, TrackingErrors, geometric};
pub use reference::{Reference, YawLaw};
pub use spline::{Knot, MAX_KNOTS, Spline, SplineError};
