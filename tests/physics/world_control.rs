//! Controllers in a rig: the common step grid of several rates,
//! and each kind of loop (sampled with instant or lagging motors,
//! continuous) holding a hanging load at its reference.

use nalgebra::Vector3;
use quadframe::sim::cable::Cable;
use quadframe::sim::control::motor::MotorLag;
use quadframe::sim::control::{ClosedLoop, ControlRate, Reference};
use quadframe::sim::{VehicleParams, WorldSimulation};

use super::world::{G, L, ML, Parts, at, cable, load, vehicle, world_samples};

fn holding(position: Vector3<f64>, rate: ControlRate, motor: MotorLag) -> ClosedLoop {
    let reference = Reference::Setpoint { position, yaw: 0.0 };
    ClosedLoop {
        rate,
        motor,
        ..ClosedLoop::with_defaults(&VehicleParams::default(), reference)
    }
}

#[test]
fn rig_of_two_controller_rates_steps_on_their_lcm_and_updates_each_on_time() {
    // 500 Hz and 400 Hz at 50 fps: the rig steps at 1/lcm(50, 500, 400)
    // = 1/2000 s, and each controller updates exactly at k / r: 501 and
    // 401 updates in 1 s, counting t = 0 and t = 1.
    let mut vehicles = Vec::new();
    for (name, x, rate) in [("a", -0.3, 500), ("b", 0.3, 400)] {
        let p = Vector3::new(x, 0.0, -1.0);
        let mut v = vehicle(name, at(p), [0.0; 4], 1e-3, 50);
        v.run.duration = 1.0;
        v.run.controller = Some(holding(p, ControlRate::Hz(rate), MotorLag::INSTANT));
        vehicles.push(v);
    }
    let world = Parts {
        vehicles,
        loads: vec![load(
            "m",
            ML,
            Vector3::new(0.0, 0.0, -0.6),
            Vector3::zeros(),
        )],
        cables: vec![
            cable(0, 0, L, Cable::Inextensible),
            cable(1, 0, L, Cable::Inextensible),
        ],
    }
    .world();
    world.check_rigs().unwrap();
    let (out, sim) = world_samples(&world);
    assert_eq!(sim.step_size(), 1.0 / 2000.0);
    let updates: Vec<u64> = sim
        .vehicle_stats()
        .iter()
        .map(|s| s.control.unwrap().updates)
        .collect();
    assert_eq!(updates, [501, 401]);
    assert_eq!(sim.vehicle_stats()[0].steps, 2000);
    assert!(out.iter().all(|s| s.cables.iter().all(|c| c.taut)));
}

#[test]
fn pair_of_controlled_drones_holds_its_references_against_the_cables_pull() {
    // Two drones 0.6 m apart holding a load 0.4 m below their midpoint:
    // each cable pulls its drone inwards by mL g (0.3/0.4)/2 = 0.037 N.
    // The measured pull fed forward, each drone holds its reference once
    // it has tilted into it (from level at t = 0); fed only the load's
    // weight, it would sit 0.15 m inwards (kx = 0.18 N/m).
    let mut vehicles = Vec::new();
    for (name, x) in [("a", -0.3), ("b", 0.3)] {
        let p = Vector3::new(x, 0.0, -1.0);
        let mut v = vehicle(name, at(p), [0.0; 4], 1e-3, 50);
        v.run.duration = 8.0;
        v.run.controller = Some(holding(p, ControlRate::Hz(500), MotorLag::INSTANT));
        vehicles.push(v);
    }
    let world = Parts {
        vehicles,
        loads: vec![load(
            "m",
            ML,
            Vector3::new(0.0, 0.0, -0.6),
            Vector3::zeros(),
        )],
        cables: vec![
            cable(0, 0, L, Cable::Inextensible),
            cable(1, 0, L, Cable::Inextensible),
        ],
    }
    .world();
    let (out, _) = world_samples(&world);
    let last = out.last().unwrap();
    let tension = ML * G * L / (2.0 * 0.4);
    for ((v, x), c) in last.vehicles.iter().zip([-0.3, 0.3]).zip(&last.cables) {
        let off = (v.state.position - Vector3::new(x, 0.0, -1.0)).norm();
        println!(
            "pair held: off by {off:e} m; tension {} N (static {tension})",
            c.tension
        );
        assert!(off < 1e-7, "{off}");
        assert!(
            (c.tension - tension).abs() < 1e-7 * tension,
            "{}",
            c.tension
        );
    }
}

#[test]
fn every_kind_of_loop_holds_a_hanging_load_without_sagging() {
    // The carried mass is in the law whatever its timing: sampled with
    // instant motors, sampled with lagging motors (the wrench at each
    // stage from the lagged speeds), continuous (the law at each stage).
    let hold = Vector3::new(0.0, 0.0, -1.0);
    let lag = MotorLag::new(Some(0.03)).unwrap();
    for (name, rate, motor) in [
        ("500 Hz", ControlRate::Hz(500), MotorLag::INSTANT),
        ("500 Hz lagged", ControlRate::Hz(500), lag),
        ("continuous", ControlRate::Continuous, MotorLag::INSTANT),
    ] {
        let mut drone = vehicle("d", at(hold), [0.0; 4], 1e-3, 50);
        drone.run.controller = Some(holding(hold, rate, motor));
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
        let mut sim = WorldSimulation::new(&world);
        let last = sim.by_ref().last().unwrap().unwrap();
        let sag = (last.vehicles[0].state.position - hold).norm();
        let t = last.cables[0].tension;
        println!("{name}: sag {sag:e} m, tension {t} N");
        assert!(sag < 1e-9, "{name}: {sag}");
        assert!((t - ML * G).abs() < 1e-9, "{name}: {t}");
        assert!(sim.stats().control.unwrap().updates > 0);
    }
}

#[test]
fn controlled_drone_stays_near_its_reference_and_the_swing_under_it_decays() {
    // Load released at 10 degrees under a drone holding (0, 0, -1) at
    // 500 Hz. The cable's pull fed forward, the drone tilts into it; the
    // lag of its attitude loop behind the pull lets the position loop's
    // damping take energy out of the swing: the closed loop is stable, the
    // drone wanders ~1 cm and the swing dies down (10 to 1.2 degrees in
    // 10 s). Fed only the load's weight, the swing's horizontal pull
    // (mL g sin 10 deg = 0.017 N against kx = 0.18 N/m) would move it ~0.1 m.
    let hold = Vector3::new(0.0, 0.0, -1.0);
    let phi0 = 10f64.to_radians();
    let mut drone = vehicle("d", at(hold), [0.0; 4], 1e-3, 100);
    drone.run.duration = 10.0;
    drone.run.controller = Some(holding(hold, ControlRate::Hz(500), MotorLag::INSTANT));
    let start = hold + Vector3::new(phi0.sin(), 0.0, phi0.cos()) * L;
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load("m", ML, start, Vector3::zeros())],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, _) = world_samples(&world);
    let (mut wander, mut late) = (0.0f64, 0.0f64);
    for s in &out {
        wander = wander.max((s.vehicles[0].state.position - hold).norm());
        let r = s.loads[0].position - s.vehicles[0].state.position;
        if s.t > 9.0 {
            late = late.max(r.x.atan2(r.z).abs());
        }
        assert!(s.cables[0].taut);
    }
    println!(
        "swing under a held drone: drone wanders {wander:e} m; amplitude after 9 s {:.4} deg",
        late.to_degrees()
    );
    assert!(wander < 0.02, "{wander}");
    assert!(late < 0.5 * phi0, "{}", late.to_degrees());
}

#[test]
fn controlled_drone_with_a_bouncing_elastic_load_stays_near_its_reference() {
    // The load dropped from 0.3 m beside a drone holding (0, 0, -1) on an
    // elastic cable (k = 20 N/m, c = 0.05 N s/m): it falls, stretches the
    // cable, bounces. Its first pull, near v sqrt(k mL) = 1.3 N, is past
    // what the rotors give (0.59 N): the drone is pulled ~0.14 m before it
    // recovers. The pull it feeds forward changes at the bounce's 7 Hz,
    // well inside its 500 Hz updates: it stays stable and returns to its
    // reference (under 1 cm by 5 s) as the damping takes the bounce out.
    let hold = Vector3::new(0.0, 0.0, -1.0);
    let mut drone = vehicle("d", at(hold), [0.0; 4], 1e-3, 100);
    drone.run.duration = 5.0;
    drone.run.controller = Some(holding(hold, ControlRate::Hz(500), MotorLag::INSTANT));
    let law = Cable::Elastic {
        stiffness: 20.0,
        damping: 0.05,
    };
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load(
            "m",
            ML,
            hold + Vector3::new(0.3, 0.0, 0.0),
            Vector3::zeros(),
        )],
        cables: vec![cable(0, 0, L, law)],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let wander = out
        .iter()
        .map(|s| (s.vehicles[0].state.position - hold).norm())
        .fold(0.0, f64::max);
    let last = out.last().unwrap();
    let settle = (last.vehicles[0].state.position - hold).norm();
    println!(
        "elastic under control: wander {wander:.4} m, at 5 s {settle:e} m, tension {} N; {:?}",
        last.cables[0].tension,
        sim.world_stats()
    );
    assert!(wander < 0.3, "{wander}");
    assert!(settle < 0.01, "{settle}");
    assert!(sim.world_stats().elastic_switches >= 1);
}
