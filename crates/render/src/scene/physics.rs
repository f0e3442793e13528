//! The physics made visible at the drone: the spin axis, the
//! wind's arrow and the rotors' thrust arrows, all in the annotation
//! colour.
//!
//! - The angular velocity's axis, where a pose carries one
//!   ([`PoseMark::angular_velocity`]) and it turns at least
//!   [`LEAST_SPIN`]: a dashed line through the centre of mass along
//!   `R w`, with a head at the end that the right-hand rule points to.
//! - The wind, where the content has one: an arrow along it that ends a
//!   little upwind of the first drone, as long as the body triad at
//!   [`WIND_REFERENCE`] m/s (between 0.3 and 2 times that), with its
//!   speed written at its tail.
//! - The thrust of each rotor, with `--thrust-arrows` and where a pose
//!   carries it ([`PoseMark::thrust`]): an arrow up the rotor's axis
//!   (`-b3`) from its hub, half the body triad long for the thrust that
//!   carries a quarter of the vehicle's weight, so that a failed rotor
//!   (none) and ground effect (longer) show.

use nalgebra::Vector3;

use super::environment::wind_text;
use super::framing::overlaps;
use super::geometry::f32x3;
use super::legend::Mark;
use super::palette::srgb_to_linear as linear;
use super::strip::Dashes;
use super::{Builder, MAX_POSES, PoseMark, SceneContent, Stage};

/// Least rate the spin axis is drawn at, rad/s: slower, the axis means
/// little over a run's few seconds (under 1/20 of a turn a second).
pub const LEAST_SPIN: f64 = 0.3;
/// The wind speed whose arrow is as long as the body triad, m/s.
pub const WIND_REFERENCE: f64 = 5.0;
/// A thrust arrow's length at the hover share of thrust, over the body
/// triad's length; longer arrows are cut at 3 times that.
pub const THRUST_LENGTH: f64 = 0.5;

/// The unit direction of `pose`'s spin axis (`R w` over its rate) and its
/// half length, m, where the axis is drawn: the pose carries an angular
/// velocity turning at least [`LEAST_SPIN`], and the axis's end is finite.
pub(super) fn spin_axis_of(stage: &Stage, pose: &PoseMark) -> Option<(Vector3<f64>, f64)> {
    let axis = pose.rotation * pose.angular_velocity?;
    let rate = axis.norm();
    if !(rate.is_finite() && rate >= LEAST_SPIN) {
        return None;
    }
    let dir = axis / rate;
    let half = 1.4 * stage.body_axis_length;
    f32x3(pose.position + dir * half)
        .iter()
        .all(|v| v.is_finite())
        .then_some((dir, half))
}

/// The length of a thrust arrow for the thrust share `share` (over the
/// hover share), m, where one is drawn.
fn thrust_length(stage: &Stage, share: f64) -> Option<f64> {
    let length = THRUST_LENGTH * stage.body_axis_length * share.clamp(0.0, 3.0);
    (length.is_finite() && length > 1e-3 * stage.body_axis_length).then_some(length)
}

/// The marks of the physics that `content` draws on `stage`: the spin
/// axis, the thrust arrows and the wind's arrow, each where at least one
/// is drawn.
pub(super) fn physics_marks(stage: &Stage, content: &SceneContent) -> Vec<Mark> {
    let poses = &content.poses[..content.poses.len().min(MAX_POSES)];
    let mut marks = Vec::new();
    if poses.iter().any(|p| spin_axis_of(stage, p).is_some()) {
        marks.push(Mark::SpinAxis);
    }
    let thrust = |p: &PoseMark| {
        let up = -p.rotation.column(2).into_owned();
        p.thrust.is_some_and(|t| {
            stage.rotors.positions.iter().zip(t).any(|(at, share)| {
                thrust_length(stage, share).is_some_and(|l| {
                    let hub = stage.body_point(p, *at);
                    f32x3(hub + up * l).iter().all(|v| v.is_finite())
                })
            })
        })
    };
    if stage.thrust_arrows && poses.iter().any(thrust) {
        marks.push(Mark::Thrust);
    }
    if wind_arrow_of(content).is_some() {
        marks.push(Mark::Wind);
    }
    marks
}

/// The wind and the first drone's position where the wind's arrow is
/// drawn (in still air: its speed in words only).
fn wind_arrow_of(content: &SceneContent) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let (wind, pose) = (content.wind?, content.poses.first()?);
    let speed = wind.norm();
    let finite = f32x3(pose.position).iter().all(|v| v.is_finite());
    (finite && speed.is_finite() && speed > 1e-9).then_some((wind, pose.position))
}

impl Builder<'_> {
    /// The physics marks of every pose and of the wind.
    pub(super) fn physics(&mut self, content: &SceneContent) {
        for pose in content.poses.iter().take(MAX_POSES) {
            self.spin_axis(pose);
            if self.stage.thrust_arrows {
                self.thrust_arrows(pose);
            }
        }
        self.wind_arrow(content);
    }

    /// The angular velocity's axis through the centre of mass, dashed,
    /// headed along `R w`, where the pose carries one.
    fn spin_axis(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let Some((dir, half)) = spin_axis_of(s, pose) else {
            return;
        };
        let p = pose.position;
        let colour = linear(s.palette.annotation, 1.0);
        let width = (2.5 * self.px).max(1.2);
        let period = f64::from((12.0 * self.px).max(6.0)) * self.camera.metres_per_pixel();
        let dashes = Dashes {
            period,
            on: 0.5 * period,
        };
        let head = 0.25 * half;
        self.dashed(
            &[p - dir * half, p + dir * (half - head)],
            dashes,
            width,
            colour,
            None,
        );
        self.arrow(p + dir * (half - head), dir, head, width, colour);
    }

    /// Each rotor's thrust as an arrow up its axis from its hub.
    fn thrust_arrows(&mut self, pose: &PoseMark) {
        let s = self.stage;
        let Some(thrust) = pose.thrust else {
            return;
        };
        let up = -pose.rotation.column(2).into_owned();
        let colour = linear(s.palette.annotation, pose.alpha.max(0.3));
        let width = (3.0 * self.px).max(1.5);
        for (position, share) in s.rotors.positions.iter().zip(thrust) {
            let Some(length) = thrust_length(s, share) else {
                continue;
            };
            let hub = s.body_point(pose, *position);
            if f32x3(hub + up * length).iter().all(|v| v.is_finite()) {
                self.arrow(hub, up, length, width, colour);
            }
        }
    }

    /// The wind's arrow, ending a little upwind of the first drone, and
    /// its speed at the arrow's tail; in still air, the speed alone.
    fn wind_arrow(&mut self, content: &SceneContent) {
        let s = self.stage;
        let (Some(wind), Some(pose)) = (content.wind, content.poses.first()) else {
            return;
        };
        let p = pose.position;
        if !f32x3(p).iter().all(|v| v.is_finite()) {
            return;
        }
        let colour = linear(s.palette.annotation, 1.0);
        let gap = 0.7 * s.body_axis_length;
        let text = wind_text(wind);
        if wind_arrow_of(content).is_none() {
            let at = p - self.camera.towards_eye().cross(&Vector3::z()) * gap;
            self.label(at, p, &text, colour, false);
            return;
        }
        let speed = wind.norm();
        let dir = wind / speed;
        let length = s.body_axis_length * (speed / WIND_REFERENCE).clamp(0.3, 2.0);
        let tail = p - dir * (gap + length);
        let width = (3.5 * self.px).max(1.5);
        self.arrow(tail, dir, length, width, colour);
        let before = self.out.text_runs.len();
        self.label(tail, p, &text, colour, false);
        if self.out.text_runs.len() == before {
            // Beyond the tail it would cover another label; the speed
            // matters more than the rule, so it goes under the tail,
            // unless it covers a label there too (the gizmo's letters).
            let (x, y, _) = self.camera.project(tail);
            let below = y + 1.5 * f64::from(self.atlas.size);
            let w = f64::from(self.atlas.measure_within(&text, self.stage.width as f32));
            let rect = [x, below - f64::from(self.atlas.ascent), x + w, below];
            let clear = !self.out.labels.iter().any(|l| overlaps(&l.rect, &rect));
            if x.is_finite() && y.is_finite() && clear {
                let below = below as f32;
                self.write(
                    &text,
                    [x as f32, below],
                    1.0,
                    self.stage.width as f32,
                    colour,
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Matrix3;

    use super::super::{build, stage};
    use super::*;
    use crate::text::GlyphAtlas;

    fn annotation_marks(content: &SceneContent, thrust_arrows: bool) -> (usize, usize) {
        let mut s = stage::tests::stage();
        s.thrust_arrows = thrust_arrows;
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let g = build(&s, content, &atlas);
        let colour = linear(s.palette.annotation, 1.0);
        let lines = g.lines.iter().filter(|l| l.color == colour).count();
        let cones = g.opaque.iter().filter(|v| v.color == colour).count();
        (lines, cones)
    }

    #[test]
    fn a_spin_draws_its_axis_and_a_slow_turn_or_a_controlled_pose_none() {
        let pose = |w: Option<Vector3<f64>>| SceneContent {
            poses: vec![PoseMark {
                angular_velocity: w,
                ..PoseMark::new(Vector3::new(0.5, 0.0, -1.0), Matrix3::identity(), 1.0)
            }],
            ..Default::default()
        };
        let (lines, cones) = annotation_marks(&pose(Some(Vector3::new(0.0, 0.0, 6.0))), false);
        assert!(lines >= 4, "{lines} dashes");
        assert_eq!(cones, 3 * 32, "one head");
        assert_eq!(
            annotation_marks(&pose(Some(Vector3::new(0.0, 0.1, 0.0))), false),
            (0, 0)
        );
        assert_eq!(annotation_marks(&pose(None), false), (0, 0));
        let nan = Some(Vector3::repeat(f64::NAN));
        assert_eq!(annotation_marks(&pose(nan), false), (0, 0));
    }

    #[test]
    fn thrust_arrows_are_drawn_only_when_asked_and_a_failed_rotor_has_none() {
        let content = SceneContent {
            poses: vec![PoseMark {
                thrust: Some([1.0, 0.0, 1.2, 1.0]),
                ..PoseMark::new(Vector3::new(0.5, 0.0, -1.0), Matrix3::identity(), 1.0)
            }],
            ..Default::default()
        };
        assert_eq!(annotation_marks(&content, false), (0, 0));
        let (shafts, cones) = annotation_marks(&content, true);
        assert_eq!((shafts, cones), (3, 3 * 3 * 32));
    }

    #[test]
    fn the_wind_is_an_arrow_at_the_drone_with_its_speed() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let p = Vector3::new(0.5, 0.0, -1.0);
        let content = SceneContent {
            poses: vec![PoseMark::new(p, Matrix3::identity(), 1.0)],
            wind: Some(Vector3::new(3.0, 1.0, 0.0)),
            ..Default::default()
        };
        let g = build(&s, &content, &atlas);
        let colour = linear(s.palette.annotation, 1.0);
        let tip: Vec<_> = g.opaque.iter().filter(|v| v.color == colour).collect();
        assert_eq!(tip.len(), 3 * 32);
        // The head lies upwind of the drone, within a triad's length.
        let dir = Vector3::new(3.0, 1.0, 0.0).normalize();
        let near = tip.iter().all(|v| {
            let q = Vector3::from(v.position.map(f64::from)) - p;
            q.dot(&dir) < 0.0 && q.norm() < 2.0 * s.body_axis_length
        });
        assert!(near);
        let calm = SceneContent {
            wind: None,
            ..content.clone()
        };
        assert!(build(&s, &calm, &atlas).text.len() < g.text.len());
    }
}
