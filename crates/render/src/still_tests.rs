//! Unit tests of `still.rs`.

use super::*;

#[test]
fn pose_times_are_evenly_spaced_and_include_both_ends() {
    assert_eq!(pose_indices(61, 4), vec![0, 20, 40, 60]);
    assert_eq!(pose_indices(61, 1), vec![0]);
    assert_eq!(pose_indices(3, 8), vec![0, 1, 2]);
    assert_eq!(pose_indices(u64::MAX, usize::MAX).len(), MAX_COUNT);
}

#[test]
fn a_layout_of_plain_data_has_the_poses_title_and_legend() {
    let params = VehicleParams::default();
    let path: Vec<TracePoint> = (0..=100)
        .map(|k| TracePoint {
            t: f64::from(k) * 0.01,
            position: Vector3::new(f64::from(k) * 0.02, 0.0, -f64::from(k) * 0.01),
        })
        .collect();
    let poses: Vec<PoseSample> = [0, 50, 100]
        .iter()
        .map(|&k| PoseSample {
            t: path[k].t,
            position: path[k].position,
            rotation: Matrix3::identity(),
            desired_rotation: None,
            saturated: [false; 4],
            angular_velocity: None,
            thrust: None,
        })
        .collect();
    let input = StillInput {
        name: "climb",
        description: "ω = 2 rad/s about b3, tilted 30°",
        integrator: "rkmk4",
        step: 0.001,
        params: &params,
        initial_position: Vector3::zeros(),
        poses: &poses,
        path: &path,
        reference: &[],
        world: &StillWorld::default(),
    };
    let options = RenderOptions {
        width: 1600,
        height: 900,
        ..RenderOptions::default()
    };
    let still = layout(&input, &options).unwrap();
    assert_eq!(still.content.poses.len(), 3);
    assert_eq!(still.times, vec![0.0, 0.5, 1.0]);
    assert!(still.spread.is_none());
    // The short line first, then the details (`--title full`).
    assert_eq!(still.content.overlay[0], "climb: 3 poses over 1 s");
    assert!(still.content.overlay[1].starts_with("rkmk4, step 0.001 s"));
    assert_eq!(still.stage.overlay_lines, 1);
    assert!(
        still
            .content
            .overlay
            .iter()
            .any(|l| l.contains('ω') && l.contains('°'))
    );
    // The legend: the path, the axes, the rotors, the grid.
    let marks = still.stage.legend_marks.as_ref().unwrap();
    assert_eq!(marks.len(), 4, "{marks:?}");
}
