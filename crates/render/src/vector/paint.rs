//! Colours as an SVG writes them: linear RGB (as the geometry holds it)
//! to 8-bit sRGB, as the GPU's sRGB target writes it, and a translucent
//! mark's opacity chosen so that an SVG reader's sRGB blending gives the
//! GPU's linear one.

/// A colour as an SVG writes it: sRGB, 8 bits a channel, and an opacity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paint {
    /// sRGB.
    pub rgb: [u8; 3],
    /// Opacity, 0 to 1.
    pub alpha: f32,
}

impl Paint {
    /// A linear RGBA colour (as the geometry holds it), in sRGB.
    pub fn from_linear(c: [f32; 4]) -> Paint {
        Paint {
            rgb: [c[0], c[1], c[2]].map(linear_to_srgb),
            alpha: c[3].clamp(0.0, 1.0),
        }
    }

    /// A linear RGBA colour in sRGB with its opacity chosen so that an SVG
    /// reader, which blends in sRGB, gives over `background` (linear RGB)
    /// what the GPU gives blending in linear light: the least-squares fit
    /// over the channels. Without it a faint drone over the light
    /// background prints darker than in the PNG.
    pub fn over(c: [f32; 4], background: [f32; 3]) -> Paint {
        let paint = Paint::from_linear(c);
        if paint.is_opaque() {
            return paint;
        }
        let a = paint.alpha;
        let encode = |v: f32| f32::from(linear_to_srgb(v)) / 255.0;
        let (mut num, mut den) = (0.0f32, 0.0f32);
        for k in 0..3 {
            let target = encode(a * c[k] + (1.0 - a) * background[k]);
            let (fg, bg) = (encode(c[k]), encode(background[k]));
            num += (target - bg) * (fg - bg);
            den += (fg - bg) * (fg - bg);
        }
        let alpha = if den > 1e-6 {
            (num / den).clamp(0.0, 1.0)
        } else {
            a
        };
        Paint { alpha, ..paint }
    }

    /// Opaque enough to need no opacity attribute.
    pub fn is_opaque(&self) -> bool {
        self.alpha >= 0.999
    }
}

/// One linear channel, 0 to 1, as an 8-bit sRGB value.
pub fn linear_to_srgb(v: f32) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::srgb_to_linear;

    #[test]
    fn a_faint_mark_over_the_background_matches_linear_blending() {
        let background = srgb_to_linear([250, 250, 247], 1.0);
        let bg = [background[0], background[1], background[2]];
        let violet = srgb_to_linear([140, 80, 200], 0.35);
        let paint = Paint::over(violet, bg);
        // Linear blending lightens: less opacity in sRGB gives the same.
        assert!(paint.alpha < 0.35 && paint.alpha > 0.15, "{}", paint.alpha);
        for k in 0..3 {
            let gpu = linear_to_srgb(0.35 * violet[k] + 0.65 * bg[k]);
            let fg = f32::from(paint.rgb[k]);
            let back = f32::from(linear_to_srgb(bg[k]));
            let svg = paint.alpha * fg + (1.0 - paint.alpha) * back;
            assert!(
                (svg - f32::from(gpu)).abs() < 6.0,
                "channel {k}: {svg} vs {gpu}"
            );
        }
        let opaque = srgb_to_linear([140, 80, 200], 1.0);
        assert_eq!(Paint::over(opaque, bg), Paint::from_linear(opaque));
    }

    #[test]
    fn srgb_survives_the_round_trip_through_linear() {
        for v in 0..=255u8 {
            let linear = srgb_to_linear([v, v, v], 1.0);
            assert_eq!(linear_to_srgb(linear[0]), v);
        }
    }
}
