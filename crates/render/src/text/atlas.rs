//! The glyph atlas: printable ASCII rasterised up front, any other
//! character the first time it is asked for, packed on shelves into one
//! coverage texture with a solid block for panels, and each glyph's
//! placement and kerning looked up.

use std::collections::HashMap;

use super::{ENSURE_SCAN, TextVertex, font};
use crate::RenderError;

/// Most rows the atlas grows to (within every adapter's texture limit).
const MAX_HEIGHT: u32 = 2048;
/// Atlas width, pixels.
const WIDTH: u32 = 512;

/// Where one glyph lies in the atlas and how it sits on the baseline.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Glyph {
    /// Atlas rectangle, pixels: x, y, width, height.
    pub(super) rect: [u32; 4],
    /// Offset of the bitmap's left edge from the pen, pixels.
    pub(super) left: f32,
    /// Offset of the bitmap's top edge above the baseline, pixels.
    pub(super) top: f32,
    /// Pen advance, pixels.
    pub(super) advance: f32,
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
    pub(super) fn glyph(&self, c: char) -> Glyph {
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
    pub(super) fn kern(&self, left: Option<Glyph>, right: &Glyph) -> f32 {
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
}

fn is_ascii_glyph(c: char) -> bool {
    (char::from(FIRST)..=char::from(LAST)).contains(&c)
}
