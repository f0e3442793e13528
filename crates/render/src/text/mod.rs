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
//!
//! - `atlas`: the glyphs rasterised and packed, looked up with their
//!   kerning;
//! - `layout`: text measured and set into quads, and the solid strokes
//!   and panels drawn with it.

use std::sync::OnceLock;

use super::RenderError;

mod atlas;
mod layout;

pub use atlas::GlyphAtlas;

/// The embedded font.
pub const FONT_BYTES: &[u8] = crate::assets::FONT_TTF;

/// Most text vertices (six a glyph or panel) one list receives: 65,536
/// quads, 12 MB, far more than any image shows and well inside every
/// device's buffer limit.
pub const MAX_TEXT_VERTICES: usize = 6 * 65_536;
/// Characters of one string looked at by [`GlyphAtlas::ensure`]: more
/// than any line of any image shows.
const ENSURE_SCAN: usize = 4096;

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

#[cfg(test)]
mod tests;
