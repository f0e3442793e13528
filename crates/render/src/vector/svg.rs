//! The SVG text of a vector picture: the background, the shapes in
//! painter's order, then the text layer (panels, screen-space marks and
//! lines of text, in the order the picture laid them out) with text as
//! `<text>` in DejaVu Sans.
//!
//! Runs of shapes in one style become one `<path>` (a grid's lines, a
//! hub's faces), which keeps the file small and shows no seams between
//! the triangles of one fan; each polygon in such a path is wound the
//! same way, so that with the non-zero rule overlaps stay filled.

use std::fmt::Write;

use super::paint::Paint;
use super::project::Shape;
use crate::scene::{SceneGeometry, TextRun};
use crate::text::{GlyphAtlas, TextVertex};

/// Width of the edge drawn round an opaque polygon in its own colour,
/// pixels: it closes the hairline gaps an anti-aliasing SVG renderer
/// leaves between two shapes that share an edge (a cone's faces).
const SEAM_PX: f64 = 0.5;

/// The picture as SVG.
pub struct Document<'a> {
    /// Image size, pixels: the `viewBox`.
    pub size: (u32, u32),
    /// Printed size, mm: the `width` and `height`.
    pub printed_mm: (f64, f64),
    /// The background colour.
    pub background: Paint,
    /// The 3D marks, in painter's order.
    pub shapes: &'a [Shape],
    /// The picture's geometry (its text layer).
    pub geometry: &'a SceneGeometry,
    /// The atlas the text layer was laid out with.
    pub atlas: &'a GlyphAtlas,
}

impl Document<'_> {
    /// The SVG text.
    pub fn write(&self) -> String {
        let mut out = String::with_capacity(64 * (self.shapes.len() + 64));
        let (w, h) = self.size;
        let (mw, mh) = self.printed_mm;
        let _ = writeln!(out, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{}mm" height="{}mm" viewBox="0 0 {w} {h}">"#,
            Num(mw),
            Num(mh)
        );
        let _ = writeln!(
            out,
            r#"<rect width="{w}" height="{h}" fill="{}"/>"#,
            Hex(self.background.rgb)
        );
        let _ = writeln!(
            out,
            r#"<g id="scene" stroke-linecap="round" stroke-linejoin="round">"#
        );
        let mut batch = Batch::default();
        for shape in self.shapes {
            batch.push(shape, &mut out);
        }
        batch.flush(&mut out);
        out.push_str("</g>\n");
        out.push_str(
            r#"<g id="text" font-family="DejaVu Sans" xml:space="preserve" stroke-linejoin="round">"#,
        );
        out.push('\n');
        self.text_layer(&mut out);
        out.push_str("</g>\n</svg>\n");
        out
    }

    /// Panels, screen-space marks and lines of text, in laid-out order.
    fn text_layer(&self, out: &mut String) {
        let text = &self.geometry.text;
        let runs = &self.geometry.text_runs;
        let mut next_run = 0;
        let mut batch = Batch::default();
        let mut solid: Option<(Vec<[f64; 2]>, Paint)> = None;
        let flush_solid =
            |solid: &mut Option<(Vec<[f64; 2]>, Paint)>, batch: &mut Batch, out: &mut String| {
                if let Some((points, paint)) = solid.take() {
                    batch.push(&Shape::Polygon { points, paint }, out);
                }
            };
        for (i, tri) in text.chunks_exact(3).enumerate() {
            let first = 3 * i;
            while let Some(run) = runs.get(next_run).filter(|r| r.vertices.start <= first) {
                flush_solid(&mut solid, &mut batch, out);
                batch.flush(out);
                write_run(run, self.atlas, out);
                next_run += 1;
            }
            if !tri.iter().all(|v| self.atlas.is_solid(v)) {
                // A glyph: its run wrote it as text.
                continue;
            }
            if !tri.iter().flat_map(|v| v.position).all(on_page) {
                continue;
            }
            let paint = Paint::from_linear(tri[0].color);
            let p = |v: &TextVertex| [f64::from(v.position[0]), f64::from(v.position[1])];
            // A quad's second triangle (a, c, d) continues its first (a, b, c).
            if let Some((points, fill)) = &mut solid
                && *fill == paint
                && points.len() == 3
                && points[0] == p(&tri[0])
                && points[2] == p(&tri[1])
            {
                points.push(p(&tri[2]));
                continue;
            }
            flush_solid(&mut solid, &mut batch, out);
            solid = Some((tri.iter().map(p).collect(), paint));
        }
        flush_solid(&mut solid, &mut batch, out);
        batch.flush(out);
        for run in &runs[next_run.min(runs.len())..] {
            write_run(run, self.atlas, out);
        }
    }
}

/// One line of text as a `<text>` element, each character at the pen
/// position the atlas gave its glyph (an `x` list), so that a reader's
/// own advances and kerning cannot move it.
fn write_run(run: &TextRun, atlas: &GlyphAtlas, out: &mut String) {
    // Text at a pose that is not finite (NaN, 1e308 m) is placed nowhere.
    if !(on_page(run.x) && on_page(run.baseline)) {
        return;
    }
    let paint = Paint::from_linear(run.color);
    out.push_str("<text x=\"");
    // A legend's run is set smaller than the atlas, its pens scaled too.
    let scale = run.size / atlas.size;
    for (i, pen) in atlas.pens(&run.text, run.x, scale).iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{}", Num(f64::from(*pen)));
    }
    let _ = write!(
        out,
        r#"" y="{}" font-size="{}" fill="{}""#,
        Num(f64::from(run.baseline)),
        Num(f64::from(run.size)),
        Hex(paint.rgb)
    );
    if !paint.is_opaque() {
        let _ = write!(out, r#" fill-opacity="{}""#, Num(f64::from(paint.alpha)));
    }
    out.push('>');
    escape(&run.text, out);
    out.push_str("</text>\n");
}

/// Farthest from the image a screen-space mark may be and still be
/// written, pixels: anything farther (or not finite) is dropped.
const FAR_PX: f32 = 1.0e6;

fn on_page(v: f32) -> bool {
    v.is_finite() && v.abs() < FAR_PX
}

/// `text` as XML character data: markup escaped, and every character
/// XML cannot hold (a control character) as the `?` the atlas draws.
fn escape(text: &str, out: &mut String) {
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            c if c.is_control() || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('?'),
            c => out.push(c),
        }
    }
}

/// Consecutive shapes of one style, written as one `<path>`.
#[derive(Default)]
struct Batch {
    style: Option<Style>,
    d: String,
}

#[derive(Clone, Copy, PartialEq)]
enum Style {
    Stroke { paint: Paint, width: f64 },
    Fill { paint: Paint },
}

/// Most bytes of one path's data before it is written out, so that no
/// element grows without bound.
const MAX_PATH_BYTES: usize = 1 << 16;

impl Batch {
    fn push(&mut self, shape: &Shape, out: &mut String) {
        let style = match shape {
            Shape::Line { width, paint, .. } => Style::Stroke {
                paint: *paint,
                width: *width,
            },
            Shape::Polygon { paint, .. } => Style::Fill { paint: *paint },
        };
        if self.style != Some(style) || self.d.len() > MAX_PATH_BYTES {
            self.flush(out);
            self.style = Some(style);
        }
        match shape {
            Shape::Line { from, to, .. } => {
                let _ = write!(
                    self.d,
                    "M{} {}L{} {}",
                    Num(from[0]),
                    Num(from[1]),
                    Num(to[0]),
                    Num(to[1])
                );
            }
            Shape::Polygon { points, .. } => {
                // One winding for every polygon of the path (non-zero rule).
                let area: f64 = points
                    .iter()
                    .zip(points.iter().cycle().skip(1))
                    .map(|(p, q)| p[0] * q[1] - q[0] * p[1])
                    .sum();
                let mut corners: Vec<&[f64; 2]> = points.iter().collect();
                if area < 0.0 {
                    corners.reverse();
                }
                for (k, p) in corners.iter().enumerate() {
                    let op = if k == 0 { 'M' } else { 'L' };
                    let _ = write!(self.d, "{op}{} {}", Num(p[0]), Num(p[1]));
                }
                self.d.push('Z');
            }
        }
    }

    fn flush(&mut self, out: &mut String) {
        let Some(style) = self.style.take() else {
            return;
        };
        if self.d.is_empty() {
            return;
        }
        match style {
            Style::Stroke { paint, width } => {
                let _ = write!(
                    out,
                    r#"<path d="{}" fill="none" stroke="{}" stroke-width="{}""#,
                    self.d,
                    Hex(paint.rgb),
                    Num(width)
                );
                if !paint.is_opaque() {
                    let _ = write!(out, r#" stroke-opacity="{}""#, Num(f64::from(paint.alpha)));
                }
            }
            Style::Fill { paint } => {
                let _ = write!(out, r#"<path d="{}" fill="{}""#, self.d, Hex(paint.rgb));
                if paint.is_opaque() {
                    let _ = write!(
                        out,
                        r#" stroke="{}" stroke-width="{}""#,
                        Hex(paint.rgb),
                        Num(SEAM_PX)
                    );
                } else {
                    let _ = write!(out, r#" fill-opacity="{}""#, Num(f64::from(paint.alpha)));
                }
            }
        }
        out.push_str("/>\n");
        self.d.clear();
    }
}

/// A number to two decimals (a hundredth of a pixel), without trailing
/// zeros.
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = (self.0 * 100.0).round() / 100.0;
        // -0 prints as 0.
        let v = if v == 0.0 { 0.0 } else { v };
        let s = format!("{v:.2}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        f.write_str(s)
    }
}

/// An sRGB colour as `#rrggbb`.
struct Hex([u8; 3]);

impl std::fmt::Display for Hex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [r, g, b] = self.0;
        write!(f, "#{r:02x}{g:02x}{b:02x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_short() {
        assert_eq!(Num(12.0).to_string(), "12");
        assert_eq!(Num(12.5).to_string(), "12.5");
        assert_eq!(Num(-0.001).to_string(), "0");
        assert_eq!(Num(1.23456).to_string(), "1.23");
    }

    #[test]
    fn text_is_escaped_and_control_characters_become_question_marks() {
        let mut out = String::new();
        escape("a<b & c>\u{7}d", &mut out);
        assert_eq!(out, "a&lt;b &amp; c&gt;?d");
    }
}
