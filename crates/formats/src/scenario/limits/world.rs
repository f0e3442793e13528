//! A world's limits besides its fields' bounds: its loads' and cables'
//! starts, and its run's cost in body-steps; re-exported by `limits`.

use super::{LimitError, MAX_STEPS, step_count};
use crate::sim::WorldSpec;
use crate::sim::world::RigMembers;

/// A load's drawing radius where the file gives none, m.
pub const DEFAULT_LOAD_RADIUS: f64 = 0.02;
/// How far past its length an inextensible cable may start, as a
/// fraction of its length (a load placed by hand, printed to 10 digits):
/// more is a cable stretched past what it can be.
pub const STRETCH_TOLERANCE: f64 = 1e-9;
/// Closest a load may start to its cable's vehicle, as a fraction of the
/// cable's length (at the vehicle's centre the cable has no direction).
pub const MIN_LOAD_DISTANCE: f64 = 1e-3;
/// Most cables in one rig (vehicles and loads joined by cables), whose
/// tensions are solved together: the physics' bound.
pub use crate::sim::world::MAX_CABLES_PER_RIG;
/// Largest `|lambda| h` of an elastic cable's own mode (`mu s^2 + c s + k`,
/// `mu` the reduced mass of its two bodies) for the step `h`: at 1, a
/// period takes 2 pi steps; RK4 is unstable past 2.8.
pub const MAX_CABLE_MODE_STEP: f64 = 1.0;

/// A world's body-steps: each vehicle flying alone its own steps, and
/// each rig (vehicles and loads joined by cables, stepped together on
/// the grid of the lcm of the fps and their controllers' rates) its
/// steps times its bodies.
pub fn body_steps(world: &WorldSpec) -> f64 {
    let rigs = world.rigs();
    let alone: f64 = (0..world.vehicles.len())
        .filter(|i| !rigs.iter().any(|r| r.vehicles.contains(i)))
        .map(|i| step_count(&world.run(i)))
        .sum();
    let joined: f64 = rigs
        .iter()
        .map(|r| (r.vehicles.len() + r.loads.len()) as f64 * rig_steps(world, r))
        .sum();
    alone + joined
}

/// The steps of one rig: on the grid of the lcm of the fps and its
/// controllers' rates in Hz ([`WorldSpec::rig_grid`]), and at least each
/// of its vehicles' own.
fn rig_steps(world: &WorldSpec, rig: &RigMembers) -> f64 {
    let own = rig.vehicles.iter().map(|&v| step_count(&world.run(v)));
    let own = own.fold(0.0, f64::max);
    match world.rig_grid(rig) {
        Ok((per_sample, _, _)) => ((world.sample_count() - 1) as f64 * per_sample as f64).max(own),
        // A grid past its bound is refused by the rig's own check.
        Err(_) => own,
    }
}

/// A whole world: at most [`MAX_STEPS`] body-steps ([`body_steps`])
/// unless `allow_long_run` (each vehicle's own run is checked by
/// [`super::run_length`]).
pub fn world_length(world: &WorldSpec, allow_long_run: bool) -> Result<(), LimitError> {
    let body_steps = body_steps(world);
    if !allow_long_run && body_steps > MAX_STEPS {
        return Err(LimitError::TooManyBodySteps {
            body_steps,
            bodies: world.vehicles.len() + world.loads.len(),
            duration: world.timing.duration,
            step: world.run(0).step(),
        });
    }
    Ok(())
}
