use super::*;
use crate::control::crazyflie::{Modes, recorded};

/// The firmware's Mellinger controller with its default gains, recorded by
/// `tools/crazyflie/record_mellinger.py`: two seconds from boot along a
/// moving circle, 1.2 s from boot along a faster figure eight with the yaw
/// through +-180 deg, hover, small and large attitude errors (to 100 deg of
/// roll, with the thrust down and up), moving setpoints, yaw near +-180
/// deg, high speed, saturated moments, a negative thrust and the reset
/// after it, the yaw-rate, quaternion, manual and fallback modes, a NaN
/// body rate, and a boot at an odd tick.
const RECORDED: &str = include_str!("../../../tests/data/crazyflie/mellinger.csv");

/// The same controller with every gain changed after its init (the
/// `CHANGED` table of the recorder): a shorter circle and a large error,
/// where the small integrator ranges bind within a few runs.
const RECORDED_GAINS: &str = include_str!("../../../tests/data/crazyflie/mellinger-gains.csv");

/// The gains `RECORDED_GAINS` was recorded with (the recorder's `CHANGED`).
const CHANGED: [(&str, f32); 19] = [
    ("mass", 0.035),
    ("mass_thrust", 120000.0),
    ("kp_xy", 0.6),
    ("kd_xy", 0.3),
    ("ki_xy", 0.4),
    ("i_range_xy", 0.003),
    ("kp_z", 2.0),
    ("kd_z", 0.7),
    ("ki_z", 0.5),
    ("i_range_z", 0.002),
    ("kr_xy", 50000.0),
    ("kw_xy", 15000.0),
    ("ki_m_xy", 4000.0),
    ("i_range_m_xy", 0.0015),
    ("kr_z", 40000.0),
    ("kw_z", 9000.0),
    ("ki_m_z", 3000.0),
    ("i_range_m_z", 0.001),
    ("kd_omega_rp", 450.0),
];

#[test]
fn every_recorded_tick_of_the_firmware_s_mellinger_matches_to_float32_roundoff() {
    let rows = RECORDED.lines().count() - 1;
    assert!(rows > 2000, "{rows} recorded ticks");
    assert_eq!(recorded::check::<Mellinger>(RECORDED), rows);
}

#[test]
fn with_every_gain_changed_the_recorded_ticks_still_match() {
    let mut checked = 0;
    for (n, case) in recorded::cases(RECORDED_GAINS).iter().enumerate() {
        let mut law = Mellinger::new();
        for (name, value) in CHANGED {
            assert!(law.set_gain(name, Vec3::repeat(value)), "{name}");
        }
        let mut control = Control::default();
        for t in case {
            law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
            assert!(
                recorded::close(&control, &t.expected),
                "case {n}, tick {}: got {control:?}, the firmware wrote {:?}",
                t.tick,
                t.expected
            );
            checked += 1;
        }
    }
    assert_eq!(checked, RECORDED_GAINS.lines().count() - 1);
}

#[test]
fn the_changed_gains_change_the_commands() {
    // Guards the test above: with the default gains the same ticks differ.
    let cases = recorded::cases(RECORDED_GAINS);
    let mut law = Mellinger::new();
    let mut control = Control::default();
    let differ = cases[1].iter().any(|t| {
        law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
        !recorded::close(&control, &t.expected)
    });
    assert!(differ);
}

#[test]
fn its_gains_are_the_ctrl_mel_parameters_with_the_firmware_s_defaults() {
    let law = Mellinger::new();
    let names: Vec<_> = Mellinger::GAINS.iter().map(|g| g.name).collect();
    assert_eq!(names.len(), 19);
    assert!(Mellinger::GAINS.iter().all(|g| g.axes == Axes::One));
    let defaults = [
        ("kp_xy", 0.4),
        ("kd_xy", 0.2),
        ("ki_xy", 0.05),
        ("i_range_xy", 2.0),
        ("kp_z", 1.25),
        ("kd_z", 0.4),
        ("ki_z", 0.05),
        ("i_range_z", 0.4),
        ("mass", 0.029),
        ("mass_thrust", 132000.0),
        ("kr_xy", 70000.0),
        ("kr_z", 60000.0),
        ("kw_xy", 20000.0),
        ("kw_z", 12000.0),
        ("ki_m_xy", 0.0),
        ("ki_m_z", 500.0),
        ("kd_omega_rp", 200.0),
        ("i_range_m_xy", 1.0),
        ("i_range_m_z", 1500.0),
    ];
    assert_eq!(names, defaults.map(|(n, _)| n));
    for (name, value) in defaults {
        assert_eq!(law.gain(name), Some(Vec3::repeat(value)), "{name}");
    }
    let mut law = law;
    assert!(law.set_gain("kr_z", Vec3::new(1.0, 2.0, 3.0)));
    assert_eq!(law.gain("kr_z"), Some(Vec3::repeat(1.0)));
    assert_eq!(law.gains.kr_z, 1.0);
    assert!(!law.set_gain("kR_z", Vec3::repeat(1.0)));
    assert_eq!(law.gain("kp"), None);
}

/// Level and still at 1 m, the setpoint 0.1 m higher with yaw `yaw` deg.
fn below(yaw: f32) -> (Setpoint, Sensors, FwState) {
    let setpoint = Setpoint {
        position: Vec3::new(0.0, 0.0, 1.1),
        attitude: Vec3::new(0.0, 0.0, yaw),
        mode: Modes::FULL_STATE,
        ..Setpoint::default()
    };
    let state = FwState {
        position: Vec3::new(0.0, 0.0, 1.0),
        quaternion: Quaternion::identity(),
        ..FwState::default()
    };
    (setpoint, Sensors::default(), state)
}

#[test]
fn it_runs_on_even_ticks_only_and_leaves_the_command_on_the_others() {
    let (setpoint, sensors, state) = below(0.0);
    let mut law = Mellinger::new();
    let mut control = Control::default();
    law.step(&mut control, &setpoint, &sensors, &state, 1);
    assert_eq!(control, Control::default());
    law.step(&mut control, &setpoint, &sensors, &state, 2);
    // m g + kp_z 0.1 m, in PWM counts: (0.029 9.81 + 0.125 + 0.05 0.1 0.002) 132000.
    let Control::Legacy { thrust, .. } = control else {
        panic!("{control:?}")
    };
    let want = (0.029 * 9.81 + 1.25 * 0.1 + 0.05 * 0.1 * 0.002) * 132000.0;
    assert!(
        (f64::from(thrust) - want).abs() < 0.02,
        "{thrust} vs {want}"
    );
    let held = control;
    let far = FwState {
        position: Vec3::new(3.0, -2.0, 0.0),
        ..state
    };
    law.step(&mut control, &setpoint, &sensors, &far, 3);
    assert_eq!(control, held);
    law.step(&mut control, &setpoint, &sensors, &far, 4);
    assert_ne!(control, held);
}

#[test]
fn a_skipped_tick_reads_a_force_torque_command_as_the_legacy_fields_of_its_bytes() {
    let (setpoint, sensors, state) = below(0.0);
    let mut law = Mellinger::new();
    let thrust_si = f32::from_bits(0x1234_8765);
    let mut control = Control::ForceTorque {
        thrust_si,
        torque: Vec3::new(f32::from_bits(0xdead_0042), 0.25, -1.0),
    };
    law.step(&mut control, &setpoint, &sensors, &state, 1);
    assert_eq!(
        control,
        Control::Legacy {
            roll: 0x8765_u16 as i16,
            pitch: 0x1234,
            yaw: 0x42,
            thrust: 0.25,
        }
    );
}

#[test]
fn the_first_run_differentiates_the_body_rate_against_rest() {
    // A steady roll rate of 10 deg/s: the first run sees it rise from the
    // zeroed memory in one step, a kick of kd_omega_rp w / dt; the second
    // sees no change.
    let (mut setpoint, _, state) = below(0.0);
    setpoint.position.z = 1.0;
    let sensors = Sensors {
        gyro: Vec3::new(10.0, 0.0, 0.0),
        ..Sensors::default()
    };
    let mut law = Mellinger::new();
    let mut control = Control::default();
    let mut roll = Vec::new();
    for tick in [2, 4] {
        law.step(&mut control, &setpoint, &sensors, &state, tick);
        let Control::Legacy { roll: r, .. } = control else {
            panic!("{control:?}")
        };
        roll.push(f64::from(r));
    }
    let rate = 10f64.to_radians();
    let kick = 200.0 * rate / 0.002;
    let damping = 20000.0 * rate;
    assert!((roll[0] + damping + kick).abs() <= 1.0, "{roll:?}");
    assert!((roll[1] + damping).abs() <= 1.0, "{roll:?}");
}

#[test]
fn a_thrust_at_or_below_zero_zeroes_the_moments_and_resets_the_integrals() {
    let (mut setpoint, sensors, mut state) = below(0.0);
    state.quaternion = Quaternion::new(0.9962, 0.0872, 0.0, 0.0);
    let mut law = Mellinger::new();
    let mut control = Control::default();
    for tick in (2..=20).step_by(2) {
        law.step(&mut control, &setpoint, &sensors, &state, tick);
    }
    assert!(law.position_integral.z > 0.0);
    assert!(law.attitude_integral.x != 0.0);
    setpoint.acceleration.z = -20.0;
    law.step(&mut control, &setpoint, &sensors, &state, 22);
    let Control::Legacy {
        roll,
        pitch,
        yaw,
        thrust,
    } = control
    else {
        panic!("{control:?}")
    };
    assert!(thrust < 0.0);
    assert_eq!((roll, pitch, yaw), (0, 0, 0));
    assert_eq!(law.position_integral, Vec3::zeros());
    assert_eq!(law.attitude_integral, Vec3::zeros());
}

#[test]
fn the_desired_attitude_is_the_commanded_heading_and_tilt() {
    let (mut setpoint, sensors, state) = below(30.0);
    let mut law = Mellinger::new();
    let mut control = Control::default();
    assert_eq!(law.desired_attitude(), None);
    law.step(&mut control, &setpoint, &sensors, &state, 2);
    let level = law.desired_attitude().expect("a desired attitude");
    assert!(
        (level - Vec3::new(0.0, 0.0, 30.0)).norm() < 1e-4,
        "{level:?}"
    );
    // Accelerating forward (x) at g tan(10 deg) tilts the nose down 10
    // deg, a legacy pitch of -10 deg, heading 0.
    setpoint.attitude.z = 0.0;
    setpoint.position.z = 1.0;
    setpoint.acceleration.x = 9.81 * 10f32.to_radians().tan();
    law.step(&mut control, &setpoint, &sensors, &state, 4);
    let tilted = law.desired_attitude().expect("a desired attitude");
    assert!(
        (tilted - Vec3::new(0.0, -10.0, 0.0)).norm() < 0.01,
        "{tilted:?}"
    );
}

#[test]
fn its_desired_attitude_asked_for_in_manual_mode_gives_the_same_axes() {
    // The desired attitude is in the setpoint's own convention: flown as a
    // manual (attitude-only) setpoint it asks for the same body axes.
    let setpoint = Setpoint {
        position: Vec3::new(0.3, -0.2, 1.2),
        velocity: Vec3::new(0.5, 0.4, 0.0),
        acceleration: Vec3::new(1.5, -2.0, 0.5),
        attitude: Vec3::new(0.0, 0.0, -140.0),
        mode: Modes::FULL_STATE,
        ..Setpoint::default()
    };
    let state = FwState {
        position: Vec3::new(0.0, 0.0, 1.0),
        quaternion: Quaternion::identity(),
        ..FwState::default()
    };
    let sensors = Sensors::default();
    let mut full = Mellinger::new();
    full.step(&mut Control::default(), &setpoint, &sensors, &state, 2);
    let attitude = full.desired_attitude().expect("a desired attitude");
    assert!(
        attitude.y.abs() > 5.0 && attitude.x.abs() > 5.0,
        "{attitude:?}"
    );
    let manual_setpoint = Setpoint {
        attitude,
        thrust: 30000.0,
        mode: Modes {
            roll: AxisMode::Absolute,
            pitch: AxisMode::Absolute,
            yaw: AxisMode::Absolute,
            ..Modes::default()
        },
        ..Setpoint::default()
    };
    let mut manual = Mellinger::new();
    manual.step(
        &mut Control::default(),
        &manual_setpoint,
        &sensors,
        &state,
        2,
    );
    let (a, b) = (full.desired_axes.unwrap(), manual.desired_axes.unwrap());
    for (u, v) in a.iter().zip(&b) {
        assert!((u - v).norm() < 1e-5, "{a:?} vs {b:?}");
    }
}
