//! The colours: the two palettes, and the conversion from the sRGB
//! values they are written in to the linear light the shaders work in.

/// Background and the colours that go with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Background {
    /// Near-white, for printed reports.
    #[default]
    Light,
    /// Near-black.
    Dark,
}

crate::render::names::named!(Background, "background", {
    Light => "light",
    Dark => "dark",
});
/// An sRGB colour, 8 bits per channel.
pub type Srgb = [u8; 3];

/// The colours of a scene, sRGB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Palette {
    /// Clear colour.
    pub background: Srgb,
    /// Overlay text.
    pub text: Srgb,
    /// Grid lines.
    pub grid: Srgb,
    /// Body triad e1, e2, e3.
    pub body: [Srgb; 3],
    /// Inertial triad e1, e2, e3.
    pub inertial: [Srgb; 3],
    /// Drone arms and hub.
    pub frame: Srgb,
    /// Nose marker.
    pub nose: Srgb,
    /// Rotor discs spinning clockwise seen from above (rotors 1 and 3).
    pub rotor_cw: Srgb,
    /// Rotor discs spinning anticlockwise seen from above (rotors 2 and 4).
    pub rotor_ccw: Srgb,
    /// Newest part of the trace.
    pub trace: Srgb,
    /// The reference path a controller follows (dashed), and the
    /// setpoint's cross.
    pub reference: Srgb,
    /// A rotor held at a speed limit: its rim and disc.
    pub saturated: Srgb,
    /// The bodies of a world, in turn (vehicles, then loads): each one's
    /// trace, a load's sphere, a drone's label. The first is `trace`, so
    /// that a single drone keeps its colours; beyond the last they repeat.
    pub bodies: [Srgb; BODY_COLOURS],
    /// The tension scale of a taut cable, from no tension to the scale's
    /// top, at evenly spaced stops (blended between them): part of
    /// inferno, which meets none of the other marks' colours.
    pub tension: [Srgb; 4],
    /// The tension scale's ends in words, for the legends.
    pub tension_names: (&'static str, &'static str),
    /// A slack cable.
    pub slack: Srgb,
    /// The ground's surface (issue 12).
    pub ground: Srgb,
    /// The ground's edge line, seen edge-on (front and side views).
    pub ground_edge: Srgb,
    /// A pose's shadow on the ground (drawn translucent).
    pub shadow: Srgb,
    /// A failed rotor (efficiency 0): its rim and the cross over it.
    pub failed: Srgb,
}

/// How many body colours a palette has before they repeat.
pub const BODY_COLOURS: usize = 8;

/// The body colours' names, in the order of [`Palette::bodies`] (both
/// palettes): the legends name the bodies by them.
pub const BODY_COLOUR_NAMES: [&str; BODY_COLOURS] = [
    "teal",
    "olive",
    "brown",
    "steel blue",
    "grey",
    "sea green",
    "tan",
    "plum",
];

impl Palette {
    /// The palette for a background.
    pub fn of(background: Background) -> Palette {
        match background {
            Background::Light => Palette {
                background: [250, 250, 247],
                text: [30, 30, 35],
                grid: [205, 207, 212],
                body: [[220, 30, 30], [20, 160, 40], [30, 80, 230]],
                inertial: [[120, 40, 40], [40, 100, 45], [40, 60, 125]],
                frame: [55, 55, 62],
                nose: [250, 190, 0],
                rotor_cw: [245, 140, 30],
                rotor_ccw: [150, 80, 220],
                trace: [0, 150, 170],
                reference: [200, 40, 150],
                saturated: [255, 45, 0],
                bodies: [
                    [0, 150, 170],
                    [105, 130, 20],
                    [140, 80, 40],
                    [60, 100, 160],
                    [100, 100, 110],
                    [30, 135, 85],
                    [160, 125, 70],
                    [125, 60, 110],
                ],
                // Inferno from 0 to 0.75 (its pale end is lost on white).
                tension: [[0, 0, 4], [87, 16, 110], [188, 55, 84], [249, 142, 9]],
                tension_names: ("black", "orange"),
                slack: [150, 150, 158],
                ground: [226, 218, 196],
                ground_edge: [120, 105, 80],
                shadow: [40, 36, 30],
                failed: [200, 0, 0],
            },
            Background::Dark => Palette {
                background: [22, 24, 28],
                text: [230, 230, 230],
                grid: [62, 66, 74],
                body: [[255, 70, 70], [60, 220, 80], [80, 140, 255]],
                inertial: [[170, 95, 95], [95, 160, 100], [100, 120, 185]],
                frame: [190, 190, 200],
                nose: [255, 210, 40],
                rotor_cw: [245, 150, 50],
                rotor_ccw: [170, 110, 240],
                trace: [40, 200, 220],
                reference: [240, 100, 200],
                saturated: [255, 70, 20],
                bodies: [
                    [40, 200, 220],
                    [170, 200, 60],
                    [210, 140, 90],
                    [110, 160, 240],
                    [170, 170, 180],
                    [70, 200, 140],
                    [220, 190, 130],
                    [200, 120, 190],
                ],
                // Inferno from 0.25 to 1 (its black end is lost on black).
                tension: [[87, 16, 110], [188, 55, 84], [249, 142, 9], [252, 255, 164]],
                tension_names: ("purple", "pale yellow"),
                slack: [120, 122, 130],
                ground: [52, 50, 44],
                ground_edge: [150, 135, 105],
                shadow: [0, 0, 0],
                failed: [255, 30, 30],
            },
        }
    }
}

impl Palette {
    /// The colour of body `index` (vehicles, then loads, in a world's
    /// order).
    pub fn body(&self, index: usize) -> Srgb {
        self.bodies[index % BODY_COLOURS]
    }

    /// The tension colour of `fraction` (0 to 1, clamped; not finite: 0)
    /// of the scale.
    pub fn tension_colour(&self, fraction: f64) -> Srgb {
        let f = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let last = self.tension.len() - 1;
        let x = f * last as f64;
        let i = (x.floor() as usize).min(last - 1);
        mix(self.tension[i], self.tension[i + 1], x - i as f64)
    }
}

/// sRGB 8-bit to linear RGBA with alpha `a`: undoes the sRGB transfer
/// curve (the targets are sRGB-encoded, so the
/// shaders work in linear light).
pub fn srgb_to_linear(c: Srgb, a: f32) -> [f32; 4] {
    let f = |v: u8| {
        let v = f32::from(v) / 255.0;
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), a]
}

/// `a` blended towards `b` by `t` (0 to 1), in sRGB.
pub fn mix(a: Srgb, b: Srgb, t: f64) -> Srgb {
    let t = t.clamp(0.0, 1.0);
    std::array::from_fn(|i| (f64::from(a[i]) * (1.0 - t) + f64::from(b[i]) * t).round() as u8)
}
