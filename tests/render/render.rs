//! Geometric checks of rendered frames that do not depend on a golden:
//! marks appear where the simulation and the camera put them.

use crate::common;

use nalgebra::{Matrix3, Rotation3, Vector3};
use quadframe::render::{Bounds, PoseMark, RenderOptions, SceneContent, Stage, TracePoint, View};
use quadframe::sim::VehicleParams;

/// Does a pixel look like axis `axis`'s body colour (red, green, blue),
/// allowing for shading (0.6 to 1.0 of the colour in linear light)?
fn body_colour(axis: usize) -> impl Fn([u8; 4]) -> bool {
    move |p: [u8; 4]| {
        // The Okabe-Ito axes, shaded: vermillion (213, 94, 0), bluish
        // green (0, 158, 115), blue (0, 114, 178).
        let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
        match axis {
            0 => r > 90 && g * 100 < r * 60 && b * 100 < r * 30,
            1 => g > r + 60 && g > b + 20,
            _ => b > g + 40 && b > r + 100,
        }
    }
}

#[test]
fn body_triad_arrow_tips_appear_where_r_and_the_camera_put_them() {
    let mut renderer = common::renderer(&common::small());
    let position = Vector3::new(0.6, 0.4, -0.5);
    let mut bounds = Bounds::point(Vector3::zeros());
    bounds.include(position);
    let stage = Stage::new(bounds, &VehicleParams::default(), renderer.options());
    let mut checked = 0;
    for k in 0..12 {
        let angles = (0.7 * k as f64, 1.3 * k as f64 + 0.2, 0.4 - 0.9 * k as f64);
        let rotation: Matrix3<f64> =
            Rotation3::from_euler_angles(angles.0, angles.1, angles.2).into_inner();
        let pose = PoseMark::new(position, rotation, 1.0);
        let content = SceneContent {
            poses: vec![pose.clone()],
            ..Default::default()
        };
        let camera = stage.camera_for(&content);
        let frame = common::render_one(&mut renderer, &stage, &content);
        let heads: Vec<_> = (0..3)
            .map(|axis| {
                let dir = rotation.column(axis).into_owned();
                // A point inside the arrow head, a little short of the tip.
                let inside =
                    stage.body_axis_tip(&pose, axis) - dir * (0.08 * stage.body_axis_length);
                camera.project(inside)
            })
            .collect();
        for axis in 0..3 {
            let dir = rotation.column(axis).into_owned();
            let (x, y, depth) = heads[axis];
            // Axes nearly along the line of sight are foreshortened to a
            // point over the drone, and a head with another one just in
            // front of it on screen is hidden: nothing to find there.
            let hidden = (0..3).any(|other| {
                let (ox, oy, od) = heads[other];
                other != axis && od < depth && (ox - x).hypot(oy - y) < 10.0
            });
            if dir.dot(&camera.towards_eye()).abs() > 0.8 || hidden {
                continue;
            }
            assert!(
                common::any_near(&frame, x, y, 3, body_colour(axis)),
                "pose {k}: no b{} colour near ({x:.1}, {y:.1}); frame in {}",
                axis + 1,
                common::save_for_inspection(&format!("body-triad-{k}"), &frame).display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 24, "only {checked} arrow tips checked");
}

#[test]
fn trace_passes_through_the_projected_centre_of_mass_positions() {
    // From the side the parabola is drawn clear of the inertial triad.
    let options = RenderOptions {
        view: View::Side,
        ..common::small()
    };
    let mut renderer = common::renderer(&options);
    let frames = common::scenario_frames(&mut renderer, "tumble", &[60]);
    let (frame, stage, content) = &frames[0];
    let camera = stage.camera_for(content);
    let trace: &[TracePoint] = &content.trace;
    assert!(trace.len() > 50);
    // Reddish purple, fading towards the background with age (to 40 %
    // at most): red and blue above green.
    let teal = |p: [u8; 4]| {
        let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
        r > g + 25 && b > g + 10
    };
    let mut checked = 0;
    for point in trace.iter().filter(|p| (0.15..=0.8).contains(&p.t)) {
        let (x, y, _) = camera.project(point.position);
        assert!(
            common::any_near(frame, x, y, 1, teal),
            "no trace at t = {:.3} s, pixel ({x:.1}, {y:.1}); frame in {}",
            point.t,
            common::save_for_inspection("trace", frame).display()
        );
        checked += 1;
    }
    assert!(checked > 30);
}

#[test]
fn inertial_triad_does_not_move_between_frames() {
    let mut renderer = common::renderer(&common::small());
    // yaw spins the vehicle in place 1 m above the origin: whatever the
    // drone does, the triad at the origin must come out the same.
    let frames = common::scenario_frames(&mut renderer, "yaw", &[0, 90, 180]);
    let (first, stage, content) = &frames[0];
    let camera = stage.camera_for(content);
    // Where the origin is off the path (yaw hovers 1 m above it), the
    // triad is an inset gizmo in a corner: its square is the same in
    // every frame, and drawn.
    if let Some(g) = stage.framing_for(content).gizmo {
        let bg = stage.palette.background;
        let mut drawn = 0;
        for py in g[1].ceil() as i64..g[3].floor() as i64 {
            for px in g[0].ceil() as i64..g[2].floor() as i64 {
                let a = common::pixel(first, px, py);
                for (other, _, _) in &frames[1..] {
                    assert_eq!(a, common::pixel(other, px, py), "gizmo at ({px}, {py})");
                }
                drawn += usize::from(a.is_some_and(|p| (0..3).any(|c| p[c].abs_diff(bg[c]) > 60)));
            }
        }
        assert!(drawn > 20, "only {drawn} drawn pixels in the gizmo {g:?}");
        return;
    }
    let mut compared = 0;
    for axis in 0..3 {
        for s in [0.25, 0.5, 0.7] {
            let p = Vector3::ith(axis, s * stage.inertial_axis_length);
            let (x, y, _) = camera.project(p);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (px, py) = (x.floor() as i64 + dx, y.floor() as i64 + dy);
                    let a = common::pixel(first, px, py);
                    for (other, _, _) in &frames[1..] {
                        assert_eq!(
                            a,
                            common::pixel(other, px, py),
                            "axis {axis} at ({px}, {py})"
                        );
                    }
                    compared += 1;
                }
            }
        }
        // And it is drawn: the shaft's colour is there, not the background.
        let (x, y, _) = camera.project(Vector3::ith(axis, 0.5 * stage.inertial_axis_length));
        let bg = stage.palette.background;
        assert!(common::any_near(first, x, y, 1, |p| (0..3)
            .any(|c| p[c].abs_diff(bg[c]) > 60)));
    }
    assert_eq!(compared, 81);
}

/// Orange-ish: a CW rotor's colour (Okabe-Ito orange 230, 159, 0), full
/// or faint over the light background: not the vermillion b1 axis, whose
/// green is under 0.45 of its red.
fn rotor_cw(p: [u8; 4]) -> bool {
    let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
    r > b + 35 && r > g + 15 && g > b + 8 && g * 100 > r * 58
}

/// Sky-blue-ish: a CCW rotor's colour (86, 180, 233), full or faint: not
/// the blue b3 axis (0, 114, 178), which has no red.
fn rotor_ccw(p: [u8; 4]) -> bool {
    let [r, g, b] = [i32::from(p[0]), i32::from(p[1]), i32::from(p[2])];
    b > r + 30 && g > r + 20 && b > g + 8 && r * 100 > b * 30
}

/// Mean pixel row of the pixels matching `colour`, and how many there are.
/// Mean row of the pixels of `colour` outside the rectangles `skip`
/// (x0, y0, x1, y1: the legend panel and the gizmo, whose samples and
/// axes carry the marks' colours).
fn mean_row(
    frame: &quadframe::render::Frame,
    skip: &[[f64; 4]],
    colour: impl Fn([u8; 4]) -> bool,
) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0usize);
    let w = frame.width as usize;
    for (i, p) in frame.rgba.chunks_exact(4).enumerate() {
        let (x, y) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
        let skipped = skip
            .iter()
            .any(|r| (r[0]..=r[2]).contains(&x) && (r[1]..=r[3]).contains(&y));
        if !skipped && colour([p[0], p[1], p[2], p[3]]) {
            sum += (i / frame.width as usize) as f64;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn down_is_down_on_screen() {
    let mut renderer = common::renderer(&common::small());
    // ascend climbs: the drone's rotors are drawn higher in the picture at
    // the end than at the start, read from the pixels, and where the
    // camera projects the vehicle.
    let frames = common::scenario_frames(&mut renderer, "ascend", &[0, 180]);
    let rows: Vec<(f64, f64)> = frames
        .iter()
        .map(|(frame, stage, content)| {
            let framing = stage.framing_for(content);
            let skip: Vec<[f64; 4]> = std::iter::once(framing.legend)
                .chain(framing.gizmo)
                .collect();
            let (row, n) = mean_row(frame, &skip, |p| rotor_cw(p) || rotor_ccw(p));
            assert!(
                n > 20,
                "frame {}: only {n} rotor pixels; frame in {}",
                frame.index,
                common::save_for_inspection("down-is-down", frame).display()
            );
            let projected = stage
                .camera_for(content)
                .project(content.poses[0].position)
                .1;
            (row, projected)
        })
        .collect();
    let (start, end) = (rows[0], rows[1]);
    assert!(
        end.0 < start.0 - 20.0,
        "rotors at row {:.1} at the start, {:.1} at the end",
        start.0,
        end.0
    );
    for (row, projected) in rows {
        assert!(
            (row - projected).abs() < 15.0,
            "rotors at row {row:.1}, vehicle at {projected:.1}"
        );
    }
}

#[test]
fn several_poses_draw_a_stroboscopic_figure() {
    // The report's figure reuses the scene with several faint poses along
    // the path, some labelled with their time. The trace is left out, so
    // that only a drawn drone (its rotors' colours) can pass the check.
    let options = RenderOptions {
        width: 640,
        height: 360,
        view: View::Side,
        ..common::small()
    };
    let mut renderer = common::renderer(&options);
    let frames = common::scenario_frames(&mut renderer, "tumble", &[60]);
    let (_, stage, content) = &frames[0];
    let scenario = quadframe::scenario::Scenario::load("tumble").unwrap();
    let samples: Vec<_> = quadframe::sim::Simulation::new(&scenario.spec())
        .map(Result::unwrap)
        .collect();
    let strobe = |alpha: f32| SceneContent {
        poses: samples
            .iter()
            .step_by(12)
            .enumerate()
            .map(|(i, s)| PoseMark {
                label: (i % 2 == 0).then(|| format!("{:.1} s", s.t)),
                ..PoseMark::new(s.state.position, s.state.rotation, alpha)
            })
            .collect(),
        trace: Vec::new(),
        ..content.clone()
    };
    let camera = stage.camera_for(&strobe(0.45));
    let per_metre = 1.0 / camera.metres_per_pixel();
    let arm = scenario.spec().params.arm_length;
    let reach = (1.7 * arm * stage.drone_scale * per_metre).ceil() as i64;
    // Per pose, the fewer of its CW-rotor and CCW-rotor coloured pixels
    // round it (where triads cross, their blended edges make a few).
    let mut rotor_pixels = |alpha: f32| {
        let content = strobe(alpha);
        let frame = common::render_one(&mut renderer, stage, &content);
        let path = common::save_for_inspection(&format!("strobe-{alpha}"), &frame);
        let counts: Vec<usize> = content
            .poses
            .iter()
            .map(|pose| {
                let (x, y, _) = camera.project(pose.position);
                let count = |colour: fn([u8; 4]) -> bool| {
                    let (cx, cy) = (x.floor() as i64, y.floor() as i64);
                    (cy - reach..=cy + reach)
                        .flat_map(|py| (cx - reach..=cx + reach).map(move |px| (px, py)))
                        .filter(|&(px, py)| common::pixel(&frame, px, py).is_some_and(colour))
                        .count()
                };
                count(rotor_cw).min(count(rotor_ccw))
            })
            .collect();
        (counts, path)
    };
    const ENOUGH: usize = 12;
    let (ghosts, path) = rotor_pixels(0.45);
    assert!(
        ghosts.iter().all(|&n| n >= ENOUGH),
        "a ghost without rotors: {ghosts:?}; frame in {}",
        path.display()
    );
    // And the check can fail: with the drones invisible only the triads
    // are drawn, and each pose has far fewer pixels of the rotors'
    // colours round it (the Okabe-Ito axes' anti-aliased edges pass
    // through orange and sky blue: a few, not the discs' many).
    // (Summed over the poses: drawn at honest scale, a ghost's discs are
    // a few pixels across, about as many as a triad's edges near one
    // pose.)
    let (bare, path) = rotor_pixels(0.0);
    let (b, g): (usize, usize) = (bare.iter().sum(), ghosts.iter().sum());
    assert!(
        g >= 2 * b + ENOUGH,
        "rotor colours without a drone: {bare:?} (ghosts {ghosts:?}); frame in {}",
        path.display()
    );
    eprintln!("rotor pixels: ghosts {ghosts:?}, without drones {bare:?}");
}

#[test]
fn an_unknown_wgpu_backend_exits_2_naming_the_variable() {
    // Symptom: WGPU_BACKEND=bogus advised installing Mesa. Cause: wgpu
    // skips unknown names, so no adapter was found and that was reported.
    let dir = tempfile::tempdir().unwrap();
    let out = common::bin()
        .current_dir(dir.path())
        .env("WGPU_BACKEND", "bogus")
        .args(["-s", "spin", "--duration", "0.1", "--size", "160x90", "-q"])
        .args(["--frames", "f"])
        .output()
        .unwrap();
    let stderr = common::stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("WGPU_BACKEND")
            && stderr.contains("\"bogus\"")
            && stderr.contains("vulkan"),
        "{stderr}"
    );
    assert!(!stderr.contains("apt-get"), "{stderr}");
}

#[test]
fn an_unknown_view_exits_2_listing_the_views() {
    // The renderer's choices parse through FromStr, not clap's ValueEnum:
    // the flag still refuses a wrong name with the accepted ones.
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        common::bin()
            .current_dir(dir.path())
            .args(args)
            .output()
            .unwrap()
    };
    let out = run(&["-s", "spin", "--view", "bogus", "--csv", "c.csv"]);
    let stderr = common::stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--view") && stderr.contains("iso, front, side, top"),
        "{stderr}"
    );
    for (flag, names) in [
        ("--camera", "fit, follow"),
        ("--background", "light, dark"),
        ("--backend", "auto, vulkan, gl"),
    ] {
        let out = run(&["-s", "spin", flag, "bogus", "--csv", "c.csv"]);
        let stderr = common::stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{flag}: {stderr}");
        assert!(stderr.contains(names), "{flag}: {stderr}");
    }
    assert!(common::names(dir.path()).is_empty());
    let help = run(&["--help"]);
    assert!(help.status.success());
}

#[test]
fn single_sample_frames_are_not_blank() {
    // Symptom: every frame came out as plain background at 1x MSAA.
    // Cause: the colour target was stored with StoreOp::Discard, right for
    // a multisampled target that is resolved, wrong for the output itself.
    for msaa in [1, 4] {
        let options = RenderOptions {
            msaa: Some(msaa),
            ..common::small()
        };
        let mut renderer = common::renderer(&options);
        let frames = common::scenario_frames(&mut renderer, "spin", &[0]);
        let (frame, stage, _) = &frames[0];
        let bg = stage.palette.background;
        let drawn = frame
            .rgba
            .chunks_exact(4)
            .filter(|p| (0..3).any(|c| p[c].abs_diff(bg[c]) > 30))
            .count();
        assert!(
            drawn > 500,
            "{msaa}x MSAA: only {drawn} pixels differ from the background"
        );
        // A discarded target reads back as transparent black, which
        // differs from the background everywhere: require the background
        // over most of the image, and opaque pixels.
        let background = frame
            .rgba
            .chunks_exact(4)
            .filter(|p| (0..3).all(|c| p[c] == bg[c]))
            .count();
        assert!(
            background > frame.rgba.len() / 8,
            "{msaa}x MSAA: {background} background pixels"
        );
        assert!(
            frame.rgba.chunks_exact(4).all(|p| p[3] == 255),
            "{msaa}x MSAA: transparent pixels"
        );
    }
}
