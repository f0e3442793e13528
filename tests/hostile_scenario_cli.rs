//! Hostile scenario files through the real binary (issue 21, the
//! smaller items): the lift of a load shared unevenly, two cables on one
//! pair, a relaxed hover with nothing to relax or past the rotors' bound,
//! a duration that is not a whole number of frames, a rotor failure after
//! the run, a cable too soft to hold its load. Every run is in its own
//! temporary folder.

mod common;

use common::{refused_scenario, run_in, stderr};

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
    // Issue 21 #4: the lift check gave each of a load's cables an equal
    // share; a 50 g load on a cable 16 deg off the vertical under `a` and
    // one 53 deg off under `b` puts 0.855 of its weight on `a`
    // (W sin b / sin(a + b) = 0.4905 N 0.8 / 0.936 = 0.41923 N): with its
    // own weight 0.68 N against the 0.595 N `a`'s rotors give.
    let body = shared_load([0.0, -0.14, -0.48], 0.5, [0.0, 0.8, -0.6], 1.0);
    refused_scenario(
        &body,
        &["--csv", "x.csv"],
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
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ok.toml"), body).unwrap();
    let out = run_in(dir.path(), &["-s", "ok.toml", "--csv", "x.csv", "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}
