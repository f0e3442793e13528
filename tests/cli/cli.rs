//! The real binary, run in a temporary folder: CSV output, built-in and
//! example scenarios, and every kind of bad input (bad scenario files
//! through the library's reader, one through the binary for its exit
//! code).

use crate::common;

use common::{refused_parse, refused_scenario, run_in, stderr};
use std::path::PathBuf;

use quadframe::scenario::Scenario;
use quadframe::sim::Simulation;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const GOOD: &str = r#"
name = "custom"
duration = 0.5
dt = 0.001
fps = 20
integrator = "rkmk4"

[vehicle]
mass = 0.03

[initial]
velocity = [1.0, 0.0, -2.0]
angular_velocity = [0.5, 2.0, 0.1]

[rotors]
rpm = [15000, 15000, 15000, 15000]
"#;

#[test]
fn csv_has_the_columns_and_rows_that_read_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("custom.toml"), GOOD).unwrap();
    let out = run_in(
        dir.path(),
        &["--scenario", "custom.toml", "--csv", "run.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,z,vx,vy,vz,wx,wy,wz,r11,r12,r13,r21,r22,r23,r31,r32,r33,\
         xd,yd,zd,rpm1,rpm2,rpm3,rpm4,thrust,mx,my,mz"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // 0.5 s at 20 samples per second: k = 0..=10.
    assert_eq!(rows.len(), 11);
    let scenario = Scenario::load(dir.path().join("custom.toml").to_str().unwrap()).unwrap();
    for (row, sample) in rows.iter().zip(Simulation::new(&scenario.spec())) {
        let s = sample.unwrap();
        assert_eq!(row.len(), 30);
        assert_eq!(row[0], s.index as f64 / 20.0);
        let st = &s.state;
        let expected = [
            st.position.x,
            st.position.y,
            st.position.z,
            st.velocity.x,
            st.velocity.y,
            st.velocity.z,
            st.body_rate.x,
            st.body_rate.y,
            st.body_rate.z,
        ];
        // Bit-exact: the text reads back to the same f64.
        assert_eq!(&row[1..10], &expected);
        for i in 0..3 {
            for j in 0..3 {
                assert_eq!(row[10 + 3 * i + j], st.rotation[(i, j)]);
            }
        }
        // Open loop: no reference (zeros), the scenario's rotor speeds and
        // the wrench they make.
        assert_eq!(&row[19..22], &[0.0; 3]);
        assert_eq!(&row[22..26], &[15000.0; 4]);
        assert_eq!(&row[22..26], &s.rotor_rpm);
        assert_eq!(row[26], s.command.thrust_total);
        assert_eq!(&row[27..30], s.command.torque.as_slice());
        let k = scenario.spec().params.thrust_coefficient;
        let thrust = 4.0 * k * 15000.0_f64.powi(2);
        assert!((row[26] - thrust).abs() <= 1e-12 * thrust, "{}", row[26]);
        assert!(row[27..30].iter().all(|m| m.abs() < 1e-12), "{row:?}");
    }
    // The summary says what the issue asks for.
    let err = stderr(&out);
    for needle in [
        "steps",
        "simulated",
        "wall",
        "steps/s",
        "|R^T R - I|",
        "energy",
    ] {
        assert!(err.contains(needle), "summary lacks {needle}: {err}");
    }
}

#[test]
fn flags_override_the_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "--scenario",
            "hover",
            "--csv",
            "h.csv",
            "--duration",
            "0.25",
            "--fps",
            "8",
            "--dt",
            "0.01",
            "--integrator",
            "lgvi",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("h.csv")).unwrap();
    // 0.25 s at 8 samples per second: t = 0, 0.125, 0.25.
    assert_eq!(text.lines().count(), 1 + 3);
    assert!(stderr(&out).contains("(lgvi)"));
}

#[test]
fn every_built_in_and_every_example_file_runs() {
    let dir = tempfile::tempdir().unwrap();
    let list = run_in(dir.path(), &["--list-scenarios"]);
    assert!(list.status.success());
    let listed = String::from_utf8(list.stdout).unwrap();
    let names = Scenario::built_in_names();
    assert_eq!(listed.lines().count(), names.len());
    for name in &names {
        let line = listed.lines().find(|l| l.starts_with(name)).unwrap();
        assert!(line.len() > name.len() + 10, "{name} has a description");
        let out = run_in(dir.path(), &["--scenario", name, "--csv", "b.csv"]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
    }
    let mut files = 0;
    for entry in std::fs::read_dir(repo().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            continue; // scenarios/sweeps/ holds sweep files, not scenarios
        }
        // Each example file is exactly its built-in, run above.
        let stem = path.file_stem().unwrap().to_str().unwrap();
        let from_file = Scenario::load(path.to_str().unwrap()).unwrap();
        assert_eq!(from_file, Scenario::built_in(stem).unwrap().unwrap());
        files += 1;
    }
    assert_eq!(files, names.len());
}

#[test]
fn toml_syntax_error_names_file_and_line() {
    refused_parse("duration = 1.0\nfps = = 3\n", &["bad.toml:2:"]);
    // The binary refuses bad input with exit 2 and writes nothing.
    refused_scenario(
        "duration = 1.0\nfps = = 3\n",
        &["--csv", "out.csv"],
        &["bad.toml:2:"],
    );
}

#[test]
fn unknown_field_is_named_with_the_expected_ones() {
    refused_parse("duration = 1.0\nfsp = 30\n", &["bad.toml:2:", "fsp", "fps"]);
    refused_parse(
        "duration = 1.0\n[vehicle]\nmas = 0.03\n",
        &["bad.toml:3:", "mas", "mass"],
    );
}

#[test]
fn wrong_array_length_is_rejected() {
    refused_parse(
        "duration = 1.0\n[initial]\nvelocity = [1.0, 2.0]\n",
        &["bad.toml:3:", "3"],
    );
    refused_parse(
        "duration = 1.0\n[rotors]\nrpm = [1, 2, 3]\n",
        &["bad.toml:3:", "4"],
    );
}

#[test]
fn non_finite_numbers_are_rejected() {
    refused_parse(
        "duration = 1.0\n[initial]\nposition = [0.0, inf, 0.0]\n",
        &[
            "bad.toml:3:",
            "initial.position",
            "entry 2 must be a finite number",
        ],
    );
    refused_parse("duration = nan\n", &["bad.toml:1:", "duration", "finite"]);
}

#[test]
fn non_positive_mass_and_inertia_are_rejected() {
    refused_parse(
        "duration = 1.0\n[vehicle]\nmass = 0.0\n",
        &["bad.toml:3:", "vehicle.mass", "greater than zero"],
    );
    refused_parse(
        "duration = 1.0\n[vehicle]\ninertia = [1e-5, -1e-5, 1e-5]\n",
        &[
            "bad.toml:3:",
            "vehicle.inertia",
            "J2 must be greater than zero",
        ],
    );
}

#[test]
fn inertia_violating_the_triangle_inequality_is_rejected() {
    refused_parse(
        "duration = 1.0\n[vehicle]\ninertia = [1e-5, 1e-5, 3e-5]\n",
        &["bad.toml:3:", "triangle inequality", "J3"],
    );
}

#[test]
fn bad_timing_is_rejected() {
    refused_parse(
        "duration = 1.0\ndt = 0.0\n",
        &["bad.toml:2:", "dt", "greater than zero"],
    );
    refused_parse("duration = 1.0\ndt = -0.001\n", &["bad.toml:2:", "dt"]);
    refused_parse("duration = 0.0\n", &["bad.toml:1:", "duration"]);
    refused_parse("duration = -1.0\n", &["bad.toml:1:", "duration"]);
    refused_parse(
        "duration = 1e9\n",
        &["bad.toml:1:", "duration", "1e9 s", "86400 s", "one day"],
    );
    refused_parse(
        "duration = 1.0\nfps = 0\n",
        &["bad.toml:2:", "fps", "from 1"],
    );
    refused_parse("fps = 30\n", &["bad.toml", "duration"]);
}

#[test]
fn improper_rotations_are_rejected() {
    refused_parse(
        "duration = 1.0\n[initial]\nrotation = [[1,0,0],[0,1,0],[0,0.1,1]]\n",
        &["bad.toml:3:", "initial.rotation", "not orthonormal"],
    );
    refused_parse(
        "duration = 1.0\n[initial]\nrotation = [[1,0,0],[0,1,0],[0,0,-1]]\n",
        &["bad.toml:3:", "initial.rotation", "determinant"],
    );
    refused_parse(
        "duration = 1.0\n[initial]\nrotation = [[1,0,0],[0,1,0],[0,0,1]]\neuler_deg = [0, 0, 0]\n",
        &["bad.toml:3:", "not both"],
    );
}

#[test]
fn a_nearly_orthonormal_rotation_is_accepted_and_made_exact() {
    let dir = tempfile::tempdir().unwrap();
    // A rotation about e3 by 30 degrees, printed to 8 digits (error ~1e-9).
    let body = "duration = 0.1\n[initial]\nrotation = [[0.86602540, -0.5, 0], [0.5, 0.86602540, 0], [0, 0, 1]]\n";
    std::fs::write(dir.path().join("near.toml"), body).unwrap();
    let scenario = Scenario::load(dir.path().join("near.toml").to_str().unwrap()).unwrap();
    let r = scenario.spec().initial.rotation;
    assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-15);
}

#[test]
fn negative_rpm_is_rejected() {
    refused_parse(
        "duration = 1.0\n[rotors]\nrpm = [1000, -5, 1000, 1000]\n",
        &["bad.toml:3:", "rotors.rpm", "rotor 2", "negative"],
    );
    refused_parse(
        "duration = 1.0\n[[rotors.schedule]]\nt = 0.0\nrpm = [1, 1, 1, 1]\n[[rotors.schedule]]\nt = 0.5\nrpm = [1, -1, 1, 1]\n",
        &["bad.toml:7:", "rotors.schedule.rpm", "negative"],
    );
    refused_parse(
        "duration = 1.0\n[[rotors.schedule]]\nt = 0.5\nrpm = [1, 1, 1, 1]\n[[rotors.schedule]]\nt = 0.2\nrpm = [1, 1, 1, 1]\n",
        &["bad.toml:6:", "increasing"],
    );
}

#[test]
fn unknown_integrator_is_rejected_in_files_and_flags() {
    refused_parse(
        "duration = 1.0\nintegrator = \"rk4\"\n",
        &["bad.toml:2:", "rk4", "rkmk4, lie-euler, lgvi"],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["--scenario", "spin", "--integrator", "euler"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("lie-euler"));
}

#[test]
fn bad_flag_values_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, value, needle) in [
        ("--dt", "0", "--dt"),
        ("--dt", "-1", "--dt"),
        ("--duration", "-2", "--duration"),
        ("--fps", "0", "--fps"),
        ("--fps", "abc", "--fps"),
    ] {
        let out = run_in(dir.path(), &["--scenario", "spin", flag, value]);
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        assert!(stderr(&out).contains(needle), "{}", stderr(&out));
    }
}

#[test]
fn unknown_scenario_lists_the_valid_names() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["--scenario", "spinn"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    for name in Scenario::built_in_names() {
        assert!(err.contains(name), "{err}");
    }
}

#[test]
fn unreadable_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["--scenario", "missing.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("missing.toml"), "{}", stderr(&out));
}

#[test]
fn a_run_that_blows_up_stops_with_the_time_and_keeps_complete_rows() {
    // A body rate far beyond what a 100 ms step can follow (within the
    // accepted 1e4 rad/s): RK4's stability limit is |h lambda| < 2.8, here
    // it is ~500, so the state overflows within a few samples.
    let dir = tempfile::tempdir().unwrap();
    let body =
        "duration = 5.0\ndt = 0.1\nfps = 10\n[initial]\nangular_velocity = [3e3, 5e3, 1e3]\n";
    std::fs::write(dir.path().join("blow.toml"), body).unwrap();
    let out = run_in(dir.path(), &["--scenario", "blow.toml", "--csv", "b.csv"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("non-finite at t = "), "{err}");
    let text = std::fs::read_to_string(dir.path().join("b.csv")).unwrap();
    assert!(text.ends_with('\n'));
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(!rows.is_empty() && rows.len() < 51, "{} rows", rows.len());
    for row in rows {
        let values: Vec<f64> = row.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(values.len(), 30);
        assert!(values.iter().all(|v| v.is_finite()), "{row}");
    }
}

/// `--every`, `--msaa` and `--start` are checked by the library's own
/// checks (which the Python package calls too), with exit code 2.
#[test]
fn every_msaa_and_start_are_refused_with_what_was_expected() {
    use quadframe::pipeline::FrameSelection;
    use quadframe::render::check_msaa;
    assert_eq!(FrameSelection::check_every(3), Ok(3));
    assert!(FrameSelection::check_every(0).is_err());
    assert_eq!(check_msaa(4), Ok(4));
    assert_eq!(FrameSelection::check_start(0.0, 2.0), Ok(0.0));
    assert_eq!(FrameSelection::check_start(2.0, 2.0), Ok(2.0));
    for outside in [-0.5, 2.5, f64::NAN] {
        assert!(
            FrameSelection::check_start(outside, 2.0).is_err(),
            "{outside}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    // spin runs 4 s.
    let out = run_in(
        dir.path(),
        &["--scenario", "spin", "--csv", "x.csv", "--start", "5"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--start: start must be from 0 s to the end of the run, 4 s; got 5"),
        "{}",
        stderr(&out)
    );
    for (flag, value, expected) in [
        ("--every", "0", "1 or more (1 draws every sample), not 0"),
        (
            "--every",
            "-1",
            "expected a whole number (no sign, no decimal point), not `-1`",
        ),
        ("--msaa", "2", "expected 1 or 4, not 2"),
        (
            "--msaa",
            "four",
            "expected a whole number (no sign, no decimal point), not `four`",
        ),
    ] {
        let out = run_in(
            dir.path(),
            &["--scenario", "spin", "--csv", "x.csv", flag, value],
        );
        assert_eq!(
            out.status.code(),
            Some(2),
            "{flag} {value}: {}",
            stderr(&out)
        );
        let message = stderr(&out);
        assert!(
            message.contains(&format!("invalid value '{value}' for '{flag} <N>'"))
                && message.contains(expected),
            "{message}"
        );
    }
    assert!(!dir.path().join("x.csv").exists());
}

#[test]
fn help_groups_the_flags_under_headings() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["--help"]);
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    let headings = [
        ("Scenario:", "--scenario"),
        ("Replay:", "--replay-map"),
        ("Simulation:", "--integrator"),
        ("Outputs:", "--csv"),
        ("Frames and video:", "--every"),
        ("Pictures:", "--msaa"),
        ("Still:", "--still-size"),
        ("Progress:", "--quiet"),
    ];
    let mut last = 0;
    for (heading, flag) in headings {
        let at = help
            .lines()
            .position(|l| l == heading)
            .unwrap_or_else(|| panic!("no heading {heading}:\n{help}"));
        assert!(at > last, "{heading} out of order");
        last = at;
        // The flag is listed under its heading, before the next one.
        let section: Vec<&str> = help
            .lines()
            .skip(at + 1)
            .take_while(|l| !l.is_empty())
            .collect();
        assert!(
            section
                .iter()
                .any(|l| l.trim_start().contains(&format!("{flag} "))
                    || l.trim_end().ends_with(flag)),
            "{flag} not under {heading}"
        );
    }
    // Defaults and units are still given.
    for text in [
        "[default: 1]",
        "[default: 1280x720]",
        "[default: 8.5cm]",
        "seconds",
    ] {
        assert!(help.contains(text), "{text}");
    }
}

#[test]
fn help_explains_every_flag_with_its_default() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["--help"]);
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    for flag in [
        "--scenario",
        "--csv",
        "--duration",
        "--dt",
        "--fps",
        "--integrator",
    ] {
        assert!(help.contains(flag), "{flag}");
    }
    assert!(help.contains("Default"));
}
