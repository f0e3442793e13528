//! The wind arrow (issue 12): in the top right corner, on a panel like
//! the overlay's, an arrow along the wind's direction in the image plane
//! (as long as the box where the wind lies in that plane, shorter as it
//! turns towards or away from the eye, a dot along the line of sight or
//! in still air) and its speed in words, e.g. `wind 3.2 m/s`.

use nalgebra::Vector3;

use super::palette::srgb_to_linear as linear;
use super::{Builder, SceneContent};
use crate::render::text::{MAX_TEXT_VERTICES, TextVertex};

/// Side of the arrow's box over the font size.
const BOX_EMS: f32 = 1.6;

/// The wind's text: its speed to 0.1 m/s.
pub fn wind_text(wind: Vector3<f64>) -> String {
    let speed = wind.norm();
    if speed.is_finite() {
        format!("wind {speed:.1} m/s")
    } else {
        "wind not finite".to_string()
    }
}

impl Builder<'_> {
    /// The wind's arrow and speed in the top right corner, where the
    /// content has a wind.
    pub(super) fn wind(&mut self, content: &SceneContent) {
        let Some(wind) = content.wind else {
            return;
        };
        let s = self.stage;
        let atlas = self.atlas;
        let text = wind_text(wind);
        let em = atlas.size;
        let pad = (0.5 * em).round();
        let side = (BOX_EMS * em).round();
        let right = s.width as f32;
        let text_width = atlas.measure_within(&text, right);
        let width = pad + text_width + pad + side + pad;
        let x0 = (right - width).max(0.0);
        let panel = [x0, 0.0, right, side + 2.0 * pad];
        atlas.panel(panel, linear(s.palette.background, 0.8), &mut self.out.text);
        let colour = linear(s.palette.text, 1.0);
        let centre = (right - pad - 0.5 * side, pad + 0.5 * side);
        let baseline = centre.1 + 0.5 * atlas.ascent;
        self.write(&text, x0 + pad, baseline, right, colour);
        // The wind's direction on screen: where a point moves, per pixel
        // of a 1 m step, as the camera projects it.
        let speed = wind.norm();
        let unit = if speed.is_finite() && speed > 0.0 {
            wind / speed
        } else {
            Vector3::zeros()
        };
        let at = s.scene.center();
        let metres = 100.0 * self.camera.metres_per_pixel();
        let (x, y, _) = self.camera.project(at);
        let (x1, y1, _) = self.camera.project(at + unit * metres);
        let (dx, dy) = ((x1 - x) / 100.0, (y1 - y) / 100.0);
        let in_plane = dx.hypot(dy);
        let solid = [1.0 / atlas.width as f32, 1.0 / atlas.height as f32];
        let tri = |p: [(f32, f32); 3], out: &mut Vec<TextVertex>| {
            if out.len() + 3 > MAX_TEXT_VERTICES {
                return;
            }
            out.extend(p.map(|(x, y)| TextVertex {
                position: [x, y],
                uv: solid,
                color: colour,
            }));
        };
        if !(in_plane.is_finite() && in_plane > 0.15) {
            let r = 0.12 * side;
            let (cx, cy) = centre;
            let quad = [(cx - r, cy - r), (cx + r, cy - r), (cx + r, cy + r)];
            tri(quad, &mut self.out.text);
            let quad = [(cx - r, cy - r), (cx + r, cy + r), (cx - r, cy + r)];
            tri(quad, &mut self.out.text);
            return;
        }
        let (ux, uy) = ((dx / in_plane) as f32, (dy / in_plane) as f32);
        let (nx, ny) = (-uy, ux);
        let length = 0.9 * side * (in_plane.min(1.0) as f32).max(0.3);
        let head = 0.4 * length;
        let half_shaft = 0.07 * side;
        let tail = (centre.0 - 0.5 * length * ux, centre.1 - 0.5 * length * uy);
        let tip = (centre.0 + 0.5 * length * ux, centre.1 + 0.5 * length * uy);
        let neck = (tip.0 - head * ux, tip.1 - head * uy);
        let off = |p: (f32, f32), k: f32| (p.0 + k * nx, p.1 + k * ny);
        let out = &mut self.out.text;
        let (a, b) = (off(tail, half_shaft), off(tail, -half_shaft));
        let (c, d) = (off(neck, -half_shaft), off(neck, half_shaft));
        tri([a, b, c], out);
        tri([a, c, d], out);
        let wide = 0.3 * side;
        tri([tip, off(neck, wide), off(neck, -wide)], out);
    }
}

#[cfg(test)]
mod tests {
    use super::super::{build, stage};
    use super::*;
    use crate::render::text::GlyphAtlas;

    #[test]
    fn the_wind_arrow_is_drawn_only_where_there_is_wind_in_the_top_right_corner() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let calm = build(&s, &SceneContent::default(), &atlas);
        let windy = SceneContent {
            wind: Some(Vector3::new(3.0, 1.0, 0.0)),
            ..Default::default()
        };
        let g = build(&s, &windy, &atlas);
        let extra = &g.text[calm.text.len()..];
        assert!(!extra.is_empty());
        let half = s.width as f32 / 2.0;
        assert!(extra.iter().all(|v| v.position[0] >= half - 1.0));
        assert_eq!(wind_text(Vector3::new(3.0, 0.0, 1.0)), "wind 3.2 m/s");
        assert_eq!(wind_text(Vector3::repeat(f64::NAN)), "wind not finite");
        // Along the line of sight, or not finite: a dot, still bounded.
        for wind in [Vector3::zeros(), Vector3::repeat(f64::INFINITY)] {
            let content = SceneContent {
                wind: Some(wind),
                ..Default::default()
            };
            assert!(build(&s, &content, &atlas).text.len() > calm.text.len());
        }
    }
}
