//! A world's picture through the real renderer: several drones each at
//! its place with its body triad, its trace colour and its name; a load's
//! sphere and its cable where they are, a taut cable solid in its
//! tension's colour, a slack one hanging below the straight line between
//! its ends in grey; the camera framing bodies far apart; each drone's
//! reference path; the pipeline's frames of two drones (the still of a
//! world: tests/render/still_world.rs). The loads' and cables' samples
//! are built by hand, to put each exactly where the test looks. (About
//! 500 lines: each test builds its world in full, so that it reads alone.)

use crate::common;

use common::{hover_drones as drones, inside, near, wide as options};

use std::sync::Arc;

use nalgebra::Vector3;
use quadframe::render::content::{
    WorldTraces, dress_stage, frame_content_with, push_world, world_traces,
};
use quadframe::render::scene::palette::mix;
use quadframe::render::scene::{build, catenary, srgb_to_linear};
use quadframe::render::{Bounds, Frame, RenderOptions, SceneContent, Stage, Trace};
use quadframe::scenario::Scenario;
use quadframe::sim::cable::Cable;
use quadframe::sim::world::{CableSample, CableSpec, LoadSample, LoadSpec};
use quadframe::sim::{WorldSample, WorldSimulation};

/// The last sample of `scenario`'s world, with every body's trace.
fn flown(scenario: &Scenario) -> (WorldSample, WorldTraces) {
    let mut traces = world_traces(&scenario.world, Trace::DEFAULT_CAPACITY);
    let mut last = None;
    for sample in WorldSimulation::new(&scenario.world) {
        let sample = sample.unwrap();
        push_world(&mut traces, &sample);
        last = Some(sample);
    }
    (last.unwrap(), traces)
}

fn project(stage: &Stage, content: &SceneContent, p: Vector3<f64>) -> (f64, f64) {
    let (x, y, _) = stage.camera_for(content).project(p);
    (x, y)
}

#[test]
fn several_drones_draw_each_at_its_place_with_its_triad_colour_and_name() {
    let mut renderer = common::renderer(&options());
    let scenario = drones(&[
        (
            "alpha",
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.0, 0.0, 0.0),
        ),
        (
            "bravo",
            Vector3::new(0.0, 1.5, -1.0),
            Vector3::new(-0.3, 0.8, 0.0),
        ),
    ]);
    let bounds = quadframe::pipeline::trajectory_bounds(&scenario);
    let mut stage = Stage::new(bounds, &scenario.spec().params, renderer.options());
    dress_stage(&mut stage, &scenario, 0.0);
    let (sample, traces) = flown(&scenario);
    let content = frame_content_with(&scenario, &sample, &traces, &Arc::default());
    assert_eq!(content.poses.len(), 2);
    assert_eq!(content.traces.len(), 1);
    let frame = common::render_one(&mut renderer, &stage, &content);
    let saved = || common::save_for_inspection("world-two-drones", &frame);
    let palette = stage.palette;
    for (i, (pose, name)) in content.poses.iter().zip(["alpha", "bravo"]).enumerate() {
        assert_eq!(pose.position, sample.vehicles[i].state.position);
        assert_eq!(pose.label.as_deref(), Some(name));
        assert_eq!(pose.colour, Some(i));
        // Its body triad: each arrow's head in its axis colour.
        for axis in 0..3 {
            let dir = pose.rotation.column(axis).into_owned();
            let at = stage.body_axis_tip(pose, axis) - dir * (0.08 * stage.body_axis_length);
            let (x, y) = project(&stage, &content, at);
            let want = palette.body[axis];
            assert!(
                common::any_near(&frame, x, y, 2, |p| near(p, want)),
                "{name}: no b{} head at ({x:.0}, {y:.0}); frame in {}",
                axis + 1,
                saved().display()
            );
        }
        // Its trace, in its own colour, away from the drone: the start of
        // the path is the oldest, faded most (0.8 of the way to the
        // background at the picture's time 1 s).
        let path = if i == 0 {
            &content.trace
        } else {
            &content.traces[0].points
        };
        let colour = palette.body(i);
        let point = path[path.len() / 4];
        let age = (content.time - point.t) / (content.time - path[0].t).max(1.0);
        let faded = mix(colour, palette.background, 0.8 * age);
        let (x, y) = project(&stage, &content, point.position);
        assert!(
            common::any_near(&frame, x, y, 2, |p| near(p, faded)),
            "{name}: no trace in {faded:?} at ({x:.0}, {y:.0}); frame in {}",
            saved().display()
        );
        let other = mix(palette.body(1 - i), palette.background, 0.8 * age);
        assert!(
            !near([other[0], other[1], other[2], 255], faded),
            "colours alike"
        );
        // Its name, in its colour, beside it.
        let geometry = build(&stage, &content, renderer.atlas());
        let want = srgb_to_linear(colour, 1.0);
        let glyphs: Vec<[f32; 2]> = geometry
            .text
            .iter()
            .filter(|v| v.color == want)
            .map(|v| v.position)
            .collect();
        assert!(!glyphs.is_empty(), "{name}: no label in its colour");
        let (px, py) = project(&stage, &content, pose.position);
        let n = glyphs.len() as f64;
        let cx = glyphs.iter().map(|g| f64::from(g[0])).sum::<f64>() / n;
        let cy = glyphs.iter().map(|g| f64::from(g[1])).sum::<f64>() / n;
        let per_metre = 1.0 / stage.camera_for(&content).metres_per_pixel();
        let reach = 5.0 * stage.body_axis_length * per_metre;
        assert!(
            (cx - px).hypot(cy - py) < reach,
            "{name}: label at ({cx:.0}, {cy:.0}), drone at ({px:.0}, {py:.0}); frame in {}",
            saved().display()
        );
    }
    // The legend names them by colour.
    let legend = stage.legend_lines.clone().unwrap_or_default().join("\n");
    assert!(legend.contains("purple alpha, olive bravo"), "{legend}");
}

/// A drone with two loads: one hanging taut 0.5 m below it, one beside it
/// on a slack cable; and a sample of them built by hand.
fn slung() -> (Scenario, WorldSample) {
    let mut scenario = drones(&[("alpha", Vector3::new(0.0, 0.0, -1.0), Vector3::zeros())]);
    let load = |name: &str, position: Vector3<f64>| LoadSpec {
        name: name.to_string(),
        mass: 0.01,
        radius: 0.01,
        position,
        velocity: Vector3::zeros(),
    };
    // Swung 37 degrees off vertical, so that the body triad's b3 does
    // not cover its cable; and one beside the drone, closer than 0.5 m.
    let below = Vector3::new(0.3, 0.0, -0.6);
    let beside = Vector3::new(-0.25, 0.2, -1.1);
    scenario.world.loads = vec![load("hung", below), load("loose", beside)];
    let cable = |name: &str, load: usize| CableSpec {
        name: name.to_string(),
        vehicle: 0,
        load,
        length: 0.5,
        law: Cable::Inextensible,
    };
    scenario.world.cables = vec![cable("taut", 0), cable("slack", 1)];
    let single = drones(&[("alpha", Vector3::new(0.0, 0.0, -1.0), Vector3::zeros())]);
    let mut sample = WorldSimulation::new(&single.world).next().unwrap().unwrap();
    let at = |position| LoadSample {
        position,
        velocity: Vector3::zeros(),
    };
    sample.loads = vec![at(below), at(beside)];
    sample.cables = vec![
        CableSample {
            tension: 0.098,
            taut: true,
        },
        CableSample {
            tension: 0.0,
            taut: false,
        },
    ];
    (scenario, sample)
}

#[test]
fn a_load_and_its_cables_show_where_they_are_taut_by_tension_and_slack_hanging() {
    let mut renderer = common::renderer(&options());
    let (scenario, sample) = slung();
    let world = &scenario.world;
    let drone = sample.vehicles[0].state.position;
    let loose = catenary(drone, sample.loads[1].position, 0.5).expect("slack");
    let bounds = Bounds::point(drone)
        .including(sample.loads.iter().map(|l| l.position))
        .including([loose.lowest()]);
    let mut stage = Stage::new(bounds, &scenario.spec().params, renderer.options());
    dress_stage(&mut stage, &scenario, 0.098);
    assert_eq!(stage.tension_max, Some(0.1));
    let traces = world_traces(world, 16);
    let content = frame_content_with(&scenario, &sample, &traces, &Arc::default());
    assert_eq!(content.loads.len(), 2);
    assert_eq!(content.cables.len(), 2);
    let frame = common::render_one(&mut renderer, &stage, &content);
    let saved = || common::save_for_inspection("world-slung", &frame);
    let palette = stage.palette;
    // Each load: its sphere's middle in its colour (shaded: 0.6 to 1 of it).
    for (j, load) in sample.loads.iter().enumerate() {
        let colour = palette.body(1 + j);
        let (x, y) = project(&stage, &content, load.position);
        let shaded = |p: [u8; 4]| {
            let lin = srgb_to_linear([p[0], p[1], p[2]], 1.0);
            let base = srgb_to_linear(colour, 1.0);
            let k = lin[1] / base[1].max(1e-6);
            (0.5..1.05).contains(&k) && (0..3).all(|c| (lin[c] - base[c] * k).abs() < 0.03)
        };
        assert!(
            common::any_near(&frame, x, y, 1, shaded),
            "load {j}: not in {colour:?} at ({x:.0}, {y:.0}); frame in {}",
            saved().display()
        );
    }
    // The taut cable: straight, solid, in the colour of 0.98 of the scale.
    let want = palette.tension_colour(0.98);
    for u in [0.6, 0.75, 0.85] {
        let p = drone + (sample.loads[0].position - drone) * u;
        let (x, y) = project(&stage, &content, p);
        assert!(
            common::any_near(&frame, x, y, 1, |p| near(p, want)),
            "taut cable not in {want:?} at ({x:.0}, {y:.0}); frame in {}",
            saved().display()
        );
    }
    // The slack cable: grey along its hanging curve, and not on the
    // straight line between its ends, which it sags well below.
    let grey = palette.slack;
    for u in [0.3, 0.5, 0.7] {
        let (x, y) = project(&stage, &content, loose.at(u));
        assert!(
            common::any_near(&frame, x, y, 1, |p| near(p, grey)),
            "slack cable not at ({x:.0}, {y:.0}); frame in {}",
            saved().display()
        );
    }
    let chord = drone + (sample.loads[1].position - drone) * 0.5;
    let (x, y) = project(&stage, &content, chord);
    assert!(
        !common::any_near(&frame, x, y, 2, |p| near(p, grey)),
        "slack cable drawn straight; frame in {}",
        saved().display()
    );
    // A cable of little tension is drawn in the scale's other end.
    let mut light = sample.clone();
    light.cables[0].tension = 0.002;
    let content = frame_content_with(&scenario, &light, &traces, &Arc::default());
    let frame = common::render_one(&mut renderer, &stage, &content);
    let low = palette.tension_colour(0.02);
    let p = drone + (sample.loads[0].position - drone) * 0.75;
    let (x, y) = project(&stage, &content, p);
    assert!(common::any_near(&frame, x, y, 1, |p| near(p, low)));
    assert!(!common::any_near(&frame, x, y, 1, |p| near(p, want)));
    // The legend gives the scale's range, and the scale is drawn in it.
    let legend = stage.legend_lines.clone().unwrap_or_default().join("\n");
    assert!(legend.contains("0 to 0.1 N"), "{legend}");
    let top = f64::from(frame.height) - 3.0 * f64::from(stage.font_size());
    let scale = |want: [u8; 3]| {
        frame.rgba.chunks_exact(4).enumerate().any(|(i, p)| {
            let y = (i / frame.width as usize) as f64;
            y > top && (0..3).all(|c| p[c].abs_diff(want[c]) <= 12)
        })
    };
    assert!(scale(palette.tension_colour(0.0)) && scale(palette.tension_colour(1.0)));
}

#[test]
fn the_camera_fits_bodies_far_apart() {
    let scenario = drones(&[
        ("near", Vector3::new(0.0, 0.0, -1.0), Vector3::zeros()),
        ("far", Vector3::new(40.0, -25.0, -12.0), Vector3::zeros()),
        (
            "up",
            Vector3::new(-5.0, 30.0, -30.0),
            Vector3::new(0.0, 1.0, 0.0),
        ),
    ]);
    let bounds = quadframe::pipeline::trajectory_bounds(&scenario);
    let (sample, traces) = flown(&scenario);
    for view in quadframe::render::View::ALL {
        let render = RenderOptions {
            view: *view,
            ..options()
        };
        let mut stage = Stage::new(bounds, &scenario.spec().params, &render);
        dress_stage(&mut stage, &scenario, 0.0);
        let content = frame_content_with(&scenario, &sample, &traces, &Arc::default());
        let camera = stage.camera_for(&content);
        let frame = Frame {
            index: 0,
            width: render.width,
            height: render.height,
            rgba: Vec::new(),
        };
        for vehicle in &scenario.world.vehicles {
            let start = vehicle.initial.position;
            for p in [start, sample.vehicles[0].state.position] {
                let (x, y, z) = camera.project(p);
                assert!(
                    inside(&frame, (x, y)),
                    "{view:?}: {p:?} at ({x:.0}, {y:.0})"
                );
                assert!((0.0..=1.0).contains(&z));
            }
        }
        for v in &sample.vehicles {
            let (x, y, _) = camera.project(v.state.position);
            assert!(inside(&frame, (x, y)), "{view:?}");
        }
    }
    // Loads far from their drone (built by hand): the stage's fit keeps
    // each one's whole sphere in the picture.
    let (mut scenario, mut sample) = slung();
    scenario.world.loads[1].radius = 3.0;
    sample.loads[1].position = Vector3::new(-20.0, 35.0, 4.0);
    sample.cables[1].taut = true;
    let bounds = Bounds::point(sample.vehicles[0].state.position)
        .including(sample.loads.iter().map(|l| l.position));
    let mut stage = Stage::new(bounds, &scenario.spec().params, &options());
    dress_stage(&mut stage, &scenario, 0.098);
    let content = frame_content_with(
        &scenario,
        &sample,
        &world_traces(&scenario.world, 4),
        &Arc::default(),
    );
    let camera = stage.camera_for(&content);
    let frame = Frame {
        index: 0,
        width: options().width,
        height: options().height,
        rgba: Vec::new(),
    };
    let load = sample.loads[1].position;
    for d in 0..3 {
        for sign in [-1.0, 1.0] {
            let (x, y, _) = camera.project(load + Vector3::ith(d, sign * 3.0));
            assert!(inside(&frame, (x, y)), "sphere's edge at ({x:.0}, {y:.0})");
        }
    }
}

#[test]
fn one_drone_alone_has_no_world_marks_and_keeps_its_legend() {
    // Today's single-drone picture: nothing of a world in its content or
    // its stage (the goldens check its pixels).
    let scenario = Scenario::load("hover").unwrap();
    let bounds = quadframe::pipeline::trajectory_bounds(&scenario);
    let mut stage = Stage::new(bounds, &scenario.spec().params, &options());
    let before = stage.clone();
    dress_stage(&mut stage, &scenario, 0.0);
    assert_eq!(stage, before);
    let (sample, traces) = flown(&scenario);
    let content = frame_content_with(&scenario, &sample, &traces, &Arc::default());
    assert_eq!(content.poses.len(), 1);
    assert_eq!(content.poses[0].label, None);
    assert_eq!(content.poses[0].colour, None);
    assert!(content.traces.is_empty() && content.loads.is_empty() && content.cables.is_empty());
    // The single trace given as one `Trace` is the same content.
    let alone = frame_content_with(&scenario, &sample, &traces[0], &Arc::default());
    assert_eq!(alone, content);
}

#[test]
fn every_drone_of_a_world_has_its_reference_drawn() {
    use quadframe::sim::control::{ClosedLoop, Reference};
    let renderer = common::renderer(&options());
    let mut scenario = drones(&[
        ("alpha", Vector3::new(0.0, 0.0, -1.0), Vector3::zeros()),
        ("bravo", Vector3::new(2.0, 1.0, -1.0), Vector3::zeros()),
    ]);
    for vehicle in &mut scenario.world.vehicles {
        let setpoint = Reference::Setpoint {
            position: vehicle.initial.position + Vector3::new(0.0, 0.5, -0.5),
            yaw: 0.0,
        };
        vehicle.controller = Some(ClosedLoop::with_defaults(&vehicle.params, setpoint));
    }
    let references = quadframe::render::content::world_references(&scenario.world);
    let (sample, traces) = flown(&scenario);
    let content = frame_content_with(&scenario, &sample, &traces, &references);
    assert!(Arc::ptr_eq(&content.reference, &references[0]));
    assert_eq!(content.references.len(), 1);
    assert!(Arc::ptr_eq(&content.references[0], &references[1]));
    let bounds = quadframe::pipeline::trajectory_bounds(&scenario);
    let stage = Stage::new(bounds, &scenario.spec().params, renderer.options());
    let geometry = build(&stage, &content, renderer.atlas());
    let magenta = srgb_to_linear(stage.palette.reference, 1.0);
    // Two setpoints: a cross of three lines each.
    let crosses = geometry.lines.iter().filter(|l| l.color == magenta).count();
    assert_eq!(crosses, 6);
}

#[test]
fn the_pipelines_frames_of_two_drones_show_both_traces() {
    common::require_adapter();
    let scenario = drones(&[
        (
            "alpha",
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.0, 0.0, 0.0),
        ),
        (
            "bravo",
            Vector3::new(0.0, 1.5, -1.0),
            Vector3::new(-0.3, 0.8, 0.0),
        ),
    ]);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("frames");
    let run = quadframe::pipeline::RunOptions {
        outputs: quadframe::pipeline::Outputs {
            frames: Some(out.clone()),
            ..Default::default()
        },
        selection: quadframe::pipeline::FrameSelection::default(),
        render: options(),
        workers: 1,
        verbose: false,
    };
    let report = quadframe::pipeline::run(&scenario, &run).unwrap();
    assert_eq!(report.frames, 31);
    let mut files = common::frame_files(&out);
    files.retain(|f| f.ends_with(".png"));
    let last = image::open(out.join(files.last().unwrap()))
        .unwrap()
        .to_rgba8();
    let palette = quadframe::render::scene::Palette::of(Default::default());
    // A pixel of a trace of `colour`: that colour faded towards the
    // background by at most 0.8 (the trace's oldest end).
    let count = |colour: [u8; 3]| {
        let bg = palette.background.map(f64::from);
        let c = colour.map(f64::from);
        let k = (0..3)
            .max_by(|&i, &j| (bg[i] - c[i]).abs().total_cmp(&(bg[j] - c[j]).abs()))
            .unwrap();
        last.pixels()
            .filter(|p| {
                let a = (f64::from(p.0[k]) - c[k]) / (bg[k] - c[k]);
                (0.0..=0.6).contains(&a)
                    && (0..3).all(|i| (f64::from(p.0[i]) - (c[i] + a * (bg[i] - c[i]))).abs() < 8.0)
            })
            .count()
    };
    let (teal, olive) = (count(palette.body(0)), count(palette.body(1)));
    assert!(teal > 10 && olive > 10, "teal {teal}, olive {olive} pixels");
}
