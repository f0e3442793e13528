//! Run specs for the unit tests of `sim`, built here rather than read from
//! the scenario files, so that `sim` depends on nothing above it even in
//! its tests. Each is the physics of the built-in of the same name (the
//! scenario layer's own tests and `tests/physics.rs` check the files).

use nalgebra::Vector3;

use super::integrator::Integrator;
use super::params::VehicleParams;
use super::rotors::RotorCommand;
use super::run::RunSpec;
use super::so3;
use super::state::State;

/// 3 s at dt = 1 ms, 60 samples a second, RKMK4, default vehicle.
fn spec(initial: State, rpm: [f64; 4]) -> RunSpec {
    RunSpec {
        params: VehicleParams::default(),
        initial,
        rotors: RotorCommand::Constant(rpm),
        integrator: Integrator::Rkmk4,
        duration: 3.0,
        dt: 0.001,
        fps: 60,
        controller: None,
        environment: Default::default(),
    }
}

/// Rotors 1, 3 at `a` and 2, 4 at b = 14,600 rpm with `2 c_T (a^2 + b^2) =
/// m g`: a constant yaw torque at hover thrust, from 1 m up.
pub fn yaw() -> RunSpec {
    let p = VehicleParams::default();
    let b = 14_600.0f64;
    let a = (p.mass * p.gravity / (2.0 * p.thrust_coefficient) - b * b).sqrt();
    let mut initial = State::at_rest();
    initial.position = Vector3::new(0.0, 0.0, -1.0);
    spec(initial, [a, b, a, b])
}

/// All rotors at 16,000 rpm, above hover: a level climb.
pub fn ascend() -> RunSpec {
    spec(State::at_rest(), [16_000.0; 4])
}

/// Rotors off, thrown up and forward while spinning, for 1 s.
pub fn tumble() -> RunSpec {
    let mut initial = State::at_rest();
    initial.velocity = Vector3::new(2.0, 0.0, -5.0);
    initial.body_rate = Vector3::new(1.5, 1.0, 8.0);
    RunSpec {
        duration: 1.0,
        ..spec(initial, [0.0; 4])
    }
}

/// A torque-free spin off the principal axes with gravity off, for 4 s.
pub fn spin() -> RunSpec {
    let mut initial = State::at_rest();
    let [roll, pitch, yaw] = [20.0f64, -10.0, 30.0].map(f64::to_radians);
    initial.rotation = so3::from_euler_zyx(roll, pitch, yaw);
    initial.body_rate = Vector3::new(2.0, 1.5, 3.0);
    let mut s = spec(initial, [0.0; 4]);
    s.params.gravity = 0.0;
    s.duration = 4.0;
    s
}
