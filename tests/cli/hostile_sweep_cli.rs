//! Hostile sweeps through the real binary: two sweeps into one
//! folder, a resume of another sweep's rows, overlapping fields, a sweep
//! whose table would replace its own sweep file. Every child that could
//! block is waited for with a timeout.

use crate::common;

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{bin, run_in, stderr, wait_within};

/// A sweep of `count` random masses from `seed`, on tumble for 0.05 s.
fn random_sweep(seed: u64, count: u64) -> String {
    format!(
        "scenario = \"tumble\"\n[set]\nduration = 0.05\n[random]\nseed = {seed}\ncount = {count}\n\
         [[random.draw]]\nfield = \"vehicle.mass\"\ndistribution = \"uniform\"\nlow = 0.02\nhigh = 0.04\n"
    )
}

fn wait_for(path: &Path, limit: Duration) {
    let started = Instant::now();
    while !path.exists() {
        assert!(
            started.elapsed() < limit,
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_second_sweep_into_a_folder_in_use_is_refused_naming_the_first() {
    // Two sweeps into one folder appended to one
    // summary.unfinished.csv (rows of both under one header, some torn),
    // and the one that failed could replace the other's summary.csv: the
    // sweep folder had no lock, where the frames folder has one.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("a.toml"), random_sweep(5, 1_000_000)).unwrap();
    std::fs::write(d.join("b.toml"), random_sweep(6, 20)).unwrap();
    let first = bin()
        .args(["sweep", "a.toml", "--out", "shared", "--threads", "1", "-q"])
        .current_dir(d)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for(
        &d.join("shared/summary.unfinished.csv"),
        Duration::from_secs(60),
    );
    let second = run_in(
        d,
        &["sweep", "b.toml", "--out", "shared", "--threads", "1", "-q"],
    );
    let err = stderr(&second);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains("in use by another quadframe run") && err.contains("sweep a part 1/1"),
        "{err}"
    );
    common::send_signal(&first, "-INT");
    let out = wait_within(first, Duration::from_secs(20));
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    // The unfinished table is a's alone: its header, then whole rows of a.
    let table = std::fs::read_to_string(d.join("shared/summary.unfinished.csv")).unwrap();
    assert!(
        table.starts_with("# quadframe sweep name=a "),
        "{table:.200}"
    );
    assert_eq!(table.matches("# quadframe sweep").count(), 1);
    // b's resume refuses a's rows rather than keeping them.
    let resumed = run_in(d, &["sweep", "b.toml", "--out", "shared", "--resume", "-q"]);
    let err = stderr(&resumed);
    assert_eq!(resumed.status.code(), Some(2), "{err}");
    assert!(err.contains("not of this sweep"), "{err}");
    assert!(!d.join("shared/summary.csv").exists());
    // Shards of one sweep have tables (and locks) of their own.
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let out = run_in(
            d,
            &["sweep", "b.toml", "--out", "parts", "--shard", &shard, "-q"],
        );
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    }
}

#[test]
fn overlapping_sweep_fields_are_refused_not_set_twice() {
    // `initial.angular_velocity` with `initial.angular_velocity[0]`
    // gave two columns named `initial.angular_velocity[0]` (1 and 5) and
    // the case ran with 5: only identical paths were checked.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("ov.toml"),
        "scenario = \"tumble\"\n[set]\nduration = 0.05\n[cases]\n\
         fields = [\"initial.angular_velocity\", \"initial.angular_velocity[0]\"]\n\
         rows = [[[1.0, 0.0, 8.0], 5.0]]\n",
    )
    .unwrap();
    let out = run_in(d, &["sweep", "ov.toml", "--out", "ov", "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("ov.toml:5:")
            && err.contains("`initial.angular_velocity[0]` overlaps `initial.angular_velocity`"),
        "{err}"
    );
    assert!(!d.join("ov").exists(), "nothing written");
}

#[test]
fn a_sweep_whose_table_would_replace_its_own_sweep_file_is_refused() {
    // `sweep s/summary.csv --out s` replaced its own sweep file
    // with its table (the single run refuses an output over its scenario).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("s")).unwrap();
    let text = "scenario = \"base.toml\"\n[set]\nduration = 0.05\n[[grid]]\nfield = \"vehicle.mass\"\nvalues = [0.03]\n";
    std::fs::write(d.join("s/summary.csv"), text).unwrap();
    std::fs::write(d.join("s/base.toml"), "duration = 0.1\n").unwrap();
    let out = run_in(d, &["sweep", "s/summary.csv", "--out", "s", "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--out") && err.contains("its own sweep file"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("s/summary.csv")).unwrap(),
        text
    );
    // The base scenario as a case's scenario.toml: cases/case-0000/.
    std::fs::create_dir_all(d.join("o/cases/case-0000")).unwrap();
    std::fs::write(
        d.join("o/cases/case-0000/scenario.toml"),
        "duration = 0.1\n",
    )
    .unwrap();
    std::fs::write(
        d.join("sw.toml"),
        text.replace("base.toml", "o/cases/case-0000/scenario.toml"),
    )
    .unwrap();
    let out = run_in(
        d,
        &["sweep", "sw.toml", "--out", "o", "--outputs", "csv", "-q"],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("its own base scenario"), "{err}");
}

#[test]
fn sweep_merge_of_a_missing_input_is_bad_input_not_a_failed_write() {
    // `sweep-merge nothere` exited 1 with "cannot write nothere":
    // a missing input was taken for a folder that could not be written.
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(dir.path(), &["sweep-merge", "nothere"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("nothere") && err.contains("cannot read"),
        "{err}"
    );
}

#[test]
fn a_one_value_grid_from_start_to_a_different_stop_is_refused() {
    // `count = 1` with start != stop ran start alone and dropped
    // stop without a word.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("g.toml"),
        "scenario = \"tumble\"\n[set]\nduration = 0.05\n[[grid]]\nfield = \"vehicle.mass\"\nstart = 0.02\nstop = 0.04\ncount = 1\n",
    )
    .unwrap();
    let out = run_in(d, &["sweep", "g.toml", "--out", "g", "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("g.toml:8:") && err.contains("`grid.count`"),
        "{err}"
    );
}

#[test]
fn a_huge_unknown_key_in_a_sweep_file_is_refused_with_a_short_message() {
    // Symptom (found by the fuzz target): a 200,000-character unknown key
    // came back twice in the message, 400,000 characters. Cause: the sweep
    // reader passed the TOML parser's message and the key on uncut, where
    // the scenario reader cuts both.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let key = "a".repeat(200_000);
    std::fs::write(
        d.join("k.toml"),
        format!("scenario = \"tumble\"\n\"{key}\" = 1\n[[grid]]\nfield = \"vehicle.mass\"\nvalues = [0.03]\n"),
    )
    .unwrap();
    let out = run_in(d, &["sweep", "k.toml", "--out", "k", "-q"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{}", &err[..err.len().min(400)]);
    assert!(
        err.contains("k.toml:2:") && err.contains("unknown field"),
        "{}",
        &err[..err.len().min(400)]
    );
    assert!(
        err.chars().count() < 2000,
        "a message of {} characters",
        err.chars().count()
    );
    assert!(!d.join("k").exists(), "nothing written");
}

#[test]
fn a_sweep_with_plots_and_no_numeric_field_is_refused_before_it_runs() {
    // `--plots` over a sweep of strings (or of infinities) ran
    // every case and only then failed (exit 2) for want of an axis.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, values) in [
        ("strings", "[\"rkmk4\", \"lie-euler\"]"),
        ("infinite", "[inf, -inf]"),
    ] {
        let field = match name {
            "strings" => "integrator",
            _ => "vehicle.mass",
        };
        let file = format!("{name}.toml");
        std::fs::write(
            d.join(&file),
            format!(
                "scenario = \"tumble\"\n[set]\nduration = 0.05\n[[grid]]\nfield = \"{field}\"\nvalues = {values}\n"
            ),
        )
        .unwrap();
        let out = run_in(d, &["sweep", &file, "--out", name, "--plots", "-q"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(
            err.contains("--plots: the sweep varies no numeric field"),
            "{name}: {err}"
        );
        assert!(!d.join(name).join("summary.csv").exists(), "{name}: it ran");
    }
}

#[test]
fn a_uniform_draw_over_the_whole_double_range_draws_finite_values() {
    // `low = -1.7e308, high = 1.7e308` drew `low + (high - low)
    // u` with `high - low` infinite: every value infinite.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("wide.toml"),
        "scenario = \"tumble\"\n[set]\nduration = 0.05\n[random]\nseed = 5\ncount = 20\n[[random.draw]]\nfield = \"initial.position[0]\"\ndistribution = \"uniform\"\nlow = -1.7e308\nhigh = 1.7e308\n",
    )
    .unwrap();
    let out = run_in(d, &["sweep", "wide.toml", "--out", "wide", "-q"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let table = std::fs::read_to_string(d.join("wide/summary.csv")).unwrap();
    let drawn: Vec<f64> = table
        .lines()
        .skip(2)
        .map(|row| row.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(drawn.len(), 20);
    for v in &drawn {
        assert!(v.is_finite() && v.abs() <= 1.7e308, "{v}");
    }
    // Spread over the range, not piled at one end.
    assert!(drawn.iter().any(|v| *v > 1e307) && drawn.iter().any(|v| *v < -1e307));
}
