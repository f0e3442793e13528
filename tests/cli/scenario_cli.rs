//! Hostile scenario files and override flags (issue 9), through the real
//! binary in a temporary folder: each is refused with exit 2 and a message
//! naming the file, line, column and field (or the flag) and the limit.

use crate::common;

use common::{refused_scenario as refused, run_in};

use common::stderr;
use quadframe::scenario::{Overrides, Scenario};

#[test]
fn a_position_no_drone_can_have_is_refused_instead_of_hanging_the_grid() {
    // Symptom: position 1e308 hung the renderer's grid loop, growing memory.
    // Cause: no bound on initial positions.
    refused(
        "duration=0.2\n[initial]\nposition=[1e308,0,0]\n",
        &["--size", "160x90", "--frames", "o"],
        &[
            "bad.toml:3:10",
            "`initial.position`",
            "entry 1",
            "1e308 m",
            "1e6 m",
        ],
    );
}

#[test]
fn huge_angles_rates_and_gravity_are_bad_input_not_a_failed_run() {
    // Symptom: euler_deg, velocity, angular_velocity or gravity of 1e308
    // exited 1 ("non-finite ... try a smaller dt"). Cause: finite was all
    // that was checked.
    for (table, line, field, needle) in [
        (
            "initial",
            "euler_deg=[1e308,0,0]",
            "initial.euler_deg",
            "10000 deg",
        ),
        (
            "initial",
            "velocity=[0,-1e308,0]",
            "initial.velocity",
            "-10000 m/s",
        ),
        (
            "initial",
            "angular_velocity=[0,0,2e4]",
            "initial.angular_velocity",
            "10000 rad/s",
        ),
        ("vehicle", "gravity=1e308", "vehicle.gravity", "1000 m/s^2"),
        ("vehicle", "mass=1e308", "vehicle.mass", "100000 kg"),
        ("vehicle", "mass=1e-300", "vehicle.mass", "1e-6 kg"),
        ("vehicle", "arm_length=1e9", "vehicle.arm_length", "100 m"),
        (
            "vehicle",
            "inertia=[1e300,1e300,1e300]",
            "vehicle.inertia",
            "J1",
        ),
        (
            "vehicle",
            "thrust_coefficient=1e308",
            "vehicle.thrust_coefficient",
            "0.001 N/rpm^2",
        ),
        ("rotors", "rpm=[0,0,1e308,0]", "rotors.rpm", "rotor 3"),
    ] {
        let body = format!("duration=0.2\n[{table}]\n{line}\n");
        refused(
            &body,
            &["--csv", "c.csv"],
            &["bad.toml:3:", &format!("`{field}`"), needle],
        );
    }
}

#[test]
fn override_flags_have_the_same_bounds_as_the_file() {
    // Symptom: 1e308 was printed with 309 digits. Cause: `{}` of an f64.
    let err = refused(
        "duration=0.2\n",
        &["--duration", "1e308", "--csv", "c.csv"],
        &["--duration", "1e308 s", "86400 s"],
    );
    assert!(!err.contains("00000000"), "{err}");
    refused(
        "duration=0.2\n",
        &["--fps", "1000000", "--csv", "c.csv"],
        &["--fps", "1 to 10000"],
    );
}

#[test]
fn a_tiny_step_is_refused_instead_of_running_forever() {
    // Symptom: --dt 1e-320 ran forever. Cause: no bound on the step count,
    // and a step too small to advance the clock was accepted.
    refused(
        "duration=0.2\n",
        &["--dt", "1e-320", "--csv", "c.csv"],
        &["--dt", "too small to advance the clock"],
    );
    refused(
        "duration=0.2\ndt=1e-320\n",
        &["--csv", "c.csv"],
        &["bad.toml:2:4", "`dt`", "too small"],
    );
    refused(
        "duration=100\n",
        &["--dt", "1e-9", "--csv", "c.csv"],
        &[
            "--dt",
            "1.00000002e11 integration steps",
            "1e10",
            "--allow-long-run",
        ],
    );
    // The user can say they mean a long run, but not a step that stands still.
    let long = Overrides {
        duration: Some(100.0),
        dt: Some(1e-9),
        allow_long_run: true,
        ..Overrides::default()
    };
    let s = Scenario::load_with("spin", &long).unwrap();
    assert_eq!(s.spec().duration, 100.0);
    let still = Overrides {
        dt: Some(1e-320),
        ..long
    };
    assert!(Scenario::load_with("spin", &still).is_err());
}

#[test]
fn a_huge_name_or_description_is_refused_before_rendering() {
    // Symptom: a 10 MB name or description panicked in wgpu (exit 101).
    // Cause: text length was never bounded.
    let huge = "a".repeat(10_000_000);
    refused(
        &format!("name=\"{huge}\"\nduration=0.2\n"),
        &["--size", "160x90", "--frames", "f"],
        &["bad.toml:1:6", "`name`", "10000000 characters", "64"],
    );
    refused(
        &format!("duration=0.2\ndescription=\"{huge}\"\n"),
        &["--still", "s.png"],
        &["bad.toml:2:13", "`description`", "1000 accepted"],
    );
}

#[test]
fn arrays_that_are_too_long_are_refused_with_the_expected_length() {
    // Symptom: extra entries were accepted and never read. Cause: serde's
    // fixed arrays stop reading after N entries.
    for (table, line, field, needle) in [
        (
            "rotors",
            "rpm=[0,0,0,0,\"x\"]",
            "rotors.rpm",
            "4 numbers, found 5",
        ),
        (
            "initial",
            "position=[0,0,0,0]",
            "initial.position",
            "3 numbers, found 4",
        ),
        (
            "initial",
            "rotation=[[1,0,0],[0,1,0],[0,0,1],[0,0,0]]",
            "initial.rotation",
            "3 rows of 3 numbers, found 4",
        ),
        (
            "initial",
            "rotation=[[1,0,0],[0,1,0,0],[0,0,1]]",
            "initial.rotation",
            "3 numbers, found 4",
        ),
    ] {
        let body = format!("duration=0.2\n[{table}]\n{line}\n");
        refused(
            &body,
            &["--csv", "c.csv"],
            &["bad.toml:3:", &format!("`{field}`"), needle],
        );
    }
}

#[test]
fn a_scenario_name_cannot_write_outside_out() {
    // Symptom: `name` became out/<name>/ unchecked ("../../escape", "/any/dir",
    // "", a newline). Cause: no rule for what a name is.
    for (name, needle) in [
        ("../../escape", "'.' at character 1"),
        ("/any/dir", "'/' at character 1"),
        ("", "is empty"),
        ("a\\nb", "'\\n' at character 2"),
        ("a/b", "'/' at character 2"),
    ] {
        // No output flag: the run would write into out/<name>/.
        let body = format!("name=\"{name}\"\nduration=0.05\n");
        let args: &[&str] = if name.starts_with('/') {
            &["--csv", "c.csv"]
        } else {
            &["--size", "32x18"]
        };
        refused(
            &body,
            args,
            &["bad.toml:1:6", "`name`", needle, "out/<name>/"],
        );
    }
}

#[test]
fn a_file_without_a_name_gets_a_safe_folder_name_from_its_stem() {
    // Symptom: the file stem became the folder name unchecked. Cause: the
    // fallback skipped the name rule.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(".my case\u{3c9}.toml"), "duration=0.05\n").unwrap();
    let out = run_in(
        dir.path(),
        &["--scenario", ".my case\u{3c9}.toml", "--csv", "c.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).starts_with("my_case_:"), "{}", stderr(&out));
}

#[test]
fn messages_speak_the_files_terms() {
    // Symptom: `expected struct FileVehicle`, `expected i64`. Cause: serde's
    // default messages name Rust types.
    let err = refused(
        "duration=0.2\nvehicle=3\n",
        &["--csv", "c.csv"],
        &["bad.toml:2:9", "`vehicle`", "a table of vehicle parameters"],
    );
    assert!(!err.contains("FileVehicle"), "{err}");
    let err = refused(
        "duration=0.2\nfps=2.5\n",
        &["--csv", "c.csv"],
        &["bad.toml:2:5", "`fps`", "whole number of frames per second"],
    );
    assert!(!err.contains("i64"), "{err}");
    // A number where a string or a table belongs: serde's own message.
    for body in ["name=1e308\nduration=1\n", "duration=1\ninitial=1e308\n"] {
        let err = refused(body, &["--csv", "c.csv"], &["`1e308`"]);
        assert!(!err.contains("00000000"), "{err}");
    }
    refused(
        "duration=0.2\nduration=3\n",
        &["--csv", "c.csv"],
        &["bad.toml:2:1", "duplicate key `duration`"],
    );
    let err = refused(
        &format!("duration=0.2\n{}=1\n", "k".repeat(1_000_000)),
        &["--csv", "c.csv"],
        &["bad.toml:2:1", "unknown field", "more characters"],
    );
    assert!(
        err.len() < 2000,
        "a bounded message, not {} bytes",
        err.len()
    );
}

#[test]
fn a_huge_unknown_integrator_gives_a_bounded_message() {
    // Symptom (found by tests/cli/scenario_fuzz.rs): a 200,000-character
    // integrator name was echoed whole. Cause: the message quoted all of it.
    let err = refused(
        &format!("duration=0.2\nintegrator=\"{}\"\n", "a".repeat(200_000)),
        &["--csv", "c.csv"],
        &["bad.toml:2:12", "`integrator`", "rkmk4, lie-euler, lgvi"],
    );
    assert!(
        err.len() < 500,
        "a bounded message, not {} bytes",
        err.len()
    );
}

#[test]
fn a_file_larger_than_any_scenario_is_not_read_whole() {
    // Symptom: any file, however large, was read into memory. Cause: an
    // unbounded read.
    let body = "#".repeat(17 << 20);
    refused(&body, &["--csv", "c.csv"], &["bad.toml", "16 MiB"]);
}

/// The table of bounds in docs/scenario-format.md, as the declared
/// fields (`limits::FIELDS`) write it: one row a field.
fn bounds_table() -> String {
    use quadframe::scenario::limits::{FIELDS, Min, Num, Shape};
    let mut table = String::from("| field | accepted | why there |\n|---|---|---|\n");
    for f in FIELDS {
        let b = &f.bound;
        let max = match b.max == i64::MAX as f64 {
            true => "2^63 - 1".to_string(),
            false => Num(b.max).to_string(),
        };
        let range = match b.min {
            Min::Positive => format!("> 0 to {max}"),
            Min::AtLeast(min) => format!("{} to {max}", Num(min)),
        };
        let unit = match b.unit {
            "" => String::new(),
            u => format!(" {u}"),
        };
        let (each, accepted) = match f.shape {
            Shape::One => ("", format!("{range}{unit}")),
            Shape::Each(_) => (", each", format!("{range}{unit}")),
            Shape::Whole => ("", format!("whole number, {range}{unit}")),
        };
        table += &format!("| `{}`{each} | {accepted} | {} |\n", f.name, b.why);
    }
    table
}

#[test]
fn the_docs_table_of_bounds_is_the_declared_fields() {
    // A bound changed or a field added in `limits::FIELDS` fails here
    // until docs/scenario-format.md says so.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/scenario-format.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let (begin, end) = (
        "<!-- bounds: limits::FIELDS -->\n",
        "<!-- end of bounds -->",
    );
    let start = doc.find(begin).expect("the table's opening marker") + begin.len();
    let length = doc[start..].find(end).expect("the table's closing marker");
    let expected = bounds_table();
    assert!(
        doc[start..start + length] == expected,
        "docs/scenario-format.md's table of bounds is stale: between its markers it should read\n{expected}"
    );
}

#[test]
fn every_declared_field_is_a_field_of_the_format() {
    // Each name of the table is a key the file format reads: written in
    // its table (or array of tables), it is never an unknown field.
    use quadframe::scenario::limits::{FIELDS, OTHER_FIELDS};
    for name in FIELDS.iter().map(|f| f.name).chain(OTHER_FIELDS) {
        let (table, key) = name.rsplit_once('.').unwrap_or(("", name));
        let unknown = format!("unknown field `{key}`");
        for header in [format!("[{table}]\n"), format!("[[{table}]]\n")] {
            let header = if table.is_empty() { "" } else { &header };
            let text = format!("duration = 1\n{header}{key} = \"x\"\n");
            if let Err(e) = Scenario::parse("f.toml", &text, "f") {
                assert!(!e.to_string().contains(&unknown), "{name}: {e}");
            }
        }
    }
}
