//! Hostile input on the newer surfaces through the real binary:
//! FIFOs nothing opens, a stop before the first frame, outputs too large
//! for their disk, seeds past their bound, a ground-effect clip far below
//! the rotor, `--end` against the step limit, elastic cables' summary.
//! Every FIFO is made inside the test's temporary folder; no test opens a
//! device, and every child that could block is waited for with a timeout.

use crate::common;

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use common::{SmallDisk, bin, mkfifo, names, refused_parse, run_in, stderr, wait_within};

/// Start quadframe with `args` in `dir`, its streams piped.
fn spawn_in(dir: &Path, args: &[&str]) -> Child {
    bin()
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_fifo_that_nothing_opens_does_not_stop_sigterm_or_ctrl_c() {
    // --replay, --replay-map, --scenario, the sweep file and
    // --csv onto a FIFO blocked in open(2), and the stop signals only set
    // a flag nobody looked at: one run stayed up 616 s past `timeout 5`.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("in.fifo"));
    mkfifo(&d.join("out.fifo"));
    let made = run_in(
        d,
        &["-s", "hover", "--duration", "0.2", "--csv", "rec.csv", "-q"],
    );
    assert_eq!(made.status.code(), Some(0), "{}", stderr(&made));
    let cases: [&[&str]; 5] = [
        &["--replay", "in.fifo", "--csv", "o.csv"],
        &[
            "--replay",
            "rec.csv",
            "--replay-map",
            "in.fifo",
            "--csv",
            "o.csv",
        ],
        &["--scenario", "in.fifo", "--csv", "o.csv"],
        &["sweep", "in.fifo", "--out", "sw"],
        &["-s", "hover", "--duration", "0.2", "--csv", "out.fifo"],
    ];
    for (args, signal) in cases
        .iter()
        .zip(["-TERM", "-INT", "-TERM", "-INT", "-TERM"])
    {
        let child = spawn_in(d, args);
        std::thread::sleep(Duration::from_millis(600));
        common::send_signal(&child, signal);
        let signalled = Instant::now();
        let out = wait_within(child, Duration::from_secs(10));
        assert!(
            signalled.elapsed() < Duration::from_secs(3),
            "{args:?}: {:?} to stop",
            signalled.elapsed()
        );
        assert_eq!(out.status.code(), Some(130), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("stopped by a signal while waiting for the other end"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    assert_eq!(names(d), ["in.fifo", "out.fifo", "rec.csv"]);
}

#[test]
fn a_fifo_input_with_a_writer_is_still_read_whole() {
    // The other side: reading a FIFO on a thread must not
    // lose or reorder what a writer sends.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    mkfifo(&d.join("s.fifo"));
    let child = spawn_in(d, &["-s", "s.fifo", "--csv", "o.csv", "-q"]);
    let body = "duration = 0.25\n[initial]\nangular_velocity = [1.0, 0.0, 8.0]\n";
    std::fs::write(d.join("s.fifo"), body).unwrap();
    let out = wait_within(child, Duration::from_secs(20));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = std::fs::read_to_string(d.join("o.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 16,
        "header and 16 samples of 0.25 s at 60 fps"
    );
}

#[test]
fn ctrl_c_before_the_first_frame_keeps_the_old_video_not_an_empty_one() {
    // A GIF of 80 kB became a 39-byte GIF of no frame (an MP4
    // a 262-byte file of no stream) and the run said "every file written is
    // complete": a video with no frame was still renamed into place.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("a.gif"), "an earlier run's video").unwrap();
    // Frames only from t = 59.9 s: the main pass spends seconds before the
    // first frame, with the video already open.
    let child = spawn_in(
        d,
        &[
            "-s",
            "hover",
            "--duration",
            "60",
            "--dt",
            "1e-5",
            "--start",
            "59.9",
            "--size",
            "32x32",
            "--video",
            "a.gif",
        ],
    );
    let started = Instant::now();
    while !names(d).iter().any(|n| n.ends_with(".partial")) {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no video was opened"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    common::send_signal(&child, "-INT");
    let out = wait_within(child, Duration::from_secs(20));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(
        err.contains("stopped by a signal after 0 frames")
            && err.contains("not written, left as they were")
            && err.contains("a.gif"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("a.gif")).unwrap(),
        "an earlier run's video"
    );
    assert_eq!(names(d), ["a.gif"], "no temporary file left");
}

#[test]
fn a_csv_larger_than_its_disk_is_refused_not_written_until_full() {
    // Only frames were checked against the free space; an
    // 8.64e8-row CSV (220 GB against 74 GB free) just started writing.
    let Some(disk) = SmallDisk::mount() else {
        return;
    };
    let d = disk.dir.path();
    std::fs::write(d.join("h.csv"), "an earlier run's table\n").unwrap();
    let out = run_in(d, &["-s", "hover", "--duration", "600", "--csv", "h.csv"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("h.csv would take about") && err.contains("free"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("h.csv")).unwrap(),
        "an earlier run's table\n"
    );
    assert_eq!(names(d), ["h.csv"], "no temporary file left");
    drop(disk);
}

#[test]
fn the_step_limit_counts_the_run_to_end_not_the_whole_duration() {
    // The 1e10-step limit was checked before --end cut the
    // run, so a run of 0.3 s was refused for the 86400 s it would not run.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = [
        "-s",
        "hover",
        "--duration",
        "86400",
        "--dt",
        "1e-6",
        "--csv",
        "h.csv",
        "-q",
    ];
    let mut short = args.to_vec();
    short.extend(["--end", "0.01"]);
    let out = run_in(d, &short);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = std::fs::read_to_string(d.join("h.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "header, t = 0 (0.01 s at 60 fps)");
    let mut long = args.to_vec();
    long.extend(["--end", "20000"]);
    let out = run_in(d, &long);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--end") && err.contains("--allow-long-run"),
        "{err}"
    );
}

#[test]
fn turbulence_seeds_past_2_63_are_refused_not_clamped() {
    // Seeds 2^63 and 2^64 - 1 were clamped to 2^63 - 1 (the
    // same wind), and 2^64 gave "invalid type: integer ... as i128".
    let body = |seed: &str| {
        format!(
            "duration = 0.1\n[drag]\nrotor = true\n[wind]\nvelocity = [3.0, 0.0, 0.0]\n[wind.turbulence]\nw20 = 7.7\nseed = {seed}\n"
        )
    };
    for seed in [
        "9223372036854775808",
        "18446744073709551615",
        "18446744073709551616",
    ] {
        refused_parse(
            &body(seed),
            &["wind.turbulence.seed", "the largest whole number accepted"],
        );
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("g.toml"), body("9223372036854775807")).unwrap();
    let out = run_in(dir.path(), &["-s", "g.toml", "--csv", "g.csv", "-q"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "the largest seed runs: {}",
        stderr(&out)
    );
}

#[test]
fn a_ground_effect_clip_far_below_the_rotor_is_refused_not_flown() {
    // clip_height 1e-9 m exited 0 with the drone 1.7e12 m up,
    // and 1e-300 failed as "non-finite ... try a smaller dt": nothing
    // bounded the thrust factor at the clip.
    for clip in ["1e-9", "1e-300", "0.001"] {
        let body = format!(
            "duration = 1.0\n[rotors]\nrpm = [14000, 14000, 14000, 14000]\n[ground]\nheight = 0.0\n[ground_effect]\nclip_height = {clip}\n"
        );
        refused_parse(
            &body,
            &[
                "ground_effect.clip_height",
                "thrust factor at the clip",
                "at least",
            ],
        );
    }
}

#[test]
fn an_elastic_cable_going_slack_is_counted_and_its_stretch_reported() {
    // `slung-elastic` went slack three times in its first
    // second, but the summary said "0 cables gone slack" and gave the
    // inextensible cables' length error (0.0e0 m), meaningless here: only
    // inextensible cables' slackenings were counted.
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["-s", "slung-elastic", "--duration", "1", "--csv", "se.csv"],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let csv = std::fs::read_to_string(dir.path().join("se.csv")).unwrap();
    let slack_rows = csv
        .lines()
        .filter(|l| l.contains(",cable,") && l.ends_with(",0"))
        .count();
    assert!(slack_rows > 0, "the CSV shows slack rows");
    let line = err.lines().find(|l| l.starts_with("world:")).unwrap();
    let times: u64 = line
        .split("gone slack ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!(times >= 1, "{line}");
    assert!(
        line.contains("largest stretch of an elastic cable"),
        "{line}"
    );
    assert!(!line.contains("inextensible"), "{line}");
}

#[test]
fn a_closed_loop_run_that_loses_its_drone_says_so_and_exits_1() {
    // A 1 s motor lag let the drone fall about 42 m and end
    // upside down, and the run exited 0 with a summary about rotor limits
    // only: nothing compared the flight with its reference.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("s.toml"),
        "duration = 3.0\n[initial]\nposition = [0.0, 0.0, -1.0]\n[controller]\ntype = \"geometric\"\n\
         motor_time_constant = 1.0\n[reference]\ntype = \"setpoint\"\nposition = [1.0, 0.0, -1.0]\n",
    )
    .unwrap();
    let out = run_in(
        d,
        &[
            "-s", "s.toml", "--csv", "s.csv", "--frames", "f", "--size", "16x16",
        ],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("flight: largest |x - xd|") && err.contains("LOST:"),
        "{err}"
    );
    assert!(err.contains("error: the controller lost"), "{err}");
    let csv = std::fs::read_to_string(d.join("s.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 181, "the CSV is whole");
    let manifest = std::fs::read_to_string(d.join("f/manifest.json")).unwrap();
    assert!(
        manifest.contains("\"lost\"") && manifest.contains("\"finished\""),
        "{manifest}"
    );
    // The same flight with instant motors keeps its drone: exit 0, no `lost`.
    std::fs::write(
        d.join("ok.toml"),
        "duration = 3.0\n[initial]\nposition = [0.0, 0.0, -1.0]\n[controller]\ntype = \"geometric\"\n\
         [reference]\ntype = \"setpoint\"\nposition = [1.0, 0.0, -1.0]\n",
    )
    .unwrap();
    let out = run_in(d, &["-s", "ok.toml", "--csv", "ok.csv"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("flight: largest |x - xd|") && !err.contains("LOST"),
        "{err}"
    );
}

#[test]
fn a_replay_map_that_cannot_be_read_names_replay_map() {
    // A missing --replay-map was reported as "--replay: cannot
    // read nothere.toml", naming the wrong flag.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let made = run_in(
        d,
        &["-s", "hover", "--duration", "0.2", "--csv", "rec.csv", "-q"],
    );
    assert_eq!(made.status.code(), Some(0), "{}", stderr(&made));
    let out = run_in(
        d,
        &[
            "--replay",
            "rec.csv",
            "--replay-map",
            "nothere.toml",
            "--csv",
            "o.csv",
        ],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--replay-map: cannot read nothere.toml"),
        "{err}"
    );
    // Without --replay the mapping flags are refused, not ignored.
    let out = run_in(
        d,
        &[
            "-s",
            "hover",
            "--replay-map",
            "nothere.toml",
            "--csv",
            "x.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(!d.join("x.csv").exists());
}

#[test]
fn frames_or_plots_into_dash_are_refused_not_a_folder_named_dash() {
    // `--frames -` and `--plots -` made a folder named `-`,
    // where `--still -` is refused: `-` means standard output, one file.
    let dir = tempfile::tempdir().unwrap();
    for flag in ["--frames", "--plots"] {
        let out = run_in(dir.path(), &["-s", "hover", "--duration", "0.1", flag, "-"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{flag}: {err}");
        assert!(
            err.contains(flag) && err.contains("standard output"),
            "{err}"
        );
    }
    assert!(names(dir.path()).is_empty(), "nothing written");
}
