//! The reference path of a replay: where quadframe's own CSV of a
//! closed-loop run records `xd, yd, zd`, the replay draws that path as
//! the run drew its controller's.

use std::sync::Arc;

use super::{REFERENCE_POINTS, world_references};
use crate::TracePoint;
use crate::replay::Recording;
use crate::scenario::Scenario;

/// Each vehicle's reference path: the recorded one for a replay that
/// records a reference, else the controllers' ([`world_references`]).
pub fn scenario_references(scenario: &Scenario) -> Vec<Arc<[TracePoint]>> {
    match scenario.recording.as_deref().map(recorded_path) {
        Some(path) => vec![path],
        None => world_references(&scenario.world),
    }
}

/// The recorded reference positions at the recorded times, thinned
/// evenly to about [`REFERENCE_POINTS`] (the last always kept); empty
/// where none is recorded or every one is zero (the CSV of a run with no
/// controller writes zeros there).
pub fn recorded_path(recording: &Recording) -> Arc<[TracePoint]> {
    let Some(references) = recording.references() else {
        return Arc::default();
    };
    if references.iter().all(|r| r.iter().all(|&v| v == 0.0)) {
        return Arc::default();
    }
    let times = recording.times();
    let n = references.len();
    let step = n.div_ceil(REFERENCE_POINTS).max(1);
    let mut picked: Vec<usize> = (0..n).step_by(step).collect();
    if picked.last() != Some(&(n - 1)) {
        picked.push(n - 1);
    }
    picked
        .into_iter()
        .map(|k| TracePoint {
            t: times[k],
            position: references[k],
        })
        .collect()
}
