//! The scene as plain CPU data: from a [`Stage`] (what is fixed for a run)
//! and a [`SceneContent`] (what one picture shows) to vertex and instance
//! arrays for the three pipelines. No GPU here, so all of it is testable.
//! Every count that comes from the content is bounded (poses, trace
//! points, grid lines, text lines and glyphs), whatever it is given.
//!
//! - [`palette`]: the colours and the sRGB-to-linear conversion;
//! - [`trace`]: the centre-of-mass path in bounded memory;
//! - [`stage`]: what is fixed for a run: grid, legend, insets, camera;
//! - `geometry`: the grid, trace, triads and drone as vertices;
//! - `control`: the reference path and the ghost triad;
//! - `labels`: the letters, the pose labels and the text panels;
//! - `catenary`: the curve a slack cable hangs in;
//! - [`world`]: a world's other bodies: their traces, the loads and the
//!   cables (and the tension scale in the legend).
//!
//! What is drawn, in the NED world frame:
//! - the inertial triad at the origin, thin and dark, labelled N, E, D;
//! - for each [`PoseMark`]: the body triad along the columns of R (thick,
//!   labelled b1, b2, b3; e1 vermillion, e2 bluish green, e3 blue, the
//!   shared [`crate::palette::AXIS`], each with an arrowhead at every
//!   pose) and the drone (hub,
//!   arms to the four rotor positions, rotor discs coloured by spin sense
//!   with a chevron showing it, a nose marker along b1);
//! - the centre-of-mass trace, one joined strip (`strip`), fading
//!   towards the background with age but keeping at least 40 % of its
//!   colour, over the reference path;
//! - where a controller flies the run ([`control`]): the reference path,
//!   thin, dark grey and dashed on a light halo, under the trace (a cross
//!   where it is one point),
//!   the desired attitude Rd of each pose as a ghost triad (thin,
//!   translucent, no heads' labels), and each rotor held at a speed limit
//!   hatched, with a thick rim in the warning colour;
//! - in a world of several bodies ([`world`]): each other body's trace in
//!   its own colour, each load as a shaded sphere, each cable as a line
//!   (taut: solid, coloured by tension; slack: hanging as a catenary of
//!   its length, thin and dashed), and each drone's name beside it;
//! - a grid at a round spacing behind everything: below it (seen from
//!   iso or top), or in the vertical plane at the back (front, side);
//! - where the run has a ground (`ground`): the floor at its height (the
//!   grid on it) and each pose's shadow straight below it;
//! - where wind is on (`physics`): an arrow along the wind ending just
//!   upwind of the drone, and its speed at its tail; where the motion is
//!   a spin, its axis dashed through the centre of mass; with
//!   `--thrust-arrows`, each rotor's thrust as an arrow up its axis; a failed
//!   rotor crossed out in the failure colour, a degraded one's disc part
//!   filled;
//! - text: the overlay lines top left, the legend bottom left.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};

use super::camera::Camera;
use super::text::{GlyphAtlas, TextVertex};

mod catenary;
mod control;
mod environment;
pub mod framing;
mod geometry;
mod ground;
mod labels;
pub mod legend;
mod legend_draw;
mod occlusion;
pub mod palette;
mod physics;
pub mod stage;
mod strip;
pub mod trace;
pub mod world;

pub use catenary::{Catenary, catenary};
pub use control::{MAX_DASHES, MAX_OTHER_REFERENCES, MAX_REFERENCE_POINTS};
pub use framing::{Corner, Figure, Framing, Title};
pub use geometry::{LineInstance, MeshVertex};
pub use ground::GroundMark;
pub use labels::{LABEL_REACH_EMS, MAX_TEXT_LINES, PlacedLabel, distance_to};
pub use legend::{LegendBox, LegendEntry, Mark, marks_drawn};
pub use palette::{Background, Palette, Srgb, srgb_to_linear};
pub use physics::{LEAST_SPIN, THRUST_LENGTH, WIND_REFERENCE};
pub use stage::{Grid, MAX_GRID_LINES, Stage, font_size, round_up_nice};
pub use trace::{Trace, TracePoint};
pub use world::{
    BodyTrace, CableMark, LoadMark, MAX_CABLES, MAX_LOADS, MAX_TRACES, TAUT_MARK_SECONDS,
    round_up_one_figure, world_legend,
};

/// How far the traces are drawn towards the eye, pixels of depth (the
/// reference path is drawn half as far, so that it lies under them).
const TRACE_LIFT_PIXELS: f64 = 6.0;

/// Most poses one picture draws (the still draws at most 64).
pub const MAX_POSES: usize = 256;

/// The drone, or a faint copy of it, at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseMark {
    /// Centre of mass, NED, m.
    pub position: Vector3<f64>,
    /// R, body to inertial.
    pub rotation: Matrix3<f64>,
    /// Opacity, 0 to 1: 1 for the current pose, less for ghosts.
    pub alpha: f32,
    /// Text written beside the pose (a time, for stroboscopic figures).
    pub label: Option<String>,
    /// The attitude a controller asks for (Rd, body to inertial), drawn
    /// as a ghost triad at the pose; `None` open loop.
    pub desired_rotation: Option<Matrix3<f64>>,
    /// Rotor `i` is held at a speed limit (drawn in the warning colour);
    /// all false open loop.
    pub saturated: [bool; 4],
    /// The body colour ([`Palette::body`]) the label is written in (a
    /// drone's name in a world); `None`: the text colour.
    pub colour: Option<usize>,
    /// Efficiency of rotors 1..4: 1 healthy; a degraded rotor
    /// (between 0 and 1) has its disc filled over that fraction of its
    /// turn and its rim dashed; a failed one (0 or less) is crossed out.
    /// All 1 where no schedule is on.
    pub efficiency: [f64; 4],
    /// Body angular velocity w, rad/s, body frame, where the run's
    /// motion is a spin (open loop): its axis is drawn dashed through the
    /// centre of mass where it turns at least [`LEAST_SPIN`]. `None`:
    /// no axis.
    pub angular_velocity: Option<Vector3<f64>>,
    /// Each rotor's thrust over the thrust that carries a quarter of the
    /// vehicle's weight (1 at hover; 0 a failed rotor; above 1 in ground
    /// effect), drawn as arrows with `--thrust-arrows`. `None`: none.
    pub thrust: Option<[f64; 4]>,
}

impl PoseMark {
    /// A pose with nothing of a controller: no ghost triad, no rotor at
    /// a limit.
    pub fn new(position: Vector3<f64>, rotation: Matrix3<f64>, alpha: f32) -> PoseMark {
        PoseMark {
            position,
            rotation,
            alpha,
            label: None,
            desired_rotation: None,
            saturated: [false; 4],
            colour: None,
            efficiency: [1.0; 4],
            angular_velocity: None,
            thrust: None,
        }
    }
}

/// What one picture shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneContent {
    /// Drone poses to draw; the first one is the one a follow camera tracks.
    pub poses: Vec<PoseMark>,
    /// Centre-of-mass path of the first drone, oldest first, in the
    /// trace colour.
    pub trace: Vec<TracePoint>,
    /// The paths of a world's other bodies (drones after the first, then
    /// loads), each in its own colour, faded as `trace`. Empty for one
    /// drone. At most [`MAX_TRACES`] of them are drawn, and at most
    /// [`Trace::MAX_CAPACITY`] points of them all.
    pub traces: Vec<BodyTrace>,
    /// Loads, drawn as spheres (at most [`MAX_LOADS`]).
    pub loads: Vec<LoadMark>,
    /// Cables, drawn as lines (at most [`MAX_CABLES`]).
    pub cables: Vec<CableMark>,
    /// Simulated time of the picture, s: the trace fades with age from it.
    pub time: f64,
    /// Lines written at the top left.
    pub overlay: Vec<String>,
    /// The reference path a controller follows, oldest first (fixed for
    /// a run, shared between its frames, not faded); empty open loop. At
    /// most [`MAX_REFERENCE_POINTS`] of it are drawn.
    pub reference: Arc<[TracePoint]>,
    /// The reference paths of a world's other drones, drawn as
    /// `reference` (at most [`MAX_OTHER_REFERENCES`]); empty for one drone.
    pub references: Vec<Arc<[TracePoint]>>,
    /// The wind at the first drone, m/s, inertial NED, where wind is on:
    /// drawn as an arrow along it ending just upwind of the drone, with
    /// its speed in words at its tail. `None`: no arrow.
    pub wind: Option<Vector3<f64>>,
}

/// Everything one picture draws, ready for the GPU.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneGeometry {
    /// Opaque shaded triangles.
    pub opaque: Vec<MeshVertex>,
    /// Opaque lines, drawn after the opaque triangles.
    pub lines: Vec<LineInstance>,
    /// Translucent lines (a faint pose's arms and rims), drawn after the
    /// opaque lines without writing depth, so that they hide nothing.
    pub translucent_lines: Vec<LineInstance>,
    /// Translucent triangles (rotor discs, a faint pose's hub), drawn last
    /// in 3D without writing depth.
    pub translucent: Vec<MeshVertex>,
    /// Screen-space text and panels, drawn on top.
    pub text: Vec<TextVertex>,
    /// Each line of `text` as characters (what its glyph quads spell), in
    /// the order laid out, for a writer that keeps text as text (the
    /// vector still, [`crate::vector`]). Every glyph quad of
    /// `text` lies in the vertex range of one run.
    pub text_runs: Vec<TextRun>,
    /// How many of `opaque`, `lines`, `translucent_lines` and
    /// `translucent` (in that order) are the backdrop: the ground, the
    /// grid and the shadows on them, built first, behind every other
    /// mark. A writer that sorts by depth draws these first, as built.
    pub backdrop: [usize; 4],
    /// Where the legend panel was drawn and what it lists (`None`: no
    /// legend), for tests and the caption.
    pub legend: Option<LegendBox>,
    /// Where the picture's framing put the subject, the title, the legend
    /// and the gizmo.
    pub framing: Option<Framing>,
    /// Every label written (the triads' letters, the poses' labels).
    pub labels: Vec<PlacedLabel>,
}

/// One line of text as laid out: what [`GlyphAtlas::layout_clipped`] set
/// in a picture's [`SceneGeometry::text`].
#[derive(Debug, Clone, PartialEq)]
pub struct TextRun {
    /// The characters laid out (a cut line's start only).
    pub text: String,
    /// Where the pen starts and the baseline, pixels (origin top left, y
    /// down), on whole pixels as the glyphs are placed (at the atlas's
    /// size; a scaled run's as given).
    pub x: f32,
    /// The baseline, pixels from the top.
    pub baseline: f32,
    /// Font size, pixels per em.
    pub size: f32,
    /// Linear RGBA.
    pub color: [f32; 4],
    /// The run's glyph quads in [`SceneGeometry::text`].
    pub vertices: std::ops::Range<usize>,
}

struct Builder<'a> {
    stage: &'a Stage,
    camera: Camera,
    framing: Framing,
    atlas: &'a GlyphAtlas,
    px: f32,
    /// Where the traces are drawn from their points: a few pixels'
    /// depth towards the eye (the camera is orthographic: the same place
    /// on screen), so that a flown trace lies over the reference path it
    /// follows.
    trace_lift: Vector3<f64>,
    /// The drones and loads drawn, which hide the labels of what lies
    /// behind them.
    bodies: Vec<occlusion::Occluder>,
    out: SceneGeometry,
}

impl Builder<'_> {
    /// Lay out `text` with its pen starting at `pen` (x and the baseline,
    /// pixels), `scale` times the atlas's size, up to column `right`, and
    /// keep it as a [`TextRun`]. Every line of text goes through here: at
    /// the atlas's size as [`GlyphAtlas::layout_clipped`] does (on whole
    /// pixels), at another as [`GlyphAtlas::layout_scaled`] does (the
    /// legend's 6 pt from the labels' 8 pt atlas).
    fn write(&mut self, text: &str, pen: [f32; 2], scale: f32, right: f32, color: [f32; 4]) {
        let [x, baseline] = pen;
        let start = self.out.text.len();
        let out = &mut self.out.text;
        let laid = if scale == 1.0 {
            self.atlas
                .layout_clipped(text, x, baseline, right, color, out)
        } else {
            self.atlas
                .layout_scaled(text, x, baseline, scale, right, color, out)
        };
        // At the atlas's size the glyphs sit on whole pixels; scaled not.
        let place = |v: f32| if scale == 1.0 { v.round() } else { v };
        if laid > 0 {
            self.out.text_runs.push(TextRun {
                text: text[..laid].to_string(),
                x: place(x),
                baseline: place(baseline),
                size: self.atlas.size * scale,
                color,
                vertices: start..self.out.text.len(),
            });
        }
    }
}

/// The strings a picture of `content` on `stage` writes beyond ASCII
/// may need: the overlay, the poses' labels and the legend, each list
/// bounded as the builder bounds it. A glyph atlas ensures these first.
pub fn scene_texts<'a>(
    stage: &'a Stage,
    content: &'a SceneContent,
) -> impl Iterator<Item = &'a str> + 'a {
    let texts = content.overlay.iter().map(String::as_str);
    let labels = content.poses.iter().filter_map(|p| p.label.as_deref());
    let legend = stage.legend_lines.iter().flatten().map(String::as_str);
    texts
        .take(MAX_TEXT_LINES)
        .chain(labels.take(MAX_POSES))
        .chain(legend.take(MAX_TEXT_LINES))
}

/// Build the geometry of one picture.
pub fn build(stage: &Stage, content: &SceneContent, atlas: &GlyphAtlas) -> SceneGeometry {
    let framing = stage.framing_for(content);
    let camera = framing.camera;
    let lift = camera.towards_eye() * (TRACE_LIFT_PIXELS * camera.metres_per_pixel());
    let mut b = Builder {
        stage,
        camera,
        framing,
        atlas,
        px: stage.pixel_scale(),
        trace_lift: if lift.iter().all(|v| v.is_finite()) {
            lift
        } else {
            Vector3::zeros()
        },
        bodies: Vec::new(),
        out: SceneGeometry::default(),
    };
    let least_load = world::MIN_LOAD_PIXELS * f64::from(b.px) * camera.metres_per_pixel();
    b.bodies = occlusion::occluders(stage, content, least_load);
    b.ground();
    b.grid();
    b.shadows(content);
    b.out.backdrop = [
        b.out.opaque.len(),
        b.out.lines.len(),
        b.out.translucent_lines.len(),
        b.out.translucent.len(),
    ];
    b.reference(content);
    b.trace(content);
    b.body_traces(content);
    b.inertial_triad();
    b.cables(content);
    b.loads(content);
    for pose in content.poses.iter().take(MAX_POSES) {
        // Resting on the ground, not sunk into it (`Stage::drawn_pose`).
        let pose = &*stage.drawn_pose(pose);
        b.drone(pose);
        b.body_triad(pose);
        b.desired_triad(pose);
    }
    b.physics(content);
    // A frame's pose, or a still's last: one set of motor numbers, before
    // the poses' labels, which find places clear of them.
    if let Some(last) = content.poses[..content.poses.len().min(MAX_POSES)].last() {
        b.motor_labels(&stage.drawn_pose(last));
    }
    b.pose_labels(content);
    b.overlay(content);
    b.legend(content);
    b.out.framing = Some(framing);
    b.out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Bounds, CameraMode, RenderOptions, View};

    fn pose_at(position: Vector3<f64>) -> PoseMark {
        PoseMark::new(position, Matrix3::identity(), 1.0)
    }

    #[test]
    fn geometry_has_triads_drone_trace_and_text() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let pose = pose_at(Vector3::new(1.0, 0.0, -1.0));
        let trace = vec![
            TracePoint {
                t: 0.0,
                position: Vector3::zeros(),
            },
            TracePoint {
                t: 0.5,
                position: pose.position,
            },
        ];
        let content = SceneContent {
            poses: vec![pose],
            trace,
            time: 0.5,
            overlay: vec!["spin".into()],
            ..Default::default()
        };
        let g = build(&s, &content, &atlas);
        // Six arrow heads of 16 sides, two triangles a side, plus the hub and nose.
        assert_eq!(g.opaque.len(), 3 * (6 * 16 * 2 + 12 + 1));
        // Four rotor discs of 24 pieces, and the soft shadow on the grid
        // below (three discs of 24).
        assert_eq!(g.translucent.len(), 3 * 4 * 24 + 3 * 3 * 24);
        assert!(g.lines.len() > 4 * 24 + 6);
        assert!(!g.text.is_empty());
    }

    #[test]
    fn a_huge_position_builds_a_bounded_picture_promptly() {
        // Symptom: position=[1e308,0,0] hung in the grid builder, growing
        // memory 1 GB/s. Cause: grid lines counted from an unbounded extent.
        let far = Vector3::new(1e308, 0.0, 0.0);
        for view in View::ALL {
            for camera in CameraMode::ALL {
                let options = RenderOptions {
                    view: *view,
                    camera: *camera,
                    ..RenderOptions::default()
                };
                let b = Bounds::point(Vector3::zeros()).including([far]);
                let s = Stage::new(b, &crate::sim::VehicleParams::default(), &options);
                let atlas = GlyphAtlas::new(s.font_size()).unwrap();
                let content = SceneContent {
                    poses: vec![
                        PoseMark {
                            label: Some("t = 0.00 s".into()),
                            ..pose_at(far)
                        },
                        PoseMark {
                            label: Some("t = 0.10 s".into()),
                            ..pose_at(Vector3::repeat(f64::NAN))
                        },
                    ],
                    trace: vec![
                        TracePoint {
                            t: 0.0,
                            position: far
                        };
                        3
                    ],
                    time: 0.0,
                    overlay: vec!["far".into()],
                    reference: vec![
                        TracePoint {
                            t: 0.0,
                            position: far
                        };
                        3
                    ]
                    .into(),
                    ..Default::default()
                };
                let started = std::time::Instant::now();
                let g = build(&s, &content, &atlas);
                assert!(started.elapsed().as_secs_f64() < 1.0);
                assert!(g.lines.len() + g.translucent_lines.len() < 2 * MAX_GRID_LINES + 200);
            }
        }
    }

    #[test]
    fn huge_text_lays_out_a_bounded_number_of_quads() {
        // Symptom: a 10 MB name or description made wgpu panic ("Buffer size
        // 34359738368 is greater than ..."). Cause: a quad per character, unbounded.
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let huge = "W".repeat(10_000_000);
        let words = "word ".repeat(2_000_000);
        let content = SceneContent {
            poses: vec![PoseMark {
                label: Some(huge.clone()),
                ..pose_at(Vector3::new(1.0, 0.0, -1.0))
            }],
            trace: Vec::new(),
            time: 0.0,
            overlay: std::iter::once(huge.clone())
                .chain(std::iter::repeat_n("a line".to_string(), 100_000))
                .collect(),
            ..Default::default()
        };
        let mut s = s;
        s.legend_lines = Some(
            std::iter::once(words)
                .chain(std::iter::repeat_n(huge, 3))
                .chain(std::iter::repeat_n("a line".to_string(), 100_000))
                .collect(),
        );
        let started = std::time::Instant::now();
        let g = build(&s, &content, &atlas);
        assert!(started.elapsed().as_secs_f64() < 5.0);
        let bytes = std::mem::size_of_val(g.text.as_slice());
        assert!(g.text.len() <= crate::text::MAX_TEXT_VERTICES);
        assert!(bytes < 64 << 20, "{bytes} bytes of text vertices");
    }
}
