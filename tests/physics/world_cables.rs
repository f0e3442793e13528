//! A world's cables against their exact solutions: the
//! rotors-off spinning pair, the slack-to-taut jerk, the elastic cable's
//! axial oscillation and its first slack instant. Figures printed with
//! `--nocapture`.

use nalgebra::Vector3;
use quadframe::sim::cable::Cable;
use quadframe::sim::world::{WorldSample, WorldSpec, energy};
use quadframe::sim::{State, VehicleParams};

use super::world::{
    G, L, ML, MQ, Parts, at, cable, crossings, load, rpm_for, vehicle, world_samples,
};

#[test]
fn spinning_pair_with_rotors_off_keeps_energy_momentum_and_its_tension() {
    // No gravity, no thrust, the cable taut and the pair spinning about
    // its centre of mass at 1 rev/s while it drifts and the drone tumbles:
    // energy, momentum and angular momentum hold, T = mu |vL - v|^2 / L.
    let m = MQ + ML;
    let omega = 2.0 * std::f64::consts::PI;
    let relative = Vector3::new(0.0, L * omega, 0.0);
    let drift = Vector3::new(0.3, -0.2, 0.1);
    let mut drone = State {
        position: Vector3::new(-L * ML / m, 0.0, 0.0),
        velocity: drift - relative * (ML / m),
        ..State::at_rest()
    };
    drone.body_rate = Vector3::new(3.0, -2.0, 5.0);
    let mut v = vehicle("d", drone, [0.0; 4], 1e-3, 100);
    v.run.params = VehicleParams {
        gravity: 0.0,
        ..VehicleParams::default()
    };
    let world = Parts {
        vehicles: vec![v],
        loads: vec![load(
            "m",
            ML,
            Vector3::new(L * MQ / m, 0.0, 0.0),
            drift + relative * (MQ / m),
        )],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let mu = MQ * ML / m;
    let tension = mu * relative.norm_squared() / L;
    let (e0, p0, h0) = (
        energy::energy(&world, &out[0]),
        energy::momentum(&world, &out[0]),
        energy::angular_momentum(&world, &out[0]),
    );
    let mut worst = [0.0f64; 4];
    for s in &out {
        assert!(s.cables[0].taut);
        let e = (energy::energy(&world, s) - e0).abs() / e0;
        let p = (energy::momentum(&world, s) - p0).norm() / p0.norm();
        let h = (energy::angular_momentum(&world, s) - h0).norm() / h0.norm();
        let t = (s.cables[0].tension - tension).abs() / tension;
        for (w, x) in worst.iter_mut().zip([e, p, h, t]) {
            *w = w.max(x);
        }
    }
    println!(
        "spinning pair: energy {:e}, momentum {:e}, angular momentum {:e}, tension {:e} (rel); length {:e} m",
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        sim.world_stats().max_length_error
    );
    assert!(worst.iter().all(|&w| w < 1e-10), "{worst:?}");
    assert_eq!(sim.world_stats().events, 0);
}

/// Energy with the constant thrust `F` on the drone: `E - F . x`.
fn energy_with_thrust(world: &WorldSpec, s: &WorldSample, thrust: f64) -> f64 {
    energy::energy(world, s) + thrust * s.vehicles[0].state.position.z
}

#[test]
fn dropped_load_jerks_taut_at_the_closed_form_instant_and_loses_the_formula() {
    // Drone hovering on its own weight, load released at rest 0.3 m beside
    // it: taut at t* = sqrt(2 sqrt(L^2 - d^2) / g), closing at
    // q.(vL - v) = (g t*^2 / 2)(g t*) / L; the jerk takes
    // mu (q.(vL - v))^2 / 2, and momentum is mL g t e3 throughout.
    let d = 0.3;
    let mut drone = vehicle("d", at(Vector3::zeros()), rpm_for(MQ * G), 1e-3, 100);
    drone.run.duration = 1.0;
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load("m", ML, Vector3::new(d, 0.0, 0.0), Vector3::zeros())],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let stats = sim.world_stats();
    let t_star = (2.0 * (L * L - d * d).sqrt() / G).sqrt();
    let closing = (G * t_star * t_star / 2.0) * (G * t_star) / L;
    let mu = MQ * ML / (MQ + ML);
    let formula = 0.5 * mu * closing * closing;
    let instant = stats.first_event.expect("the cable comes taut");
    let e0 = energy_with_thrust(&world, &out[0], MQ * G);
    let (mut de, mut dp) = (0.0f64, 0.0f64);
    for s in &out[1..] {
        let lost = if s.t >= t_star { formula } else { 0.0 };
        assert_eq!(s.cables[0].taut, s.t >= t_star, "t = {}", s.t);
        assert!((s.energy_lost - lost).abs() <= 1e-12 * formula);
        let e = energy_with_thrust(&world, s, MQ * G) + s.energy_lost;
        de = de.max((e - e0).abs() / (ML * G * L));
        let p = energy::momentum(&world, s) - Vector3::new(0.0, 0.0, ML * G * s.t);
        dp = dp.max(p.norm() / (ML * G * s.t));
    }
    println!(
        "jerk: at {instant:.15} s (closed form {t_star:.15}, {:e}); lost {:e} rel; energy {de:e}, momentum {dp:e}",
        instant - t_star,
        (stats.energy_lost - formula) / formula
    );
    assert_eq!((stats.jerks, stats.events, stats.slackenings), (1, 1, 0));
    assert!((instant - t_star).abs() < 1e-12, "{instant} vs {t_star}");
    assert!(((stats.energy_lost - formula) / formula).abs() < 1e-12);
    assert!(dp < 1e-12 && de < 1e-10, "momentum {dp:e}, energy {de:e}");
}

/// A drone held by thrust `(mQ + mL) g` with its load on an elastic cable
/// straight below, stretched `stretch` and at rest; `duration` s at
/// `dt = 1e-4` s, a sample every step.
fn elastic(stiffness: f64, stretch: f64, duration: f64) -> (WorldSpec, Vec<WorldSample>) {
    let mut drone = vehicle(
        "d",
        at(Vector3::zeros()),
        rpm_for((MQ + ML) * G),
        1e-4,
        10_000,
    );
    drone.run.duration = duration;
    let law = Cable::Elastic {
        stiffness,
        damping: 0.0,
    };
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load(
            "m",
            ML,
            Vector3::new(0.0, 0.0, L + stretch),
            Vector3::zeros(),
        )],
        cables: vec![cable(0, 0, L, law)],
    }
    .world();
    let (out, _) = world_samples(&world);
    (world, out)
}

/// The stretch `delta` of each sample and its rate.
fn stretch(out: &[WorldSample]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut t = Vec::new();
    let mut d = Vec::new();
    let mut dd = Vec::new();
    for s in out {
        let r = s.loads[0].position - s.vehicles[0].state.position;
        let w = s.loads[0].velocity - s.vehicles[0].state.velocity;
        t.push(s.t);
        d.push(r.norm() - L);
        dd.push(r.dot(&w) / r.norm());
    }
    (t, d, dd)
}

#[test]
fn elastic_cable_oscillates_axially_at_sqrt_k_over_mu() {
    // Stretched 1.5 times the static mL g / k: it oscillates about the
    // static stretch with amplitude half of it, never slack, at w.
    let k = 20.0;
    let mu = MQ * ML / (MQ + ML);
    let w = (k / mu).sqrt();
    let static_stretch = ML * G / k;
    let (_, out) = elastic(k, 1.5 * static_stretch, 0.5);
    let (t, d, dd) = stretch(&out);
    let about: Vec<f64> = d.iter().map(|x| x - static_stretch).collect();
    let zeros = crossings(&t, &about, &dd);
    let n = zeros.len() - 1;
    let period = 2.0 * (zeros[n] - zeros[0]) / n as f64;
    let exact = 2.0 * std::f64::consts::PI / w;
    println!(
        "elastic: period {period:.12} s, exact {exact:.12} s ({:e} rel)",
        (period - exact) / exact
    );
    assert!(n >= 6);
    assert!(((period - exact) / exact).abs() < 1e-9);
    assert!(
        out.iter()
            .all(|s| s.cables[0].taut && s.cables[0].tension > 0.0)
    );
}

#[test]
fn elastic_cable_goes_first_slack_at_two_pi_over_three_w_and_keeps_its_energy() {
    // c = 0, stretched three times the static stretch: delta = ds (1 + 2
    // cos wt) reaches 0 at wt = 2 pi / 3. Through slack and taut E + k
    // delta^2 / 2 (in `energy::energy`) less the thrust's work holds.
    let k = 20.0;
    let mu = MQ * ML / (MQ + ML);
    let w = (k / mu).sqrt();
    let static_stretch = ML * G / k;
    let (world, out) = elastic(k, 3.0 * static_stretch, 0.5);
    let (t, d, dd) = stretch(&out);
    let first = crossings(&t, &d, &dd)[0];
    let exact = 2.0 * std::f64::consts::PI / (3.0 * w);
    let e0 = energy_with_thrust(&world, &out[0], (MQ + ML) * G);
    let scale = 0.5 * k * (3.0 * static_stretch).powi(2);
    let de = out
        .iter()
        .map(|s| (energy_with_thrust(&world, s, (MQ + ML) * G) - e0).abs() / scale)
        .fold(0.0, f64::max);
    let slack = out.iter().filter(|s| !s.cables[0].taut).count();
    println!(
        "elastic slack: first at {first:.12} s, exact {exact:.12} s ({:e}); energy {de:e} of k delta0^2/2; {slack} slack samples",
        first - exact
    );
    assert!((first - exact).abs() < 1e-10, "{first} vs {exact}");
    assert!(slack > 100, "the cable must spend time slack: {slack}");
    assert!(de < 1e-11, "{de:e}");
}

#[test]
fn whirled_load_goes_slack_where_the_tension_falls_to_zero_at_120_degrees() {
    // Centre of mass held (thrust (mQ + mL) g): r is a pendulum in g' =
    // g (mQ + mL) / mQ with T = mu (v^2 / L + g' cos phi). From the bottom
    // at v0^2 = 3.5 g' L, T = 0 at cos phi = -1/2: the cable goes slack
    // at 120 degrees, the load flies inside it and jerks it taut again;
    // the energy with the jerks' losses holds throughout.
    let m = MQ + ML;
    let g1 = G * m / MQ;
    let vr = Vector3::new((3.5 * g1 * L).sqrt(), 0.0, 0.0);
    let drone = State {
        position: Vector3::new(0.0, 0.0, -L * ML / m),
        velocity: -vr * (ML / m),
        ..State::at_rest()
    };
    let mut v = vehicle("d", drone, rpm_for(m * G), 1e-3, 1000);
    v.run.duration = 1.5;
    let world = Parts {
        vehicles: vec![v],
        loads: vec![load(
            "m",
            ML,
            Vector3::new(0.0, 0.0, L * MQ / m),
            vr * (MQ / m),
        )],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let stats = sim.world_stats();
    let t_slack = stats.first_event.expect("the cable goes slack");
    // cos phi at the event, by the cubic Hermite of r between the samples
    // around it (the motion is C2 there: the tension is zero at the switch).
    let k = out.iter().position(|s| s.t > t_slack).unwrap();
    let rel = |s: &WorldSample| {
        (
            s.loads[0].position - s.vehicles[0].state.position,
            s.loads[0].velocity - s.vehicles[0].state.velocity,
        )
    };
    let ((r0, w0), (r1, w1)) = (rel(&out[k - 1]), rel(&out[k]));
    let h = out[k].t - out[k - 1].t;
    let u = (t_slack - out[k - 1].t) / h;
    let (h00, h10) = (
        2.0 * u * u * u - 3.0 * u * u + 1.0,
        u * u * u - 2.0 * u * u + u,
    );
    let (h01, h11) = (-2.0 * u * u * u + 3.0 * u * u, u * u * u - u * u);
    let r = r0 * h00 + w0 * (h10 * h) + r1 * h01 + w1 * (h11 * h);
    let cos_phi = r.z / r.norm();
    let e0 = energy_with_thrust(&world, &out[0], m * G);
    let de = out
        .iter()
        .map(|s| (energy_with_thrust(&world, s, m * G) + s.energy_lost - e0).abs() / (ML * G * L))
        .fold(0.0, f64::max);
    println!(
        "whirl: slack at {t_slack:.9} s, cos phi {cos_phi:.12} (exact -0.5); {} jerks, {} slackenings, lost {:e} J; energy {de:e}",
        stats.jerks, stats.slackenings, stats.energy_lost
    );
    assert!(!out[k].cables[0].taut && out[k - 1].cables[0].taut);
    assert!((cos_phi + 0.5).abs() < 1e-9, "{cos_phi}");
    assert!(stats.slackenings >= 1 && stats.jerks >= 1, "{stats:?}");
    assert!(de < 1e-9, "{de:e}");
}

#[test]
fn load_dropped_between_two_drones_jerks_both_cables_taut_in_one_joint_impulse() {
    // Drones hovering on their own weight at x = -+0.3 m, the load released
    // at rest midway between them: both cables come taut together at depth
    // 0.4 m, t* = sqrt(0.8 / g), each closing at b = (0.4 / 0.5) g t*. The
    // impulses solve A P = b with A = [[a, c], [c, a]], a = 1/mL + 1/mQ,
    // c = (q1.q2)/mL, q1.q2 = 0.28: P = b / (a + c) each, energy lost
    // P b (two halves), momentum conserved (mL g t e3 throughout). Two
    // one-cable jerks in turn would leave the first cable closing again.
    let depth: f64 = 0.4;
    let mut vehicles = Vec::new();
    for (name, x) in [("a", -0.3), ("b", 0.3)] {
        let mut v = vehicle(
            name,
            at(Vector3::new(x, 0.0, 0.0)),
            rpm_for(MQ * G),
            1e-3,
            100,
        );
        v.run.duration = 0.5;
        vehicles.push(v);
    }
    let world = Parts {
        vehicles,
        loads: vec![load("m", ML, Vector3::zeros(), Vector3::zeros())],
        cables: vec![
            cable(0, 0, L, Cable::Inextensible),
            cable(1, 0, L, Cable::Inextensible),
        ],
    }
    .world();
    let (out, sim) = world_samples(&world);
    let stats = sim.world_stats();
    let t_star = (2.0 * depth / G).sqrt();
    let b = depth / L * G * t_star;
    let (a, c) = (1.0 / ML + 1.0 / MQ, 0.28 / ML);
    let formula = b / (a + c) * b;
    let mut dp = 0.0f64;
    for s in &out[1..] {
        let p = energy::momentum(&world, s) - Vector3::new(0.0, 0.0, ML * G * s.t);
        dp = dp.max(p.norm() / (ML * G * s.t));
        assert_eq!(
            s.cables.iter().all(|c| c.taut),
            s.t >= t_star,
            "t = {}",
            s.t
        );
    }
    let instant = stats.first_event.unwrap();
    println!(
        "joint jerk: at {instant:.15} s ({:e}); lost {:e} rel; momentum {dp:e}; {stats:?}",
        instant - t_star,
        (stats.energy_lost - formula) / formula
    );
    assert_eq!((stats.events, stats.jerks, stats.slackenings), (1, 2, 0));
    assert!((instant - t_star).abs() < 1e-12);
    assert!(((stats.energy_lost - formula) / formula).abs() < 1e-12);
    assert!(dp < 1e-12, "{dp:e}");
}

#[test]
fn rotors_cut_inside_a_step_drop_the_rig_from_that_instant() {
    // Hover with the load hanging, every rotor cut at t = 10.5 ms, halfway
    // through a 1 ms step: both bodies fall freely from that instant,
    // z = g (t - ts)^2 / 2 (RK4 is exact on it). A rig that held the
    // hover wrench to the step's end would be 5e-6 m off.
    use quadframe::sim::RotorCommand;
    use quadframe::sim::rotors::SchedulePoint;
    let ts = 0.0105;
    let mut drone = vehicle("d", at(Vector3::zeros()), [0.0; 4], 1e-3, 100);
    drone.run.duration = 0.1;
    drone.run.rotors = RotorCommand::Schedule(vec![
        SchedulePoint {
            t: 0.0,
            rpm: rpm_for((MQ + ML) * G),
        },
        SchedulePoint {
            t: ts,
            rpm: [0.0; 4],
        },
    ]);
    let world = Parts {
        vehicles: vec![drone],
        loads: vec![load("m", ML, Vector3::new(0.0, 0.0, L), Vector3::zeros())],
        cables: vec![cable(0, 0, L, Cable::Inextensible)],
    }
    .world();
    let (out, _) = world_samples(&world);
    let mut worst = 0.0f64;
    for s in &out {
        let fall = if s.t > ts {
            0.5 * G * (s.t - ts).powi(2)
        } else {
            0.0
        };
        worst = worst.max((s.vehicles[0].state.position.z - fall).abs());
        worst = worst.max((s.loads[0].position.z - L - fall).abs());
    }
    println!("rotors cut mid-step: worst {worst:e} m");
    assert!(worst < 1e-13, "{worst:e}");
}
