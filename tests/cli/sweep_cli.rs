//! Sweeps through the real binary: rows equal to the cases run
//! one by one, shards merged equal to the whole, repeatable draws, bad
//! sweep files, and a stopped sweep resumed. Small sweeps of short runs,
//! each in its own temporary folder. (Longer than 400 lines: the list of
//! tests, kept together with their shared scenarios.)

use crate::common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{assert_success as ok, bin, run_in, stderr};

/// An open-loop tumble; `W1` and `V1` are replaced for the one-by-one runs.
const TUMBLE: &str = r#"name = "base"
duration = 0.25
dt = 0.002
fps = 40
[initial]
velocity = [V1, 0.0, -5.0]
angular_velocity = [W1, 1.0, 8.0]
"#;

/// A closed-loop step to a setpoint; `RX` is the reference's north.
const HOLD: &str = r#"name = "step"
duration = 0.5
dt = 0.001
fps = 20
[initial]
position = [0.0, 0.0, -1.0]
[controller]
type = "geometric"
[reference]
type = "setpoint"
position = [RX, 0.0, -1.0]
"#;

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// A table's rows as column name -> cell maps, in order.
fn rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let body: String = text.split_inclusive('\n').skip(1).collect();
    let mut reader = csv::Reader::from_reader(body.as_bytes());
    let names: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    reader
        .records()
        .map(|r| {
            names
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .collect()
        })
        .collect()
}

/// The last row of a trajectory CSV, by column.
fn last_row(path: &Path) -> BTreeMap<String, String> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let names: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let last = reader.records().last().unwrap().unwrap();
    names
        .into_iter()
        .zip(last.iter().map(String::from))
        .collect()
}

const STATE: [&str; 18] = [
    "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "r11", "r12", "r13", "r21", "r22", "r23",
    "r31", "r32", "r33",
];

#[test]
fn sweep_rows_equal_the_cases_run_one_by_one_with_csv() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "base.toml",
        &TUMBLE.replace("W1", "1.5").replace("V1", "2.0"),
    );
    write(
        d,
        "sweep.toml",
        r#"scenario = "base.toml"
[[grid]]
field = "initial.angular_velocity[0]"
values = [0.5, 2.0, 3.25]
[[grid]]
field = "initial.velocity[0]"
start = 1.0
stop = 3.0
count = 2
"#,
    );
    ok(&run_in(
        d,
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "s",
            "--outputs",
            "csv",
            "-q",
        ],
    ));
    let table = rows(&d.join("s/summary.csv"));
    assert_eq!(table.len(), 6);
    for row in &table {
        let case = &row["case"];
        let (w1, v1) = (
            &row["initial.angular_velocity[0]"],
            &row["initial.velocity[0]"],
        );
        let text = TUMBLE.replace("W1", w1).replace("V1", v1);
        let name = format!("case{case}.toml");
        write(d, &name, &text);
        let csv = format!("case{case}.csv");
        ok(&run_in(d, &["--scenario", &name, "--csv", &csv, "-q"]));
        let last = last_row(&d.join(&csv));
        assert_eq!(row["status"], "ok");
        assert_eq!(row["t_end"], last["t"], "case {case}");
        for c in STATE {
            assert_eq!(row[c], last[c], "case {case} column {c}");
        }
        // The case's own CSV is the one --csv writes, byte for byte.
        let own = d.join(format!("s/cases/case-{:0>4}/trajectory.csv", case));
        assert_eq!(
            std::fs::read(own).unwrap(),
            std::fs::read(d.join(&csv)).unwrap()
        );
        // Torque-free and spinning: the drift is measured.
        assert!(row["energy_drift"].parse::<f64>().unwrap() < 1e-6);
        assert_eq!(row["max_position_error"], "");
    }
}

#[test]
fn a_closed_loop_sweep_reports_tracking_error_and_matches_its_cases() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "step.toml", &HOLD.replace("RX", "1.0"));
    write(
        d,
        "sweep.toml",
        "scenario = \"step.toml\"\n[cases]\nfields = [\"reference.position\"]\nrows = [[[0.5, 0.0, -1.0]], [[2.0, 0.0, -1.0]]]\n",
    );
    ok(&run_in(d, &["sweep", "sweep.toml", "--out", "s", "-q"]));
    let table = rows(&d.join("s/summary.csv"));
    for (row, rx) in table.iter().zip(["0.5", "2.0"]) {
        assert_eq!(row["reference.position[0]"], rx.trim_end_matches(".0"));
        write(d, "one.toml", &HOLD.replace("RX", rx));
        ok(&run_in(
            d,
            &["--scenario", "one.toml", "--csv", "one.csv", "-q"],
        ));
        let last = last_row(&d.join("one.csv"));
        for c in STATE {
            assert_eq!(row[c], last[c], "rx {rx} column {c}");
        }
        let error: f64 = row["max_position_error"].parse().unwrap();
        assert!(error >= rx.parse::<f64>().unwrap() - 1e-9, "{error}");
        assert!(row["saturated_time"].parse::<f64>().is_ok());
        assert_eq!(row["energy_drift"], "");
    }
}

/// A random sweep of `count` cases seeded with `seed`.
fn random_sweep(seed: u64, count: u32) -> String {
    format!(
        r#"name = "draws"
scenario = "base.toml"
[random]
seed = {seed}
count = {count}
[[random.draw]]
field = "initial.angular_velocity[0]"
distribution = "uniform"
low = -2.0
high = 2.0
[[random.draw]]
field = "initial.velocity[0]"
distribution = "normal"
mean = 1.0
std = 0.5
[[random.draw]]
field = "vehicle.mass"
distribution = "log-uniform"
low = 0.02
high = 0.05
"#
    )
}

fn tumble_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "base.toml",
        &TUMBLE.replace("W1", "1.5").replace("V1", "2.0"),
    );
    dir
}

#[test]
fn random_draws_repeat_with_the_same_seed_and_differ_with_another() {
    let dir = tumble_dir();
    let d = dir.path();
    let mut tables = Vec::new();
    for (n, seed) in [(1, 7), (2, 7), (3, 8)] {
        let name = format!("sweep{n}.toml");
        write(d, &name, &random_sweep(seed, 5));
        let out = format!("s{n}");
        ok(&run_in(d, &["sweep", &name, "--out", &out, "-q"]));
        tables.push(rows(&d.join(out).join("summary.csv")));
    }
    assert_eq!(tables[0], tables[1]);
    let values = |t: &Vec<BTreeMap<String, String>>| -> Vec<String> {
        t.iter().map(|r| r["vehicle.mass"].clone()).collect()
    };
    assert_ne!(values(&tables[0]), values(&tables[2]));
    for row in &tables[0] {
        let m: f64 = row["vehicle.mass"].parse().unwrap();
        assert!((0.02..0.05).contains(&m), "{m}");
    }
}

#[test]
fn shards_merged_equal_the_unsharded_table_on_any_thread_count() {
    let dir = tumble_dir();
    let d = dir.path();
    write(d, "sweep.toml", &random_sweep(3, 7));
    ok(&run_in(
        d,
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "whole",
            "--threads",
            "1",
            "-q",
        ],
    ));
    ok(&run_in(
        d,
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "wide",
            "--threads",
            "3",
            "-q",
        ],
    ));
    let whole = std::fs::read(d.join("whole/summary.csv")).unwrap();
    assert_eq!(whole, std::fs::read(d.join("wide/summary.csv")).unwrap());
    for k in 1..=3 {
        let shard = format!("{k}/3");
        ok(&run_in(
            d,
            &[
                "sweep",
                "sweep.toml",
                "--out",
                "parts",
                "--shard",
                &shard,
                "-q",
            ],
        ));
    }
    ok(&run_in(
        d,
        &["sweep-merge", "parts", "--out", "merged", "-q"],
    ));
    assert_eq!(std::fs::read(d.join("merged/summary.csv")).unwrap(), whole);
}

#[test]
fn a_missing_a_doubled_and_a_foreign_shard_are_refused() {
    let dir = tumble_dir();
    let d = dir.path();
    write(d, "sweep.toml", &random_sweep(3, 6));
    write(d, "other.toml", &random_sweep(4, 6));
    for k in 1..=3 {
        let shard = format!("{k}/3");
        ok(&run_in(
            d,
            &["sweep", "sweep.toml", "--out", "a", "--shard", &shard, "-q"],
        ));
    }
    ok(&run_in(
        d,
        &["sweep", "other.toml", "--out", "b", "--shard", "2/3", "-q"],
    ));

    let refused = |args: &[&str], expected: &str| {
        let out = run_in(d, args);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        assert!(
            stderr(&out).contains(expected),
            "{expected:?} in {}",
            stderr(&out)
        );
    };
    refused(
        &[
            "sweep-merge",
            "a/summary-shard-1-of-3.csv",
            "a/summary-shard-3-of-3.csv",
            "--out",
            "m",
        ],
        "shard 2 of 3 missing",
    );
    refused(
        &[
            "sweep-merge",
            "a",
            "a/summary-shard-2-of-3.csv",
            "--out",
            "m",
        ],
        "is shard 2 of 3 again",
    );
    refused(
        &[
            "sweep-merge",
            "a/summary-shard-1-of-3.csv",
            "b/summary-shard-2-of-3.csv",
            "a/summary-shard-3-of-3.csv",
            "--out",
            "m",
        ],
        "is not a shard of the same sweep",
    );
    assert!(!d.join("m/summary.csv").exists());
}

#[test]
fn bad_sweep_files_exit_2_naming_the_file_line_and_field() {
    let dir = tumble_dir();
    let d = dir.path();
    let cases = [
        (
            "field = \"vehicle.mas\"\nvalues = [0.03]",
            "sweep.toml:3:9",
            "unknown field `mas`",
        ),
        (
            "field = \"vehicle.mass\"\nvalues = [0.03, \"heavy\"]",
            "sweep.toml:4:17",
            "`vehicle.mass`: expected a number",
        ),
        (
            "field = \"vehicle.mass\"\nvalues = []",
            "sweep.toml:4:10",
            "`grid.values` of `vehicle.mass` is empty",
        ),
        (
            "field = \"vehicle.mass\"\nstart = 0.1\nstop = 0.2\ncount = 0",
            "sweep.toml:6:9",
            "`grid.count`",
        ),
        (
            "field = \"cable[0].length\"\nvalues = [1.0]",
            "sweep.toml:3:9",
            "`cable`",
        ),
        (
            "field = \"vehicle.mass\"\nvalues = [0.03]\n[[grid]]\nfield = \"vehicle.mass\"\nvalues = [0.04]",
            "sweep.toml:6:9",
            "varied twice",
        ),
    ];
    for (axis, place, what) in cases {
        write(
            d,
            "sweep.toml",
            &format!("scenario = \"base.toml\"\n[[grid]]\n{axis}\n"),
        );
        let out = run_in(d, &["sweep", "sweep.toml", "--out", "s"]);
        assert_eq!(out.status.code(), Some(2), "{axis}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains(place) && err.contains(what), "{axis}: {err}");
        assert!(!d.join("s/summary.csv").exists());
    }
}

// Symptom: the table of a sweep with a refused case did not read as CSV;
// cause: a row without metrics had one empty cell too few.
#[test]
fn a_case_with_a_bad_value_is_recorded_and_the_sweep_goes_on() {
    let dir = tumble_dir();
    let d = dir.path();
    write(
        d,
        "sweep.toml",
        "scenario = \"base.toml\"\n[[grid]]\nfield = \"vehicle.mass\"\nvalues = [0.03, -1.0, 0.04]\n",
    );
    ok(&run_in(d, &["sweep", "sweep.toml", "--out", "s", "-q"]));
    let table = rows(&d.join("s/summary.csv"));
    let status: Vec<&str> = table.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["ok", "invalid", "ok"]);
    let reason = &table[1]["reason"];
    assert!(
        reason.contains("case 1")
            && reason.contains("`vehicle.mass`")
            && reason.contains("sweep.toml:4:17"),
        "{reason}"
    );
    assert_eq!(table[1]["x"], "");
}

#[test]
fn an_interrupted_sweep_resumed_gives_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let slow = TUMBLE
        .replace("W1", "1.5")
        .replace("V1", "2.0")
        .replace("duration = 0.25", "duration = 4.0")
        .replace("dt = 0.002", "dt = 0.0001");
    write(d, "base.toml", &slow);
    write(
        d,
        "sweep.toml",
        "scenario = \"base.toml\"\n[[grid]]\nfield = \"initial.angular_velocity[0]\"\nstart = 0.0\nstop = 3.0\ncount = 24\n",
    );
    let child = bin()
        .args(["sweep", "sweep.toml", "--out", "s", "--threads", "1"])
        .current_dir(d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let unfinished = d.join("s/summary.unfinished.csv");
    let started = Instant::now();
    let lines = || std::fs::read_to_string(&unfinished).map_or(0, |t| t.lines().count());
    while lines() < 4 {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no rows appeared"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    common::send_signal(&child, "-INT");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(stderr(&out).contains("--resume"), "{}", stderr(&out));
    assert!(!d.join("s/summary.csv").exists());
    let kept = lines() - 2;
    assert!((2..24).contains(&kept), "{kept} rows");
    // A row cut off mid-write (a killed job) is run again, not kept.
    let mut text = std::fs::read_to_string(&unfinished).unwrap();
    text.push_str("23,3,ok,,4,0.1");
    std::fs::write(&unfinished, text).unwrap();

    let resumed = run_in(d, &["sweep", "sweep.toml", "--out", "s", "--resume"]);
    ok(&resumed);
    assert!(
        stderr(&resumed).contains(&format!("{kept} kept from the unfinished table")),
        "{}",
        stderr(&resumed)
    );
    assert!(!unfinished.exists());
    // Resumed once more, a finished sweep runs nothing again.
    let again = run_in(d, &["sweep", "sweep.toml", "--out", "s", "--resume"]);
    ok(&again);
    assert!(
        stderr(&again).contains("(0 run now, 24 kept"),
        "{}",
        stderr(&again)
    );
    ok(&run_in(d, &["sweep", "sweep.toml", "--out", "whole", "-q"]));
    assert_eq!(
        std::fs::read(d.join("s/summary.csv")).unwrap(),
        std::fs::read(d.join("whole/summary.csv")).unwrap()
    );
}

#[test]
fn an_unfinished_table_of_another_sweep_is_not_resumed() {
    let dir = tumble_dir();
    let d = dir.path();
    std::fs::create_dir(d.join("s")).unwrap();
    write(
        d,
        "s/summary.unfinished.csv",
        "# quadframe sweep name=x hash=0 version=0 cases=1 part=1/1\ncase\n",
    );
    write(
        d,
        "sweep.toml",
        "scenario = \"base.toml\"\n[[grid]]\nfield = \"vehicle.mass\"\nvalues = [0.03]\n",
    );
    let out = run_in(d, &["sweep", "sweep.toml", "--out", "s", "--resume"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("is not of this sweep"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn the_built_in_sweep_runs_and_draws_its_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["sweep", "tumble-rates", "--plots", "--plot-size", "480x320"],
    );
    ok(&out);
    let table = rows(&dir.path().join("out/tumble-rates/summary.csv"));
    assert_eq!(table.len(), 13 * 9);
    // No spin and no roll: level throughout; roll without spin turns it over.
    assert_eq!(table[0]["max_tilt_deg"], "0");
    assert!(table[9]["max_tilt_deg"].parse::<f64>().unwrap() > 170.0);
    let png = dir.path().join("out/tumble-rates/sweep-max_tilt_deg.png");
    assert!(std::fs::metadata(png).unwrap().len() > 1000);
    assert!(
        dir.path()
            .join("out/tumble-rates/sweep-max_tilt_deg.svg")
            .exists()
    );
}

#[test]
fn a_still_per_case_is_rendered_with_outputs_still() {
    common::require_adapter();
    let dir = tumble_dir();
    let d = dir.path();
    write(
        d,
        "sweep.toml",
        "scenario = \"base.toml\"\n[[grid]]\nfield = \"initial.angular_velocity[0]\"\nvalues = [0.5, 2.0]\n",
    );
    ok(&run_in(
        d,
        &[
            "sweep",
            "sweep.toml",
            "--out",
            "s",
            "--outputs",
            "still",
            "--still-size",
            "160x120",
            "-q",
        ],
    ));
    for case in ["case-0000", "case-0001"] {
        let still = d.join("s/cases").join(case).join("still.png");
        assert!(
            std::fs::metadata(&still).unwrap().len() > 100,
            "{}",
            still.display()
        );
        assert!(d.join("s/cases").join(case).join("scenario.toml").exists());
    }
}

#[test]
fn the_sweep_subcommands_have_help() {
    let dir = tempfile::tempdir().unwrap();
    for (cmd, flag) in [("sweep", "--shard"), ("sweep-merge", "--out")] {
        let out = run_in(dir.path(), &[cmd, "--help"]);
        ok(&out);
        assert!(String::from_utf8_lossy(&out.stdout).contains(flag));
    }
    let out = run_in(dir.path(), &["sweep", "tumble-rates", "--shard", "4/3"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("K/N"), "{}", stderr(&out));
}

// Symptom: a cable too short for its load's start stopped the whole sweep
// with exit 2; cause: every refusal but a range error was taken for a bad
// sweep file, the fields' contradictions too.
#[test]
fn a_world_sweep_varies_cables_and_loads_and_records_a_contradiction() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(
        d,
        "sweep.toml",
        "scenario = \"slung-hover\"\n[set]\nduration = 0.1\n[[grid]]\nfield = \"cable[0].length\"\nvalues = [0.5, 0.3]\n[[grid]]\nfield = \"load[0].mass\"\nvalues = [0.005, 0.02]\n",
    );
    ok(&run_in(d, &["sweep", "sweep.toml", "--out", "s", "-q"]));
    let table = rows(&d.join("s/summary.csv"));
    let status: Vec<&str> = table.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, ["ok", "ok", "invalid", "invalid"]);
    assert!(
        table[2]["reason"].contains("cannot stretch"),
        "{}",
        table[2]["reason"]
    );
    assert!(
        table[2]["reason"].contains("sweep.toml:6:16"),
        "{}",
        table[2]["reason"]
    );
    assert_ne!(
        table[0]["z"], table[1]["z"],
        "the load's mass moves the drone"
    );
}
