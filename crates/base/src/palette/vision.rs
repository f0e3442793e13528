//! How far apart two colours look, to a viewer with full colour vision
//! and to one with deuteranopia or protanopia: the CIEDE2000 colour
//! difference (Sharma, Wu & Dalal 2005, "The CIEDE2000 color-difference
//! formula: implementation notes, supplementary test data, and
//! mathematical observations", Color Res. Appl. 30(1)) and the
//! dichromacy simulation of Machado, Oliveira & Fernandes 2009 ("A
//! physiologically-based model for simulation of color vision
//! deficiency", IEEE TVCG 15(6)) at severity 1.0, applied in linear RGB.
//! The pictures' tests use it to check that every two marks of different
//! meaning stay apart for all three viewers.

use super::Srgb;

/// A colour in CIELAB (D65 white): L*, a*, b*.
pub type Lab = [f64; 3];

/// Who looks at a picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Vision {
    /// Full colour vision.
    Normal,
    /// No green-sensitive cones (about 1 % of men).
    Deuteranopia,
    /// No red-sensitive cones (about 1 % of men).
    Protanopia,
}

impl Vision {
    /// All three, for the tests that check a palette.
    pub const ALL: [Vision; 3] = [Vision::Normal, Vision::Deuteranopia, Vision::Protanopia];

    /// The linear-RGB matrix of Machado et al. 2009, severity 1.0.
    fn matrix(self) -> [[f64; 3]; 3] {
        match self {
            Vision::Normal => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            Vision::Deuteranopia => [
                [0.367322, 0.860646, -0.227968],
                [0.280085, 0.672501, 0.047413],
                [-0.011820, 0.042940, 0.968881],
            ],
            Vision::Protanopia => [
                [0.152286, 1.052583, -0.204868],
                [0.114503, 0.786281, 0.099216],
                [-0.003882, -0.048116, 1.051998],
            ],
        }
    }

    /// `colour` as this viewer sees it, in linear RGB (0 to 1, clamped).
    pub fn linear(self, colour: Srgb) -> [f64; 3] {
        let c = colour.map(decode);
        let m = self.matrix();
        std::array::from_fn(|i| (m[i][0] * c[0] + m[i][1] * c[1] + m[i][2] * c[2]).clamp(0.0, 1.0))
    }

    /// `colour` as this viewer sees it, in CIELAB.
    pub fn lab(self, colour: Srgb) -> Lab {
        linear_to_lab(self.linear(colour))
    }

    /// The CIEDE2000 difference between `a` and `b` as this viewer sees
    /// them.
    pub fn difference(self, a: Srgb, b: Srgb) -> f64 {
        ciede2000(self.lab(a), self.lab(b))
    }
}

/// An sRGB channel (8 bits) to linear light, 0 to 1.
fn decode(v: u8) -> f64 {
    let v = f64::from(v) / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear sRGB (0 to 1) to CIELAB, D65 white.
pub fn linear_to_lab(c: [f64; 3]) -> Lab {
    let x = 0.4124564 * c[0] + 0.3575761 * c[1] + 0.1804375 * c[2];
    let y = 0.2126729 * c[0] + 0.7151522 * c[1] + 0.0721750 * c[2];
    let z = 0.0193339 * c[0] + 0.1191920 * c[1] + 0.9503041 * c[2];
    let f = |t: f64| {
        const E: f64 = 216.0 / 24389.0;
        const K: f64 = 24389.0 / 27.0;
        if t > E {
            t.cbrt()
        } else {
            (K * t + 16.0) / 116.0
        }
    };
    let (fx, fy, fz) = (f(x / 0.95047), f(y), f(z / 1.08883));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The CIEDE2000 colour difference, with kL = kC = kH = 1, as Sharma,
/// Wu & Dalal 2005 write it (their equations 1 to 22).
pub fn ciede2000(lab1: Lab, lab2: Lab) -> f64 {
    use std::f64::consts::PI;
    let [l1, a1, b1] = lab1;
    let [l2, a2, b2] = lab2;
    let c_mean = 0.5 * (a1.hypot(b1) + a2.hypot(b2));
    let c7 = c_mean.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + 25f64.powi(7))).sqrt());
    let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
    let (c1p, c2p) = (a1p.hypot(b1), a2p.hypot(b2));
    let hue = |b: f64, a: f64| {
        if a == 0.0 && b == 0.0 {
            0.0
        } else {
            let h = b.atan2(a).to_degrees();
            if h < 0.0 { h + 360.0 } else { h }
        }
    };
    let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));
    let dl = l2 - l1;
    let dc = c2p - c1p;
    let dh = if c1p * c2p == 0.0 {
        0.0
    } else if (h2p - h1p).abs() <= 180.0 {
        h2p - h1p
    } else if h2p - h1p > 180.0 {
        h2p - h1p - 360.0
    } else {
        h2p - h1p + 360.0
    };
    let dhh = 2.0 * (c1p * c2p).sqrt() * (dh.to_radians() / 2.0).sin();
    let l_mean = 0.5 * (l1 + l2);
    let cp_mean = 0.5 * (c1p + c2p);
    let hp_mean = if c1p * c2p == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };
    let rad = |d: f64| d * PI / 180.0;
    let t = 1.0 - 0.17 * rad(hp_mean - 30.0).cos()
        + 0.24 * rad(2.0 * hp_mean).cos()
        + 0.32 * rad(3.0 * hp_mean + 6.0).cos()
        - 0.20 * rad(4.0 * hp_mean - 63.0).cos();
    let d_theta = 30.0 * (-((hp_mean - 275.0) / 25.0).powi(2)).exp();
    let cp7 = cp_mean.powi(7);
    let rc = 2.0 * (cp7 / (cp7 + 25f64.powi(7))).sqrt();
    let l50 = (l_mean - 50.0).powi(2);
    let sl = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let sc = 1.0 + 0.045 * cp_mean;
    let sh = 1.0 + 0.015 * cp_mean * t;
    let rt = -rad(2.0 * d_theta).sin() * rc;
    let (x, y, z) = (dl / sl, dc / sc, dhh / sh);
    (x * x + y * y + z * z + rt * y * z).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 1 of Sharma, Wu & Dalal 2005: its pairs and their ΔE00.
    const SHARMA: [(Lab, Lab, f64); 35] = [
        ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
        ([50.0, 3.1571, -77.2803], [50.0, 0.0, -82.7485], 2.8615),
        ([50.0, 2.8361, -74.0200], [50.0, 0.0, -82.7485], 3.4412),
        ([50.0, -1.3802, -84.2814], [50.0, 0.0, -82.7485], 1.0000),
        ([50.0, -1.1848, -84.8006], [50.0, 0.0, -82.7485], 1.0000),
        ([50.0, -0.9009, -85.5211], [50.0, 0.0, -82.7485], 1.0000),
        ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
        ([50.0, -1.0, 2.0], [50.0, 0.0, 0.0], 2.3669),
        ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0009], 7.1792),
        ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0010], 7.1792),
        ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0011], 7.2195),
        ([50.0, 2.4900, -0.0010], [50.0, -2.4900, 0.0012], 7.2195),
        ([50.0, -0.0010, 2.4900], [50.0, 0.0009, -2.4900], 4.8045),
        ([50.0, -0.0010, 2.4900], [50.0, 0.0010, -2.4900], 4.8045),
        ([50.0, -0.0010, 2.4900], [50.0, 0.0011, -2.4900], 4.7461),
        ([50.0, -0.0010, 2.4900], [50.0, 0.0012, -2.4900], 4.7461),
        ([50.0, 2.5000, 0.0], [50.0, 0.0, -2.5000], 4.3065),
        ([50.0, 2.5000, 0.0], [73.0, 25.0, -18.0], 27.1492),
        ([50.0, 2.5000, 0.0], [61.0, -5.0, 29.0], 22.8977),
        ([50.0, 2.5000, 0.0], [56.0, -27.0, -3.0], 31.9030),
        ([50.0, 2.5000, 0.0], [58.0, 24.0, 15.0], 19.4535),
        ([50.0, 2.5000, 0.0], [50.0, 3.1736, 0.5854], 1.0000),
        ([50.0, 2.5000, 0.0], [50.0, 3.2972, 0.0], 1.0000),
        ([50.0, 2.5000, 0.0], [50.0, 1.8634, 0.5757], 1.0000),
        ([50.0, 2.5000, 0.0], [50.0, 3.2592, 0.3350], 1.0000),
        (
            [60.2574, -34.0099, 36.2677],
            [60.4626, -34.1751, 39.4387],
            1.2644,
        ),
        (
            [63.0109, -31.0961, -5.8663],
            [62.8187, -29.7946, -4.0864],
            1.2630,
        ),
        (
            [61.2901, 3.7196, -5.3901],
            [61.4292, 2.2480, -4.9620],
            1.8731,
        ),
        (
            [35.0831, -44.1164, 3.7933],
            [35.0232, -40.0716, 1.5901],
            1.8645,
        ),
        (
            [22.7233, 20.0904, -46.6940],
            [23.0331, 14.9730, -42.5619],
            2.0373,
        ),
        (
            [36.4612, 47.8580, 18.3852],
            [36.2715, 50.5065, 21.2231],
            1.4146,
        ),
        (
            [90.8027, -2.0831, 1.4410],
            [91.1528, -1.6435, 0.0447],
            1.4441,
        ),
        (
            [90.9257, -0.5406, -0.9208],
            [88.6381, -0.8985, -0.7239],
            1.5381,
        ),
        (
            [6.7747, -0.2908, -2.4247],
            [5.8714, -0.0985, -2.2286],
            0.6377,
        ),
        (
            [2.0776, 0.0795, -1.1350],
            [0.9033, -0.0636, -0.5514],
            0.9082,
        ),
    ];

    #[test]
    fn ciede2000_gives_the_published_differences_of_sharma_wu_and_dalal() {
        for (i, (a, b, want)) in SHARMA.iter().enumerate() {
            let got = ciede2000(*a, *b);
            assert!(
                (got - want).abs() < 5e-5,
                "pair {}: {got} for {want}",
                i + 1
            );
            assert!((ciede2000(*b, *a) - got).abs() < 1e-9, "pair {}", i + 1);
        }
        assert_eq!(ciede2000([50.0, 10.0, -20.0], [50.0, 10.0, -20.0]), 0.0);
    }

    #[test]
    fn the_simulations_keep_white_and_grey_and_merge_red_with_green() {
        // Machado's matrices keep the achromatic axis (rows sum to 1).
        for vision in Vision::ALL {
            let white = vision.lab([255, 255, 255]);
            assert!(
                (white[0] - 100.0).abs() < 0.05 && white[1].abs() < 0.3,
                "{vision:?}"
            );
        }
        let lab = linear_to_lab([1.0, 0.0, 0.0]);
        assert!((lab[0] - 53.24).abs() < 0.02 && (lab[1] - 80.09).abs() < 0.05);
        // A red and an olive: far apart normally, close to a dichromat.
        let (red, green) = ([220, 40, 40], [110, 110, 40]);
        assert!(Vision::Normal.difference(red, green) > 30.0);
        assert!(Vision::Deuteranopia.difference(red, green) < 10.0);
        assert!(Vision::Protanopia.difference(red, green) < 10.0);
    }
}
