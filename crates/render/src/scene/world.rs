//! The marks of a world's other bodies: each one's trace in its own
//! colour, the loads as shaded spheres, the cables as lines (taut:
//! straight, solid and thick, coloured by tension on a scale of one hue,
//! light to dark, that the legend shows; slack: hanging as a catenary of
//! the cable's length, thin and dashed in the scale's light end),
//! and the tension scale drawn beside the legend's last line. A single
//! drone has none of these and draws nothing here.

use nalgebra::Vector3;

use super::catenary::catenary;
use super::palette::{BODY_COLOUR_NAMES, mix, srgb_to_linear as linear};
use super::strip::Dashes;
use super::{Builder, SceneContent, Trace, TracePoint};
use crate::format::trim_number;

/// The least part of its colour a trace keeps however old (blended
/// towards the background with age down to this), so that its oldest
/// part still reads.
pub const LEAST_TRACE_STRENGTH: f64 = 0.4;
/// Most traces beyond the first drawn.
pub const MAX_TRACES: usize = 512;
/// Most loads drawn.
pub const MAX_LOADS: usize = 256;
/// Most cables drawn.
pub const MAX_CABLES: usize = 256;
/// Dash period of a slack cable, design pixels.
const SLACK_DASH_PIXELS: f32 = 10.0;
/// Segments of a slack cable's curve.
const CABLE_SEGMENTS: usize = 32;
/// A load's sphere: rings from pole to pole, and segments round each.
const SPHERE_RINGS: usize = 8;
const SPHERE_SEGMENTS: usize = 16;
/// Least radius a load is drawn with, design pixels (so that a small
/// load on a large scene still shows).
pub(super) const MIN_LOAD_PIXELS: f64 = 3.0;
/// Boxes of the tension scale in the legend, and its length in ems.
const SCALE_BOXES: usize = 24;
pub(super) const SCALE_EMS: f32 = 6.0;

/// How long a frame marks a load whose cable came taut, s: a quarter of a
/// second, 15 frames at 60 fps, long enough to be seen in a video.
pub const TAUT_MARK_SECONDS: f64 = 0.25;
/// The ring round a load whose cable just came taut: its radius over the
/// load's drawn radius, and at least this many design pixels.
const TAUT_RING_RADII: f64 = 2.2;
const TAUT_RING_PIXELS: f64 = 9.0;
/// Segments of that ring.
const TAUT_RING_SEGMENTS: usize = 24;

/// Most bodies a legend names (their colours repeat beyond).
const NAMED_BODIES: usize = 8;

/// The legend's lines of a world whose bodies (vehicles, then loads) are
/// `names`: the bodies by colour where there are several, then, with
/// `cables`, what a slack and a taut cable look like and the tension
/// scale's range, 0 to `tension_max` N, and its ends' colours
/// (`scale_names`; the last line: the scale is drawn after it). `short`:
/// one line, for small images.
pub fn world_legend(
    names: &[&str],
    cables: bool,
    tension_max: Option<f64>,
    scale_names: (&str, &str),
    short: bool,
) -> Vec<String> {
    let mut bodies: Vec<String> = names
        .iter()
        .take(NAMED_BODIES)
        .enumerate()
        .map(|(i, name)| format!("{} {name}", BODY_COLOUR_NAMES[i % BODY_COLOUR_NAMES.len()]))
        .collect();
    if names.len() > NAMED_BODIES {
        bodies.push(format!("… ({} bodies, colours repeat)", names.len()));
    }
    let bodies = bodies.join(", ");
    let top = tension_max.map(trim_number).unwrap_or_default();
    let (low, high) = scale_names;
    let mut lines = Vec::new();
    if names.len() > 1 {
        lines.push(if short {
            bodies
        } else {
            format!("paths and names: {bodies}")
        });
    }
    if cables {
        if !short {
            lines.push(format!(
                "cables: slack thin, dashed, hanging; taut thick, straight, coloured by tension ({low} to {high})"
            ));
        }
        // Short, so that the scale drawn after it fits.
        lines.push(format!("cable tension 0 to {top} N"));
    }
    lines
}

/// `x` rounded up to one significant figure (3.4 to 4, 0.73 to 0.8, 12
/// to 20, 10 to 10): the top of the tension scale over a run's peak
/// `x`, so that the peak's colour lies past the scale's middle (`x`
/// over its rounding is above 1/2). Not finite or not above 0: as it is.
pub fn round_up_one_figure(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let unit = 10f64.powf(x.log10().floor());
    // Within rounding of a whole number of units: that number.
    let units = x / unit;
    let whole = units.round();
    let units = if (units - whole).abs() < 1e-9 * whole.max(1.0) {
        whole
    } else {
        units.ceil()
    };
    units * unit
}

/// The path of one body of a world beyond the first drone.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BodyTrace {
    /// Positions, oldest first, NED, m.
    pub points: Vec<TracePoint>,
    /// Its body colour ([`Palette::body`](super::Palette::body)).
    pub colour: usize,
}

/// A load at one instant: a sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadMark {
    /// Centre, NED, m.
    pub position: Vector3<f64>,
    /// Radius, m, as given: drawn larger than life by the drone's factor
    /// ([`Stage::drone_scale`](super::Stage::drone_scale)), as the drone
    /// is, and at least a few pixels on screen.
    pub radius: f64,
    /// Its body colour ([`Palette::body`](super::Palette::body)).
    pub colour: usize,
}

/// A cable at one instant, from its drone's centre of mass to its load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CableMark {
    /// The drone's end, NED, m.
    pub from: Vector3<f64>,
    /// The load's end, NED, m.
    pub to: Vector3<f64>,
    /// Rest length, m: a slack cable hangs as a curve this long.
    pub length: f64,
    /// Tension, N (0 slack).
    pub tension: f64,
    /// Taut (straight, coloured by tension) or slack (hanging, grey).
    pub taut: bool,
    /// Come taut after being slack just now (a frame: within
    /// [`TAUT_MARK_SECONDS`]; a still: since the pose before): a ring is
    /// drawn round its load.
    pub just_taut: bool,
}

impl Builder<'_> {
    /// A path, oldest first, fading from `colour` towards the background
    /// with age up to the picture's time but never below
    /// [`LEAST_TRACE_STRENGTH`] of its colour, through at most `most`
    /// points, as one joined strip. Returns the segments drawn.
    pub(super) fn path(
        &mut self,
        points: &[TracePoint],
        time: f64,
        colour: super::Srgb,
        most: usize,
    ) -> usize {
        let s = self.stage;
        let Some(first) = points.first() else {
            return 0;
        };
        let span = (time - first.t).max(1.0);
        let width = (4.0 * self.px).max(1.5);
        let step = points.len().div_ceil(most.max(2)).max(1);
        let fade = 1.0 - LEAST_TRACE_STRENGTH;
        let mut kept: Vec<_> = points
            .iter()
            .step_by(step)
            .map(|point| {
                let age = ((time - point.t).max(0.0) / span).min(1.0);
                let c = mix(colour, s.palette.background, fade * age);
                (point.position + self.trace_lift, linear(c, 1.0))
            })
            .collect();
        if let Some(last) = points.last()
            && !(points.len() - 1).is_multiple_of(step)
        {
            kept.push((last.position + self.trace_lift, linear(colour, 1.0)));
        }
        self.strip(&kept, width)
    }

    /// The other bodies' traces, at most [`MAX_TRACES`] of them and
    /// [`Trace::MAX_CAPACITY`] points of them all.
    pub(super) fn body_traces(&mut self, content: &SceneContent) {
        let traces = &content.traces[..content.traces.len().min(MAX_TRACES)];
        let most = (Trace::MAX_CAPACITY / traces.len().max(1)).max(2);
        for trace in traces {
            let colour = self.stage.palette.body(trace.colour);
            self.path(&trace.points, content.time, colour, most);
        }
    }

    /// Each load as a flat-shaded sphere of its radius times the drone's
    /// drawing factor, at least a few pixels across.
    pub(super) fn loads(&mut self, content: &SceneContent) {
        let least = MIN_LOAD_PIXELS * f64::from(self.px) * self.camera.metres_per_pixel();
        for load in content.loads.iter().take(MAX_LOADS) {
            let radius = (load.radius * self.stage.drone_scale).max(least);
            if !(radius.is_finite() && f32x3_finite(load.position)) {
                continue;
            }
            let colour = linear(self.stage.palette.body(load.colour), 1.0);
            let point = |ring: usize, segment: usize| {
                let polar = ring as f64 / SPHERE_RINGS as f64 * std::f64::consts::PI;
                let azimuth = segment as f64 / SPHERE_SEGMENTS as f64 * std::f64::consts::TAU;
                let (sp, cp) = polar.sin_cos();
                load.position + Vector3::new(sp * azimuth.cos(), sp * azimuth.sin(), cp) * radius
            };
            for ring in 0..SPHERE_RINGS {
                for segment in 0..SPHERE_SEGMENTS {
                    let next = (segment + 1) % SPHERE_SEGMENTS;
                    let (a, b) = (point(ring, segment), point(ring, next));
                    let (c, d) = (point(ring + 1, segment), point(ring + 1, next));
                    // Outward winding; the caps' rings meet in one point.
                    if ring > 0 {
                        self.triangle([a, b, c], colour, false);
                    }
                    if ring + 1 < SPHERE_RINGS {
                        self.triangle([b, d, c], colour, false);
                    }
                }
            }
        }
    }

    /// Each cable: taut, a straight, solid, thick line in its tension's
    /// colour; slack, its hanging curve, thin and dashed in the scale's
    /// no-tension colour.
    pub(super) fn cables(&mut self, content: &SceneContent) {
        let s = self.stage;
        let cables = &content.cables[..content.cables.len().min(MAX_CABLES)];
        let top = s.tension_max.unwrap_or_else(|| {
            cables
                .iter()
                .map(|c| c.tension)
                .filter(|t| t.is_finite())
                .fold(0.0, f64::max)
        });
        let taut_width = (5.0 * self.px).max(2.0);
        let slack_width = (1.5 * self.px).max(1.0);
        let period =
            f64::from((SLACK_DASH_PIXELS * self.px).max(6.0)) * self.camera.metres_per_pixel();
        let dashes = Dashes {
            period,
            on: 0.6 * period,
        };
        let slack = linear(s.palette.slack, 1.0);
        for cable in cables {
            if !(f32x3_finite(cable.from) && f32x3_finite(cable.to)) {
                continue;
            }
            let hanging = if cable.taut {
                None
            } else {
                catenary(cable.from, cable.to, cable.length)
            };
            let points: Vec<Vector3<f64>> = match hanging {
                Some(curve) => (0..=CABLE_SEGMENTS)
                    .map(|k| curve.at(k as f64 / CABLE_SEGMENTS as f64))
                    .collect(),
                None => vec![cable.from, cable.to],
            };
            if cable.taut {
                // Taut: straight, solid and thick, in its tension's colour.
                let fraction = if top > 0.0 { cable.tension / top } else { 0.0 };
                let colour = linear(s.palette.tension_colour(fraction), 1.0);
                self.line(cable.from, cable.to, taut_width, colour);
                if cable.just_taut {
                    self.taut_ring(cable.to, content);
                }
            } else {
                // Slack: hanging (or straight, where it cannot hang),
                // thin and dashed, in the scale's no-tension colour.
                self.dashed(&points, dashes, slack_width, slack, None);
            }
        }
    }

    /// A ring round the load at `at` (the cable's load end), facing the
    /// eye, in the annotation colour: the cable came taut just now.
    fn taut_ring(&mut self, at: Vector3<f64>, content: &SceneContent) {
        let mpp = self.camera.metres_per_pixel();
        let load = content
            .loads
            .iter()
            .take(MAX_LOADS)
            .filter(|l| (l.position - at).norm() < 1e-9)
            .map(|l| l.radius * self.stage.drone_scale)
            .fold(0.0, f64::max);
        let least = TAUT_RING_PIXELS * f64::from(self.px) * mpp;
        let radius = (TAUT_RING_RADII * load).max(least);
        let eye = self.camera.towards_eye();
        let Some(u) = eye
            .cross(&Vector3::z())
            .try_normalize(1e-9)
            .or_else(|| eye.cross(&Vector3::x()).try_normalize(1e-9))
        else {
            return;
        };
        let v = eye.cross(&u);
        if !(radius.is_finite() && f32x3_finite(at + u * radius)) {
            return;
        }
        let colour = linear(self.stage.palette.annotation, 1.0);
        let width = (3.0 * self.px).max(1.5);
        let ring: Vec<_> = (0..=TAUT_RING_SEGMENTS)
            .map(|k| {
                let a = k as f64 / TAUT_RING_SEGMENTS as f64 * std::f64::consts::TAU;
                (at + (u * a.cos() + v * a.sin()) * radius, colour)
            })
            .collect();
        self.strip(&ring, width);
    }

    /// What a label must not cover of a world, on screen: the other
    /// bodies' paths (into `path`, about 400 points of them all), the
    /// loads and points along the cables (into `marks`: x, y, radius).
    pub(super) fn world_marks(
        &self,
        content: &SceneContent,
        path: &mut Vec<(f64, f64)>,
        marks: &mut Vec<(f64, f64, f64)>,
    ) {
        let camera = self.camera;
        let at = |p: Vector3<f64>| {
            let (x, y, _) = camera.project(p);
            (x, y)
        };
        let traces = &content.traces[..content.traces.len().min(MAX_TRACES)];
        let total: usize = traces.iter().map(|t| t.points.len()).sum();
        let step = (total / 400).max(1);
        for trace in traces {
            path.extend(trace.points.iter().step_by(step).map(|p| at(p.position)));
        }
        let per_metre = 1.0 / camera.metres_per_pixel().max(1e-12);
        let em = f64::from(self.atlas.size);
        for load in content.loads.iter().take(MAX_LOADS) {
            let (x, y) = at(load.position);
            let radius = load.radius * self.stage.drone_scale;
            marks.push((x, y, radius * per_metre + 0.3 * em));
        }
        for cable in content.cables.iter().take(MAX_CABLES) {
            let curve = (!cable.taut)
                .then(|| catenary(cable.from, cable.to, cable.length))
                .flatten();
            for k in 0..=8 {
                let u = f64::from(k) / 8.0;
                let p = match &curve {
                    Some(c) => c.at(u),
                    None => cable.from + (cable.to - cable.from) * u,
                };
                let (x, y) = at(p);
                marks.push((x, y, 0.3 * em));
            }
        }
    }

    /// The tension scale, from no tension (left) to the stage's
    /// `tension_max` (right), as a row of boxes starting at pixel `x` on
    /// the text line whose baseline is `baseline`. Returns its width.
    pub(super) fn tension_scale(&mut self, x: f32, baseline: f32) -> f32 {
        let s = self.stage;
        let atlas = self.atlas;
        let width = SCALE_EMS * atlas.size;
        let (top, bottom) = (baseline - 0.75 * atlas.ascent, baseline);
        let each = width / SCALE_BOXES as f32;
        for i in 0..SCALE_BOXES {
            let f = (i as f64 + 0.5) / SCALE_BOXES as f64;
            let colour = linear(s.palette.tension_colour(f), 1.0);
            let x0 = x + i as f32 * each;
            atlas.panel(
                [x0, top, x0 + each + 0.5, bottom],
                colour,
                &mut self.out.text,
            );
        }
        width
    }

    /// Room the tension scale takes after a legend line, pixels (0
    /// without one).
    pub(super) fn tension_scale_room(&self) -> f32 {
        if self.stage.tension_max.is_some() {
            (SCALE_EMS + 0.5) * self.atlas.size
        } else {
            0.0
        }
    }
}

fn f32x3_finite(v: Vector3<f64>) -> bool {
    v.iter().all(|x| (*x as f32).is_finite())
}

#[cfg(test)]
mod tests {
    use super::super::{build, stage};
    use super::*;
    use crate::text::GlyphAtlas;

    #[test]
    fn the_tension_scale_ends_at_the_peak_rounded_up_to_one_figure_past_its_middle() {
        assert_eq!(round_up_one_figure(3.4), 4.0);
        assert_eq!(round_up_one_figure(12.0), 20.0);
        assert_eq!(round_up_one_figure(10.0), 10.0);
        assert_eq!(round_up_one_figure(0.96), 1.0);
        assert!((round_up_one_figure(0.73) - 0.8).abs() < 1e-12);
        assert!(round_up_one_figure(f64::NAN).is_nan());
        let palette = super::super::Palette::of(super::super::Background::Light);
        let lightness =
            |f: f64| crate::palette::vision::Vision::Normal.lab(palette.tension_colour(f))[0];
        let middle = lightness(0.5);
        for k in 1..2000 {
            let peak = 0.01 * f64::from(k) * 1.37;
            let top = round_up_one_figure(peak);
            assert!(top >= peak && peak / top > 0.5, "{peak} over {top}");
            // The peak's colour is darker than the scale's middle.
            assert!(lightness(peak / top) < middle, "{peak} over {top}");
        }
    }

    #[test]
    fn a_world_of_countless_or_wild_bodies_builds_a_bounded_picture_promptly() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let far = Vector3::new(1e308, -1e308, 0.0);
        let nan = Vector3::repeat(f64::NAN);
        let wild = [Vector3::new(1.0, 0.0, -1.0), far, nan];
        let content = SceneContent {
            traces: (0..100_000)
                .map(|i| BodyTrace {
                    points: vec![
                        TracePoint {
                            t: 0.0,
                            position: wild[i % 3]
                        };
                        4
                    ],
                    colour: i,
                })
                .collect(),
            loads: (0..100_000)
                .map(|i| LoadMark {
                    position: wild[i % 3],
                    radius: [0.05, 1e308, f64::NAN][i % 3],
                    colour: i,
                })
                .collect(),
            cables: (0..100_000)
                .map(|i| CableMark {
                    from: wild[i % 3],
                    to: wild[(i + 1) % 3],
                    length: [0.5, 1e308, f64::INFINITY][i % 3],
                    tension: [0.1, f64::NAN, -1.0][i % 3],
                    taut: i % 2 == 0,
                    just_taut: i % 4 == 0,
                })
                .collect(),
            ..Default::default()
        };
        let started = std::time::Instant::now();
        let g = build(&s, &content, &atlas);
        assert!(started.elapsed().as_secs_f64() < 5.0);
        let sphere = 3 * 2 * SPHERE_SEGMENTS * (SPHERE_RINGS - 1);
        assert!(g.opaque.len() <= MAX_LOADS * sphere + 10_000);
        let lines = g.lines.len() + g.translucent_lines.len();
        assert!(
            lines <= Trace::MAX_CAPACITY + MAX_CABLES * CABLE_SEGMENTS + 1000,
            "{lines}"
        );
    }
}
