//! The stage: what stays fixed over a run (sizes, the grid, the camera
//! choice, the colours, the legend and the room the text panels take).

use nalgebra::Vector3;

use super::ground::GroundMark;
use super::palette::Palette;
use super::{PoseMark, SceneContent};
use crate::render::RenderOptions;
use crate::render::camera::{Bounds, Camera, CameraMode, View};
use crate::render::format::trim_number;
use crate::sim::{RotorLayout, VehicleParams};

/// Most grid lines drawn across each of the grid's two axes. The spacing
/// is chosen from the extent so that a run draws about 20; this bounds
/// the count whatever the extent is (1e308 m wide, or not finite).
pub const MAX_GRID_LINES: usize = 64;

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
    /// A controller flies the run: the frames' legend says what the
    /// reference path, the ghost triad and the warning colour mean.
    /// Default false.
    pub closed_loop: bool,
    /// Draw each rotor's thrust as an arrow (`--thrust-arrows`), where a
    /// pose carries it. Default false.
    pub thrust_arrows: bool,
    /// Top of the cables' tension scale, N, where the world has cables:
    /// a taut cable is coloured by its tension's fraction of it, and the
    /// scale is drawn after the legend's last line. Default `None`.
    pub tension_max: Option<f64>,
    /// The ground, where the run has one ([`Stage::set_ground`]): a
    /// surface built once for the run, and a shadow under each pose.
    /// Default `None`.
    pub ground: Option<GroundMark>,
    /// Lines the legend gains for the environment (the ground, the wind
    /// arrow, failed rotors), after its own. Default empty.
    pub environment_legend: Vec<String>,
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
    /// The grid behind everything in `scene` as seen from `view`, with
    /// `scene` grown to hold it: below (down is +e3) for iso and top, at
    /// the far side for front and side.
    pub(super) fn behind(scene: &mut Bounds, view: View, inertial_axis_length: f64) -> Grid {
        let gap = 0.05 * inertial_axis_length;
        let (normal_axis, offset) = match view {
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
        for (u, v) in [(0, 2), (1, 3)] {
            let mut corner = on_plane;
            corner[a] = grid.extent[u];
            corner[b] = grid.extent[v];
            scene.include(corner);
        }
        grid
    }

    /// How many lines cross the range `lo..=hi` at this spacing: one a
    /// spacing from `lo`, at most [`MAX_GRID_LINES`], none where the range
    /// or the spacing is not finite.
    pub fn line_count(&self, lo: f64, hi: f64) -> usize {
        let cells = ((hi - lo) / self.spacing).round();
        if !(lo.is_finite() && hi.is_finite() && cells.is_finite() && cells >= 0.0) {
            return 0;
        }
        (cells.min(MAX_GRID_LINES as f64) as usize + 1).min(MAX_GRID_LINES)
    }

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
        let grid = Grid::behind(&mut scene, options.view, inertial_axis_length);
        let mut fit_spheres: Vec<_> = trajectory.corners().iter().map(|c| (*c, reach)).collect();
        fit_spheres.push((Vector3::zeros(), 0.1 * inertial_axis_length));
        for axis in 0..3 {
            fit_spheres.push((
                Vector3::ith(axis, inertial_axis_length),
                0.15 * inertial_axis_length,
            ));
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
            closed_loop: false,
            thrust_arrows: options.thrust_arrows,
            tension_max: None,
            ground: None,
            environment_legend: Vec::new(),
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
        let grid = trim_number(self.grid.spacing);
        if self.height < 360 {
            let mut line = format!(
                "thin NED inertial, thick b1 b2 b3 body; grid {grid} m; drone x{:.1}",
                self.drone_scale
            );
            if self.closed_loop {
                line.push_str("; dashed: reference");
            }
            return vec![line];
        }
        let mut lines = vec![
            "thin N E D: inertial axes (NED)   thick b1 b2 b3: body axes = columns of R"
                .to_string(),
            format!(
                "rotors: orange CW, sky blue CCW from above   grid {grid} m   drone drawn x{:.1}",
                self.drone_scale
            ),
        ];
        if self.closed_loop {
            lines.push(
                "dashed grey: reference path   faint axes: desired frame Rd   \
                 hatched rotor: at its speed limit"
                    .to_string(),
            );
        }
        lines.extend(self.environment_legend.iter().cloned());
        lines
    }

    /// Body-frame point `p` (m, true size) of a pose, in world coordinates
    /// at drawn size.
    pub(super) fn body_point(&self, pose: &PoseMark, p: Vector3<f64>) -> Vector3<f64> {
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

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    fn stage_of(min: Vector3<f64>, max: Vector3<f64>) -> Stage {
        let b = Bounds::point(min).including([max]);
        Stage::new(b, &VehicleParams::default(), &RenderOptions::default())
    }

    pub(crate) fn stage() -> Stage {
        stage_of(Vector3::zeros(), Vector3::new(2.0, 0.0, -1.3))
    }

    #[test]
    fn nice_numbers() {
        assert_eq!(round_up_nice(0.07), 0.1);
        assert_eq!(round_up_nice(0.3), 0.5);
        assert_eq!(round_up_nice(1.0), 1.0);
        assert_eq!(round_up_nice(1.1), 2.0);
    }

    #[test]
    fn scene_holds_the_trajectory_and_the_grid_lies_below_everything() {
        let s = stage();
        assert!(s.scene.min.x <= 0.0 && s.scene.max.x >= 2.0);
        assert_eq!(s.grid.normal_axis, 2);
        assert!(s.grid.offset >= s.scene.max.z - 1e-12);
        assert!(s.grid.offset > s.inertial_axis_length);
        assert!(s.drone_scale > 1.0);
        let [a0, a1, b0, b1] = s.grid.extent;
        let lines = s.grid.line_count(a0, a1) + s.grid.line_count(b0, b1);
        assert!((10..2 * MAX_GRID_LINES).contains(&lines), "{lines}");
    }

    #[test]
    fn grid_of_a_huge_or_non_finite_box_has_few_lines() {
        // Symptom: position=[1e308,0,0] hung the run, growing memory 1 GB/s.
        // Cause: the grid's line count came from an infinite extent, unbounded.
        let far = Vector3::new(1e308, 0.0, 0.0);
        for (min, max) in [
            (Vector3::zeros(), far),
            (-far, far),
            (Vector3::repeat(f64::NAN), Vector3::zeros()),
            (Vector3::zeros(), Vector3::repeat(f64::INFINITY)),
            (Vector3::repeat(-1e300), Vector3::new(1e300, 1e-300, 0.0)),
        ] {
            let s = stage_of(min, max);
            let [a0, a1, b0, b1] = s.grid.extent;
            let lines = s.grid.line_count(a0, a1) + s.grid.line_count(b0, b1);
            assert!(
                lines <= 2 * MAX_GRID_LINES,
                "{min:?} {max:?}: {lines} lines"
            );
        }
    }
}
