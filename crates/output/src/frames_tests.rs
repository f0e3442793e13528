//! Tests of the frame writer: names, the folder checks, the lock, the
//! manifest's states. Everything inside a temporary folder.

use super::*;
use crate::lock::LOCK_NAME;
use crate::manifest::{AdapterInfo, MANIFEST_NAME};

fn manifest() -> Manifest {
    Manifest {
        scenario: "spin".into(),
        description: "a test".into(),
        vehicle: crate::sim::VehicleParams::default(),
        integrator: "rkmk4".into(),
        step_s: 1e-3,
        duration_s: 1.0,
        fps: 60,
        start_s: 0.0,
        every: 1,
        width: 8,
        height: 4,
        frame_count: 0,
        interrupted: false,
        adapter: AdapterInfo::default(),
        msaa_samples: 1,
        view: "iso".into(),
        camera: "fixed".into(),
        background: "light".into(),
        caption: "A test run.".into(),
        title: "short".into(),
        drone_scale: 1.0,
        grid_spacing_m: 1.0,
        body_axis_length_m: 0.1,
        inertial_axis_length_m: 0.2,
        world: None,
        lost: Vec::new(),
    }
}

fn read_manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(MANIFEST_NAME)).unwrap()).unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

fn write_three(writer: &mut FrameWriter) {
    for index in 0..3 {
        writer
            .write(index, 8, 4, vec![index as u8; 4 * 8 * 4])
            .unwrap();
    }
}

#[test]
fn frame_pattern() {
    assert!(is_frame_name("frame_000000.png"));
    assert!(is_frame_name("frame_1234567.png"));
    assert!(is_frame_name(".frame_000003.png.partial"));
    assert!(is_frame_name(".frame_000003.png.x7Ab9Q.partial"));
    assert!(!is_frame_name("frame_12.png"));
    assert!(!is_frame_name("frame_00000a.png"));
    assert!(!is_frame_name("notes.txt"));
    assert!(!is_frame_name("myframe_000000.png"));
    assert!(!is_frame_name("manifest.json"));
    assert!(!is_frame_name(LOCK_NAME));
    // The manifest's pattern, the names written and the names recognised
    // come from one rule.
    assert_eq!(
        FRAME_PATTERN,
        format!("{FRAME_PREFIX}%0{FRAME_DIGITS}d{FRAME_SUFFIX}")
    );
    assert_eq!(frame_name(42), "frame_000042.png");
    assert!(is_frame_name(&frame_name(u64::MAX)));
}

#[test]
fn writes_frames_and_clears_old_ones_only() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("frame_000099.png"), b"old").unwrap();
    std::fs::write(dir.path().join("keep.txt"), b"mine").unwrap();
    let mut writer = FrameWriter::create(dir.path(), 2, "spin").unwrap();
    write_three(&mut writer);
    let (stats, path) = writer.finish(manifest()).unwrap();
    assert_eq!(stats.frames, 3);
    assert_eq!(path, dir.path().join(MANIFEST_NAME));
    assert_eq!(
        names(dir.path()),
        [
            "caption.txt",
            "frame_000000.png",
            "frame_000001.png",
            "frame_000002.png",
            "keep.txt",
            "manifest.json"
        ]
    );
    // The caption beside the manifest, as the manifest holds it.
    let caption = std::fs::read_to_string(dir.path().join("caption.txt")).unwrap();
    assert_eq!(caption, "A test run.\n");
    let img = image::open(dir.path().join("frame_000002.png")).unwrap();
    assert_eq!((img.width(), img.height()), (8, 4));
    let m = read_manifest(dir.path());
    assert_eq!(m["frame_count"], 3);
    assert_eq!(m["state"], "finished");
    assert_eq!(m["frame_pattern"], "frame_%06d.png");
    assert_eq!(m["scenario"], "spin");
    assert_eq!(m["vehicle"]["mass"], 0.027);
}

#[test]
fn a_second_run_into_a_locked_folder_is_refused_naming_the_first() {
    // Symptom: two runs into one frames folder mixed their frames under one
    // manifest. Cause: nothing kept a second run out of a folder in use.
    let dir = tempfile::tempdir().unwrap();
    let mut first = FrameWriter::create(dir.path(), 1, "spin").unwrap();
    let e = FrameWriter::create(dir.path(), 1, "tumble")
        .err()
        .expect("the second writer is refused");
    assert!(e.is_bad_input());
    let message = e.to_string();
    assert!(
        message.contains("in use by another quadframe run"),
        "{message}"
    );
    assert!(
        message.contains(&format!("pid {}, scenario spin", std::process::id())),
        "{message}"
    );
    // The refused writer touched nothing: the first one's manifest stands.
    assert_eq!(read_manifest(dir.path())["state"], "in progress");
    write_three(&mut first);
    first.finish(manifest()).unwrap();
    assert!(!dir.path().join(LOCK_NAME).exists());
    // Let go at the end: the next run may use the folder.
    let again = FrameWriter::create(dir.path(), 1, "tumble").unwrap();
    again.finish(manifest()).unwrap();
}

#[test]
fn an_old_manifest_is_replaced_by_an_in_progress_one_before_any_frame() {
    // Symptom: after a run was killed, the previous run's manifest stood
    // over the new frames. Cause: the manifest was written only at the end.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join(MANIFEST_NAME),
        r#"{"scenario": "old", "frame_count": 241, "interrupted": false}"#,
    )
    .unwrap();
    let writer = FrameWriter::create(dir.path(), 1, "tumble").unwrap();
    let m = read_manifest(dir.path());
    assert_eq!(m["state"], "in progress");
    assert_eq!(m["scenario"], "tumble");
    assert_eq!(m["pid"], std::process::id());
    assert!(m.get("frame_count").is_none());
    // A run that fails after starting says so.
    drop(writer);
    assert_eq!(read_manifest(dir.path())["state"], "failed");
    assert!(!dir.path().join(LOCK_NAME).exists());
}

#[test]
fn a_subfolder_named_like_a_frame_is_refused_before_any_work() {
    // Symptom: `mkdir sl/frame_000001.png` broke a run midway, leaving
    // frames 0 and 2 and no manifest. Cause: the folder was not checked.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("frame_000001.png")).unwrap();
    std::fs::write(dir.path().join("frame_000000.png"), b"old").unwrap();
    let e = FrameWriter::create(dir.path(), 1, "spin")
        .err()
        .expect("refused");
    assert!(e.is_bad_input());
    assert!(
        e.to_string()
            .contains("frame_000001.png is a folder named like a frame"),
        "{e}"
    );
    // Nothing was touched: the old frame is still there, no lock, no manifest.
    assert_eq!(names(dir.path()), ["frame_000000.png", "frame_000001.png"]);
}

#[test]
fn frames_onto_a_regular_file_say_it_is_not_a_folder() {
    // Symptom: `--frames FILE` said "File exists (os error 17)". Cause: the
    // folder was created without looking at what the path was.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain");
    std::fs::write(&file, b"x").unwrap();
    for path in [file.clone(), file.join("sub")] {
        let e = check_frames_dir(&path).unwrap_err();
        assert!(e.is_bad_input(), "{e}");
        assert!(
            e.to_string().contains("is a regular file, not a folder"),
            "{e}"
        );
        assert!(FrameWriter::create(&path, 1, "spin").is_err());
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    check_frames_dir(&dir.path().join("new/deeper")).unwrap();
}

#[test]
fn a_symlink_named_like_a_frame_is_refused_not_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let outside = tempfile::tempdir().unwrap();
    let target = outside.path().join("precious");
    std::fs::write(&target, b"keep").unwrap();
    std::os::unix::fs::symlink(&target, dir.path().join("frame_000000.png")).unwrap();
    let e = FrameWriter::create(dir.path(), 1, "spin")
        .err()
        .expect("refused");
    assert!(
        e.to_string().contains("a symbolic link named like a frame"),
        "{e}"
    );
    assert_eq!(std::fs::read(&target).unwrap(), b"keep");
}
