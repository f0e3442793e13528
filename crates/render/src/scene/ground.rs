//! The ground: a surface at its height, built once for the run
//! ([`Stage::set_ground`]) and copied into every picture, and each pose's
//! shadow on it, the centre of mass projected straight down.
//!
//! - Iso and top: a shaded plane at `z = height` under the whole grid,
//!   and the grid moves onto it (the plane drawn a hair below, away from
//!   the eye, so that marks at its height do not fight it for depth);
//!   each shadow is a dark, translucent, soft disc on the plane.
//! - Front and side look along the ground, which they see edge-on: the
//!   back wall's part below the ground is filled in the ground's colour
//!   (behind the wall's grid lines) and a thick line marks its height;
//!   each shadow is a short dark bar on that line, under the pose.
//! - Seen from anywhere but the top, a thin line drops from the current
//!   pose's centre of mass to its shadow.

use nalgebra::Vector3;

use super::geometry::f32x3;
use super::palette::{mix, srgb_to_linear as linear};
use super::{Builder, LineInstance, MAX_POSES, MeshVertex, SceneContent, Stage};
use crate::camera::{Bounds, View};
use crate::format::trim_number;

/// The ground as a stage draws it: fixed for a run.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundMark {
    /// z of the plane, m, inertial NED.
    pub height: f64,
    /// How far the surface is drawn away from the eye, behind the marks at
    /// its height (the grid lines), and the shadows towards it, m: a
    /// thousandth of the grid spacing.
    pub lift: f64,
    /// The surface's triangles (opaque).
    pub mesh: Vec<MeshVertex>,
    /// The line at the ground's height, where it is seen edge-on.
    pub lines: Vec<LineInstance>,
}

/// Radius of a shadow over the drawn arm length.
const SHADOW_RADIUS: f64 = 0.6;
/// Sides of a shadow's disc.
const SHADOW_SIDES: usize = 24;
/// Discs a soft shadow is made of.
const SHADOW_RINGS: usize = 3;

impl Stage {
    /// Put a ground at `height` (z, m, inertial NED) under the run: the
    /// fit camera frames it below the trajectory, the grid lies on it
    /// (iso, top) or reaches down to it (front, side), and the legend
    /// says what it is. A height that is not finite draws no ground.
    pub fn set_ground(&mut self, height: f64) {
        if !height.is_finite() {
            return;
        }
        let reach = 1.15 * self.body_axis_length;
        let below: Vec<Vector3<f64>> = self
            .trajectory
            .corners()
            .iter()
            .map(|c| Vector3::new(c.x, c.y, height))
            .collect();
        self.fit_spheres
            .extend(below.iter().map(|&p| (p, 0.5 * reach)));
        let grown = Bounds::point(below[0])
            .including(below.iter().copied())
            .expanded(reach);
        self.scene.include(grown.min);
        self.scene.include(grown.max);
        let lift = 1e-3 * self.grid.spacing;
        let colour = linear(self.palette.ground, 1.0);
        // The grid in a colour that reads on the floor (and off it).
        self.palette.grid = mix(self.palette.ground, self.palette.ground_edge, 0.35);
        let mut mesh = Vec::new();
        let mut lines = Vec::new();
        let [a0, a1, b0, b1] = self.grid.extent;
        match self.view {
            View::Iso | View::Top => {
                // The grid moves onto the ground, and the surface goes a
                // hair below it (away from the eye, +z, from above), so
                // that marks at the ground's height (the inertial triad
                // of a ground at z = 0) do not fight it for depth.
                self.grid.offset = height;
                // The floor under the run, a cell and a drone beyond it
                // (not the whole grid: its fill is most of a frame's cost).
                let more = self.grid.spacing + reach;
                let snap = |v: f64, up: bool| {
                    let k = v / self.grid.spacing;
                    (if up { k.ceil() } else { k.floor() }) * self.grid.spacing
                };
                let t = self.trajectory;
                let (a0, a1) = (
                    snap(t.min.x - more, false).max(a0),
                    snap(t.max.x + more, true).min(a1),
                );
                let (b0, b1) = (
                    snap(t.min.y - more, false).max(b0),
                    snap(t.max.y + more, true).min(b1),
                );
                let corners = [(a0, b0), (a1, b0), (a1, b1), (a0, b1)]
                    .map(|(x, y)| Vector3::new(x, y, height + lift));
                quad(&mut mesh, corners, Vector3::z(), colour);
                self.scene.include(corners[0]);
                self.scene.include(corners[2]);
            }
            View::Front | View::Side => {
                // The wall's vertical extent reaches two cells below the
                // ground, so that the filled part reads as ground.
                let spacing = self.grid.spacing;
                let floor = ((height + 2.0 * spacing) / spacing).ceil() * spacing;
                self.grid.extent[3] = b1.max(floor).max(self.grid.extent[2]);
                let (axis, _) = self.grid.plane_axes();
                let normal = Vector3::ith(self.grid.normal_axis, 1.0);
                // Away from the eye: +x for front, -y for side.
                let away = if self.view == View::Front {
                    normal
                } else {
                    -normal
                };
                let wall = normal * self.grid.offset;
                let at = |u: f64, z: f64| wall + Vector3::ith(axis, u) + Vector3::z() * z;
                let bottom = self.grid.extent[3];
                let top = height.max(self.grid.extent[2]);
                let corners = [at(a0, top), at(a1, top), at(a1, bottom), at(a0, bottom)]
                    .map(|p| p + away * lift);
                // Shaded as the floor it stands for, not as the wall.
                quad(&mut mesh, corners, Vector3::z(), colour);
                for c in corners {
                    self.scene.include(c);
                }
                let edge = linear(self.palette.ground_edge, 1.0);
                let width = (3.0 * self.pixel_scale()).max(2.0);
                let (p, q) = (f32x3(at(a0, height)), f32x3(at(a1, height)));
                lines.push(LineInstance::segment(p, q, width, edge));
            }
        }
        self.ground = Some(GroundMark {
            height,
            lift,
            mesh,
            lines,
        });
        self.environment_legend.push(format!(
            "ground at z = {} m: the shaded floor; dark spot: the shadow below the centre of mass",
            trim_number(height)
        ));
    }
}

/// Two triangles of the quad `p` (in order round it), facing `normal`.
fn quad(out: &mut Vec<MeshVertex>, p: [Vector3<f64>; 4], normal: Vector3<f64>, color: [f32; 4]) {
    let n = f32x3(normal);
    for i in [0, 1, 2, 0, 2, 3] {
        out.push(MeshVertex {
            position: f32x3(p[i]),
            normal: n,
            color,
        });
    }
}

impl Stage {
    /// Where the poses' shadows fall: the ground's height and how far
    /// above it they are drawn, m; the grid's plane in the iso view where
    /// there is no ground; `None` in the other views without a ground.
    pub(super) fn shadow_plane(&self) -> Option<(f64, f64)> {
        match &self.ground {
            Some(ground) => Some((ground.height, ground.lift)),
            None if self.view == View::Iso && self.grid.normal_axis == 2 => {
                Some((self.grid.offset, 1e-3 * self.grid.spacing))
            }
            None => None,
        }
    }
}

impl Builder<'_> {
    /// The ground's surface and edge, as built for the stage.
    pub(super) fn ground(&mut self) {
        if let Some(ground) = &self.stage.ground {
            self.out.opaque.extend_from_slice(&ground.mesh);
            self.out.lines.extend_from_slice(&ground.lines);
        }
    }

    /// Each pose's soft shadow on the ground, and the current pose's
    /// drop line; where there is no ground, seen from iso, the same on
    /// the grid's plane below the run.
    pub(super) fn shadows(&mut self, content: &SceneContent) {
        let s = self.stage;
        let Some((height, lift)) = s.shadow_plane() else {
            return;
        };
        let arm = s.rotors.positions[0].norm() * s.drone_scale;
        let radius = SHADOW_RADIUS * arm;
        let (towards_eye, up) = s.view.axes();
        let across = up.cross(&towards_eye).normalize();
        for pose in content.poses.iter().take(MAX_POSES) {
            let p = pose.position;
            if !p.iter().all(|v| (*v as f32).is_finite()) {
                continue;
            }
            let current = pose.alpha >= 0.99;
            let alpha = if current { 0.6 } else { 0.35 };
            let spot = Vector3::new(p.x, p.y, height);
            match s.view {
                View::Iso | View::Top => {
                    // Soft: discs one inside the other, each a part of the
                    // shadow's strength, so that it darkens to its centre.
                    let centre = spot - Vector3::z() * lift;
                    let colour = linear(s.palette.shadow, alpha / SHADOW_RINGS as f32);
                    for ring in 0..SHADOW_RINGS {
                        let r = radius * (1.0 - ring as f64 / SHADOW_RINGS as f64);
                        let rim: Vec<_> = (0..SHADOW_SIDES)
                            .map(|k| {
                                let t = k as f64 / SHADOW_SIDES as f64 * std::f64::consts::TAU;
                                centre + Vector3::new(t.cos(), t.sin(), 0.0) * r
                            })
                            .collect();
                        for k in 0..SHADOW_SIDES {
                            let (a, b) = (rim[k], rim[(k + 1) % SHADOW_SIDES]);
                            self.triangle([centre, a, b], colour, true);
                        }
                    }
                }
                View::Front | View::Side => {
                    let width = (6.0 * self.px).max(3.0);
                    let bar = linear(s.palette.shadow, if current { 1.0 } else { 0.5 });
                    self.line(spot - across * radius, spot + across * radius, width, bar);
                }
            }
            if current && s.view != View::Top {
                let width = (1.2 * self.px).max(1.0);
                self.line(p, spot, width, linear(s.palette.shadow, 0.45));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PoseMark, build, stage};
    use super::*;
    use crate::text::GlyphAtlas;
    use crate::{RenderOptions, View};
    use nalgebra::Matrix3;

    fn grounded(view: View, height: f64) -> Stage {
        let b =
            Bounds::point(Vector3::new(0.0, 0.0, -1.0)).including([Vector3::new(0.5, 0.2, -1.0)]);
        let options = RenderOptions {
            view,
            ..RenderOptions::default()
        };
        let mut s = Stage::new(b, &crate::sim::VehicleParams::default(), &options);
        s.set_ground(height);
        s
    }

    #[test]
    fn the_ground_is_framed_under_the_run_and_the_grid_lies_on_it_or_reaches_it() {
        for view in View::ALL {
            let s = grounded(*view, 0.5);
            let g = s.ground.as_ref().unwrap();
            assert_eq!(g.height, 0.5);
            assert!(s.scene.max.z >= 0.5, "{view:?}");
            assert!(s.fit_spheres.iter().any(|(c, _)| c.z == 0.5), "{view:?}");
            assert_eq!(g.mesh.len(), 6);
            match view {
                View::Iso | View::Top => {
                    assert_eq!(s.grid.offset, 0.5);
                    let below = (0.5 + g.lift) as f32;
                    assert!(g.mesh.iter().all(|v| v.position[2] == below));
                    assert!(g.lines.is_empty());
                }
                View::Front | View::Side => {
                    assert!(s.grid.extent[3] > 0.5, "{view:?}");
                    assert_eq!(g.lines.len(), 1);
                    assert!(g.mesh.iter().all(|v| v.position[2] >= 0.5 - 1e-6));
                }
            }
            assert!(
                s.environment_legend
                    .iter()
                    .any(|l| l.contains("ground at z = 0.5 m"))
            );
        }
    }

    /// Where the test stage's grid lies (below the run, seen from iso).
    fn s_plain_offset() -> f64 {
        let s = stage::tests::stage();
        assert_eq!(s.grid.normal_axis, 2);
        s.grid.offset
    }

    #[test]
    fn each_pose_has_a_shadow_straight_below_it_and_a_non_finite_ground_draws_none() {
        let s = grounded(View::Iso, 0.5);
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let pose = PoseMark::new(Vector3::new(0.3, 0.1, -1.0), Matrix3::identity(), 1.0);
        let content = SceneContent {
            poses: vec![pose.clone()],
            ..Default::default()
        };
        let with = build(&s, &content, &atlas);
        let plain = build(&stage::tests::stage(), &content, &atlas);
        let shadow: Vec<_> = with
            .translucent
            .iter()
            .filter(|v| (v.position[2] - 0.5).abs() < 1e-2)
            .collect();
        assert_eq!(shadow.len(), 3 * SHADOW_SIDES * SHADOW_RINGS);
        let centre = shadow[0].position;
        assert!((centre[0] - 0.3).abs() < 1e-6 && (centre[1] - 0.1).abs() < 1e-6);
        assert!(
            plain
                .translucent
                .iter()
                .all(|v| (v.position[2] - 0.5).abs() > 1e-2)
        );
        // Without a ground, seen from iso: the shadow lies on the grid's
        // plane, with the drop line down to it.
        let grid = plain.translucent.iter().filter(|v| {
            let z = f64::from(v.position[2]);
            (z - s_plain_offset()).abs() < 1e-2
        });
        assert_eq!(grid.count(), 3 * SHADOW_SIDES * SHADOW_RINGS);
        let shadow = linear(stage::tests::stage().palette.shadow, 0.45);
        let drop: Vec<_> = plain
            .translucent_lines
            .iter()
            .filter(|l| l.color == shadow)
            .collect();
        assert_eq!(drop.len(), 1);
        assert_eq!(drop[0].start_width[..3], f32x3(pose.position));
        assert!((f64::from(drop[0].end_pad[2]) - s_plain_offset()).abs() < 1e-6);
        // Nor from the top or the front.
        for view in [View::Top, View::Front] {
            let options = RenderOptions {
                view,
                ..RenderOptions::default()
            };
            let b = Bounds::point(Vector3::new(0.0, 0.0, -1.0))
                .including([Vector3::new(0.5, 0.2, -1.0)]);
            let other = Stage::new(b, &crate::sim::VehicleParams::default(), &options);
            let g = build(&other, &content, &atlas);
            assert!(
                g.translucent_lines.iter().all(|l| l.color != shadow),
                "{view:?}"
            );
        }
        assert_eq!(with.opaque.len(), plain.opaque.len() + 6);
        let mut none = stage::tests::stage();
        none.set_ground(f64::NAN);
        assert!(none.ground.is_none());
        assert!(none.environment_legend.is_empty());
    }
}
