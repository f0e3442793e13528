//! The `[controller]` and `[reference]` tables of a scenario file: each
//! bad input is refused with a message naming the file, line, column and
//! field (read through the library; through the real binary, in a
//! temporary folder, where a flag or the exit code is checked); the
//! closed-loop built-ins are listed and run, and flown to their end
//! through the library. Over 400 lines: it is a list of cases,
//! one per bad input the format refuses, and reads best in one place.

use crate::common;

use common::{accepted, refused_parse, refused_scenario, run_in, stderr};

/// A closed-loop scenario that is accepted: the base the bad cases edit.
const GOOD: &str = "duration = 0.5\n\
[controller]\n\
type = \"geometric\"\n\
[reference]\n\
type = \"setpoint\"\n\
position = [0, 0, -1]\n";

/// The closed-loop built-ins.
const BUILT_INS: [&str; 5] = ["hold", "circle", "figure-eight", "waypoints", "recover"];

/// `GOOD` with `line` added at the end of the `[controller]` table (line 4).
fn with_controller_line(line: &str) -> String {
    GOOD.replacen("[reference]", &format!("{line}\n[reference]"), 1)
}

#[test]
fn the_good_closed_loop_file_runs() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("good.toml"), GOOD).unwrap();
    let out = run_in(dir.path(), &["--scenario", "good.toml", "--csv", "c.csv"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn an_unknown_controller_field_or_type_is_named() {
    refused_parse(&with_controller_line("kq = 1"), &["bad.toml:4:", "kq"]);
    refused_parse(
        &GOOD.replace("\"geometric\"", "\"pid\""),
        &["bad.toml:3:8", "`controller.type`", "\"pid\"", "geometric"],
    );
    refused_parse(
        &GOOD.replace("type = \"geometric\"\n", ""),
        &["bad.toml:", "controller", "type"],
    );
}

#[test]
fn a_gain_or_rate_out_of_its_bounds_is_refused_at_its_value() {
    // Gains: positive, finite and bounded, one or three numbers; rates: a
    // whole number of hertz or "continuous". The column is the value's.
    for (line, at, field, needle) in [
        (
            "kx = [1, 0, 1]",
            6,
            "kx",
            "axis 2 must be greater than zero",
        ),
        ("kv = -0.5", 6, "kv", "greater than zero"),
        ("kr = nan", 6, "kr", "finite"),
        ("kw = [1, 1, inf]", 6, "kw", "finite"),
        ("kr = 1e13", 6, "kr", "1e12 N m"),
        ("kx = 1e10", 6, "kx", "1e9 N/m"),
        ("rate = 0", 8, "rate", "from 1 to 10000"),
        ("rate = 20000", 8, "rate", "from 1 to 10000"),
        ("rate = 500.5", 8, "rate", "whole number"),
        ("rate = \"fast\"", 8, "rate", "\"continuous\""),
    ] {
        refused_parse(
            &with_controller_line(line),
            &[
                &format!("bad.toml:4:{at}"),
                &format!("`controller.{field}`"),
                needle,
            ],
        );
    }
    refused_parse(
        &with_controller_line("kx = [1, 2]"),
        &["bad.toml:4:", "`controller.kx`", "3 numbers", "2 entries"],
    );
}

#[test]
fn a_continuous_law_with_lgvi_or_a_motor_lag_is_refused() {
    let continuous = with_controller_line("rate = \"continuous\"");
    refused_parse(
        &format!("integrator = \"lgvi\"\n{continuous}"),
        &["bad.toml:1:14", "`integrator`", "lgvi", "continuous"],
    );
    refused_scenario(
        &continuous,
        &["--csv", "c.csv", "--integrator", "lgvi"],
        &["--integrator", "continuous"],
    );
    refused_parse(
        &with_controller_line("rate = \"continuous\"\nmotor_time_constant = 0.05"),
        &[
            "bad.toml:4:8",
            "`controller.rate`",
            "instant motors",
            "line 5",
        ],
    );
}

#[test]
fn rotor_limits_out_of_order_or_bounds_are_refused() {
    refused_parse(
        &with_controller_line("min_rpm = 5000\nmax_rpm = 4000"),
        &[
            "bad.toml:5:11",
            "`controller.max_rpm`",
            "4000 rpm",
            "5000 rpm",
        ],
    );
    refused_parse(
        &with_controller_line("max_rpm = 2e6"),
        &["bad.toml:4:11", "`controller.max_rpm`", "1e6 rpm"],
    );
    refused_parse(
        &with_controller_line("min_rpm = -1"),
        &["bad.toml:4:11", "`controller.min_rpm`", "negative"],
    );
    refused_parse(
        &with_controller_line("motor_time_constant = 0"),
        &[
            "bad.toml:4:23",
            "`controller.motor_time_constant`",
            "greater than zero",
        ],
    );
    refused_parse(
        &with_controller_line("initial_rpm = [1, 1, 1, 1]"),
        &[
            "bad.toml:4:15",
            "`controller.initial_rpm`",
            "motor_time_constant",
        ],
    );
    refused_parse(
        &with_controller_line("motor_time_constant = 0.05\ninitial_rpm = [1, 1, 30000, 1]"),
        &[
            "bad.toml:5:15",
            "`controller.initial_rpm`",
            "rotor 3",
            "21702 rpm",
        ],
    );
}

#[test]
fn a_rate_whose_update_grid_makes_the_run_too_long_is_named() {
    // fps 9973 (prime) and 500 Hz: lcm 4,986,500 steps a second, 8.6e10 in
    // a day, where the open-loop run would take 9973 x 86400 = 8.6e8.
    let long = GOOD.replace("duration = 0.5", "duration = 86400\nfps = 9973");
    refused_parse(
        &with_controller_line("rate = 500")
            .replace("duration = 0.5", "duration = 86400\nfps = 9973"),
        &[
            "bad.toml:5:8",
            "`controller.rate`",
            "integration steps",
            "--allow-long-run",
        ],
    );
    refused_parse(
        &long,
        &[
            "bad.toml:3:1",
            "`controller.rate (default 500 Hz)`",
            "integration steps",
        ],
    );
}

#[test]
fn controller_and_reference_come_together_and_without_rotors() {
    refused_parse(
        &format!("{GOOD}[rotors]\nrpm = [0, 0, 0, 0]\n"),
        &[
            "bad.toml:2:",
            "`controller`",
            "[rotors]",
            "line 7",
            "not both",
        ],
    );
    let alone = GOOD.split("[reference]").next().unwrap();
    refused_parse(alone, &["bad.toml:2:", "`controller`", "[reference]"]);
    let reference = format!(
        "duration = 0.5\n[reference]{}",
        GOOD.split("[reference]").nth(1).unwrap()
    );
    refused_parse(&reference, &["bad.toml:2:", "`reference`", "[controller]"]);
}

#[test]
fn a_vehicle_the_mixer_cannot_serve_is_named_at_the_controller() {
    for coefficient in ["thrust_coefficient", "moment_coefficient"] {
        refused_parse(
            &format!("{GOOD}[vehicle]\n{coefficient} = 0\n"),
            &["bad.toml:2:", "`controller`", "mixer", "c_T"],
        );
    }
}

#[test]
fn bad_reference_fields_are_named() {
    let circle = "duration = 0.5\n\
[controller]\n\
type = \"geometric\"\n\
[reference]\n\
type = \"circle\"\n\
radius = 1.0\n\
period = 4.0\n\
altitude = 1.0\n";
    accepted(circle);
    for (from, to, needles) in [
        (
            "radius = 1.0",
            "radius = 0",
            &["bad.toml:6:10", "`reference.radius`", "greater than zero"][..],
        ),
        (
            "radius = 1.0",
            "radius = 2e4",
            &["bad.toml:6:10", "`reference.radius`", "10000 m"],
        ),
        (
            "period = 4.0",
            "period = -4",
            &["bad.toml:7:10", "`reference.period`", "greater than zero"],
        ),
        (
            "radius = 1.0\n",
            "",
            &["bad.toml:5:8", "`reference.radius` is missing", "circle"],
        ),
        (
            "\"circle\"",
            "\"spiral\"",
            &[
                "bad.toml:5:8",
                "`reference.type`",
                "\"spiral\"",
                "figure-eight",
            ],
        ),
        (
            "altitude = 1.0",
            "altitude = 1.0\nposition = [0, 0, 0]",
            &[
                "bad.toml:9:12",
                "`reference.position` is not a field of a circle",
            ],
        ),
        (
            "altitude = 1.0",
            "altitude = 1.0\nyaw = \"north\"",
            &["bad.toml:9:7", "`reference.yaw`", "tangent"],
        ),
        (
            "altitude = 1.0",
            "altitude = 1.0\nyaw = \"tangent\"\nyaw_deg = 3",
            &["bad.toml:9:7", "not both"],
        ),
        (
            "altitude = 1.0",
            "altitude = 1.0\nhue = 3",
            &["bad.toml:9:", "hue"],
        ),
    ] {
        refused_parse(&circle.replace(from, to), needles);
    }
    let eight = circle
        .replace("\"circle\"", "\"figure-eight\"")
        .replace("radius = 1.0", "half_length = 1.0\nhalf_width = -0.5");
    refused_parse(
        &eight,
        &[
            "bad.toml:7:14",
            "`reference.half_width`",
            "greater than zero",
        ],
    );
    refused_parse(
        &GOOD.replace("position = [0, 0, -1]", "position = [0, 0, 1e7]"),
        &["bad.toml:6:12", "`reference.position`", "entry 3"],
    );
    refused_parse(
        &GOOD.replace("position = [0, 0, -1]\n", ""),
        &[
            "bad.toml:5:8",
            "`reference.position` is missing",
            "setpoint",
        ],
    );
}

#[test]
fn the_closed_loop_built_ins_are_listed_and_run() {
    let dir = tempfile::tempdir().unwrap();
    let list = run_in(dir.path(), &["--list-scenarios"]);
    assert!(list.status.success());
    let listed = String::from_utf8(list.stdout).unwrap();
    for name in BUILT_INS {
        assert!(
            listed
                .lines()
                .any(|l| l.starts_with(name) && l.contains("closed loop")),
            "{name} not listed: {listed}"
        );
        let out = run_in(
            dir.path(),
            &["--scenario", name, "--duration", "0.5", "--csv", "c.csv"],
        );
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        let csv = std::fs::read_to_string(dir.path().join("c.csv")).unwrap();
        // 0.5 s at 60 samples per second: t = 0 ..= 30/60, and the header.
        assert_eq!(csv.lines().count(), 1 + 31, "{name}");
    }
}

/// A built-in flown to its end: each rotor's saturated time (s), the
/// final position error |x - xd| (m) and tilt (degrees), and the time
/// after which the tilt stays under 2 degrees and the error under 5 cm.
fn fly(name: &str) -> ([f64; 4], f64, f64, f64) {
    let scenario = quadframe::scenario::Scenario::load(name).unwrap();
    let mut sim = quadframe::sim::Simulation::new(&scenario.spec());
    let mut last = None;
    let mut settled = 0.0;
    for sample in sim.by_ref() {
        let sample = sample.unwrap();
        let tilt = sample.state.rotation[(2, 2)].clamp(-1.0, 1.0).acos();
        let error = sample
            .control
            .map_or(f64::INFINITY, |c| c.position_error.norm());
        if tilt.to_degrees() >= 2.0 || error >= 0.05 {
            settled = sample.t;
        }
        last = Some(sample);
    }
    let last = last.expect("samples");
    let control = last.control.expect("a closed-loop sample");
    let stats = sim.stats().control.expect("closed-loop stats");
    let tilt = last.state.rotation[(2, 2)]
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    (
        stats.saturated_time,
        control.position_error.norm(),
        tilt,
        settled,
    )
}

#[test]
fn the_tracking_built_ins_never_saturate_and_end_on_their_reference() {
    for name in ["hold", "circle", "figure-eight", "waypoints"] {
        let (saturated, error, tilt, settled) = fly(name);
        eprintln!(
            "{name}: saturated {saturated:?} s, final error {error:e} m, tilt {tilt:.3} deg, settled at {settled} s"
        );
        assert_eq!(saturated, [0.0; 4], "{name} saturated a rotor");
        assert!(error < 3e-3, "{name}: ends {error} m from its reference");
    }
}

#[test]
fn recover_rights_the_drone_and_holds_near_its_setpoint() {
    let (saturated, error, tilt, settled) = fly("recover");
    eprintln!(
        "recover: saturated {saturated:?} s, final error {error:e} m, tilt {tilt:.3} deg, settled at {settled} s"
    );
    assert!(saturated.iter().any(|&s| s > 0.0), "the righting saturates");
    assert!(tilt < 2.0, "ends tilted {tilt} degrees");
    assert!(error < 0.05, "ends {error} m from the setpoint");
}

#[test]
fn bad_waypoints_and_samples_are_named() {
    let base = "duration = 0.5\n\
[controller]\n\
type = \"geometric\"\n\
[reference]\n\
type = \"waypoints\"\n\
[[reference.waypoint]]\n\
t = 0.0\n\
position = [0, 0, -1]\n\
[[reference.waypoint]]\n\
t = 2.0\n\
position = [1, 0, -1]\n\
yaw_deg = 30\n";
    accepted(base);
    refused_parse(
        &base.replace("t = 2.0", "t = 0.0"),
        &[
            "bad.toml:10:5",
            "`reference.waypoint` entry 2",
            "increasing time",
        ],
    );
    refused_parse(
        &base.replace("position = [1, 0, -1]", "position = [1, 0]"),
        &["bad.toml:11:", "reference.waypoint.position", "3 numbers"],
    );
    let one = base
        .split("[[reference.waypoint]]\nt = 2.0")
        .next()
        .unwrap();
    refused_parse(
        one,
        &[
            "bad.toml:6:",
            "`reference.waypoint` has 1 entries",
            "at least 2",
        ],
    );
    let many: String = (0..10_001)
        .map(|k| format!("[[reference.waypoint]]\nt = {k}\nposition = [0, 0, -1]\n"))
        .collect();
    let too_many = format!(
        "{}{many}",
        base.split("[[reference.waypoint]]").next().unwrap()
    );
    refused_parse(
        &too_many,
        &[
            "bad.toml:6:",
            "`reference.waypoint`",
            "10001 entries",
            "10000",
        ],
    );

    let samples = "duration = 0.5\n\
[controller]\n\
type = \"geometric\"\n\
[reference]\n\
type = \"samples\"\n\
samples = [[0, 0, 0, -1, 0], [1, 0.5, 0, -1, 10], [2, 1, 0, -1, 20]]\n";
    accepted(samples);
    refused_parse(
        &samples.replace("[2, 1, 0", "[1, 1, 0"),
        &[
            "bad.toml:6:",
            "`reference.samples` entry 3",
            "increasing time",
        ],
    );
    refused_parse(
        &samples.replace("[1, 0.5, 0, -1, 10]", "[1, 0.5, 0, -1]"),
        &["bad.toml:6:", "reference.samples", "5 numbers", "4 entries"],
    );
    refused_parse(
        &samples.replace("[1, 0.5, 0, -1, 10]", "[-1, 0.5, 0, -1, 10]"),
        &[
            "bad.toml:6:",
            "`reference.samples` row 2 column 1",
            "negative",
        ],
    );
    refused_parse(
        &samples.replace(", [1, 0.5, 0, -1, 10], [2, 1, 0, -1, 20]", ""),
        &["bad.toml:6:11", "`reference.samples` has 1 entries"],
    );
    refused_parse(
        &samples.replace(
            "[1, 0.5, 0, -1, 10], [2, 1, 0, -1, 20]",
            "[1, 1e5, 0, -1, 10]",
        ),
        &[
            "bad.toml:4:",
            "`reference`",
            "at t = ",
            "collective thrust",
            "N the four rotors give",
        ],
    );
}

#[test]
fn a_reference_the_rotors_cannot_fly_is_refused_with_its_time_and_thrust() {
    // A 1 m circle in 0.5 s asks for 158 m/s^2 of centripetal acceleration.
    let fast = "duration = 0.5\n\
[controller]\n\
type = \"geometric\"\n\
[reference]\n\
type = \"circle\"\n\
radius = 1.0\n\
period = 0.5\n\
altitude = 1.0\n";
    refused_parse(
        fast,
        &["bad.toml:4:1", "`reference`", "at t = ", "4.27", "0.5950 N"],
    );
    // A lower max_rpm makes even hovering impossible.
    refused_parse(
        &GOOD.replace(
            "type = \"geometric\"",
            "type = \"geometric\"\nmax_rpm = 10000",
        ),
        &[
            "bad.toml:5:1",
            "0.2649 N",
            "0.1263 N",
            "max_rpm` = 10000 rpm",
        ],
    );
}

#[test]
fn the_documented_closed_loop_example_is_accepted() {
    // The `[controller]`/`[reference]` example of docs/scenario-format.md,
    // as a user would copy it: the docs must not show a file that is refused.
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenario-format.md"),
    )
    .unwrap();
    let section = docs.split("## Closed loop").nth(1).expect("the section");
    let block = section
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a toml block");
    let text = format!("duration = 0.5\n{block}");
    let scenario = quadframe::scenario::Scenario::parse("docs.toml", &text, "docs")
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    let controller = scenario.spec().controller.clone().expect("a closed loop");
    assert_eq!(controller.motor.time_constant(), Some(0.05));
    assert_eq!(controller.law.gain("kx").unwrap()[2], 0.405);
}

#[test]
fn one_number_is_a_gain_on_every_axis_and_omitted_gains_follow_the_vehicle() {
    use quadframe::scenario::Scenario;
    let parse = |text: &str| {
        Scenario::parse("t.toml", text, "t")
            .unwrap()
            .spec()
            .controller
            .clone()
            .unwrap()
    };
    let scalar = parse(&with_controller_line("kx = 0.2\nkw = [1e-3, 2e-3, 3e-3]"));
    assert_eq!(
        scalar.law.gain("kx").unwrap(),
        nalgebra::Vector3::new(0.2, 0.2, 0.2)
    );
    assert_eq!(
        scalar.law.gain("kw").unwrap(),
        nalgebra::Vector3::new(1e-3, 2e-3, 3e-3)
    );
    let heavy = parse(&format!(
        "{GOOD}[vehicle]\nmass = 0.054\ninertia = [2e-5, 2e-5, 3e-5]\n"
    ));
    assert_eq!(
        heavy.law.gain("kx").unwrap(),
        nalgebra::Vector3::new(6.5, 6.5, 15.0) * 0.054
    );
    assert_eq!(
        heavy.law.gain("kv").unwrap(),
        nalgebra::Vector3::new(4.0, 4.0, 9.0) * 0.054
    );
    assert_eq!(
        heavy.law.gain("kr").unwrap(),
        nalgebra::Vector3::new(2e-5, 2e-5, 3e-5) * 544.0
    );
    assert_eq!(
        heavy.law.gain("kw").unwrap(),
        nalgebra::Vector3::new(2e-5, 2e-5, 3e-5) * 46.64
    );
}

#[test]
fn a_sample_leg_far_shorter_than_the_check_spacing_is_still_refused() {
    // Symptom: 1 km in a nanosecond between two samples was accepted (and
    // flown, saturated), because the thrust check sampled 20,001 evenly
    // spaced times and the knots, where a spline is at rest, and never the
    // inside of the leg.
    let jump = "duration = 1.0\n\
[controller]\n\
type = \"geometric\"\n\
[reference]\n\
type = \"samples\"\n\
samples = [[0, 0, 0, 0, 0], [1e-9, 1000, 0, 0, 0]]\n";
    refused_parse(jump, &["bad.toml:4:1", "`reference`", "e20 N", "0.5950 N"]);
}
