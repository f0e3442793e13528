//! The still of a world: several drones' poses and paths in their
//! colours and names; a drone in place with its swinging load and cable
//! moved apart in time with it (the load's samples built by hand until
//! the coupled rig steps loads).

mod common;

use nalgebra::Vector3;
use quadframe::render::{Frame, RenderOptions};
use quadframe::scenario::Scenario;
use quadframe::sim::world::Vehicle;

fn options() -> RenderOptions {
    RenderOptions {
        width: 640,
        height: 360,
        ..common::small()
    }
}

/// The hover vehicle, once per (name, start, velocity), flying 1 s.
fn drones(bodies: &[(&str, Vector3<f64>, Vector3<f64>)]) -> Scenario {
    let mut scenario = Scenario::load("hover").unwrap();
    (scenario.world.timing.duration, scenario.world.timing.fps) = (1.0, 30);
    let run = scenario.spec();
    scenario.world.vehicles = bodies
        .iter()
        .map(|&(name, position, velocity)| {
            let mut vehicle = Vehicle::new(name, &run);
            vehicle.initial.position = position;
            vehicle.initial.velocity = velocity;
            vehicle
        })
        .collect();
    scenario
}

/// Within 40 of `want` (sRGB) in every channel.
fn near(p: [u8; 4], want: [u8; 3]) -> bool {
    (0..3).all(|c| p[c].abs_diff(want[c]) <= 40)
}

fn inside(frame: &Frame, (x, y): (f64, f64)) -> bool {
    (0.0..f64::from(frame.width)).contains(&x) && (0.0..f64::from(frame.height)).contains(&y)
}

#[test]
fn the_still_of_several_drones_draws_every_pose_and_path_and_names_them() {
    let mut renderer = common::renderer(&options());
    let scenario = drones(&[
        (
            "alpha",
            Vector3::new(0.0, 0.0, -1.0),
            Vector3::new(1.5, 0.0, 0.0),
        ),
        (
            "bravo",
            Vector3::new(0.0, 2.0, -1.0),
            Vector3::new(1.5, 0.0, -0.5),
        ),
    ]);
    let dir = tempfile::tempdir().unwrap();
    let options = quadframe::still::StillOptions {
        path: dir.path().join("still.png"),
        render: options(),
        count: 4,
        verbose: false,
    };
    let still = quadframe::still::layout(&scenario, &options).unwrap();
    let content = &still.content;
    // Four poses of each drone; the second's in its colour, its last named.
    assert_eq!(content.poses.len(), 8);
    assert!(content.poses[4..].iter().all(|p| p.colour == Some(1)));
    assert_eq!(content.poses[7].label.as_deref(), Some("bravo"));
    assert!(
        content.poses[3]
            .label
            .as_deref()
            .is_some_and(|l| l.starts_with("alpha, t = 1"))
    );
    assert_eq!(content.traces.len(), 1);
    let frame = common::render_one(&mut renderer, &still.stage, content);
    let saved = || common::save_for_inspection("world-still", &frame);
    let camera = still.stage.camera_for(content);
    for (i, pose) in content.poses.iter().enumerate() {
        let (x, y, _) = camera.project(pose.position);
        assert!(inside(&frame, (x, y)), "pose {i} out of the picture");
    }
    // Each path in its colour, between the poses.
    let palette = still.stage.palette;
    for (path, colour) in [
        (&content.trace, palette.body(0)),
        (&content.traces[0].points, palette.body(1)),
    ] {
        // Halfway between the first two poses, clear of their triads.
        let point = path[path.len() / 6];
        let (x, y, _) = camera.project(point.position);
        assert!(
            common::any_near(&frame, x, y, 2, |p| near(p, colour)),
            "no path in {colour:?} at ({x:.0}, {y:.0}); frame in {}",
            saved().display()
        );
    }
    let legend = still
        .stage
        .legend_lines
        .clone()
        .unwrap_or_default()
        .join(" ");
    assert!(legend.contains("purple alpha, olive bravo"), "{legend}");
}

#[test]
fn the_still_of_a_drone_in_place_moves_its_swinging_load_and_cable_apart_with_it() {
    use quadframe::render::CableMark;
    use quadframe::render::still::{PoseSample, StillInput, StillLoad, StillWorld, layout};
    let mut renderer = common::renderer(&options());
    let params = quadframe::sim::VehicleParams::default();
    let drone = Vector3::new(0.0, 0.0, -1.0);
    let times = [0.0, 0.4, 0.8, 1.2];
    // A pendulum 0.5 m long swinging 10 degrees either side below it.
    let load_at = |t: f64| {
        let phi = 10f64.to_radians() * (std::f64::consts::TAU * t / 1.2).cos();
        drone + Vector3::new(0.5 * phi.sin(), 0.0, 0.5 * phi.cos())
    };
    let poses: Vec<PoseSample> = times
        .iter()
        .map(|&t| PoseSample {
            t,
            position: drone,
            rotation: nalgebra::Matrix3::identity(),
            desired_rotation: None,
            saturated: [false; 4],
            angular_velocity: None,
            thrust: None,
        })
        .collect();
    let path: Vec<_> = (0..=120)
        .map(|k| quadframe::render::TracePoint {
            t: f64::from(k) / 100.0,
            position: drone,
        })
        .collect();
    let load_path: Vec<_> = path
        .iter()
        .map(|p| quadframe::render::TracePoint {
            t: p.t,
            position: load_at(p.t),
        })
        .collect();
    let world = StillWorld {
        names: vec!["alpha".into(), "load".into()],
        vehicles: Vec::new(),
        loads: vec![StillLoad {
            radius: 0.03,
            positions: times.iter().map(|&t| load_at(t)).collect(),
            path: load_path,
        }],
        cables: times
            .iter()
            .map(|&t| {
                vec![CableMark {
                    from: drone,
                    to: load_at(t),
                    length: 0.5,
                    tension: 0.1,
                    taut: true,
                    just_taut: false,
                }]
            })
            .collect(),
        tension_max: Some(0.2),
        references: Vec::new(),
    };
    let input = StillInput {
        name: "slung",
        description: "",
        integrator: "rkmk4",
        step: 0.001,
        params: &params,
        initial_position: drone,
        poses: &poses,
        path: &path,
        reference: &[],
        world: &world,
    };
    let still = layout(&input, &options()).unwrap();
    let spread = still
        .spread
        .expect("the drone stays in place: poses side by side");
    let content = &still.content;
    assert_eq!(content.loads.len(), 4);
    assert_eq!(content.cables.len(), 4);
    assert_eq!(still.stage.tension_max, Some(0.2));
    let frame = common::render_one(&mut renderer, &still.stage, content);
    let saved = || common::save_for_inspection("world-still-slung", &frame);
    let camera = still.stage.camera_for(content);
    let palette = still.stage.palette;
    for (k, &t) in times.iter().enumerate() {
        // Moved apart as the drone was, the cable still joining the two.
        let load = spread.apply(load_at(t), t);
        assert!((content.loads[k].position - load).norm() < 1e-12);
        assert!((content.cables[k].from - content.poses[k].position).norm() < 1e-12);
        assert!((content.cables[k].to - load).norm() < 1e-12);
        let (x, y, _) = camera.project(load);
        assert!(inside(&frame, (x, y)));
        let (r, g, b) = (0, 1, 2);
        let olive = |p: [u8; 4]| p[g] > p[r] && p[r] > p[b] + 40;
        assert!(
            common::any_near(&frame, x, y, 1, olive),
            "no load at ({x:.0}, {y:.0}); frame in {}",
            saved().display()
        );
        let mid = camera.project(content.cables[k].from * 0.25 + load * 0.75);
        let want = palette.tension_colour(0.5);
        assert!(
            common::any_near(&frame, mid.0, mid.1, 1, |p| near(p, want)),
            "no cable at ({:.0}, {:.0}); frame in {}",
            mid.0,
            mid.1,
            saved().display()
        );
    }
}
