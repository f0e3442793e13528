//! What one frame shows: the world at a sample, turned into the
//! renderer's [`SceneContent`].

use std::sync::Arc;

use crate::render::{PoseMark, SceneContent, Trace, TracePoint};
use crate::scenario::Scenario;
use crate::sim::WorldSample;
use crate::sim::control::Reference;
use crate::sim::run::RunSpec;

/// Most points of a run's reference path ([`reference_path`]).
pub const REFERENCE_POINTS: usize = 2000;

/// What frame `sample` of `scenario` shows (see [`frame_content_with`]),
/// with the run's reference path computed here: a caller drawing many
/// frames computes it once with [`reference_path`] instead.
pub fn frame_content(scenario: &Scenario, sample: &WorldSample, trace: &Trace) -> SceneContent {
    frame_content_with(scenario, sample, trace, &reference_path(scenario.spec()))
}

/// What frame `sample` of `scenario` shows: the vehicle at the sample
/// (with the desired attitude and the saturated rotors where a controller
/// flies it), the trace so far, the run's `reference` path (shared, not
/// copied), and the overlay line (name, time, frame number).
pub fn frame_content_with(
    scenario: &Scenario,
    sample: &WorldSample,
    trace: &Trace,
    reference: &Arc<[TracePoint]>,
) -> SceneContent {
    let last = scenario.spec().sample_count().saturating_sub(1);
    let first = sample.first();
    let control = first.control.as_ref();
    SceneContent {
        poses: vec![PoseMark {
            desired_rotation: control.map(|c| c.desired_rotation),
            saturated: control.map_or([false; 4], |c| c.saturated),
            ..PoseMark::new(first.state.position, first.state.rotation, 1.0)
        }],
        trace: trace.points(),
        time: sample.t,
        overlay: vec![format!(
            "{}   t = {:.3} s   frame {} / {}",
            scenario.name, sample.t, sample.index, last
        )],
        reference: Arc::clone(reference),
    }
}

/// The reference path of a run, oldest first: the controller's reference
/// position at every `1/fps` s over the run (one lap of a circle or a
/// figure eight: a closed path is drawn once), or at [`REFERENCE_POINTS`]
/// times evenly over it where that is more, ending at its end, and at the
/// knots of a spline reference inside the run (at most
/// [`REFERENCE_POINTS`] of them), so that its corners are drawn where they
/// are. Empty without a controller. Non-finite positions are kept (the
/// renderer leaves them out).
pub fn reference_path(spec: &RunSpec) -> Arc<[TracePoint]> {
    let Some(control) = &spec.controller else {
        return Arc::default();
    };
    // A closed path is drawn once: laps drawn over each other would fill
    // each other's dash gaps.
    let horizon = match control.reference {
        Reference::Circle { period, .. } | Reference::FigureEight { period, .. } => {
            spec.duration.min(period)
        }
        _ => spec.duration,
    };
    let fps = f64::from(spec.fps);
    let samples = (horizon * fps * (1.0 + 1e-12)).floor() + 1.0;
    let mut times: Vec<f64> = if samples <= REFERENCE_POINTS as f64 {
        (0..samples as u64).map(|k| k as f64 / fps).collect()
    } else {
        let last = (REFERENCE_POINTS - 1) as f64;
        (0..REFERENCE_POINTS)
            .map(|k| horizon * k as f64 / last)
            .collect()
    };
    if times.last().is_some_and(|&t| t < horizon) {
        times.push(horizon);
    }
    if let Reference::Spline(spline) = &control.reference {
        let inside: Vec<f64> = spline
            .knots()
            .iter()
            .map(|k| k.t)
            .filter(|t| (0.0..=horizon).contains(t))
            .collect();
        let step = inside.len().div_ceil(REFERENCE_POINTS).max(1);
        times.extend(inside.iter().step_by(step));
        times.sort_by(f64::total_cmp);
        times.dedup();
    }
    times
        .into_iter()
        .map(|t| TracePoint {
            t,
            position: control.reference.at(t).position,
        })
        .collect()
}
