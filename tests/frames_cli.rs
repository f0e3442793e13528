//! `--frames` through the real binary: the files it writes and its errors.

mod common;

use common::{names, stderr};

use std::path::Path;
use std::process::{Command, Output};

fn quadframe(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quadframe"))
        .args(args)
        .output()
        .expect("run quadframe")
}

#[test]
fn every_frame_exists_decodes_and_has_the_requested_size() {
    if !common::have_adapter() {
        return;
    }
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
    let expected: Vec<String> = (0..16)
        .map(|k| format!("frame_{k:06}.png"))
        .chain(["manifest.json".to_string()])
        .collect();
    assert_eq!(names(&frames), expected);
    for name in &expected[..16] {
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
    if !common::have_adapter() {
        return;
    }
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
    assert!(!Path::new("unused").exists());
}

#[test]
fn a_size_over_the_texture_limit_is_bad_input_and_names_the_limit() {
    if !common::have_adapter() {
        return;
    }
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
    let out = Command::new(env!("CARGO_BIN_EXE_quadframe"))
        .args([
            "--scenario",
            "hover",
            "--size",
            "64x36",
            "--frames",
            "unused-no-adapter",
        ])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("mesa-vulkan-drivers libvulkan1") && err.contains("libegl1 libgl1-mesa-dri"),
        "{err}"
    );
    assert!(!Path::new("unused-no-adapter").exists());
}
