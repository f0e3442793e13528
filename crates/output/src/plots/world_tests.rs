//! Tests of the world figures, from hand-made samples (exact values) and
//! worlds built from the built-in scenarios.

use nalgebra::Vector3;

use super::*;
use crate::scenario::Scenario;
use crate::sim::world::{CableSample, CableSpec, LoadSample, LoadSpec, Vehicle};
use crate::sim::{Sample, Simulation};

/// The figures of `series`, titled `… — title_suffix`, up to `t_end`.
fn figures_of(
    series: WorldSeries,
    title_suffix: &str,
    t_end: f64,
    dropped: &mut Vec<crate::plots::Dropped>,
) -> Vec<crate::plots::draw::Figure> {
    let mut figures = crate::plots::Figures::new(title_suffix, &[], t_end, dropped);
    series.figures(&mut figures);
    figures.made
}

fn built_in(name: &str) -> WorldSpec {
    Scenario::built_in(name).unwrap().unwrap().world
}

/// Two copies of the built-in `name`'s vehicle, the second 1 m east; one
/// load 0.5 m below the first on a cable of `law`.
fn slung(name: &str, law: Cable) -> WorldSpec {
    let mut world = built_in(name);
    let mut second = Vehicle::new("second", &world.run(0));
    second.initial.position.y += 1.0;
    world.vehicles.push(second);
    world.loads.push(LoadSpec {
        name: "crate".to_string(),
        mass: 0.01,
        radius: 0.02,
        position: world.vehicles[0].initial.position + Vector3::new(0.0, 0.0, 0.5),
        velocity: Vector3::zeros(),
    });
    world.cables.push(CableSpec {
        name: "lift".to_string(),
        vehicle: 0,
        load: 0,
        length: 0.5,
        law,
    });
    world
}

const ELASTIC: Cable = Cable::Elastic {
    stiffness: 40.0,
    damping: 0.0,
};

#[test]
fn the_swing_angle_is_the_angle_from_e3_in_every_quadrant() {
    let deg = |r: Vector3<f64>| swing_angle(&r).to_degrees();
    assert_eq!(deg(Vector3::new(0.0, 0.0, 0.5)), 0.0);
    assert_eq!(deg(Vector3::new(0.0, -0.3, 0.0)), 90.0);
    assert_eq!(deg(Vector3::new(0.0, 0.0, -2.0)), 180.0);
    let phi = 10f64.to_radians();
    let r = Vector3::new(phi.sin() * 0.6, -phi.sin() * 0.8, phi.cos()) * 0.5;
    assert!((swing_angle(&r) - phi).abs() < 1e-15, "{}", swing_angle(&r));
    // Accurate far below where acos(q . e3) loses everything.
    let tiny = swing_angle(&Vector3::new(1e-9, 0.0, 1.0));
    assert!((tiny - 1e-9).abs() < 1e-24, "{tiny}");
}

#[test]
fn energy_is_conserved_only_with_every_rotor_off_and_no_damping_and_momentum_also_without_gravity()
{
    assert_eq!(WorldSetup::of(&built_in("hover")), None);
    let check = |world: &WorldSpec, energy, momentum| {
        let setup = WorldSetup::of(world).unwrap();
        assert_eq!((setup.energy, setup.momentum), (energy, momentum));
        assert_eq!(
            setup.skipped().iter().any(|s| s.starts_with("world-drift")),
            !energy && !momentum
        );
    };
    check(&slung("hover", Cable::Inextensible), false, false);
    check(&slung("spin", Cable::Inextensible), true, true);
    check(&slung("tumble", ELASTIC), true, false);
    let damped = Cable::Elastic {
        stiffness: 40.0,
        damping: 0.1,
    };
    check(&slung("spin", damped), false, true);
    check(&slung("tumble", damped), false, false);
    let why = WorldSetup::of(&slung("tumble", damped)).unwrap().skipped();
    assert!(
        why[0].contains("an elastic cable is damped and gravity acts"),
        "{why:?}"
    );
    let why = WorldSetup::of(&slung("hover", damped)).unwrap().skipped();
    assert!(
        why[0].contains("a rotor turns or a controller flies"),
        "{why:?}"
    );
    let mut open = slung("spin", Cable::Inextensible);
    open.cables.clear();
    open.loads.clear();
    check(&open, true, true);
    assert_eq!(
        WorldSetup::of(&open).unwrap().skipped(),
        ["tension, swing: not drawn, the world has no cables"]
    );
}

/// The sample at `t` of `world` (from `slung("spin", ..)`): the drones at
/// rest where they start, spinning, the load swung `phi(t)` about the
/// first along north, the cable taut where `taut(t)` with tension `2 t`.
fn swinging(world: &WorldSpec, k: u64, phi: f64, taut: bool) -> WorldSample {
    let vehicles: Vec<Sample> = (0..world.vehicles.len())
        .map(|i| Simulation::new(&world.run(i)).next().unwrap().unwrap())
        .collect();
    let t = k as f64 / 60.0;
    let top = vehicles[0].state.position;
    WorldSample {
        index: k,
        t,
        vehicles,
        loads: vec![LoadSample {
            position: top + Vector3::new(phi.sin(), 0.0, phi.cos()) * 0.5,
            velocity: Vector3::zeros(),
        }],
        cables: vec![CableSample {
            tension: 2.0 * t,
            taut,
        }],
        energy_lost: 0.0,
    }
}

#[test]
fn tension_swing_and_slack_spans_are_the_samples_and_a_jerk_is_counted() {
    let world = slung("spin", Cable::Inextensible);
    let setup = WorldSetup::of(&world).unwrap();
    let mut series = WorldSeries::new(setup, 6, 60);
    let phis: [f64; 6] = [0.0, 5.0, 10.0, 20.0, 30.0, 45.0];
    let taut = [true, false, false, true, true, false];
    for (k, (&phi, taut)) in phis.iter().zip(taut).enumerate() {
        series.push(&swinging(&world, k as u64, phi.to_radians(), taut));
    }
    assert_eq!(series.jerks, 1);
    assert_eq!(series.first_jerk, Some(3.0 / 60.0));
    assert_eq!(series.slack[0].samples, 3);
    let (label, tension) = series.tension[0].clone().finish();
    assert_eq!(label, "T lift");
    let expected: Vec<(f64, f64)> = (0..6)
        .map(|k| (k as f64 / 60.0, 2.0 * k as f64 / 60.0))
        .collect();
    assert_eq!(tension, expected);
    let (_, swing) = series.swing[0].clone().finish();
    for ((_, got), want) in swing.iter().zip(phis) {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    // The drones do not move and the load is at rest: the world's
    // momentum holds exactly; its energy too (the load's height changes
    // but gravity is off).
    for s in series.drift_energy.iter().chain(&series.drift_momentum) {
        let (label, points) = s.clone().finish();
        assert!(points.iter().all(|&(_, d)| d == 0.0), "{label}: {points:?}");
    }
    let dir = tempfile::tempdir().unwrap();
    let mut dropped = Vec::new();
    let figures = figures_of(series, "spin (rkmk4)", 5.0 / 60.0, &mut dropped);
    let stems: Vec<&str> = figures.iter().map(|f| f.stem.as_str()).collect();
    assert_eq!(stems, WORLD_FIGURES);
    let tension = &figures[0];
    assert_eq!(
        tension.panels[0].spans.len(),
        2,
        "{:?}",
        tension.panels[0].spans
    );
    // Gravity is off: no weight line.
    assert!(tension.panels[0].guides.is_empty());
    let jerk = figures[2]
        .notes
        .iter()
        .find(|n| n.starts_with("E counts back"));
    assert!(
        jerk.unwrap()
            .contains("(1 seen between samples, the first by t = 0.0500 s)")
    );
    assert_eq!(figures[2].panels.len(), 2);
    for mut f in figures {
        f.add_automatic_notes();
        f.write(dir.path(), "320x240".parse().unwrap()).unwrap();
    }
    assert!(dropped.is_empty());
    for stem in WORLD_FIGURES {
        for ext in ["png", "svg"] {
            assert!(
                dir.path().join(format!("{stem}.{ext}")).is_file(),
                "{stem}.{ext}"
            );
        }
    }
}

#[test]
fn a_drift_is_relative_to_the_sum_of_the_magnitudes_of_its_terms() {
    // Gravity on, rotors off, undamped elastic cable: energy only.
    let world = slung("tumble", ELASTIC);
    let setup = WorldSetup::of(&world).unwrap();
    let mut series = WorldSeries::new(setup, 2, 60);
    let first = swinging(&world, 0, 0.0, true);
    let mut second = first.clone();
    second.t = 1.0 / 60.0;
    second.index = 1;
    // The load 1 mm lower, at rest: the energy falls by mL g 1e-3 J.
    second.loads[0].position.z += 1e-3;
    series.push(&first);
    series.push(&second);
    let (mq, ml, g) = (world.vehicles[0].params.mass, 0.01, world.gravity);
    let mut sum = 0.0;
    for (v, s) in world.vehicles.iter().zip(&first.vehicles) {
        let model = Model::new(v.params);
        sum += 0.5 * mq * s.state.velocity.norm_squared()
            + model.rotational_energy(&s.state)
            + (mq * g * s.state.position.z).abs();
    }
    sum += (ml * g * first.loads[0].position.z).abs();
    // The cable, 0.5 m at t = 0, is stretched 1 mm after: k d^2/2 more.
    let change = -ml * g * 1e-3 + 0.5 * 40.0 * 1e-6;
    let (_, points) = series.drift_energy[0].clone().finish();
    assert_eq!(points[0].1, 0.0);
    let want = change.abs() / sum;
    assert!(
        (points[1].1 - want).abs() < 1e-9 * want,
        "{} vs {want}",
        points[1].1
    );
    assert!(series.drift_momentum.is_empty());
    let drifts = series.drifts();
    assert_eq!(drifts.len(), 1);
    assert_eq!(drifts[0].quantity, "energy |E − E₀| / ΣE₀");
    assert_eq!(drifts[0].largest, points[1].1);
    let figures = figures_of(series, "tumble", 1.0 / 60.0, &mut Vec::new());
    let weight = &figures[0].panels[0].guides;
    assert_eq!(weight.len(), 1);
    assert_eq!(weight[0].value, ml * g);
    assert_eq!(figures[2].panels.len(), 1);
}

/// Feeds a world's steps to its figures, as the pipeline does, and keeps
/// the largest step tension of each cable on its own.
struct Feed<'a> {
    series: &'a mut WorldSeries,
    largest: Vec<f64>,
}

impl crate::sim::world::StepWatch for Feed<'_> {
    fn vehicle_step(&mut self, _: &crate::sim::StepSample) {}

    fn cable_step(&mut self, step: &CableStep) {
        self.largest[step.cable] = self.largest[step.cable].max(step.tension);
        self.series.push_cable_step(step);
    }
}

#[test]
fn slung_jerks_tension_peak_between_two_samples_is_in_the_tension_figure() {
    // The jerk lasts less than a sample interval (1/60 s); the figure
    // takes every step of the rig (1500 Hz), so its peak is the steps'.
    let mut world = built_in("slung-jerk");
    world.timing.duration = 1.0;
    let (n, fps) = (world.sample_count(), world.timing.fps);
    let mut series = WorldSeries::new(WorldSetup::of(&world).unwrap(), n, fps);
    let mut feed_largest = vec![0.0];
    let mut sample_largest: f64 = 0.0;
    let mut simulation = crate::sim::WorldSimulation::new(&world);
    loop {
        let mut feed = Feed {
            series: &mut series,
            largest: feed_largest,
        };
        let next = simulation.next_watched(&mut feed);
        feed_largest = feed.largest;
        let Some(sample) = next else { break };
        let sample = sample.unwrap();
        sample_largest = sample_largest.max(sample.cables[0].tension);
        series.push(&sample);
    }
    let step_largest = feed_largest[0].max(sample_largest);
    let (_, points) = series.tension.swap_remove(0).finish();
    let figure_largest = points.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!(
        (figure_largest - step_largest).abs() <= 1e-9 * step_largest,
        "figure {figure_largest} N, steps {step_largest} N"
    );
    // The peak falls between two samples: the samples alone miss it.
    assert!(
        step_largest > sample_largest,
        "steps {step_largest} N, samples {sample_largest} N"
    );
    // The same world sampled at every step of its grid: its largest
    // tension agrees (a sample's tension is under the command in force
    // from it, a step's under the one before: 0.03 % apart here).
    let mut every_step = world.clone();
    every_step.timing.fps = 1500;
    let fine = crate::sim::WorldSimulation::new(&every_step);
    assert_eq!(fine.step_size(), simulation.step_size());
    let fine_largest = fine
        .map(|s| s.unwrap().cables[0].tension)
        .fold(0.0, f64::max);
    assert!(
        (fine_largest - step_largest).abs() <= 1e-3 * fine_largest,
        "every step sampled {fine_largest} N, steps {step_largest} N"
    );
}

/// Counts what a world tells of its steps, and keeps the times in order.
#[derive(Default)]
struct Count {
    vehicle: Vec<f64>,
    cables: usize,
}

impl crate::sim::world::StepWatch for Count {
    fn vehicle_step(&mut self, step: &crate::sim::StepSample) {
        self.vehicle.push(step.t);
    }

    fn cable_step(&mut self, _: &CableStep) {
        self.cables += 1;
    }
}

#[test]
fn a_world_told_every_step_yields_the_same_samples_bit_for_bit() {
    // A lone drone open loop and closed loop, drones side by side, and
    // rigs: sampled controllers, and one made continuous (the law
    // evaluated at every stage, and shown on a copy at every step).
    let mut worlds = Vec::new();
    for name in [
        "land",
        "gust",
        "formation",
        "pair",
        "slung-jerk",
        "slung-elastic",
    ] {
        let mut world = Scenario::built_in(name).unwrap().unwrap().world;
        world.timing.duration = 0.5;
        worlds.push((name, world));
    }
    let mut continuous = worlds[4].1.clone();
    if let Some(c) = continuous.vehicles[0].controller.as_mut() {
        c.rate = crate::sim::control::ControlRate::Continuous;
    }
    worlds.push(("slung-jerk continuous", continuous));
    for (name, world) in worlds {
        let mut alone = crate::sim::WorldSimulation::new(&world);
        let plain: Vec<_> = alone.by_ref().map(Result::unwrap).collect();
        let mut watched = crate::sim::WorldSimulation::new(&world);
        let mut count = Count::default();
        let mut samples = Vec::new();
        while let Some(sample) = watched.next_watched(&mut count) {
            samples.push(sample.unwrap());
        }
        assert_eq!(samples, plain, "{name}: the same samples");
        assert_eq!(watched.stats(), alone.stats(), "{name}");
        assert_eq!(watched.world_stats(), alone.world_stats(), "{name}");
        // Every step between two samples, in order, none at a sample.
        assert!(count.vehicle.windows(2).all(|w| w[0] < w[1]), "{name}");
        assert!(
            count
                .vehicle
                .iter()
                .all(|t| plain.iter().all(|s| s.t != *t)),
            "{name}"
        );
        let between = (plain.len() - 1) as f64;
        let per = count.vehicle.len() as f64 / between + 1.0;
        assert!(
            per >= 2.0 && per.fract() == 0.0,
            "{name}: {per} steps a sample"
        );
        assert_eq!(
            count.cables as f64,
            world.cables.len() as f64 * (per - 1.0) * between,
            "{name}"
        );
    }
}
