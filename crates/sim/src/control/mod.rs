//! Closed-loop flight, the sim-layer parts: the control laws ([`Law`],
//! each one implementation of [`ControlLaw`], such as the geometric
//! tracking controller on SE(3)) and the flat reference trajectories they follow
//! (closed forms and splines through timed knots), the mixer from a
//! commanded thrust and moment to rotor speeds within their limits, the
//! first-order lag of each rotor's speed behind its command, and the
//! per-run flight state the run ([`crate::Simulation`]) steps with.
//! No I/O; nothing allocates once a run has started (a spline allocates its
//! legs when it is built).

pub mod closed_loop;
pub mod crazyflie;
pub mod feasibility;
mod flight;
pub mod geometric;
#[macro_use]
pub mod law;
pub mod mixer;
pub mod motor;
pub mod reference;
pub mod spline;

pub use closed_loop::{ClosedLoop, ControlRate, ControlSample, ControlStats, ControllerError};
pub use feasibility::{Peak, peak_thrust};
pub(crate) use flight::{Flight, FlightDrive, StepForcing};
pub use geometric::{Command, Flat, GeometricGains, TrackingErrors, geometric};
pub use law::{Actuation, Axes, ControlLaw, Gain, GainBound, LawSample};
pub use reference::{Reference, YawLaw};
pub use spline::{Knot, MAX_KNOTS, Spline, SplineError};

// The registry of control laws: one line per law, its type (see
// `law.rs`; a law's `NAME` is its `[controller] type`).
control_laws! {
    /// Lee, Leok & McClamroch's geometric tracking law on SE(3).
    Geometric(geometric::GeometricGains),
    /// The Crazyflie firmware's default cascaded PID.
    CrazyfliePid(crazyflie::stabilizer::Crazyflie<crazyflie::pid::Pid>),
    /// The Crazyflie firmware's Mellinger controller.
    CrazyflieMellinger(crazyflie::stabilizer::Crazyflie<crazyflie::mellinger::Mellinger>),
    /// The Crazyflie firmware's INDI controller with its position loop.
    CrazyflieIndi(crazyflie::stabilizer::Crazyflie<crazyflie::indi::Indi>),
    /// The Crazyflie firmware's Lee controller (force/torque).
    CrazyflieLee(crazyflie::stabilizer::Crazyflie<crazyflie::lee::Lee>),
    /// The Crazyflie firmware's tilt-prioritised Brescianini controller.
    CrazyflieBrescianini(crazyflie::stabilizer::Crazyflie<crazyflie::brescianini::Brescianini>),
}
