//! The scene as plain CPU data: from a [`Stage`] (what is fixed for a run)
//! and a [`SceneContent`] (what one picture shows) to vertex and instance
//! arrays for the three pipelines. No GPU here, so all of it is testable.
//!
//! What is drawn, in the NED world frame:
//! - the inertial triad at the origin, thin and dark, labelled N, E, D;
//! - for each [`PoseMark`]: the body triad along the columns of R (thick,
//!   labelled b1, b2, b3; e1 red, e2 green, e3 blue) and the drone (hub,
//!   arms to the four rotor positions, rotor discs coloured by spin sense
//!   with a chevron showing it, a nose marker along b1);
//! - the centre-of-mass trace, fading towards the background with age;
//! - a grid at a round spacing behind everything: below it (seen from
//!   iso or top), or in the vertical plane at the back (front, side);
//! - text: the overlay lines top left, the legend bottom left.

use nalgebra::{Matrix3, Vector3};

use super::RenderOptions;
use super::camera::{Bounds, Camera, CameraMode, View};
use super::text::{GlyphAtlas, TextVertex};
use crate::sim::{RotorLayout, VehicleParams};

/// Background and the colours that go with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Background {
    /// Near-white, for printed reports.
    #[default]
    Light,
    /// Near-black.
    Dark,
}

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
}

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
            },
        }
    }
}

/// sRGB 8-bit to linear RGBA with alpha `a` (the targets are sRGB, so the
/// shaders work in linear light).
pub fn linear(c: Srgb, a: f32) -> [f32; 4] {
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

fn mix(a: Srgb, b: Srgb, t: f64) -> Srgb {
    let t = t.clamp(0.0, 1.0);
    std::array::from_fn(|i| (f64::from(a[i]) * (1.0 - t) + f64::from(b[i]) * t).round() as u8)
}

/// One vertex of a shaded triangle: world position (NED, m), normal, linear RGBA.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MeshVertex {
    /// NED, metres.
    pub position: [f32; 3],
    /// World frame, need not be unit.
    pub normal: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// One thick segment: endpoints in world space (NED, m), width in pixels.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineInstance {
    /// Start x, y, z, then the width in pixels.
    pub start_width: [f32; 4],
    /// End x, y, z, then unused.
    pub end_pad: [f32; 4],
    /// Linear RGBA.
    pub color: [f32; 4],
}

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
}

/// One point of the centre-of-mass trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Simulated time, s.
    pub t: f64,
    /// Centre of mass, NED, m.
    pub position: Vector3<f64>,
}

/// The centre-of-mass path so far, in bounded memory: at most `capacity`
/// points. Points are kept every `stride` samples; when the buffer fills,
/// every second point is dropped (the newest is always kept) and the
/// stride doubles, so the path stays evenly sampled in time over the whole
/// run and memory stays flat however long the run is. The newest sample
/// is always appended as the end point, so the trace reaches the vehicle.
#[derive(Debug, Clone)]
pub struct Trace {
    points: Vec<TracePoint>,
    capacity: usize,
    stride: u64,
    pushed: u64,
    latest: Option<TracePoint>,
}

impl Trace {
    /// Points kept by default: smooth at 1280x720 for any run length.
    pub const DEFAULT_CAPACITY: usize = 2048;

    /// An empty trace holding at most `capacity` points (at least 4).
    pub fn new(capacity: usize) -> Self {
        Trace {
            points: Vec::with_capacity(capacity.max(4)),
            capacity: capacity.max(4),
            stride: 1,
            pushed: 0,
            latest: None,
        }
    }

    /// Add the next sample.
    pub fn push(&mut self, point: TracePoint) {
        if self.pushed.is_multiple_of(self.stride) {
            if self.points.len() == self.capacity {
                let mut i = 0;
                self.points.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
            if self.pushed.is_multiple_of(self.stride) {
                self.points.push(point);
            }
        }
        self.latest = Some(point);
        self.pushed += 1;
    }

    /// The kept points, oldest first, ending at the newest sample.
    pub fn points(&self) -> Vec<TracePoint> {
        let mut out = self.points.clone();
        if let Some(latest) = self.latest
            && out.last() != Some(&latest)
        {
            out.push(latest);
        }
        out
    }

    /// Points kept in memory, not counting the newest sample.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.latest.is_none()
    }
}

/// What one picture shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneContent {
    /// Drone poses to draw; the first one is the one a follow camera tracks.
    pub poses: Vec<PoseMark>,
    /// Centre-of-mass path, oldest first.
    pub trace: Vec<TracePoint>,
    /// Simulated time of the picture, s: the trace fades with age from it.
    pub time: f64,
    /// Lines written at the top left.
    pub overlay: Vec<String>,
}

/// What stays fixed over a run: sizes, grid, camera choice and colours.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// Bounding box of the centre of mass over the run, NED, m.
    pub trajectory: Bounds,
    /// Everything drawn (trajectory, drone reach, inertial triad, grid),
    /// NED, m: the depth range holds it.
    pub scene: Bounds,
    /// What the fit camera frames: spheres (centre, radius, m) round the
    /// trajectory box's corners (radius: the drone's reach) and the
    /// inertial triad's origin and tips. The grid is not framed: it runs
    /// on under the picture's edges.
    pub fit_spheres: Vec<(Vector3<f64>, f64)>,
    /// Rotor positions and spin senses of the vehicle, true size.
    pub rotors: RotorLayout,
    /// Drawn size over true size of the drone (the vehicle is drawn larger
    /// than life so that its attitude reads at any trajectory size).
    pub drone_scale: f64,
    /// Length of the inertial triad's arrows, m.
    pub inertial_axis_length: f64,
    /// Length of the body triad's arrows, m.
    pub body_axis_length: f64,
    /// The reference grid.
    pub grid: Grid,
    /// From where the camera looks.
    pub view: View,
    /// Fixed or following camera.
    pub camera: CameraMode,
    /// Colours.
    pub palette: Palette,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Text size over the frames' size (see [`font_size`]). Default 1;
    /// the still uses more, so that it reads when printed small.
    pub text_scale: f32,
    /// Lines of overlay text the fit camera keeps free at the top. Default 1.
    pub overlay_lines: usize,
    /// Legend lines written bottom left instead of the frames' legend
    /// ([`Stage::legend`]). Default `None`.
    pub legend_lines: Option<Vec<String>>,
}

/// A square grid in a plane normal to one inertial axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Axis normal to the plane: 0 north, 1 east, 2 down.
    pub normal_axis: usize,
    /// Coordinate of the plane along that axis, m.
    pub offset: f64,
    /// Spacing, m (1, 2 or 5 times a power of ten).
    pub spacing: f64,
    /// Extent along the two other axes in increasing order: [a_min, a_max,
    /// b_min, b_max], m, whole multiples of the spacing.
    pub extent: [f64; 4],
}

impl Grid {
    /// The two in-plane axes, in increasing order.
    pub fn plane_axes(&self) -> (usize, usize) {
        match self.normal_axis {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        }
    }
}

/// The smallest 1, 2 or 5 times a power of ten at or above `x`.
pub fn round_up_nice(x: f64) -> f64 {
    let x = x.max(1e-9);
    let decade = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|v| *v >= x * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade)
}

impl Stage {
    /// Lay out a run whose centre of mass stays in `trajectory`.
    pub fn new(trajectory: Bounds, params: &VehicleParams, options: &RenderOptions) -> Stage {
        let mut with_origin = trajectory;
        with_origin.include(Vector3::zeros());
        let extent = with_origin.size().max();
        // The inertial triad reads as a yardstick: a third of the span of
        // the run and the origin, at least 0.3 m so that a vehicle at rest
        // at the origin still has a scale.
        let inertial_axis_length = (0.35 * extent).max(0.3);
        let body_axis_length = 0.9 * inertial_axis_length;
        // Rotor tips reach 1.55 arm lengths; keep them inside the body triad.
        let drawn_arm = body_axis_length / 2.2;
        let drone_scale = (drawn_arm / params.arm_length.max(1e-6)).max(1.0);
        let reach = body_axis_length * 1.15;
        let mut scene = trajectory.expanded(reach);
        scene.include(Vector3::repeat(-0.15 * inertial_axis_length));
        scene.include(Vector3::repeat(1.15 * inertial_axis_length));
        // The grid goes behind everything as seen from the view: below
        // (down is +e3) for iso and top, at the far side for front and side.
        let gap = 0.05 * inertial_axis_length;
        let (normal_axis, offset) = match options.view {
            View::Iso | View::Top => (2, scene.max.z + gap),
            View::Front => (0, scene.max.x + gap),
            View::Side => (1, scene.min.y - gap),
        };
        let mut on_plane = scene.center();
        on_plane[normal_axis] = offset;
        scene.include(on_plane);
        let mut grid = Grid {
            normal_axis,
            offset,
            spacing: 1.0,
            extent: [0.0; 4],
        };
        let (a, b) = grid.plane_axes();
        let size = scene.size();
        grid.spacing = round_up_nice(size[a].max(size[b]) / 8.0);
        let snap = |v: f64, up: bool| {
            let k = v / grid.spacing;
            (if up { k.ceil() } else { k.floor() }) * grid.spacing
        };
        // Two cells beyond the scene on every side, so that the grid runs
        // on under the picture's edges rather than stopping inside it.
        // Each in-plane range is widened to twice the larger span, centred,
        // since a wide image shows more than a narrow run.
        let more = 2.0 * grid.spacing;
        let half = size[a].max(size[b]) + more;
        let (ca, cb) = (scene.center()[a], scene.center()[b]);
        grid.extent = [
            snap(ca - half, false),
            snap(ca + half, true),
            snap(cb - half, false),
            snap(cb + half, true),
        ];
        let mut fit_spheres: Vec<_> = trajectory.corners().iter().map(|c| (*c, reach)).collect();
        fit_spheres.push((Vector3::zeros(), 0.1 * inertial_axis_length));
        for axis in 0..3 {
            fit_spheres.push((
                Vector3::ith(axis, inertial_axis_length),
                0.15 * inertial_axis_length,
            ));
        }
        for (u, v) in [(0, 2), (1, 3)] {
            let mut corner = on_plane;
            corner[a] = grid.extent[u];
            corner[b] = grid.extent[v];
            scene.include(corner);
        }
        Stage {
            trajectory,
            scene,
            fit_spheres,
            rotors: RotorLayout::of(params),
            drone_scale,
            inertial_axis_length,
            body_axis_length,
            grid,
            view: options.view,
            camera: options.camera,
            palette: Palette::of(options.background),
            width: options.width,
            height: options.height,
            text_scale: 1.0,
            overlay_lines: 1,
            legend_lines: None,
        }
    }

    /// Draw the body triad `length` m long, and the drone to match (its
    /// rotor tips stay inside the triad), leaving the camera as it is.
    pub fn set_body_axis_length(&mut self, length: f64) {
        let arm = self.rotors.positions[0].norm().max(1e-6);
        self.body_axis_length = length;
        self.drone_scale = length / 2.2 / arm;
    }

    /// The camera for a picture: fixed in fit mode, centred on the first
    /// pose in follow mode.
    pub fn camera_for(&self, content: &SceneContent) -> Camera {
        match (self.camera, content.poses.first()) {
            (CameraMode::Follow, Some(pose)) => Camera::follow(
                pose.position,
                1.6 * self.body_axis_length,
                self.scene.size().norm() + (pose.position - self.scene.center()).norm(),
                self.view,
                self.width,
                self.height,
            ),
            _ => Camera::fit(
                &self.fit_spheres,
                &self.scene,
                self.view,
                self.width,
                self.height,
                self.insets(),
            ),
        }
    }

    /// Pixels per "design pixel": sizes are designed at 720 rows.
    pub fn pixel_scale(&self) -> f32 {
        (self.height as f32 / 720.0).max(0.25)
    }

    /// Font size of the overlay, pixels per em.
    pub fn font_size(&self) -> f32 {
        (font_size(self.height) * self.text_scale).round()
    }

    /// Pixels the fit camera keeps free at the top (one overlay line) and
    /// at the bottom (the legend's lines), with their panels' padding.
    pub fn insets(&self) -> (f64, f64) {
        let em = f64::from(self.font_size());
        let line = 1.17 * em;
        (
            self.overlay_lines as f64 * line + 1.5 * em,
            self.legend().len() as f64 * line + 1.5 * em,
        )
    }

    /// Legend lines written bottom left: what each mark means. Images
    /// under 360 rows get one short line, so the scene keeps the room.
    pub fn legend(&self) -> Vec<String> {
        if let Some(lines) = &self.legend_lines {
            return lines.clone();
        }
        let grid = format_length(self.grid.spacing);
        if self.height < 360 {
            return vec![format!(
                "thin NED inertial, thick b1 b2 b3 body; grid {grid} m; drone x{:.1}",
                self.drone_scale
            )];
        }
        vec![
            "thin N E D: inertial axes (NED)   thick b1 b2 b3: body axes = columns of R"
                .to_string(),
            format!(
                "rotors: orange CW, violet CCW from above   grid {grid} m   drone drawn x{:.1}",
                self.drone_scale
            ),
        ]
    }

    /// Body-frame point `p` (m, true size) of a pose, in world coordinates
    /// at drawn size.
    fn body_point(&self, pose: &PoseMark, p: Vector3<f64>) -> Vector3<f64> {
        pose.position + pose.rotation * (p * self.drone_scale)
    }

    /// Where the tip of body axis `axis` (0, 1, 2) of a pose is drawn, NED, m.
    pub fn body_axis_tip(&self, pose: &PoseMark, axis: usize) -> Vector3<f64> {
        pose.position + pose.rotation.column(axis) * self.body_axis_length
    }

    /// Where the tip of inertial axis `axis` is drawn, NED, m.
    pub fn inertial_axis_tip(&self, axis: usize) -> Vector3<f64> {
        Vector3::ith(axis, self.inertial_axis_length)
    }
}

/// Font size for images `height` pixels tall, pixels per em: 18 at 720
/// rows, never under 10 so that small test images stay legible.
pub fn font_size(height: u32) -> f32 {
    (18.0 * height as f32 / 720.0).round().max(10.0)
}

fn format_length(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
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
}

struct Builder<'a> {
    stage: &'a Stage,
    camera: Camera,
    atlas: &'a GlyphAtlas,
    px: f32,
    out: SceneGeometry,
}

/// Build the geometry of one picture.
pub fn build(stage: &Stage, content: &SceneContent, atlas: &GlyphAtlas) -> SceneGeometry {
    let mut b = Builder {
        stage,
        camera: stage.camera_for(content),
        atlas,
        px: stage.pixel_scale(),
        out: SceneGeometry::default(),
    };
    b.grid();
    b.trace(content);
    b.inertial_triad();
    for pose in &content.poses {
        b.drone(pose);
        b.body_triad(pose);
    }
    b.pose_labels(content);
    b.overlay(content);
    b.out
}

fn f32x3(v: Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl Builder<'_> {
    fn line(&mut self, a: Vector3<f64>, b: Vector3<f64>, width: f32, color: [f32; 4]) {
        let (a, b) = (f32x3(a), f32x3(b));
        // Faint marks must not write depth, or a ghost would hide the
        // path and the triads drawn after it.
        let target = if color[3] < 0.99 {
            &mut self.out.translucent_lines
        } else {
            &mut self.out.lines
        };
        target.push(LineInstance {
            start_width: [a[0], a[1], a[2], width],
            end_pad: [b[0], b[1], b[2], 0.0],
            color,
        });
    }

    fn triangle(&mut self, p: [Vector3<f64>; 3], color: [f32; 4], translucent: bool) {
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let n = f32x3(n.try_normalize(1e-12).unwrap_or(Vector3::z()));
        let target = if translucent || color[3] < 0.99 {
            &mut self.out.translucent
        } else {
            &mut self.out.opaque
        };
        for v in p {
            target.push(MeshVertex {
                position: f32x3(v),
                normal: n,
                color,
            });
        }
    }

    fn grid(&mut self) {
        let s = self.stage;
        let g = s.grid;
        let color = linear(s.palette.grid, 1.0);
        let axis = linear(mix(s.palette.grid, s.palette.text, 0.25), 1.0);
        let (a, b) = g.plane_axes();
        let [a0, a1, b0, b1] = g.extent;
        let width = (1.5 * self.px).max(1.0);
        let point = |u: f64, v: f64| {
            let mut p = Vector3::ith(g.normal_axis, g.offset);
            p[a] = u;
            p[b] = v;
            p
        };
        let count = |lo: f64, hi: f64| ((hi - lo) / g.spacing).round() as i64;
        for i in 0..=count(a0, a1) {
            let u = a0 + i as f64 * g.spacing;
            let c = if u.abs() < 1e-9 { axis } else { color };
            self.line(point(u, b0), point(u, b1), width, c);
        }
        for i in 0..=count(b0, b1) {
            let v = b0 + i as f64 * g.spacing;
            let c = if v.abs() < 1e-9 { axis } else { color };
            self.line(point(a0, v), point(a1, v), width, c);
        }
    }

    fn trace(&mut self, content: &SceneContent) {
        let s = self.stage;
        let Some(first) = content.trace.first() else {
            return;
        };
        let span = (content.time - first.t).max(1.0);
        let width = (4.0 * self.px).max(1.5);
        for pair in content.trace.windows(2) {
            let age = (content.time - pair[1].t).max(0.0) / span;
            let c = mix(s.palette.trace, s.palette.background, 0.8 * age);
            self.line(pair[0].position, pair[1].position, width, linear(c, 1.0));
        }
    }

    /// An arrow from `base` along `dir` (unit) of `length` m: a shaft line
    /// and a cone head.
    fn arrow(
        &mut self,
        base: Vector3<f64>,
        dir: Vector3<f64>,
        length: f64,
        width: f32,
        color: [f32; 4],
    ) {
        let head = 0.2 * length;
        let radius = 0.065 * length;
        let neck = base + dir * (length - head);
        self.line(base, neck + dir * (0.3 * head), width, color);
        let tip = base + dir * length;
        let u = dir
            .cross(&if dir.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            })
            .normalize();
        let v = dir.cross(&u);
        const SIDES: usize = 16;
        let ring: Vec<_> = (0..SIDES)
            .map(|i| {
                let a = i as f64 / SIDES as f64 * std::f64::consts::TAU;
                neck + (u * a.cos() + v * a.sin()) * radius
            })
            .collect();
        for i in 0..SIDES {
            let (p, q) = (ring[i], ring[(i + 1) % SIDES]);
            self.triangle([p, q, tip], color, false);
            self.triangle([q, p, neck], color, false);
        }
    }

    fn label(&mut self, at: Vector3<f64>, from: Vector3<f64>, text: &str, color: [f32; 4]) {
        let (x, y, _) = self.camera.project(at);
        let (x0, y0, _) = self.camera.project(from);
        let (dx, dy) = (x - x0, y - y0);
        let len = (dx * dx + dy * dy).sqrt();
        let (ux, uy) = if len > 1e-6 {
            (dx / len, dy / len)
        } else {
            (0.7, -0.7)
        };
        // Centre the label a little beyond the tip, along the arrow on screen.
        let gap = f64::from(self.atlas.size) * 0.9;
        let w = f64::from(self.atlas.measure(text));
        let h = f64::from(self.atlas.ascent);
        let cx = x + ux * (gap + 0.3 * w);
        let cy = y + uy * gap;
        self.atlas.layout(
            text,
            (cx - 0.5 * w) as f32,
            (cy + 0.5 * h) as f32,
            color,
            &mut self.out.text,
        );
    }

    fn inertial_triad(&mut self) {
        let s = self.stage;
        let width = (2.5 * self.px).max(1.5);
        for (axis, name) in ["N", "E", "D"].iter().enumerate() {
            let color = linear(s.palette.inertial[axis], 1.0);
            let dir = Vector3::ith(axis, 1.0);
            self.arrow(Vector3::zeros(), dir, s.inertial_axis_length, width, color);
            self.label(s.inertial_axis_tip(axis), Vector3::zeros(), name, color);
        }
    }

    fn body_triad(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let width = (6.0 * self.px).max(2.5);
        // The triad stays opaque on a faint pose: it is what a
        // stroboscopic figure is read by; only the drone fades.
        for (axis, name) in ["b1", "b2", "b3"].iter().enumerate() {
            let color = linear(s.palette.body[axis], 1.0);
            let dir = pose.rotation.column(axis).into_owned();
            self.arrow(pose.position, dir, s.body_axis_length, width, color);
            if pose.alpha >= 0.99 {
                self.label(s.body_axis_tip(pose, axis), pose.position, name, color);
            }
        }
    }

    /// Write each pose's label beside it, on a light panel, where it
    /// overlaps no other label, no pose's triad, no stretch of the path
    /// and no text panel; a label with no free place is left out.
    /// The first and last poses are placed first, so they keep theirs.
    fn pose_labels(&mut self, content: &SceneContent) {
        let poses = &content.poses;
        if poses.iter().all(|p| p.label.is_none()) {
            return;
        }
        let s = self.stage;
        let atlas = self.atlas;
        let camera = self.camera;
        let per_metre = 1.0 / camera.metres_per_pixel().max(1e-12);
        let radius = 1.05 * s.body_axis_length * per_metre;
        let centres: Vec<(f64, f64)> = poses
            .iter()
            .map(|p| {
                let (x, y, _) = camera.project(p.position);
                (x, y)
            })
            .collect();
        // The inertial triad's arrows and letters are in the way too.
        let em = f64::from(atlas.size);
        let mut marks: Vec<(f64, f64, f64)> = Vec::new();
        for axis in 0..3 {
            for k in 1..=4 {
                let p = s.inertial_axis_tip(axis) * (0.25 * f64::from(k));
                let (x, y, _) = camera.project(p);
                marks.push((x, y, if k == 4 { 2.0 * em } else { 0.3 * em }));
            }
        }
        let step = (content.trace.len() / 400).max(1);
        let path: Vec<(f64, f64)> = content
            .trace
            .iter()
            .step_by(step)
            .map(|p| {
                let (x, y, _) = camera.project(p.position);
                (x, y)
            })
            .collect();
        let (top, bottom) = s.insets();
        let (width, height) = (f64::from(s.width), f64::from(s.height));
        let pad = 0.25 * f64::from(atlas.size);
        let mut order: Vec<usize> = (0..poses.len()).collect();
        if poses.len() > 1 {
            order.swap(1, poses.len() - 1);
        }
        let mut placed: Vec<[f64; 4]> = Vec::new();
        for i in order {
            let Some(text) = &poses[i].label else {
                continue;
            };
            let w = f64::from(atlas.measure(text)) + 2.0 * pad;
            let h = f64::from(atlas.ascent) + 2.0 * pad;
            let (cx, cy) = centres[i];
            // Below first (away from the title), then round the pose.
            const D: f64 = std::f64::consts::FRAC_1_SQRT_2;
            const DIRECTIONS: [(f64, f64); 8] = [
                (0.0, 1.0),
                (D, D),
                (-D, D),
                (1.0, 0.0),
                (-1.0, 0.0),
                (D, -D),
                (-D, -D),
                (0.0, -1.0),
            ];
            let free = |r: &[f64; 4]| {
                let inside = r[0] >= 0.0 && r[2] <= width && r[1] >= top && r[3] <= height - bottom;
                let clear_of_poses = centres.iter().all(|&(x, y)| {
                    let dx = x - x.clamp(r[0], r[2]);
                    let dy = y - y.clamp(r[1], r[3]);
                    dx.hypot(dy) > radius
                });
                let clear_of_marks = marks.iter().all(|&(x, y, m)| {
                    let dx = x - x.clamp(r[0], r[2]);
                    let dy = y - y.clamp(r[1], r[3]);
                    dx.hypot(dy) > m
                });
                let clear_of_path = path.iter().all(|&(x, y)| {
                    x < r[0] - pad || x > r[2] + pad || y < r[1] - pad || y > r[3] + pad
                });
                let clear_of_labels = placed
                    .iter()
                    .all(|q| r[2] < q[0] || r[0] > q[2] || r[3] < q[1] || r[1] > q[3]);
                inside && clear_of_poses && clear_of_marks && clear_of_path && clear_of_labels
            };
            let spot = [1.15, 1.6, 2.2, 3.0].iter().find_map(|&reach| {
                DIRECTIONS.iter().find_map(|&(ux, uy)| {
                    let ax = cx + ux * (reach * radius + pad);
                    let ay = cy + uy * (reach * radius + pad);
                    let x0 = ax - 0.5 * w + ux * 0.5 * w;
                    let y0 = ay - 0.5 * h + uy * 0.5 * h;
                    let r = [x0, y0, x0 + w, y0 + h];
                    free(&r).then_some(r)
                })
            });
            let Some(r) = spot else {
                continue;
            };
            placed.push(r);
            let rect = r.map(|v| v as f32);
            atlas.panel(rect, linear(s.palette.background, 0.85), &mut self.out.text);
            atlas.layout(
                text,
                rect[0] + pad as f32,
                rect[3] - pad as f32,
                linear(s.palette.text, 1.0),
                &mut self.out.text,
            );
        }
    }

    fn drone(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let arm = s.rotors.positions[0].norm();
        let a = pose.alpha;
        let frame = linear(s.palette.frame, a);
        // Hub: a flat box, 0.5 arm across and 0.16 arm thick.
        let (hw, ht) = (0.25 * arm, 0.08 * arm);
        let corner = |i: usize| {
            let p = Vector3::new(
                if i & 1 == 0 { -hw } else { hw },
                if i & 2 == 0 { -hw } else { hw },
                if i & 4 == 0 { -ht } else { ht },
            );
            s.body_point(pose, p)
        };
        for face in [
            [0, 1, 3, 2],
            [4, 6, 7, 5],
            [0, 4, 5, 1],
            [2, 3, 7, 6],
            [0, 2, 6, 4],
            [1, 5, 7, 3],
        ] {
            let [p, q, r, t] = face.map(corner);
            self.triangle([p, q, r], frame, false);
            self.triangle([p, r, t], frame, false);
        }
        // Nose: a flat arrowhead on top of the hub pointing along b1.
        let nose = linear(s.palette.nose, a);
        let up = -1.02 * ht;
        let tip = s.body_point(pose, Vector3::new(0.95 * arm, 0.0, up));
        let l = s.body_point(pose, Vector3::new(0.1 * arm, -0.2 * arm, up));
        let r = s.body_point(pose, Vector3::new(0.1 * arm, 0.2 * arm, up));
        self.triangle([l, tip, r], nose, false);
        let arm_width = (5.0 * self.px).max(2.0);
        let centre = pose.position;
        for (&p, &sign) in s.rotors.positions.iter().zip(&s.rotors.spin_signs) {
            let hub = s.body_point(pose, p);
            self.line(centre, hub, arm_width, frame);
            // Reaction moment s e3 means the rotor turns about -s e3: with
            // e3 down, s = +1 is anticlockwise seen from above.
            let colour = if sign > 0.0 {
                s.palette.rotor_ccw
            } else {
                s.palette.rotor_cw
            };
            let radius = 0.55 * arm;
            const SEGMENTS: usize = 24;
            let rim: Vec<_> = (0..SEGMENTS)
                .map(|k| {
                    let t = k as f64 / SEGMENTS as f64 * std::f64::consts::TAU;
                    let q = p + Vector3::new(t.cos(), t.sin(), 0.0) * radius;
                    s.body_point(pose, q + Vector3::new(0.0, 0.0, -0.5 * ht))
                })
                .collect();
            let disc = linear(colour, 0.35 * a);
            let rim_colour = linear(colour, a);
            let rim_width = (2.0 * self.px).max(1.2);
            for k in 0..SEGMENTS {
                let (p0, p1) = (rim[k], rim[(k + 1) % SEGMENTS]);
                self.triangle([hub, p0, p1], disc, true);
                self.line(p0, p1, rim_width, rim_colour);
            }
            // Chevron on the outer rim showing the sense of rotation:
            // velocity of a rim point is -s e3 x r = s (sin t, -cos t, 0).
            let outward = p.xy().normalize();
            let t = outward.y.atan2(outward.x);
            let at = p + Vector3::new(t.cos(), t.sin(), 0.0) * radius;
            let along = Vector3::new(t.sin(), -t.cos(), 0.0) * sign;
            let back = along * (-0.28 * radius);
            let out_dir = Vector3::new(t.cos(), t.sin(), 0.0) * (0.2 * radius);
            let z = Vector3::new(0.0, 0.0, -0.5 * ht);
            let apex = s.body_point(pose, at + along * (0.1 * radius) + z);
            let w0 = s.body_point(pose, at + back + out_dir + z);
            let w1 = s.body_point(pose, at + back - out_dir + z);
            let chevron = (3.0 * self.px).max(1.5);
            self.line(w0, apex, chevron, rim_colour);
            self.line(w1, apex, chevron, rim_colour);
        }
    }

    fn overlay(&mut self, content: &SceneContent) {
        let s = self.stage;
        let atlas = self.atlas;
        let text = linear(s.palette.text, 1.0);
        let panel = linear(s.palette.background, 0.8);
        let pad = (0.5 * atlas.size).round();
        let line = atlas.line_height.round();
        let block = |lines: &[String]| {
            let w = lines
                .iter()
                .map(|l| atlas.measure(l))
                .fold(0.0f32, f32::max);
            (w + 2.0 * pad, lines.len() as f32 * line + pad)
        };
        if !content.overlay.is_empty() {
            let (w, h) = block(&content.overlay);
            atlas.panel([0.0, 0.0, w + pad, h + pad], panel, &mut self.out.text);
            for (i, l) in content.overlay.iter().enumerate() {
                let baseline = pad + atlas.ascent + i as f32 * line;
                atlas.layout(l, pad, baseline, text, &mut self.out.text);
            }
        }
        let legend = s.legend();
        let (w, h) = block(&legend);
        let top = s.height as f32 - h - pad;
        atlas.panel(
            [0.0, top, w + pad, s.height as f32],
            panel,
            &mut self.out.text,
        );
        for (i, l) in legend.iter().enumerate() {
            let baseline = top + pad + atlas.ascent + i as f32 * line;
            atlas.layout(l, pad, baseline, text, &mut self.out.text);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stage() -> Stage {
        let mut b = Bounds::point(Vector3::zeros());
        b.include(Vector3::new(2.0, 0.0, -1.3));
        Stage::new(b, &VehicleParams::default(), &RenderOptions::default())
    }

    #[test]
    fn nice_numbers() {
        assert_eq!(round_up_nice(0.07), 0.1);
        assert_eq!(round_up_nice(0.3), 0.5);
        assert_eq!(round_up_nice(1.0), 1.0);
        assert_eq!(round_up_nice(1.1), 2.0);
    }

    #[test]
    fn trace_memory_is_bounded_and_reaches_the_newest_sample() {
        let mut trace = Trace::new(64);
        for k in 0..100_000u64 {
            let t = k as f64 / 60.0;
            trace.push(TracePoint {
                t,
                position: Vector3::new(t, 0.0, 0.0),
            });
            assert!(trace.len() <= 64);
        }
        let points = trace.points();
        assert_eq!(points.first().map(|p| p.t), Some(0.0));
        assert_eq!(points.last().map(|p| p.t), Some(99_999.0 / 60.0));
        assert!(points.windows(2).all(|w| w[1].t > w[0].t));
        assert!(points.len() >= 32);
    }

    #[test]
    fn scene_holds_the_trajectory_and_the_grid_lies_below_everything() {
        let s = stage();
        assert!(s.scene.min.x <= 0.0 && s.scene.max.x >= 2.0);
        assert_eq!(s.grid.normal_axis, 2);
        assert!(s.grid.offset >= s.scene.max.z - 1e-12);
        assert!(s.grid.offset > s.inertial_axis_length);
        assert!(s.drone_scale > 1.0);
    }

    #[test]
    fn geometry_has_triads_drone_trace_and_text() {
        let s = stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let pose = PoseMark {
            position: Vector3::new(1.0, 0.0, -1.0),
            rotation: Matrix3::identity(),
            alpha: 1.0,
            label: None,
        };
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
        };
        let g = build(&s, &content, &atlas);
        // Six arrow heads of 16 sides, two triangles a side, plus the hub and nose.
        assert_eq!(g.opaque.len(), 3 * (6 * 16 * 2 + 12 + 1));
        assert_eq!(g.translucent.len(), 3 * 4 * 24);
        assert!(g.lines.len() > 4 * 24 + 6);
        assert!(!g.text.is_empty());
    }
}
