//! The environment's tables (issue 12) through the real binary: each bad
//! value refused with exit 2 at its file:line:column, naming its field;
//! a world sharing its ground; and, through `--csv`, each table's effect
//! on a short run.

mod common;

use common::{refused_scenario as refused, run_in, stderr};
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
        refused(
            &format!("duration = 0.5\n{body}"),
            &["--csv", "out.csv"],
            &[needle],
        );
    }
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
    let [a, b] = [0, 1].map(|i| &s.world.vehicles[i].run.environment);
    assert_eq!(a.ground.unwrap().height, 0.5);
    assert_eq!((a.ground, &a.wind), (b.ground, &b.wind));
    assert!(a.drag.is_some() && b.drag.is_none());
    let out = run_in(
        dir.path(),
        &["-q", "--scenario", "w.toml", "--csv", "w.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // A vehicle's own ground is refused: the ground is the world's.
    let own = "duration = 0.5\n[[vehicle]]\nname = \"a\"\n[vehicle.ground]\nheight = 1\n";
    refused(
        own,
        &[],
        &["bad.toml:4:1: vehicle \"a\": `vehicle.ground`: the ground is the world's"],
    );
}
