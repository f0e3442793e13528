//! `--still` through the real binary: the picture it writes, where its
//! marks are, and its errors.

use crate::common;

use common::{names, run_in_temp as quadframe, stderr};

use std::path::Path;

use clap::Parser;
use quadframe::cli::Args;
use quadframe::render::Frame;
use quadframe::scenario::Scenario;
use quadframe::still::Still;

/// Run the binary with `flags` plus `--still PATH`, decode the still, and
/// lay it out again from the same flags through the library, so that the
/// test projects with the very stage and camera the binary used.
fn still(dir: &Path, flags: &[&str]) -> (Frame, Still) {
    let path = dir.join("figure.png");
    let mut args: Vec<&str> = flags.to_vec();
    args.extend(["--still", path.to_str().unwrap(), "-q"]);
    let out = quadframe(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let image = image::open(&path).expect("the still decodes").to_rgba8();
    let frame = Frame {
        index: 0,
        width: image.width(),
        height: image.height(),
        rgba: image.into_raw(),
    };
    let parsed = Args::try_parse_from(std::iter::once("quadframe").chain(args.iter().copied()))
        .expect("flags parse");
    let scenario = Scenario::load(parsed.source.scenario.as_deref().unwrap()).unwrap();
    let options = quadframe::cli::still_options(&parsed, &path);
    (
        frame,
        quadframe::still::layout(&scenario, &options).unwrap(),
    )
}

/// Body-axis colour (red, green or blue, shaded), as tests/render/render.rs uses.
fn body_colour(p: [u8; 4]) -> bool {
    let c = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
    (0..3).any(|axis| {
        let (main, others) = (c[axis], [c[(axis + 1) % 3], c[(axis + 2) % 3]]);
        main > 110 && others.iter().all(|&o| main > o + 60)
    })
}

/// The trace's reddish purple, as tests/render/render.rs finds it: red and blue
/// above green.
fn teal(p: [u8; 4]) -> bool {
    let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
    r > g + 25 && b > g + 10
}

/// Checks every still must pass: its size, not blank, the path under the
/// projected centre-of-mass positions, a triad at every pose.
fn check(name: &str, frame: &Frame, still: &Still, size: (u32, u32), poses: usize) {
    assert_eq!((frame.width, frame.height), size, "{name}");
    let inspect = || common::save_for_inspection(&format!("still-{name}"), frame);
    let bg = still.stage.palette.background;
    let drawn = frame
        .rgba
        .chunks_exact(4)
        .filter(|p| (0..3).any(|c| p[c].abs_diff(bg[c]) > 40))
        .count();
    assert!(drawn > frame.rgba.len() / 4 / 50, "{name}: nearly blank");
    let camera = still.stage.camera_for(&still.content);
    // The path: between the poses (where a triad may cover it), every
    // kept point has the trace colour within 2 pixels.
    let per_metre = 1.0 / camera.metres_per_pixel();
    let clear = 0.6 * still.stage.body_axis_length * per_metre;
    let centres: Vec<_> = still
        .content
        .poses
        .iter()
        .map(|p| camera.project(p.position))
        .collect();
    let mut checked = 0;
    for point in &still.content.trace {
        let (x, y, _) = camera.project(point.position);
        if centres.iter().any(|c| (c.0 - x).hypot(c.1 - y) < clear) {
            continue;
        }
        assert!(
            common::any_near(frame, x, y, 2, teal),
            "{name}: no path at t = {:.3} s, pixel ({x:.0}, {y:.0}); still in {}",
            point.t,
            inspect().display()
        );
        checked += 1;
    }
    assert!(checked > 10, "{name}: only {checked} path points checked");
    // The poses: as many as asked for, each with body-axis colours round
    // its projected centre of mass.
    assert_eq!(still.content.poses.len(), poses, "{name}");
    let reach = (0.6 * still.stage.body_axis_length * per_metre) as i64;
    for (pose, &(x, y, _)) in still.content.poses.iter().zip(&centres) {
        assert!(
            common::any_near(frame, x, y, reach.max(3), body_colour),
            "{name}: no body triad near ({x:.0}, {y:.0}) for the pose at {:?}; still in {}",
            pose.label,
            inspect().display()
        );
    }
}

#[test]
fn still_of_a_moving_run_has_its_size_the_path_and_every_pose() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let flags = [
        "-s",
        "tumble",
        "--view",
        "side",
        "--still-size",
        "600x400",
        "--still-count",
        "5",
    ];
    let (frame, still) = still(dir.path(), &flags);
    assert!(still.spread.is_none());
    check("tumble", &frame, &still, (600, 400), 5);
    // Only the still and its caption are left in the folder: no
    // temporary file.
    assert_eq!(names(dir.path()), ["figure.caption.txt", "figure.png"]);
}

#[test]
fn still_of_a_run_in_place_draws_the_poses_side_by_side() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let flags = ["-s", "yaw", "--still-size", "480x320", "--still-count", "4"];
    let (frame, still) = still(dir.path(), &flags);
    assert!(still.spread.is_some(), "yaw stays put: poses are spread");
    check("yaw", &frame, &still, (480, 320), 4);
}

#[test]
fn still_comes_with_csv_and_frames_from_one_command() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let (still, csv, frames) = (
        dir.path().join("s.png"),
        dir.path().join("t.csv"),
        dir.path().join("frames"),
    );
    let out = quadframe(&[
        "-s",
        "spin",
        "--duration",
        "0.1",
        "--size",
        "160x90",
        "--still-size",
        "300x200",
        "--still",
        still.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--frames",
        frames.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("still: wrote"), "{}", stderr(&out));
    let image = image::open(&still).unwrap();
    assert_eq!((image.width(), image.height()), (300, 200));
    assert!(csv.exists());
    assert!(frames.join("frame_000006.png").exists());
}

#[test]
fn bad_still_flags_exit_2_with_a_clear_message_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("s.png");
    let png = png.to_str().unwrap();
    let jpg = dir.path().join("s.jpg");
    for (flags, says) in [
        (vec!["--still", png, "--still-count", "0"], "from 1 to 64"),
        (vec!["--still", png, "--still-count", "65"], "from 1 to 64"),
        (
            vec!["--still", png, "--still-count", "many"],
            "from 1 to 64",
        ),
        (vec!["--still", jpg.to_str().unwrap()], "ending in .png"),
        (
            vec!["--still", png, "--still-size", "0x10"],
            "at least 1 pixel",
        ),
    ] {
        let mut args = vec!["-s", "hover"];
        args.extend(&flags);
        let out = quadframe(&args);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {}", stderr(&out));
        assert!(stderr(&out).contains(says), "{flags:?}: {}", stderr(&out));
        assert!(names(dir.path()).is_empty(), "{flags:?} left files");
    }
}

#[test]
fn a_still_too_large_for_the_adapter_exits_2_and_leaves_nothing() {
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("sub/s.png");
    let out = quadframe(&[
        "-s",
        "hover",
        "--still",
        png.to_str().unwrap(),
        "--still-size",
        "100000x100",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("texture limit"), "{}", stderr(&out));
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

#[test]
fn a_description_with_greek_letters_and_degrees_prints_them_not_question_marks() {
    // Symptom: "ω" or "°" in a description printed "?" in the still's title.
    // Cause: the GPU text atlas held printable ASCII only.
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let title = |description: &str| {
        let scenario = dir.path().join("s.toml");
        std::fs::write(
            &scenario,
            format!("name = \"s\"\ndescription = \"{description}\"\nduration = 0.2\n"),
        )
        .unwrap();
        let out = common::bin()
            .current_dir(dir.path())
            .args([
                "-s",
                "s.toml",
                "--still",
                "s.png",
                "--still-size",
                "640x360",
                // The description is in the full title only.
                "--title",
                "full",
                "-q",
            ])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        let image = image::open(dir.path().join("s.png")).unwrap().to_rgb8();
        // The title's rows: the top fifth of the picture.
        let rows = image.height() / 5;
        image.into_raw()[..(rows * 640 * 3) as usize].to_vec()
    };
    let greek = title("ω ω ω ° ° °");
    let question = title("? ? ? ? ? ?");
    let differing = greek
        .chunks_exact(3)
        .zip(question.chunks_exact(3))
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differing > 20,
        "only {differing} title pixels differ from question marks"
    );
}

#[test]
fn the_still_of_a_closed_loop_run_draws_its_reference_and_names_it() {
    use quadframe::sim::VehicleParams;

    use quadframe::sim::control::{ClosedLoop, Reference, YawLaw};
    common::require_adapter();
    let circle = Reference::Circle {
        centre: [0.0, 0.0],
        radius: 1.0,
        period: 4.0,
        z: -1.0,
        yaw: YawLaw::Fixed(0.0),
    };
    let mut scenario = Scenario::load("hover").unwrap();
    scenario.world.vehicles[0].initial.position = circle.at(0.0).position;
    scenario.world.vehicles[0].initial.velocity = circle.at(0.0).velocity;
    scenario.world.timing.duration = 3.0;
    scenario.world.vehicles[0].controller =
        Some(ClosedLoop::with_defaults(&VehicleParams::default(), circle));
    let dir = tempfile::tempdir().unwrap();
    // Dark grey, the reference's colour (85, 85, 85).
    let magenta = |p: &image::Rgb<u8>| {
        let [r, g, b] = p.0.map(i32::from);
        let grey = (60..=150).contains(&r) && (r - g).abs() <= 6 && (g - b).abs() <= 6;
        // or the flown trace's purple, which lies over it where it tracks.
        grey || (r > g + 25 && b > g + 10)
    };
    let drawn = |scenario: &Scenario, name: &str| {
        let options = quadframe::still::StillOptions {
            path: dir.path().join(name),
            render: quadframe::render::RenderOptions {
                width: 900,
                height: 600,
                ..Default::default()
            },
            count: 4,
            verbose: false,
        };
        quadframe::still::render_still(scenario, &options).unwrap();
        let still = quadframe::still::layout(scenario, &options).unwrap();
        let image = image::open(&options.path).unwrap().to_rgb8();
        (image, still)
    };
    let (image, still) = drawn(&scenario, "closed.png");
    // The legend names the reference; the caption's key names the
    // controller's desired frame each pose carries.
    let marks = still.stage.legend_marks.as_ref().unwrap();
    assert!(marks.contains(&quadframe::render::scene::Mark::Reference));
    let caption = still.stage.caption("", &still.content);
    assert!(caption.contains("desired attitude Rd"), "{caption}");
    assert_eq!(still.content.poses.len(), 4);
    assert!(
        still
            .content
            .poses
            .iter()
            .all(|p| p.desired_rotation.is_some() && p.saturated == [false; 4])
    );
    // Drawn: under the trace where the run tracks it, dashed elsewhere.
    let camera = still.stage.camera_for(&still.content);
    let points = &still.content.reference;
    assert!(points.len() > 100);
    let on = points
        .iter()
        .filter(|p| {
            let (x, y, _) = camera.project(p.position);
            image
                .get_pixel_checked(x as u32, y as u32)
                .is_some_and(magenta)
        })
        .count();
    assert!(
        on * 10 > points.len() * 3,
        "{on} of {} reference points drawn",
        points.len()
    );
    scenario.world.vehicles[0].controller = None;
    let (_, still) = drawn(&scenario, "open.png");
    assert!(still.content.reference.is_empty());
    let legend = still.stage.legend_lines.unwrap();
    assert!(
        !legend
            .iter()
            .any(|l| l.contains("reference") || l.contains("Rd"))
    );
    assert!(
        still
            .content
            .poses
            .iter()
            .all(|p| p.desired_rotation.is_none())
    );
}

#[test]
fn the_still_of_recover_marks_the_rotors_held_at_a_limit() {
    // The still's poses carry the saturation of the command in force: at
    // t = 0 recover (released upside down) holds its rotors at a limit.
    common::require_adapter();
    let mut scenario = Scenario::load("recover").unwrap();
    scenario.world.timing.duration = 1.0;
    let options = quadframe::still::StillOptions {
        path: tempfile::tempdir().unwrap().path().join("r.png"),
        render: quadframe::render::RenderOptions {
            width: 600,
            height: 400,
            ..Default::default()
        },
        count: 2,
        verbose: false,
    };
    let still = quadframe::still::layout(&scenario, &options).unwrap();
    let first = &still.content.poses[0];
    assert!(first.saturated.iter().any(|&s| s), "{:?}", first.saturated);
    let last = still.content.poses.last().unwrap();
    assert!(first.desired_rotation.is_some() && last.desired_rotation.is_some());
}

#[test]
fn a_still_writes_its_caption_beside_it_and_title_none_draws_no_title() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fig.png");
    let out = quadframe(&[
        "-s",
        "hover",
        "--still",
        path.to_str().unwrap(),
        "--title",
        "none",
        "-q",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let caption = std::fs::read_to_string(dir.path().join("fig.caption.txt")).unwrap();
    let scenario = Scenario::load("hover").unwrap();
    assert!(
        caption.contains(scenario.description.trim_end_matches('.')),
        "{caption}"
    );
    assert!(caption.contains("Key: "), "{caption}");
    let parsed = Args::try_parse_from(["quadframe", "-s", "hover", "--title", "none"]).unwrap();
    let options = quadframe::cli::still_options(&parsed, &path);
    let still = quadframe::still::layout(&scenario, &options).unwrap();
    assert_eq!(still.stage.overlay_lines, 0);
    assert_eq!(still.stage.title_height(), 0.0);
    let bad = quadframe(&[
        "hover",
        "--still",
        path.to_str().unwrap(),
        "--title",
        "long",
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn a_still_rides_the_runs_first_pass_so_frames_and_a_still_simulate_twice() {
    use quadframe::pipeline::{FrameSelection, Outputs, RunOptions, run_with};
    use quadframe::still::{Poses, StillOptions, render_still, write_still};
    common::require_adapter();
    let mut scenario = Scenario::load("hover").unwrap();
    scenario.world.timing.duration = 0.5;
    let samples = scenario.spec().sample_count();
    let dir = tempfile::tempdir().unwrap();
    let still = StillOptions {
        path: dir.path().join("ridden.png"),
        render: quadframe::render::RenderOptions {
            width: 480,
            height: 320,
            ..Default::default()
        },
        count: 4,
        verbose: false,
    };
    let run = |outputs: Outputs| {
        let options = RunOptions {
            outputs,
            selection: FrameSelection::default(),
            render: common::small(),
            workers: 1,
            verbose: false,
        };
        let mut poses = Some(Poses::new(&scenario, still.count));
        let mut seen = 0;
        let mut count = |_: &quadframe::sim::WorldSample| {
            seen += 1;
            std::ops::ControlFlow::Continue(())
        };
        let report = run_with(&scenario, &options, &mut [&mut poses, &mut count]).unwrap();
        assert_eq!(seen, samples, "the riders see each sample once");
        (report.simulated_samples, poses.unwrap())
    };
    // Frames: the camera's pass, which the still rides, and the frames'.
    let (simulated, poses) = run(Outputs {
        frames: Some(dir.path().join("frames")),
        csv: Some(dir.path().join("run.csv")),
        ..Outputs::default()
    });
    assert_eq!(simulated, 2 * samples);
    write_still(&scenario, &still, poses.layout(&still).unwrap()).unwrap();
    // The same picture as the still of a pass of its own.
    let alone = StillOptions {
        path: dir.path().join("alone.png"),
        ..still.clone()
    };
    render_still(&scenario, &alone).unwrap();
    let ridden = std::fs::read(&still.path).unwrap();
    assert!(ridden == std::fs::read(&alone.path).unwrap());
    // No frames: one pass for the CSV and the still together.
    let (simulated, _) = run(Outputs {
        csv: Some(dir.path().join("run.csv")),
        ..Outputs::default()
    });
    assert_eq!(simulated, samples);
}

#[test]
fn the_still_of_a_run_that_goes_non_finite_is_refused_with_its_time() {
    // A body rate whose gyroscopic term overflows makes the state
    // non-finite at the first step: the still lays out no half run.
    let mut scenario = Scenario::built_in("tumble").unwrap().unwrap();
    scenario.world.vehicles[0].initial.body_rate = nalgebra::Vector3::new(1e200, 2e200, 3e200);
    let options = quadframe::still::StillOptions {
        path: "unused.png".into(),
        render: quadframe::render::RenderOptions::default(),
        count: 4,
        verbose: false,
    };
    let e = quadframe::still::layout(&scenario, &options).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
}
