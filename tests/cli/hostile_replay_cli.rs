//! Hostile input on the replay through the real binary: the
//! round trip of quadframe's own CSV with every column it has (the
//! reference of a closed-loop run, the environment's groups), the
//! refusal of a world's long-form CSV, and a mapping file's message cut
//! to size. Everything is written inside the test's temporary folder.

use crate::common;

use common::{run_ok as ok, run_refused as refused};

#[test]
fn own_environment_groups_are_the_csv_writers() {
    use quadframe::output::csv::{
        EFFICIENCY_COLUMNS, GROUND_COLUMNS, GROUND_EFFECT_COLUMNS, WIND_COLUMNS,
    };
    let writer: [&[&str]; 4] = [
        &WIND_COLUMNS,
        &EFFICIENCY_COLUMNS,
        &GROUND_EFFECT_COLUMNS,
        &GROUND_COLUMNS,
    ];
    assert_eq!(quadframe::replay::OWN_ENVIRONMENT_GROUPS, writer);
}

#[test]
fn replaying_quadframes_own_csv_keeps_the_reference_and_the_environment_columns() {
    // `xd,yd,zd` came back zero (the replay has no
    // controller) and the environment's columns were dropped (the
    // replay's world has no environment): 34 columns in, 30 out for land.
    // Each built-in carries a different part: land the ground, circle a
    // reference, gust wind and a reference, rotor-out the efficiencies and
    // the ground, ground-effect the factors and the ground.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, columns) in [
        ("land", 34),
        ("circle", 30),
        ("gust", 33),
        ("rotor-out", 38),
        ("ground-effect", 38),
    ] {
        let run = format!("{name}.csv");
        let again = format!("{name}-again.csv");
        ok(d, &["-s", name, "--csv", &run, "-q"]);
        ok(d, &["--replay", &run, "--csv", &again, "-q"]);
        let a = std::fs::read_to_string(d.join(&run)).unwrap();
        let b = std::fs::read_to_string(d.join(&again)).unwrap();
        let header = |text: &str| text.lines().next().unwrap_or("").to_string();
        assert_eq!(header(&a), header(&b), "{name}: the header");
        assert_eq!(
            header(&a).split(',').count(),
            columns,
            "{name}: {}",
            header(&a)
        );
        assert_eq!(a.lines().count(), b.lines().count(), "{name}: the rows");
        for (line, (x, y)) in a.lines().zip(b.lines()).enumerate().skip(1) {
            // Numbers are written in their shortest round-trip form, so a
            // cell read back and written again is the same text.
            assert_eq!(x, y, "{name}: line {}", line + 1);
        }
        if name == "circle" {
            let row: Vec<&str> = b.lines().nth(100).unwrap().split(',').collect();
            let xd: Vec<f64> = row[19..22].iter().map(|v| v.parse().unwrap()).collect();
            assert!(xd.iter().any(|v| *v != 0.0), "circle's reference: {xd:?}");
        }
    }
}

#[test]
fn replaying_a_worlds_csv_is_refused_naming_what_replay_reads() {
    // A world's long-form CSV (slung-hover: a drone, a load and a cable;
    // pair: two drones) has a row per body: replay draws one vehicle, so
    // it says so rather than drawing the rows as one jumping body.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["slung-hover", "pair"] {
        let run = format!("{name}.csv");
        ok(d, &["-s", name, "--csv", &run, "--duration", "0.5", "-q"]);
        let err = refused(d, &["--replay", &run, "--csv", "again.csv", "-q"]);
        assert!(
            err.contains(&format!("{run}:1:1: is a world's CSV")),
            "{name}: {err}"
        );
        assert!(!d.join("again.csv").exists(), "{name}");
    }
}

#[test]
fn a_replayed_closed_loop_run_draws_its_recorded_reference_path() {
    // A closed-loop run's replay drew no reference (the
    // path came only from a controller, which a replay has none of).
    use quadframe::render::Trace;
    use quadframe::render::content::{frame_content, scenario_references};
    use quadframe::replay::{self, Source};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["-s", "circle", "--csv", "circle.csv", "-q"]);
    ok(d, &["-s", "spin", "--csv", "spin.csv", "-q"]);
    let text = std::fs::read_to_string(d.join("circle.csv")).unwrap();
    let recorded: Vec<[f64; 3]> = text
        .lines()
        .skip(1)
        .map(|l| {
            let cells: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            [cells[19], cells[20], cells[21]]
        })
        .collect();
    let read = replay::read_csv(&d.join("circle.csv"), &Source::Own).unwrap();
    let scenario = replay::scenario("circle", "", read.recording, 60).unwrap();
    let paths = scenario_references(&scenario);
    assert_eq!(paths.len(), 1);
    assert_eq!(paths[0].len(), recorded.len());
    for (point, xd) in paths[0].iter().zip(&recorded) {
        assert_eq!(<[f64; 3]>::from(point.position), *xd);
    }
    let first = scenario.simulation().next().unwrap().unwrap();
    let content = frame_content(&scenario, &first, &Trace::new(4));
    assert_eq!(content.reference.len(), recorded.len());
    // An open-loop run writes a zero reference: nothing to draw.
    let read = replay::read_csv(&d.join("spin.csv"), &Source::Own).unwrap();
    let scenario = replay::scenario("spin", "", read.recording, 60).unwrap();
    assert!(scenario_references(&scenario)[0].is_empty());
}

#[test]
fn a_huge_unknown_key_in_a_mapping_is_refused_with_a_short_message() {
    // The mapping reader passed the TOML parser's message on
    // uncut, and the parser echoes the key: a 200,000-character key gave
    // a message as long (the sweep and scenario readers cut theirs).
    let key = "k".repeat(200_000);
    let text = format!("time = \"t\"\nposition = [\"x\", \"y\", \"z\"]\n{key} = 1\n");
    let e = quadframe::replay::Mapping::from_toml("m.toml", &text).unwrap_err();
    let message = e.to_string();
    assert!(message.starts_with("m.toml:3:"), "{}", &message[..200]);
    assert!(message.len() < 1000, "{} characters", message.len());
    assert!(message.contains("more characters"), "{message}");
    // Through the binary: a mapping file is at most 64 KiB, so 60,000.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let key = "k".repeat(60_000);
    std::fs::write(
        d.join("m.toml"),
        format!("time = \"t\"\nposition = [\"x\", \"y\", \"z\"]\n{key} = 1\n"),
    )
    .unwrap();
    std::fs::write(d.join("log.csv"), "t,x,y,z\n0,0,0,0\n1,1,0,0\n").unwrap();
    let err = refused(
        d,
        &[
            "--replay",
            "log.csv",
            "--replay-map",
            "m.toml",
            "--csv",
            "o.csv",
        ],
    );
    assert!(err.contains("m.toml:3:"), "{}", &err[..200.min(err.len())]);
    assert!(err.len() < 1000, "{} characters", err.len());
}
