//! `--replay` through the real binary: quadframe's own CSV
//! round trip, the frame conversion, the presets on the files in
//! tests/data, irregular times, and the bad files refused with their row
//! and column (read through the library's reader, one through the
//! binary for its exit code). (Over 400 lines: the whole of the replay's face, one
//! helper set; the library's own tests are in src/replay.)

use crate::common;

use std::path::{Path, PathBuf};

use common::{frame_files, require_adapter};
use nalgebra::{Matrix3, Rotation3, Vector3};
use quadframe::replay::{self, Preset, Source};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

use common::{run_ok as ok, run_refused as refused};

/// The rows of a quadframe CSV, as numbers.
fn rows(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// R of a CSV row (columns r11..r33).
fn rotation(row: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&row[10..19])
}

fn rz(deg: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians()).into_inner()
}

fn ry(deg: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), deg.to_radians()).into_inner()
}

/// Every frame of `a` against the one of the same name in `b`, within the
/// golden tolerance (mean at most 0.45, 99.7th percentile at most 48).
fn assert_same_frames(a: &Path, b: &Path) {
    let names = frame_files(a);
    assert!(!names.is_empty());
    assert_eq!(names, frame_files(b));
    for name in names {
        let x = image::open(a.join(&name)).unwrap().to_rgba8();
        let y = image::open(b.join(&name)).unwrap().to_rgba8();
        assert_eq!(x.dimensions(), y.dimensions(), "{name}");
        let (mean, p997, _) = common::difference(x.as_raw(), y.as_raw());
        assert!(
            mean <= 0.45 && p997 <= 48,
            "{name}: mean {mean}, p99.7 {p997}"
        );
    }
}

#[test]
fn own_columns_are_the_csv_writers() {
    assert_eq!(
        quadframe::replay::OWN_COLUMNS,
        quadframe::output::csv::COLUMNS
    );
    assert_eq!(
        quadframe::replay::OWN_STATE_COLUMNS,
        quadframe::output::csv::STATE_COLUMNS
    );
}

#[test]
fn a_replayed_quadframe_csv_writes_the_same_csv() {
    let dir = tempfile::tempdir().unwrap();
    ok(
        dir.path(),
        &["--scenario", "spin", "--csv", "spin.csv", "-q"],
    );
    ok(
        dir.path(),
        &["--replay", "spin.csv", "--csv", "again.csv", "-q"],
    );
    let a = std::fs::read(dir.path().join("spin.csv")).unwrap();
    let b = std::fs::read(dir.path().join("again.csv")).unwrap();
    assert!(a == b, "the replay's CSV differs from the run's");
}

#[test]
fn a_replayed_quadframe_csv_draws_the_frames_of_the_run() {
    require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let small = ["--size", "320x180", "--every", "40", "-q"];
    let mut run = vec!["--scenario", "spin", "--csv", "spin.csv", "--frames", "run"];
    run.extend(small);
    ok(dir.path(), &run);
    let mut replay = vec!["--replay", "spin.csv", "--frames", "replay"];
    replay.extend(small);
    ok(dir.path(), &replay);
    assert_eq!(frame_files(&dir.path().join("run")).len(), 7);
    assert_same_frames(&dir.path().join("run"), &dir.path().join("replay"));
}

/// A tumbling climb, in ENU/FLU and its NED/FRD twin (`P R Q`, by hand):
/// both files are named `twin.csv`, in folders `enu/` and `ned/`.
fn write_twins(dir: &Path) {
    let p = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    let q = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    let header = "time,px,py,pz,m11,m12,m13,m21,m22,m23,m31,m32,m33";
    let (mut enu, mut ned) = (vec![header.to_string()], vec![header.to_string()]);
    for k in 0..40 {
        let t = f64::from(k) * 0.05;
        let r = Rotation3::from_euler_angles(0.4 * t, -0.3 * t, 1.1 * t).into_inner();
        let x = Vector3::new(0.5 * t, -0.2 * t, 0.3 * t);
        let line = |x: Vector3<f64>, r: Matrix3<f64>| {
            let entries: Vec<String> = r.transpose().iter().map(f64::to_string).collect();
            format!("{t},{},{},{},{}", x.x, x.y, x.z, entries.join(","))
        };
        enu.push(line(x, r));
        ned.push(line(Vector3::new(x.y, x.x, -x.z), p * r * q));
    }
    let columns = "time = \"time\"\nposition = [\"px\", \"py\", \"pz\"]\nmatrix = [\"m11\", \"m12\", \"m13\", \"m21\", \"m22\", \"m23\", \"m31\", \"m32\", \"m33\"]\n";
    for (frame, rows) in [("enu", enu), ("ned", ned)] {
        std::fs::create_dir_all(dir.join(frame)).unwrap();
        std::fs::write(dir.join(frame).join("twin.csv"), rows.join("\n") + "\n").unwrap();
        let map = format!("{columns}frame = \"{frame}\"\n");
        std::fs::write(dir.join(frame).join("map.toml"), map).unwrap();
    }
}

#[test]
fn an_enu_file_and_its_ned_twin_give_the_same_poses_and_frames() {
    let dir = tempfile::tempdir().unwrap();
    write_twins(dir.path());
    for frame in ["enu", "ned"] {
        let here = dir.path().join(frame);
        ok(
            &here,
            &[
                "--replay",
                "twin.csv",
                "--replay-map",
                "map.toml",
                "--csv",
                "out.csv",
                "-q",
            ],
        );
    }
    let enu = std::fs::read(dir.path().join("enu/out.csv")).unwrap();
    let ned = std::fs::read(dir.path().join("ned/out.csv")).unwrap();
    assert!(
        enu == ned,
        "the ENU file and its NED twin replay differently"
    );
    require_adapter();
    for frame in ["enu", "ned"] {
        let args = [
            "--replay",
            "twin.csv",
            "--replay-map",
            "map.toml",
            "--frames",
            "f",
            "--size",
            "320x180",
            "--every",
            "30",
            "-q",
        ];
        ok(&dir.path().join(frame), &args);
    }
    assert_same_frames(&dir.path().join("enu/f"), &dir.path().join("ned/f"));
}

#[test]
fn the_crazyflie_preset_replays_a_cfclient_log_to_every_output() {
    // Climbing north-east (ENU x 0.2 t, y 0.1 t, z 0.5 t), pitch logged
    // as +10 deg (nose up, the firmware's legacy sign), yaw 90 + 30 t deg.
    let dir = tempfile::tempdir().unwrap();
    let log = data("crazyflie-log.csv");
    let mut args = vec![
        "--replay",
        log.to_str().unwrap(),
        "--replay-preset",
        "crazyflie",
        "--csv",
        "out.csv",
        "-q",
    ];
    require_adapter();
    args.extend([
        "--frames",
        "f",
        "--video",
        "v.gif",
        "--still",
        "s.png",
        "--plots",
        "p",
        "--size",
        "160x90",
        "--still-size",
        "480x320",
    ]);
    ok(dir.path(), &args);
    let out = rows(&dir.path().join("out.csv"));
    assert_eq!(out.len(), 38, "0.618 s of log at 60 fps");
    for row in &out {
        let t = row[0];
        let want = Vector3::new(0.1 * t, 0.2 * t, -0.5 * t);
        assert!(
            (Vector3::new(row[1], row[2], row[3]) - want).amax() < 1e-12,
            "t = {t}"
        );
        // ENU yaw 90 + a is NED yaw -a; the pitch, nose up, is +10 in NED.
        let r = rz(-30.0 * t) * ry(10.0);
        assert!(
            (rotation(row) - r).amax() < 1e-9,
            "t = {t}: {}",
            rotation(row)
        );
        assert_eq!(&row[22..30], &[0.0; 8], "rotor speeds and command are zero");
    }
    assert_eq!(frame_files(&dir.path().join("f")).len(), 38);
    for file in ["v.gif", "s.png", "p/position.png"] {
        assert!(dir.path().join(file).is_file(), "{file}");
    }
}

#[test]
fn the_rotorpy_preset_reads_its_csv() {
    // Rows at t = k / 100 (so at --fps 100 each sample is a row): ENU
    // (cos t, sin t, 0.3 t), yawing at 1 rad/s, quaternion x, y, z, w.
    let dir = tempfile::tempdir().unwrap();
    let file = data("rotorpy-state.csv");
    let args = [
        "--replay",
        file.to_str().unwrap(),
        "--replay-preset",
        "rotorpy",
        "--fps",
        "100",
        "--csv",
        "out.csv",
        "-q",
    ];
    ok(dir.path(), &args);
    let out = rows(&dir.path().join("out.csv"));
    assert_eq!(out.len(), 101);
    for row in &out {
        let t = row[0];
        assert_eq!(
            [row[1], row[2], row[3]],
            [t.sin(), t.cos(), -0.3 * t],
            "t = {t}"
        );
        let r = rz(90.0 - t.to_degrees());
        assert!((rotation(row) - r).amax() < 1e-12, "t = {t}");
    }
}

#[test]
fn irregular_timestamps_interpolate_to_exact_positions_at_the_frame_times() {
    let dir = tempfile::tempdir().unwrap();
    let times = [0.0, 0.013, 0.09, 0.1, 0.31, 0.47, 0.5];
    let mut text = String::from("ts,a,b,c\n");
    for t in times {
        text.push_str(&format!("{},{},{},{}\n", t * 1e6, 3.0 * t, -t, 0.25 * t));
    }
    std::fs::write(dir.path().join("line.csv"), text).unwrap();
    let map = "time = \"ts\"\ntime_unit = \"us\"\nposition = [\"a\", \"b\", \"c\"]\n";
    std::fs::write(dir.path().join("map.toml"), map).unwrap();
    let args = [
        "--replay",
        "line.csv",
        "--replay-map",
        "map.toml",
        "--fps",
        "20",
        "--csv",
        "out.csv",
        "-q",
    ];
    ok(dir.path(), &args);
    let out = rows(&dir.path().join("out.csv"));
    assert_eq!(out.len(), 11);
    for (k, row) in out.iter().enumerate() {
        let t = k as f64 / 20.0;
        assert_eq!(row[0], t);
        let want = [3.0 * t, -t, 0.25 * t];
        for (got, want) in row[1..4].iter().zip(want) {
            assert!((got - want).abs() < 1e-14, "t = {t}: {got} against {want}");
        }
        // The chord's velocity: the motion's own.
        assert!((row[4] - 3.0).abs() < 1e-12 && (row[5] + 1.0).abs() < 1e-12);
        assert_eq!(rotation(row), Matrix3::identity(), "no attitude: level");
    }
}

#[test]
fn a_gap_is_reported_with_its_lines() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("t,x,y,z\n");
    for t in [0.0, 0.01, 0.02, 0.03, 0.04, 0.5, 0.51, 0.52] {
        text.push_str(&format!("{t},0,0,0\n"));
    }
    std::fs::write(dir.path().join("gap.csv"), text).unwrap();
    std::fs::write(
        dir.path().join("m.toml"),
        "time = \"t\"\nposition = [\"x\", \"y\", \"z\"]\n",
    )
    .unwrap();
    let err = ok(
        dir.path(),
        &[
            "--replay",
            "gap.csv",
            "--replay-map",
            "m.toml",
            "--csv",
            "o.csv",
        ],
    );
    assert!(
        err.contains("a gap of 0.460000 s between line 6 (t = 0.04 s) and line 7"),
        "{err}"
    );
}

/// The error of the recording at `path`, read through the library as
/// `--replay` reads it with `source`; fails where it is accepted.
fn unreadable(path: &Path, source: &Source) -> String {
    match replay::read_csv(path, source) {
        Ok(_) => panic!("accepted: {}", path.display()),
        Err(e) => format!("{:#}", anyhow::Error::new(e)),
    }
}

/// A rotorpy-style file with `row` in place of its second data row, read
/// as `--replay bad.csv --replay-preset rotorpy` reads it; the error.
fn bad_rotorpy(dir: &Path, row: &str) -> String {
    let text =
        format!(",time,x,y,z,qx,qy,qz,qw\n0,0.0,0,0,0,0,0,0,1\n{row}\n2,0.2,0,0,0,0,0,0,1\n");
    std::fs::write(dir.join("bad.csv"), text).unwrap();
    unreadable(&dir.join("bad.csv"), &Source::Preset(Preset::Rotorpy))
}

#[test]
fn bad_files_are_refused_with_their_row_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Text in a number column: line 3, field 4 (`y`).
    let err = bad_rotorpy(d, "1,0.1,0,north,0,0,0,0,1");
    assert!(
        err.contains("bad.csv:3:4: column `y`: expected a number, got `north`"),
        "{err}"
    );
    // A quaternion of zero length, named by its columns.
    let err = bad_rotorpy(d, "1,0.1,0,0,0,0,0,0,0");
    assert!(
        err.contains("bad.csv:3:6: columns `qx`, `qy`, `qz`, `qw`: a quaternion of zero length"),
        "{err}"
    );
    // Time going backwards.
    let err = bad_rotorpy(d, "1,-0.1,0,0,0,0,0,0,1");
    assert!(
        err.contains("bad.csv:3:2: column `time`: time goes backwards"),
        "{err}"
    );
    // A non-finite value: refused, not skipped.
    let err = bad_rotorpy(d, "1,0.1,NaN,0,0,0,0,0,1");
    assert!(
        err.contains("bad.csv:3:3: column `x`: `NaN` is not a finite number"),
        "{err}"
    );
    // A missing column: the header's line, and what it has.
    std::fs::write(d.join("short.csv"), "time,x,y\n0,0,0\n1,0,0\n").unwrap();
    let err = unreadable(&d.join("short.csv"), &Source::Preset(Preset::Rotorpy));
    assert!(
        err.contains(
            "short.csv:1:1: no column `z` (the position) in the header; it has: time, x, y"
        ),
        "{err}"
    );
    // A row with a field too few.
    let err = bad_rotorpy(d, "1,0.1,0,0,0,0,0,1");
    assert!(
        err.contains("bad.csv:3:1: a row of 8 fields, where the header has 9"),
        "{err}"
    );
    // A world's long-form CSV: one vehicle only (through the binary, which
    // exits 2 on a bad recording).
    std::fs::write(d.join("world.csv"), "t,body,kind,x\n0,a,vehicle,0\n").unwrap();
    let err = refused(d, &["--replay", "world.csv"]);
    assert!(err.contains("world.csv:1:1: is a world's CSV"), "{err}");
    // Another tool's file with no mapping.
    let err = unreadable(&d.join("short.csv"), &Source::Own);
    assert!(
        err.contains("short.csv:1:1: is not a quadframe CSV"),
        "{err}"
    );
}

#[test]
fn a_bad_mapping_file_is_refused_with_its_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("a.csv"), "t,x,y,z\n0,0,0,0\n1,0,0,0\n").unwrap();
    std::fs::write(
        d.join("m.toml"),
        "time = \"t\"\nposition = [\"x\", \"y\", \"z\"]\ntime_unit = \"h\"\n",
    )
    .unwrap();
    let err = refused(d, &["--replay", "a.csv", "--replay-map", "m.toml"]);
    assert!(err.contains("m.toml:3:"), "{err}");
}

#[test]
fn replay_refuses_the_flags_of_a_simulation() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.csv"), "t,x,y,z\n0,0,0,0\n1,0,0,0\n").unwrap();
    for flag in [
        ["--dt", "0.01"],
        ["--scenario", "spin"],
        ["--integrator", "lgvi"],
    ] {
        let err = refused(dir.path(), &["--replay", "a.csv", flag[0], flag[1]]);
        assert!(err.contains("cannot be used with"), "{flag:?}: {err}");
    }
    let err = refused(dir.path(), &["--replay", "a.csv", "--replay-preset", "px4"]);
    assert!(err.contains("expected one of crazyflie, rotorpy"), "{err}");
}

#[test]
fn a_replay_never_overwrites_its_recording() {
    let dir = tempfile::tempdir().unwrap();
    ok(dir.path(), &["--scenario", "hover", "--csv", "h.csv", "-q"]);
    let err = refused(dir.path(), &["--replay", "h.csv", "--csv", "h.csv"]);
    assert!(err.contains("would overwrite"), "{err}");
}
