//! What the binary embeds, once: the font every picture's text is drawn in.

/// DejaVu Sans (`assets/DejaVuSans.ttf`, its licence in
/// `assets/DejaVuSans-LICENSE.txt`): the GPU text atlas and the figures
/// share these bytes.
pub const FONT_TTF: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
