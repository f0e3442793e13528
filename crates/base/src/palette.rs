//! The colours every picture shares, renderer and plots alike, so that a
//! colour means the same thing in a frame, a still and a figure.
//!
//! Axes 1, 2 and 3 (b1 b2 b3, N E D, x y z) are the Okabe-Ito
//! vermillion, bluish green and blue (Okabe & Ito 2008, "Color Universal
//! Design"): three hues that stay apart under deuteranopia and
//! protanopia and in greyscale print. The plots' series follow the same
//! order, so that "x" in a figure is the colour of b1 and N in a frame.

/// An sRGB colour, 8 bits per channel.
pub type Srgb = [u8; 3];

pub mod vision;

/// The Okabe-Ito palette (sRGB), by its published names.
pub mod okabe_ito {
    use super::Srgb;
    /// Black, `#000000`.
    pub const BLACK: Srgb = [0, 0, 0];
    /// Orange, `#E69F00`.
    pub const ORANGE: Srgb = [230, 159, 0];
    /// Sky blue, `#56B4E9`.
    pub const SKY_BLUE: Srgb = [86, 180, 233];
    /// Bluish green, `#009E73`.
    pub const BLUISH_GREEN: Srgb = [0, 158, 115];
    /// Yellow, `#F0E442`.
    pub const YELLOW: Srgb = [240, 228, 66];
    /// Blue, `#0072B2`.
    pub const BLUE: Srgb = [0, 114, 178];
    /// Vermillion, `#D55E00`.
    pub const VERMILLION: Srgb = [213, 94, 0];
    /// Reddish purple, `#CC79A7`.
    pub const REDDISH_PURPLE: Srgb = [204, 121, 167];
}

/// Axes 1, 2, 3 in every picture and figure: vermillion, bluish green,
/// blue.
pub const AXIS: [Srgb; 3] = [
    okabe_ito::VERMILLION,
    okabe_ito::BLUISH_GREEN,
    okabe_ito::BLUE,
];

/// The plots' series colours, in series order: the three axes first (so
/// that a figure's x, y, z are the pictures' axes 1, 2, 3), then the rest
/// of Okabe-Ito.
pub const SERIES: [Srgb; 6] = [
    AXIS[0],
    AXIS[1],
    AXIS[2],
    okabe_ito::REDDISH_PURPLE,
    okabe_ito::ORANGE,
    okabe_ito::SKY_BLUE,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axes_are_the_first_three_series() {
        assert_eq!(SERIES[..3], AXIS);
        assert_eq!(AXIS[0], [0xD5, 0x5E, 0x00]);
    }
}
