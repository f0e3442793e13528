//! What the binary does to the files it is told to write (see
//! `docs/files.md`): special files are written through, not replaced;
//! symbolic links stay links; `-` is standard output; concurrent writers of
//! one file leave one complete file. Only ever inside a temporary folder:
//! FIFOs and links stand in for devices, which a test must never touch.

use crate::common;

use common::{mkfifo, run_in, stderr};
use std::os::unix::fs::FileTypeExt;
use std::process::Stdio;

/// Data rows of a CSV text, after checking each has the 30 columns.
fn checked_rows(text: &str) -> usize {
    let mut lines = text.lines();
    assert!(
        lines.next().is_some_and(|h| h.starts_with("t,x,y,z,")),
        "{text:.200}"
    );
    lines
        .map(|row| assert_eq!(row.split(',').count(), 30, "ragged row {row:?}"))
        .count()
}

#[test]
fn csv_onto_a_fifo_is_written_through_it_not_replaced() {
    // Symptom: `--csv /dev/null` (as root) turned the device into a regular
    // file. Cause: every output was written to a temporary name and renamed
    // over the path. A FIFO shows the same safely.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(&fifo).unwrap())
    };
    let out = run_in(
        dir.path(),
        &["-s", "spin", "--duration", "0.2", "--csv", "pipe"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(checked_rows(&reader.join().unwrap()), 13);
    assert!(fifo.symlink_metadata().unwrap().file_type().is_fifo());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn csv_onto_a_symlink_writes_its_target_and_keeps_the_link() {
    // Symptom: `--csv LINK` replaced the link with a regular file. Cause:
    // the temporary file was renamed over the link, not its target.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("data")).unwrap();
    std::os::unix::fs::symlink("data/run.csv", dir.path().join("link.csv")).unwrap();
    let out = run_in(
        dir.path(),
        &["-s", "spin", "--duration", "0.2", "--csv", "link.csv"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let link = dir.path().join("link.csv");
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    let text = std::fs::read_to_string(dir.path().join("data/run.csv")).unwrap();
    assert_eq!(checked_rows(&text), 13);
}

#[test]
fn csv_dash_writes_to_standard_output() {
    // Symptom: `--csv -` wrote a file named `-`. Cause: no path meant stdout.
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["-s", "spin", "--duration", "0.2", "-q", "--csv", "-"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(checked_rows(&String::from_utf8(out.stdout).unwrap()), 13);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no file `-`"
    );
}

#[test]
fn csv_to_the_proc_link_of_standard_output_writes_to_the_pipe() {
    // Symptom: `--csv /dev/stdout` failed with "cannot write ... at path
    // /proc/self/fd/.pipe:[307397].X.partial". Cause: the link chain was
    // followed by its text, and `/proc/self/fd/1`'s text, `pipe:[...]`,
    // names no path. `/proc/self/fd/1` is the child's own stdout pipe (the
    // link /dev/stdout points at), not a device file.
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &[
            "-s",
            "spin",
            "--duration",
            "0.2",
            "-q",
            "--csv",
            "/proc/self/fd/1",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(checked_rows(&String::from_utf8(out.stdout).unwrap()), 13);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn two_runs_writing_one_csv_end_with_one_complete_file() {
    // Symptom: two runs writing one CSV left 123,072 NUL bytes and a ragged
    // row. Cause: both used the fixed temporary name `.NAME.partial`.
    let dir = tempfile::tempdir().unwrap();
    let spawn = |duration: &str| {
        common::bin()
            .args([
                "-s",
                "spin",
                "--duration",
                duration,
                "-q",
                "--csv",
                "same.csv",
            ])
            .current_dir(dir.path())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let runs = [spawn("300"), spawn("200")];
    for run in runs {
        let out = run.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let bytes = std::fs::read(dir.path().join("same.csv")).unwrap();
    assert!(!bytes.contains(&0), "NUL bytes in the CSV");
    let rows = checked_rows(std::str::from_utf8(&bytes).unwrap());
    assert!(
        [18001, 12001].contains(&rows),
        "{rows} rows: a mix of both runs"
    );
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "a temporary file left"
    );
}

#[test]
fn a_csv_under_a_regular_file_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("plain"), b"x").unwrap();
    let out = run_in(
        dir.path(),
        &["-s", "spin", "--duration", "0.2", "--csv", "plain/c.csv"],
    );
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("plain is a regular file, not a folder"),
        "{err}"
    );
}
