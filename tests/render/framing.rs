//! Measured on the scene the renderer builds (no
//! GPU): for every built-in scenario, the subject's box in the still and
//! in a frame, the legend's entries and box, the labels, and the drawn
//! drone's size against the lengths it sits among.

use crate::common;

use common::{built_in_frame as frame, scene_geometry as build};

use quadframe::render::scene::{self, Figure, SceneGeometry, marks_drawn};
use quadframe::render::{RenderOptions, SceneContent, Stage};
use quadframe::scenario::Scenario;

/// The still of a built-in, laid out as the binary lays it out.
fn still(name: &str) -> (Stage, SceneContent) {
    let still = common::default_still(name);
    (still.stage, still.content)
}

fn names() -> Vec<&'static str> {
    Scenario::built_in_names()
}

/// Width and height of a box, over the image's.
fn shares(b: [f64; 4], stage: &Stage) -> (f64, f64) {
    (
        (b[2] - b[0]) / f64::from(stage.width),
        (b[3] - b[1]) / f64::from(stage.height),
    )
}

fn overlap(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The legend lists exactly the first marks drawn, in the figure's order,
/// within its area share and clear of the subject's box (and the gizmo
/// clear of both).
fn check_legend(name: &str, stage: &Stage, content: &SceneContent, g: &SceneGeometry, share: f64) {
    let framing = g.framing.unwrap();
    let legend = g.legend.as_ref().expect("a legend");
    let drawn = marks_drawn(stage, content);
    let expected: Vec<_> = scene::Mark::order(stage.figure)
        .into_iter()
        .filter(|m| drawn.contains(m))
        .take(stage.figure.legend_entries())
        .collect();
    let listed: Vec<_> = legend.entries.iter().map(|e| e.mark).collect();
    assert_eq!(listed, expected, "{name}");
    assert!(listed.iter().all(|m| drawn.contains(m)), "{name}");
    let (w, h) = shares(legend.rect, stage);
    assert!(w * h <= share, "{name}: legend {:.3} of the area", w * h);
    assert!(
        !overlap(&legend.rect, &framing.subject),
        "{name}: legend over the subject"
    );
    let inside = |r: &[f64; 4], room: &[f64; 4]| {
        r[0] >= room[0] - 0.5
            && r[1] >= room[1] - 0.5
            && r[2] <= room[2] + 0.5
            && r[3] <= room[3] + 0.5
    };
    assert!(
        inside(&legend.rect, &framing.legend),
        "{name}: legend outside its room"
    );
    if let Some(gizmo) = framing.gizmo {
        assert!(
            !overlap(&gizmo, &framing.subject),
            "{name}: gizmo over the subject"
        );
        assert!(
            !overlap(&gizmo, &legend.rect),
            "{name}: gizmo over the legend"
        );
    }
}

#[test]
fn every_still_frames_its_subject_with_a_legend_of_what_it_draws() {
    for name in names() {
        let (stage, content) = still(name);
        assert_eq!(stage.figure, Figure::Still);
        let g = build(&stage, &content);
        let (w, h) = shares(g.framing.unwrap().subject, &stage);
        // At least 60 % of the width or 65 % of the height,
        // inside the margins, and at most 65 % of the area (a thin
        // subject, a row of poses, fills less of it: see docs/rendering.md).
        assert!(
            w >= 0.60 - 1e-6 || h >= 0.65 - 1e-6,
            "{name}: {w:.3} x {h:.3}"
        );
        assert!(w * h <= 0.65, "{name}: {:.3} of the area", w * h);
        let s = g.framing.unwrap().subject;
        let m = stage.margin();
        assert!(s[0] >= m - 1.0 && s[1] >= m - 1.0, "{name}: {s:?}");
        assert!(s[2] <= f64::from(stage.width) - m + 1.0, "{name}: {s:?}");
        assert!(s[3] <= f64::from(stage.height) - m + 1.0, "{name}: {s:?}");
        check_legend(name, &stage, &content, &g, 0.15);
    }
}

#[test]
fn every_frame_frames_its_subject_with_a_legend_of_what_it_draws() {
    for name in names() {
        for at in [0.0, 0.5, 1.0] {
            let (stage, content) = frame(name, at, &RenderOptions::default());
            let g = build(&stage, &content);
            let (w, h) = shares(g.framing.unwrap().subject, &stage);
            // 55 to 70 % of the height, or of the width where the subject
            // is wider than the frame (docs/rendering.md).
            let binding = w.max(h);
            assert!(
                (0.55 - 1e-6..=0.70).contains(&binding),
                "{name} at {at}: {w:.3} x {h:.3}"
            );
            assert!(h <= 0.70 && w <= 0.70, "{name} at {at}: {w:.3} x {h:.3}");
            check_legend(name, &stage, &content, &g, 0.08);
        }
    }
}

#[test]
fn the_inertial_triad_is_an_inset_where_the_origin_is_on_the_path_and_stays_where_it_is_clear() {
    // circle's path rings the origin at 1 m: far enough? figure-eight
    // crosses it: an inset.
    let (stage, _) = frame("figure-eight", 0.5, &RenderOptions::default());
    assert!(stage.uses_gizmo());
    let (stage, content) = frame("hover", 0.5, &RenderOptions::default());
    let g = build(&stage, &content);
    let gizmo = g
        .framing
        .unwrap()
        .gizmo
        .expect("hover's origin is under the drone");
    // About 110 px in a 1280 x 720 frame, 220 px in a 2400 x 1600 still.
    assert!(
        (100.0..=125.0).contains(&(gizmo[2] - gizmo[0])),
        "{gizmo:?}"
    );
    let (stage, content) = still("tumble");
    let g = build(&stage, &content);
    if let Some(gizmo) = g.framing.unwrap().gizmo {
        assert!(
            (200.0..=240.0).contains(&(gizmo[2] - gizmo[0])),
            "{gizmo:?}"
        );
    }
}

#[test]
fn the_grid_covers_the_subject_and_one_cell_more() {
    // (A ground re-lays the grid on the floor: `Stage::set_ground`.)
    for name in ["circle", "tumble", "hover"] {
        let (stage, _) = frame(name, 0.5, &RenderOptions::default());
        let g = stage.grid;
        let (a, b) = g.plane_axes();
        let t = stage.trajectory;
        let [a0, a1, b0, b1] = g.extent;
        assert!(
            a0 <= t.min[a] - g.spacing + 1e-9 && a1 >= t.max[a] + g.spacing - 1e-9,
            "{name}"
        );
        assert!(
            b0 <= t.min[b] - g.spacing + 1e-9 && b1 >= t.max[b] + g.spacing - 1e-9,
            "{name}"
        );
        // No more than the subject with the drone's reach, snapped, and a cell.
        let reach = 1.15 * stage.body_axis_length + 1e-9;
        assert!(
            a1 - a0 <= t.max[a] - t.min[a] + 2.0 * reach + 4.0 * g.spacing,
            "{name}"
        );
    }
}

#[test]
fn an_orthographic_view_has_a_scale_bar_of_a_round_length() {
    let options = RenderOptions {
        view: quadframe::render::View::Side,
        ..RenderOptions::default()
    };
    let (stage, content) = frame("tumble", 0.5, &options);
    let camera = stage.camera_for(&content);
    let (metres, px) = stage.scale_bar(&camera);
    let mantissa = metres / 10f64.powf(metres.log10().floor());
    assert!(
        [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
        "{metres}"
    );
    assert!((px - metres / camera.metres_per_pixel()).abs() < 1e-6);
    assert!(marks_drawn(&stage, &content).contains(&scene::Mark::ScaleBar));
}

#[test]
fn the_drawn_drone_is_within_a_quarter_of_the_lengths_round_it() {
    for name in names() {
        let scenario = Scenario::load(name).unwrap();
        let (stage, _) = frame(name, 0.5, &RenderOptions::default());
        let lengths =
            quadframe::render::content::surrounding_lengths(&scenario.world, &stage.trajectory);
        let least = lengths
            .iter()
            .copied()
            .filter(|l| l.is_finite() && *l > 0.0)
            .fold(f64::INFINITY, f64::min);
        // The still: its cable, the gap between drones, the height above
        // the ground (its path's radius is the first drone's alone).
        let (still_stage, _) = still(name);
        let start = quadframe::render::Bounds::point(scenario.spec().initial.position);
        let around = quadframe::render::content::surrounding_lengths(&scenario.world, &start)
            .into_iter()
            .filter(|l| l.is_finite() && *l > 0.0)
            .fold(f64::INFINITY, f64::min);
        assert!(
            still_stage.drone_scale <= 1.0 + 1e-9
                || still_stage.drone_span() <= 0.25 * around + 1e-9,
            "{name} still: span {} m among {around} m",
            still_stage.drone_span()
        );
        let s = &stage;
        assert!(
            s.drone_scale <= 1.0 + 1e-9 || s.drone_span() <= 0.25 * least + 1e-9,
            "{name}: span {} m among {least} m (x{})",
            s.drone_span(),
            s.drone_scale
        );
    }
}

#[test]
fn a_drone_at_rest_on_the_ground_is_drawn_resting_on_it() {
    let (stage, content) = frame("land", 1.0, &RenderOptions::default());
    let ground = stage.ground.as_ref().unwrap().height;
    let pose = &*stage.drawn_pose(&content.poses[0]);
    // The hub's lowest corner at or above the floor.
    let arm = stage.rotors.positions[0].norm() * stage.drone_scale;
    assert!(pose.position.z + 0.08 * arm * pose.rotation[(2, 2)].abs() <= ground + 1e-6);
}

/// Every label within 1.5 em of its anchor or joined to it by a leader,
/// no two overlapping, none over the legend.
fn check_labels(name: &str, stage: &Stage, g: &SceneGeometry) {
    let em = f64::from(stage.font_size());
    for l in &g.labels {
        let d = scene::distance_to(&l.rect, l.anchor);
        assert!(
            l.leader || d <= scene::LABEL_REACH_EMS * em + 1.0,
            "{name}: {:?} {d:.0} px from its anchor without a leader",
            l.text
        );
    }
    for (i, a) in g.labels.iter().enumerate() {
        for b in &g.labels[i + 1..] {
            assert!(
                !overlap(&a.rect, &b.rect),
                "{name}: {:?} over {:?}",
                a.text,
                b.text
            );
        }
    }
}

#[test]
fn every_label_is_near_its_anchor_or_led_to_it_and_none_overlap() {
    for name in names() {
        let (stage, content) = still(name);
        check_labels(name, &stage, &build(&stage, &content));
        let (stage, content) = frame(name, 0.5, &RenderOptions::default());
        check_labels(name, &stage, &build(&stage, &content));
    }
    // The follow camera places the names with its own view.
    let options = RenderOptions {
        camera: quadframe::render::CameraMode::Follow,
        ..RenderOptions::default()
    };
    for at in [0.0, 0.5, 1.0] {
        let (stage, content) = frame("formation", at, &options);
        let g = build(&stage, &content);
        check_labels("formation, follow", &stage, &g);
        // Every drone in the picture named, at the place the follow
        // camera draws it.
        let camera = stage.camera_for(&content);
        for pose in &content.poses {
            let name = pose.label.as_deref().expect("a name");
            let (x, y, _) = camera.project(pose.position);
            let inside = (0.0..f64::from(stage.width)).contains(&x)
                && (0.0..f64::from(stage.height)).contains(&y);
            let label = g.labels.iter().find(|l| l.text == name);
            let Some(label) = label else {
                assert!(!inside, "{name} not written at {at}");
                continue;
            };
            let off = (label.anchor.0 - x).hypot(label.anchor.1 - y);
            assert!(off < 1.0, "{name}'s anchor {off:.0} px from its drone");
        }
    }
}

#[test]
fn axes_are_labelled_on_the_first_drone_only_and_not_under_the_floor() {
    let (stage, content) = frame("pair", 0.5, &RenderOptions::default());
    let g = build(&stage, &content);
    let b1 = g.labels.iter().filter(|l| l.text == "b1").count();
    assert_eq!(b1, 1, "{:?}", g.labels);
    // land, at rest on the floor: b3 points into it, and is not labelled.
    let (stage, content) = frame("land", 1.0, &RenderOptions::default());
    let g = build(&stage, &content);
    let pose = &content.poses[0];
    let ground = stage.ground.as_ref().unwrap().height;
    let tip = stage.body_axis_tip(pose, 2);
    assert!(tip.z > ground);
    assert!(g.labels.iter().all(|l| l.text != "b3"), "{:?}", g.labels);
}

#[test]
fn a_still_labels_its_first_last_and_event_poses_only() {
    for name in names() {
        let scenario = Scenario::load(name).unwrap();
        let (_, content) = still(name);
        let n = quadframe::still::DEFAULT_COUNT.min(content.poses.len());
        let first: Vec<_> = content.poses[..n]
            .iter()
            .map(|p| p.label.is_some())
            .collect();
        assert!(first[0], "{name}: no label at t = 0");
        let several = scenario.world.vehicles.len() > 1;
        if !several {
            assert!(first[n - 1], "{name}: no label at the end");
        }
        // The ends and at most the apex, the touchdown, a cable coming
        // taut and a rotor lost.
        let labelled = first.iter().filter(|l| **l).count();
        assert!(labelled <= 6, "{name}: {labelled} labels");
    }
    // tumble is thrown up and falls back: its apex is labelled.
    let (_, content) = still("tumble");
    let labelled = content.poses.iter().filter(|p| p.label.is_some()).count();
    assert!(labelled >= 3, "{labelled}");
}

#[test]
fn a_drone_flown_by_a_firmware_controller_is_drawn_with_the_firmware_s_motor_numbers() {
    let (stage, content) = frame("crazyflie-step", 0.5, &RenderOptions::default());
    let g = build(&stage, &content);
    let camera = stage.camera_for(&content);
    let pose = &*stage.drawn_pose(&content.poses[0]);
    // quadframe's rotors 1 to 4 (front-right, front-left, rear-left,
    // rear-right) are the firmware's M1, M4, M3, M2; each number sits just
    // beyond its rotor, on the side away from the body, unless it would
    // overlap a label written before it (here M3 meets the body axis b3).
    let mut shown = 0;
    for (name, rotor) in [("M1", 0), ("M4", 1), ("M3", 2), ("M2", 3)] {
        let written: Vec<_> = g.labels.iter().filter(|l| l.text == name).collect();
        assert!(written.len() <= 1, "{name}: {:?}", g.labels);
        if written.is_empty() {
            continue;
        }
        shown += 1;
        let hub = stage.rotors.positions[rotor] * stage.drone_scale;
        let beyond = pose.position + pose.rotation * (hub * 1.6);
        let (x, y, _) = camera.project(beyond);
        let (cx, cy, _) = camera.project(pose.position);
        let (ax, ay) = written[0].anchor;
        assert!((ax - x).hypot(ay - y) < 1.0, "{name} at {ax:.0},{ay:.0}");
        let r = &written[0].rect;
        let (lx, ly) = (0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3]));
        assert!(
            (lx - cx).hypot(ly - cy) > (x - cx).hypot(y - cy),
            "{name} inward"
        );
    }
    assert!(shown >= 3, "{:?}", g.labels);
    // The report's vehicle numbers its rotors 1 to 4 and writes none.
    let (stage, content) = frame("hold", 0.5, &RenderOptions::default());
    let g = build(&stage, &content);
    assert!(stage.motor_names.is_none());
    assert!(
        !g.labels.iter().any(|l| l.text.starts_with('M')),
        "{:?}",
        g.labels
    );
}
