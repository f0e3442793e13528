//! The replay branch of the face (`--replay`): the recording the flags
//! name, made a scenario, and what the run says about it.

use std::path::Path;

use super::Args;
use crate::error::Error;
use crate::pipeline::RunReport;
use crate::replay::{self, GAP_FACTOR, Source};
use crate::scenario::{Scenario, ScenarioError};

/// Gaps noted one by one; the rest are counted.
const GAPS_NOTED: usize = 5;

/// What the reader found, for the summary.
pub(super) struct Loaded {
    rows: usize,
    source: String,
    gaps: usize,
}

/// The scenario that replays `path` as the flags say.
pub(super) fn load(args: &Args, path: &Path) -> Result<(Scenario, Loaded), Error> {
    let (source, described) = match (&args.recording.replay_preset, &args.recording.replay_map) {
        (Some(preset), _) => (Source::Preset(*preset), format!("preset {}", preset.name())),
        (None, Some(map)) => {
            // A mapping that cannot be read is --replay-map's fault, not
            // --replay's.
            let mapping = replay::read_mapping(map).map_err(|e| match e {
                replay::ReplayError::Read { .. } => {
                    ScenarioError::flag("--replay-map", e.to_string())
                }
                other => ScenarioError::from(other),
            })?;
            (
                Source::Mapping(mapping),
                format!("mapping {}", map.display()),
            )
        }
        (None, None) => (Source::Own, "quadframe CSV".to_string()),
    };
    let replayed = replay::read_csv(path, &source).map_err(ScenarioError::from)?;
    if !args.progress.quiet {
        note_gaps(path, &replayed);
    }
    let loaded = Loaded {
        rows: replayed.rows,
        source: described,
        gaps: replayed.gaps.len(),
    };
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("replay");
    let description = format!("replay of {} ({})", path.display(), loaded.source);
    // Out of u32's range is refused by `replay::scenario` as 0 is.
    let fps = args
        .simulation
        .fps
        .map_or(replay::DEFAULT_FPS, |f| u32::try_from(f).unwrap_or(0));
    let scenario = replay::scenario(stem, &description, replayed.recording, fps)
        .map_err(ScenarioError::from)?;
    Ok((scenario, loaded))
}

/// Say where the recording has gaps (the poses are interpolated across).
fn note_gaps(path: &Path, replayed: &replay::Replayed) {
    for gap in replayed.gaps.iter().take(GAPS_NOTED) {
        crate::note!(
            "replay: {}: a gap of {:.6} s between line {} (t = {} s) and line {} (t = {} s), more than {GAP_FACTOR} times the median interval of {:.6} s; poses are interpolated across it",
            path.display(),
            gap.to - gap.from,
            gap.previous_line,
            gap.from,
            gap.line,
            gap.to,
            replayed.median_interval
        );
    }
    if replayed.gaps.len() > GAPS_NOTED {
        crate::note!(
            "replay: {}: {} more gaps",
            path.display(),
            replayed.gaps.len() - GAPS_NOTED
        );
    }
}

/// The summary line of a replay, in place of a simulation's.
pub(super) fn print_summary(scenario: &Scenario, loaded: &Loaded, report: &RunReport) {
    let spec = scenario.spec();
    crate::note!(
        "{}: replayed {} rows ({}, {} gap(s)) as {} samples at {} fps over {:.3} s; max |R^T R - I| = {:.2e}; the whole run {:.3} s wall",
        scenario.name,
        loaded.rows,
        loaded.source,
        loaded.gaps,
        spec.sample_count(),
        spec.fps,
        report.stats.simulated_time,
        report.stats.max_orthogonality_error,
        report.wall.as_secs_f64(),
    );
}
