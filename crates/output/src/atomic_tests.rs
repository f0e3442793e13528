//! Tests of the atomic file: special files, symbolic links, concurrent
//! writers, refused paths. Everything inside a temporary folder.

use super::*;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};

fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("run mkfifo");
    assert!(status.success());
}

#[test]
fn uncommitted_file_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.txt");
    {
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"half").unwrap();
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    let mut f = AtomicFile::create(&path).unwrap();
    f.write_all(b"whole").unwrap();
    f.commit().unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "whole");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn a_symlink_output_stays_a_link_and_its_target_is_written() {
    // Symptom: the rename replaced the link with a regular file. Cause: the
    // temporary file was renamed over the link, not over its target.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("real")).unwrap();
    let target = dir.path().join("real/data.csv");
    std::fs::write(&target, b"old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("real/data.csv", &link).unwrap();
    let mut f = AtomicFile::create(&link).unwrap();
    f.write_all(b"new").unwrap();
    assert_eq!(f.commit().unwrap(), link);
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    // No temporary file left in either folder.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    assert_eq!(
        std::fs::read_dir(dir.path().join("real")).unwrap().count(),
        1
    );
}

#[test]
fn a_dangling_symlink_output_creates_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("made.csv", &link).unwrap();
    let mut f = AtomicFile::create(&link).unwrap();
    f.write_all(b"x").unwrap();
    f.commit().unwrap();
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(std::fs::read(dir.path().join("made.csv")).unwrap(), b"x");
}

#[test]
fn a_fifo_output_is_written_in_place_not_replaced() {
    // Symptom: a FIFO (like /dev/null) given as an output became a regular
    // file. Cause: every output was written to a temporary name and renamed.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(&fifo).unwrap())
    };
    let mut f = AtomicFile::create(&fifo).unwrap();
    f.write_all(b"through the pipe").unwrap();
    f.commit().unwrap();
    assert_eq!(reader.join().unwrap(), b"through the pipe");
    assert!(fifo.symlink_metadata().unwrap().file_type().is_fifo());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn a_symlink_to_a_fifo_is_followed_and_written_in_place() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&fifo, &link).unwrap();
    assert_eq!(Target::of(&link).unwrap(), Target::InPlace(fifo.clone()));
    let reader = std::thread::spawn(move || std::fs::read(&fifo).unwrap());
    let mut f = AtomicFile::create(&link).unwrap();
    f.write_all(b"ok").unwrap();
    f.commit().unwrap();
    assert_eq!(reader.join().unwrap(), b"ok");
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
}

#[test]
fn dash_means_standard_output() {
    assert_eq!(Target::of(Path::new("-")).unwrap(), Target::Stdout);
    check_output_file(Path::new("-")).unwrap();
}

#[test]
fn two_writers_to_one_file_end_with_one_complete_file() {
    // Symptom: two runs writing one CSV left NUL bytes and a ragged row.
    // Cause: both wrote the same fixed temporary name `.NAME.partial`.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("same.csv");
    let barrier = std::sync::Barrier::new(2);
    let contents = [vec![b'a'; 300_000], vec![b'b'; 200_000]];
    std::thread::scope(|scope| {
        for body in &contents {
            let (path, barrier) = (&path, &barrier);
            scope.spawn(move || {
                let mut f = AtomicFile::create(path).unwrap();
                barrier.wait();
                for chunk in body.chunks(1000) {
                    f.write_all(chunk).unwrap();
                }
                f.commit().unwrap();
            });
        }
    });
    let written = std::fs::read(&path).unwrap();
    assert!(
        contents.contains(&written),
        "the file is a mix of both writers ({} bytes)",
        written.len()
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn temporary_names_are_unique_and_known_as_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("frame_000001.png");
    let a = temporary_beside(&dest).unwrap();
    let b = temporary_beside(&dest).unwrap();
    assert_ne!(a.path(), b.path());
    for t in [&a, &b] {
        let name = t.path().file_name().unwrap().to_str().unwrap();
        assert_eq!(final_name_of_temporary(name), Some("frame_000001.png"));
    }
    assert_eq!(final_name_of_temporary("frame_000001.png"), None);
    assert_eq!(final_name_of_temporary(".partial"), None);
}

#[test]
fn a_replaced_file_keeps_its_mode_and_a_new_one_gets_the_usual_mode() {
    let dir = tempfile::tempdir().unwrap();
    let old = dir.path().join("old.csv");
    std::fs::write(&old, b"1").unwrap();
    std::fs::set_permissions(&old, Permissions::from_mode(0o640)).unwrap();
    let f = AtomicFile::create(&old).unwrap();
    f.commit().unwrap();
    let mode = std::fs::metadata(&old).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
    let new = dir.path().join("new.csv");
    AtomicFile::create(&new).unwrap().commit().unwrap();
    let reference = dir.path().join("reference");
    File::create(&reference).unwrap();
    let mode_of = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode_of(&new), mode_of(&reference));
}

#[test]
fn an_output_that_is_a_folder_or_under_a_file_is_refused_at_the_start() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("dirx.mp4");
    std::fs::create_dir(&folder).unwrap();
    let e = check_output_file(&folder).unwrap_err();
    assert!(matches!(e, OutputError::IsAFolder { .. }), "{e}");
    assert!(e.is_bad_input());
    assert!(e.to_string().contains("is an existing folder"), "{e}");

    let file = dir.path().join("plain");
    std::fs::write(&file, b"").unwrap();
    let under = file.join("sub/out.csv");
    let e = check_output_file(&under).unwrap_err();
    assert!(matches!(e, OutputError::ParentNotAFolder { .. }), "{e}");
    assert!(
        e.to_string().contains("is a regular file, not a folder"),
        "{e}"
    );
    assert!(AtomicFile::create(&under).is_err());

    check_output_file(&dir.path().join("new/folder/out.csv")).unwrap();
    check_output_file(&file).unwrap();
}
