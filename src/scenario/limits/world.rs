//! The bounds of a world's loads and cables (issue 11), and its run's
//! cost in body-steps; re-exported by `limits`.

use super::{Bound, LimitError, MASS, MAX_STEPS, Min, step_count};
use crate::sim::WorldSpec;

/// A load's mass, kg: the vehicle's bound.
pub const LOAD_MASS: Bound = MASS;
/// The radius a load is drawn with, m (the physics takes it as a point).
pub const LOAD_RADIUS: Bound = Bound {
    min: Min::AtLeast(1e-4),
    max: 100.0,
    unit: "m",
    why: "from a tenth of a millimetre to a hundred metres, as an arm",
};
/// A load's drawing radius where the file gives none, m.
pub const DEFAULT_LOAD_RADIUS: f64 = 0.02;
/// A cable's rest length, m.
pub const CABLE_LENGTH: Bound = Bound {
    min: Min::AtLeast(1e-3),
    max: 1e3,
    unit: "m",
    why: "from a millimetre to a kilometre",
};
/// An elastic cable's stiffness k, N/m.
pub const STIFFNESS: Bound = Bound {
    min: Min::Positive,
    max: 1e9,
    unit: "N/m",
    why: "a steel rod's, a centimetre thick and a metre long, is 1e7",
};
/// An elastic cable's damping c, N s/m.
pub const DAMPING: Bound = Bound {
    min: Min::AtLeast(0.0),
    max: 1e6,
    unit: "N s/m",
    why: "past any rope or rod a drone carries",
};
/// How far past its length an inextensible cable may start, as a
/// fraction of its length (a load placed by hand, printed to 10 digits):
/// more is a cable stretched past what it can be.
pub const STRETCH_TOLERANCE: f64 = 1e-9;
/// Closest a load may start to its cable's vehicle, as a fraction of the
/// cable's length (at the vehicle's centre the cable has no direction).
pub const MIN_LOAD_DISTANCE: f64 = 1e-3;
/// Most cables in one rig (vehicles and loads joined by cables), whose
/// tensions are solved together.
pub const MAX_CABLES_PER_RIG: usize = 16;
/// Largest `|lambda| h` of an elastic cable's own mode (`mu s^2 + c s + k`,
/// `mu` the reduced mass of its two bodies) for the step `h`: at 1, a
/// period takes 2 pi steps; RK4 is unstable past 2.8.
pub const MAX_CABLE_MODE_STEP: f64 = 1.0;

/// A world's body-steps: each vehicle's steps, and each load's, stepped
/// with the vehicle of its first cable (`load_vehicle[j]`).
pub fn body_steps(world: &WorldSpec, load_vehicle: &[usize]) -> f64 {
    let vehicles: f64 = world.vehicles.iter().map(|v| step_count(&v.run)).sum();
    let loads: f64 = load_vehicle
        .iter()
        .map(|&i| step_count(&world.vehicles[i].run))
        .sum();
    vehicles + loads
}

/// A whole world: at most [`MAX_STEPS`] body-steps ([`body_steps`])
/// unless `allow_long_run` (each vehicle's own run is checked by
/// [`run_length`]).
pub fn world_length(
    world: &WorldSpec,
    load_vehicle: &[usize],
    allow_long_run: bool,
) -> Result<(), LimitError> {
    let body_steps = body_steps(world, load_vehicle);
    if !allow_long_run && body_steps > MAX_STEPS {
        let first = world.first();
        return Err(LimitError::TooManyBodySteps {
            body_steps,
            bodies: world.vehicles.len() + world.loads.len(),
            duration: first.duration,
            step: first.step(),
        });
    }
    Ok(())
}
