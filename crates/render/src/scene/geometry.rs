//! The 3D marks as vertices and line instances: the grid, the trace, the
//! triads (arrows), the drone.

use nalgebra::Vector3;

use super::palette::{mix, srgb_to_linear as linear};
use super::{Builder, PoseMark, SceneContent, Trace};

/// Steps over which a grid line fades out across the grid's last cell.
pub const GRID_FADE_STEPS: usize = 3;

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
/// A segment of a path (a strip) also knows its neighbours, so that the
/// shader mitres its ends into theirs instead of capping them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineInstance {
    /// Start x, y, z, then the width in pixels.
    pub start_width: [f32; 4],
    /// End x, y, z, then unused.
    pub end_pad: [f32; 4],
    /// Linear RGBA.
    pub color: [f32; 4],
    /// The path's point before the start, w = 1; w = 0 where the path
    /// starts here (a round cap).
    pub previous: [f32; 4],
    /// The path's point after the end, w = 1; w = 0 where the path ends
    /// here (a round cap).
    pub next: [f32; 4],
}

impl LineInstance {
    /// A lone segment from `a` to `b`, capped round at both ends.
    pub fn segment(a: [f32; 3], b: [f32; 3], width: f32, color: [f32; 4]) -> LineInstance {
        LineInstance {
            start_width: [a[0], a[1], a[2], width],
            end_pad: [b[0], b[1], b[2], 0.0],
            color,
            previous: [0.0; 4],
            next: [0.0; 4],
        }
    }

    /// Whether the start joins the path's previous segment.
    pub fn joins_previous(&self) -> bool {
        self.previous[3] > 0.5
    }

    /// Whether the end joins the path's next segment.
    pub fn joins_next(&self) -> bool {
        self.next[3] > 0.5
    }
}

impl Builder<'_> {
    pub(super) fn line(&mut self, a: Vector3<f64>, b: Vector3<f64>, width: f32, color: [f32; 4]) {
        let (a, b) = (f32x3(a), f32x3(b));
        // Faint marks must not write depth, or a ghost would hide the
        // path and the triads drawn after it.
        let target = if color[3] < 0.99 {
            &mut self.out.translucent_lines
        } else {
            &mut self.out.lines
        };
        target.push(LineInstance::segment(a, b, width, color));
    }

    pub(super) fn triangle(&mut self, p: [Vector3<f64>; 3], color: [f32; 4], translucent: bool) {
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

    /// The grid over the subject's extent, fading out towards the
    /// background over its outermost cell: its outermost lines are not
    /// drawn, and each line's ends over that cell go in
    /// [`GRID_FADE_STEPS`] steps from full to faint.
    pub(super) fn grid(&mut self) {
        let s = self.stage;
        let g = s.grid;
        let (a, b) = g.plane_axes();
        let [a0, a1, b0, b1] = g.extent;
        let width = (1.5 * self.px).max(1.0);
        let point = |u: f64, v: f64| {
            let mut p = Vector3::ith(g.normal_axis, g.offset);
            p[a] = u;
            p[b] = v;
            p
        };
        // Strength of a line (or a point along it) at `u` in `lo..=hi`:
        // 1 inside, falling to 0 over the outermost cell.
        let strength =
            |u: f64, lo: f64, hi: f64| (((u - lo).min(hi - u)) / g.spacing).clamp(0.0, 1.0);
        let paint = |u: f64, f: f64| {
            let base = if u.abs() < 1e-9 {
                mix(s.palette.grid, s.palette.text, 0.25)
            } else {
                s.palette.grid
            };
            linear(mix(s.palette.background, base, f), 1.0)
        };
        let mut lines = Vec::new();
        for i in 0..g.line_count(a0, a1) {
            let u = a0 + i as f64 * g.spacing;
            lines.push((u, strength(u, a0, a1), true));
        }
        for i in 0..g.line_count(b0, b1) {
            let v = b0 + i as f64 * g.spacing;
            lines.push((v, strength(v, b0, b1), false));
        }
        let steps = GRID_FADE_STEPS as f64;
        for (u, f, across_a) in lines {
            if f <= 0.0 {
                continue;
            }
            let (lo, hi) = if across_a { (b0, b1) } else { (a0, a1) };
            let at = |v: f64| if across_a { point(u, v) } else { point(v, u) };
            let cell = g.spacing.min(0.5 * (hi - lo));
            self.line(at(lo + cell), at(hi - cell), width, paint(u, f));
            for k in 0..GRID_FADE_STEPS {
                let (t0, t1) = (k as f64 / steps, (k + 1) as f64 / steps);
                let fade = f * (k as f64 + 0.5) / steps;
                let c = paint(u, fade);
                self.line(at(lo + t0 * cell), at(lo + t1 * cell), width, c);
                self.line(at(hi - t1 * cell), at(hi - t0 * cell), width, c);
            }
        }
    }

    pub(super) fn trace(&mut self, content: &SceneContent) {
        // A trace longer than any Trace keeps is thinned to that many points.
        let colour = self.stage.palette.trace;
        self.path(&content.trace, content.time, colour, Trace::MAX_CAPACITY);
    }

    /// An arrow from `base` along `dir` (unit) of `length` m: a shaft line
    /// and a cone head.
    pub(super) fn arrow(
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

    /// The inertial triad: at the origin, or, where the framing puts it
    /// in an inset ([`super::Stage::uses_gizmo`]), as a small gizmo at a
    /// fixed size in its corner square, in front of the scene, turned as
    /// the camera sees the world.
    pub(super) fn inertial_triad(&mut self) {
        let s = self.stage;
        let width = (2.5 * self.px).max(1.5);
        let (origin, length) = match self.framing.gizmo {
            Some(r) => {
                // Centred in its square, pulled towards the corner's
                // middle so that the letters stay inside it.
                let (cx, cy) = (0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3]));
                let side = r[2] - r[0];
                let length = 0.3 * side * self.camera.metres_per_pixel();
                (self.camera.unproject(cx, cy, 0.05), length)
            }
            None => (Vector3::zeros(), s.inertial_axis_length),
        };
        for (axis, name) in ["N", "E", "D"].iter().enumerate() {
            let color = linear(s.palette.inertial[axis], 1.0);
            let dir = Vector3::ith(axis, 1.0);
            self.arrow(origin, dir, length, width, color);
            let on_floor = self.framing.gizmo.is_none();
            self.label(origin + dir * length, origin, name, color, on_floor);
        }
    }

    pub(super) fn body_triad(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let width = (6.0 * self.px).max(2.5);
        // The triad stays opaque on a faint pose: it is what a
        // stroboscopic figure is read by; only the drone fades.
        for (axis, name) in ["b1", "b2", "b3"].iter().enumerate() {
            let color = linear(s.palette.body[axis], 1.0);
            let dir = pose.rotation.column(axis).into_owned();
            self.arrow(pose.position, dir, s.body_axis_length, width, color);
            // Several drones: the first one's axes are labelled only.
            if pose.alpha >= 0.99 && pose.colour.is_none_or(|c| c == 0) {
                let tip = s.body_axis_tip(pose, axis);
                self.label(tip, pose.position, name, color, true);
            }
        }
    }

    /// Write the vehicle's motor numbers (where it has its own, as
    /// [`super::Stage::motor_names`]) just beyond each rotor's rim of
    /// `pose`, where they overlap no label already written.
    pub(super) fn motor_labels(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let Some(names) = s.motor_names else { return };
        let colour = linear(s.palette.text, 1.0);
        for (p, name) in s.rotors.positions.iter().zip(names) {
            let beyond = s.body_point(pose, p * 1.6);
            self.label(beyond, pose.position, name, colour, true);
        }
    }

    pub(super) fn drone(&mut self, pose: &PoseMark) {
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
        let rotors = s.rotors.positions.iter().zip(&s.rotors.spin_signs);
        let health = pose.saturated.iter().zip(&pose.efficiency);
        for ((&p, &sign), (&saturated, &efficiency)) in rotors.zip(health) {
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
            // A rotor held at a speed limit: a thick rim in the warning
            // colour and hatching over its disc (shape as well as hue);
            // the disc and the chevron keep the spin colour.
            let (rim_paint, rim_width) = if saturated {
                let warning = linear(s.palette.saturated, a);
                let hatch = (2.0 * self.px).max(1.2);
                for k in 0..HATCH_LINES {
                    // Chords across the disc at 45 degrees to the arm.
                    let offset = (k as f64 + 0.5) / HATCH_LINES as f64 * 2.0 - 1.0;
                    let along = (1.0 - offset * offset).max(0.0).sqrt();
                    let (u, v) = (
                        Vector3::new(1.0, 1.0, 0.0) * std::f64::consts::FRAC_1_SQRT_2,
                        Vector3::new(1.0, -1.0, 0.0) * std::f64::consts::FRAC_1_SQRT_2,
                    );
                    let z = Vector3::new(0.0, 0.0, -0.55 * ht);
                    let centre = p + v * (offset * radius) + z;
                    let (from, to) = (centre - u * (along * radius), centre + u * (along * radius));
                    self.line(
                        s.body_point(pose, from),
                        s.body_point(pose, to),
                        hatch,
                        warning,
                    );
                }
                (warning, (5.0 * self.px).max(2.5))
            } else {
                (rim_colour, rim_width)
            };
            // A failed rotor (efficiency 0) has no disc, a rim
            // and a cross over it in the failure colour; a degraded one has its disc
            // filled over the fraction of its turn that it still gives,
            // and its rim dashed. NaN counts as healthy.
            let failed = efficiency <= 0.0;
            let degraded = efficiency > 0.0 && efficiency < 1.0;
            let (rim_paint, rim_width) = if failed {
                (linear(s.palette.failed, a), (4.0 * self.px).max(2.0))
            } else {
                (rim_paint, rim_width)
            };
            for k in 0..SEGMENTS {
                let (p0, p1) = (rim[k], rim[(k + 1) % SEGMENTS]);
                let filled = (k as f64 + 0.5) / SEGMENTS as f64 <= efficiency;
                if !failed && (!degraded || filled) {
                    self.triangle([hub, p0, p1], disc, true);
                }
                if !degraded || k % 2 == 0 {
                    self.line(p0, p1, rim_width, rim_paint);
                }
            }
            if failed {
                let cross = (5.0 * self.px).max(2.5);
                let z = Vector3::new(0.0, 0.0, -0.6 * ht);
                for (u, v) in [(1.0, 1.0), (1.0, -1.0)] {
                    let d =
                        Vector3::new(u, v, 0.0) * (0.75 * radius * std::f64::consts::FRAC_1_SQRT_2);
                    let (from, to) = (s.body_point(pose, p - d + z), s.body_point(pose, p + d + z));
                    self.line(from, to, cross, rim_paint);
                }
                continue;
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
}

/// Hatching lines across a saturated rotor's disc.
pub(super) const HATCH_LINES: usize = 4;

pub(super) fn f32x3(v: Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3};

    use super::super::palette::srgb_to_linear;
    use super::super::{TracePoint, build, stage};
    use super::*;
    use crate::text::GlyphAtlas;

    #[test]
    fn b1_has_an_arrowhead_at_every_pose_faint_ones_too() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let poses: Vec<PoseMark> = (0..5)
            .map(|k| {
                let r = Rotation3::from_euler_angles(0.0, 0.0, 0.4 * k as f64).into_inner();
                PoseMark::new(
                    Vector3::new(0.3 * k as f64, 0.0, -1.0),
                    r,
                    if k == 4 { 1.0 } else { 0.3 },
                )
            })
            .collect();
        let content = SceneContent {
            poses: poses.clone(),
            ..Default::default()
        };
        let g = build(&s, &content, &atlas);
        let b1 = srgb_to_linear(s.palette.body[0], 1.0);
        for pose in &poses {
            let tip = pose.position + pose.rotation.column(0) * s.body_axis_length;
            let at_tip = g
                .opaque
                .iter()
                .filter(|v| v.color == b1)
                .filter(|v| (Vector3::from(v.position.map(f64::from)) - tip).norm() < 1e-4)
                .count();
            // The cone's 16 sides meet at its tip.
            assert_eq!(at_tip, 16, "pose at {:?}", pose.position);
        }
    }

    #[test]
    fn the_trace_keeps_at_least_40_percent_of_its_colour_however_old() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let trace: Vec<TracePoint> = (0..200)
            .map(|k| TracePoint {
                t: 0.5 * k as f64,
                position: Vector3::new(0.02 * k as f64, 0.01 * k as f64, -1.0),
            })
            .collect();
        let content = SceneContent {
            trace,
            time: 100.0,
            poses: vec![PoseMark::new(
                Vector3::new(4.0, 2.0, -1.0),
                Matrix3::identity(),
                1.0,
            )],
            ..Default::default()
        };
        let g = build(&s, &content, &atlas);
        let p = s.palette;
        let strength = |c: [f32; 4]| {
            // The part of the trace's colour in c (linear, by the channel
            // that differs most from the background).
            let (t, b) = (
                srgb_to_linear(p.trace, 1.0),
                srgb_to_linear(p.background, 1.0),
            );
            let i = (0..3)
                .max_by(|&i, &j| (t[i] - b[i]).abs().total_cmp(&(t[j] - b[j]).abs()))
                .unwrap();
            let (ts, bs) = (p.trace[i] as f32, p.background[i] as f32);
            let srgb = |v: f32| if v <= 0.0031308 { 12.92 * v } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 } * 255.0;
            (srgb(c[i]) - bs) / (ts - bs)
        };
        let trace_colours: Vec<f32> = g
            .lines
            .iter()
            .filter(|l| l.start_width[3] == (4.0 * s.pixel_scale()).max(1.5))
            .map(|l| strength(l.color))
            .collect();
        assert!(trace_colours.len() > 20);
        let oldest = trace_colours[0];
        assert!(oldest >= 0.395, "oldest part keeps {oldest}");
        assert!(oldest < 0.5, "and still fades: {oldest}");
        assert!((trace_colours[trace_colours.len() - 1] - 1.0).abs() < 0.01);
    }
}
