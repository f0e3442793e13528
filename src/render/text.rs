//! Text: printable ASCII rasterised once with fontdue from the embedded
//! DejaVu Sans (`assets/DejaVuSans.ttf`, licence beside it) into a
//! one-channel coverage atlas, and laid out on the CPU into pixel quads.
//! No system font is read, so images are the same on every machine.

use super::RenderError;

/// The embedded font.
pub const FONT_BYTES: &[u8] = crate::assets::FONT_TTF;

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
}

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
    glyphs: Vec<Glyph>,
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
        let font = fontdue::Font::from_bytes(FONT_BYTES, fontdue::FontSettings::default())
            .map_err(|e| RenderError::Font(e.to_string()))?;
        let rasters: Vec<_> = (FIRST..=LAST)
            .map(|c| font.rasterize(char::from(c), size))
            .collect();
        // Shelf packing into a fixed-width atlas.
        let width = 512u32;
        let (mut x, mut y, mut shelf) = (SOLID + 1, 0u32, SOLID + 1);
        let mut glyphs = Vec::with_capacity(rasters.len());
        for (metrics, _) in &rasters {
            let (w, h) = (metrics.width as u32, metrics.height as u32);
            if x + w + 1 > width {
                x = 0;
                y += shelf;
                shelf = 0;
            }
            glyphs.push(Glyph {
                rect: [x, y, w, h],
                left: metrics.xmin as f32,
                top: metrics.ymin as f32 + h as f32,
                advance: metrics.advance_width,
            });
            x += w + 1;
            shelf = shelf.max(h + 1);
        }
        let height = (y + shelf).next_power_of_two().max(8);
        let mut pixels = vec![0u8; (width * height) as usize];
        for row in 0..SOLID {
            let start = (row * width) as usize;
            pixels[start..start + SOLID as usize].fill(255);
        }
        for (glyph, (_, bitmap)) in glyphs.iter().zip(&rasters) {
            let [gx, gy, w, _] = glyph.rect;
            for (r, line) in bitmap.chunks_exact(w.max(1) as usize).enumerate() {
                let start = ((gy + r as u32) * width + gx) as usize;
                pixels[start..start + line.len()].copy_from_slice(line);
            }
        }
        let line = font
            .horizontal_line_metrics(size)
            .map(|m| m.new_line_size)
            .unwrap_or(size * 1.2);
        let ascent = font.metrics('H', size).height as f32;
        Ok(GlyphAtlas {
            glyphs,
            width,
            height,
            pixels,
            size,
            line_height: line,
            ascent,
        })
    }

    fn glyph(&self, c: char) -> Glyph {
        let code = u32::from(c);
        let index = if (u32::from(FIRST)..=u32::from(LAST)).contains(&code) {
            code - u32::from(FIRST)
        } else {
            u32::from(b'?' - FIRST)
        };
        self.glyphs[index as usize]
    }

    /// Width of `text` set on one line, pixels.
    pub fn measure(&self, text: &str) -> f32 {
        text.chars().map(|c| self.glyph(c).advance).sum()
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
        let mut pen = x.round();
        let baseline = baseline.round();
        let (aw, ah) = (self.width as f32, self.height as f32);
        for c in text.chars() {
            let g = self.glyph(c);
            let [gx, gy, w, h] = g.rect;
            if w > 0 && h > 0 {
                let x0 = pen + g.left;
                let y0 = baseline - g.top;
                let (x1, y1) = (x0 + w as f32, y0 + h as f32);
                let (u0, v0) = (gx as f32 / aw, gy as f32 / ah);
                let (u1, v1) = ((gx + w) as f32 / aw, (gy + h) as f32 / ah);
                push_quad(out, [x0, y0, x1, y1], [u0, v0, u1, v1], color);
            }
            pen += g.advance;
        }
    }

    /// Append a solid rectangle `[x0, y0, x1, y1]`, pixels.
    pub fn panel(&self, rect: [f32; 4], color: [f32; 4], out: &mut Vec<TextVertex>) {
        let (aw, ah) = (self.width as f32, self.height as f32);
        // Sample the middle of the solid block, away from its edges.
        let uv = [1.0 / aw, 1.0 / ah, 3.0 / aw, 3.0 / ah];
        push_quad(out, rect, uv, color);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atlas_holds_every_glyph_and_text_lays_out_left_to_right() {
        let atlas = GlyphAtlas::new(14.0).unwrap();
        assert!(atlas.line_height > 14.0 && atlas.ascent > 7.0);
        let mut quads = Vec::new();
        atlas.layout("t = 1.234 s", 10.0, 20.0, [1.0; 4], &mut quads);
        // Eight visible glyphs (spaces make none), six vertices each.
        assert_eq!(quads.len(), 8 * 6);
        assert!(quads[6].position[0] > quads[0].position[0]);
        assert!(atlas.measure("abc") > atlas.measure("ab"));
        assert!(atlas.pixels.iter().any(|&p| p > 200));
    }
}
