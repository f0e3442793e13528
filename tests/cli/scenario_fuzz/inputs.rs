//! The other readers under the same mutations (issue 21): sweep files
//! (the built-in sweep), replay CSVs (the test recordings of each preset)
//! and replay mappings (the documented example). No input panics; each is
//! read within its documented bounds or refused with a bounded message.

use std::io::Write;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use quadframe::replay::{self, Preset, Source};
use quadframe::sweep::{self, MAX_CASES, MAX_FIELDS, Sweep};

use super::fuzz;
use super::mutate::{Mutation, apply, mutation};

/// Longest message a refusal may carry, characters: it names the place and
/// quotes at most a short piece of the input.
const MAX_MESSAGE: usize = 4000;

/// The documented mapping (docs/replay.md), for the rotorpy recording.
const MAPPING: &str = "time = \"time\"\ntime_unit = \"s\"\nposition = [\"x\", \"y\", \"z\"]\nframe = \"enu\"\n\
    quaternion = [\"qw\", \"qx\", \"qy\", \"qz\"]\nquaternion_order = \"wxyz\"\n";

fn bounded(message: String) -> Result<(), TestCaseError> {
    prop_assert!(
        message.chars().count() <= MAX_MESSAGE,
        "a message of {} characters",
        message.len()
    );
    Ok(())
}

/// `text` as a file in a fresh temporary folder, the folder kept alive.
fn as_file(text: &str, name: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::File::create(&path)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .unwrap();
    (dir, path)
}

fn mutated(text: &str, ms: &[Mutation]) -> String {
    ms.iter().fold(text.to_string(), |t, m| apply(&t, m))
}

#[test]
fn mutated_sweep_files_are_planned_within_bounds_or_refused() {
    let text = sweep::BUILT_IN[0].1;
    let strategy = prop::collection::vec(mutation(), 1..4);
    fuzz("mutated sweep files", strategy, |ms| {
        let edited = mutated(text, &ms);
        match Sweep::parse("s.toml", &edited, "s", None) {
            Ok(s) => {
                prop_assert!(s.plan.count() <= MAX_CASES, "{} cases", s.plan.count());
                prop_assert!(s.params.len() + s.set.len() <= MAX_FIELDS);
                for (n, p) in s.params.iter().enumerate() {
                    prop_assert!(
                        !s.params[..n].iter().any(|q| q.path.overlaps(&p.path)),
                        "overlapping fields {} accepted",
                        p.path.text
                    );
                }
                Ok(())
            }
            Err(e) => bounded(e.to_string()),
        }
    });
}

#[test]
fn mutated_replay_csvs_are_read_within_bounds_or_refused() {
    let files = [
        (
            include_str!("../../data/crazyflie-log.csv"),
            Preset::Crazyflie,
        ),
        (
            include_str!("../../data/rotorpy-state.csv"),
            Preset::Rotorpy,
        ),
    ];
    let strategy = (
        prop::sample::select(vec![0usize, 1]),
        prop::collection::vec(mutation(), 1..4),
    );
    fuzz("mutated replay CSVs", strategy, |(i, ms)| {
        let (text, preset) = files[i];
        let (_dir, path) = as_file(&mutated(text, &ms), "r.csv");
        match replay::read_csv(&path, &Source::Preset(preset)) {
            Ok(r) => {
                prop_assert!(r.rows >= 2 && r.rows <= replay::MAX_ROWS, "{} rows", r.rows);
                Ok(())
            }
            Err(e) => bounded(e.to_string()),
        }
    });
}

#[test]
fn mutated_replay_mappings_are_read_or_refused() {
    let recording = include_str!("../../data/rotorpy-state.csv");
    let (_keep, csv) = as_file(recording, "r.csv");
    let strategy = prop::collection::vec(mutation(), 1..4);
    fuzz("mutated replay mappings", strategy, |ms| {
        let (_dir, path) = as_file(&mutated(MAPPING, &ms), "m.toml");
        match replay::read_mapping(&path) {
            Ok(mapping) => match replay::read_csv(&csv, &Source::Mapping(mapping)) {
                Ok(r) => {
                    prop_assert!(r.rows >= 2 && r.rows <= replay::MAX_ROWS);
                    Ok(())
                }
                Err(e) => bounded(e.to_string()),
            },
            Err(e) => bounded(e.to_string()),
        }
    });
}
