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

crate::names::named!(Background, "background", {
    Light => "light",
    Dark => "dark",
});
/// An sRGB colour, 8 bits per channel.
pub type Srgb = [u8; 3];

/// The colours of a scene, sRGB. Every two marks of different meaning
/// stay apart for a viewer with deuteranopia or protanopia as well as
/// full colour vision (the test below); where two colours are close
/// anyway, shape tells them apart too (an arrowhead on b1, a cross on a
/// failed rotor, hatching on a saturated one, dashes on the reference).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Palette {
    /// Clear colour.
    pub background: Srgb,
    /// Overlay text.
    pub text: Srgb,
    /// Grid lines.
    pub grid: Srgb,
    /// Body triad e1, e2, e3: [`crate::palette::AXIS`], as in every
    /// picture and figure.
    pub body: [Srgb; 3],
    /// Inertial triad e1, e2, e3: the same hues as the body triad (axis
    /// k is one colour everywhere), drawn thinner.
    pub inertial: [Srgb; 3],
    /// Drone arms and hub.
    pub frame: Srgb,
    /// Nose marker, an arrowhead along b1: b1's colour.
    pub nose: Srgb,
    /// Rotor discs spinning clockwise seen from above (rotors 1 and 3).
    pub rotor_cw: Srgb,
    /// Rotor discs spinning anticlockwise seen from above (rotors 2 and 4).
    pub rotor_ccw: Srgb,
    /// The flown centre-of-mass trace.
    pub trace: Srgb,
    /// The reference path a controller follows (dark grey, dashed, on a
    /// halo of the background's colour, under the trace), and the
    /// setpoint's cross.
    pub reference: Srgb,
    /// A rotor held at a speed limit: its thick rim and the hatching
    /// over its disc.
    pub saturated: Srgb,
    /// The bodies of a world, in turn (vehicles, then loads): each one's
    /// trace, a load's sphere, a drone's label. The first is `trace`, so
    /// that a single drone keeps its colours; beyond the last they repeat.
    pub bodies: [Srgb; BODY_COLOURS],
    /// The tension scale of a taut cable, one hue from light (no
    /// tension) to dark (the scale's top), blended between the two.
    pub tension: [Srgb; 2],
    /// The tension scale's ends in words, for the legends.
    pub tension_names: (&'static str, &'static str),
    /// A slack cable (thin, dashed): the scale's no-tension end.
    pub slack: Srgb,
    /// The ground's surface.
    pub ground: Srgb,
    /// The ground's edge line, seen edge-on (front and side views).
    pub ground_edge: Srgb,
    /// A pose's shadow on the ground (drawn translucent).
    pub shadow: Srgb,
    /// A failed rotor (efficiency 0): its rim and the cross over it.
    pub failed: Srgb,
    /// Marks of the physics drawn at the drone: the wind's arrow, the
    /// spin axis, the rotors' thrust arrows.
    pub annotation: Srgb,
}

/// How many body colours a palette has before they repeat.
pub const BODY_COLOURS: usize = 8;

/// The body colours' names, in the order of [`Palette::bodies`] (both
/// palettes): the legends name the bodies by them.
pub const BODY_COLOUR_NAMES: [&str; BODY_COLOURS] = [
    "purple",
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
        use crate::palette::{AXIS, okabe_ito};
        let light = Palette {
            background: [250, 250, 247],
            text: [30, 30, 35],
            grid: [205, 207, 212],
            body: AXIS,
            inertial: AXIS,
            frame: [45, 45, 50],
            nose: AXIS[0],
            rotor_cw: okabe_ito::ORANGE,
            rotor_ccw: okabe_ito::SKY_BLUE,
            trace: okabe_ito::REDDISH_PURPLE,
            reference: [85, 85, 85],
            saturated: okabe_ito::YELLOW,
            bodies: [
                okabe_ito::REDDISH_PURPLE,
                [105, 130, 20],
                [140, 80, 40],
                [60, 100, 160],
                [100, 100, 110],
                [30, 135, 85],
                [160, 125, 70],
                [125, 60, 110],
            ],
            tension: [[211, 185, 175], [119, 34, 0]],
            tension_names: ("light tan", "dark brown"),
            slack: [211, 185, 175],
            ground: [226, 218, 196],
            ground_edge: [120, 105, 80],
            shadow: [40, 36, 30],
            failed: okabe_ito::BLACK,
            annotation: [20, 20, 140],
        };
        // The dark one keeps the light one's axes, rotors, trace and
        // saturation, which read on both.
        match background {
            Background::Light => light,
            Background::Dark => Palette {
                background: [22, 24, 28],
                text: [230, 230, 230],
                grid: [62, 66, 74],
                frame: [200, 200, 210],
                reference: [100, 100, 100],
                bodies: [
                    okabe_ito::REDDISH_PURPLE,
                    [170, 200, 60],
                    [210, 140, 90],
                    [110, 160, 240],
                    [170, 170, 180],
                    [70, 200, 140],
                    [220, 190, 130],
                    [200, 120, 190],
                ],
                tension: [[230, 200, 160], [120, 60, 20]],
                tension_names: ("tan", "brown"),
                slack: [230, 200, 160],
                ground: [52, 50, 44],
                ground_edge: [150, 135, 105],
                shadow: [0, 0, 0],
                failed: [245, 245, 245],
                annotation: [120, 110, 255],
                ..light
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
        mix(self.tension[0], self.tension[1], f)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::palette::vision::{Lab, Vision, ciede2000};

    /// Least CIEDE2000 difference between two marks of different meaning
    /// in one picture, for each of full colour vision, deuteranopia and
    /// protanopia. A difference of 1 is about the least one sees between
    /// two large patches side by side; marks a few pixels wide need
    /// several times more (the finer the mark, the larger the difference
    /// must be: Stone, Szafir & Setlur 2014, "An engineering model for
    /// color difference as a function of size"), and 10 is what
    /// Okabe-Ito itself, a palette made for colour-blind readers, keeps
    /// under both dichromacies (its closest pair, orange and yellow, is
    /// 11.6 apart to a deuteranope).
    const LEAST_DIFFERENCE: f64 = 10.0;

    /// The colours of one picture by meaning: the axes (body and
    /// inertial triads share a meaning), the drone's parts, the paths,
    /// the rotors' states, the cables' scale ends and the annotations.
    /// A shadow is read by where it lies and the text by its words.
    fn meanings(p: &Palette) -> Vec<(&'static str, Vec<Srgb>)> {
        vec![
            ("background", vec![p.background]),
            ("axis 1", vec![p.body[0], p.inertial[0], p.nose]),
            ("axis 2", vec![p.body[1], p.inertial[1]]),
            ("axis 3", vec![p.body[2], p.inertial[2]]),
            ("frame", vec![p.frame]),
            ("rotor cw", vec![p.rotor_cw]),
            ("rotor ccw", vec![p.rotor_ccw]),
            ("trace", vec![p.trace, p.bodies[0]]),
            ("reference", vec![p.reference]),
            ("saturated", vec![p.saturated]),
            ("failed", vec![p.failed]),
            ("no tension", vec![p.tension_colour(0.0), p.slack]),
            ("peak tension", vec![p.tension_colour(1.0)]),
            ("annotation", vec![p.annotation]),
        ]
    }

    #[test]
    fn marks_of_different_meaning_stay_apart_to_deuteranopes_and_protanopes() {
        for background in [Background::Light, Background::Dark] {
            let m = meanings(&Palette::of(background));
            for (i, (a, colours_a)) in m.iter().enumerate() {
                for (b, colours_b) in &m[i + 1..] {
                    for &x in colours_a {
                        for &y in colours_b {
                            for vision in Vision::ALL {
                                let d = vision.difference(x, y);
                                assert!(
                                    d >= LEAST_DIFFERENCE,
                                    "{background:?}, {vision:?}: {a} {x:?} and {b} {y:?} only {d:.1} apart"
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_axes_are_the_shared_okabe_ito_constants_and_red_means_only_axis_1() {
        for background in [Background::Light, Background::Dark] {
            let p = Palette::of(background);
            assert_eq!(p.body, crate::palette::AXIS);
            assert_eq!(p.inertial, crate::palette::AXIS);
            for other in [p.failed, p.saturated, p.trace, p.reference, p.rotor_cw] {
                assert_ne!(other, crate::palette::AXIS[0]);
            }
        }
    }

    #[test]
    fn the_tension_scale_is_one_hue_darkening_with_tension() {
        let lab = |c: Srgb| -> Lab { Vision::Normal.lab(c) };
        for background in [Background::Light, Background::Dark] {
            let p = Palette::of(background);
            let steps: Vec<Lab> = (0..=20)
                .map(|k| lab(p.tension_colour(f64::from(k) / 20.0)))
                .collect();
            assert!(
                steps.windows(2).all(|w| w[1][0] < w[0][0]),
                "{background:?}"
            );
            // One hue: the hue angle stays within a few degrees.
            let hue = |l: &Lab| l[2].atan2(l[1]).to_degrees();
            let (least, most) = steps
                .iter()
                .map(hue)
                .fold((f64::MAX, f64::MIN), |(a, b), h| (a.min(h), b.max(h)));
            assert!(
                most - least < 30.0,
                "{background:?}: hue {least:.0} to {most:.0}"
            );
            assert!(ciede2000(steps[0], steps[20]) > 30.0);
            assert_eq!(p.tension_colour(f64::NAN), p.tension_colour(0.0));
        }
    }
}
