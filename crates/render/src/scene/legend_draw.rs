//! The legend drawn: its boxed panel in the framing's corner, and each
//! entry's small sample (a line, a mini triad, a rotor icon, a scale
//! bar) before its words. What it lists is decided in [`super::legend`].

use super::framing::Corner;
use super::legend::{LEGEND_SCALE, LegendBox, Mark, SAMPLE_EMS, row_height};
use super::palette::srgb_to_linear as linear;
use super::{Builder, SceneContent};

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
            self.write(
                &entry.text,
                [tx, baseline],
                LEGEND_SCALE,
                f32::INFINITY,
                text,
            );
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
        // An arrowhead with its tip at `tip`, pointing along `dir`.
        let head = |out: &mut Vec<_>, tip: [f32; 2], dir: [f32; 2], colour: [f32; 4]| {
            let (l, h) = (0.35 * em, 0.2 * em);
            let back = [tip[0] - dir[0] * l, tip[1] - dir[1] * l];
            for side in [-1.0, 1.0] {
                let wing = [back[0] - dir[1] * h * side, back[1] + dir[0] * h * side];
                atlas.segment(tip, wing, stroke, colour, out);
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
            Mark::SpinAxis => {
                let c = linear(s.palette.annotation, 1.0);
                for k in 0..3 {
                    let a = x + k as f32 * 0.27 * w;
                    atlas.segment([a, mid], [a + 0.15 * w, mid], stroke, c, out);
                }
                head(out, [x + w, mid], [1.0, 0.0], c);
            }
            Mark::Thrust => {
                let c = linear(s.palette.annotation, 1.0);
                for u in [x + 0.25 * w, x + 0.65 * w] {
                    let base = mid + 0.45 * em;
                    atlas.segment([u, base], [u, mid - 0.1 * em], stroke, c, out);
                    head(out, [u, mid - 0.45 * em], [0.0, -1.0], c);
                }
            }
            Mark::CameTaut => {
                let load = linear(s.palette.body(1), 1.0);
                let c = linear(s.palette.annotation, 1.0);
                let cx = x + 0.4 * w;
                ring(out, cx, 0.12 * em, 0.24 * em, load);
                ring(out, cx, 0.36 * em, stroke, c);
            }
            Mark::Wind | Mark::Shadow => {}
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
