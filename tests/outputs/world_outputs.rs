//! The files of a world of several bodies, made through the run
//! a user's command takes (`pipeline::run`): the CSV's long form, one row
//! per body per sample, each drone's rows bit for bit those of the drone
//! run alone; the world's figures and why one is left out; the manifest's
//! bodies and cables, and a single drone's files as they were. (A little
//! over 400 lines: every output shares these worlds and helpers.)

use crate::common;

use std::path::Path;

use nalgebra::Vector3;
use quadframe::output::csv::{COLUMNS, KIND_VEHICLE, WORLD_COLUMNS, world_column};
use quadframe::output::plots::{TIME_SERIES_FIGURES, WORLD_FIGURES};
use quadframe::pipeline::{FrameSelection, Outputs, RunOptions, run};
use quadframe::render::RenderOptions;
use quadframe::scenario::Scenario;
use quadframe::sim::Simulation;
use quadframe::sim::world::WorldSpec;

/// A world of the built-in `name`'s vehicle and a copy named `wing`, 1 m
/// east, its rotors `scale` times as fast (so the two differ), for
/// `duration` s.
fn pair(name: &str, scale: f64, duration: f64) -> Scenario {
    let mut scenario = Scenario::built_in(name).unwrap().unwrap();
    scenario.name = format!("{name}-pair");
    scenario.world.timing.duration = duration;
    let mut run = scenario.spec();
    run.initial.position += Vector3::new(0.0, 1.0, 0.0);
    if let quadframe::sim::RotorCommand::Constant(rpm) = &mut run.rotors {
        rpm.iter_mut().for_each(|w| *w *= scale);
    }
    let runs = [("lead", scenario.spec()), ("wing", run)];
    scenario.world = WorldSpec::of_runs(&runs, Vec::new(), Vec::new());
    scenario
}

fn options(dir: &Path) -> RunOptions {
    RunOptions {
        outputs: Outputs {
            csv: Some(dir.join("run.csv")),
            plots: Some((dir.join("figs"), "480x320".parse().unwrap())),
            ..Outputs::default()
        },
        selection: FrameSelection::default(),
        render: RenderOptions::default(),
        workers: 1,
        verbose: false,
    }
}

fn records(path: &Path) -> Vec<csv::StringRecord> {
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap()
        .records()
        .map(Result::unwrap)
        .collect()
}

#[test]
fn several_drones_write_a_row_each_per_sample_bit_for_bit_the_drone_run_alone() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = pair("ascend", 1.01, 0.5);
    let report = run(&scenario, &options(dir.path())).unwrap();
    assert!(report.failure.is_none(), "{:?}", report.failure);
    let records = records(&dir.path().join("run.csv"));
    assert_eq!(records[0].iter().collect::<Vec<_>>(), WORLD_COLUMNS);
    let alone: Vec<Vec<_>> = (0..scenario.world.vehicles.len())
        .map(|i| {
            Simulation::new(&scenario.world.run(i))
                .map(Result::unwrap)
                .collect()
        })
        .collect();
    let n = alone[0].len();
    assert_eq!(n, 31);
    assert_eq!(records.len(), 1 + 2 * n);
    for (k, pair) in records[1..].chunks(2).enumerate() {
        for (row, (vehicle, samples)) in pair.iter().zip(scenario.world.vehicles.iter().zip(&alone))
        {
            let s = &samples[k];
            assert_eq!((&row[1], &row[2]), (vehicle.name.as_str(), KIND_VEHICLE));
            assert_eq!(row[0].parse::<f64>().unwrap(), s.t);
            let got: Vec<f64> = (1..COLUMNS.len())
                .map(|c| row[world_column(c)].parse().unwrap())
                .collect();
            let r = &s.state.rotation;
            let mut want: Vec<f64> = s.state.position.iter().copied().collect();
            want.extend(s.state.velocity.iter());
            want.extend(s.state.body_rate.iter());
            want.extend((0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])));
            want.extend([0.0; 3]);
            want.extend(s.rotor_rpm);
            want.push(s.command.thrust_total);
            want.extend(s.command.torque.iter());
            // Bit-exact: the same f64, as the drone alone.
            assert_eq!(got, want, "sample {k} of {}", vehicle.name);
            assert_eq!((&row[32], &row[33]), ("", ""));
        }
    }
    // The two drones differ: the wing climbs faster.
    assert_ne!(
        alone[0][n - 1].state.position.z - alone[1][n - 1].state.position.z,
        0.0
    );
}

#[test]
fn several_free_drones_plot_the_worlds_drift_and_say_there_are_no_cables() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = pair("spin", 1.0, 0.5);
    let report = run(&scenario, &options(dir.path())).unwrap();
    let plots = report.plots.expect("figures were asked for");
    let figs = dir.path().join("figs");
    // spin is torque-free and spinning: its own drift, and the world's.
    let expected = TIME_SERIES_FIGURES.len() + 1;
    assert_eq!(plots.files.len(), 2 * expected, "{:?}", plots.files);
    for ext in ["png", "svg"] {
        assert!(
            plots
                .files
                .contains(&figs.join(format!("world-drift.{ext}")))
        );
        assert!(!figs.join(format!("tension.{ext}")).exists());
    }
    assert!(
        plots
            .skipped
            .iter()
            .any(|s| s == "tension, swing: not drawn, the world has no cables"),
        "{:?}",
        plots.skipped
    );
    // Two torque-free drones at rest, spinning: E, p and L hold to
    // roundoff and rkmk4's error (2e-13 for L over 0.5 s).
    let labels: Vec<&str> = plots.drifts.iter().map(|d| d.quantity.as_str()).collect();
    assert_eq!(
        labels,
        [
            "energy |E − E₀| / ΣE₀",
            "momentum |p − p₀| / Σp₀",
            "angular momentum |L − L₀| / ΣL₀"
        ]
    );
    assert!(
        plots.drifts.iter().all(|d| d.largest < 1e-11),
        "{:?}",
        plots.drifts
    );
    let svg = std::fs::read_to_string(figs.join("world-drift.svg")).unwrap();
    assert!(svg.contains("angular momentum |L − L₀| / ΣL₀"));
    // The first vehicle's figures say which vehicle they show.
    let position = std::fs::read_to_string(figs.join("position.svg")).unwrap();
    assert!(position.contains("spin-pair, vehicle lead (rkmk4"), "title");
}

#[test]
fn several_powered_drones_leave_the_world_drift_out_and_say_why() {
    let dir = tempfile::tempdir().unwrap();
    let report = run(&pair("hover", 1.0, 0.25), &options(dir.path())).unwrap();
    let plots = report.plots.unwrap();
    let stems: Vec<String> = plots
        .files
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for stem in WORLD_FIGURES {
        assert!(!stems.iter().any(|s| s == stem), "{stem} drawn: {stems:?}");
    }
    assert!(
        plots
            .skipped
            .iter()
            .any(|s| s.starts_with("world-drift: not drawn, a rotor turns")),
        "{:?}",
        plots.skipped
    );
}

#[test]
fn a_single_drone_keeps_its_csv_figures_and_report_as_before() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = Scenario::built_in("spin").unwrap().unwrap();
    let report = run(&scenario, &options(dir.path())).unwrap();
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap(), COLUMNS.join(","));
    assert_eq!(
        text.lines().count(),
        1 + scenario.world.sample_count() as usize
    );
    let plots = report.plots.unwrap();
    assert_eq!(plots.files.len(), 2 * TIME_SERIES_FIGURES.len());
    // Only the closed loop's line: nothing about worlds or cables.
    assert_eq!(plots.skipped.len(), 1, "{:?}", plots.skipped);
    let position = std::fs::read_to_string(dir.path().join("figs/position.svg")).unwrap();
    assert!(
        !position.contains("vehicle"),
        "a single drone's title names no vehicle"
    );
}

#[test]
fn the_manifest_lists_a_worlds_bodies_and_a_single_drones_has_none() {
    common::require_adapter();
    let manifest = |scenario: &Scenario| -> serde_json::Value {
        let dir = tempfile::tempdir().unwrap();
        let options = RunOptions {
            outputs: Outputs {
                frames: Some(dir.path().join("frames")),
                ..Outputs::default()
            },
            selection: FrameSelection {
                every: 10,
                ..FrameSelection::default()
            },
            render: common::small(),
            workers: 1,
            verbose: false,
        };
        run(scenario, &options).unwrap();
        let text = std::fs::read_to_string(dir.path().join("frames/manifest.json")).unwrap();
        serde_json::from_str(&text).unwrap()
    };
    let world = manifest(&pair("hover", 1.0, 0.2));
    assert_eq!(world["state"], "finished");
    let bodies: Vec<(&str, &str)> = world["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| (b["name"].as_str().unwrap(), b["kind"].as_str().unwrap()))
        .collect();
    assert_eq!(bodies, [("lead", "vehicle"), ("wing", "vehicle")]);
    assert_eq!(world["bodies"][0]["mass_kg"], 0.027);
    assert_eq!(world["cables"], serde_json::json!([]));
    let mut single = Scenario::built_in("hover").unwrap().unwrap();
    single.world.timing.duration = 0.2;
    let single = manifest(&single);
    assert_eq!(single["state"], "finished");
    assert!(single.get("bodies").is_none() && single.get("cables").is_none());
}

/// A world read from scenario text, as a file would be.
fn parse(text: &str) -> Scenario {
    Scenario::parse("world.toml", text, "world").unwrap_or_else(|e| panic!("{e}"))
}

/// A Crazyflie and a 10 g load on a taut 0.5 m cable, gravity and rotors
/// off, the pair spinning at 2 rad/s about its centre of mass (the load
/// 0.5 m north, each body moving east or west at `w r`).
const SPINNING_PAIR: &str = r#"
name = "spinning-pair"
duration = 1.0
[[vehicle]]
name = "drone"
gravity = 0.0
[vehicle.initial]
velocity = [0.0, -0.2702702702702703, 0.0]
[[load]]
name = "load"
mass = 0.01
position = [0.5, 0.0, 0.0]
velocity = [0.0, 0.7297297297297297, 0.0]
[[cable]]
name = "line"
vehicle = "drone"
load = "load"
length = 0.5
"#;

#[test]
fn a_slung_load_writes_its_drone_load_and_cable_rows_bit_for_bit_the_worlds_samples() {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::load("slung-jerk").unwrap();
    scenario.world.timing.duration = 0.5;
    let report = run(&scenario, &options(dir.path())).unwrap();
    assert!(report.failure.is_none(), "{:?}", report.failure);
    let samples: Vec<_> = quadframe::sim::WorldSimulation::new(&scenario.world)
        .map(Result::unwrap)
        .collect();
    let records = records(&dir.path().join("run.csv"));
    assert_eq!(records.len(), 1 + 3 * samples.len());
    let num = |f: &str| -> f64 { f.parse().unwrap() };
    for (rows, s) in records[1..].chunks(3).zip(&samples) {
        let kinds: Vec<(&str, &str)> = rows.iter().map(|r| (&r[1], &r[2])).collect();
        assert_eq!(
            kinds,
            [
                ("drone", "vehicle"),
                ("load", "load"),
                ("drone-load", "cable")
            ]
        );
        assert!(rows.iter().all(|r| num(&r[0]) == s.t));
        let drone = &s.vehicles[0].state;
        let x: Vec<f64> = (3..9).map(|c| num(&rows[0][c])).collect();
        let want: Vec<f64> = drone
            .position
            .iter()
            .chain(drone.velocity.iter())
            .copied()
            .collect();
        assert_eq!(x, want);
        let load: Vec<f64> = (3..9).map(|c| num(&rows[1][c])).collect();
        let l = &s.loads[0];
        let want: Vec<f64> = l
            .position
            .iter()
            .chain(l.velocity.iter())
            .copied()
            .collect();
        assert_eq!(load, want);
        assert_eq!(num(&rows[2][32]), s.cables[0].tension);
        assert_eq!(&rows[2][33], if s.cables[0].taut { "1" } else { "0" });
    }
    // The load falls slack, then the cable comes taut (about 0.29 s).
    let taut: Vec<&str> = records[1..].chunks(3).map(|r| &r[2][33]).collect();
    assert_eq!(taut[0], "0");
    assert_eq!(taut.last().copied(), Some("1"));
    // A controller flies the drone: no drift figure, the tension and swing.
    let plots = report.plots.unwrap();
    assert!(plots.drifts.is_empty());
    for stem in ["tension", "swing"] {
        assert!(
            dir.path().join(format!("figs/{stem}.svg")).is_file(),
            "{stem}"
        );
    }
}

#[test]
fn a_spinning_pair_with_its_rotors_off_keeps_energy_and_momentum_to_1e_10() {
    let dir = tempfile::tempdir().unwrap();
    let report = run(&parse(SPINNING_PAIR), &options(dir.path())).unwrap();
    assert!(report.failure.is_none(), "{:?}", report.failure);
    let plots = report.plots.unwrap();
    assert_eq!(plots.drifts.len(), 3, "{:?}", plots.skipped);
    assert!(
        plots.drifts.iter().all(|d| d.largest < 1e-10),
        "{:?}",
        plots.drifts
    );
    for stem in WORLD_FIGURES {
        assert!(
            dir.path().join(format!("figs/{stem}.png")).is_file(),
            "{stem}"
        );
    }
    // The tension is mu |vL - v|^2 / L at every sample: mu (w L)^2 / L.
    let (mq, ml, w, l) = (0.027, 0.01, 2.0, 0.5);
    let expected = mq * ml / (mq + ml) * w * w * l;
    let records = records(&dir.path().join("run.csv"));
    for row in records[1..].iter().filter(|r| &r[2] == "cable") {
        let t: f64 = row[32].parse().unwrap();
        assert!((t / expected - 1.0).abs() < 1e-9, "{t} vs {expected}");
        assert_eq!(&row[33], "1");
    }
}

#[test]
fn a_jerk_is_counted_back_into_the_energy_so_the_drift_stays_at_roundoff() {
    // Gravity and rotors off: the load, 0.3 m north of the drone at rest,
    // moves north at 1 m/s on a slack 0.5 m cable, which comes taut at
    // t = 0.2 s with a jerk that takes mu (1 m/s)^2 / 2.
    let text = r#"
name = "jerk"
duration = 0.5
[[vehicle]]
name = "drone"
gravity = 0.0
[[load]]
name = "load"
mass = 0.01
position = [0.3, 0.0, 0.0]
velocity = [1.0, 0.0, 0.0]
[[cable]]
vehicle = "drone"
load = "load"
length = 0.5
"#;
    let dir = tempfile::tempdir().unwrap();
    let report = run(&parse(text), &options(dir.path())).unwrap();
    let plots = report.plots.unwrap();
    assert_eq!(plots.drifts.len(), 3, "{:?}", plots.skipped);
    assert!(
        plots.drifts.iter().all(|d| d.largest < 1e-10),
        "{:?}",
        plots.drifts
    );
    let svg = std::fs::read_to_string(dir.path().join("figs/world-drift.svg")).unwrap();
    let lost = 0.027 * 0.01 / 0.037 / 2.0;
    let note = format!("{lost:.6e} J in all (1 seen between samples");
    assert!(svg.contains(&note), "no `{note}` in the figure");
}

#[test]
fn the_binary_writes_a_worlds_long_csv_and_its_figures() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pair.toml"), SPINNING_PAIR).unwrap();
    let out = common::run_in(
        dir.path(),
        &[
            "--scenario",
            "pair.toml",
            "--csv",
            "run.csv",
            "--plots",
            "figs",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", common::stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(WORLD_COLUMNS.join(",").as_str()));
    // 61 samples of a drone, a load and a cable.
    assert_eq!(lines.count(), 3 * 61);
    for stem in WORLD_FIGURES {
        assert!(
            dir.path().join(format!("figs/{stem}.svg")).is_file(),
            "{stem}"
        );
    }
}
