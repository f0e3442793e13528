//! A drawing backend wrapper that rasterises text with fontdue.
//!
//! plotters 0.3.7's `ab_glyph` text drawing places each glyph at its pen
//! position without the glyph's left side bearing, so letters sit unevenly
//! ("e xact", "Th e"). This wrapper draws text itself, from the same
//! embedded face, with each glyph's bearing and kerning, and hands every
//! other drawing call to the wrapped backend unchanged. Text sizes keep the
//! meaning plotters gives them (the pixel height from ascender to
//! descender), so layout, which plotters still measures, agrees with what
//! is drawn.

use std::sync::OnceLock;

use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

use super::draw::FONT_BYTES;

fn face() -> Option<&'static fontdue::Font> {
    static FACE: OnceLock<Option<fontdue::Font>> = OnceLock::new();
    FACE.get_or_init(|| {
        fontdue::Font::from_bytes(FONT_BYTES, fontdue::FontSettings::default()).ok()
    })
    .as_ref()
}

/// `inner`, with text drawn by fontdue.
pub struct CrispText<DB>(pub DB);

impl<DB: DrawingBackend> DrawingBackend for CrispText<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        let Some(font) = face() else {
            // Unreachable with the embedded face; fall back to plotters.
            return self.0.draw_text(text, style, pos);
        };
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let Some(unit) = font.horizontal_line_metrics(1.0) else {
            return self.0.draw_text(text, style, pos);
        };
        // plotters' size is the ascender-to-descender height in pixels.
        let em = (style.size() as f32) / (unit.ascent - unit.descent);
        let ascent = unit.ascent * em;
        let descent = unit.descent * em;

        let mut glyphs = Vec::with_capacity(text.len());
        let mut pen = 0.0f32;
        let mut previous = None;
        for c in text.chars() {
            if let Some(p) = previous {
                pen += font.horizontal_kern(p, c, em).unwrap_or(0.0);
            }
            let (metrics, coverage) = font.rasterize(c, em);
            glyphs.push((pen, metrics, coverage));
            pen += metrics.advance_width;
            previous = Some(c);
        }
        let width = pen;
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -width / 2.0,
            HPos::Right => -width,
        };
        // Baseline below the anchor: the text's top, the middle of its
        // capitals, or its bottom.
        let baseline = match style.anchor().v_pos {
            VPos::Top => ascent,
            VPos::Center => 0.36 * (ascent - descent),
            VPos::Bottom => descent,
        };
        let transform = style.transform();
        let (w, h) = self.get_size();
        for (x, metrics, coverage) in glyphs {
            let left = (dx + x).round() as i32 + metrics.xmin;
            let top = baseline.round() as i32 - metrics.ymin - metrics.height as i32;
            for row in 0..metrics.height {
                for col in 0..metrics.width {
                    let a = coverage[row * metrics.width + col];
                    if a == 0 {
                        continue;
                    }
                    let (tx, ty) = transform.transform(left + col as i32, top + row as i32);
                    let (px, py) = (pos.0 + tx, pos.1 + ty);
                    if px < 0 || py < 0 || px >= w as i32 || py >= h as i32 {
                        continue;
                    }
                    let pixel = BackendColor {
                        alpha: color.alpha * f64::from(a) / 255.0,
                        rgb: color.rgb,
                    };
                    self.0.draw_pixel((px, py), pixel)?;
                }
            }
        }
        Ok(())
    }
}
