//! Stop signals through the real binary: SIGINT and SIGTERM mid-run leave
//! only complete files, a finished video and a manifest that says so.

use crate::common;

use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

use common::media::{gif_delays, have_ffmpeg, probe};
use common::{bin, frame_files, names, stderr};

/// Start a long run writing frames and a video, wait until `min_frames`
/// frames exist, then send `signal`.
fn interrupt(signal: &str, video: &str) -> (tempfile::TempDir, Output) {
    let dir = tempfile::tempdir().unwrap();
    let child: Child = bin()
        .args([
            "--scenario",
            "flip",
            "--duration",
            "600",
            "--size",
            "96x64",
            "--frames",
            "f",
            "--video",
            video,
        ])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let frames = dir.path().join("f");
    let started = Instant::now();
    while frames.read_dir().map(|d| d.count()).unwrap_or(0) < 20 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no frames appeared"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    common::send_signal(&child, signal);
    let signalled = Instant::now();
    let out = child.wait_with_output().unwrap();
    // "Within a second" of work; allow for a loaded CI machine.
    assert!(
        signalled.elapsed() < Duration::from_secs(5),
        "took {:?} to stop",
        signalled.elapsed()
    );
    (dir, out)
}

fn assert_clean_stop(dir: &Path, out: &Output, video: &str) {
    assert_eq!(out.status.code(), Some(130), "{}", stderr(out));
    assert!(
        stderr(out).contains("stopped by a signal"),
        "{}",
        stderr(out)
    );
    let frames_dir = dir.join("f");
    let files = frame_files(&frames_dir);
    assert!(files.len() >= 20);
    for name in &files {
        assert!(!name.ends_with(".partial"), "left {name}");
        image::open(frames_dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(frames_dir.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["interrupted"], true);
    assert_eq!(manifest["frame_count"], files.len() as u64);
    // The video was finished, with the same frames.
    let names = names(dir);
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
    let path = dir.join(video);
    if video.ends_with(".gif") {
        let (_, _, delays) = gif_delays(&path);
        assert_eq!(
            delays.len(),
            files.len().div_ceil(2),
            "every 2nd frame at 60 fps"
        );
    } else {
        let (count, ..) = probe(&path);
        assert_eq!(count, files.len() as u64);
    }
}

#[test]
fn sigint_mid_run_leaves_only_valid_files_and_exits_130() {
    common::require_adapter();
    let video = if have_ffmpeg() { "v.mp4" } else { "v.gif" };
    let (dir, out) = interrupt("-INT", video);
    assert_clean_stop(dir.path(), &out, video);
}

#[test]
fn sigterm_mid_run_finishes_the_gif() {
    common::require_adapter();
    let (dir, out) = interrupt("-TERM", "v.gif");
    assert_clean_stop(dir.path(), &out, "v.gif");
}
