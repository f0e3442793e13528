//! The environment's outputs, through the real renderer and the
//! run a user's command takes: a frame over a ground shows the floor under
//! the drone and its shadow; a failed rotor is drawn red where its hub is;
//! the CSV has the environment's columns only where their part is on, with
//! the samples' values; the environment's figures exist and decode.

use crate::common;

use std::path::Path;

use nalgebra::Vector3;
use quadframe::output::csv::{COLUMNS, EnvironmentColumns};
use quadframe::output::plots::{ENVIRONMENT_FIGURES, PlotSize};
use quadframe::pipeline::{FrameSelection, Outputs, RunOptions, run, world_extent};
use quadframe::render::content::{dress_stage, frame_content};
use quadframe::render::{Frame, RenderOptions, SceneContent, Stage, Trace, View};
use quadframe::scenario::Scenario;
use quadframe::sim::environment::{
    Environment, EnvironmentSample, Ground, Wind, contact::GroundContact, failure::RotorHealth,
    wind::MeanWind,
};
use quadframe::sim::{Simulation, WorldSample, WorldSimulation};

/// The hover, moved off the inertial axes (so that no axis crosses the
/// shadow), with `environment`.
fn hover(environment: Environment) -> Scenario {
    let mut scenario = Scenario::load("hover").unwrap();
    scenario.world.vehicles[0].initial.position = Vector3::new(0.6, -0.4, -1.0);
    scenario.world.timing.duration = 0.25;
    scenario.world.set_environment(0, environment);
    scenario
}

fn ground_at(height: f64) -> Option<Ground> {
    Some(Ground {
        height,
        contact: GroundContact::CRAZYFLIE,
    })
}

fn options(view: View) -> RenderOptions {
    RenderOptions {
        width: 480,
        height: 270,
        view,
        ..common::small()
    }
}

/// The first frame of `scenario` as the pipeline lays it out, with the
/// first vehicle's environment record set to `record` where given.
fn first_frame(
    scenario: &Scenario,
    view: View,
    record: Option<EnvironmentSample>,
) -> (Frame, Stage, SceneContent) {
    let mut renderer = common::renderer(&options(view));
    let (bounds, tension) = world_extent(scenario);
    let mut stage = Stage::new(bounds, &scenario.spec().params, renderer.options());
    dress_stage(&mut stage, scenario, tension);
    let mut sample: WorldSample = WorldSimulation::new(&scenario.world)
        .next()
        .unwrap()
        .unwrap();
    if record.is_some() {
        sample.vehicles[0].environment = record;
    }
    let mut trace = Trace::new(16);
    quadframe::render::content::push_world(std::slice::from_mut(&mut trace), &sample);
    let content = frame_content(scenario, &sample, &trace);
    let frame = common::render_one(&mut renderer, &stage, &content);
    (frame, stage, content)
}

/// sRGB of `c` as the mesh shader shades a level face: two-sided Lambert,
/// 0.6 ambient, towards the light (0.3, 0.5, -1).
fn shaded_level(c: [u8; 3]) -> [u8; 3] {
    let light: Vector3<f64> = Vector3::new(0.3, 0.5, -1.0).normalize();
    let shade = 0.6 + 0.4 * light.z.abs();
    c.map(|v| {
        let v = f64::from(v) / 255.0;
        let lin = if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        } * shade;
        let s = if lin <= 0.0031308 {
            12.92 * lin
        } else {
            1.055 * lin.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    })
}

fn close(p: [u8; 4], c: [u8; 3], tolerance: i32) -> bool {
    (0..3).all(|i| (i32::from(p[i]) - i32::from(c[i])).abs() <= tolerance)
}

fn luma(p: [u8; 4]) -> i32 {
    (i32::from(p[0]) * 3 + i32::from(p[1]) * 6 + i32::from(p[2])) / 10
}

#[test]
fn a_frame_over_a_ground_shows_the_floor_under_the_drone_and_its_shadow() {
    let scenario = hover(Environment {
        ground: ground_at(0.5),
        ..Environment::default()
    });
    let (frame, stage, content) = first_frame(&scenario, View::Iso, None);
    common::save_for_inspection("environment-ground-iso", &frame);
    let camera = stage.camera_for(&content);
    let floor = shaded_level(stage.palette.ground);
    // A point of the floor beside the shadow, in the middle of a grid cell.
    let sp = stage.grid.spacing;
    let cell = |v: f64| ((v / sp).floor() + 0.5) * sp;
    let beside = Vector3::new(cell(0.6 + 0.5 * sp), cell(-0.4 + 0.5 * sp), 0.5);
    let (x, y, _) = camera.project(beside);
    let p = common::pixel(&frame, x as i64, y as i64).expect("the floor is in view");
    assert!(close(p, floor, 6), "floor {p:?}, expected {floor:?}");
    // The shadow, straight below the centre of mass: darker than the floor.
    let (x, y, _) = camera.project(Vector3::new(0.6, -0.4, 0.5));
    let p = common::pixel(&frame, x as i64, y as i64).expect("the shadow is in view");
    assert!(
        // (A soft shadow: three translucent discs, about 45 levels of
        // luma below the floor at their centre.)
        luma(p) + 30 < luma([floor[0], floor[1], floor[2], 255]),
        "shadow {p:?}"
    );
    // Without a ground the same place is background, and no shadow.
    let plain = hover(Environment::default());
    let (frame, stage, content) = first_frame(&plain, View::Iso, None);
    let (x, y, _) = stage
        .camera_for(&content)
        .project(Vector3::new(0.6, -0.4, 0.5));
    assert!(!common::any_near(&frame, x, y, 2, |p| close(p, floor, 6)));
}

#[test]
fn seen_from_the_front_the_ground_is_a_filled_band_with_the_shadow_on_its_line() {
    let scenario = hover(Environment {
        ground: ground_at(0.5),
        ..Environment::default()
    });
    let (frame, stage, content) = first_frame(&scenario, View::Front, None);
    common::save_for_inspection("environment-ground-front", &frame);
    let camera = stage.camera_for(&content);
    let shadow = stage.palette.shadow;
    let (x, y, _) = camera.project(Vector3::new(0.6, -0.4, 0.5));
    assert!(
        common::any_near(&frame, x, y, 2, |p| close(p, shadow, 40)),
        "no shadow bar at ({x:.0}, {y:.0})"
    );
    // Below the ground's line, away from the bar, in a grid cell: the
    // band, in the floor's colour.
    let sp = stage.grid.spacing;
    let cell = |v: f64| ((v / sp).floor() + 0.5) * sp;
    // (One cell away: the ground's band is clipped with the grid to the
    // framed extent and a cell.)
    let below = Vector3::new(0.6, cell(-0.4 + 1.0 * sp), cell(0.5 + 1.5 * sp));
    let (x, y, _) = camera.project(below);
    let p = common::pixel(&frame, x as i64, y as i64).expect("below the ground is in view");
    let floor = shaded_level(stage.palette.ground);
    assert!(close(p, floor, 6), "band {p:?}, floor {floor:?}");
}

/// The failure colour on the light background: black, darker than the
/// frame's arms (45, 45, 50).
fn failed_red(p: [u8; 4]) -> bool {
    p[0] < 25 && p[1] < 25 && p[2] < 25
}

#[test]
fn a_failed_rotor_is_drawn_red_where_its_hub_is() {
    let scenario = hover(Environment {
        health: Some(RotorHealth::rotor_lost_at(2, 0.0).unwrap()),
        ..Environment::default()
    });
    let record = EnvironmentSample {
        efficiency: [1.0, 0.0, 1.0, 1.0],
        ..EnvironmentSample::CALM
    };
    let (frame, stage, content) = first_frame(&scenario, View::Iso, Some(record));
    common::save_for_inspection("environment-rotor-out", &frame);
    let camera = stage.camera_for(&content);
    let pose = &content.poses[0];
    assert_eq!(pose.efficiency, [1.0, 0.0, 1.0, 1.0]);
    let hub = |i: usize| {
        let p = pose.position + pose.rotation * (stage.rotors.positions[i] * stage.drone_scale);
        camera.project(p)
    };
    let (x, y, _) = hub(1);
    assert!(
        common::any_near(&frame, x, y, 2, failed_red),
        "rotor 2 not crossed in the failure colour"
    );
    for i in [0, 2, 3] {
        let (x, y, _) = hub(i);
        assert!(
            !common::any_near(&frame, x, y, 2, failed_red),
            "rotor {} red",
            i + 1
        );
    }
    // The caption's key says so.
    assert!(
        stage
            .environment_legend
            .iter()
            .any(|l| l.contains("crossed out: failed"))
    );
}

#[test]
fn a_frame_in_wind_has_its_arrow_at_the_drone_and_its_speed() {
    let scenario = hover(Environment {
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(3.0, 1.0, 0.0)),
            turbulence: None,
        }),
        ..Environment::default()
    });
    let record = EnvironmentSample {
        wind: Vector3::new(3.0, 1.0, 0.0),
        ..EnvironmentSample::CALM
    };
    let (frame, stage, content) = first_frame(&scenario, View::Iso, Some(record));
    assert_eq!(content.wind, Some(Vector3::new(3.0, 1.0, 0.0)));
    common::save_for_inspection("environment-wind", &frame);
    // The annotation colour (navy, 20, 20, 140), shaded on the cone or
    // anti-aliased: blue well above red and green, both dark.
    assert_eq!(stage.palette.annotation, [20, 20, 140]);
    let navy = |p: [u8; 4]| {
        let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
        r < 90 && g < 90 && b > r + 60 && b > g + 60
    };
    // Pixels of the annotation colour (the arrow and the words), all of
    // them upwind of the drone and near it, and none without wind.
    let camera = stage.camera_for(&content);
    let drone = content.poses[0].position;
    let (dx, dy, _) = camera.project(drone);
    let (ux, uy, _) = camera.project(drone - Vector3::new(3.0, 1.0, 0.0).normalize());
    let marks = |frame: &Frame| {
        let (w, h) = (i64::from(frame.width), i64::from(frame.height));
        (0..w)
            .flat_map(|x| (0..h).map(move |y| (x, y)))
            .filter(|&(x, y)| common::pixel(frame, x, y).is_some_and(navy))
            .collect::<Vec<_>>()
    };
    let windy = marks(&frame);
    assert!(windy.len() > 12, "{}", windy.len());
    // On the upwind side of the drone, on screen, for the most part.
    let upwind = windy
        .iter()
        .filter(|&&(x, y)| (x as f64 - dx) * (ux - dx) + (y as f64 - dy) * (uy - dy) > 0.0)
        .count();
    assert!(
        upwind * 10 >= windy.len() * 9,
        "{upwind} of {}",
        windy.len()
    );
    let (calm, _, _) = first_frame(&hover(Environment::default()), View::Iso, None);
    assert_eq!(marks(&calm).len(), 0);
}

fn run_options(dir: &Path) -> RunOptions {
    RunOptions {
        outputs: Outputs {
            csv: Some(dir.join("run.csv")),
            plots: Some((
                dir.join("figs"),
                PlotSize {
                    width: 480,
                    height: 320,
                    ..PlotSize::DEFAULT
                },
            )),
            ..Outputs::default()
        },
        selection: FrameSelection::default(),
        render: RenderOptions::default(),
        workers: 1,
        verbose: false,
    }
}

#[test]
fn the_csv_has_the_environment_s_columns_only_where_on_with_the_samples_values() {
    let full = Environment {
        ground: ground_at(0.5),
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(2.0, 0.0, 0.0)),
            turbulence: None,
        }),
        health: Some(RotorHealth::rotor_lost_at(2, 0.1).unwrap()),
        ..Environment::default()
    };
    for environment in [Environment::default(), full] {
        let dir = tempfile::tempdir().unwrap();
        let scenario = hover(environment.clone());
        run(&scenario, &run_options(dir.path())).unwrap();
        let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
        let records: Vec<csv::StringRecord> = csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes())
            .records()
            .map(Result::unwrap)
            .collect();
        let columns = EnvironmentColumns::of(&environment);
        let header: Vec<&str> = records[0].iter().collect();
        assert_eq!(&header[..COLUMNS.len()], COLUMNS);
        assert_eq!(&header[COLUMNS.len()..], columns.names());
        let samples: Vec<_> = Simulation::new(&scenario.spec())
            .map(Result::unwrap)
            .collect();
        assert_eq!(records.len(), 1 + samples.len());
        for (row, sample) in records[1..].iter().zip(&samples) {
            let tail: Vec<String> = row.iter().skip(COLUMNS.len()).map(String::from).collect();
            assert_eq!(
                tail,
                columns.fields(sample.environment.as_ref()),
                "t = {}",
                sample.t
            );
        }
    }
}

#[test]
fn the_environment_s_figures_exist_and_decode_where_their_parts_are_on() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = hover(Environment {
        ground: ground_at(0.5),
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(2.0, 0.0, 0.0)),
            turbulence: None,
        }),
        health: Some(RotorHealth::rotor_lost_at(2, 0.1).unwrap()),
        ..Environment::default()
    });
    run(&scenario, &run_options(dir.path())).unwrap();
    for stem in ENVIRONMENT_FIGURES {
        let png = dir.path().join("figs").join(format!("{stem}.png"));
        let image = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert_eq!((image.width(), image.height()), (480, 320));
        let svg = std::fs::read_to_string(dir.path().join("figs").join(format!("{stem}.svg")));
        assert!(svg.unwrap().contains("<svg"), "{stem}.svg");
    }
    // Off: none of them.
    let dir = tempfile::tempdir().unwrap();
    run(&hover(Environment::default()), &run_options(dir.path())).unwrap();
    for stem in ENVIRONMENT_FIGURES {
        assert!(!dir.path().join("figs").join(format!("{stem}.png")).exists());
    }
}

#[test]
fn the_still_over_a_ground_draws_the_floor_and_a_shadow_under_every_pose() {
    use quadframe::still::{StillOptions, layout};
    let scenario = hover(Environment {
        ground: ground_at(0.5),
        health: Some(RotorHealth::rotor_lost_at(2, 0.1).unwrap()),
        ..Environment::default()
    });
    let dir = tempfile::tempdir().unwrap();
    let options = StillOptions {
        path: dir.path().join("still.png"),
        render: RenderOptions {
            width: 1200,
            height: 800,
            ..options(View::Iso)
        },
        count: 4,
        verbose: false,
    };
    let still = layout(&scenario, &options).unwrap();
    assert_eq!(still.stage.ground.as_ref().map(|g| g.height), Some(0.5));
    // The caption's key says what the ground and the lost rotor are.
    let legend = vec![still.stage.caption("", &still.content)];
    assert!(
        legend.iter().any(|l| l.contains("ground at z = 0.5 m")),
        "{legend:?}"
    );
    assert!(
        legend.iter().any(|l| l.contains("crossed out: failed")),
        "{legend:?}"
    );
    // Rotor 2 is lost from 0.1 s: healthy at the first pose, lost after.
    let poses = &still.content.poses;
    assert_eq!(poses[0].efficiency, [1.0; 4]);
    assert_eq!(poses.last().unwrap().efficiency, [1.0, 0.0, 1.0, 1.0]);
    let mut renderer = common::renderer(&options.render);
    let frame = common::render_one(&mut renderer, &still.stage, &still.content);
    common::save_for_inspection("environment-still", &frame);
    let camera = still.stage.camera_for(&still.content);
    let floor = shaded_level(still.stage.palette.ground);
    for pose in poses {
        let spot = Vector3::new(pose.position.x, pose.position.y, 0.5);
        let (x, y, _) = camera.project(spot);
        let p = common::pixel(&frame, x as i64, y as i64).expect("the shadow is in view");
        assert!(
            luma(p) + 30 < luma([floor[0], floor[1], floor[2], 255]),
            "shadow {p:?}"
        );
    }
}
