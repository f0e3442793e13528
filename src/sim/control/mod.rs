//! Closed-loop flight, sim-layer parts: the mixer from a commanded thrust
//! and moment to rotor speeds within their limits, and the first-order lag
//! of each rotor's speed behind its command. Pure functions, no I/O.

pub mod mixer;
pub mod motor;
