//! The stage: what stays fixed over a run (sizes, the grid, the camera
//! choice, the colours, the legend and the room the text panels take).

use nalgebra::Vector3;

use super::framing::{Figure, Title};
use super::ground::GroundMark;
use super::palette::Palette;
use super::{PoseMark, SceneContent};
use crate::RenderOptions;
use crate::camera::{Bounds, Camera, CameraMode, View};
use crate::print::PrintWidth;
use crate::sim::{RotorLayout, RotorSpin, VehicleParams};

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
    /// The names written beside rotors 1 to 4, where the vehicle numbers
    /// its motors its own way: a Crazyflie-spun vehicle (a firmware
    /// controller's) has the firmware's M1 to M4.
    pub motor_names: Option<[&'static str; 4]>,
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
    /// The width the picture is printed at: text is sized in points of
    /// it (labels 8 pt, legend 6 pt).
    pub print_width: PrintWidth,
    /// A frame or the still: the framing's targets and the legend's size.
    pub figure: Figure,
    /// Least distance from the origin to a body's path or the reference,
    /// m: under 1.2 inertial triad lengths, the triad is drawn as an
    /// inset gizmo ([`Stage::uses_gizmo`]). [`Stage::new`] sets the
    /// distance to the trajectory's box (0 inside it); who has the path
    /// sets the true one.
    pub origin_gap: f64,
    /// The marks the legend names, where they are known before the
    /// pictures are built (the still's, [`Stage::legend_marks_of`]): its
    /// room is made for them alone. `None` (frames): room for every mark
    /// the run may draw.
    pub legend_marks: Option<Vec<super::legend::Mark>>,
    /// How much of the content's overlay lines the title shows.
    pub title: Title,
    /// Lines of overlay text (the title) the fit camera keeps free at the
    /// top: the title's share of the frames' two ([`Title::shown`]).
    pub overlay_lines: usize,
    /// Lines the caption file gains besides the legend's key (a world's
    /// bodies by colour, a spread still's time axis). Default `None`.
    pub legend_lines: Option<Vec<String>>,
    /// A controller flies the run: the legend keeps room for the
    /// reference path, the ghost triad and the warning colour. Default
    /// false.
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
    /// Lines the caption's key gains for the environment (the ground, the
    /// wind arrow, failed rotors), after the legend's. Default empty.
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
    /// the far side for front and side. It covers `framed` (the subject)
    /// and one cell more on every side, over which it fades out.
    pub(super) fn behind(
        scene: &mut Bounds,
        framed: &Bounds,
        view: View,
        inertial_axis_length: f64,
    ) -> Grid {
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
        let size = framed.size();
        grid.spacing = round_up_nice(size[a].max(size[b]) / 6.0);
        let snap = |v: f64, up: bool| {
            let k = v / grid.spacing;
            (if up { k.ceil() } else { k.floor() }) * grid.spacing
        };
        // The subject's extent snapped outwards, and one cell more: the
        // grid fades out over that cell (see `Builder::grid`).
        let more = grid.spacing;
        grid.extent = [
            snap(framed.min[a], false) - more,
            snap(framed.max[a], true) + more,
            snap(framed.min[b], false) - more,
            snap(framed.max[b], true) + more,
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
        let extent = trajectory.size().max();
        // The inertial triad reads as a yardstick: a third of the span of
        // the run, at least 0.3 m so that a vehicle at rest still has a
        // scale.
        let inertial_axis_length = if extent.is_finite() {
            (0.35 * extent).max(0.3)
        } else {
            0.3
        };
        let body_axis_length = 0.9 * inertial_axis_length;
        // Rotor tips reach 1.55 arm lengths; keep them inside the body triad.
        let drawn_arm = body_axis_length / 2.2;
        let drone_scale = (drawn_arm / params.arm_length.max(1e-6)).max(1.0);
        let reach = body_axis_length * 1.15;
        let mut scene = trajectory.expanded(reach);
        scene.include(Vector3::repeat(-0.15 * inertial_axis_length));
        scene.include(Vector3::repeat(1.15 * inertial_axis_length));
        let framed = trajectory.expanded(reach);
        let grid = Grid::behind(&mut scene, &framed, options.view, inertial_axis_length);
        // The subject only: the bodies' swept box with the drone's reach
        // round it, never the origin.
        let fit_spheres: Vec<_> = trajectory.corners().iter().map(|c| (*c, reach)).collect();
        let origin_gap = (0..3)
            .map(|i| (trajectory.min[i].max(0.0) - trajectory.max[i].min(0.0)).max(0.0))
            .map(|d| d * d)
            .sum::<f64>()
            .sqrt();
        Stage {
            trajectory,
            scene,
            fit_spheres,
            rotors: RotorLayout::of(params),
            motor_names: match params.spin {
                RotorSpin::Report => None,
                // quadframe's rotors 1 to 4 (front-right, front-left,
                // rear-left, rear-right) are the firmware's M1, M4, M3, M2.
                RotorSpin::Crazyflie => Some(["M1", "M4", "M3", "M2"]),
            },
            drone_scale,
            inertial_axis_length,
            body_axis_length,
            grid,
            view: options.view,
            camera: options.camera,
            palette: Palette::of(options.background),
            width: options.width,
            height: options.height,
            print_width: options.print_width,
            figure: Figure::Frame,
            origin_gap,
            legend_marks: None,
            title: options.title,
            overlay_lines: options.title.shown(2),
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

    /// The drawn drone's span, rotor tip to rotor tip, m.
    pub fn drone_span(&self) -> f64 {
        2.0 * 1.55 * self.rotors.positions[0].norm() * self.drone_scale
    }

    /// Honest scale: draw the drone no larger than a
    /// quarter of the least of `lengths` (m: its cable, the path's
    /// radius, the gap to the next drone, its height above the ground),
    /// but never below life size; the triad shrinks with it, and the fit
    /// spheres drawn round the drone's reach with it. Lengths that are
    /// not finite or not positive are left out.
    pub fn limit_drone_scale(&mut self, lengths: impl IntoIterator<Item = f64>) {
        let least = lengths
            .into_iter()
            .filter(|l| l.is_finite() && *l > 0.0)
            .fold(f64::INFINITY, f64::min);
        let arm = self.rotors.positions[0].norm().max(1e-6);
        let most = (0.25 * least / (2.0 * 1.55 * arm)).max(1.0);
        if !(least.is_finite() && self.drone_scale > most) {
            return;
        }
        let old_reach = 1.15 * self.body_axis_length;
        self.set_body_axis_length(2.2 * arm * most);
        let reach = 1.15 * self.body_axis_length;
        for (_, r) in &mut self.fit_spheres {
            if (*r - old_reach).abs() <= 1e-9 * old_reach.max(1.0) {
                *r = reach;
            }
        }
    }

    /// The pose as drawn: lifted where its drawn drone would reach below
    /// the ground, so that a drone at rest on it is drawn resting on it
    /// (its centre of mass touches the floor in the contact model, and
    /// the hub and rotors drawn round it would sink in).
    pub fn drawn_pose<'a>(&self, pose: &'a PoseMark) -> std::borrow::Cow<'a, PoseMark> {
        let Some(ground) = self.ground.as_ref().map(|g| g.height) else {
            return std::borrow::Cow::Borrowed(pose);
        };
        let arm = self.rotors.positions[0].norm() * self.drone_scale;
        let r = pose.rotation;
        // How far the hub (0.08 arm thick each side) and the rotor tips
        // (1.55 arms out) reach down along e3.
        let down = 1.55 * arm * (r[(2, 0)].abs() + r[(2, 1)].abs()).min(1.0)
            + 0.08 * arm * r[(2, 2)].abs();
        let sink = pose.position.z + down - ground;
        if !(sink > 0.0 && sink <= 2.0 * down + 1e-12) {
            return std::borrow::Cow::Borrowed(pose);
        }
        let mut lifted = pose.clone();
        lifted.position.z -= sink;
        std::borrow::Cow::Owned(lifted)
    }

    /// The camera for a picture: fixed in fit mode (framing the subject,
    /// see [`Stage::framing`]), centred on the first pose in follow mode.
    pub fn camera_for(&self, content: &SceneContent) -> Camera {
        self.framing_for(content).camera
    }

    /// Where everything goes in the picture of `content`
    /// ([`Stage::framing`]).
    pub fn framing_for(&self, content: &SceneContent) -> super::framing::Framing {
        let em = self.font_size();
        let shown = &content.overlay[..self.title.shown(content.overlay.len())];
        let title_width = shown
            .iter()
            .map(|l| crate::text::advance_width(l, em))
            .fold(0.0f32, f32::max)
            + 2.0 * em;
        self.framing(
            content.poses.first().map(|p| p.position),
            f64::from(title_width),
        )
    }

    /// Pixels per "design pixel": sizes are designed at 720 rows.
    pub fn pixel_scale(&self) -> f32 {
        (self.height as f32 / 720.0).max(0.25)
    }

    /// Font size of the labels and the title, pixels per em: 8 pt at the
    /// print width, never under 10 px so that small test images stay
    /// legible.
    pub fn font_size(&self) -> f32 {
        let px = 8.0 * self.print_width.px_per_point(self.width);
        (px as f32).round().clamp(10.0, 512.0)
    }

    /// Pixels kept free at the top (the title band) and at the bottom (0:
    /// the legend has a corner of its own, [`Stage::framing`]).
    pub fn insets(&self) -> (f64, f64) {
        (self.title_height(), 0.0)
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
