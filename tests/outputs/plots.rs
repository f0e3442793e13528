//! The figures, made by the real binary in a temporary folder: each PNG
//! decodes at the requested size and is not blank, each SVG has one line
//! per plotted quantity, the integrator comparison shows lie-euler worse
//! than rkmk4, a run that blows up plots what it can and says what it
//! dropped, and the closed-loop figures appear exactly where a controller
//! flies the run.

use crate::common;

use common::run_in;
use std::collections::BTreeSet;
use std::path::Path;

use quadframe::output::plots::{
    COMPARISON_FIGURE, CONTROL_FIGURES, ControlSetup, SeriesSetup, TIME_SERIES_FIGURES, TimeSeries,
};
use quadframe::scenario::Scenario;
use quadframe::sim::compare::compare_integrators;
use quadframe::sim::control::ControlSample;
use quadframe::sim::control::mixer::RotorLimits;
use quadframe::sim::{Integrator, Simulation};

const WIDTH: u32 = 480;
const HEIGHT: u32 = 320;

fn size_arg() -> String {
    format!("{WIDTH}x{HEIGHT}")
}

/// The PNG decodes at the requested size, is not one colour, and shows
/// each series colour of `colours` somewhere.
fn check_png(path: &Path, colours: &[[u8; 3]]) {
    let image = image::open(path)
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()))
        .to_rgb8();
    assert_eq!(image.dimensions(), (WIDTH, HEIGHT), "{}", path.display());
    let distinct: BTreeSet<[u8; 3]> = image.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 10, "{} is nearly blank", path.display());
    for colour in colours {
        assert!(
            image.pixels().any(|p| p.0 == *colour),
            "{}: no pixel of the series colour {colour:?}",
            path.display()
        );
    }
}

/// The data lines of an SVG: plotters writes each line series as one
/// `<polyline>`; the axes and ticks are black polylines too, and are left
/// out (legend swatches are rectangles, the grid `<line>`s).
/// Returns each data line's stroke colour and point count.
fn svg_lines(path: &Path) -> Vec<([u8; 3], usize)> {
    let text = std::fs::read_to_string(path).unwrap();
    let header = &text[..text.find('>').unwrap()];
    assert!(
        header.contains(&format!("width=\"{WIDTH}\""))
            && header.contains(&format!("height=\"{HEIGHT}\"")),
        "{}: {header}",
        path.display()
    );
    let attribute = |tag: &str, name: &str| -> String {
        let start = tag.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        tag[start..start + tag[start..].find('"').unwrap()].to_string()
    };
    text.split("<polyline")
        .skip(1)
        .map(|rest| {
            let tag = &rest[..rest.find("/>").unwrap()];
            let stroke = attribute(tag, "stroke");
            let hex = stroke.trim_start_matches('#');
            let channel = |i: usize| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap();
            let points = attribute(tag, "points").split_whitespace().count();
            ([channel(0), channel(1), channel(2)], points)
        })
        .filter(|&(colour, _)| colour != [0, 0, 0])
        .collect()
}

/// Checks one figure's pair of files and that it has `panels` panels of
/// `quantities` lines, each quantity its own colour (the same in every
/// panel), each line more than a legend swatch's two points.
fn check_figure(dir: &Path, stem: &str, panels: usize, quantities: usize) {
    let lines = svg_lines(&dir.join(format!("{stem}.svg")));
    assert_eq!(lines.len(), panels * quantities, "{stem}: {lines:?}");
    assert!(lines.iter().all(|&(_, n)| n > 2), "{stem}: {lines:?}");
    let colours: BTreeSet<[u8; 3]> = lines.iter().map(|&(c, _)| c).collect();
    assert_eq!(colours.len(), quantities, "{stem}: one colour per quantity");
    check_png(
        &dir.join(format!("{stem}.png")),
        &colours.into_iter().collect::<Vec<_>>(),
    );
}

/// Every time-series figure (the drift one included) in `figs`, one
/// panel each with its quantities' lines.
fn check_time_series_figures(figs: &Path) {
    let quantities = [3, 3, 3, 3, 4, 1, 2];
    for (stem, n) in TIME_SERIES_FIGURES.iter().zip(quantities) {
        check_figure(figs, stem, 1, n);
    }
}

#[test]
fn every_time_series_figure_is_a_png_and_an_svg_with_one_line_per_quantity() {
    let dir = tempfile::tempdir().unwrap();
    // spin is torque-free and spinning, so the drift figure is drawn too.
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "spin",
            "--duration",
            "0.5",
            "--plots",
            "figs",
            "--plot-size",
            &size_arg(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let figs = dir.path().join("figs");
    check_time_series_figures(&figs);
    let mut names: Vec<String> = std::fs::read_dir(&figs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 2 * TIME_SERIES_FIGURES.len(), "{names:?}");
    assert!(names.iter().all(|n| !n.ends_with(".partial")), "{names:?}");
}

#[test]
fn drift_figure_is_left_out_where_the_run_is_not_torque_free() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "yaw",
            "--duration",
            "0.2",
            "--plots",
            "figs",
            "--plot-size",
            &size_arg(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let figs = dir.path().join("figs");
    assert!(figs.join("orthogonality.svg").exists());
    assert!(!figs.join("drift.png").exists() && !figs.join("drift.svg").exists());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("drift: not drawn"), "{stderr}");
    // Open loop: none of the closed-loop figures, and stderr says why.
    for stem in CONTROL_FIGURES {
        assert!(!figs.join(format!("{stem}.png")).exists(), "{stem}");
        assert!(!figs.join(format!("{stem}.svg")).exists(), "{stem}");
    }
    assert!(
        stderr.contains("tracking-error, attitude-error, rotor-limits, thrust-moment: not drawn, no controller flies the run"),
        "{stderr}"
    );
}

#[test]
fn compare_integrators_on_yaw_shows_lie_euler_worse_than_rkmk4() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "yaw",
            "--duration",
            "0.5",
            "--compare-integrators",
            "--plots",
            "figs",
            "--plot-size",
            &size_arg(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Two panels (attitude, position), one line per integrator in each.
    check_figure(
        &dir.path().join("figs"),
        COMPARISON_FIGURE,
        2,
        Integrator::ALL.len(),
    );

    let mut spec = Scenario::built_in("yaw").unwrap().unwrap().spec();
    spec.duration = 0.5;
    let comparison = compare_integrators(&spec, |_, _| {});
    let error = |i| comparison.run(i).unwrap().max_attitude;
    let (lie, rk) = (error(Integrator::LieEuler), error(Integrator::Rkmk4));
    assert!(lie > 1e-4, "lie-euler's first-order error shows: {lie}");
    assert!(lie > 1e6 * rk, "lie-euler {lie} vs rkmk4 {rk}");
}

#[test]
fn compare_integrators_without_plots_writes_into_out_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "tumble",
            "--duration",
            "0.2",
            "--compare-integrators",
            "--plot-size",
            &size_arg(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let figs = dir.path().join("out/tumble");
    check_figure(&figs, COMPARISON_FIGURE, 2, Integrator::ALL.len());
}

#[test]
fn a_run_that_blows_up_plots_what_it_can_and_says_what_it_dropped() {
    // lie-euler at 50 ms on a fast spin: |w| roughly squares every step, so
    // the energy overflows at t = 0.5 s (state still finite, drift not) and
    // the state itself at 0.55 s, which ends the run.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("blowup.toml"),
        r#"
name = "blowup"
duration = 1.0
dt = 0.05
fps = 20
integrator = "lie-euler"
[vehicle]
gravity = 0.0
[initial]
angular_velocity = [300.0, 200.0, 100.0]
"#,
    )
    .unwrap();
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "blowup.toml",
            "--plots",
            "figs",
            "--plot-size",
            &size_arg(),
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("non-finite at t = 0.550000 s"), "{stderr}");
    assert!(
        stderr.contains("drift: dropped 1 non-finite value of energy")
            && stderr.contains("the first at t = 0.500000 s"),
        "{stderr}"
    );
    assert!(
        stderr.contains("the figures end at t = 0.550000 s"),
        "{stderr}"
    );
    let figs = dir.path().join("figs");
    // Every figure is still there, each with all its lines (the dropped
    // drift values are one point of ten).
    check_time_series_figures(&figs);
    let drift = std::fs::read_to_string(figs.join("drift.svg")).unwrap();
    assert!(
        drift.contains("Left out, not finite"),
        "the figure says so too"
    );
}

/// Fill colour of each `<rect>` of an SVG (legend swatches, span bars).
fn svg_rect_fills(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    text.split("<rect")
        .skip(1)
        .filter_map(|rest| {
            let tag = &rest[..rest.find("/>")?];
            let start = tag.find("fill=\"")? + 6;
            Some(tag[start..start + tag[start..].find('"')?].to_string())
        })
        .collect()
}

#[test]
fn closed_loop_figures_with_zeros_on_log_axes_and_saturated_spans_are_drawn() {
    // Samples of a hover run, each given a controller's record by hand: a
    // tracking error that decays and is exactly zero from t = 0.5 s, an
    // attitude error that is zero throughout (R = R_d), and rotors 1 and 3
    // held at a limit over two stretches.
    let hover = Scenario::built_in("hover").unwrap().unwrap();
    let mut spec = hover.spec();
    spec.duration = 1.0;
    let limits = RotorLimits {
        min_rpm: 1000.0,
        max_rpm: 20000.0,
    };
    let setup = SeriesSetup {
        control: Some(ControlSetup { limits }),
        ..SeriesSetup::of("hover", &spec)
    };
    let mut plots = TimeSeries::new(setup);
    for sample in Simulation::new(&spec) {
        let mut sample = sample.unwrap();
        let t = sample.t;
        let ex = if t < 0.5 {
            0.1 * (-10.0 * t).exp()
        } else {
            0.0
        };
        sample.control = Some(ControlSample {
            reference: sample.state.position,
            desired_rotation: sample.state.rotation,
            position_error: nalgebra::Vector3::new(ex, 0.0, 0.0),
            attitude_error: nalgebra::Vector3::zeros(),
            rpm_command: sample.rotor_rpm,
            saturated: [
                (0.1..0.3).contains(&t),
                false,
                (0.6..0.7).contains(&t) || (0.8..0.9).contains(&t),
                false,
            ],
        });
        plots.push(&sample);
    }
    let dir = tempfile::tempdir().unwrap();
    let size = size_arg().parse().unwrap();
    let report = plots.write(dir.path(), size).unwrap();

    // Every figure of the run plus the four closed-loop ones, each listed.
    let expected = TIME_SERIES_FIGURES.len() - 1 + CONTROL_FIGURES.len();
    assert_eq!(report.files.len(), 2 * expected, "{:?}", report.files);
    for stem in CONTROL_FIGURES {
        for ext in ["png", "svg"] {
            let path = dir.path().join(format!("{stem}.{ext}"));
            assert!(report.files.contains(&path), "{path:?} not listed");
        }
    }
    assert!(!report.skipped.iter().any(|s| s.contains("tracking-error")));
    check_figure(dir.path(), "tracking-error", 1, 1);
    check_figure(dir.path(), "attitude-error", 1, 2);
    // Four speeds; the limits are black dashed lines, not data lines.
    check_figure(dir.path(), "rotor-limits", 1, 4);
    // Thrust (1 line) over moment (3): four legend entries, four colours.
    check_figure(dir.path(), "thrust-moment", 1, 4);

    // Zeros on a log axis are drawn on the floor and the figure says so.
    for stem in ["tracking-error", "attitude-error"] {
        let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.contains("exact zeros included, are drawn at 1e-17"),
            "{stem}"
        );
    }
    // The limits are labelled, and the held stretches are bars in the
    // colour of their rotor: rotor 1 one bar, rotor 3 two, besides the
    // legend swatch of each.
    let svg = std::fs::read_to_string(dir.path().join("rotor-limits.svg")).unwrap();
    assert!(svg.contains("min 1000 rpm") && svg.contains("max 20000 rpm"));
    let fills = svg_rect_fills(&dir.path().join("rotor-limits.svg"));
    let count = |c: &str| fills.iter().filter(|f| f.eq_ignore_ascii_case(c)).count();
    let palette = ["#D55E00", "#009E73", "#0072B2", "#CC79A7"];
    assert_eq!(palette.map(count), [2, 1, 3, 1], "{fills:?}");
}
