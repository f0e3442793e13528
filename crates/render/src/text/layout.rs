//! Text set into quads: measured, laid out on whole pixels (or scaled,
//! for the legend), each glyph's pen position for a writer of text as
//! text, and the solid strokes and panels drawn with the text. Every
//! call stops once its list holds [`MAX_TEXT_VERTICES`].

use super::{GlyphAtlas, MAX_TEXT_VERTICES, TextVertex};

impl GlyphAtlas {
    /// Width of `text` set on one line, pixels.
    pub fn measure(&self, text: &str) -> f32 {
        self.measure_within(text, f32::INFINITY)
    }

    /// Width of `text` set on one line, pixels, measured no further than
    /// `limit`: a longer text returns a width at or beyond `limit`.
    pub fn measure_within(&self, text: &str, limit: f32) -> f32 {
        let mut pen = 0.0;
        let mut previous = None;
        for c in text.chars() {
            if pen >= limit {
                break;
            }
            let g = self.glyph(c);
            pen += self.kern(previous, &g) + g.advance;
            previous = Some(g);
        }
        pen
    }

    /// Append the quads of `text` with its baseline starting at pixel
    /// `(x, baseline)`. Glyphs are placed on whole pixels so they stay sharp.
    pub fn layout(
        &self,
        text: &str,
        x: f32,
        baseline: f32,
        color: [f32; 4],
        out: &mut Vec<TextVertex>,
    ) {
        self.layout_clipped(text, x, baseline, f32::INFINITY, color, out);
    }

    /// As [`GlyphAtlas::layout`], stopping at the first glyph that would
    /// start at or beyond pixel column `right`, and once `out` holds
    /// [`MAX_TEXT_VERTICES`]. Returns the length in bytes of the start of
    /// `text` that was laid out (all of it unless it was cut).
    pub fn layout_clipped(
        &self,
        text: &str,
        x: f32,
        baseline: f32,
        right: f32,
        color: [f32; 4],
        out: &mut Vec<TextVertex>,
    ) -> usize {
        // Whole pixels at scale 1: times 1.0 every product below is exact,
        // so this is the unscaled layout, glyph for glyph.
        self.layout_scaled(text, x.round(), baseline.round(), 1.0, right, color, out)
    }

    /// Where [`GlyphAtlas::layout`] (at `scale` 1) or
    /// [`GlyphAtlas::layout_scaled`] puts the pen for each character of
    /// `text` set from `x`, pixels: the glyph origins, kerning included,
    /// so that a writer of text as text (the vector still) can place each
    /// character where the picture's quads are.
    pub fn pens(&self, text: &str, x: f32, scale: f32) -> Vec<f32> {
        let mut pen = if scale == 1.0 { x.round() } else { x };
        let mut previous = None;
        let mut out = Vec::with_capacity(text.len());
        for c in text.chars() {
            let g = self.glyph(c);
            pen += scale * self.kern(previous, &g);
            previous = Some(g);
            out.push(pen);
            pen += scale * g.advance;
        }
        out
    }

    /// As [`GlyphAtlas::layout_clipped`], with every glyph drawn `scale`
    /// times its size (the legend's 6 pt from the labels' 8 pt atlas:
    /// 0.75; the sampler filters the scaled glyphs), not rounded to whole
    /// pixels. Returns the length in bytes of the start of `text` laid out.
    #[allow(clippy::too_many_arguments)]
    pub fn layout_scaled(
        &self,
        text: &str,
        x: f32,
        baseline: f32,
        scale: f32,
        right: f32,
        color: [f32; 4],
        out: &mut Vec<TextVertex>,
    ) -> usize {
        let mut pen = x;
        let (aw, ah) = (self.width as f32, self.height as f32);
        let mut previous = None;
        for (at, c) in text.char_indices() {
            if out.len() + 6 > MAX_TEXT_VERTICES {
                return at;
            }
            let g = self.glyph(c);
            pen += scale * self.kern(previous, &g);
            previous = Some(g);
            let x0 = pen + scale * g.left;
            if x0 >= right {
                return at;
            }
            let [gx, gy, w, h] = g.rect;
            if w > 0 && h > 0 {
                let y0 = baseline - scale * g.top;
                let (x1, y1) = (x0 + scale * w as f32, y0 + scale * h as f32);
                let (u0, v0) = (gx as f32 / aw, gy as f32 / ah);
                let (u1, v1) = ((gx + w) as f32 / aw, (gy + h) as f32 / ah);
                push_quad(out, [x0, y0, x1, y1], [u0, v0, u1, v1], color);
            }
            pen += scale * g.advance;
        }
        text.len()
    }

    /// Append a solid stroke from pixel `a` to pixel `b`, `width` pixels
    /// wide (a leader line, a legend's sample).
    pub fn segment(
        &self,
        a: [f32; 2],
        b: [f32; 2],
        width: f32,
        color: [f32; 4],
        out: &mut Vec<TextVertex>,
    ) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if out.len() + 6 > MAX_TEXT_VERTICES || !(len.is_finite() && len > 1e-3) {
            return;
        }
        let (nx, ny) = (-dy / len * 0.5 * width, dx / len * 0.5 * width);
        let (aw, ah) = (self.width as f32, self.height as f32);
        let uv = [2.0 / aw, 2.0 / ah];
        let v = |x: f32, y: f32| TextVertex {
            position: [x, y],
            uv,
            color,
        };
        let (p, q, r, t) = (
            v(a[0] + nx, a[1] + ny),
            v(b[0] + nx, b[1] + ny),
            v(b[0] - nx, b[1] - ny),
            v(a[0] - nx, a[1] - ny),
        );
        out.extend_from_slice(&[p, q, r, p, r, t]);
    }

    /// Append a solid rectangle `[x0, y0, x1, y1]`, pixels.
    pub fn panel(&self, rect: [f32; 4], color: [f32; 4], out: &mut Vec<TextVertex>) {
        if out.len() + 6 > MAX_TEXT_VERTICES {
            return;
        }
        push_quad(out, rect, self.panel_uv(), color);
    }
}

fn push_quad(out: &mut Vec<TextVertex>, p: [f32; 4], uv: [f32; 4], color: [f32; 4]) {
    let v = |x: f32, y: f32, u: f32, w: f32| TextVertex {
        position: [x, y],
        uv: [u, w],
        color,
    };
    let (a, b, c, d) = (
        v(p[0], p[1], uv[0], uv[1]),
        v(p[2], p[1], uv[2], uv[1]),
        v(p[2], p[3], uv[2], uv[3]),
        v(p[0], p[3], uv[0], uv[3]),
    );
    out.extend_from_slice(&[a, b, c, a, c, d]);
}
