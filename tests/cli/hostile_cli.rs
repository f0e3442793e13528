//! Hostile input and a hostile machine through the real binary:
//! a run too large for its disk, Ctrl-C in the camera's first pass, closed
//! and full standard streams, outputs that clash with each other or the
//! scenario file, output paths that cannot be written, a still beyond the
//! adapter, a pipe reader that goes away. Each is refused or handled
//! before any work, or ends cleanly.

use crate::common;

use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{SmallDisk, bin, frame_files, names, run_code as refused, stderr};

#[test]
fn a_run_that_cannot_fit_on_its_disk_is_refused_before_any_work() {
    // 864 million frames were accepted without a word, and
    // ran until the disk filled.
    let Some(disk) = SmallDisk::mount() else {
        return;
    };
    let frames = disk.dir.path().join("frames");
    let out = bin()
        .args([
            "-s",
            "tumble",
            "--duration",
            "4",
            "--size",
            "320x180",
            "--frames",
        ])
        .arg(&frames)
        .current_dir(disk.dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("frames into") && err.contains("free"), "{err}");
    assert!(!frames.exists(), "the folder was made before the refusal");
    drop(disk);
}

#[test]
fn ctrl_c_in_the_cameras_first_pass_stops_at_once_and_touches_nothing() {
    // The first pass ignored Ctrl-C for two minutes, then the
    // manifest said the run was not interrupted.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("long.toml"),
        "duration = 86400\nfps = 100\n",
    )
    .unwrap();
    let frames = dir.path().join("f");
    std::fs::create_dir(&frames).unwrap();
    std::fs::write(frames.join("frame_000000.png"), "an earlier run's frame").unwrap();
    let child = bin()
        .args(["-s", "long.toml", "--size", "16x16", "--frames", "f"])
        .current_dir(dir.path())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The first pass of 86.4 million steps takes several seconds.
    std::thread::sleep(Duration::from_millis(700));
    common::send_signal(&child, "-INT");
    let signalled = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        signalled.elapsed() < Duration::from_secs(3),
        "{:?}",
        signalled.elapsed()
    );
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("draws 8640001 frames"),
        "{}",
        stderr(&out)
    );
    assert_eq!(names(&frames), ["frame_000000.png"]);
    assert_eq!(
        std::fs::read_to_string(frames.join("frame_000000.png")).unwrap(),
        "an earlier run's frame"
    );
}

#[test]
fn a_closed_stderr_does_not_panic_the_run() {
    // `2>&1 >/dev/null | true` exited 101: eprintln! panics on
    // a closed pipe.
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .args([
            "-s",
            "spin",
            "--duration",
            "0.5",
            "--size",
            "160x90",
            "--frames",
            "x",
        ])
        .current_dir(dir.path())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take()); // the reader goes away: every write is EPIPE
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0));
    assert_eq!(frame_files(&dir.path().join("x")).len(), 31);
}

#[test]
fn stdout_and_stderr_on_a_full_disk_do_not_panic_the_run() {
    // Issue 9 #8 with both streams on a full disk (as /dev/full would be,
    // without touching a device file): diagnostics are dropped, the run's
    // own files are written.
    common::require_adapter();
    let Some(disk) = SmallDisk::mount() else {
        return;
    };
    let filler = disk.dir.path().join("filler");
    let _ = std::fs::write(&filler, vec![0u8; 2 << 20]); // fails when full, as meant
    let open = || {
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(disk.dir.path().join("streams"))
            .unwrap()
    };
    let dir = tempfile::tempdir().unwrap();
    let status = bin()
        .args([
            "-s",
            "spin",
            "--duration",
            "0.5",
            "--size",
            "160x90",
            "--frames",
            "x",
        ])
        .current_dir(dir.path())
        .stdout(open())
        .stderr(open())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    assert_eq!(frame_files(&dir.path().join("x")).len(), 31);
    drop(disk);
}

#[test]
fn outputs_that_would_overwrite_each_other_are_refused_naming_both_flags() {
    // `--csv same.png --still same.png` exited 0 with the CSV
    // gone; nothing compared the output paths.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("sub")).unwrap();
    for (args, flags) in [
        (
            &["--csv", "same.png", "--still", "sub/../same.png"][..],
            "--csv and --still",
        ),
        (
            &["--csv", "x.gif", "--video", "x.gif"][..],
            "--csv and --video",
        ),
        (
            &["--frames", "fc", "--csv", "fc/frame_000003.png"][..],
            "--csv and --frames",
        ),
        (
            &["--plots", "p", "--still", "p/position.png"][..],
            "--still and --plots",
        ),
    ] {
        let mut all = vec!["-s", "spin", "--duration", "0.2"];
        all.extend_from_slice(args);
        let (code, err) = refused(d, &all);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(flags), "{args:?}: {err}");
    }
    assert_eq!(names(d), ["sub"], "something was written");
}

#[test]
fn an_output_over_the_scenario_file_is_refused_and_the_file_kept() {
    // `-s my.toml --csv my.toml` destroyed the scenario.
    let dir = tempfile::tempdir().unwrap();
    let text = quadframe::scenario::BUILT_IN[2].1;
    std::fs::write(dir.path().join("my.toml"), text).unwrap();
    let (code, err) = refused(
        dir.path(),
        &["-s", "my.toml", "--duration", "0.2", "--csv", "./my.toml"],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--csv") && err.contains("scenario file"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("my.toml")).unwrap(),
        text
    );
}

#[test]
fn an_output_that_is_a_folder_is_refused_before_the_run() {
    // `--video dirx.mp4` with a folder of that name failed
    // with exit 1 only after the whole render.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("dirx.gif")).unwrap();
    std::fs::write(dir.path().join("plain"), "").unwrap();
    for (args, what) in [
        (&["--video", "dirx.gif"][..], "is an existing folder"),
        (&["--csv", "dirx.gif"][..], "is an existing folder"),
        (
            &["--frames", "plain"][..],
            "is a regular file, not a folder",
        ),
        (&["--csv", "plain/run.csv"][..], "plain is a regular file"),
    ] {
        let mut all = vec!["-s", "spin", "--duration", "0.2", "--size", "160x90"];
        all.extend_from_slice(args);
        let started = Instant::now();
        let (code, err) = refused(dir.path(), &all);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
        assert!(started.elapsed() < Duration::from_secs(20));
    }
}

#[test]
fn a_still_beyond_the_texture_limit_is_refused_before_any_other_output() {
    // The still was refused only after every other output was
    // written (cli.rs:304 against cli.rs:325).
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let (code, err) = refused(
        dir.path(),
        &[
            "-s",
            "spin",
            "--duration",
            "0.2",
            "--csv",
            "c.csv",
            "--still",
            "s.png",
            "--still-size",
            "40000x100",
        ],
    );
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("texture limit"), "{err}");
    assert!(!dir.path().join("c.csv").exists());
}

#[test]
fn a_csv_on_stdout_whose_reader_goes_away_ends_the_run_quietly() {
    // `--csv - | head -1` exited 1 with "cannot write -: Broken pipe": the
    // reader has had what it wanted, so the run ends cleanly (as ripgrep).
    use std::io::BufRead;
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .args(["-s", "spin", "--duration", "600", "--csv", "-"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut header = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut header)
        .unwrap();
    assert!(header.starts_with("t,x,y,z,"), "{header}");
    let out = child.wait_with_output().unwrap(); // the reader is dropped
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(!stderr(&out).contains("error"), "{}", stderr(&out));
}
