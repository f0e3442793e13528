//! What one frame shows: the world of a scenario at a sample, turned into
//! a [`SceneContent`], and the stage dressed for it (legends, the ground,
//! the cables' catenaries, the reference paths).

use std::sync::Arc;

use crate::scenario::Scenario;
use crate::scene::{MAX_POSES, TAUT_MARK_SECONDS, catenary, round_up_one_figure, world_legend};
use crate::sim::WorldSample;
use crate::sim::control::Reference;
use crate::sim::run::RunSpec;
use crate::sim::world::WorldSpec;
use crate::{
    BodyTrace, Bounds, CableMark, LoadMark, PoseMark, SceneContent, Stage, Trace, TracePoint,
};

mod recorded;
mod traces;

pub use recorded::{recorded_path, scenario_references};
pub use traces::{BodyTraces, PushWorld, WorldTraces, push_world, world_traces};

/// Most points of a run's reference path ([`reference_path`]).
pub const REFERENCE_POINTS: usize = 2000;

/// The reference paths of a world's vehicles, as the frame content takes
/// them: one per vehicle (`Vec`, see [`world_references`]), or the first
/// vehicle's alone.
pub trait References {
    /// The first vehicle's path.
    fn first(&self) -> Arc<[TracePoint]>;
    /// The other vehicles' paths, in order.
    fn others(&self) -> Vec<Arc<[TracePoint]>>;
}

impl References for Arc<[TracePoint]> {
    fn first(&self) -> Arc<[TracePoint]> {
        Arc::clone(self)
    }

    fn others(&self) -> Vec<Arc<[TracePoint]>> {
        Vec::new()
    }
}

impl References for [Arc<[TracePoint]>] {
    fn first(&self) -> Arc<[TracePoint]> {
        self.first().map(Arc::clone).unwrap_or_default()
    }

    fn others(&self) -> Vec<Arc<[TracePoint]>> {
        self.get(1..).map(<[_]>::to_vec).unwrap_or_default()
    }
}

impl References for Vec<Arc<[TracePoint]>> {
    fn first(&self) -> Arc<[TracePoint]> {
        References::first(self.as_slice())
    }

    fn others(&self) -> Vec<Arc<[TracePoint]>> {
        self.as_slice().others()
    }
}

/// Each vehicle's reference path ([`reference_path`]), in order: empty
/// for one without a controller.
pub fn world_references(world: &WorldSpec) -> Vec<Arc<[TracePoint]>> {
    (0..world.vehicles.len())
        .map(|i| reference_path(&world.run(i)))
        .collect()
}

/// What frame `sample` of `scenario` shows (see [`frame_content_with`]),
/// with the vehicles' reference paths computed here: a caller drawing
/// many frames computes them once with [`world_references`] instead.
pub fn frame_content<T: BodyTraces + ?Sized>(
    scenario: &Scenario,
    sample: &WorldSample,
    traces: &T,
) -> SceneContent {
    frame_content_with(scenario, sample, traces, &scenario_references(scenario))
}

/// What frame `sample` of `scenario` shows: every vehicle at the sample
/// (with the desired attitude and the saturated rotors where a controller
/// flies it; named, in its colour, where there are several), each body's
/// trace so far (the first vehicle's in the trace colour, the others' in
/// theirs), the loads and the cables, the vehicles' `references` paths
/// (shared, not copied), and the overlay line (name, time, frame
/// number).
pub fn frame_content_with<T: BodyTraces + ?Sized, R: References + ?Sized>(
    scenario: &Scenario,
    sample: &WorldSample,
    traces: &T,
    references: &R,
) -> SceneContent {
    let world = &scenario.world;
    let last = world.sample_count().saturating_sub(1);
    let several = world.vehicles.len() > 1;
    let poses = sample
        .vehicles
        .iter()
        .zip(&world.vehicles)
        .take(MAX_POSES)
        .enumerate()
        .map(|(i, (vehicle, spec))| {
            let control = vehicle.control.as_ref();
            PoseMark {
                desired_rotation: control.map(|c| c.desired_rotation),
                saturated: control.map_or([false; 4], |c| c.saturated),
                label: several.then(|| spec.name.clone()),
                colour: several.then_some(i),
                efficiency: vehicle.environment.map_or([1.0; 4], |e| e.efficiency),
                angular_velocity: control.is_none().then_some(vehicle.state.body_rate),
                thrust: Some(rotor_thrust(&world.params(i), vehicle)),
                ..PoseMark::new(vehicle.state.position, vehicle.state.rotation, 1.0)
            }
        })
        .collect();
    let bodies = world.vehicles.len() + world.loads.len();
    let others = (1..bodies).filter_map(|i| {
        traces.body(i).map(|trace| BodyTrace {
            points: trace.points(),
            colour: i,
        })
    });
    let vehicles = world.vehicles.len();
    let loads = sample
        .loads
        .iter()
        .zip(&world.loads)
        .enumerate()
        .map(|(j, (load, spec))| LoadMark {
            position: load.position,
            radius: spec.radius,
            colour: vehicles + j,
        })
        .collect();
    // A mark at a load for a short span after its cable came taut.
    let cables = cable_marks(world, sample, |c| {
        traces
            .came_taut(c)
            .is_some_and(|t| t <= sample.t && sample.t - t < TAUT_MARK_SECONDS)
    });
    SceneContent {
        poses,
        trace: traces.body(0).map(Trace::points).unwrap_or_default(),
        traces: others.collect(),
        loads,
        cables,
        time: sample.t,
        // The title's short line, then its detail (`--title full`).
        overlay: vec![
            format!("{}   t = {:.3} s", scenario.name, sample.t),
            format!("frame {} / {}", sample.index, last),
        ],
        reference: references.first(),
        references: references.others(),
        wind: first_wind(world, sample),
    }
}

/// Each rotor's thrust at `sample`, over the thrust that carries a
/// quarter of the vehicle's weight: `c_T Omega^2` times the rotor's
/// efficiency and ground-effect factor, over `m g / 4`.
pub fn rotor_thrust(params: &crate::sim::VehicleParams, sample: &crate::sim::Sample) -> [f64; 4] {
    let hover = params.mass * params.gravity / 4.0;
    let environment = sample
        .environment
        .unwrap_or(crate::sim::environment::EnvironmentSample::CALM);
    std::array::from_fn(|i| {
        let rpm = sample.rotor_rpm[i];
        let thrust = params.thrust_coefficient * rpm * rpm;
        thrust * environment.efficiency[i] * environment.ground_effect[i] / hover
    })
}

/// The wind at the first vehicle, where the world has wind on (and its
/// sample says what it is).
fn first_wind(world: &WorldSpec, sample: &WorldSample) -> Option<nalgebra::Vector3<f64>> {
    world.wind.as_ref()?;
    Some(sample.vehicles.first()?.environment?.wind)
}

/// The ground a world's pictures draw, z of the plane, m.
pub fn ground_height(world: &WorldSpec) -> Option<f64> {
    world.ground.map(|g| g.height)
}

/// The legend's lines for the environment's marks besides the ground's
/// (which [`Stage::set_ground`] writes): the wind arrow, and failed or
/// degraded rotors, where a vehicle of `world` has them on.
pub fn environment_legend(world: &WorldSpec) -> Vec<String> {
    let mut lines = Vec::new();
    let wind = world.wind.is_some();
    let health = world.vehicles.iter().any(|v| v.health.is_some());
    let mut parts = Vec::new();
    if wind {
        parts.push("arrow ending at the drone: the wind there, its speed at the tail".to_string());
    }
    if health {
        parts.push("rotor crossed out: failed; disc part filled, rim dashed: degraded".to_string());
    }
    if !parts.is_empty() {
        lines.push(parts.join("   "));
    }
    lines
}

/// The cables of `sample`, each from its vehicle to its load, cable `c`
/// marked as just come taut where `just_taut(c)`.
pub fn cable_marks(
    world: &WorldSpec,
    sample: &WorldSample,
    just_taut: impl Fn(usize) -> bool,
) -> Vec<CableMark> {
    sample
        .cables
        .iter()
        .zip(&world.cables)
        .enumerate()
        .filter_map(|(c, (cable, spec))| {
            Some(CableMark {
                from: sample.vehicles.get(spec.vehicle)?.state.position,
                to: sample.loads.get(spec.load)?.position,
                length: spec.length,
                tension: cable.tension,
                taut: cable.taut,
                just_taut: cable.taut && just_taut(c),
            })
        })
        .collect()
}

/// The points beyond the bodies that a picture of `sample` must frame:
/// the lowest point of each slack cable's hanging curve.
pub fn cable_points<'a>(
    world: &'a WorldSpec,
    sample: &'a WorldSample,
) -> impl Iterator<Item = nalgebra::Vector3<f64>> + 'a {
    sample
        .cables
        .iter()
        .zip(&world.cables)
        .filter(|(cable, _)| !cable.taut)
        .filter_map(|(_, spec)| {
            let from = sample.vehicles.get(spec.vehicle)?.state.position;
            let to = sample.loads.get(spec.load)?.position;
            Some(catenary(from, to, spec.length)?.lowest())
        })
}

/// The largest finite cable tension of `sample`, N, or `so_far` if more.
pub fn most_tension(so_far: f64, sample: &WorldSample) -> f64 {
    sample
        .cables
        .iter()
        .map(|c| c.tension)
        .filter(|t| t.is_finite())
        .fold(so_far, f64::max)
}

/// The top of the cables' tension scale, N: `max_tension` (the run's
/// largest) rounded up to one significant figure, or the heaviest load's weight
/// where no cable is ever taut; `None` without cables.
pub fn tension_scale(world: &WorldSpec, max_tension: f64) -> Option<f64> {
    if world.cables.is_empty() {
        return None;
    }
    let weight = world.loads.iter().map(|l| l.mass).fold(0.0, f64::max) * world.gravity;
    let top = if max_tension.is_finite() && max_tension > 0.0 {
        max_tension
    } else {
        weight
    };
    Some(round_up_one_figure(top))
}

/// Lay `stage` out for `scenario`'s world: where it has more than one
/// body, the legend names each body by its colour, and where it has
/// cables, it gives the tension scale, from 0 to `max_tension` (the run's
/// largest, N) rounded up to one significant figure (the heaviest load's weight
/// where no cable is ever taut). Drones are drawn no larger than keeps
/// them clear of each other at the start. The fit camera keeps the loads'
/// spheres in. Where a vehicle's run has a ground, the stage draws it
/// ([`ground_height`], [`Stage::set_ground`]); where it has wind or rotor
/// failures, the legend says how they are drawn. A single drone's stage
/// with the environment off is left as it is.
pub fn dress_stage(stage: &mut Stage, scenario: &Scenario, max_tension: f64) {
    let world = &scenario.world;
    stage.limit_drone_scale(surrounding_lengths(world, &stage.trajectory));
    if let Some(height) = ground_height(world) {
        stage.set_ground(height);
    }
    stage.environment_legend.extend(environment_legend(world));
    if world.is_single() && world.cables.is_empty() {
        return;
    }
    stage.tension_max = tension_scale(world, max_tension);
    // Drones drawn larger than life must not run into each other: their
    // triads (and the drones inside them) stay under half the least
    // distance between two of them at the start, but life size at least.
    let starts: Vec<_> = world.vehicles.iter().map(|v| v.initial.position).collect();
    let least = starts
        .iter()
        .enumerate()
        .flat_map(|(i, a)| starts[i + 1..].iter().map(move |b| (a - b).norm()))
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let life_size = 2.2 * world.vehicles[0].params.arm_length;
    let axis = (0.45 * least).max(life_size);
    if axis < stage.body_axis_length {
        stage.set_body_axis_length(axis);
    }
    let radius = world.loads.iter().map(|l| l.radius).fold(0.0, f64::max) * stage.drone_scale;
    if radius.is_finite() && radius > 0.0 {
        let corners = stage.trajectory.corners();
        stage
            .fit_spheres
            .extend(corners.iter().map(|&c| (c, radius)));
        let grown: Bounds = stage.trajectory.expanded(radius);
        stage.scene.include(grown.min);
        stage.scene.include(grown.max);
    }
    let mut lines = stage.legend_lines.take().unwrap_or_default();
    let names: Vec<&str> = world.body_names().collect();
    let short = stage.height < 360;
    let cables = !world.cables.is_empty();
    let scale = stage.palette.tension_names;
    lines.extend(world_legend(
        &names,
        cables,
        stage.tension_max,
        scale,
        short,
    ));
    stage.legend_lines = Some(lines);
}

/// The lengths a drawn drone sits among, m: each
/// cable's, the path's radius (half the largest side of `path`, the box
/// the first drone's path lies in, where it moves more than its own
/// span), the least gap between two drones at the start, and the first
/// drone's height above the ground at the start (where it starts off it).
/// [`Stage::limit_drone_scale`] draws the drone within a quarter of the
/// least.
pub fn surrounding_lengths(world: &WorldSpec, path: &Bounds) -> Vec<f64> {
    let mut lengths: Vec<f64> = world.cables.iter().map(|c| c.length).collect();
    let Some(first) = world.vehicles.first() else {
        return lengths;
    };
    let span = 2.0 * 1.55 * first.params.arm_length;
    let radius = 0.5 * path.size().max();
    if radius > span {
        lengths.push(radius);
    }
    let starts: Vec<_> = world.vehicles.iter().map(|v| v.initial.position).collect();
    for (i, a) in starts.iter().enumerate() {
        lengths.extend(starts[i + 1..].iter().map(|b| (a - b).norm()));
    }
    if let Some(ground) = world.ground {
        let height = ground.height - first.initial.position.z;
        if height > span {
            lengths.push(height);
        }
    }
    lengths
}

/// The reference path of a run, oldest first: the controller's reference
/// position at every `1/fps` s over the run (one lap of a circle or a
/// figure eight: a closed path is drawn once), or at [`REFERENCE_POINTS`]
/// times evenly over it where that is more, ending at its end, and at the
/// knots of a spline reference inside the run (at most
/// [`REFERENCE_POINTS`] of them), so that its corners are drawn where they
/// are. Empty without a controller. Non-finite positions are kept (the
/// renderer leaves them out).
pub fn reference_path(spec: &RunSpec) -> Arc<[TracePoint]> {
    let Some(control) = &spec.controller else {
        return Arc::default();
    };
    // A closed path is drawn once: laps drawn over each other would fill
    // each other's dash gaps.
    let horizon = match control.reference {
        Reference::Circle { period, .. } | Reference::FigureEight { period, .. } => {
            spec.duration.min(period)
        }
        _ => spec.duration,
    };
    let fps = f64::from(spec.fps);
    let samples = (horizon * fps * (1.0 + 1e-12)).floor() + 1.0;
    let mut times: Vec<f64> = if samples <= REFERENCE_POINTS as f64 {
        (0..samples as u64).map(|k| k as f64 / fps).collect()
    } else {
        let last = (REFERENCE_POINTS - 1) as f64;
        (0..REFERENCE_POINTS)
            .map(|k| horizon * k as f64 / last)
            .collect()
    };
    if times.last().is_some_and(|&t| t < horizon) {
        times.push(horizon);
    }
    if let Reference::Spline(spline) = &control.reference {
        let inside: Vec<f64> = spline
            .knots()
            .iter()
            .map(|k| k.t)
            .filter(|t| (0.0..=horizon).contains(t))
            .collect();
        let step = inside.len().div_ceil(REFERENCE_POINTS).max(1);
        times.extend(inside.iter().step_by(step));
        times.sort_by(f64::total_cmp);
        times.dedup();
    }
    times
        .into_iter()
        .map(|t| TracePoint {
            t,
            position: control.reference.at(t).position,
        })
        .collect()
}
