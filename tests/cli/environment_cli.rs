//! The environment's tables: each bad value refused at its
//! file:line:column, naming its field (through the library's reader, and
//! one through the real binary for its exit code);
//! a world sharing its ground; and, through `--csv`, each table's effect
//! on a short run.

use crate::common;

use common::{refused_parse, refused_scenario as refused, run_in, stderr};
use quadframe::scenario::Scenario;

#[test]
fn every_bad_environment_value_is_refused_at_its_line_naming_its_field() {
    let cases: &[(&str, &str)] = &[
        (
            "[ground]\nheight = inf\n",
            "bad.toml:3:10: `ground.height` must be a finite number",
        ),
        (
            "[ground]\nheight = 0.5\ndamping = -1\n",
            "bad.toml:4:11: `ground.damping` must not be negative",
        ),
        (
            "[ground]\nheight = 0.5\nfriction = 11\n",
            "bad.toml:4:12: `ground.friction` is 11",
        ),
        (
            "[ground]\nheight = 0.5\nslip_speed = 0\n",
            "bad.toml:4:14: `ground.slip_speed`",
        ),
        (
            "[ground]\nheight = 0.5\nstiffness = 1e8\n",
            "bad.toml:4:13: `ground.stiffness`: the contact",
        ),
        (
            "[ground]\nheight = 0.5\nsoftness = 1\n",
            "bad.toml:4:1: `ground.softness`: unknown field",
        ),
        (
            "[initial]\nposition = [0, 0, 1]\n[ground]\nheight = 0.5\n",
            "bad.toml:5:10: `ground.height`: the vehicle starts in the ground",
        ),
        (
            "[ground_effect]\nmodel = \"gym\"\n",
            "bad.toml:2:1: `ground_effect` needs a `[ground]`",
        ),
        (
            "[ground]\nheight = 0.5\n[ground_effect]\nmodel = \"image\"\n",
            "bad.toml:5:9: `ground_effect.model`: unknown model",
        ),
        (
            "[ground]\nheight = 0.5\n[ground_effect]\ncoefficient = 0\n",
            "bad.toml:5:15: `ground_effect.coefficient` must be greater than zero",
        ),
        (
            "[ground]\nheight = 0.5\n[ground_effect]\nrotor_radius = 1e3\n",
            "bad.toml:5:16: `ground_effect.rotor_radius` is 1000 m",
        ),
        (
            "[drag]\nrotor_inplane = 1\n",
            "bad.toml:3:17: `drag.rotor_inplane` is 1 N s/(m rad)",
        ),
        (
            "[drag]\nbody_quadratic = [0, 0]\n",
            "bad.toml:3:18: `drag.body_quadratic`: expected an array of 3 numbers",
        ),
        ("[drag]\nrotor = \"yes\"\n", "bad.toml:3:9: `drag.rotor`"),
        (
            "[wind]\nvelocity = [0, 0, -400]\n",
            "bad.toml:3:12: `wind.velocity` entry 3 is -400 m/s",
        ),
        (
            "[wind]\nvelocity = [1, 0, 0]\n[[wind.point]]\nt = 0\nvelocity = [0, 0, 0]\n",
            "bad.toml:3:12: give either `wind.velocity`",
        ),
        (
            "[[wind.point]]\nt = 2\nvelocity = [0, 0, 0]\n[[wind.point]]\nt = 1\nvelocity = [0, 0, 0]\n",
            "bad.toml:6:5: `wind.point.t` of entry 2 is 1 s, not after",
        ),
        (
            "[wind]\nvelocity = [2, 0, 0]\n[wind.turbulence]\nw20 = -1\n",
            "bad.toml:5:7: `wind.turbulence.w20` must not be negative",
        ),
        (
            "[wind]\nvelocity = [2, 0, 0]\n[wind.turbulence]\nw20 = 5\nscale_lengths = [1, 1, 1]\n",
            "bad.toml:5:7: give either `wind.turbulence.w20`",
        ),
        (
            "[wind.turbulence]\nscale_lengths = [10, 10, 10]\nintensities = [1, 1, 1]\n",
            "bad.toml:2:1: `wind.turbulence.airspeed`",
        ),
        (
            "[wind.turbulence]\nw20 = 5\nairspeed = 0\n",
            "bad.toml:4:12: `wind.turbulence.airspeed` must be greater than zero",
        ),
        (
            "[wind]\nvelocity = [2, 0, 0]\n[wind.turbulence]\nw20 = 5\nseed = -3\n",
            "bad.toml:6:8: `wind.turbulence.seed` must not be negative",
        ),
        (
            "[[rotor_failure]]\nt = 0.5\nrotor = 5\nefficiency = 0\n",
            "bad.toml:4:9: `rotor_failure.rotor` is 5",
        ),
        (
            "[[rotor_failure]]\nt = 0.5\nrotor = 2\nefficiency = -0.1\n",
            "bad.toml:5:14: `rotor_failure.efficiency` must not be negative",
        ),
        (
            "[[rotor_failure]]\nt = 0.5\nefficiency = [1, 1, 2, 1]\n",
            "bad.toml:4:14: `rotor_failure.efficiency` rotor 3 is 2",
        ),
        (
            "[[rotor_failure]]\nt = 0.5\nrotor = 2\nefficiency = 0\n[[rotor_failure]]\nt = 0.5\nrotor = 3\nefficiency = 0\n",
            "bad.toml:7:5: `rotor_failure.t` of entry 2",
        ),
        (
            "[[rotor_failure]]\nt = 1e9\nrotor = 2\nefficiency = 0\n",
            "bad.toml:3:5: `rotor_failure.t` is 1e9 s",
        ),
        (
            "[[rotor_failure]]\nrotor = 2\nefficiency = 0\n",
            "missing field `t`",
        ),
    ];
    for (body, needle) in cases {
        refused_parse(&format!("duration = 0.5\n{body}"), &[needle]);
    }
    // The binary refuses them with exit 2 and writes nothing.
    let (body, needle) = cases[0];
    refused(
        &format!("duration = 0.5\n{body}"),
        &["--csv", "out.csv"],
        &[needle],
    );
}

#[test]
fn a_world_has_one_ground_and_wind_and_its_vehicles_their_own_drag() {
    let body = "duration = 0.5\n\
        [ground]\nheight = 0.5\n\
        [wind]\nvelocity = [1, 0, 0]\n\
        [[vehicle]]\nname = \"a\"\n[vehicle.drag]\nrotor = true\n\
        [[vehicle]]\nname = \"b\"\n[vehicle.initial]\nposition = [1, 0, 0]\n";
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("w.toml"), body).unwrap();
    let s = Scenario::load(dir.path().join("w.toml").to_str().unwrap()).unwrap();
    let [a, b] = [0, 1].map(|i| &s.world.vehicles[i]);
    assert_eq!(s.world.ground.unwrap().height, 0.5);
    assert!(a.drag.is_some() && b.drag.is_none());
    let out = run_in(
        dir.path(),
        &["-q", "--scenario", "w.toml", "--csv", "w.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // A vehicle's own ground is refused: the ground is the world's.
    let own = "duration = 0.5\n[[vehicle]]\nname = \"a\"\n[vehicle.ground]\nheight = 1\n";
    refused_parse(
        own,
        &["bad.toml:4:1: vehicle \"a\": `vehicle.ground`: the ground is the world's"],
    );
}

/// The rows of `--csv` of a run of `body` (a scenario file's text), each
/// a map from column name to value.
fn csv_rows(body: &str) -> Vec<std::collections::HashMap<String, f64>> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), body).unwrap();
    let out = run_in(
        dir.path(),
        &["-q", "--scenario", "s.toml", "--csv", "s.csv"],
    );
    assert!(out.status.success(), "{body}\n{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let cells = l.split(',').map(|c| c.parse().unwrap_or(f64::NAN));
            header.iter().cloned().zip(cells).collect()
        })
        .collect()
}

/// The Crazyflie's weight over its contact stiffness, m: how far one
/// point sinks carrying it all.
const SINK: f64 = 0.027 * 9.81 / 662.175;

#[test]
fn a_dropped_drone_lands_on_the_ground_and_rests_there_where_without_it_it_falls_on() {
    let drop = "duration = 1.5\n[initial]\nvelocity = [0.3, 0, 0]\neuler_deg = [6, 4, 0]\n";
    let rows = csv_rows(&format!("{drop}[ground]\nheight = 0.5\n"));
    // The impact at 3.1 m/s pushes it in by some millimetres, never more
    // than a centimetre (five points of 662 N/m under 27 g).
    let deepest = rows.iter().map(|r| r["z"]).fold(f64::MIN, f64::max);
    assert!(deepest < 0.5 + 0.01, "{deepest}");
    // At rest, level on its arms: each of the five points carries a fifth.
    let last = rows.last().unwrap();
    assert!(
        (last["z"] - (0.5 + SINK / 5.0)).abs() < 1e-6,
        "{}",
        last["z"]
    );
    assert!((last["r33"] - 1.0).abs() < 1e-9, "{}", last["r33"]);
    for v in ["vx", "vy", "vz", "wx", "wy", "wz"] {
        assert!(last[v].abs() < 1e-6, "{v} = {}", last[v]);
    }
    let free = csv_rows(drop);
    assert!(
        free.last().unwrap()["z"] > 5.0,
        "without a ground it falls on"
    );
}

#[test]
fn a_rotor_failure_changes_the_run_from_its_time_on_and_not_before() {
    let hover = "duration = 1.0\n[initial]\nposition = [0, 0, -2]\n[rotors]\nrpm = [14479.933772180571, 14479.933772180571, 14479.933772180571, 14479.933772180571]\n";
    let healthy = csv_rows(hover);
    let failed = csv_rows(&format!(
        "{hover}[[rotor_failure]]\nt = 0.5\nrotor = 2\nefficiency = 0.0\n"
    ));
    assert_eq!(healthy.len(), failed.len());
    for (h, f) in healthy.iter().zip(&failed) {
        let same = ["z", "wx", "wy", "wz"].iter().all(|c| h[*c] == f[*c]);
        match h["t"] <= 0.5 {
            true => assert!(same, "t = {}: differs before the failure", h["t"]),
            false => assert!(!same, "t = {}: no effect after it", h["t"]),
        }
    }
    // It falls: the thrust left is 3/4 of the weight.
    assert!(failed.last().unwrap()["z"] > -1.9);
}

#[test]
fn near_the_ground_the_gym_ground_effect_holds_slow_rotors_at_their_equilibrium() {
    // Rotors at 0.95 of hover speed: h* = (r/4) sqrt(C / (m g / (4 kF w^2) - 1)).
    let w = 0.95 * 14479.933772180571;
    let (r, c): (f64, f64) = (0.0231, 11.37);
    let q = 0.027 * 9.81 / (4.0 * 3.1582e-10 * w * w);
    let h_star = r / 4.0 * (c / (q - 1.0)).sqrt();
    assert!((h_star - 0.0593).abs() < 1e-4);
    let body = format!(
        "duration = 6.0\n[rotors]\nrpm = [{w}, {w}, {w}, {w}]\n[ground]\nheight = 0.1\n\
         [ground_effect]\n[drag]\nbody_linear = [0.1, 0.1, 0.1]\n"
    );
    let last = csv_rows(&body).last().unwrap().clone();
    let height = 0.1 - last["z"];
    assert!((height - h_star).abs() < 1e-6, "{height} against {h_star}");
}

#[test]
fn linear_drag_gives_the_exact_exponential_approach_to_terminal_speed() {
    // m v' = m g - k v: v = (m g / k) (1 - exp(-k t / m)).
    let (m, g, k) = (0.027, 9.81, 0.1);
    let rows = csv_rows("duration = 1.0\n[drag]\nbody_linear = [0.1, 0.1, 0.1]\n");
    for r in &rows {
        let exact = m * g / k * (1.0 - (-k * r["t"] / m).exp());
        assert!(
            (r["vz"] - exact).abs() < 1e-9,
            "t = {}: {} against {exact}",
            r["t"],
            r["vz"]
        );
    }
}

#[test]
fn wind_drags_a_body_at_rest_up_to_its_own_speed() {
    // Gravity off, linear drag relative to the air: v = w (1 - exp(-k t / m)).
    let (m, k, w) = (0.027, 0.1, 2.0);
    let rows = csv_rows(
        "duration = 1.0\n[vehicle]\ngravity = 0\n[drag]\nbody_linear = [0.1, 0.1, 0.1]\n\
         [wind]\nvelocity = [0, 2, 0]\n",
    );
    for r in &rows {
        let exact = w * (1.0 - (-k * r["t"] / m).exp());
        assert!(
            (r["vy"] - exact).abs() < 1e-9,
            "t = {}: {} against {exact}",
            r["t"],
            r["vy"]
        );
        assert_eq!((r["vx"], r["vz"]), (0.0, 0.0));
    }
}

#[test]
fn turbulence_repeats_with_its_seed_and_differs_with_another() {
    let gust = |seed: u64| {
        csv_rows(&format!(
            "duration = 1.0\n[initial]\nposition = [0, 0, -1]\n[rotors]\n\
             rpm = [14479.933772180571, 14479.933772180571, 14479.933772180571, 14479.933772180571]\n\
             [drag]\nrotor = true\n[wind]\nvelocity = [3, 0, 0]\n\
             [wind.turbulence]\nw20 = 7.7\nseed = {seed}\n"
        ))
    };
    let (a, b, c) = (gust(1), gust(1), gust(2));
    let column = |rows: &[std::collections::HashMap<String, f64>]| -> Vec<u64> {
        rows.iter().map(|r| r["vy"].to_bits()).collect()
    };
    assert_eq!(column(&a), column(&b));
    assert_ne!(column(&a), column(&c));
    // The gusts push across the mean wind too.
    assert!(a.last().unwrap()["vy"].abs() > 1e-6);
}

#[test]
fn a_world_of_two_drones_dropped_on_its_ground_both_come_to_rest_on_it() {
    let body = "duration = 1.5\n[ground]\nheight = 0.5\n\
        [[vehicle]]\nname = \"a\"\n\
        [[vehicle]]\nname = \"b\"\n[vehicle.initial]\nposition = [1, 0, -0.5]\n";
    let rows = csv_rows(body);
    let end = rows.last().unwrap()["t"];
    let last: Vec<_> = rows.iter().filter(|r| r["t"] == end).collect();
    assert_eq!(last.len(), 2, "one row per vehicle at the end");
    for r in last {
        assert!((r["z"] - (0.5 + SINK / 5.0)).abs() < 1e-6, "{}", r["z"]);
    }
}

#[test]
fn a_slung_load_in_a_wind_over_the_ground_leans_at_atan_of_its_drag_over_its_weight() {
    // A drone carrying a load by cable flies its [ground], [drag] and
    // [wind] (tests/data/slung-wind.toml): the load, taking its vehicle's
    // body drag, hangs downwind at atan(F / (mL g)) from vertical, F =
    // (c_lin + c_quad |w|) |w| (the CSV's six significant digits bound
    // the angle to ~1e-5 rad).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/slung-wind.toml");
    let rows = csv_rows(&std::fs::read_to_string(path).unwrap());
    // The last sample's rows: the vehicle, the load, the cable.
    let [drone, load, _cable] = &rows[rows.len() - 3..] else {
        panic!("a row per body and cable")
    };
    let angle = (load["x"] - drone["x"]).atan2(load["z"] - drone["z"]);
    let exact = ((0.005_f64 + 0.002 * 3.0) * 3.0 / (0.010 * 9.81)).atan();
    assert!((angle - exact).abs() < 1e-4, "{angle} {exact}");
    assert!(drone["x"] > 0.1, "the drone's own drag moves it downwind");
}

/// The `--csv` rows of the built-in scenario `name`.
fn built_in_rows(name: &str) -> Vec<std::collections::HashMap<String, f64>> {
    let text = quadframe::scenario::BUILT_IN
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1;
    csv_rows(text)
}

#[test]
fn the_new_built_ins_show_what_their_descriptions_say() {
    // land: at rest, level, on the ground z = 0.
    let last = built_in_rows("land").last().unwrap().clone();
    assert!((last["z"] - SINK / 5.0).abs() < 1e-6 && (last["r33"] - 1.0).abs() < 1e-9);
    // ground-effect: settled at the gym equilibrium, 59.245 mm up.
    let last = built_in_rows("ground-effect").last().unwrap().clone();
    assert!(
        (-last["z"] - 0.059_245_247_533).abs() < 1e-8,
        "{}",
        last["z"]
    );
    // rotor-out: healthy hover until 0.25 s, then down onto the ground, upside down.
    let rows = built_in_rows("rotor-out");
    assert!(
        rows.iter()
            .filter(|r| r["t"] <= 0.25)
            .all(|r| r["z"] == -2.0)
    );
    let last = rows.last().unwrap();
    assert!(last["z"].abs() < 1e-3 && last["r33"] < -0.99, "{last:?}");
    // gust: held within half a metre of its setpoint, knocked about.
    let rows = built_in_rows("gust");
    let off = |r: &std::collections::HashMap<String, f64>| {
        (r["x"].powi(2) + r["y"].powi(2) + (r["z"] + 1.0).powi(2)).sqrt()
    };
    assert!(rows.iter().all(|r| off(r) < 0.5));
    assert!(
        rows.iter().any(|r| r["vy"].abs() > 0.01),
        "gusts across the wind"
    );
}

#[test]
fn a_relaxed_hover_started_in_the_ground_or_with_its_own_failures_is_refused() {
    // Symptom: a relaxed hover inside the ground ran. Cause: the start was
    // checked against the ground before `[relaxed_hover]` set it.
    let inside = "duration = 0.5\n[relaxed_hover]\nlost_rotor = 2\nposition = [0, 0, 1]\n\
        [ground]\nheight = 0.5\n";
    refused_parse(
        inside,
        &["bad.toml:6:10: `ground.height`: the vehicle starts in the ground"],
    );
    // Symptom: a [[rotor_failure]] beside a relaxed hover was silently
    // dropped. Cause: the relaxed hover sets the rotors' health itself.
    let both = "duration = 0.5\n[relaxed_hover]\nlost_rotor = 2\n\
        [[rotor_failure]]\nt = 0\nrotor = 1\nefficiency = 0\n";
    refused_parse(
        both,
        &["bad.toml:4:1: `rotor_failure`: `[relaxed_hover]` (line 2)"],
    );
}
