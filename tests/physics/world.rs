//! A world of bodies against its exact solutions: static
//! hover with a hanging load, the pendulum's period, static rigs of two
//! cables, the controller holding a load, independent drones bit for bit.
//! Built from `WorldSpec`s directly; figures printed with `--nocapture`.

use nalgebra::{Matrix3, Vector3};
use quadframe::sim::cable::Cable;
use quadframe::sim::control::{ClosedLoop, Reference};
use quadframe::sim::elliptic::complete_k;
use quadframe::sim::run::RunSpec;
use quadframe::sim::world::{CableSpec, LoadSpec, RigError, WorldSample, WorldSpec};
use quadframe::sim::{Integrator, SimError, State, VehicleParams, WorldSimulation};

use super::{samples, spec_with};

pub(crate) const MQ: f64 = 0.027;
pub(crate) const ML: f64 = 0.010;
pub(crate) const L: f64 = 0.5;
pub(crate) const G: f64 = 9.81;

/// Equal rotor speeds of total thrust `thrust`, N.
pub(crate) fn rpm_for(thrust: f64) -> [f64; 4] {
    let params = VehicleParams::default();
    [(thrust / (4.0 * params.thrust_coefficient)).sqrt(); 4]
}

/// A vehicle of a test world: its name and the run it flies, as if alone.
#[derive(Debug, Clone)]
pub(crate) struct Drone {
    pub name: String,
    pub run: RunSpec,
}

/// The bodies and cables of a test world.
pub(crate) struct Parts {
    pub vehicles: Vec<Drone>,
    pub loads: Vec<LoadSpec>,
    pub cables: Vec<CableSpec>,
}

impl Parts {
    /// The world of these parts: its timing, gravity, ground and wind the
    /// first vehicle's run's.
    pub(crate) fn world(self) -> WorldSpec {
        let runs: Vec<_> = self.vehicles.into_iter().map(|d| (d.name, d.run)).collect();
        WorldSpec::of_runs(&runs, self.loads, self.cables)
    }
}

/// A vehicle at `initial` on constant `rotors`, dt and fps as given.
pub(crate) fn vehicle(name: &str, initial: State, rotors: [f64; 4], dt: f64, fps: u32) -> Drone {
    Drone {
        name: name.to_string(),
        run: RunSpec {
            dt,
            fps,
            ..spec_with(initial, rotors, VehicleParams::default())
        },
    }
}

pub(crate) fn load(
    name: &str,
    mass: f64,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
) -> LoadSpec {
    LoadSpec {
        name: name.to_string(),
        mass,
        radius: 0.02,
        position,
        velocity,
    }
}

pub(crate) fn cable(vehicle: usize, load: usize, length: f64, law: Cable) -> CableSpec {
    CableSpec {
        name: format!("c{vehicle}-{load}"),
        vehicle,
        load,
        length,
        law,
    }
}

/// Every sample of a world run; panics if it fails.
pub(crate) fn world_samples(spec: &WorldSpec) -> (Vec<WorldSample>, WorldSimulation) {
    let mut sim = WorldSimulation::new(spec);
    let mut out = Vec::new();
    for s in sim.by_ref() {
        out.push(s.expect("world run stays finite"));
    }
    (out, sim)
}

/// Drone at the origin at rest, level, on `rotors`.
pub(crate) fn at(position: Vector3<f64>) -> State {
    State {
        position,
        ..State::at_rest()
    }
}

/// `[t0 + (k) dt]`: the times at which `y` (with its rate `dy`) falls or
/// rises through zero, by the cubic Hermite of consecutive samples
/// (error `O(dt^4)`), bisected to 1e-15 s.
pub(crate) fn crossings(t: &[f64], y: &[f64], dy: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..t.len() {
        if (y[k - 1] < 0.0) == (y[k] < 0.0) {
            continue;
        }
        let h = t[k] - t[k - 1];
        let at = |s: f64| {
            let u = s / h;
            let (h00, h10) = (
                2.0 * u * u * u - 3.0 * u * u + 1.0,
                u * u * u - 2.0 * u * u + u,
            );
            let (h01, h11) = (-2.0 * u * u * u + 3.0 * u * u, u * u * u - u * u);
            h00 * y[k - 1] + h10 * h * dy[k - 1] + h01 * y[k] + h11 * h * dy[k]
        };
        let (mut lo, mut hi) = (0.0, h);
        for _ in 0..200 {
            if hi - lo < 1e-15 {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if (at(mid) < 0.0) == (y[k - 1] < 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out.push(t[k - 1] + 0.5 * (lo + hi));
    }
    out
}

#[test]
fn hanging_load_at_hover_holds_tension_ml_g_and_nothing_moves() {
    // Thrust (mQ + mL) g, cable vertical, all at rest: T = mL g, and every
    // body stays put (roundoff of the thrust, ~1e-16 relative, over 2 s).
    let world = Parts {
        vehicles: vec![vehicle(
            "d",
            at(Vector3::zeros()),
            rpm_for((MQ + ML) * G),
            1e-3,
            50,
        )],
        loads: vec![load("m", ML, Vector3::new(0.0, 0.0, L), Vector3::zeros())],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let mut worst = (0.0f64, 0.0f64);
    for s in &out {
        let c = s.cables[0];
        assert!(c.taut);
        worst.0 = worst.0.max((c.tension - ML * G).abs() / (ML * G));
        let moved = s.vehicles[0].state.position.norm()
            + (s.loads[0].position - Vector3::new(0.0, 0.0, L)).norm()
            + s.vehicles[0].state.velocity.norm()
            + s.loads[0].velocity.norm();
        worst.1 = worst.1.max(moved);
    }
    println!(
        "static hover: tension {:e} rel, motion {:e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-14 && worst.1 < 1e-13, "{worst:?}");
    assert_eq!(sim.world_stats().events, 0);
}

#[test]
fn pendulum_swings_with_the_elliptic_period_and_the_centre_of_mass_stays() {
    // Level drone, thrust (mQ + mL) g: phi'' = -w0^2 sin phi with
    // w0^2 = g (mQ + mL)/(mQ L); period 4 K(sin^2(phi0/2)) / w0.
    let phi0 = 10f64.to_radians();
    let r0 = Vector3::new(phi0.sin(), 0.0, phi0.cos()) * L;
    let mut drone = vehicle(
        "d",
        at(Vector3::zeros()),
        rpm_for((MQ + ML) * G),
        1e-3,
        1000,
    );
    drone.run.duration = 3.7;
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load("m", ML, r0, Vector3::zeros())],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let (mut t, mut phi, mut dphi) = (Vec::new(), Vec::new(), Vec::new());
    let com = |s: &WorldSample| {
        (s.vehicles[0].state.position * MQ + s.loads[0].position * ML) / (MQ + ML)
    };
    let com0 = com(&out[0]);
    let mut drift = 0.0f64;
    for s in &out {
        let r = s.loads[0].position - s.vehicles[0].state.position;
        let w = s.loads[0].velocity - s.vehicles[0].state.velocity;
        t.push(s.t);
        phi.push(r.x.atan2(r.z));
        dphi.push((r.z * w.x - r.x * w.z) / (r.x * r.x + r.z * r.z));
        drift = drift.max((com(s) - com0).xy().norm());
        assert!(s.cables[0].taut);
    }
    let zeros = crossings(&t, &phi, &dphi);
    assert!(zeros.len() >= 6, "{zeros:?}");
    let n = zeros.len() - 1;
    let period = 2.0 * (zeros[n] - zeros[0]) / n as f64;
    let w0 = (G * (MQ + ML) / (MQ * L)).sqrt();
    let exact = 4.0 * complete_k((0.5 * phi0).sin().powi(2)) / w0;
    println!(
        "pendulum: period {period:.12} s, exact {exact:.12} s ({:e}); small-angle {:.6}; com drift {drift:e} m; length error {:e}",
        period - exact,
        2.0 * std::f64::consts::PI / w0,
        sim.world_stats().max_length_error
    );
    assert!((exact - 1.21406).abs() < 5e-6, "{exact}");
    assert!((period - exact).abs() < 1e-6, "{period} vs {exact}");
    assert!(drift < 1e-12, "{drift}");
    assert_eq!(sim.world_stats().events, 0);
}

/// A level-at-rest drone `R` tilted about e2 so that `R e3` is along `n`.
fn tilted(position: Vector3<f64>, n: Vector3<f64>) -> State {
    let theta = n.x.atan2(n.z);
    let (s, c) = theta.sin_cos();
    State {
        position,
        rotation: Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        ..State::at_rest()
    }
}

#[test]
fn pair_of_drones_holds_one_load_at_the_exact_tensions() {
    // Load at depth 0.4 m midway between drones 0.6 m apart on 0.5 m
    // cables: 2 T cos(theta) = mL g, T = mL g L / (2 * 0.4). Each drone
    // tilted so that its thrust balances its weight and the cable's pull.
    let (a, depth) = (0.3, 0.4);
    let tension = ML * G * L / (2.0 * depth);
    let load_at = Vector3::new(0.0, 0.0, depth);
    let mut vehicles = Vec::new();
    for (name, x) in [("left", -a), ("right", a)] {
        let p = Vector3::new(x, 0.0, 0.0);
        let q = (load_at - p) / L;
        let n = Vector3::new(0.0, 0.0, MQ * G) + q * tension;
        vehicles.push(vehicle(name, tilted(p, n), rpm_for(n.norm()), 1e-3, 50));
    }
    let world = Parts {
        vehicles,
        loads: vec![load("m", ML, load_at, Vector3::zeros())],
        cables: vec![
            cable(0, 0, L, Cable::Inextensible),
            cable(1, 0, L, Cable::Inextensible),
        ],
    }
    .world();
    let (out, _) = world_samples(&world);
    let mut worst = (0.0f64, 0.0f64);
    for s in &out {
        for c in &s.cables {
            assert!(c.taut);
            worst.0 = worst.0.max((c.tension - tension).abs() / tension);
        }
        worst.1 = worst
            .1
            .max((s.loads[0].position - load_at).norm() + s.loads[0].velocity.norm());
        for (v, x) in s.vehicles.iter().zip([-a, a]) {
            worst.1 = worst
                .1
                .max((v.state.position - Vector3::new(x, 0.0, 0.0)).norm());
        }
    }
    println!(
        "pair static: tension {:e} rel, motion {:e} m",
        worst.0, worst.1
    );
    assert!(worst.0 < 1e-13 && worst.1 < 1e-12, "{worst:?}");
}

#[test]
fn two_loads_under_one_drone_hang_at_their_own_weights() {
    // The tensions are coupled through the drone (A has 1/mQ off the
    // diagonal); the solve must still give T_j = mL_j g.
    let (m2, l2) = (0.005, 0.3);
    let world = Parts {
        vehicles: vec![vehicle(
            "d",
            at(Vector3::zeros()),
            rpm_for((MQ + ML + m2) * G),
            1e-3,
            50,
        )],
        loads: vec![
            load("a", ML, Vector3::new(0.0, 0.0, L), Vector3::zeros()),
            load("b", m2, Vector3::new(0.0, 0.0, l2), Vector3::zeros()),
        ],
        cables: vec![
            cable(0, 0, L, Cable::Inextensible),
            cable(0, 1, l2, Cable::Inextensible),
        ],
    }
    .world();
    let (out, _) = world_samples(&world);
    for s in &out {
        for (c, m) in s.cables.iter().zip([ML, m2]) {
            assert!(
                (c.tension - m * G).abs() < 1e-14 * m * G,
                "{} vs {}",
                c.tension,
                m * G
            );
        }
        assert!(s.vehicles[0].state.position.norm() < 1e-13);
    }
}

#[test]
fn controller_carrying_a_load_holds_its_reference_and_the_load_weight() {
    // A drone flown to hold (0, 0, -1) with the load hanging below: the
    // law flies with mQ + mL, so thrust (mQ + mL) g and no sag. Without
    // the carried mass it would sag by mL g / kx_z = 0.24 m.
    let hold = Vector3::new(0.0, 0.0, -1.0);
    let params = VehicleParams::default();
    let reference = Reference::Setpoint {
        position: hold,
        yaw: 0.0,
    };
    let mut drone = vehicle("d", at(hold), [0.0; 4], 1e-3, 50);
    drone.run.controller = Some(ClosedLoop::with_defaults(&params, reference));
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load(
            "m",
            ML,
            hold + Vector3::new(0.0, 0.0, L),
            Vector3::zeros(),
        )],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, _) = world_samples(&world);
    let last = out.last().unwrap();
    let sag = (last.vehicles[0].state.position - hold).norm();
    let t = last.cables[0].tension;
    println!(
        "carried hover: sag {sag:e} m, tension {t} N (mL g = {})",
        ML * G
    );
    assert!(sag < 1e-9, "{sag}");
    assert!((t - ML * G).abs() < 1e-9, "{t}");
}

#[test]
fn independent_drones_fly_bit_for_bit_as_each_alone() {
    let mut tumbling = State::at_rest();
    tumbling.body_rate = Vector3::new(3.0, -2.0, 5.0);
    let heavy = VehicleParams {
        mass: 0.03,
        ..VehicleParams::default()
    };
    let runs = [
        spec_with(
            tumbling,
            [15_000.0, 14_000.0, 15_500.0, 14_200.0],
            VehicleParams::default(),
        ),
        spec_with(at(Vector3::new(1.0, 2.0, -3.0)), [14_480.0; 4], heavy),
        spec_with(State::at_rest(), [0.0; 4], VehicleParams::default()),
    ];
    let world = Parts {
        vehicles: runs
            .iter()
            .enumerate()
            .map(|(i, run)| Drone {
                name: format!("v{i}"),
                run: run.clone(),
            })
            .collect(),
        loads: Vec::new(),
        cables: Vec::new(),
    }
    .world();
    let (out, _) = world_samples(&world);
    for (i, run) in runs.iter().enumerate() {
        let alone = samples(run);
        assert_eq!(alone.len(), out.len());
        for (a, w) in alone.iter().zip(&out) {
            assert_eq!(*a, w.vehicles[i], "vehicle {i} at t = {}", a.t);
        }
    }
}

#[test]
fn rig_on_another_integrator_is_refused_as_the_first_item() {
    // A rig is stepped with RKMK4 only; the check a scenario reader makes
    // is the one the run yields.
    let mut drone = vehicle("d", at(Vector3::zeros()), rpm_for((MQ + ML) * G), 1e-3, 50);
    drone.run.integrator = Integrator::LieEuler;
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load("m", ML, Vector3::new(0.0, 0.0, L), Vector3::zeros())],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let expected = RigError::Integrator {
        vehicle: "d".to_string(),
        integrator: Integrator::LieEuler,
    };
    assert_eq!(world.check_rigs(), Err(expected.clone()));
    let mut sim = WorldSimulation::new(&world);
    assert_eq!(sim.next(), Some(Err(SimError::Rig(expected))));
    assert_eq!(sim.next(), None);
}
