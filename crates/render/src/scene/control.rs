//! The marks of a closed-loop run: the reference path (thin, dark grey,
//! dashed on a light halo, under the flown trace; a cross where it is a
//! single point, a setpoint) and
//! the desired attitude Rd as a ghost triad (thin, translucent arrows in
//! the body triad's colours). Saturated rotors are drawn with the drone
//! (`geometry`). Open-loop content has none of these, and draws nothing
//! here.

use nalgebra::Vector3;

use super::geometry::f32x3;
use super::palette::srgb_to_linear as linear;
use super::strip::Dashes;
use super::{Builder, PoseMark, SceneContent, TracePoint};

/// Most points of a reference path drawn: a longer one is thinned to
/// this many (the pipeline hands over at most about 2,000).
pub const MAX_REFERENCE_POINTS: usize = 4096;
/// Most dashes along a reference path: a path longer than this many
/// dash periods gets longer dashes. With [`MAX_REFERENCE_POINTS`] this
/// bounds the path's segments at about 4,900.
pub const MAX_DASHES: usize = 400;
/// Length of a dash and the gap after it on screen, design pixels (at
/// 720 rows; never under [`MIN_DASH_PIXELS`] pixels).
const DASH_PIXELS: f32 = 18.0;
/// Shortest dash period, pixels, so that small images still show gaps.
const MIN_DASH_PIXELS: f32 = 9.0;
/// Least distance between the points of a reference path drawn, pixels.
const THIN_PIXELS: f64 = 3.0;
/// Part of each dash period drawn.
const DASH_ON: f64 = 0.55;
/// Most reference paths of a world's other drones drawn (each costs up
/// to about 4,900 segments).
pub const MAX_OTHER_REFERENCES: usize = 32;
/// Opacity of the ghost triad.
pub(super) const GHOST_ALPHA: f32 = 0.45;

impl Builder<'_> {
    /// The reference path, dashed on a light halo, drawn under the trace
    /// where they meet (the trace of a well-tracked run lies on it), bounded: at most
    /// [`MAX_REFERENCE_POINTS`] points and [`MAX_DASHES`] dashes.
    pub(super) fn reference(&mut self, content: &SceneContent) {
        self.reference_path(&content.reference);
        for path in content.references.iter().take(MAX_OTHER_REFERENCES) {
            self.reference_path(path);
        }
    }

    /// One reference path, dashed, as [`Builder::reference`] says.
    fn reference_path(&mut self, all: &[TracePoint]) {
        let s = self.stage;
        let step = all.len().div_ceil(MAX_REFERENCE_POINTS).max(1);
        let finite = |p: &Vector3<f64>| f32x3(*p).iter().all(|v| v.is_finite());
        let mut path: Vec<Vector3<f64>> = all.iter().step_by(step).map(|p| p.position).collect();
        if let Some(last) = all.last()
            && !(all.len() - 1).is_multiple_of(step)
        {
            path.push(last.position);
        }
        path.retain(finite);
        // Pulled a few pixels' depth towards the eye (the camera is
        // orthographic: same place on screen), so that the grid and the
        // ground do not hide it, but half as far as the traces, which
        // lie over it.
        let lift = self.trace_lift * 0.5;
        path.iter_mut().for_each(|p| *p += lift);
        // Points closer than a few pixels add segments (each one costs
        // fill time on a CPU rasteriser) but no shape: a chord of 3 px
        // strays 0.01 px from a circle 80 px across. The ends are kept.
        let gap = THIN_PIXELS * self.camera.metres_per_pixel();
        if gap.is_finite() && gap > 0.0 && path.len() > 2 {
            let end = path[path.len() - 1];
            let mut kept = path[0];
            path.retain(|&p| {
                let keep = p == kept || (p - kept).norm() >= gap;
                if keep {
                    kept = p;
                }
                keep
            });
            if path.last() != Some(&end) {
                path.push(end);
            }
        }
        let Some(&first) = path.first() else {
            return;
        };
        let colour = linear(s.palette.reference, 1.0);
        let width = (2.5 * self.px).max(1.2);
        let total: f64 = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let extent = s.trajectory.size().max();
        let moves = total > 1e-9 * extent.max(1.0);
        if !moves {
            // A setpoint: a cross of the three inertial directions.
            let half = 0.25 * s.body_axis_length;
            for axis in 0..3 {
                let d = Vector3::ith(axis, half);
                self.line(first - d, first + d, width, colour);
            }
            return;
        }
        let on_screen = f64::from((DASH_PIXELS * self.px).max(MIN_DASH_PIXELS));
        let period = on_screen * self.camera.metres_per_pixel();
        let dashes = Dashes {
            period,
            on: DASH_ON * period,
        };
        // A light halo under each dash, so that it reads over the grid.
        let halo = (linear(s.palette.background, 1.0), (2.0 * self.px).max(1.5));
        self.dashed(&path, dashes, width, colour, Some(halo));
    }

    /// The desired attitude Rd of a pose, where a controller gives one:
    /// thin translucent arrows along its columns, as long as the body
    /// triad's, so that the two triads' tips show the attitude error.
    pub(super) fn desired_triad(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let Some(rd) = pose.desired_rotation else {
            return;
        };
        let width = (3.0 * self.px).max(1.5);
        for axis in 0..3 {
            let Some(dir) = rd.column(axis).into_owned().try_normalize(1e-9) else {
                continue;
            };
            if !f32x3(dir).iter().all(|v| v.is_finite()) {
                continue;
            }
            let colour = linear(s.palette.body[axis], GHOST_ALPHA);
            self.arrow(pose.position, dir, s.body_axis_length, width, colour);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use nalgebra::Matrix3;

    use super::super::{TracePoint, build, stage};
    use super::*;
    use crate::text::GlyphAtlas;

    fn circle(n: usize, radius: f64) -> Vec<TracePoint> {
        (0..n)
            .map(|k| {
                let a = k as f64 / (n - 1) as f64 * TAU;
                TracePoint {
                    t: a,
                    position: Vector3::new(radius * a.cos(), radius * a.sin(), -1.0),
                }
            })
            .collect()
    }

    fn reference_lines(content: &SceneContent) -> usize {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let colour = linear(s.palette.reference, 1.0);
        build(&s, content, &atlas)
            .lines
            .iter()
            .filter(|l| l.color == colour)
            .count()
    }

    #[test]
    fn a_reference_path_is_dashed_and_its_segments_bounded() {
        let content = SceneContent {
            reference: circle(2000, 1.0).into(),
            ..Default::default()
        };
        let n = reference_lines(&content);
        // Thinned to a point every 3 px or so: a few pieces a dash.
        assert!((60..600).contains(&n), "{n} segments");
        // A path a million times longer than the scene: longer dashes,
        // still bounded, and promptly.
        let huge = SceneContent {
            reference: circle(1_000_000, 1e6).into(),
            ..Default::default()
        };
        let started = std::time::Instant::now();
        let n = reference_lines(&huge);
        assert!(started.elapsed().as_secs_f64() < 1.0);
        assert!(n <= MAX_REFERENCE_POINTS + 2 * MAX_DASHES, "{n} segments");
        assert!(n > 100, "{n} segments");
    }

    #[test]
    fn a_setpoint_draws_a_cross_and_non_finite_points_nothing() {
        let point = TracePoint {
            t: 0.0,
            position: Vector3::new(1.0, 0.0, -1.0),
        };
        let setpoint = SceneContent {
            reference: vec![point; 50].into(),
            ..Default::default()
        };
        assert_eq!(reference_lines(&setpoint), 3);
        let nan = TracePoint {
            position: Vector3::repeat(f64::NAN),
            ..point
        };
        let broken = SceneContent {
            reference: vec![nan; 50].into(),
            ..Default::default()
        };
        assert_eq!(reference_lines(&broken), 0);
    }

    #[test]
    fn open_loop_content_builds_what_it_built_before() {
        // The reference, the ghost triad and the warning colour are extra
        // marks: none of them appear without a controller's data.
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let pose = PoseMark::new(Vector3::new(1.0, 0.0, -1.0), Matrix3::identity(), 1.0);
        let plain = SceneContent {
            poses: vec![pose.clone()],
            ..Default::default()
        };
        let g = build(&s, &plain, &atlas);
        let ghost = SceneContent {
            poses: vec![PoseMark {
                desired_rotation: Some(Matrix3::identity()),
                saturated: [true, false, false, false],
                ..pose
            }],
            ..Default::default()
        };
        let h = build(&s, &ghost, &atlas);
        assert_eq!(g.opaque, h.opaque);
        // The saturated rotor's hatching.
        assert_eq!(
            h.lines.len(),
            g.lines.len() + super::super::geometry::HATCH_LINES
        );
        // Three ghost shafts, and three heads of 16 sides, two triangles a side.
        assert_eq!(h.translucent_lines.len(), g.translucent_lines.len() + 3);
        assert_eq!(h.translucent.len(), g.translucent.len() + 3 * 3 * 32);
        let warning = linear(s.palette.saturated, 1.0);
        // A thick rim of 24 pieces and the hatching: shape, not only hue.
        let marked = h.lines.iter().filter(|l| l.color == warning);
        assert_eq!(
            marked.clone().count(),
            24 + super::super::geometry::HATCH_LINES
        );
        let plain_rim = (2.0 * s.pixel_scale()).max(1.2);
        let thick = marked.filter(|l| l.start_width[3] > 2.0 * plain_rim - 1e-3);
        assert_eq!(thick.count(), 24);
        assert!(g.lines.iter().all(|l| l.color != warning));
    }
}
