//! Text in the picture: the triads' letters, the poses' labels (placed
//! where they overlap nothing), and the overlay and legend panels. Every
//! block is bounded: at most [`MAX_TEXT_LINES`] lines, glyphs past the
//! image's right edge are not laid out, and the atlas caps the quads.

use nalgebra::Vector3;

use super::framing::overlaps;
use super::palette::srgb_to_linear as linear;
use super::{Builder, MAX_POSES, SceneContent};

/// Most lines of one text block (overlay, legend) drawn: more fit on no image.
pub const MAX_TEXT_LINES: usize = 256;

/// A label as drawn: what a test reads back from
/// [`super::SceneGeometry::labels`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedLabel {
    /// Its text.
    pub text: String,
    /// Its box, pixels (x0, y0, x1, y1).
    pub rect: [f64; 4],
    /// The point it names, pixels.
    pub anchor: (f64, f64),
    /// Joined to its anchor by a leader line (it sits farther than 1.5 em).
    pub leader: bool,
}

/// How far from its anchor a label may sit without a leader, ems.
pub const LABEL_REACH_EMS: f64 = 1.5;

/// Distance from `(x, y)` to the box `r`, pixels (0 inside it).
pub fn distance_to(r: &[f64; 4], (x, y): (f64, f64)) -> f64 {
    let dx = x - x.clamp(r[0], r[2]);
    let dy = y - y.clamp(r[1], r[3]);
    dx.hypot(dy)
}

impl Builder<'_> {
    /// Write `text` just beyond `at` (an arrow's tip), along the arrow
    /// from `from` on screen. With `on_floor`, a tip below the ground
    /// (hidden by the floor) gets no label; nor does a tip behind a body
    /// other than the one at `from` (a drone's disc, a load's sphere); a
    /// label that would overlap one already written is left out.
    pub(super) fn label(
        &mut self,
        at: Vector3<f64>,
        from: Vector3<f64>,
        text: &str,
        color: [f32; 4],
        on_floor: bool,
    ) {
        if on_floor
            && let Some(ground) = &self.stage.ground
            && at.z > ground.height + 1e-9
        {
            return;
        }
        if super::occlusion::hidden(&self.bodies, at, from, self.camera.towards_eye()) {
            return;
        }
        let (x, y, _) = self.camera.project(at);
        let (x0, y0, _) = self.camera.project(from);
        let (dx, dy) = (x - x0, y - y0);
        let len = (dx * dx + dy * dy).sqrt();
        let (ux, uy) = if len > 1e-6 {
            (dx / len, dy / len)
        } else {
            (0.7, -0.7)
        };
        // Centre the label a little beyond the tip, along the arrow on screen.
        let gap = f64::from(self.atlas.size) * 0.9;
        let w = f64::from(self.atlas.measure_within(text, self.stage.width as f32));
        let h = f64::from(self.atlas.ascent);
        let cx = x + ux * (gap + 0.3 * w);
        let cy = y + uy * gap;
        let rect = [cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h];
        if !rect.iter().all(|v| v.is_finite())
            || self.out.labels.iter().any(|l| overlaps(&l.rect, &rect))
        {
            return;
        }
        let pen = [(cx - 0.5 * w) as f32, (cy + 0.5 * h) as f32];
        self.write(text, pen, 1.0, self.stage.width as f32, color);
        if self.out.labels.len() < super::MAX_POSES * 8 {
            self.out.labels.push(PlacedLabel {
                text: text.chars().take(64).collect(),
                rect,
                anchor: (x, y),
                leader: false,
            });
        }
    }

    /// Write each pose's label beside it, on a light panel, where it
    /// overlaps no other label, no pose's triad, no stretch of the path
    /// and no text panel; a label with no free place is left out.
    /// The first and last poses are placed first, so they keep theirs.
    pub(super) fn pose_labels(&mut self, content: &SceneContent) {
        let poses = &content.poses[..content.poses.len().min(MAX_POSES)];
        if poses.iter().all(|p| p.label.is_none()) {
            return;
        }
        let s = self.stage;
        let atlas = self.atlas;
        let camera = self.camera;
        let per_metre = 1.0 / camera.metres_per_pixel().max(1e-12);
        let radius = 1.05 * s.body_axis_length * per_metre;
        // Where a point is in the image, pixels.
        let on_screen = |p: Vector3<f64>| {
            let (x, y, _) = camera.project(p);
            (x, y)
        };
        let centres: Vec<(f64, f64)> = poses.iter().map(|p| on_screen(p.position)).collect();
        // The inertial triad's arrows and letters are in the way too.
        let em = f64::from(atlas.size);
        let mut marks: Vec<(f64, f64, f64)> = Vec::new();
        for axis in (0..3).filter(|_| self.framing.gizmo.is_none()) {
            for k in 1..=4 {
                let p = s.inertial_axis_tip(axis) * (0.25 * f64::from(k));
                let (x, y) = on_screen(p);
                marks.push((x, y, if k == 4 { 2.0 * em } else { 0.3 * em }));
            }
        }
        let step = (content.trace.len() / 400).max(1);
        let mut path: Vec<(f64, f64)> = content
            .trace
            .iter()
            .step_by(step)
            .map(|p| on_screen(p.position))
            .collect();
        // A world's other paths, loads and cables are in the way too.
        self.world_marks(content, &mut path, &mut marks);
        let (top, bottom) = s.insets();
        let (width, height) = (f64::from(s.width), f64::from(s.height));
        let pad = 0.25 * f64::from(atlas.size);
        let mut order: Vec<usize> = (0..poses.len()).collect();
        if poses.len() > 1 {
            order.swap(1, poses.len() - 1);
        }
        let mut placed: Vec<[f64; 4]> = Vec::new();
        let letters: Vec<[f64; 4]> = self.out.labels.iter().map(|l| l.rect).collect();
        let legend = self.framing.legend;
        for i in order {
            let Some(text) = &poses[i].label else {
                continue;
            };
            let w = f64::from(atlas.measure_within(text, s.width as f32)) + 2.0 * pad;
            let h = f64::from(atlas.ascent) + 2.0 * pad;
            let (cx, cy) = centres[i];
            // Below first (away from the title), then round the pose.
            const D: f64 = std::f64::consts::FRAC_1_SQRT_2;
            const DIRECTIONS: [(f64, f64); 8] = [
                (0.0, 1.0),
                (D, D),
                (-D, D),
                (1.0, 0.0),
                (-1.0, 0.0),
                (D, -D),
                (-D, -D),
                (0.0, -1.0),
            ];
            let free = |r: &[f64; 4]| {
                let inside = r[0] >= 0.0 && r[2] <= width && r[1] >= top && r[3] <= height - bottom;
                // Out of the picture, or not finite (a pose at 1e308 m): no place.
                if !inside || !r.iter().all(|v| v.is_finite()) {
                    return false;
                }
                let clear_of_poses = centres.iter().all(|&(x, y)| {
                    let dx = x - x.clamp(r[0], r[2]);
                    let dy = y - y.clamp(r[1], r[3]);
                    dx.hypot(dy) > radius
                });
                let clear_of_marks = marks.iter().all(|&(x, y, m)| {
                    let dx = x - x.clamp(r[0], r[2]);
                    let dy = y - y.clamp(r[1], r[3]);
                    dx.hypot(dy) > m
                });
                let clear_of_path = path.iter().all(|&(x, y)| {
                    x < r[0] - pad || x > r[2] + pad || y < r[1] - pad || y > r[3] + pad
                });
                let clear_of_labels = placed
                    .iter()
                    .chain(letters.iter())
                    .all(|q| r[2] < q[0] || r[0] > q[2] || r[3] < q[1] || r[1] > q[3]);
                clear_of_poses
                    && clear_of_marks
                    && clear_of_path
                    && clear_of_labels
                    && !overlaps(r, &legend)
            };
            let spot = [1.15, 1.6, 2.2, 3.0].iter().find_map(|&reach| {
                DIRECTIONS.iter().find_map(|&(ux, uy)| {
                    let ax = cx + ux * (reach * radius + pad);
                    let ay = cy + uy * (reach * radius + pad);
                    let x0 = ax - 0.5 * w + ux * 0.5 * w;
                    let y0 = ay - 0.5 * h + uy * 0.5 * h;
                    let r = [x0, y0, x0 + w, y0 + h];
                    free(&r).then_some(r)
                })
            });
            let Some(r) = spot else {
                continue;
            };
            placed.push(r);
            let rect = r.map(|v| v as f32);
            atlas.panel(rect, linear(s.palette.background, 0.85), &mut self.out.text);
            let colour = poses[i]
                .colour
                .map_or(s.palette.text, |c| s.palette.body(c));
            // Farther than 1.5 em from its pose: a thin leader in the
            // label's colour, from the box to the edge of the pose's triad.
            let reach = LABEL_REACH_EMS * em;
            let far = distance_to(&r, (cx, cy)) > reach;
            if far {
                let (nx, ny) = (cx.clamp(r[0], r[2]), cy.clamp(r[1], r[3]));
                let (dx, dy) = (nx - cx, ny - cy);
                let d = dx.hypot(dy).max(1e-9);
                let start = (radius.min(d - 1.0)).max(0.0);
                atlas.segment(
                    [(cx + dx / d * start) as f32, (cy + dy / d * start) as f32],
                    [nx as f32, ny as f32],
                    (0.08 * em).max(1.0) as f32,
                    linear(colour, 1.0),
                    &mut self.out.text,
                );
            }
            self.out.labels.push(PlacedLabel {
                text: text.chars().take(64).collect(),
                rect: r,
                anchor: (cx, cy),
                leader: far,
            });
            let pen = [rect[0] + pad as f32, rect[3] - pad as f32];
            self.write(text, pen, 1.0, s.width as f32, linear(colour, 1.0));
        }
    }

    pub(super) fn overlay(&mut self, content: &SceneContent) {
        let s = self.stage;
        let atlas = self.atlas;
        let text = linear(s.palette.text, 1.0);
        let panel = linear(s.palette.background, 0.8);
        let pad = (0.5 * atlas.size).round();
        let line = atlas.line_height.round();
        let right = s.width as f32;
        let block = |lines: &[String]| {
            let lines = &lines[..lines.len().min(MAX_TEXT_LINES)];
            let w = lines
                .iter()
                .map(|l| atlas.measure_within(l, right))
                .fold(0.0f32, f32::max);
            (w + 2.0 * pad, lines.len() as f32 * line + pad)
        };
        // The short line first, then the details (`--title`).
        let shown = &content.overlay[..s.title.shown(content.overlay.len())];
        if !shown.is_empty() {
            let (w, h) = block(shown);
            atlas.panel([0.0, 0.0, w + pad, h + pad], panel, &mut self.out.text);
            for (i, l) in shown.iter().take(MAX_TEXT_LINES).enumerate() {
                let baseline = pad + atlas.ascent + i as f32 * line;
                self.write(l, [pad, baseline], 1.0, right, text);
            }
        }
    }
}
