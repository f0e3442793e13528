//! The environment around the vehicle (issue 12): ground contact, ground
//! effect, drag, wind and rotor failure, as pure models with exact tests.
//!
//! Not yet wired into scenarios or the run: nothing here is called by
//! `sim::run`, the scenario format or the CLI, so every existing run is
//! unchanged bit for bit. Each model is a plain function of the state it
//! needs (heights, velocities, rotor speeds, time) and returns a factor,
//! a force or a moment; a later session adds them to the right-hand side
//! (and splits steps at contact and at schedule changes).
//!
//! Frames and units follow `shared/physics.md`: inertial NED (z down, so
//! the ground lies at a positive z below the start), body frame e1 nose,
//! e2 starboard, e3 down; rotor speeds in rpm as everywhere else in the
//! crate unless a model says rad/s (and converts exactly).
//!
//! Suggested defaults for the wiring: the gym-pybullet-drones ground-effect
//! law ([`ground_effect::GroundEffect::gym_crazyflie`]), since its
//! coefficient was fitted to the Crazyflie itself, while Cheeseman &
//! Bennett's is single-rotor helicopter theory; RotorPy's rotor drag
//! ([`drag::Drag::CRAZYFLIE_ROTORS`]); [`contact::GroundContact::CRAZYFLIE`].

pub mod contact;
pub mod drag;
pub mod failure;
pub mod ground_effect;
pub mod wind;
