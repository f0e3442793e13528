//! The still's text: the caption's lines, and which poses keep their
//! time labels.

use nalgebra::Vector3;

use super::{PoseMark, Spread};
use crate::format::{significant, trim_number};

/// What the caption says besides the legend's key: where the poses were
/// moved apart in time, how.
pub(super) fn caption_lines(spread: Option<Spread>, initial: Vector3<f64>) -> Vec<String> {
    let Some(spread) = spread else {
        return Vec::new();
    };
    let p = initial;
    vec![format!(
        "position stays at ({}, {}, {}) m: poses drawn side by side, {} m right per s",
        trim_number(p.x),
        trim_number(p.y),
        trim_number(p.z),
        significant(spread.rate)
    )]
}

/// Keep the time labels of the first and the last pose and of the event
/// poses only: the apex (the highest pose, where it is
/// neither end and stands above both by a tenth of the run's height
/// range) and each pose where a cable came taut since the pose before
/// (`taut[k]`: [`CableMark::just_taut`](crate::CableMark::just_taut) of
/// any cable at pose k). The touchdown and a rotor lost
/// are added by [`super::Still::set_ground`] and
/// [`super::Still::set_efficiency`].
pub(super) fn event_labels(poses: &mut [PoseMark], heights: &[f64], taut: &[bool]) {
    let n = poses.len();
    if n == 0 {
        return;
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    // Height up is -z.
    let (lo, hi) = heights
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| {
            (a.min(h), b.max(h))
        });
    if let Some((k, &top)) = heights.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))
        && k > 0
        && k + 1 < n
        && top - heights[0].max(heights[n - 1]) > 0.1 * (hi - lo)
    {
        keep[k] = true;
    }
    for k in (1..taut.len().min(n)).filter(|&k| taut[k]) {
        keep[k] = true;
    }
    for (pose, keep) in poses.iter_mut().zip(keep) {
        if !keep {
            pose.label = None;
        }
    }
}
