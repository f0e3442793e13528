//! `--frames` through the real binary: the files it writes and its errors.

use crate::common;

use common::{names, run_in, run_in_temp as quadframe, stderr};

use std::path::Path;
use std::process::Stdio;

#[test]
fn every_frame_exists_decodes_and_has_the_requested_size() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("new/sub");
    let out = quadframe(&[
        "--scenario",
        "spin",
        "--duration",
        "0.25",
        "--size",
        "200x120",
        "--frames",
        frames.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("adapter: "), "{}", stderr(&out));
    // 0.25 s at 60 fps: samples 0 to 15.
    // The frames, the caption beside the manifest, and the manifest.
    let expected: Vec<String> = std::iter::once("caption.txt".to_string())
        .chain((0..16).map(|k| format!("frame_{k:06}.png")))
        .chain(["manifest.json".to_string()])
        .collect();
    assert_eq!(names(&frames), expected);
    for name in &expected[1..17] {
        let img = image::open(frames.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!((img.width(), img.height()), (200, 120), "{name}");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(frames.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["scenario"], "spin");
    assert_eq!(manifest["frame_count"], 16);
    assert_eq!(manifest["fps"], 60);
    assert_eq!(manifest["width"], 200);
    assert_eq!(manifest["height"], 120);
    assert_eq!(manifest["integrator"], "rkmk4");
    assert_eq!(manifest["quadframe_version"], env!("CARGO_PKG_VERSION"));
    assert!(
        manifest["adapter"]["name"]
            .as_str()
            .is_some_and(|n| !n.is_empty())
    );
    assert!(manifest["drone_scale"].as_f64().is_some_and(|s| s >= 1.0));
    assert_eq!(manifest["vehicle"]["mass"], 0.027);
}

#[test]
fn frames_into_a_folder_with_old_frames_leave_exactly_the_new_run() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    for old in [
        "frame_000000.png",
        "frame_000003.png",
        "frame_000999.png",
        ".frame_000004.png.partial",
    ] {
        std::fs::write(dir.path().join(old), b"old run").unwrap();
    }
    std::fs::write(dir.path().join("notes.txt"), b"keep me").unwrap();
    std::fs::write(dir.path().join("frame_logo.png"), b"not a frame").unwrap();
    let out = quadframe(&[
        "--scenario",
        "hover",
        "--duration",
        "0.05",
        "--size",
        "64x36",
        "-q",
        "--frames",
        dir.path().to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        names(dir.path()),
        [
            "caption.txt",
            "frame_000000.png",
            "frame_000001.png",
            "frame_000002.png",
            "frame_000003.png",
            "frame_logo.png",
            "manifest.json",
            "notes.txt"
        ]
    );
    assert_eq!(
        std::fs::read(dir.path().join("notes.txt")).unwrap(),
        b"keep me"
    );
    assert!(
        image::open(dir.path().join("frame_000003.png")).is_ok(),
        "old frame 3 replaced"
    );
}

#[test]
fn a_malformed_size_is_bad_input() {
    for size in ["1280", "0x720", "axb", "1280x-1", "12.5x10"] {
        let out = quadframe(&["--scenario", "hover", "--size", size, "--frames", "unused"]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "--size {size}: {}",
            stderr(&out)
        );
        assert!(
            stderr(&out).contains("--size"),
            "--size {size}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn a_size_over_the_texture_limit_is_bad_input_and_names_the_limit() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let out = quadframe(&[
        "--scenario",
        "hover",
        "--size",
        "100000x16",
        "--frames",
        dir.path().join("f").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("texture limit of"), "{err}");
    assert!(
        !dir.path().join("f").exists(),
        "nothing written for a refused size"
    );
}

#[test]
fn no_adapter_fails_with_the_packages_to_install() {
    // WGPU_BACKEND narrows `auto` to an API that does not exist on Linux.
    if cfg!(not(target_os = "linux")) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = common::bin()
        .args([
            "--scenario",
            "hover",
            "--size",
            "64x36",
            "--frames",
            "unused-no-adapter",
        ])
        .current_dir(dir.path())
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("mesa-vulkan-drivers libvulkan1") && err.contains("libegl1 libgl1-mesa-dri"),
        "{err}"
    );
    assert!(!dir.path().join("unused-no-adapter").exists());
}

/// Start a long run writing frames into `frames` (inside `dir`), and wait
/// until its manifest says it is in progress.
fn start_long_run(dir: &Path, frames: &str) -> std::process::Child {
    let mut child = common::bin()
        .args([
            "--scenario",
            "spin",
            "--duration",
            "60",
            "--size",
            "64x36",
            "-q",
        ])
        .args(["--frames", frames])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let manifest = dir.join(frames).join("manifest.json");
    let started = std::time::Instant::now();
    while std::time::Instant::now() - started < std::time::Duration::from_secs(60) {
        if read_json(&manifest).is_some_and(|m| m["state"] == "in progress")
            && dir.join(frames).join("frame_000001.png").exists()
        {
            return child;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("the run did not start writing frames within 60 s");
}

fn read_json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

#[test]
fn a_second_run_into_a_frames_folder_in_use_is_refused_naming_the_first() {
    // Symptom: two runs into one folder both exited 0, their frames mixed
    // under one manifest. Cause: no lock on the frames folder.
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let mut first = start_long_run(dir.path(), "cc");
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "tumble",
            "--duration",
            "0.1",
            "--size",
            "64x36",
            "--frames",
            "cc",
        ],
    );
    let _ = first.kill();
    let _ = first.wait();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("in use by another quadframe run"), "{err}");
    assert!(
        err.contains(&format!("pid {}, scenario spin", first.id())),
        "{err}"
    );
    let manifest = read_json(&dir.path().join("cc/manifest.json")).unwrap();
    assert_eq!(
        manifest["scenario"], "spin",
        "the second run touched nothing"
    );
}

#[test]
fn a_killed_run_leaves_an_in_progress_manifest_not_the_old_one() {
    // Symptom: after SIGKILL the previous run's manifest stood over the new
    // frames. Cause: the manifest was only written at the end of a run.
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("k")).unwrap();
    std::fs::write(
        dir.path().join("k/manifest.json"),
        r#"{"scenario": "hover", "frame_count": 241, "interrupted": false}"#,
    )
    .unwrap();
    let mut run = start_long_run(dir.path(), "k");
    run.kill().unwrap(); // SIGKILL
    run.wait().unwrap();
    let manifest = read_json(&dir.path().join("k/manifest.json")).unwrap();
    assert_eq!(manifest["state"], "in progress");
    assert_eq!(manifest["scenario"], "spin");
    assert_eq!(manifest["pid"], run.id());
    // The next run takes the folder over (the dead run's lock is gone).
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "hover",
            "--duration",
            "0.05",
            "--size",
            "64x36",
            "-q",
            "--frames",
            "k",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let manifest = read_json(&dir.path().join("k/manifest.json")).unwrap();
    assert_eq!(manifest["state"], "finished");
    assert_eq!(manifest["frame_count"], 4);
    assert_eq!(
        names(&dir.path().join("k")).len(),
        6,
        "4 frames, the caption and the manifest"
    );
}

/// A `--frames` path that is not a folder to write frames into: made by
/// `plant`, refused with `message` before any frame, and left as `check`
/// finds it.
struct NotAFramesFolder {
    frames: &'static str,
    plant: fn(&Path),
    message: &'static str,
    check: fn(&Path),
}

#[test]
fn a_frames_path_that_is_not_a_frames_folder_is_refused_before_any_frame() {
    let cases = [
        // Symptom: `mkdir -p sl/frame_000001.png` broke the run midway,
        // frames 0 and 2 left and no manifest. Cause: the folder was not
        // checked first.
        NotAFramesFolder {
            frames: "sl",
            plant: |dir| std::fs::create_dir_all(dir.join("sl/frame_000001.png")).unwrap(),
            message: "frame_000001.png is a folder named like a frame",
            check: |dir| assert_eq!(names(&dir.join("sl")), ["frame_000001.png"]),
        },
        // Symptom: `--frames FILE` said "File exists (os error 17)". Cause:
        // the folder was created without looking at what the path was.
        NotAFramesFolder {
            frames: "plain",
            plant: |dir| std::fs::write(dir.join("plain"), b"mine").unwrap(),
            message: "plain is a regular file, not a folder",
            check: |dir| assert_eq!(std::fs::read(dir.join("plain")).unwrap(), b"mine"),
        },
    ];
    for case in cases {
        let dir = tempfile::tempdir().unwrap();
        (case.plant)(dir.path());
        let out = run_in(
            dir.path(),
            &[
                "-s",
                "spin",
                "--duration",
                "0.1",
                "--size",
                "64x36",
                "--frames",
                case.frames,
            ],
        );
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{}: {err}", case.frames);
        assert!(err.contains(case.message), "{}: {err}", case.frames);
        (case.check)(dir.path());
    }
}

#[test]
fn circle_frames_show_the_drone_over_its_dashed_reference() {
    use quadframe::render::RenderOptions;
    use quadframe::render::content::reference_path;
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("out");
    let out = quadframe(&[
        "--scenario",
        "circle",
        "--duration",
        "2",
        "--size",
        "480x270",
        "--frames",
        frames.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let last = image::open(frames.join("frame_000120.png"))
        .unwrap()
        .to_rgba8();
    // Lay the run out again as the binary did, to find the path on screen.
    let mut scenario = quadframe::scenario::Scenario::load("circle").unwrap();
    scenario.world.timing.duration = 2.0;
    let options = RenderOptions {
        width: 480,
        height: 270,
        ..RenderOptions::default()
    };
    let stage = quadframe::pipeline::frame_stage(&scenario, &options);
    assert!(stage.closed_loop);
    let camera = stage.camera_for(&Default::default());
    let reference = reference_path(&scenario.spec());
    assert_eq!(reference.len(), 121);
    // Dark grey, the reference's colour (85, 85, 85), or the trace over
    // it where the drone has flown it.
    let magenta = |p: &image::Rgba<u8>| {
        let [r, g, b, _] = p.0.map(i32::from);
        let grey = (60..=150).contains(&r) && (r - g).abs() <= 6 && (g - b).abs() <= 6;
        // or the flown trace's purple over it (the trace lies on top).
        grey || (r > g + 25 && b > g + 10)
    };
    let on = reference
        .iter()
        .filter(|p| {
            let (x, y, _) = camera.project(p.position);
            last.get_pixel_checked(x as u32, y as u32)
                .is_some_and(magenta)
        })
        .count();
    // Dashed over the whole half lap (the drone covers its own end).
    assert!(
        (30..110).contains(&on),
        "{on} of 121 reference points drawn"
    );
}

#[test]
fn thrust_arrows_are_drawn_with_the_flag_and_not_without() {
    common::require_adapter();
    // The annotation colour on the light background (navy, 20, 20, 140),
    // full or nearly: blue well above red and green, both dark.
    let navy = |p: &image::Rgba<u8>| {
        let [r, g, b, _] = p.0.map(i32::from);
        r < 80 && g < 80 && b > r + 60 && b > g + 60
    };
    let count = |flag: Option<&str>| {
        let dir = tempfile::tempdir().unwrap();
        let frames = dir.path().join("frames");
        let mut args = vec![
            "--scenario",
            "hover",
            "--duration",
            "0.05",
            "--size",
            "480x270",
            "--frames",
            frames.to_str().unwrap(),
        ];
        args.extend(flag);
        let out = run_in(dir.path(), &args);
        assert!(out.status.success(), "{}", stderr(&out));
        let last = image::open(frames.join("frame_000003.png"))
            .unwrap()
            .to_rgba8();
        last.pixels().filter(|p| navy(p)).count()
    };
    let (without, with) = (count(None), count(Some("--thrust-arrows")));
    assert!(
        with > without + 40,
        "{with} navy pixels with the flag, {without} without"
    );
}
