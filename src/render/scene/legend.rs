//! The legend (issue 20, part 2): a boxed panel of at most a few entries,
//! each a small drawn sample of a mark (a line, a mini triad, a rotor
//! icon, a scale bar) and a few words, listing only marks that are in
//! the picture. Which marks are in it is decided from the content drawn
//! ([`marks_drawn`]); the entries are the first of them in the figure's
//! order of importance ([`Figure::legend_entries`] at most). The full key
//! (every mark, in words) goes to the caption file ([`Stage::caption`]).
//!
//! The legend is set at 6 pt, the labels at 8 pt
//! ([`crate::print::PrintWidth`]): [`LEGEND_SCALE`] of the atlas's size.

use super::framing::{Corner, Figure};
use super::palette::srgb_to_linear as linear;
use super::{Builder, SceneContent, Stage};
use crate::render::View;
use crate::render::camera::Camera;
use crate::render::format::trim_number;
use crate::render::text::advance_width;

/// The legend's text size over the labels' (6 pt over 8 pt).
pub const LEGEND_SCALE: f32 = 0.75;
/// Width of an entry's sample, legend ems.
const SAMPLE_EMS: f32 = 2.0;

/// A mark a legend entry can stand for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mark {
    /// The centre-of-mass path (the trace).
    Path,
    /// The body triads.
    BodyAxes,
    /// The drone's rotors (and the factor it is drawn at).
    Rotors,
    /// A controller's reference path.
    Reference,
    /// The desired attitude's ghost triad.
    Desired,
    /// A rotor held at its speed limit.
    Saturated,
    /// A failed rotor.
    Failed,
    /// A cable, coloured by tension.
    Cable,
    /// The scale bar of an orthographic front, side or top view.
    ScaleBar,
    /// The grid (its spacing), in the iso view.
    Grid,
}

impl Mark {
    /// The marks in the order a figure's legend takes them: the still
    /// reads as a path first, a frame as a drone.
    pub fn order(figure: Figure) -> [Mark; 10] {
        use Mark::*;
        match figure {
            Figure::Still => [
                Path, BodyAxes, Rotors, Reference, Saturated, Failed, Cable, ScaleBar, Grid,
                Desired,
            ],
            Figure::Frame => [
                BodyAxes, Rotors, Reference, Saturated, Failed, Cable, ScaleBar, Path, Grid,
                Desired,
            ],
        }
    }
}

/// One entry: the mark and its words.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// What its sample draws.
    pub mark: Mark,
    /// What it says.
    pub text: String,
}

/// Every mark `content` draws on `stage` that a legend can name, in no
/// particular order.
pub fn marks_drawn(stage: &Stage, content: &SceneContent) -> Vec<Mark> {
    let poses = &content.poses;
    let mut marks = Vec::new();
    if content.trace.len() >= 2 {
        marks.push(Mark::Path);
    }
    if !poses.is_empty() {
        marks.extend([Mark::BodyAxes, Mark::Rotors]);
    }
    if !content.reference.is_empty() || content.references.iter().any(|r| !r.is_empty()) {
        marks.push(Mark::Reference);
    }
    if poses.iter().any(|p| p.desired_rotation.is_some()) {
        marks.push(Mark::Desired);
    }
    if poses.iter().any(|p| p.saturated.iter().any(|&s| s)) {
        marks.push(Mark::Saturated);
    }
    if poses.iter().any(|p| p.efficiency.iter().any(|&e| e <= 0.0)) {
        marks.push(Mark::Failed);
    }
    if !content.cables.is_empty() && stage.tension_max.is_some() {
        marks.push(Mark::Cable);
    }
    marks.push(if stage.view == View::Iso {
        Mark::Grid
    } else {
        Mark::ScaleBar
    });
    marks
}

impl Stage {
    /// Legend text size, pixels per em (6 pt).
    pub fn legend_font_size(&self) -> f32 {
        self.font_size() * LEGEND_SCALE
    }

    /// The words of `mark`'s entry; `camera` gives the scale bar's length.
    pub fn entry_text(&self, mark: Mark, camera: Option<&Camera>) -> String {
        match mark {
            Mark::Path => "CoM path".into(),
            Mark::BodyAxes => "body axes b1 b2 b3".into(),
            Mark::Rotors if self.drone_scale > 1.0 + 1e-9 => {
                format!("rotors CW, CCW, x{:.1}", self.drone_scale)
            }
            Mark::Rotors => "rotors CW, CCW, true size".into(),
            Mark::Reference => "reference path".into(),
            Mark::Desired => "desired attitude Rd".into(),
            Mark::Saturated => "rotor at limit".into(),
            Mark::Failed => "failed rotor".into(),
            Mark::Cable => format!(
                "tension 0 to {} N",
                trim_number(self.tension_max.unwrap_or(0.0))
            ),
            Mark::ScaleBar => match camera {
                Some(c) => format!("{} m", trim_number(self.scale_bar(c).0)),
                None => "1000.05 m".into(),
            },
            Mark::Grid => format!("grid {} m", trim_number(self.grid.spacing)),
        }
    }

    /// The scale bar: its length, m (1, 2 or 5 times a power of ten), and
    /// pixels (between 0.4 and 1 sample widths).
    pub fn scale_bar(&self, camera: &Camera) -> (f64, f64) {
        let room = f64::from(SAMPLE_EMS * self.legend_font_size());
        let mpp = camera.metres_per_pixel();
        let most = room * mpp;
        let nice = super::stage::round_up_nice(0.5 * most);
        let length = if nice <= most { nice } else { 0.5 * nice };
        (length, length / mpp.max(1e-300))
    }

    /// The entries of the legend of `content`: the marks it draws, in the
    /// figure's order, at most [`Figure::legend_entries`].
    pub fn legend_entries(&self, content: &SceneContent, camera: &Camera) -> Vec<LegendEntry> {
        self.legend_marks_of(content)
            .into_iter()
            .map(|mark| LegendEntry {
                mark,
                text: self.entry_text(mark, Some(camera)),
            })
            .collect()
    }

    /// The marks the legend of `content` names, in order.
    pub fn legend_marks_of(&self, content: &SceneContent) -> Vec<Mark> {
        let drawn = marks_drawn(self, content);
        Mark::order(self.figure)
            .into_iter()
            .filter(|m| drawn.contains(m))
            .take(self.figure.legend_entries())
            .collect()
    }

    /// Marks the run's pictures may draw (its legend's room is made for
    /// them): every mark the stage's settings allow.
    fn legend_candidates(&self) -> Vec<Mark> {
        if let Some(marks) = &self.legend_marks {
            return marks.clone();
        }
        let mut marks = vec![Mark::BodyAxes, Mark::Rotors];
        if self.figure == Figure::Still || self.camera == crate::render::CameraMode::Fit {
            marks.push(Mark::Path);
        }
        if self.closed_loop {
            marks.extend([Mark::Reference, Mark::Saturated, Mark::Desired]);
        }
        if !self.environment_legend.is_empty() {
            marks.push(Mark::Failed);
        }
        if self.tension_max.is_some() {
            marks.push(Mark::Cable);
        }
        marks.push(if self.view == View::Iso {
            Mark::Grid
        } else {
            Mark::ScaleBar
        });
        marks.push(Mark::Path);
        marks
    }

    /// Size of the legend panel, pixels (width, height): the widest entry
    /// any of the run's pictures may draw, and as many rows as it may
    /// draw.
    pub fn legend_room(&self) -> (f64, f64) {
        let em = self.legend_font_size();
        let candidates = self.legend_candidates();
        let mut unique: Vec<Mark> = Vec::new();
        for m in candidates {
            if !unique.contains(&m) {
                unique.push(m);
            }
        }
        let rows = unique.len().min(self.figure.legend_entries());
        let widest = unique
            .iter()
            .map(|&m| {
                let sample = self.sample_width(m);
                sample + advance_width(&self.entry_text(m, None), em)
            })
            .fold(0.0f32, f32::max);
        let pad = 0.4 * em;
        (
            f64::from(widest + 3.0 * pad),
            f64::from(rows as f32 * row_height(em) + 2.0 * pad),
        )
    }

    /// Width of `mark`'s sample and the gap after it, pixels.
    fn sample_width(&self, mark: Mark) -> f32 {
        let em = self.legend_font_size();
        match mark {
            // The tension scale is its own width (in the labels' ems).
            Mark::Cable => (super::world::SCALE_EMS + 0.5) * self.font_size(),
            _ => (SAMPLE_EMS + 0.5) * em,
        }
    }

    /// The caption: the scenario's `description`, then every mark the
    /// picture draws in words (the legend shows the first few), one line.
    pub fn caption(&self, description: &str, content: &SceneContent) -> String {
        let camera = self.camera_for(content);
        let drawn = marks_drawn(self, content);
        let key: Vec<String> = Mark::order(self.figure)
            .into_iter()
            .filter(|m| drawn.contains(m))
            .map(|m| self.entry_text(m, Some(&camera)))
            .chain(self.legend_lines.iter().flatten().cloned())
            .chain(self.environment_legend.iter().cloned())
            .collect();
        let mut caption = description.trim().to_string();
        if !caption.is_empty() && !caption.ends_with('.') {
            caption.push('.');
        }
        if !key.is_empty() {
            if !caption.is_empty() {
                caption.push(' ');
            }
            caption.push_str("Key: ");
            caption.push_str(&key.join("; "));
            caption.push('.');
        }
        caption
    }
}

/// Distance between a legend's rows, pixels, for text `em` pixels.
fn row_height(em: f32) -> f32 {
    (1.12 * em).round()
}

/// Where a drawn legend panel lies, pixels, and its entries' marks: what
/// a test reads back from [`super::SceneGeometry::legend`].
#[derive(Debug, Clone, PartialEq)]
pub struct LegendBox {
    /// The panel, pixels (x0, y0, x1, y1).
    pub rect: [f64; 4],
    /// Its entries, top to bottom.
    pub entries: Vec<LegendEntry>,
}

impl Builder<'_> {
    /// Draw the legend of `content` in the framing's corner.
    pub(super) fn legend(&mut self, content: &SceneContent) {
        let s = self.stage;
        let entries = s.legend_entries(content, &self.camera);
        if entries.is_empty() {
            return;
        }
        let atlas = self.atlas;
        let em = atlas.size * LEGEND_SCALE;
        let pad = 0.4 * em;
        let row = row_height(em);
        let widest = entries
            .iter()
            .map(|e| self.sample_room(e.mark) + atlas.measure(&e.text) * LEGEND_SCALE)
            .fold(0.0f32, f32::max);
        let (w, h) = (widest + 3.0 * pad, entries.len() as f32 * row + 2.0 * pad);
        let room = self.framing.legend.map(|v| v as f32);
        let corner = self.framing.corner;
        let right = matches!(corner, Corner::BottomRight | Corner::TopRight);
        let bottom = matches!(corner, Corner::BottomRight | Corner::BottomLeft);
        let x0 = if right { room[2] - w } else { room[0] };
        let y0 = if bottom { room[3] - h } else { room[1] };
        let rect = [x0, y0, x0 + w, y0 + h];
        let panel = linear(s.palette.background, 0.85);
        let edge = linear(s.palette.grid, 1.0);
        atlas.panel(rect, panel, &mut self.out.text);
        let t = (0.08 * em).max(1.0);
        for (a, b) in [
            ([rect[0], rect[1]], [rect[2], rect[1]]),
            ([rect[2], rect[1]], [rect[2], rect[3]]),
            ([rect[2], rect[3]], [rect[0], rect[3]]),
            ([rect[0], rect[3]], [rect[0], rect[1]]),
        ] {
            atlas.segment(a, b, t, edge, &mut self.out.text);
        }
        let text = linear(s.palette.text, 1.0);
        for (i, entry) in entries.iter().enumerate() {
            let top = y0 + pad + i as f32 * row;
            let mid = top + 0.5 * row;
            let baseline = mid + 0.5 * atlas.ascent * LEGEND_SCALE;
            let x = x0 + pad;
            self.sample(entry.mark, x, mid, baseline, em);
            let tx = x + self.sample_room(entry.mark);
            self.write_scaled(&entry.text, tx, baseline, LEGEND_SCALE, f32::INFINITY, text);
        }
        self.out.legend = Some(LegendBox {
            rect: rect.map(f64::from),
            entries,
        });
    }

    fn sample_room(&self, mark: Mark) -> f32 {
        match mark {
            Mark::Cable => self.tension_scale_room(),
            _ => self.stage.sample_width(mark),
        }
    }

    /// Draw `mark`'s sample from pixel column `x`, centred on row `mid`.
    fn sample(&mut self, mark: Mark, x: f32, mid: f32, baseline: f32, em: f32) {
        let s = self.stage;
        let atlas = self.atlas;
        let w = SAMPLE_EMS * em;
        let stroke = (0.14 * em).max(1.5);
        if mark == Mark::Cable {
            self.tension_scale(x, baseline);
            return;
        }
        let out = &mut self.out.text;
        let ring = |out: &mut Vec<_>, cx: f32, r: f32, width: f32, colour: [f32; 4]| {
            const SIDES: usize = 12;
            for k in 0..SIDES {
                let a0 = k as f32 / SIDES as f32 * std::f32::consts::TAU;
                let a1 = (k + 1) as f32 / SIDES as f32 * std::f32::consts::TAU;
                atlas.segment(
                    [cx + r * a0.cos(), mid + r * a0.sin()],
                    [cx + r * a1.cos(), mid + r * a1.sin()],
                    width,
                    colour,
                    out,
                );
            }
        };
        let triad = |out: &mut Vec<_>, alpha: f32| {
            let o = [x + 0.3 * w, mid + 0.3 * em];
            let tips = [
                [o[0] + 0.55 * w, o[1] + 0.15 * em],
                [o[0] + 0.25 * w, o[1] - 0.75 * em],
                [o[0] - 0.2 * w, o[1] + 0.15 * em],
            ];
            for (axis, tip) in tips.iter().enumerate() {
                let colour = linear(s.palette.body[axis], alpha);
                atlas.segment(o, *tip, stroke, colour, out);
            }
        };
        match mark {
            Mark::Path => {
                let c = linear(s.palette.trace, 1.0);
                atlas.segment([x, mid], [x + w, mid], 1.5 * stroke, c, out);
            }
            Mark::Reference => {
                let c = linear(s.palette.reference, 1.0);
                for k in 0..3 {
                    let a = x + k as f32 * w / 3.0;
                    atlas.segment([a, mid], [a + 0.2 * w, mid], stroke, c, out);
                }
            }
            Mark::BodyAxes => triad(out, 1.0),
            Mark::Desired => triad(out, 0.45),
            Mark::Rotors => {
                let r = 0.3 * em;
                ring(
                    out,
                    x + 0.25 * w,
                    r,
                    stroke,
                    linear(s.palette.rotor_cw, 1.0),
                );
                ring(
                    out,
                    x + 0.7 * w,
                    r,
                    stroke,
                    linear(s.palette.rotor_ccw, 1.0),
                );
            }
            Mark::Saturated => {
                let c = linear(s.palette.saturated, 1.0);
                ring(out, x + 0.4 * w, 0.32 * em, 2.0 * stroke, c);
            }
            Mark::Failed => {
                let c = linear(s.palette.failed, 1.0);
                let (cx, r) = (x + 0.4 * w, 0.32 * em);
                ring(out, cx, r, stroke, c);
                atlas.segment([cx - r, mid - r], [cx + r, mid + r], stroke, c, out);
                atlas.segment([cx - r, mid + r], [cx + r, mid - r], stroke, c, out);
            }
            Mark::Cable => {}
            Mark::ScaleBar => {
                let (_, px) = s.scale_bar(&self.camera);
                let c = linear(s.palette.text, 1.0);
                let px = px as f32;
                let tick = 0.3 * em;
                atlas.segment([x, mid], [x + px, mid], stroke, c, out);
                atlas.segment([x, mid - tick], [x, mid + tick], stroke, c, out);
                atlas.segment([x + px, mid - tick], [x + px, mid + tick], stroke, c, out);
            }
            Mark::Grid => {
                let c = linear(s.palette.grid, 1.0);
                let (x1, y0, y1) = (x + 0.8 * w, mid - 0.4 * em, mid + 0.4 * em);
                for u in [x, x + 0.4 * w, x1] {
                    atlas.segment([u, y0], [u, y1], stroke, c, out);
                }
                for v in [y0, y1] {
                    atlas.segment([x, v], [x1, v], stroke, c, out);
                }
            }
        }
    }
}
