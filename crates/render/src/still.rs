//! The layout of the stroboscopic still: one large picture of a whole run
//! for a report. The centre-of-mass path, the body triad and a faint
//! drone at evenly spaced times along it, the time beside each pose that
//! has room, the inertial triad, the grid, a title and a legend; where a
//! controller flies the run, its reference path dashed beside the path. It is
//! laid out here from plain data (the samples at the poses, the path, the
//! names), drawn by the same scene code and renderer as the frames; the
//! run layer (`crate::still`) simulates and writes the PNG.
//!
//! A vehicle that stays near one point (hover, yaw, spin, flip) would
//! stack every pose on the same spot, so there the poses and the path are
//! moved apart along the image's horizontal in proportion to time, and
//! the legend says by how much: position is then read along the other
//! screen axis only, and the attitudes read side by side.
//!
//! Text is bounded whatever it is given (see [`super::wrap`]): a few
//! lines a block, the last ending in `…` where text was left out.

use nalgebra::{Matrix3, Vector3};

use super::format::{significant, trim_number};
use super::scene::{Figure, MAX_REFERENCE_POINTS, world_legend};
use super::text::GlyphAtlas;
use super::wrap::{bounded, wrap};
use super::{Bounds, PoseMark, RenderError, RenderOptions, SceneContent, Stage, TracePoint};
use crate::sim::VehicleParams;

#[path = "still_text.rs"]
mod text;
#[path = "still_world.rs"]
mod world;
use text::{caption_lines, event_labels};
pub use world::{StillBody, StillLoad, StillWorld};

/// Default number of poses drawn.
pub const DEFAULT_COUNT: usize = 8;
/// Most poses a still draws: beyond this the triads only blur together.
pub const MAX_COUNT: usize = 64;
/// Opacity of the drone drawn at each pose; the triad stays opaque.
pub const DRONE_ALPHA: f32 = 0.3;
/// Points kept of the path, enough for a smooth curve at 2400 px.
pub const TRACE_CAPACITY: usize = 8192;
/// Lines the title's first line (name, poses, integrator) may wrap to.
const TITLE_LINES: usize = 3;
/// Lines the description may wrap to.
const DESCRIPTION_LINES: usize = 4;
/// Lines each added legend (caption) entry may wrap to.
const LEGEND_LINES: usize = 2;

/// The state of the vehicle at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample {
    /// Simulated time, s.
    pub t: f64,
    /// Centre of mass, NED, m.
    pub position: Vector3<f64>,
    /// R, body to inertial.
    pub rotation: Matrix3<f64>,
    /// The attitude a controller asks for there (Rd), drawn as a ghost
    /// triad; `None` open loop.
    pub desired_rotation: Option<Matrix3<f64>>,
    /// Rotor `i` held at a speed limit there; all false open loop.
    pub saturated: [bool; 4],
    /// Body angular velocity there, rad/s, body frame, where the motion
    /// is a spin (open loop): the last pose draws its axis.
    pub angular_velocity: Option<Vector3<f64>>,
    /// Each rotor's thrust over the hover share (drawn with
    /// `--thrust-arrows`); `None`: no arrows.
    pub thrust: Option<[f64; 4]>,
}

/// What the layout is given: plain data of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct StillInput<'a> {
    /// Scenario name, for the title.
    pub name: &'a str,
    /// Scenario description, written under the title (may be empty).
    pub description: &'a str,
    /// Integrator name, for the title.
    pub integrator: &'a str,
    /// Integration step, s.
    pub step: f64,
    /// The vehicle, for the drone's size and rotors.
    pub params: &'a VehicleParams,
    /// Initial centre of mass, NED, m.
    pub initial_position: Vector3<f64>,
    /// The samples at the poses, in time order (see [`pose_indices`]).
    pub poses: &'a [PoseSample],
    /// The whole path, oldest first (a [`Trace`](super::Trace)'s points).
    pub path: &'a [TracePoint],
    /// The reference path a controller follows, oldest first; empty open
    /// loop. Drawn dashed, framed with the path, and named in the legend.
    pub reference: &'a [TracePoint],
    /// The world's other bodies and its cables; empty for one drone.
    pub world: &'a StillWorld,
}

/// How far the poses were moved apart, where the vehicle stays put.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// World direction they were moved along (the image's horizontal), unit.
    pub direction: Vector3<f64>,
    /// Displacement at t = 0, m: one pose spacing where the vehicle sits
    /// at the origin, so that the inertial triad stands clear of it.
    pub start: f64,
    /// Displacement per second of simulated time, m/s.
    pub rate: f64,
}

impl Spread {
    /// Where a point at `position` at time `t` is drawn, NED, m.
    pub fn apply(&self, position: Vector3<f64>, t: f64) -> Vector3<f64> {
        position + self.direction * (self.start + self.rate * t)
    }
}

/// The laid-out still: what the renderer is given, and what a test needs
/// to find the marks in the picture.
#[derive(Debug, Clone, PartialEq)]
pub struct Still {
    /// The stage, laid out for the still's size, text and triad length.
    pub stage: Stage,
    /// The poses, the whole path, the title.
    pub content: SceneContent,
    /// Simulated times of the poses, s (`content.poses` in the same order).
    pub times: Vec<f64>,
    /// Set where the poses were moved apart in time.
    pub spread: Option<Spread>,
}

impl Still {
    /// Draw a ground at `height` (z, m, NED) under the still, with each
    /// pose's shadow on it ([`Stage::set_ground`]), and say so in the
    /// legend.
    pub fn set_ground(&mut self, height: f64) -> Result<(), RenderError> {
        // The caption's key says what it is (`Stage::environment_legend`).
        self.stage.set_ground(height);
        // The touchdown: the first pose within a drone's span of the
        // floor after one above it gets its time label.
        let span = self.stage.drone_span();
        let n = self.times.len().min(self.content.poses.len());
        let near: Vec<bool> = self.content.poses[..n]
            .iter()
            .map(|p| height - p.position.z <= span)
            .collect();
        if let Some(k) = (1..n).find(|&k| near[k] && !near[k - 1]) {
            self.label_pose(k);
        }
        Ok(())
    }

    /// Give the first vehicle's poses (the first of `content.poses`, in
    /// time order) their rotors' efficiencies, `efficiency[k]` for pose
    /// `k`, and add `legend` (what a failed or degraded rotor looks like)
    /// where any rotor is not healthy.
    pub fn set_efficiency(
        &mut self,
        efficiency: &[[f64; 4]],
        legend: &str,
    ) -> Result<(), RenderError> {
        for (pose, eff) in self.content.poses.iter_mut().zip(efficiency) {
            pose.efficiency = *eff;
        }
        // A rotor lost: the first pose with one failed gets its time label.
        if let Some(k) = efficiency
            .iter()
            .position(|e| e.iter().any(|&v| v <= 0.0))
            .filter(|&k| k > 0)
        {
            self.label_pose(k);
        }
        if efficiency.iter().flatten().any(|e| *e < 1.0) {
            self.add_legend(legend)?;
        }
        self.stage.legend_marks = Some(self.stage.legend_marks_of(&self.content));
        Ok(())
    }

    /// Give pose `k` (of the first drone) its time label, where it has
    /// none.
    fn label_pose(&mut self, k: usize) {
        if let (Some(pose), Some(t)) = (self.content.poses.get_mut(k), self.times.get(k))
            && pose.label.is_none()
        {
            pose.label = Some(format!("t = {t:.2} s"));
        }
    }

    /// Append `line` to the legend, wrapped to the picture's width.
    fn add_legend(&mut self, line: &str) -> Result<(), RenderError> {
        let mut atlas = GlyphAtlas::new(self.stage.font_size())?;
        atlas.ensure(line)?;
        let room = self.stage.width as f32 - 2.0 * atlas.size;
        let wrapped = wrap(line, &atlas, room, LEGEND_LINES);
        self.stage
            .legend_lines
            .get_or_insert_with(Vec::new)
            .extend(wrapped);
        Ok(())
    }
}

/// Sample indices of `count` poses (at most [`MAX_COUNT`]) evenly spaced
/// over `samples` samples, both ends included.
pub fn pose_indices(samples: u64, count: usize) -> Vec<u64> {
    let count = count.min(MAX_COUNT);
    let last = samples.saturating_sub(1);
    let mut indices: Vec<u64> = if count <= 1 {
        vec![0]
    } else {
        (0..count)
            .map(|k| ((k as f64) * last as f64 / (count - 1) as f64).round() as u64)
            .collect()
    };
    indices.dedup();
    indices
}

/// Lay out the still: place the path, the poses, the labels, the title
/// and the legend for a picture of `render`'s size and view.
pub fn layout(input: &StillInput<'_>, render: &RenderOptions) -> Result<Still, RenderError> {
    let samples = &input.poses[..input.poses.len().min(MAX_COUNT)];
    let mut path = input.path.to_vec();
    // A reference path thinned to at most MAX_REFERENCE_POINTS finite points.
    let thinned = |path: &[TracePoint]| -> Vec<TracePoint> {
        let step = path.len().div_ceil(MAX_REFERENCE_POINTS).max(1);
        path.iter()
            .step_by(step)
            .filter(|p| p.position.iter().all(|v| v.is_finite()))
            .copied()
            .collect()
    };
    let mut reference = thinned(input.reference);
    let framed = |path: &[TracePoint], reference: &[TracePoint], start: Vector3<f64>| {
        Bounds::point(start)
            .including(path.iter().map(|p| p.position))
            .including(reference.iter().map(|p| p.position))
    };
    let mut bounds = framed(&path, &reference, input.initial_position);
    let mut world = input.world.clone();
    for path in &mut world.references {
        *path = thinned(path);
    }
    let times: Vec<f64> = samples.iter().map(|s| s.t).collect();

    // Poses closer than about a drone apart stack on one spot: move them
    // apart along the image's horizontal, 2.6 triad lengths a pose.
    let arm = input.params.arm_length.max(1e-6);
    let duration = samples.last().map_or(0.0, |s| s.t);
    // Where the vehicles stay in place, whatever their loads do.
    let vehicles = bounds.including(world.points(true));
    let stays_put = vehicles.size().max() < 2.0 * arm;
    let spread_axis_length = 4.0 * arm;
    let spread = (stays_put && samples.len() > 1 && duration > 0.0).then(|| {
        let (towards_eye, up) = render.view.axes();
        let spacing = 2.6 * spread_axis_length;
        let near_origin = input.initial_position.norm() < spacing;
        Spread {
            direction: up.cross(&towards_eye).normalize(),
            start: if near_origin { spacing } else { 0.0 },
            rate: (samples.len() - 1) as f64 * spacing / duration,
        }
    });
    if let Some(spread) = spread {
        for p in path.iter_mut().chain(&mut reference) {
            p.position = spread.apply(p.position, p.t);
        }
        if let Some(first) = path.first() {
            bounds = framed(&path, &reference, first.position);
        }
        world.spread(&spread, &times);
    }
    let bounds = bounds.including(world.points(false));
    let positions: Vec<Vector3<f64>> = samples
        .iter()
        .map(|s| match spread {
            Some(spread) => spread.apply(s.position, s.t),
            None => s.position,
        })
        .collect();

    let mut stage = Stage::new(bounds, input.params, render);
    stage.figure = Figure::Still;
    // The origin's distance to the path, the poses and the reference
    // decides where the inertial triad goes (an inset or the origin).
    stage.origin_gap = path
        .iter()
        .chain(&reference)
        .map(|p| p.position.norm())
        .chain(positions.iter().map(|p| p.norm()))
        .filter(|d| d.is_finite())
        .fold(f64::INFINITY, f64::min);
    // Triads short enough that neighbours do not run into each other:
    // under half the typical gap between poses, but not lost in the figure.
    let axis_length = if spread.is_some() {
        spread_axis_length
    } else {
        let mut gaps: Vec<f64> = positions.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        gaps.sort_by(f64::total_cmp);
        let median = gaps.get(gaps.len() / 2).copied().unwrap_or(f64::INFINITY);
        (0.45 * median).max(0.08 * bounds.size().max())
    };
    let axis_length = axis_length.min(stage.body_axis_length);
    stage.set_body_axis_length(axis_length);
    if spread.is_some() {
        // A yardstick to the poses' scale, not to the row's length.
        stage.inertial_axis_length = 1.5 * axis_length;
    }
    // Frame the path itself, not its bounding box (a diagonal row's box
    // is mostly empty), with room for the triads round it.
    let reach = 1.15 * axis_length;
    let every = (path.len() / 64).max(1);
    let mut spheres: Vec<_> = path
        .iter()
        .step_by(every)
        .map(|p| (p.position, reach))
        .collect();
    spheres.extend(positions.iter().map(|&p| (p, reach)));
    let every = (reference.len() / 64).max(1);
    spheres.extend(reference.iter().step_by(every).map(|p| (p.position, reach)));
    spheres.extend(world.spheres(reach, stage.drone_scale));
    // The subject only: the origin is not framed (the inertial triad goes
    // into an inset where it is far, `Stage::uses_gizmo`).
    stage.fit_spheres = spheres;
    stage.closed_loop =
        !reference.is_empty() || samples.iter().any(|s| s.desired_rotation.is_some());

    let mut atlas = GlyphAtlas::new(stage.font_size())?;
    let name = bounded(input.name);
    let description = bounded(input.description);
    for text in [name.as_str(), description.as_str(), input.integrator, "…"] {
        atlas.ensure(text)?;
    }
    let room = stage.width as f32 - 2.0 * atlas.size;
    let step_between = if samples.len() > 1 {
        duration / (samples.len() - 1) as f64
    } else {
        0.0
    };
    let time_decimals = if step_between >= 1.0 { 1 } else { 2 };
    // The title: one short line (name, poses, span), then the details
    // (`--title full`): the integrator and its step, the description.
    let poses_words = if samples.len() == 1 {
        "1 pose".to_string()
    } else {
        format!("{} poses", samples.len())
    };
    let mut short = format!("{name}: {poses_words} over {} s", trim_number(duration));
    if let Some(spread) = spread {
        short.push_str(&format!(
            ", drawn side by side ({} m per s)",
            significant(spread.rate)
        ));
    }
    let mut title = wrap(&short, &atlas, room, 1);
    title.extend(wrap(
        &format!("{}, step {} s", input.integrator, trim_number(input.step)),
        &atlas,
        room,
        TITLE_LINES,
    ));
    if !description.is_empty() {
        title.extend(wrap(&description, &atlas, room, DESCRIPTION_LINES));
    }
    // What the caption says besides the legend's key.
    let mut legend = caption_lines(spread, input.initial_position);
    if !world.is_empty() {
        let names: Vec<&str> = world.names.iter().map(String::as_str).collect();
        let cables = world.tension_max.is_some();
        let scale = stage.palette.tension_names;
        legend.extend(world_legend(
            &names,
            cables,
            world.tension_max,
            scale,
            false,
        ));
        stage.tension_max = world.tension_max;
    }
    stage.legend_lines = Some(legend);
    stage.overlay_lines = render.title.shown(title.len());

    let last = samples.len().saturating_sub(1);
    let mut poses: Vec<PoseMark> = samples
        .iter()
        .zip(&positions)
        .enumerate()
        .map(|(k, (s, &position))| PoseMark {
            label: Some(format!("t = {:.*} s", time_decimals, s.t)),
            desired_rotation: s.desired_rotation,
            saturated: s.saturated,
            // The spin axis once, at the last pose, not at every one.
            angular_velocity: s.angular_velocity.filter(|_| k == last),
            thrust: s.thrust,
            ..PoseMark::new(position, s.rotation, DRONE_ALPHA)
        })
        .collect();
    let heights: Vec<f64> = samples.iter().map(|s| -s.position.z).collect();
    let taut: Vec<bool> = world
        .cables
        .iter()
        .map(|at| at.iter().any(|c| c.just_taut))
        .collect();
    event_labels(&mut poses, &heights, &taut);
    let (others, traces, loads, cables) = world.marks(DRONE_ALPHA);
    if !world.vehicles.is_empty()
        && let Some(last) = poses.last_mut()
    {
        // Several drones: each one's last pose names it, in its colour.
        let name = world.names.first().map_or("", String::as_str);
        let time = last
            .label
            .take()
            .map(|t| format!(", {t}"))
            .unwrap_or_default();
        last.label = Some(format!("{name}{time}"));
        last.colour = Some(0);
    }
    poses.extend(others);
    let content = SceneContent {
        poses,
        traces,
        loads,
        cables,
        // The picture's time is the path's start, so that no part of the
        // path is faded for its age: the whole run is equally the subject.
        time: path.first().map_or(0.0, |p| p.t),
        trace: path,
        overlay: title,
        reference: reference.into(),
        references: world
            .references
            .iter()
            .map(|r| r.as_slice().into())
            .collect(),
        // The still shows a whole run: no one instant's wind.
        wind: None,
    };
    stage.legend_marks = Some(stage.legend_marks_of(&content));
    Ok(Still {
        stage,
        content,
        times,
        spread,
    })
}

#[cfg(test)]
#[path = "still_tests.rs"]
mod tests;
