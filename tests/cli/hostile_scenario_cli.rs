//! Hostile scenario files, read through the library as the binary reads
//! them (through the binary where a flag is part of the case): the lift
//! of a load shared unevenly, two cables on one pair, a relaxed hover
//! with nothing to relax or past the rotors' bound, a duration that is
//! not a whole number of frames, a rotor failure after the run, a cable
//! too soft to hold its load. Every run of the binary is in its own
//! temporary folder.

use crate::common;

use common::{accepted, refused_parse, refused_scenario, run_in, stderr};

/// Two drones `a` and `b` carrying a 50 g load at the origin on cables
/// from `a_at` (length `a_length`) and `b_at` (`b_length`).
fn shared_load(a_at: [f64; 3], a_length: f64, b_at: [f64; 3], b_length: f64) -> String {
    let vehicle = |name: &str, at: [f64; 3]| {
        format!(
            "[[vehicle]]\nname = \"{name}\"\n[vehicle.initial]\nposition = {at:?}\n[vehicle.controller]\ntype = \"geometric\"\n[vehicle.reference]\ntype = \"setpoint\"\nposition = {at:?}\n"
        )
    };
    format!(
        "duration = 0.1\ndt = 0.001\n{}{}[[load]]\nname = \"load\"\nmass = 0.05\nposition = [0.0, 0.0, 0.0]\n[[cable]]\nvehicle = \"a\"\nload = \"load\"\nlength = {a_length:?}\n[[cable]]\nvehicle = \"b\"\nload = \"load\"\nlength = {b_length:?}\n",
        vehicle("a", a_at),
        vehicle("b", b_at),
    )
}

#[test]
fn a_load_hung_almost_under_one_drone_is_that_drones_to_lift() {
    // The lift check gave each of a load's cables an equal
    // share; a 50 g load on a cable 16 deg off the vertical under `a` and
    // one 53 deg off under `b` puts 0.855 of its weight on `a`
    // (W sin b / sin(a + b) = 0.4905 N 0.8 / 0.936 = 0.41923 N): with its
    // own weight 0.68 N against the 0.595 N `a`'s rotors give.
    let body = shared_load([0.0, -0.14, -0.48], 0.5, [0.0, 0.8, -0.6], 1.0);
    refused_parse(
        &body,
        &[
            "vehicle \"a\"",
            "0.419230769",
            "cables pull with",
            "max_rpm",
        ],
    );
    // Hung symmetrically, 30 deg each side, each takes W / (2 cos 30 deg).
    let half = 0.5 * 30f64.to_radians().sin();
    let drop = 0.5 * 30f64.to_radians().cos();
    let body = shared_load([0.0, -half, -drop], 0.5, [0.0, half, -drop], 0.5);
    accepted(&body);
}

/// One drone `d` on a setpoint and one 10 g load; `load` and `cables`
/// are the rest of the file.
fn drone_with(load: &str, cables: &str) -> String {
    format!(
        "duration = 0.1\n[[vehicle]]\nname = \"d\"\n[vehicle.initial]\nposition = [0.0, 0.0, -1.0]\n[vehicle.controller]\ntype = \"geometric\"\n[vehicle.reference]\ntype = \"setpoint\"\nposition = [0.0, 0.0, -1.0]\n[[load]]\nname = \"l\"\nmass = 0.01\n{load}{cables}"
    )
}

#[test]
fn a_second_cable_between_the_same_drone_and_load_is_refused_for_the_pair_not_its_name() {
    // A second default-named cable was told to take a `name`
    // of its own, and once named was refused for joining the same pair.
    let cable = "[[cable]]\nvehicle = \"d\"\nload = \"l\"\nlength = 0.5\n";
    let load = "position = [0.0, 0.0, -0.5]\n";
    for second in [cable.to_string(), format!("{cable}name = \"other\"\n")] {
        let body = drone_with(load, &format!("{cable}{second}"));
        let err = refused_parse(
            &body,
            &["two cables may not join the same vehicle and load"],
        );
        assert!(!err.contains("of its own"), "{err}");
    }
}

#[test]
fn a_relaxed_hover_without_gravity_or_past_the_rotor_bound_says_why() {
    // With gravity 0 the message was about a "maximum rotor
    // speed 0 rpm" nobody gave; with 1000 kg the rotors were set to
    // 4.0e6 rpm, past the 1e6 rpm bound every other rotor speed keeps.
    refused_parse(
        "duration = 1.0\n[vehicle]\ngravity = 0.0\n[relaxed_hover]\nlost_rotor = 2\n",
        &["bad.toml:4:", "`gravity` is 0", "no hover to relax"],
    );
    refused_parse(
        "duration = 1.0\n[vehicle]\nmass = 1000.0\n[relaxed_hover]\nlost_rotor = 2\n",
        &["bad.toml:4:", "1000 kg", "past the 1e6 rpm"],
    );
}

#[test]
fn a_duration_that_is_not_a_whole_number_of_frames_is_refused_with_the_nearest() {
    // `--duration 0.24 --fps 4` ran to the last whole frame,
    // t = 0, and exited 0 with nothing simulated.
    let err = refused_scenario(
        "duration = 1.0\n",
        &["--duration", "0.24", "--fps", "4", "--csv", "x.csv"],
        &[
            "--duration:",
            "0.96 output intervals",
            "end at 0 s",
            "give 0.25 s",
        ],
    );
    assert!(!err.contains("0 s or"), "{err}");
    refused_parse(
        "duration = 0.6\nfps = 4\n",
        &["bad.toml:1:", "give 0.5 s or 0.75 s"],
    );
    // A whole number of frames within roundoff runs: 0.1 s at 60 fps is
    // 6.000000000000001 intervals.
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["-s", "hover", "--duration", "0.1", "--csv", "h.csv", "-q"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let rows = std::fs::read_to_string(dir.path().join("h.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 7);
}

#[test]
fn a_rotor_failure_after_the_run_ends_is_refused() {
    // A `[[rotor_failure]]` at t = 100 in a 1 s run was
    // accepted with no note: a failure that never happens.
    refused_parse(
        "duration = 1.0\n[rotors]\nrpm = [14000, 14000, 14000, 14000]\n[[rotor_failure]]\nt = 100.0\nrotor = 1\nefficiency = 0.0\n",
        &[
            "bad.toml:5:",
            "`rotor_failure.t` of entry 1 is 100 s",
            "run ends at 1 s",
            "never happen",
        ],
    );
}

#[test]
fn a_hanging_load_on_a_cable_too_soft_to_hold_it_names_a_finite_place() {
    // `stiffness = 5e-324` made the static stretch mL g / k
    // infinite and the load's place `e3 * inf`: "at [NaN, NaN, inf] m".
    let body = drone_with(
        "hanging = true\n",
        "[[cable]]\nvehicle = \"d\"\nload = \"l\"\nlength = 0.5\nstiffness = 5e-324\n",
    );
    let err = refused_parse(&body, &["`load.hanging`", "cable.stiffness"]);
    assert!(!err.contains("NaN"), "{err}");
}
