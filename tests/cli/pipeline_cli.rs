//! The streaming pipeline through the real binary: each output kind
//! decoded, the time window, the default output, failures on the way out,
//! and flat memory (stop signals: `tests/cli/signals_cli.rs`).

use crate::common;

use common::media::{gif_delays, have_ffmpeg, probe};
use common::{bin, frame_files, names, run_in, stderr};

use std::process::Output;

#[test]
fn frames_gif_and_mp4_come_from_one_run() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let mp4 = have_ffmpeg();
    let mut args = vec![
        "--scenario",
        "tumble",
        "--duration",
        "0.5",
        "--fps",
        "20",
        "--size",
        "160x90",
        "--frames",
        "frames",
        "--video",
        "run.gif",
    ];
    let out = run_in(dir.path(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    // 0.5 s at 20 fps: samples 0..=10.
    assert_eq!(frame_files(&dir.path().join("frames")).len(), 11);
    let (w, h, delays) = gif_delays(&dir.path().join("run.gif"));
    assert_eq!((w, h), (160, 90));
    assert_eq!(delays.len(), 11);
    assert!(
        delays.iter().all(|&d| d == 5),
        "20 fps is 5 cs a frame: {delays:?}"
    );
    // The GIF's first frame is the first PNG, quantised.
    let png = image::open(dir.path().join("frames/frame_000000.png"))
        .unwrap()
        .to_rgba8();
    let gif_first = {
        use image::AnimationDecoder;
        let file =
            std::io::BufReader::new(std::fs::File::open(dir.path().join("run.gif")).unwrap());
        let frames = image::codecs::gif::GifDecoder::new(file)
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        frames[0].buffer().clone()
    };
    let mean: f64 = png
        .as_raw()
        .iter()
        .zip(gif_first.as_raw())
        .map(|(a, b)| f64::from(a.abs_diff(*b)))
        .sum::<f64>()
        / png.as_raw().len() as f64;
    assert!(
        mean < 4.0,
        "GIF frame differs from the PNG by {mean} on average"
    );
    let stderr_text = stderr(&out);
    assert!(stderr_text.contains("11 frames in"), "{stderr_text}");
    assert!(stderr_text.contains("written to"), "{stderr_text}");

    if mp4 {
        *args.last_mut().unwrap() = "run.mp4";
        let out = run_in(dir.path(), &args);
        assert!(out.status.success(), "{}", stderr(&out));
        let (count, w, h, duration) = probe(&dir.path().join("run.mp4"));
        assert_eq!((count, w, h), (11, 160, 90));
        assert!((duration - 11.0 / 20.0).abs() < 0.06, "duration {duration}");
    }
    assert!(
        names(dir.path()).iter().all(|n| !n.ends_with(".partial")),
        "{:?}",
        names(dir.path())
    );
}

#[test]
fn start_end_and_every_choose_the_frames() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "--scenario",
            "spin",
            "--fps",
            "20",
            "--start",
            "0.5",
            "--end",
            "1.5",
            "--every",
            "3",
            "--size",
            "96x64",
            "--frames",
            "w",
            "--csv",
            "w.csv",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // Samples 10..=30 (t = 0.5 .. 1.5 s at 20 fps), every third: 10, 13, ..., 28.
    assert_eq!(frame_files(&dir.path().join("w")).len(), 7);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("w/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["frame_count"], 7);
    assert_eq!(manifest["every"], 3);
    assert_eq!(manifest["start_s"], 0.5);
    assert_eq!(manifest["interrupted"], false);
    // The CSV covers the whole simulated span, 0 to --end.
    let csv = std::fs::read_to_string(dir.path().join("w.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 31);
    assert!(csv.lines().last().unwrap().starts_with("1.5,"));

    for (flag, value) in [("--end", "99"), ("--start", "-1"), ("--every", "0")] {
        let out = run_in(
            dir.path(),
            &["--scenario", "spin", "--frames", "x", flag, value],
        );
        assert_eq!(
            out.status.code(),
            Some(2),
            "{flag} {value}: {}",
            stderr(&out)
        );
        assert!(stderr(&out).contains(flag), "{}", stderr(&out));
    }
}

#[test]
fn with_no_output_flag_frames_go_to_out_scenario() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "--scenario",
            "hover",
            "--duration",
            "0.1",
            "--size",
            "64x48",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let frames = dir.path().join("out/hover");
    assert_eq!(frame_files(&frames).len(), 7);
    assert!(frames.join("manifest.json").exists());
    assert!(stderr(&out).contains("out/hover"), "{}", stderr(&out));
    // A clean run says nothing that reads as an error (libwayland's
    // XDG_RUNTIME_DIR complaint on headless machines used to).
    assert!(!stderr(&out).contains("error"), "{}", stderr(&out));
}

#[test]
fn missing_ffmpeg_is_said_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let empty = tempfile::tempdir().unwrap();
    let out = bin()
        .args([
            "--scenario",
            "spin",
            "--video",
            "v.mp4",
            "--frames",
            "f",
            "--csv",
            "c.csv",
        ])
        .current_dir(dir.path())
        .env("PATH", empty.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("ffmpeg") && err.contains("apt-get install ffmpeg"),
        "{err}"
    );
    assert!(err.contains(".gif"), "names the GIF alternative: {err}");
    assert!(
        names(dir.path()).is_empty(),
        "no work done: {:?}",
        names(dir.path())
    );
}

#[test]
fn ffmpeg_failing_mid_run_reports_its_stderr() {
    common::require_adapter();
    // A stand-in ffmpeg that takes some input, complains and dies.
    let dir = tempfile::tempdir().unwrap();
    let bin_dir = tempfile::tempdir().unwrap();
    let fake = bin_dir.path().join("ffmpeg");
    std::fs::write(
        &fake,
        "#!/bin/sh\nhead -c 100000 >/dev/null\necho 'Conversion failed: simulated encoder crash' >&2\nexit 1\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:/usr/bin:/bin", bin_dir.path().display());
    let out = bin()
        .args(["--scenario", "spin", "--size", "160x90", "--video", "v.mp4"])
        .current_dir(dir.path())
        .env("PATH", path)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("simulated encoder crash"),
        "{}",
        stderr(&out)
    );
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

#[test]
fn an_output_folder_that_cannot_be_created_is_named() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("plain-file"), b"not a folder").unwrap();
    for flag in ["--frames", "--video", "--csv"] {
        let target = match flag {
            "--video" => "plain-file/v.gif",
            "--csv" => "plain-file/c.csv",
            _ => "plain-file/frames",
        };
        let out = run_in(dir.path(), &["--scenario", "hover", flag, target]);
        // Bad input, found before any work.
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", stderr(&out));
        assert!(stderr(&out).contains("plain-file"), "{}", stderr(&out));
    }
    assert_eq!(names(dir.path()), ["plain-file"]);
}

/// Peak memory from the closing line, bytes.
fn peak_memory(out: &Output) -> f64 {
    let err = stderr(out);
    let tail = err
        .rsplit("peak memory ")
        .next()
        .unwrap_or_else(|| panic!("no peak memory in: {err}"));
    let mut words = tail.split_whitespace();
    let value: f64 = words.next().unwrap().parse().unwrap();
    let unit = match words.next().unwrap() {
        "GB" => 1024.0 * 1024.0 * 1024.0,
        "MB" => 1024.0 * 1024.0,
        "kB" => 1024.0,
        _ => 1.0,
    };
    value * unit
}

#[test]
fn a_long_run_peaks_at_the_memory_of_a_short_one() {
    common::require_adapter();
    // 60 against 3000 frames (the trace fills its 2048 points and starts
    // decimating). Everything in flight is bounded, so the peak must not
    // grow with the run: allow 15% + 8 MB for allocator noise.
    let dir = tempfile::tempdir().unwrap();
    let run = |duration: &str| {
        let out = run_in(
            dir.path(),
            &[
                "--scenario",
                "flip",
                "--duration",
                duration,
                "--size",
                "128x72",
                "--video",
                "v.gif",
                "--frames",
                "f",
                "--plots",
                "p",
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        peak_memory(&out)
    };
    let short = run("1");
    let long = run("50");
    println!("peak memory: short {short:.0} B, long {long:.0} B");
    assert!(
        long <= short * 1.15 + 8.0 * 1024.0 * 1024.0,
        "short run {short} B, long run {long} B"
    );
}

#[test]
fn a_full_disk_stops_the_run_naming_the_file_and_leaves_no_truncated_file() {
    common::require_adapter();
    let Some(disk) = common::SmallDisk::mount() else {
        return;
    };
    let frames = disk.dir.path().join("frames");
    // One second at 320x180 passes the up-front space check (61 frames of
    // at least 0.25 B a pixel is under 1 MB) but takes about 4 MB.
    let out = bin()
        .args([
            "--scenario",
            "tumble",
            "--duration",
            "1",
            "--size",
            "320x180",
            "--frames",
        ])
        .arg(&frames)
        .current_dir(disk.dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains(frames.to_str().unwrap()),
        "names the path: {err}"
    );
    assert!(err.contains("No space left"), "{err}");
    // What is there under a final name is whole.
    for name in frame_files(&frames) {
        assert!(!name.ends_with(".partial"), "left {name}");
        image::open(frames.join(&name)).unwrap_or_else(|e| panic!("{name} is truncated: {e}"));
    }
    drop(disk);
}
