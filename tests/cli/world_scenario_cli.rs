//! The world's scenario format: `[[vehicle]]`, `[[load]]` and `[[cable]]`
//! tables read into the `WorldSpec` they mean, the built-in worlds, and
//! every bad world refused naming the file, line, column and field
//! (through the library's reader; through the real binary where a flag
//! or the exit code is checked).

use crate::common;

use common::{refused_parse, refused_scenario as refused, run_in, stderr};
use quadframe::scenario::{Overrides, Scenario};
use quadframe::sim::Integrator;
use quadframe::sim::cable::Cable;
use quadframe::sim::control::Reference;
use quadframe::sim::world::WorldSpec;

fn world(text: &str) -> WorldSpec {
    match Scenario::parse("w.toml", text, "w") {
        Ok(s) => s.world,
        Err(e) => panic!("{e}"),
    }
}

fn built_in(name: &str) -> WorldSpec {
    Scenario::load(name).unwrap().world
}

/// Two open-loop drones, `a` at the origin and `b` 1 m east, a load `p`
/// 0.5 m below `a` on a 0.5 m cable: `extra` is appended.
const TWO: &str = "duration = 0.5
[[vehicle]]
name = \"a\"
[[vehicle]]
name = \"b\"
[vehicle.initial]
position = [0.0, 1.0, 0.0]
[[load]]
name = \"p\"
mass = 0.01
position = [0.0, 0.0, 0.5]
";

const CABLE_AP: &str = "[[cable]]\nvehicle = \"a\"\nload = \"p\"\nlength = 0.5\n";

#[test]
fn a_single_vehicle_file_is_still_a_world_of_one_drone() {
    let s = Scenario::load("hover").unwrap();
    assert!(s.world.is_single());
    assert_eq!(s.world, WorldSpec::single("drone", s.spec()));
}

#[test]
fn a_world_of_one_vehicle_reads_as_the_single_form_does() {
    let single = "duration = 1.5\ndt = 0.002\n[vehicle]\nmass = 0.03\n[initial]\nposition = [0, 0, -1]\n\
        [controller]\ntype = \"geometric\"\nrate = 250\n[reference]\ntype = \"setpoint\"\nposition = [1, 0, -1]\n";
    let world_form = "duration = 1.5\ndt = 0.002\n[[vehicle]]\nname = \"drone\"\nmass = 0.03\n\
        [vehicle.initial]\nposition = [0, 0, -1]\n[vehicle.controller]\ntype = \"geometric\"\nrate = 250\n\
        [vehicle.reference]\ntype = \"setpoint\"\nposition = [1, 0, -1]\n";
    assert_eq!(world(world_form), world(single));
}

#[test]
fn the_slung_built_ins_hold_a_10_g_load_on_a_half_metre_cable() {
    for name in ["slung-hover", "slung-jerk", "slung-elastic"] {
        let w = built_in(name);
        assert_eq!(w.vehicles.len(), 1, "{name}");
        assert_eq!((w.loads.len(), w.cables.len()), (1, 1), "{name}");
        let (v, l, c) = (&w.vehicles[0], &w.loads[0], &w.cables[0]);
        assert!(v.controller.is_some(), "{name} holds a setpoint");
        assert_eq!((l.mass, c.length, c.vehicle, c.load), (0.010, 0.5, 0, 0));
        assert_eq!(c.name, "drone-load", "the default name");
        let r = l.position - v.initial.position;
        match name {
            "slung-hover" => {
                assert_eq!(c.law, Cable::Inextensible);
                assert!((r.norm() - 0.5).abs() < 1e-15, "taut: {}", r.norm());
                let off_vertical = r.x.atan2(r.z).to_degrees();
                assert!((off_vertical - 10.0).abs() < 1e-12, "{off_vertical}");
            }
            "slung-jerk" => {
                assert_eq!(c.law, Cable::Inextensible);
                assert!((r.norm() - 0.3).abs() < 1e-15 && r.z == 0.0, "beside: {r}");
            }
            _ => {
                assert_eq!(
                    c.law,
                    Cable::Elastic {
                        stiffness: 5.0,
                        damping: 0.02
                    }
                );
                assert!((r.norm() - 0.3).abs() < 1e-15, "beside: {r}");
            }
        }
    }
}

#[test]
fn the_pair_carries_one_load_on_two_taut_cables_flying_one_path() {
    let w = built_in("pair");
    assert_eq!(w.vehicles.len(), 2);
    assert_eq!(w.loads.len(), 1);
    let names: Vec<&str> = w.cables.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["west-load", "east-load"]);
    for c in &w.cables {
        assert_eq!((c.load, c.law), (0, Cable::Inextensible));
        let r = w.loads[0].position - w.vehicles[c.vehicle].initial.position;
        assert!((r.norm() - c.length).abs() < 1e-15, "taut: {}", r.norm());
    }
    // The two references are one path, offset east by 0.5 m.
    let at = |i: usize, t: f64| {
        let c = w.vehicles[i].controller.as_ref().unwrap();
        c.reference.at(t).position
    };
    for t in [0.0, 1.0, 2.5, 5.0, 6.0] {
        let d = at(1, t) - at(0, t);
        assert!(
            (d - nalgebra::Vector3::new(0.0, 0.5, 0.0)).norm() < 1e-12,
            "{t}: {d}"
        );
    }
    assert!((at(0, 6.0) - at(0, 0.0)).norm() > 1.5, "it flies a path");
}

#[test]
fn the_formation_flies_four_offset_copies_of_one_circle() {
    let w = built_in("formation");
    assert!(w.vehicles.len() >= 4);
    assert!(w.loads.is_empty() && w.cables.is_empty());
    let mut centres = Vec::new();
    for v in &w.vehicles {
        let c = v.controller.as_ref().expect("closed loop");
        match &c.reference {
            Reference::Circle {
                centre,
                radius,
                period,
                ..
            } => {
                assert_eq!((*radius, *period), (0.5, 4.0), "{}", v.name);
                centres.push(*centre);
            }
            other => panic!("{}: {other:?}", v.name),
        }
        // Each starts on its own circle, due north of its centre.
        let start = v.initial.position;
        let centre = centres.last().unwrap();
        assert_eq!([start.x - 0.5, start.y], *centre, "{}", v.name);
    }
    for (i, a) in centres.iter().enumerate() {
        for b in &centres[i + 1..] {
            assert!(((a[0] - b[0]).hypot(a[1] - b[1])) >= 1.5, "{a:?} {b:?}");
        }
    }
}

#[test]
fn the_world_built_ins_are_listed() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["--list-scenarios"]);
    assert!(out.status.success());
    let listed = String::from_utf8(out.stdout).unwrap();
    for name in [
        "slung-hover",
        "slung-jerk",
        "slung-elastic",
        "pair",
        "formation",
    ] {
        assert!(
            listed.lines().any(|l| l.starts_with(&format!("{name} "))),
            "{name} in {listed}"
        );
    }
}

#[test]
fn the_overrides_set_the_timing_every_vehicle_flies() {
    let o = Overrides {
        duration: Some(1.25),
        dt: Some(0.0005),
        fps: Some(40),
        integrator: Some(Integrator::LieEuler),
        allow_long_run: false,
    };
    let s = Scenario::load_with("formation", &o).unwrap();
    let t = &s.world.timing;
    assert_eq!(
        (t.duration, t.dt, t.fps, t.integrator),
        (1.25, 0.0005, 40, Integrator::LieEuler)
    );
}

#[test]
fn a_hanging_load_starts_at_rest_at_its_cable_length_below_its_first_vehicle() {
    let text = "duration = 0.5
[[vehicle]]
name = \"a\"
[vehicle.initial]
position = [1.0, 2.0, -3.0]
velocity = [0.5, 0.0, 0.0]
[[load]]
name = \"p\"
mass = 0.02
hanging = true
[[cable]]
vehicle = \"a\"
load = \"p\"
length = 0.7
name = \"rope\"
";
    let w = world(text);
    let l = &w.loads[0];
    assert_eq!(l.position, nalgebra::Vector3::new(1.0, 2.0, -3.0 + 0.7));
    assert_eq!(l.velocity, nalgebra::Vector3::new(0.5, 0.0, 0.0));
    assert_eq!(l.radius, quadframe::scenario::limits::DEFAULT_LOAD_RADIUS);
    assert_eq!(w.cables[0].name, "rope");
    assert_eq!(w.cables[0].law, Cable::Inextensible);
    // On an elastic cable it hangs at its static stretch, mL g / k.
    let elastic = world(&text.replace("length = 0.7", "length = 0.7\nstiffness = 2.0"));
    let below = elastic.loads[0].position.z - (-3.0);
    assert!((below - (0.7 + 0.02 * 9.81 / 2.0)).abs() < 1e-15, "{below}");
}

#[test]
fn a_load_hung_on_a_cable_too_soft_to_hold_it_is_refused_not_placed_at_infinity() {
    // Symptom (found in review): a hanging load on a cable of stiffness
    // 1e-300 N/m was placed at its static stretch, mL g / k = inf m below.
    // Cause: the placement was not checked against the position bound.
    let text = "duration = 0.5
[[vehicle]]
name = \"a\"
[[load]]
name = \"p\"
mass = 0.02
hanging = true
[[cable]]
vehicle = \"a\"
load = \"p\"
length = 0.7
stiffness = 1e-300
";
    refused_parse(text, &["bad.toml:7:11", "`load.hanging`", "1e6 m"]);
}

#[test]
fn a_cable_naming_a_body_that_is_not_there_is_refused_with_the_names_there_are() {
    let body = format!("{TWO}[[cable]]\nvehicle = \"c\"\nload = \"p\"\nlength = 0.5\n");
    refused_parse(
        &body,
        &["bad.toml:13:11", "`cable.vehicle`", "\"c\"", "\"a\", \"b\""],
    );
    let body = format!("{TWO}[[cable]]\nvehicle = \"a\"\nload = \"q\"\nlength = 0.5\n");
    refused_parse(&body, &["bad.toml:14:8", "`cable.load`", "\"q\"", "\"p\""]);
}

#[test]
fn duplicate_names_are_refused_at_the_second() {
    let body = TWO.replace("name = \"b\"", "name = \"a\"");
    refused_parse(
        &format!("{body}{CABLE_AP}"),
        &["bad.toml:5:8", "`vehicle.name`", "\"a\"", "line 3"],
    );
    // A load named as a vehicle.
    let body = TWO.replace("name = \"p\"", "name = \"b\"");
    refused_parse(&body, &["bad.toml:9:8", "`load.name`", "\"b\"", "line 5"]);
    // Two cables between the same bodies: refused for the pair, whatever
    // their names (a default-named second one is not told to take a name
    // of its own, only to be refused for the pair once named).
    let body = format!("{TWO}{CABLE_AP}{CABLE_AP}");
    let err = refused_parse(
        &body,
        &["bad.toml:18:8", "`cable.load`", "already joined", "line 12"],
    );
    assert!(!err.contains("of its own"), "{err}");
    let named = CABLE_AP.replace("length", "name = \"other\"\nlength");
    let body = format!("{TWO}{CABLE_AP}{named}");
    refused_parse(&body, &["`cable.load`", "already joined", "line 12"]);
    // Two cables of one name on different pairs.
    let first = CABLE_AP.replace("length", "name = \"x\"\nlength");
    let second = first.replace("vehicle = \"a\"", "vehicle = \"b\"");
    let body = format!("{TWO}{first}{second}");
    refused_parse(&body, &["`cable.name`", "\"x\"", "line 12"]);
}

#[test]
fn a_load_on_no_cable_is_refused() {
    refused_parse(TWO, &["bad.toml:9:8", "load \"p\" hangs from no cable"]);
}

#[test]
fn a_cable_out_of_its_bounds_is_refused() {
    let long = CABLE_AP.replace("0.5", "1e4");
    refused_parse(
        &format!("{TWO}{long}"),
        &["bad.toml:15:10", "`cable.length`", "1000 m"],
    );
    let short = CABLE_AP.replace("0.5", "1e-6");
    refused_parse(&format!("{TWO}{short}"), &["`cable.length`", "0.001 m"]);
    let stiff = CABLE_AP.replace("length = 0.5", "length = 0.5\nstiffness = 1e12");
    refused_parse(&format!("{TWO}{stiff}"), &["`cable.stiffness`", "1e9 N/m"]);
    let damped = CABLE_AP.replace("length = 0.5", "length = 0.5\nstiffness = 1\ndamping = -1");
    refused_parse(&format!("{TWO}{damped}"), &["`cable.damping`", "negative"]);
    let loose = CABLE_AP.replace("length = 0.5", "length = 0.5\ndamping = 0.1");
    refused_parse(
        &format!("{TWO}{loose}"),
        &[
            "bad.toml:16:11",
            "`cable.damping` goes with `cable.stiffness`",
        ],
    );
    let heavy = TWO.replace("mass = 0.01", "mass = 1e6");
    refused_parse(&format!("{heavy}{CABLE_AP}"), &["`load.mass`", "100000 kg"]);
    let big = TWO.replace("mass = 0.01", "mass = 0.01\nradius = 1e3");
    refused_parse(&format!("{big}{CABLE_AP}"), &["`load.radius`", "100 m"]);
}

#[test]
fn an_inextensible_cable_stretched_at_the_start_is_refused() {
    let body = format!("{TWO}{}", CABLE_AP.replace("0.5", "0.4"));
    refused_parse(
        &body,
        &[
            "bad.toml:15:10",
            "`cable.length`",
            "0.4 m long",
            "0.5 m apart",
            "stiffness",
        ],
    );
    // The same start on an elastic cable is a stretch, not an error.
    let elastic = CABLE_AP.replace("0.5", "0.4\nstiffness = 2");
    let w = world(&format!("{TWO}{elastic}"));
    assert!(matches!(w.cables[0].law, Cable::Elastic { .. }));
    // A load at its vehicle's centre gives the cable no direction.
    let at_centre = TWO.replace("position = [0.0, 0.0, 0.5]", "position = [0.0, 0.0, 0.0]");
    refused_parse(&format!("{at_centre}{CABLE_AP}"), &["no direction"]);
}

#[test]
fn an_elastic_cable_too_stiff_for_the_step_is_refused() {
    // k = 1e6 N/m between 27 g and 10 g moves at 1.2e4 rad/s: 12 rad in
    // a 1 ms step.
    let stiff = CABLE_AP.replace("length = 0.5", "length = 0.5\nstiffness = 1e6");
    let err = refused_parse(
        &format!("{TWO}{stiff}"),
        &["bad.toml:16:13", "`cable.stiffness`", "rad/s", "smaller dt"],
    );
    assert!(
        err.contains("11706 rad/s") && err.contains("11.48 rad a step"),
        "{err}"
    );
    // A smaller step takes it.
    let w = Scenario::parse_with(
        "w.toml",
        &format!("{TWO}{stiff}"),
        "w",
        &Overrides {
            dt: Some(2e-5),
            ..Overrides::default()
        },
    );
    assert!(w.is_ok(), "{:?}", w.err());
}

#[test]
fn too_many_bodies_or_cables_are_refused() {
    let mut many = String::from("duration = 0.1\n");
    for i in 0..257 {
        many.push_str(&format!("[[vehicle]]\nname = \"v{i}\"\n"));
    }
    refused_parse(&many, &["bad.toml:2:1", "`vehicle`", "257 entries", "256"]);
    // 17 loads on one vehicle: 17 cables in one rig.
    let mut rig = String::from("duration = 0.1\n[[vehicle]]\nname = \"a\"\n");
    for i in 0..17 {
        rig.push_str(&format!(
            "[[load]]\nname = \"p{i}\"\nmass = 1e-4\nhanging = true\n[[cable]]\nvehicle = \"a\"\nload = \"p{i}\"\nlength = 0.5\n"
        ));
    }
    refused_parse(&rig, &["`cable`", "\"a-p16\"", "16 cables"]);
}

#[test]
fn vehicles_in_other_gravities_are_refused() {
    let body = TWO.replace("name = \"b\"", "name = \"b\"\ngravity = 1.62");
    refused_parse(
        &format!("{body}{CABLE_AP}"),
        &[
            "bad.toml:6:11",
            "`vehicle.gravity`",
            "1.62",
            "9.81",
            "same gravity",
        ],
    );
}

#[test]
fn the_single_form_and_a_world_are_not_mixed() {
    // A top-level [initial] with [[vehicle]] tables.
    refused_parse(
        "duration = 1\n[initial]\nposition = [0, 0, -1]\n[[vehicle]]\nname = \"a\"\n",
        &[
            "bad.toml:2:1",
            "`initial`",
            "single-vehicle form",
            "[vehicle.initial]",
        ],
    );
    // Both a [vehicle] and [[vehicle]] tables, either way round.
    for body in [
        "duration = 1\n[vehicle]\nmass = 0.03\n[[vehicle]]\nname = \"a\"\n",
        "duration = 1\n[[vehicle]]\nname = \"a\"\n[vehicle]\nmass = 0.03\n",
    ] {
        refused_parse(body, &["bad.toml:4:", "`vehicle`", "not both"]);
    }
    // A sub-table under the single [vehicle].
    refused_parse(
        "duration = 1\n[vehicle]\nmass = 0.03\n[vehicle.initial]\nposition = [0, 0, -1]\n",
        &[
            "bad.toml:4:1",
            "`vehicle.initial`",
            "[[vehicle]]",
            "top-level `[initial]`",
        ],
    );
    refused_parse(
        "duration = 1\n[vehicle]\nname = \"x\"\n",
        &["bad.toml:3:8", "`vehicle.name`", "[[vehicle]]"],
    );
    // A load with the single form.
    refused_parse(
        "duration = 1\n[[load]]\nname = \"p\"\nmass = 0.01\nhanging = true\n",
        &["bad.toml:2:1", "`load`", "[[vehicle]]"],
    );
    // A [[vehicle]] needs a name.
    refused_parse(
        "duration = 1\n[[vehicle]]\nmass = 0.03\n",
        &["bad.toml:2:1", "`vehicle.name`"],
    );
}

#[test]
fn a_world_vehicles_own_fields_are_named_with_their_place() {
    let body = "duration = 1\n[[vehicle]]\nname = \"a\"\n[[vehicle]]\nname = \"b\"\n\
        [vehicle.initial]\nposition = [1e308, 0, 0]\n";
    refused_parse(
        body,
        &["bad.toml:7:12", "`vehicle.initial.position`", "1e6 m"],
    );
    // A type error from the TOML reader is named with its place too.
    let body = "duration = 1\n[[vehicle]]\nname = \"a\"\n[vehicle.initial]\nposition = [1, 2]\n";
    refused_parse(
        body,
        &["bad.toml:5:12", "`vehicle.initial.position`", "3 numbers"],
    );
    let body =
        "duration = 1\n[[vehicle]]\nname = \"a\"\n[vehicle.controller]\ntype = \"geometric\"\n";
    refused_parse(body, &["bad.toml:4:1", "vehicle \"a\"", "`[reference]`"]);
}

#[test]
fn a_load_gives_a_position_or_hangs() {
    let neither = TWO.replace("position = [0.0, 0.0, 0.5]\n", "");
    refused_parse(
        &format!("{neither}{CABLE_AP}"),
        &["bad.toml:9:8", "load \"p\"", "hanging = true"],
    );
    let both = TWO.replace("mass = 0.01", "mass = 0.01\nhanging = true");
    refused_parse(&format!("{both}{CABLE_AP}"), &["not both"]);
}

/// Two drones at 500 Hz (`rate` of the second given by `rate`) carrying
/// one load between them.
fn rig(rate: &str) -> String {
    format!(
        "duration = 1
integrator = \"rkmk4\"
[[vehicle]]
name = \"a\"
[vehicle.initial]
position = [0, -0.25, -1]
[vehicle.controller]
type = \"geometric\"
[vehicle.reference]
type = \"setpoint\"
position = [0, -0.25, -1]
[[vehicle]]
name = \"b\"
[vehicle.initial]
position = [0, 0.25, -1]
[vehicle.controller]
type = \"geometric\"
{rate}
[vehicle.reference]
type = \"setpoint\"
position = [0, 0.25, -1]
[[load]]
name = \"p\"
mass = 0.01
position = [0, 0, -0.6]
[[cable]]
vehicle = \"a\"
load = \"p\"
length = 0.5
[[cable]]
vehicle = \"b\"
load = \"p\"
length = 0.5
"
    )
}

#[test]
fn a_rig_the_physics_cannot_step_is_refused_at_the_field_that_makes_it() {
    // Rates of 500 and 200 Hz share a grid (the lcm with 60 fps, 3 kHz).
    let w = world(&rig("rate = 200"));
    assert_eq!(
        w.vehicles[1].controller.as_ref().unwrap().rate,
        quadframe::sim::control::ControlRate::Hz(200)
    );
    // 500 and 997 Hz at 60 fps need a 1.5 MHz grid.
    refused_parse(
        &rig("rate = 997"),
        &[
            "bad.toml:18:8",
            "`vehicle.controller.rate`",
            "1495500 Hz",
            "one rate",
        ],
    );
    // A rig flies rkmk4 only: the file's integrator, or the flag, is named.
    let lgvi = rig("").replace("\"rkmk4\"", "\"lgvi\"");
    refused_parse(&lgvi, &["bad.toml:2:14", "`integrator`", "rkmk4 only"]);
    refused(
        &rig(""),
        &["--integrator", "lie-euler"],
        &["--integrator", "rkmk4 only"],
    );
    // Vehicles in no cable may fly any integrator.
    assert!(
        Scenario::load_with(
            "formation",
            &Overrides {
                integrator: Some(Integrator::Lgvi),
                ..Overrides::default()
            }
        )
        .is_ok()
    );
}

#[test]
fn a_load_the_rotors_cannot_lift_is_refused() {
    let body = "duration = 1
[[vehicle]]
name = \"a\"
[vehicle.controller]
type = \"geometric\"
[vehicle.reference]
type = \"setpoint\"
position = [0, 0, -1]
[vehicle.initial]
position = [0, 0, -1]
[[load]]
name = \"p\"
mass = 0.2
hanging = true
[[cable]]
vehicle = \"a\"
load = \"p\"
length = 0.5
";
    refused_parse(body, &["bad.toml:4:1", "vehicle \"a\"", "1.962", "max_rpm"]);
}

#[test]
fn a_world_run_counts_body_steps() {
    // Three vehicles of 4.3e9 steps each: each within 1e10, not all.
    let mut body = String::from("duration = 86400\ndt = 2e-5\n");
    for name in ["a", "b", "c"] {
        body.push_str(&format!("[[vehicle]]\nname = \"{name}\"\n"));
    }
    refused_parse(
        &body,
        &[
            "bad.toml:2:6",
            "`dt`",
            "body-steps",
            "3 bodies",
            "--allow-long-run",
        ],
    );
    let o = Overrides {
        allow_long_run: true,
        ..Overrides::default()
    };
    assert!(Scenario::parse_with("w.toml", &body, "w", &o).is_ok());
    let two = body.replacen("[[vehicle]]\nname = \"c\"\n", "", 1);
    assert!(
        Scenario::parse("w.toml", &two, "w").is_ok(),
        "8.6e9 body-steps"
    );
}

#[test]
fn the_documented_world_example_is_slung_hovers_world() {
    // The `[[vehicle]]`/`[[load]]`/`[[cable]]` example of
    // docs/scenario-format.md, as a user would copy it.
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenario-format.md"),
    )
    .unwrap();
    let section = docs.split("## Worlds").nth(1).expect("the section");
    let block = section
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a toml block");
    let text = format!("duration = 6.0\n{block}");
    let documented = world(&text);
    let built = built_in("slung-hover");
    assert_eq!(documented.loads, built.loads);
    assert_eq!(documented.cables, built.cables);
    assert_eq!(documented.vehicles[0].initial, built.vehicles[0].initial);
}

#[test]
fn compare_integrators_on_a_world_is_refused_naming_the_flag() {
    // The comparison steps one drone alone; on a world it would quietly
    // compare the first vehicle without its cables.
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "--scenario",
            "pair",
            "--compare-integrators",
            "--plots",
            "figs",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(message.contains("--compare-integrators"), "{message}");
    assert!(message.contains("2 vehicle(s) and 1 load(s)"), "{message}");
    assert!(!dir.path().join("figs").exists());
}
