//! The environment on vehicles joined by cables (a rig), through
//! `WorldSimulation` as a user's world runs: a load leaning in a steady
//! wind at its exact angle, a drone and its load resting on the ground
//! with their whole weight, rotor failures splitting a rig's steps, and
//! an environment that changes nothing leaving the rig bit for bit.
//!
//! The load's drag: a point-mass load has no drag data of its own, so it
//! takes the body drag of its vehicle's `[drag]` table, per inertial
//! axis, at its airspeed `v_L - wind`: `F = -(c_lin + c_quad |v_a|) v_a`
//! (`crates/sim/src/world/drive.rs`, `docs/world.md`).

use nalgebra::Vector3;
use quadframe::sim::cable::Cable;
use quadframe::sim::control::{ClosedLoop, Reference};
use quadframe::sim::environment::drag::Drag;
use quadframe::sim::environment::failure::RotorHealth;
use quadframe::sim::environment::wind::MeanWind;
use quadframe::sim::environment::{Environment, Wind};
use quadframe::sim::world::{CableSample, LoadSample, WorldSpec};
use quadframe::sim::{State, VehicleParams, WorldSample};

use super::environment::ground;
use super::world::{G, L, ML, MQ, Parts, at, cable, load, rpm_for, vehicle, world_samples};

/// A drone at the origin with a load hanging `phi` rad north of vertical
/// on a taut inextensible cable of length L, for `duration` s.
fn slung(rotors: [f64; 4], phi: f64, duration: f64) -> WorldSpec {
    let mut drone = vehicle("d", at(Vector3::zeros()), rotors, 1e-3, 50);
    drone.run.duration = duration;
    Parts {
        vehicles: vec![drone],
        loads: vec![load(
            "m",
            ML,
            Vector3::new(phi.sin(), 0.0, phi.cos()) * L,
            Vector3::zeros(),
        )],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world()
}

/// The bodies and cables of one sample.
type Motion = (Vec<(State, [f64; 4])>, Vec<LoadSample>, Vec<CableSample>);

/// The bodies and cables of every sample (the vehicles' environment
/// figures left out: a rig with an environment reports them, one without
/// does not).
fn motion(samples: &[WorldSample]) -> Vec<Motion> {
    samples
        .iter()
        .map(|s| {
            let states = s.vehicles.iter().map(|v| (v.state, v.rotor_rpm)).collect();
            (states, s.loads.clone(), s.cables.clone())
        })
        .collect()
}

#[test]
fn a_rig_whose_environment_changes_nothing_is_the_plain_rig_bit_for_bit() {
    // A healthy rotor schedule, a ground far below and a wind with no drag
    // to feel it take the environment's path through the rig's stepping
    // (every stage's wrench from the environment's own thrust sum, the
    // forces asked of the vehicle and the load) and change no bit of an
    // open-loop swing or of a controlled hold. A lost rotor, by contrast,
    // changes nothing before it is lost and the flight after.
    let params = VehicleParams::default();
    let nothing = Environment {
        ground: ground(100.0),
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(3.0, -1.0, 0.0)),
            turbulence: None,
        }),
        health: Some(RotorHealth::healthy()),
        ..Environment::default()
    };
    let open = slung(rpm_for((MQ + ML) * G), 10f64.to_radians(), 1.0);
    let mut held = slung([0.0; 4], 10f64.to_radians(), 1.0);
    held.vehicles[0].controller = Some(ClosedLoop::with_defaults(
        &params,
        Reference::Setpoint {
            position: Vector3::zeros(),
            yaw: 0.3,
        },
    ));
    for plain in [open, held] {
        let (today, _) = world_samples(&plain);
        let mut with = plain.clone();
        with.set_environment(0, nothing.clone());
        let (through, _) = world_samples(&with);
        assert_eq!(motion(&through), motion(&today));
        assert!(through[0].vehicles[0].environment.is_some());
        assert!(today[0].vehicles[0].environment.is_none());
        let mut lost = plain.clone();
        lost.vehicles[0].health = Some(RotorHealth::rotor_lost_at(2, 0.5).unwrap());
        let (lost, sim) = world_samples(&lost);
        // Up to the loss at 0.5 s (sample 25) the same; the tension shown
        // at 0.5 s is already under the wrench in force from then on.
        let before = |s: &[WorldSample]| motion(&s[..25]);
        assert_eq!(before(&lost), before(&today));
        assert_eq!(lost[25].loads, today[25].loads);
        assert_eq!(lost[25].vehicles[0].state, today[25].vehicles[0].state);
        let (a, b) = (&lost[50].vehicles[0].state, &today[50].vehicles[0].state);
        assert!((a.position - b.position).norm() > 1e-3, "{a:?} {b:?}");
        assert_eq!(
            lost[50].vehicles[0].environment.unwrap().efficiency,
            [1.0, 0.0, 1.0, 1.0]
        );
        assert!(sim.stats().steps >= 1000);
    }
}

#[test]
fn a_load_hanging_in_a_steady_wind_leans_at_atan_of_its_drag_over_its_weight() {
    // A controlled drone holds the origin in a steady 3 m/s north wind;
    // its [drag] table's body drag (c_lin = 0.005 N s/m, c_quad = 0.002
    // N s^2/m^2 per axis) acts on it and on the load. At rest, the load's
    // drag is F = (c_lin + c_quad |w|) |w| = 0.033 N north and the cable
    // leans downwind at atan(F / (mL g)) from vertical, whatever the drone's
    // own offset (about 0.25 m downwind). The swing from the start
    // (the drone settling into its offset) decays at about (c_lin + c_quad
    // |w|) / mL = 1.1/s: after 20 s it is far below the tolerance, which
    // is the controller's hold (1e-9 rad).
    let params = VehicleParams::default();
    let (c_lin, c_quad, wind) = (0.005, 0.002, 3.0);
    let drag_force: f64 = (c_lin + c_quad * wind) * wind;
    let exact = (drag_force / (ML * G)).atan();
    let mut spec = slung([0.0; 4], exact, 20.0);
    spec.vehicles[0].controller = Some(ClosedLoop::with_defaults(
        &params,
        Reference::Setpoint {
            position: Vector3::zeros(),
            yaw: 0.0,
        },
    ));
    let environment = Environment {
        drag: Some(Drag {
            body_linear: [c_lin; 3],
            body_quadratic: [c_quad; 3],
            ..Drag::NONE
        }),
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(wind, 0.0, 0.0)),
            turbulence: None,
        }),
        ..Environment::default()
    };
    spec.set_environment(0, environment);
    let (samples, _) = world_samples(&spec);
    let last = samples.last().unwrap();
    let (drone, weight) = (&last.vehicles[0].state, &last.loads[0]);
    let r = weight.position - drone.position;
    let angle = r.x.atan2(r.z);
    eprintln!(
        "load in a {wind} m/s wind: {:.6} deg from vertical, exact {:.6} deg; drone offset {:.4} m, tension {:.6} N",
        angle.to_degrees(),
        exact.to_degrees(),
        drone.position.norm(),
        last.cables[0].tension
    );
    assert!((angle - exact).abs() < 1e-9, "{angle} {exact}");
    assert!(r.y.abs() < 1e-12, "{}", r.y);
    assert!(weight.velocity.norm() < 1e-9 && drone.velocity.norm() < 1e-9);
    // The drone's own drag moved it downwind, and the controller holds it.
    assert!(drone.position.x > 0.1, "{}", drone.position.x);
    // The taut cable carries the load's weight and drag: T = sqrt((mL g)^2 + F^2).
    let tension = (ML * G).hypot(drag_force);
    assert!((last.cables[0].tension - tension).abs() < 1e-9 * tension);
}

#[test]
fn a_drone_and_its_load_landing_rest_on_the_ground_with_their_whole_weight() {
    // Rotors off from a hover 0.6 m above the ground, the load 0.5 m below
    // and 0.3 m beside it on a slack 0.6 m cable: both fall, the load lands
    // first, the drone 0.5 m later beside it (level, on its four hubs and
    // its centre). Once both rest, the ground carries all of their weight:
    // the drone's contact force is m g, the load's (the point-contact law
    // at its centre) mL g, together (m + mL) g. The contact's damping
    // (ratio ~0.4 to 0.5 at ~300 rad/s) leaves nothing of the impacts
    // after 3 s; the tolerance is roundoff of the spring's k delta.
    let ground_z = 0.0;
    let mut drone = vehicle("d", at(Vector3::new(0.0, 0.0, -0.6)), [0.0; 4], 1e-3, 50);
    drone.run.duration = 3.0;
    drone.run.environment.ground = ground(ground_z);
    let length = 0.6;
    let spec = Parts {
        vehicles: vec![drone],
        loads: vec![load(
            "m",
            ML,
            Vector3::new(0.3, 0.0, -0.1),
            Vector3::zeros(),
        )],
        cables: vec![cable(0, 0, length, Cable::Inextensible)],
    }
    .world();
    let (samples, sim) = world_samples(&spec);
    let last = samples.last().unwrap();
    let drone = &last.vehicles[0];
    let on_drone = drone.environment.unwrap().contact_force;
    let weight = &last.loads[0];
    let contact = ground(ground_z).unwrap().contact;
    let on_load = contact.force(ground_z, &weight.position, &weight.velocity);
    let total = -(on_drone.z + on_load.z);
    let expected = (MQ + ML) * G;
    eprintln!(
        "landed: contact on the drone {:.9} N, on the load {:.9} N, total {total:.9} N, (m + mL) g = {expected:.9} N",
        -on_drone.z, -on_load.z
    );
    assert!((total - expected).abs() < 1e-12, "{total} {expected}");
    assert!((-on_drone.z - MQ * G).abs() < 1e-12);
    assert!((-on_load.z - ML * G).abs() < 1e-12);
    // Both at rest on the ground, the cable slack all the way down.
    assert!(drone.state.velocity.norm() < 1e-9 && weight.velocity.norm() < 1e-9);
    assert!(drone.state.position.z > ground_z && weight.position.z > ground_z);
    assert!(samples.iter().all(|s| !s.cables[0].taut));
    assert_eq!(sim.world_stats().jerks, 0);
}
