//! Unit tests of `environment.rs`: each table read into the run's
//! `Environment`, with its defaults, and what is refused.

use crate::scenario::{Scenario, ScenarioError};
use crate::sim::environment::contact::GroundContact;
use crate::sim::environment::drag::Drag;
use crate::sim::environment::ground_effect::GroundEffect;
use crate::sim::environment::wind::{DrydenParams, MeanWind};
use crate::sim::environment::{Environment, Ground};

fn read(body: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse("t.toml", &format!("duration = 1.0\n{body}"), "t")
}

fn environment(body: &str) -> Environment {
    read(body).unwrap().spec().environment.clone()
}

fn refused(body: &str) -> String {
    read(body).expect_err(body).to_string()
}

#[test]
fn a_file_without_the_tables_has_the_environment_off() {
    assert!(environment("").is_off());
}

#[test]
fn the_ground_takes_the_crazyflie_contact_by_default() {
    let e = environment("[ground]\nheight = 0.5\n");
    assert_eq!(
        e.ground,
        Some(Ground {
            height: 0.5,
            contact: GroundContact::CRAZYFLIE
        })
    );
    let e = environment("[ground]\nheight = 1\nstiffness = 100\nfriction = 0\n");
    let c = e.ground.unwrap().contact;
    assert_eq!((c.stiffness, c.friction), (100.0, 0.0));
    assert_eq!(c.damping, GroundContact::CRAZYFLIE.damping);
}

#[test]
fn ground_effect_defaults_to_the_gym_law_of_the_crazyflie() {
    let e = environment("[ground]\nheight = 0.5\n[ground_effect]\n");
    assert_eq!(e.ground_effect, Some(GroundEffect::gym_crazyflie()));
    let e = environment("[ground]\nheight = 0.5\n[ground_effect]\nmodel = \"cheeseman-bennett\"\n");
    assert_eq!(
        e.ground_effect,
        Some(GroundEffect::cheeseman_bennett_crazyflie())
    );
}

#[test]
fn drag_rotor_true_is_rotorpy_and_body_drag_is_per_axis() {
    let e = environment("[drag]\nrotor = true\n");
    assert_eq!(e.drag, Some(Drag::CRAZYFLIE_ROTORS));
    let e = environment("[drag]\nbody_linear = [0.1, 0.2, 0.3]\nbody_quadratic = [0, 0, 1]\n");
    let d = e.drag.unwrap();
    assert_eq!((d.rotor_inplane, d.rotor_axial), (0.0, 0.0));
    assert_eq!(d.body_linear, [0.1, 0.2, 0.3]);
    assert_eq!(d.body_quadratic, [0.0, 0.0, 1.0]);
}

#[test]
fn wind_is_constant_or_a_schedule_and_turbulence_repeats_its_seed() {
    let e = environment("[wind]\nvelocity = [1, 2, 0]\n");
    let w = e.wind.unwrap();
    assert_eq!(
        w.mean,
        MeanWind::Constant(nalgebra::Vector3::new(1.0, 2.0, 0.0))
    );
    assert_eq!(w.turbulence, None);
    let e = environment(
        "[[wind.point]]\nt = 0\nvelocity = [0, 0, 0]\n[[wind.point]]\nt = 1\nvelocity = [2, 0, 0]\n",
    );
    assert_eq!(
        e.wind.unwrap().mean.at(0.5),
        nalgebra::Vector3::new(1.0, 0.0, 0.0)
    );
    let e = environment(
        "[initial]\nposition = [0, 0, -10]\n[wind]\nvelocity = [3, 0, 0]\n[wind.turbulence]\nw20 = 7.5\nseed = 42\n",
    );
    let t = e.wind.unwrap().turbulence.unwrap();
    assert_eq!(t.params, DrydenParams::low_altitude(10.0, 7.5));
    assert_eq!((t.airspeed, t.seed), (3.0, 42));
}

#[test]
fn a_rotor_failure_keeps_the_other_rotors_as_they_were() {
    let e = environment(
        "[[rotor_failure]]\nt = 0.5\nrotor = 2\nefficiency = 0.0\n[[rotor_failure]]\nt = 0.7\nrotor = 3\nefficiency = 0.5\n",
    );
    let h = e.health.unwrap();
    assert_eq!(h.efficiency_at(0.4), [1.0; 4]);
    assert_eq!(h.efficiency_at(0.5), [1.0, 0.0, 1.0, 1.0]);
    assert_eq!(h.efficiency_at(0.9), [1.0, 0.0, 0.5, 1.0]);
    let e = environment("[[rotor_failure]]\nt = 0\nefficiency = [1, 0.25, 1, 0]\n");
    assert_eq!(e.health.unwrap().efficiency_at(0.0), [1.0, 0.25, 1.0, 0.0]);
}

#[test]
fn a_world_shares_its_ground_and_a_vehicle_may_replace_the_drag() {
    let s = read(
        "[ground]\nheight = 0.5\n[drag]\nrotor = true\n\
         [[vehicle]]\nname = \"a\"\n[vehicle.drag]\nbody_linear = [1, 1, 1]\n\
         [[vehicle]]\nname = \"b\"\n[vehicle.initial]\nposition = [1, 0, 0]\n",
    )
    .unwrap();
    let (a, b) = (&s.world.vehicles[0], &s.world.vehicles[1]);
    assert_eq!(s.world.ground.unwrap().height, 0.5);
    assert_eq!(a.drag.unwrap().body_linear, [1.0; 3]);
    assert_eq!(a.drag.unwrap().rotor_inplane, 0.0);
    assert_eq!(b.drag, Some(Drag::CRAZYFLIE_ROTORS));
}

#[test]
fn bad_tables_are_refused_at_their_line_naming_the_field() {
    let cases: &[(&str, &str)] = &[
        ("[ground]\nheight = nan\n", "t.toml:3:10: `ground.height`"),
        ("[ground]\nstiffness = 1\n", "missing field `height`"),
        (
            "[ground]\nheight = 1\nstiffness = -1\n",
            "`ground.stiffness` must be greater than zero",
        ),
        (
            "[ground]\nheight = 1\nstiffness = 1e9\n",
            "t.toml:4:13: `ground.stiffness`: the contact",
        ),
        (
            "[ground]\nheight = -0.1\n",
            "`ground.height`: the vehicle starts in the ground",
        ),
        ("[ground_effect]\n", "`ground_effect` needs a `[ground]`"),
        (
            "[ground]\nheight = 1\n[ground_effect]\nmodel = \"x\"\n",
            "unknown model \"x\"",
        ),
        (
            "[ground]\nheight = 1\n[ground_effect]\nmodel = \"cheeseman-bennett\"\nclip_height = 0.001\n",
            "`ground_effect.clip_height`",
        ),
        ("[drag]\nrotor = true\nrotor_axial = 1e-7\n", "not both"),
        (
            "[drag]\nbody_linear = [1, -1, 1]\n",
            "`drag.body_linear` axis 2 must not be negative",
        ),
        (
            "[wind]\nvelocity = [1e3, 0, 0]\n",
            "`wind.velocity` entry 1 is 1000 m/s",
        ),
        (
            "[wind]\n[[wind.point]]\nt = 1\nvelocity = [0,0,0]\n[[wind.point]]\nt = 1\nvelocity = [0,0,0]\n",
            "not after the previous",
        ),
        ("[wind.turbulence]\nseed = 1\n", "give `w20`"),
        ("[wind.turbulence]\nw20 = 5\n", "`wind.turbulence.airspeed`"),
        (
            "[wind]\nvelocity = [1,0,0]\n[wind.turbulence]\nw20 = 5\nseed = -1\n",
            "`wind.turbulence.seed` must not be negative",
        ),
        (
            "[wind]\nvelocity = [1,0,0]\n[wind.turbulence]\nw20 = 5\nseed = 1.5\n",
            "expected a whole number",
        ),
        (
            "[[rotor_failure]]\nt = 0\nrotor = 0\nefficiency = 0\n",
            "expected a rotor number, 1 to 4",
        ),
        (
            "[[rotor_failure]]\nt = 0\nrotor = 1\nefficiency = 1.5\n",
            "`rotor_failure.efficiency` is 1.5",
        ),
        (
            "[[rotor_failure]]\nt = 0\nefficiency = 0\n",
            "needs the `rotor`",
        ),
        (
            "[[rotor_failure]]\nt = 0\nefficiency = [1, 1, 1]\n",
            "array of 4 numbers",
        ),
        (
            "[[rotor_failure]]\nt = -1\nrotor = 1\nefficiency = 0\n",
            "`rotor_failure.t` must not be negative",
        ),
        (
            "[vehicle]\n[vehicle.drag]\nrotor = true\n",
            "`vehicle.drag`",
        ),
        (
            "[[vehicle]]\nname = \"a\"\n[vehicle.ground]\nheight = 1\n",
            "`vehicle.ground`: the ground is the world's",
        ),
        (
            "[[vehicle]]\nname = \"a\"\n[vehicle.drag]\nbody_linear = [nan, 0, 0]\n",
            "vehicle.drag.body_linear",
        ),
    ];
    for (body, needle) in cases {
        let m = refused(body);
        assert!(m.contains(needle), "{body}\nexpected `{needle}` in: {m}");
        assert!(m.starts_with("t.toml:"), "{m}");
    }
}
