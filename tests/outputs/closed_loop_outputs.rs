//! The outputs of a closed-loop run, made through the run a user's command
//! takes (`pipeline::run`, with a scenario whose `RunSpec` has a
//! controller): the CSV's reference, rotor-speed and command columns, and
//! the closed-loop figures listed among the files written.

use std::path::Path;

use crate::common::attribute;

use nalgebra::Vector3;
use quadframe::output::csv::{COLUMNS, STATE_COLUMNS};
use quadframe::output::plots::{CONTROL_FIGURES, TIME_SERIES_FIGURES};
use quadframe::pipeline::{FrameSelection, Outputs, RunOptions, run};
use quadframe::render::RenderOptions;
use quadframe::scenario::Scenario;
use quadframe::sim::Simulation;
use quadframe::sim::control::{ClosedLoop, Reference};

/// `hover`, flown by the geometric controller to a setpoint 0.2 m north
/// and 0.3 m up of its start, for 1.5 s.
fn controlled_step() -> Scenario {
    let mut scenario = Scenario::built_in("hover").unwrap().unwrap();
    scenario.name = "step".to_string();
    scenario.world.timing.duration = 1.5;
    let drone = &mut scenario.world.vehicles[0];
    let setpoint = Reference::Setpoint {
        position: drone.initial.position + Vector3::new(0.2, 0.0, -0.3),
        yaw: 0.0,
    };
    drone.controller = Some(ClosedLoop::with_defaults(&drone.params, setpoint));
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

#[test]
fn a_controlled_run_writes_its_reference_rotor_speeds_and_command_to_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = controlled_step();
    let report = run(&scenario, &options(dir.path())).unwrap();
    assert!(report.failure.is_none(), "{:?}", report.failure);

    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), COLUMNS.join(","));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let samples: Vec<_> = Simulation::new(&scenario.spec())
        .map(Result::unwrap)
        .collect();
    assert_eq!(rows.len(), samples.len());
    let Some(Reference::Setpoint { position: xd, .. }) = scenario.world.vehicles[0]
        .controller
        .as_ref()
        .map(|c| &c.reference)
    else {
        unreachable!()
    };
    for (row, s) in rows.iter().zip(&samples) {
        assert_eq!(row.len(), 30);
        let control = s.control.expect("a controlled run records its controller");
        // Bit-exact: every number reads back to the same f64.
        assert_eq!(&row[1..4], s.state.position.as_slice());
        assert_eq!(
            &row[STATE_COLUMNS..STATE_COLUMNS + 3],
            control.reference.as_slice()
        );
        assert_eq!(&row[STATE_COLUMNS..STATE_COLUMNS + 3], xd.as_slice());
        assert_eq!(&row[STATE_COLUMNS + 3..STATE_COLUMNS + 7], &s.rotor_rpm);
        assert_eq!(row[STATE_COLUMNS + 7], s.command.thrust_total);
        assert_eq!(&row[STATE_COLUMNS + 8..], s.command.torque.as_slice());
    }
    // The step shows in the columns: the rotor speeds leave hover and the
    // vehicle closes on the reference (xd - x falls from 0.36 m).
    let first = &rows[0];
    let last = rows.last().unwrap();
    let gap = |r: &[f64]| {
        (0..3)
            .map(|i| (r[STATE_COLUMNS + i] - r[1 + i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    assert!((gap(first) - 0.2f64.hypot(0.3)).abs() < 1e-12, "{first:?}");
    assert!(gap(last) < 0.05 * gap(first), "{last:?}");
    let hover = scenario.spec().params.hover_rpm();
    assert!(
        rows.iter().any(|r| r[STATE_COLUMNS + 3..STATE_COLUMNS + 7]
            .iter()
            .any(|w| (w - hover).abs() > 100.0)),
        "the rotor speeds never left hover"
    );
    // The command is a thrust near m g, and a moment that is not all zero.
    let mg = scenario.spec().params.mass * scenario.spec().params.gravity;
    assert!(
        (last[STATE_COLUMNS + 7] / mg - 1.0).abs() < 0.05,
        "{last:?}"
    );
    assert!(
        rows.iter()
            .any(|r| r[STATE_COLUMNS + 8..].iter().any(|m| *m != 0.0))
    );
}

#[test]
fn a_controlled_run_writes_and_lists_the_closed_loop_figures() {
    let dir = tempfile::tempdir().unwrap();
    let report = run(&controlled_step(), &options(dir.path())).unwrap();
    let plots = report.plots.expect("figures were asked for");
    let figs = dir.path().join("figs");
    // Not torque-free, so no drift; the four closed-loop figures instead.
    let expected = TIME_SERIES_FIGURES.len() - 1 + CONTROL_FIGURES.len();
    assert_eq!(plots.files.len(), 2 * expected, "{:?}", plots.files);
    for stem in CONTROL_FIGURES {
        for ext in ["png", "svg"] {
            let path = figs.join(format!("{stem}.{ext}"));
            assert!(plots.files.contains(&path), "{path:?} not listed");
            let meta = std::fs::metadata(&path).unwrap();
            assert!(meta.is_file() && meta.len() > 1000, "{path:?}");
        }
    }
    assert!(
        !plots.skipped.iter().any(|s| s.contains("tracking-error")),
        "{:?}",
        plots.skipped
    );
    // The tracking error starts at the step's 0.36 m: its axis reaches the
    // decade above it.
    let svg = std::fs::read_to_string(figs.join("tracking-error.svg")).unwrap();
    assert!(
        svg.lines().any(|l| l.trim() == "1e0"),
        "no 1e0 tick on the tracking error's axis"
    );
    let names: Vec<String> = std::fs::read_dir(&figs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".partial")), "{names:?}");
}

/// The points (px) of the SVG's `<polyline>` stroked `colour`.
fn line_of(svg: &str, colour: [u8; 3]) -> Vec<(f64, f64)> {
    let hex = format!("#{:02X}{:02X}{:02X}", colour[0], colour[1], colour[2]);
    let tag = svg
        .split("<polyline")
        .skip(1)
        .map(|rest| &rest[..rest.find('>').unwrap_or(rest.len())])
        .find(|tag| attribute(tag, "stroke") == Some(hex.as_str()))
        .expect("the line");
    attribute(tag, "points")
        .unwrap()
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

/// The value at pixel row `y` of the SVG's y axis: the straight line
/// through its numeric tick labels (anchored at their end), and the
/// value of one pixel.
fn y_axis(svg: &str) -> (impl Fn(f64) -> f64, f64) {
    let ticks: Vec<(f64, f64)> = svg
        .split("<text")
        .skip(1)
        .filter_map(|rest| {
            let (tag, after) = rest.split_once('>')?;
            let text = after[..after.find('<')?].trim();
            (attribute(tag, "text-anchor")? == "end").then_some(())?;
            Some((attribute(tag, "y")?.parse().ok()?, text.parse().ok()?))
        })
        .collect();
    assert!(ticks.len() >= 2, "{ticks:?}");
    let ((y0, v0), (y1, v1)) = (ticks[0], ticks[ticks.len() - 1]);
    let slope = (v1 - v0) / (y1 - y0);
    (move |y| v0 + slope * (y - y0), slope.abs())
}

/// Keeps the first vehicle's fastest rotor 1 and each cable's largest
/// tension over the steps between samples.
#[derive(Default)]
struct Largest {
    rotor_1: f64,
    tension: f64,
}

impl quadframe::sim::world::StepWatch for Largest {
    fn vehicle_step(&mut self, step: &quadframe::sim::StepSample) {
        self.rotor_1 = self.rotor_1.max(step.rotor_rpm[0]);
    }

    fn cable_step(&mut self, step: &quadframe::sim::world::CableStep) {
        self.tension = self.tension.max(step.tension);
    }
}

#[test]
fn slung_jerks_rotor_spike_and_tension_peak_between_samples_are_in_its_figures() {
    // The cable comes taut between two samples: the controller spins
    // rotor 1 up for less than a sample interval, 500 rpm past anything a
    // sample shows. The figures (`--plots`) draw every step of the rig.
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::load("slung-jerk").unwrap();
    scenario.world.timing.duration = 1.0;
    let mut opts = options(dir.path());
    opts.outputs.plots = Some((dir.path().join("figs"), "1200x800".parse().unwrap()));
    let report = run(&scenario, &opts).unwrap();
    assert!(report.failure.is_none(), "{:?}", report.failure);

    // The steps' own largest values, and the samples'.
    let mut steps = Largest::default();
    let mut samples = Largest::default();
    let mut world = quadframe::sim::WorldSimulation::new(&scenario.world);
    while let Some(sample) = world.next_watched(&mut steps) {
        let sample = sample.unwrap();
        samples.rotor_1 = samples.rotor_1.max(sample.first().rotor_rpm[0]);
        samples.tension = samples.tension.max(sample.cables[0].tension);
    }
    assert!(steps.rotor_1 > samples.rotor_1 + 300.0);

    let read = |stem: &str| std::fs::read_to_string(dir.path().join(format!("figs/{stem}.svg")));
    let svg = read("rotor-limits").unwrap();
    let (rpm, per_px) = y_axis(&svg);
    let top = line_of(&svg, quadframe::palette::SERIES[0])
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let peak = rpm(top);
    // Read off to a pixel (and the tick labels' rounding to one).
    assert!(
        (peak - steps.rotor_1).abs() <= 1.5 * per_px,
        "figure {peak} rpm, steps {} rpm, a pixel {per_px} rpm",
        steps.rotor_1
    );
    assert!(peak > samples.rotor_1 + 3.0 * per_px, "figure {peak} rpm");

    let svg = read("tension").unwrap();
    let (newtons, per_px) = y_axis(&svg);
    let top = line_of(&svg, quadframe::palette::SERIES[0])
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let largest = steps.tension.max(samples.tension);
    assert!(
        (newtons(top) - largest).abs() <= 1.5 * per_px,
        "figure {} N, steps {largest} N",
        newtons(top)
    );
}
