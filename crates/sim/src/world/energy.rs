//! The world's mechanical energy and momenta, for the checks and the
//! plots of what is conserved: with every rotor off and no damping the
//! energy holds (a taut inextensible cable does no net work; an elastic
//! one stores `k delta^2 / 2`), less what each slack-to-taut jerk takes;
//! with gravity off too, the linear and angular momenta hold.

use nalgebra::Vector3;

use super::{WorldSample, WorldSpec};
use crate::cable::Cable;
use crate::dynamics::Model;

/// Kinetic energy of every body (translation, and each drone's rotation),
/// plus gravity's potential `-m g z` (NED, z down), plus the elastic
/// energy of each stretched elastic cable, J.
pub fn energy(spec: &WorldSpec, sample: &WorldSample) -> f64 {
    let g = spec.gravity;
    let mut total = 0.0;
    for (vehicle, s) in spec.vehicles.iter().zip(&sample.vehicles) {
        let m = vehicle.params.mass;
        let model = Model::new(vehicle.params);
        total += 0.5 * m * s.state.velocity.norm_squared() + model.rotational_energy(&s.state)
            - m * g * s.state.position.z;
    }
    for (load, s) in spec.loads.iter().zip(&sample.loads) {
        total += 0.5 * load.mass * s.velocity.norm_squared() - load.mass * g * s.position.z;
    }
    for cable in &spec.cables {
        if let Cable::Elastic { stiffness, .. } = cable.law {
            let from = sample.vehicles[cable.vehicle].state.position;
            let to = sample.loads[cable.load].position;
            let stretch = ((to - from).norm() - cable.length).max(0.0);
            total += 0.5 * stiffness * stretch * stretch;
        }
    }
    total
}

/// Linear momentum `sum m v` of every body, kg m/s.
pub fn momentum(spec: &WorldSpec, sample: &WorldSample) -> Vector3<f64> {
    let vehicles = spec
        .vehicles
        .iter()
        .zip(&sample.vehicles)
        .map(|(v, s)| s.state.velocity * v.params.mass);
    let loads = spec
        .loads
        .iter()
        .zip(&sample.loads)
        .map(|(l, s)| s.velocity * l.mass);
    vehicles.chain(loads).sum()
}

/// Angular momentum about the inertial origin, kg m^2/s: `sum m x x v` of
/// every body plus each drone's spin `R J w`.
pub fn angular_momentum(spec: &WorldSpec, sample: &WorldSample) -> Vector3<f64> {
    let mut total = Vector3::zeros();
    for (vehicle, s) in spec.vehicles.iter().zip(&sample.vehicles) {
        let m = vehicle.params.mass;
        let model = Model::new(vehicle.params);
        total += s.state.position.cross(&s.state.velocity) * m + model.angular_momentum(&s.state);
    }
    for (load, s) in spec.loads.iter().zip(&sample.loads) {
        total += s.position.cross(&s.velocity) * load.mass;
    }
    total
}

/// Centre of mass of every body, m.
pub fn centre_of_mass(spec: &WorldSpec, sample: &WorldSample) -> Vector3<f64> {
    let mut weighted = Vector3::zeros();
    let mut mass = 0.0;
    for (vehicle, s) in spec.vehicles.iter().zip(&sample.vehicles) {
        weighted += s.state.position * vehicle.params.mass;
        mass += vehicle.params.mass;
    }
    for (load, s) in spec.loads.iter().zip(&sample.loads) {
        weighted += s.position * load.mass;
        mass += load.mass;
    }
    weighted / mass
}
