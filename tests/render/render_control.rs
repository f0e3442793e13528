//! The marks of a closed-loop run, through the real renderer: the
//! reference path in its own colour where the path is and nowhere else,
//! the desired attitude as a ghost triad, saturated rotors in the
//! warning colour; and the run's reference path and camera bounds.

use crate::common;

use std::f64::consts::{PI, TAU};

use nalgebra::{Matrix3, Rotation3, Vector3};
use quadframe::pipeline::trajectory_bounds;
use quadframe::render::content::{REFERENCE_POINTS, reference_path};
use quadframe::render::{
    Bounds, Frame, PoseMark, RenderOptions, SceneContent, Stage, TracePoint, View,
};
use quadframe::scenario::Scenario;
use quadframe::sim::VehicleParams;
use quadframe::sim::control::{ClosedLoop, Reference, YawLaw};

fn options(view: View) -> RenderOptions {
    RenderOptions {
        width: 480,
        height: 270,
        view,
        ..common::small()
    }
}

/// The reference colour (dark grey, 85, 85, 85, full or anti-aliased
/// against its light halo; the grid's axis line, 161, is lighter).
fn magenta(p: [u8; 4]) -> bool {
    let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
    (60..=150).contains(&r) && (r - g).abs() <= 6 && (g - b).abs() <= 6
}

/// The warning colour at full strength (a saturated rotor's rim and
/// hatching, Okabe-Ito yellow 240, 228, 66): not a CW rotor's orange
/// (230, 159, 0) nor its translucent disc.
fn warning(p: [u8; 4]) -> bool {
    p[0] > 220 && p[1] > 205 && p[2] < 120
}

fn count(frame: &Frame, test: impl Fn([u8; 4]) -> bool) -> usize {
    frame
        .rgba
        .chunks_exact(4)
        .filter(|p| test([p[0], p[1], p[2], p[3]]))
        .count()
}

fn circle(n: usize) -> Vec<TracePoint> {
    (0..n)
        .map(|k| {
            let a = k as f64 / (n - 1) as f64 * TAU;
            TracePoint {
                t: a,
                position: Vector3::new(2.0 + a.cos(), a.sin(), -1.0),
            }
        })
        .collect()
}

#[test]
fn a_reference_path_shows_in_its_colour_where_the_path_is_and_nowhere_else() {
    let mut renderer = common::renderer(&options(View::Top));
    let path = circle(2000);
    let bounds = Bounds::point(path[0].position).including(path.iter().map(|p| p.position));
    let stage = Stage::new(bounds, &VehicleParams::default(), renderer.options());
    let content = SceneContent {
        reference: path.clone().into(),
        ..Default::default()
    };
    let frame = common::render_one(&mut renderer, &stage, &content);
    let camera = stage.camera_for(&content);
    let projected: Vec<(f64, f64)> = path
        .iter()
        .map(|p| {
            let (x, y, _) = camera.project(p.position);
            (x, y)
        })
        .collect();
    let saved = || {
        common::save_for_inspection("reference-path", &frame)
            .display()
            .to_string()
    };
    // Dashed: about half the path's points lie on a dash, not all.
    let on = projected
        .iter()
        .filter(|(x, y)| common::any_near(&frame, *x, *y, 0, magenta))
        .count();
    assert!(
        (800..1700).contains(&on),
        "{on} of 2000 path points on a dash; frame in {}",
        saved()
    );
    // Nowhere else: every pixel of the colour lies within 3 px of the
    // path, above the legend (whose grey text anti-aliases through it).
    let legend = stage.framing_for(&content).legend;
    let mut n = 0;
    for (i, p) in frame.rgba.chunks_exact(4).enumerate() {
        let (x, y) = ((i % 480) as f64 + 0.5, (i / 480) as f64 + 0.5);
        let in_legend =
            (legend[0]..=legend[2]).contains(&x) && (legend[1]..=legend[3]).contains(&y);
        if !in_legend && magenta([p[0], p[1], p[2], p[3]]) {
            let near = projected
                .iter()
                .any(|(px, py)| (px - x).hypot(py - y) < 3.0);
            assert!(
                near,
                "reference colour at ({x}, {y}), off the path; frame in {}",
                saved()
            );
            n += 1;
        }
    }
    assert!(n > 90, "{n} pixels of the reference colour");
    // And without a reference path, none of it at all.
    // (Outside the legend panel, whose grey text anti-aliases through
    // the reference's colour.)
    let empty = SceneContent::default();
    let plain = common::render_one(&mut renderer, &stage, &empty);
    let legend = stage.framing_for(&empty).legend;
    let outside_legend = |f: &quadframe::render::Frame| {
        f.rgba
            .chunks_exact(4)
            .enumerate()
            .filter(|(i, p)| {
                let (x, y) = ((i % 480) as f64 + 0.5, (i / 480) as f64 + 0.5);
                let inside =
                    (legend[0]..=legend[2]).contains(&x) && (legend[1]..=legend[3]).contains(&y);
                !inside && magenta([p[0], p[1], p[2], p[3]])
            })
            .count()
    };
    assert_eq!(outside_legend(&plain), 0);
}

#[test]
fn a_desired_rotation_unlike_the_pose_shows_a_ghost_triad() {
    let mut renderer = common::renderer(&options(View::Iso));
    let position = Vector3::new(0.6, 0.4, -0.5);
    let bounds = Bounds::point(Vector3::zeros()).including([position]);
    let stage = Stage::new(bounds, &VehicleParams::default(), renderer.options());
    // Rd turned half a turn about b1: its b2 and b3 point opposite to the
    // pose's, where nothing else is drawn.
    let desired: Matrix3<f64> = Rotation3::from_axis_angle(&Vector3::x_axis(), PI).into_inner();
    let pose = PoseMark::new(position, Matrix3::identity(), 1.0);
    let ghost = SceneContent {
        poses: vec![PoseMark {
            desired_rotation: Some(desired),
            ..pose.clone()
        }],
        ..Default::default()
    };
    let plain = SceneContent {
        poses: vec![pose.clone()],
        ..Default::default()
    };
    let with = common::render_one(&mut renderer, &stage, &ghost);
    let without = common::render_one(&mut renderer, &stage, &plain);
    let camera = stage.camera_for(&ghost);
    for axis in [1, 2] {
        // A point in the ghost arrow's head, a little short of its tip.
        let at = position + desired.column(axis) * (0.9 * stage.body_axis_length);
        let (x, y, _) = camera.project(at);
        let tinted = |p: [u8; 4]| {
            let c = p.map(i32::from);
            let others = [c[(axis + 1) % 3], c[(axis + 2) % 3]];
            others.iter().all(|&o| c[axis] > o + 12)
        };
        assert!(
            common::any_near(&with, x, y, 2, tinted),
            "no ghost b{} near ({x:.1}, {y:.1}); frame in {}",
            axis + 1,
            common::save_for_inspection("ghost-triad", &with).display()
        );
        assert!(!common::any_near(&without, x, y, 2, tinted));
    }
}

#[test]
fn a_saturated_rotor_carries_the_warning_colour_and_the_others_do_not() {
    let mut renderer = common::renderer(&options(View::Top));
    let position = Vector3::new(0.0, 0.0, -0.5);
    let bounds = Bounds::point(position);
    let stage = Stage::new(bounds, &VehicleParams::default(), renderer.options());
    let arm = stage.rotors.positions[0].norm();
    for saturated in 0..4 {
        let mut flags = [false; 4];
        flags[saturated] = true;
        let content = SceneContent {
            poses: vec![PoseMark {
                saturated: flags,
                ..PoseMark::new(position, Matrix3::identity(), 1.0)
            }],
            ..Default::default()
        };
        let frame = common::render_one(&mut renderer, &stage, &content);
        let camera = stage.camera_for(&content);
        let (cx, cy, _) = camera.project(position);
        let scale = stage.drone_scale;
        for (i, p) in stage.rotors.positions.iter().enumerate() {
            let (x, y, _) = camera.project(position + p * scale);
            // The rim's radius on screen, and its pixels within 3 px of it.
            let (rx, ry, _) = camera.project(position + (p + Vector3::x() * 0.55 * arm) * scale);
            let radius = (rx - x).hypot(ry - y) + 3.0;
            let mut n = 0;
            for dy in -(radius as i64)..=radius as i64 {
                for dx in -(radius as i64)..=radius as i64 {
                    let (px, py) = (x + dx as f64, y + dy as f64);
                    // Leave out the hub side, where the triad starts.
                    if (px - cx).hypot(py - cy) < 0.5 * (x - cx).hypot(y - cy) {
                        continue;
                    }
                    if (dx * dx + dy * dy) as f64 <= radius * radius
                        && common::pixel(&frame, px as i64, py as i64).is_some_and(warning)
                    {
                        n += 1;
                    }
                }
            }
            let name = format!("saturated-rotor-{}", saturated + 1);
            if i == saturated {
                assert!(
                    n > 20,
                    "rotor {}: {n} warning pixels; frame in {}",
                    i + 1,
                    common::save_for_inspection(&name, &frame).display()
                );
            } else {
                assert_eq!(
                    n,
                    0,
                    "rotor {} not saturated but in the warning colour; frame in {}",
                    i + 1,
                    common::save_for_inspection(&name, &frame).display()
                );
            }
        }
    }
    // Open loop: no warning colour anywhere.
    let content = SceneContent {
        poses: vec![PoseMark::new(position, Matrix3::identity(), 1.0)],
        ..Default::default()
    };
    let frame = common::render_one(&mut renderer, &stage, &content);
    assert_eq!(count(&frame, warning), 0);
}

fn closed_loop(reference: Reference) -> ClosedLoop {
    ClosedLoop::with_defaults(&VehicleParams::default(), reference)
}

#[test]
fn the_reference_path_is_bounded_sampled_over_the_run_and_framed() {
    let mut scenario = Scenario::load("hover").unwrap();
    assert!(reference_path(&scenario.spec()).is_empty());
    let circle = Reference::Circle {
        centre: [3.0, 0.0],
        radius: 1.5,
        period: 4.0,
        z: -2.0,
        yaw: YawLaw::Fixed(0.0),
    };
    scenario.world.vehicles[0].controller = Some(closed_loop(circle.clone()));
    scenario.world.timing.duration = 4.0;
    scenario.world.timing.fps = 60;
    // At fps where the run has fewer samples than the bound.
    let path = reference_path(&scenario.spec());
    assert_eq!(path.len() as u64, scenario.spec().sample_count());
    assert_eq!(path[60].t, 1.0);
    assert!((path[60].position - circle.at(1.0).position).norm() < 1e-15);
    // A long run of a closed path: one lap, drawn once.
    scenario.world.timing.duration = 1000.0;
    let path = reference_path(&scenario.spec());
    assert_eq!(path.len(), 241);
    assert_eq!(path.last().map(|p| p.t), Some(4.0));
    // A long run of an open one: at most the bound, over the whole run.
    let far = Reference::Setpoint {
        position: Vector3::new(9.0, 0.0, -1.0),
        yaw: 0.0,
    };
    scenario.world.vehicles[0].controller = Some(closed_loop(far));
    let path = reference_path(&scenario.spec());
    assert_eq!(path.len(), REFERENCE_POINTS);
    assert_eq!(path.last().map(|p| p.t), Some(1000.0));
    scenario.world.vehicles[0].controller = Some(closed_loop(circle.clone()));
    // The camera's box holds the reference though the vehicle's path may not.
    scenario.world.timing.duration = 4.0;
    let bounds = trajectory_bounds(&scenario);
    for p in reference_path(&scenario.spec()).iter() {
        assert!(
            (0..3).all(|i| bounds.min[i] - 1e-12 <= p.position[i]
                && p.position[i] <= bounds.max[i] + 1e-12)
        );
    }
}

/// The `circle`-like run the pipeline tests fly: the hover vehicle on a
/// 1 m circle at 1 m height, started on it at its speed.
fn circle_run() -> Scenario {
    let mut scenario = Scenario::load("hover").unwrap();
    let circle = Reference::Circle {
        centre: [0.0, 0.0],
        radius: 1.0,
        period: 4.0,
        z: -1.0,
        yaw: YawLaw::Fixed(0.0),
    };
    scenario.name = "circle-test".into();
    scenario.world.vehicles[0].initial.position = circle.at(0.0).position;
    scenario.world.vehicles[0].initial.velocity = circle.at(0.0).velocity;
    scenario.world.vehicles[0].controller = Some(closed_loop(circle));
    scenario.world.timing.duration = 2.0;
    scenario.world.timing.fps = 30;
    scenario
}

#[test]
fn closed_loop_frames_carry_the_reference_the_desired_frame_and_the_rotor_limits() {
    let scenario = circle_run();
    let reference = reference_path(&scenario.spec());
    assert_eq!(reference.len() as u64, scenario.spec().sample_count());
    let mut trace = quadframe::render::Trace::new(64);
    let mut checked = 0;
    for sample in quadframe::sim::WorldSimulation::new(&scenario.world) {
        let sample = sample.unwrap();
        trace.push(TracePoint {
            t: sample.t,
            position: sample.first().state.position,
        });
        let control = sample.first().control.expect("a controller flies the run");
        let content =
            quadframe::render::content::frame_content_with(&scenario, &sample, &trace, &reference);
        let pose = &content.poses[0];
        assert_eq!(pose.desired_rotation, Some(control.desired_rotation));
        assert_eq!(pose.saturated, control.saturated);
        assert!(std::sync::Arc::ptr_eq(&content.reference, &reference));
        checked += 1;
    }
    assert_eq!(checked, 61);
}

#[test]
fn closed_loop_frames_through_the_pipeline_show_the_reference_open_loop_ones_do_not() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let magenta_in_last_frame = |scenario: &Scenario, name: &str| {
        let out = dir.path().join(name);
        let options = quadframe::pipeline::RunOptions {
            outputs: quadframe::pipeline::Outputs {
                frames: Some(out.clone()),
                ..Default::default()
            },
            selection: quadframe::pipeline::FrameSelection::default(),
            render: options(View::Iso),
            workers: 1,
            verbose: false,
        };
        let report = quadframe::pipeline::run(scenario, &options).unwrap();
        assert_eq!(report.frames, scenario.spec().sample_count());
        let mut files = common::frame_files(&out);
        files.retain(|f| f.ends_with(".png"));
        let last = image::open(out.join(files.last().unwrap()))
            .unwrap()
            .to_rgba8();
        let n = last.pixels().filter(|p| magenta(p.0)).count();
        let saved = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("render-images")
            .join(format!("pipeline-{name}.png"));
        let _ = std::fs::create_dir_all(saved.parent().unwrap());
        let _ = last.save(&saved);
        (n, saved)
    };
    let (closed, saved) = magenta_in_last_frame(&circle_run(), "closed");
    assert!(
        closed > 60,
        "{closed} reference pixels; frame in {}",
        saved.display()
    );
    let mut open = circle_run();
    open.world.vehicles[0].controller = None;
    let (open, saved) = magenta_in_last_frame(&open, "open");
    // Open loop: only the grey that text and the drone's edges
    // anti-alias through, far less.
    assert!(
        closed > open + 60,
        "{closed} against {open}; frame in {}",
        saved.display()
    );
}

#[test]
fn a_spline_reference_path_passes_through_its_knots() {
    use quadframe::sim::control::{Knot, Spline};
    let knot = |t: f64, north: f64, east: f64| Knot {
        t,
        position: Vector3::new(north, east, -1.0),
        yaw: 0.0,
    };
    // Knots off the 60 fps sample grid, one after the run's end.
    let knots = [
        knot(0.0, 0.0, 0.0),
        knot(0.5071, 1.0, 0.0),
        knot(1.2113, 1.0, 1.0),
        knot(9.0, 0.0, 1.0),
    ];
    let mut scenario = Scenario::load("hover").unwrap();
    scenario.world.timing.duration = 2.0;
    scenario.world.timing.fps = 60;
    let spline = Spline::through(&knots).unwrap();
    scenario.world.vehicles[0].controller = Some(closed_loop(Reference::Spline(spline)));
    let path = reference_path(&scenario.spec());
    assert_eq!(path.len() as u64, scenario.spec().sample_count() + 2);
    assert!(path.windows(2).all(|w| w[0].t < w[1].t));
    for k in &knots[1..3] {
        let at = path.iter().find(|p| p.t == k.t).expect("the knot's time");
        assert!((at.position - k.position).norm() < 1e-12);
    }
}
