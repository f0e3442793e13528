//! Text: glyphs rasterised with fontdue from the embedded DejaVu Sans
//! (`assets/DejaVuSans.ttf`, licence beside it) into a one-channel
//! coverage atlas, and laid out on the CPU into pixel quads, with the
//! font's kerning pairs. No system font is read, so images are the same
//! on every machine.
//!
//! The atlas starts with printable ASCII; any other character the font
//! has (`ω`, `°`, `é`, ...) is rasterised into it the first time
//! [`GlyphAtlas::ensure`] sees it. A character the font lacks, a control
//! character, or one beyond the atlas's room prints as `?`.
//!
//! Layout is bounded whatever it is given: a frame's text holds at most
//! [`MAX_TEXT_VERTICES`] vertices, and glyphs past the right edge given to
//! [`GlyphAtlas::layout_clipped`] are not laid out.

use std::collections::HashMap;
use std::sync::OnceLock;

use super::RenderError;

/// The embedded font.
pub const FONT_BYTES: &[u8] = crate::assets::FONT_TTF;

/// Most text vertices (six a glyph or panel) one list receives: 65,536
/// quads, 12 MB, far more than any image shows and well inside every
/// device's buffer limit.
pub const MAX_TEXT_VERTICES: usize = 6 * 65_536;
/// Characters of one string looked at by [`GlyphAtlas::ensure`]: more
/// than any line of any image shows.
const ENSURE_SCAN: usize = 4096;
/// Most rows the atlas grows to (within every adapter's texture limit).
const MAX_HEIGHT: u32 = 2048;
/// Atlas width, pixels.
const WIDTH: u32 = 512;

/// The embedded font, parsed once per process.
fn font() -> Result<&'static fontdue::Font, RenderError> {
    static FONT: OnceLock<Result<fontdue::Font, &'static str>> = OnceLock::new();
    FONT.get_or_init(|| fontdue::Font::from_bytes(FONT_BYTES, fontdue::FontSettings::default()))
        .as_ref()
        .map_err(|&reason| RenderError::Font(reason))
}

/// Width of `text` set on one line at `size` pixels per em, pixels, from
/// the font's advances alone (no atlas needed, kerning left out, so at
/// or a little above what [`GlyphAtlas::measure`] gives). At most
/// [`ENSURE_SCAN`] characters are measured.
pub fn advance_width(text: &str, size: f32) -> f32 {
    match font() {
        Ok(font) => text
            .chars()
            .take(ENSURE_SCAN)
            .map(|c| font.metrics(c, size).advance_width)
            .sum(),
        Err(_) => 0.6 * size * text.chars().take(ENSURE_SCAN).count() as f32,
    }
}

/// Where one glyph lies in the atlas and how it sits on the baseline.
#[derive(Debug, Clone, Copy, Default)]
struct Glyph {
    /// Atlas rectangle, pixels: x, y, width, height.
    rect: [u32; 4],
    /// Offset of the bitmap's left edge from the pen, pixels.
    left: f32,
    /// Offset of the bitmap's top edge above the baseline, pixels.
    top: f32,
    /// Pen advance, pixels.
    advance: f32,
    /// The font's glyph index, for kerning.
    index: u16,
    /// Position in the printable ASCII range, for the kerning table;
    /// [`NOT_ASCII`] for any other character.
    slot: u8,
}

/// [`Glyph::slot`] of a character outside printable ASCII.
const NOT_ASCII: u8 = u8::MAX;
/// Printable ASCII characters, from the space to the tilde.
const ASCII_COUNT: usize = (b'~' - b' ') as usize + 1;

/// One vertex of a screen-space quad: pixel position (origin top left,
/// y down), atlas coordinates and linear RGBA colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TextVertex {
    /// Pixels.
    pub position: [f32; 2],
    /// Normalised atlas coordinates.
    pub uv: [f32; 2],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// A glyph atlas for one pixel size.
#[derive(Debug, Clone)]
pub struct GlyphAtlas {
    /// Printable ASCII, from the space on.
    ascii: Vec<Glyph>,
    /// Every other character seen so far (`?`'s glyph where none is drawn).
    others: HashMap<char, Glyph>,
    /// Kerning between every two printable ASCII glyphs, pixels, row by
    /// left glyph: looked up once here, since a frame's text kerns a few
    /// hundred pairs and the font's own lookup is a hash map's.
    ascii_kern: Vec<f32>,
    /// Shelf packing: where the next glyph goes, and the shelf's height.
    cursor: (u32, u32, u32),
    /// Atlas width, pixels.
    pub width: u32,
    /// Atlas height, pixels.
    pub height: u32,
    /// Coverage, one byte per pixel, row by row.
    pub pixels: Vec<u8>,
    /// Font size, pixels per em.
    pub size: f32,
    /// Distance between baselines, pixels.
    pub line_height: f32,
    /// Height of the capitals above the baseline, pixels.
    pub ascent: f32,
}

const FIRST: u8 = b' ';
const LAST: u8 = b'~';
/// A 4x4 block of full coverage at the atlas origin, for solid panels.
const SOLID: u32 = 4;

impl GlyphAtlas {
    /// Rasterise the printable ASCII range at `size` pixels per em.
    pub fn new(size: f32) -> Result<GlyphAtlas, RenderError> {
        let font = font()?;
        let mut atlas = GlyphAtlas {
            ascii: Vec::with_capacity(usize::from(LAST - FIRST) + 1),
            others: HashMap::new(),
            ascii_kern: Vec::new(),
            cursor: (SOLID + 1, 0, SOLID + 1),
            width: WIDTH,
            height: 0,
            pixels: Vec::new(),
            size,
            line_height: font
                .horizontal_line_metrics(size)
                .map(|m| m.new_line_size)
                .unwrap_or(size * 1.2),
            ascent: font.metrics('H', size).height as f32,
        };
        let rasters: Vec<_> = (FIRST..=LAST)
            .map(|c| (char::from(c), font.rasterize(char::from(c), size)))
            .collect();
        // Wider than 512 only for glyphs wider than that (a huge still).
        let widest = rasters.iter().map(|(_, (m, _))| m.width as u32).max();
        let needed = widest.unwrap_or(0) + SOLID + 2;
        if needed > atlas.width {
            atlas.width = needed.next_power_of_two();
        }
        for (c, (metrics, _)) in &rasters {
            let glyph = atlas
                .place(font, *c, metrics, u32::MAX)
                .expect("the atlas is as wide as the widest glyph");
            atlas.ascii.push(glyph);
        }
        atlas.ascii_kern = atlas
            .ascii
            .iter()
            .flat_map(|left| {
                atlas.ascii.iter().map(|right| {
                    font.horizontal_kern_indexed(left.index, right.index, size)
                        .unwrap_or(0.0)
                })
            })
            .collect();
        let (_, y, shelf) = atlas.cursor;
        atlas.height = (y + shelf).next_power_of_two().max(8);
        atlas.pixels = vec![0u8; (atlas.width * atlas.height) as usize];
        for row in 0..SOLID {
            let start = (row * atlas.width) as usize;
            atlas.pixels[start..start + SOLID as usize].fill(255);
        }
        for (i, (_, (_, bitmap))) in rasters.iter().enumerate() {
            let glyph = atlas.ascii[i];
            atlas.blit(&glyph, bitmap);
        }
        Ok(atlas)
    }

    /// Make room on the shelves for a glyph of `metrics`; `None` when the
    /// atlas is full.
    fn place(
        &mut self,
        font: &fontdue::Font,
        c: char,
        metrics: &fontdue::Metrics,
        max_height: u32,
    ) -> Option<Glyph> {
        let (w, h) = (metrics.width as u32, metrics.height as u32);
        let (mut x, mut y, mut shelf) = self.cursor;
        if w + 1 > self.width {
            return None;
        }
        if x + w + 1 > self.width {
            x = 0;
            y += shelf;
            shelf = 0;
        }
        if y + h + 1 > max_height {
            return None;
        }
        let glyph = Glyph {
            rect: [x, y, w, h],
            left: metrics.xmin as f32,
            top: metrics.ymin as f32 + h as f32,
            advance: metrics.advance_width,
            index: font.lookup_glyph_index(c),
            slot: u8::try_from(c)
                .ok()
                .filter(|b| (FIRST..=LAST).contains(b))
                .map_or(NOT_ASCII, |b| b - FIRST),
        };
        self.cursor = (x + w + 1, y, shelf.max(h + 1));
        Some(glyph)
    }

    /// Copy a glyph's coverage into its rectangle.
    fn blit(&mut self, glyph: &Glyph, bitmap: &[u8]) {
        let [gx, gy, w, _] = glyph.rect;
        for (r, line) in bitmap.chunks_exact(w.max(1) as usize).enumerate() {
            let start = ((gy + r as u32) * self.width + gx) as usize;
            self.pixels[start..start + line.len()].copy_from_slice(line);
        }
    }

    /// Rasterise every character of `text` not yet in the atlas that the
    /// font has. Returns true when the atlas changed (upload it again).
    pub fn ensure(&mut self, text: &str) -> Result<bool, RenderError> {
        let mut changed = false;
        for c in text.chars().take(ENSURE_SCAN) {
            if is_ascii_glyph(c) || self.others.contains_key(&c) {
                continue;
            }
            let font = font()?;
            let fallback = self.question_mark();
            let glyph = if c.is_control() || !font.has_glyph(c) {
                fallback
            } else {
                let (metrics, bitmap) = font.rasterize(c, self.size);
                let limit = MAX_HEIGHT.max(self.height);
                match self.place(font, c, &metrics, limit) {
                    Some(glyph) => {
                        let rows = glyph.rect[1] + glyph.rect[3] + 1;
                        if rows > self.height {
                            self.height = rows.next_power_of_two().min(limit);
                            self.pixels.resize((self.width * self.height) as usize, 0);
                        }
                        self.blit(&glyph, &bitmap);
                        changed = true;
                        glyph
                    }
                    None => fallback,
                }
            };
            self.others.insert(c, glyph);
        }
        Ok(changed)
    }

    /// The glyph of `c`: `?` for one not (yet) in the atlas.
    fn glyph(&self, c: char) -> Glyph {
        if is_ascii_glyph(c) {
            self.ascii[(u32::from(c) - u32::from(FIRST)) as usize]
        } else {
            self.others
                .get(&c)
                .copied()
                .unwrap_or_else(|| self.question_mark())
        }
    }

    /// What a character with no glyph prints as.
    fn question_mark(&self) -> Glyph {
        self.ascii[usize::from(b'?' - FIRST)]
    }

    /// The kerning between two glyphs, pixels.
    fn kern(&self, left: Option<Glyph>, right: &Glyph) -> f32 {
        if let Some(left) = left
            && left.slot != NOT_ASCII
            && right.slot != NOT_ASCII
        {
            return self.ascii_kern[usize::from(left.slot) * ASCII_COUNT + usize::from(right.slot)];
        }
        match (left, font()) {
            (Some(left), Ok(font)) => font
                .horizontal_kern_indexed(left.index, right.index, self.size)
                .unwrap_or(0.0),
            _ => 0.0,
        }
    }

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
        let mut pen = x.round();
        let baseline = baseline.round();
        let (aw, ah) = (self.width as f32, self.height as f32);
        let mut previous = None;
        for (at, c) in text.char_indices() {
            if out.len() + 6 > MAX_TEXT_VERTICES {
                return at;
            }
            let g = self.glyph(c);
            pen += self.kern(previous, &g);
            previous = Some(g);
            let x0 = pen + g.left;
            if x0 >= right {
                return at;
            }
            let [gx, gy, w, h] = g.rect;
            if w > 0 && h > 0 {
                let y0 = baseline - g.top;
                let (x1, y1) = (x0 + w as f32, y0 + h as f32);
                let (u0, v0) = (gx as f32 / aw, gy as f32 / ah);
                let (u1, v1) = ((gx + w) as f32 / aw, (gy + h) as f32 / ah);
                push_quad(out, [x0, y0, x1, y1], [u0, v0, u1, v1], color);
            }
            pen += g.advance;
        }
        text.len()
    }

    /// Where [`GlyphAtlas::layout`] puts the pen for each character of
    /// `text` set from `x`, pixels: the glyph origins, kerning included,
    /// so that a writer of text as text (the vector still) can place each
    /// character where the picture's quads are.
    pub fn pens(&self, text: &str, x: f32) -> Vec<f32> {
        let mut pen = x.round();
        let mut previous = None;
        let mut out = Vec::with_capacity(text.len());
        for c in text.chars() {
            let g = self.glyph(c);
            pen += self.kern(previous, &g);
            previous = Some(g);
            out.push(pen);
            pen += g.advance;
        }
        out
    }

    /// The atlas coordinates `[u0, v0, u1, v1]` a solid panel samples:
    /// the middle of the solid block, away from its edges. A text vertex
    /// whose coordinates lie inside the block is solid, not a glyph's.
    pub fn panel_uv(&self) -> [f32; 4] {
        let (aw, ah) = (self.width as f32, self.height as f32);
        [1.0 / aw, 1.0 / ah, 3.0 / aw, 3.0 / ah]
    }

    /// True where `vertex` samples the solid block (a panel or a
    /// screen-space mark such as the wind arrow), false for a glyph's.
    pub fn is_solid(&self, vertex: &TextVertex) -> bool {
        let [u, v] = vertex.uv;
        let block = SOLID as f32;
        u * self.width as f32 <= block && v * self.height as f32 <= block
    }

    /// As [`GlyphAtlas::layout_clipped`], with every glyph drawn `scale`
    /// times its size (the legend's 6 pt from the labels' 8 pt atlas:
    /// 0.75; the sampler filters the scaled glyphs).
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
    ) {
        let mut pen = x;
        let (aw, ah) = (self.width as f32, self.height as f32);
        let mut previous = None;
        for c in text.chars() {
            if out.len() + 6 > MAX_TEXT_VERTICES {
                break;
            }
            let g = self.glyph(c);
            pen += scale * self.kern(previous, &g);
            previous = Some(g);
            let x0 = pen + scale * g.left;
            if x0 >= right {
                break;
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

fn is_ascii_glyph(c: char) -> bool {
    (char::from(FIRST)..=char::from(LAST)).contains(&c)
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

#[cfg(test)]
#[path = "text_tests.rs"]
mod tests;
