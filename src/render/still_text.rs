//! The still's text: the legend's entries, and which poses keep their
//! time labels.

use nalgebra::Vector3;

use super::{PoseMark, SceneContent, Spread, Stage};
use crate::render::format::{significant, trim_number};
use crate::render::text::GlyphAtlas;

/// The legend's entries, before wrapping.
pub(super) fn legend(
    duration: f64,
    poses: usize,
    time_decimals: usize,
    step_between: f64,
    stage: &Stage,
    spread: Option<Spread>,
    initial: Vector3<f64>,
) -> Vec<String> {
    let mut legend = vec![format!(
        "purple line: centre-of-mass path from t = 0 to {} s",
        trim_number(duration)
    )];
    if poses > 1 {
        legend.push(format!(
            "a pose every {:.*} s: body axes b1 vermillion, b2 green, b3 blue",
            time_decimals, step_between
        ));
    } else {
        legend.push("the pose at t = 0: body axes b1 vermillion, b2 green, b3 blue".to_string());
    }
    legend.push(format!(
        "faint drone drawn x{:.1}: rotors orange CW, sky blue CCW from above",
        stage.drone_scale
    ));
    legend.push(format!(
        "thin N E D: inertial axes at the origin (NED); grid {} m",
        trim_number(stage.grid.spacing)
    ));
    if let Some(spread) = spread {
        let p = initial;
        legend.push(format!(
            "position stays at ({}, {}, {}) m: poses drawn side by side, {} m right per s",
            trim_number(p.x),
            trim_number(p.y),
            trim_number(p.z),
            significant(spread.rate)
        ));
    }
    legend
}

/// Label every k-th pose, k such that neighbouring labels fit beside
/// each other at the typical gap between poses on screen (side by side
/// for a row, one above the other for a column); always the last.
pub(super) fn thin_labels(poses: &mut [PoseMark], stage: &Stage, atlas: &GlyphAtlas) {
    let camera = stage.camera_for(&SceneContent::default());
    let widest = poses
        .iter()
        .filter_map(|p| p.label.as_deref())
        .map(|l| atlas.measure(l))
        .fold(0.0f32, f32::max);
    let (across, over) = (
        f64::from(widest + atlas.size),
        f64::from(atlas.ascent + atlas.size),
    );
    let mut ratios: Vec<f64> = poses
        .windows(2)
        .map(|w| {
            let (a, b) = (camera.project(w[0].position), camera.project(w[1].position));
            let (dx, dy) = ((a.0 - b.0).abs(), (a.1 - b.1).abs());
            let needed = if dx > dy { across } else { over };
            needed / dx.hypot(dy).max(1.0)
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    if let Some(&ratio) = ratios.get(ratios.len() / 2) {
        let k = (ratio.ceil() as usize).clamp(1, poses.len());
        let last = poses.len() - 1;
        for (i, pose) in poses.iter_mut().enumerate() {
            if i != last && (i % k != 0 || last - i < k) {
                pose.label = None;
            }
        }
    }
}
