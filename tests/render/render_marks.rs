//! Measured on the scene the renderer builds (no
//! GPU): the ring at a load whose cable just came taut, and the labels
//! of arrows hidden behind a body.

use crate::common;

use common::{built_in_frame as frame, scene_geometry as build};

use nalgebra::{Matrix3, Vector3};
use quadframe::pipeline::frame_stage;
use quadframe::render::content::{frame_content, push_world, world_traces};
use quadframe::render::scene::{self, SceneGeometry, srgb_to_linear};
use quadframe::render::{LoadMark, PoseMark, RenderOptions, SceneContent, Stage, Trace};
use quadframe::scenario::Scenario;

/// Segments in the annotation colour with both ends within `reach` m of
/// `at` (the ring round a load, for a run that draws no other
/// annotation there).
fn ring_segments(stage: &Stage, g: &SceneGeometry, at: Vector3<f64>, reach: f64) -> usize {
    let colour = srgb_to_linear(stage.palette.annotation, 1.0);
    let near = |p: &[f32; 4]| {
        let p = Vector3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        (p - at).norm() < reach
    };
    g.lines
        .iter()
        .filter(|l| l.color == colour && near(&l.start_width) && near(&l.end_pad))
        .count()
}

#[test]
fn a_frame_rings_the_load_at_the_instant_its_cable_comes_taut_and_not_before() {
    let scenario = Scenario::load("slung-jerk").unwrap();
    let stage = frame_stage(&scenario, &RenderOptions::default());
    let mut traces = world_traces(&scenario.world, Trace::DEFAULT_CAPACITY);
    let mut before: Option<SceneContent> = None;
    let mut seen = None;
    let mut after = Vec::new();
    for sample in scenario.simulation() {
        let sample = sample.unwrap();
        push_world(&mut traces, &sample);
        let content = frame_content(&scenario, &sample, &traces);
        if seen.is_none() && sample.cables[0].taut {
            seen = Some((
                sample.t,
                before.take().expect("slack at the start"),
                content,
            ));
        } else if let Some((t, ..)) = &seen {
            if sample.t - t > scene::TAUT_MARK_SECONDS + 0.05 {
                after.push(content);
                break;
            }
        } else {
            before = Some(content);
        }
    }
    let (t, before, at) = seen.expect("the cable comes taut");
    // The scenario's own account: a 0.4 m fall, a quarter of a second.
    assert!((0.15..0.4).contains(&t), "taut at {t} s");
    let reach = 0.5 * stage.trajectory.size().norm().max(0.1);
    let load = at.loads[0].position;
    let g = build(&stage, &at);
    assert!(at.cables[0].just_taut);
    assert!(
        ring_segments(&stage, &g, load, reach) >= 20,
        "no ring at {t} s"
    );
    assert!(scene::marks_drawn(&stage, &at).contains(&scene::Mark::CameTaut));
    assert!(!before.cables[0].just_taut);
    assert!(!scene::marks_drawn(&stage, &before).contains(&scene::Mark::CameTaut));
    let g = build(&stage, &before);
    assert_eq!(
        ring_segments(&stage, &g, before.loads[0].position, reach),
        0
    );
    // And gone a little after, the cable still taut.
    let later = &after[0];
    let g = build(&stage, later);
    assert_eq!(ring_segments(&stage, &g, later.loads[0].position, reach), 0);
}

#[test]
fn a_still_rings_the_load_at_the_pose_after_its_cable_came_taut_and_labels_its_time() {
    let still = common::default_still("slung-jerk");
    let content = &still.content;
    let marked: Vec<usize> = content
        .cables
        .iter()
        .enumerate()
        .filter(|(_, c)| c.just_taut)
        .map(|(k, _)| k)
        .collect();
    assert!(!marked.is_empty(), "no taut event marked");
    // One cable: cable k belongs to pose k, which says its time.
    let first = marked[0];
    assert!(first > 0);
    assert!(content.poses[first].label.is_some(), "{:?}", content.poses);
    assert!(!content.cables[first - 1].taut || content.cables[first - 1].just_taut);
    let g = build(&still.stage, content);
    let reach = 0.5 * still.stage.trajectory.size().norm().max(0.1);
    let load = content.cables[first].to;
    assert!(ring_segments(&still.stage, &g, load, reach) >= 20);
}

/// The labels of `content`'s scene, by text.
fn labels(stage: &Stage, content: &SceneContent) -> Vec<String> {
    build(stage, content)
        .labels
        .into_iter()
        .map(|l| l.text)
        .collect()
}

#[test]
fn a_body_axis_hidden_behind_another_drone_or_a_load_has_no_label() {
    let scenario = Scenario::load("hover").unwrap();
    let stage = frame_stage(&scenario, &RenderOptions::default());
    let p = Vector3::new(0.0, 0.0, -1.0);
    let pose = PoseMark {
        colour: Some(0),
        ..PoseMark::new(p, Matrix3::identity(), 1.0)
    };
    let alone = SceneContent {
        poses: vec![pose.clone()],
        ..Default::default()
    };
    let shown = labels(&stage, &alone);
    assert!(shown.iter().any(|l| l == "b1"), "{shown:?}");
    // Between b1's tip and the eye: another drone, then a load.
    let tip = stage.body_axis_tip(&pose, 0);
    let eye = stage.camera_for(&alone).towards_eye();
    let front = tip + eye * (2.0 * stage.body_axis_length);
    let other = PoseMark {
        colour: Some(1),
        ..PoseMark::new(front, Matrix3::identity(), 1.0)
    };
    let behind_drone = SceneContent {
        poses: vec![pose.clone(), other],
        ..Default::default()
    };
    let shown = labels(&stage, &behind_drone);
    assert!(!shown.iter().any(|l| l == "b1"), "{shown:?}");
    assert!(shown.iter().any(|l| l == "b2"), "{shown:?}");
    let behind_load = SceneContent {
        poses: vec![pose],
        loads: vec![LoadMark {
            position: front,
            radius: 0.5 * stage.body_axis_length / stage.drone_scale,
            colour: 1,
        }],
        ..Default::default()
    };
    let shown = labels(&stage, &behind_load);
    assert!(!shown.iter().any(|l| l == "b1"), "{shown:?}");
    assert!(shown.iter().any(|l| l == "b2"), "{shown:?}");
}

#[test]
fn the_physics_marks_are_in_the_legend_or_the_caption_exactly_where_drawn() {
    use scene::Mark;
    let physics = [Mark::SpinAxis, Mark::Thrust, Mark::Wind, Mark::CameTaut];
    let mut seen = Vec::new();
    for thrust_arrows in [false, true] {
        let options = RenderOptions {
            thrust_arrows,
            ..RenderOptions::default()
        };
        for name in Scenario::built_in_names() {
            for at in [0.0, 0.5, 1.0] {
                let (stage, content) = frame(name, at, &options);
                let g = build(&stage, &content);
                let drawn = scene::marks_drawn(&stage, &content);
                // From the geometry: the annotation colour is the physics
                // marks' alone, the shadow colour the shadows'.
                let annotation = srgb_to_linear(stage.palette.annotation, 1.0);
                let painted = g.lines.iter().any(|l| l.color == annotation)
                    || g.opaque.iter().any(|v| v.color == annotation);
                let any = physics.iter().any(|m| drawn.contains(m));
                assert_eq!(painted, any, "{name} at {at}: {drawn:?}");
                let shadow = srgb_to_linear(stage.palette.shadow, 1.0);
                let lines = g.lines.iter().chain(&g.translucent_lines);
                let shaded = g.translucent.iter().any(|v| v.color[..3] == shadow[..3])
                    || lines.map(|l| l.color).any(|c| c[..3] == shadow[..3]);
                assert_eq!(shaded, drawn.contains(&Mark::Shadow), "{name} at {at}");
                // Entries for the spin axis, the thrust and the taut ring
                // where drawn and room is left; never for the wind or the
                // shadow.
                let listed: Vec<Mark> = g
                    .legend
                    .iter()
                    .flat_map(|l| &l.entries)
                    .map(|e| e.mark)
                    .collect();
                assert!(!listed.contains(&Mark::Wind) && !listed.contains(&Mark::Shadow));
                seen.extend(
                    drawn
                        .into_iter()
                        .filter(|m| physics.contains(m) || *m == Mark::Shadow),
                );
                if thrust_arrows && name == "hover" {
                    assert!(listed.contains(&Mark::Thrust), "{name}: {listed:?}");
                }
                if name == "relaxed-hover" && !thrust_arrows {
                    assert!(listed.contains(&Mark::SpinAxis), "{name}: {listed:?}");
                }
            }
        }
    }
    // (The taut ring's instants are tested on slung-jerk above.)
    for m in [Mark::SpinAxis, Mark::Thrust, Mark::Wind, Mark::Shadow].iter() {
        assert!(seen.contains(m), "{m:?} drawn in no built-in");
    }
    // The still: the spin axis in its legend; the shadow in its caption.
    let still = common::default_still("relaxed-hover");
    let g = build(&still.stage, &still.content);
    let listed: Vec<Mark> = g
        .legend
        .iter()
        .flat_map(|l| &l.entries)
        .map(|e| e.mark)
        .collect();
    assert!(listed.contains(&Mark::SpinAxis), "{listed:?}");
    let caption = still.stage.caption("", &still.content);
    assert!(
        caption.contains("spin axis") && caption.contains("shadow"),
        "{caption}"
    );
}
