use super::*;
use crate::control::crazyflie::{Modes, recorded};

/// The firmware's PID at its cf2 defaults, recorded by
/// `tools/crazyflie/record_pid.py` (each case a fresh boot): a 2.2 s hover
/// from boot that settles 0.1 m up; ticks 1..30 (nothing until tick 10,
/// then the attitude loops alone between position ticks); a run starting
/// at tick 501; small attitude errors; a setpoint moving on a circle while
/// yawing; roll to +-100 deg (saturated commands); the yaw across +-180 deg
/// on both sides; 6 m/s, 10 m off, the setpoint far above then far below
/// (velocity, tilt and thrust limits); a run through every setpoint mode
/// (velocity in world and body frames with a yaw rate, x alone, attitude,
/// rates, a zero thrust); the yaw from a quaternion setpoint.
const RECORDED: &str = include_str!("../../../tests/data/crazyflie/pid.csv");

/// The same firmware with gains set before its first tick (see
/// `GAINS` in `record_pid.py`), the attitude and rate loops' derivative
/// filters on.
const RECORDED_GAINS: &str = include_str!("../../../tests/data/crazyflie/pid-gains.csv");

/// Twelve ticks from boot recorded before this controller existed.
const BOOT: &str = include_str!("../../../tests/data/crazyflie/pid-boot.csv");

#[test]
fn the_controller_gives_the_firmware_s_commands_at_every_recorded_tick() {
    let checked = recorded::check::<Pid>(RECORDED);
    assert_eq!(checked, 7390);
    assert_eq!(recorded::check::<Pid>(BOOT), 12);
}

#[test]
fn the_recordings_cover_the_saturations_and_modes_they_claim() {
    let cases = recorded::cases(RECORDED);
    let ticks = || cases.iter().flatten();
    let legacy = |c: &Control| match *c {
        Control::Legacy {
            roll,
            pitch,
            yaw,
            thrust,
        } => (roll, pitch, yaw, thrust),
        Control::ForceTorque { .. } => panic!("the PID writes legacy commands"),
    };
    assert!(ticks().any(|t| legacy(&t.expected).0 == i16::MAX));
    assert!(ticks().any(|t| legacy(&t.expected).0 == -i16::MAX));
    assert!(ticks().any(|t| legacy(&t.expected).3 == 65535.0));
    assert!(ticks().any(|t| legacy(&t.expected).3 == 20000.0));
    assert!(ticks().any(|t| t.state.attitude.x > 99.0));
    assert!(ticks().any(|t| t.state.attitude.z > 179.0));
    assert!(ticks().any(|t| t.state.attitude.z < -179.0));
    assert!(ticks().any(|t| t.tick % 2 == 1 && legacy(&t.expected).3 > 0.0));
    assert!(ticks().any(|t| t.setpoint.mode.roll == AxisMode::Velocity));
    assert!(ticks().any(|t| t.setpoint.velocity_body));
    assert!(ticks().any(|t| t.setpoint.mode.quat == AxisMode::Absolute));
    assert!(cases.iter().any(|c| c.len() >= 2000 && c[0].tick == 1));
    assert!(cases.iter().any(|c| c[0].tick % 2 == 1 && c[0].tick > 1));
}

#[test]
fn gains_set_before_the_first_tick_give_the_firmware_s_commands_with_those_gains() {
    let mut pid = Pid::new();
    let set = |pid: &mut Pid, name: &str, value: Vec3| {
        assert!(pid.set_gain(name, value), "{name}");
        assert_eq!(pid.gain(name), Some(value), "{name}");
    };
    set(&mut pid, "att_kp", Vec3::new(7.0, 6.0, 6.0));
    set(&mut pid, "att_ki", Vec3::new(3.0, 2.0, 1.0));
    set(&mut pid, "att_kd", Vec3::new(0.0, 0.0, 0.2));
    set(&mut pid, "rate_kd", Vec3::new(3.0, 2.5, 0.0));
    set(&mut pid, "rate_ki", Vec3::new(500.0, 500.0, 20.0));
    set(&mut pid, "rate_i_limit", Vec3::new(10.0, 33.3, 166.7));
    set(&mut pid, "vel_kp", Vec3::new(20.0, 25.0, 25.0));
    set(&mut pid, "vel_kd", Vec3::new(0.1, 0.0, 0.5));
    set(&mut pid, "pos_kd", Vec3::new(0.0, 0.0, 0.2));
    set(&mut pid, "pos_ki", Vec3::new(0.3, 0.0, 0.5));
    set(&mut pid, "pos_i_limit", Vec3::new(0.05, 5000.0, 5000.0));
    set(&mut pid, "pos_kff", Vec3::new(0.0, 0.0, 0.1));
    set(&mut pid, "thrust_base", Vec3::repeat(38000.0));
    set(&mut pid, "thrust_min", Vec3::repeat(15000.0));
    set(&mut pid, "att_filter_enable", Vec3::repeat(1.0));
    set(&mut pid, "att_filter_cutoff", Vec3::repeat(12.0));
    set(&mut pid, "rate_filter_enable", Vec3::repeat(1.0));
    set(&mut pid, "rate_filter_cutoff", Vec3::new(30.0, 25.0, 40.0));

    let mut checked = 0;
    for case in recorded::cases(RECORDED_GAINS) {
        let mut law = pid.clone();
        let mut control = Control::default();
        for t in &case {
            law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
            assert!(
                recorded::close(&control, &t.expected),
                "tick {}: got {control:?}, the firmware wrote {:?}",
                t.tick,
                t.expected
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 1000);

    // And at the defaults the same run differs from the firmware's.
    let case = &recorded::cases(RECORDED_GAINS)[0];
    let mut law = Pid::new();
    let mut control = Control::default();
    let differs = case.iter().any(|t| {
        law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
        !recorded::close(&control, &t.expected)
    });
    assert!(differs);
}

#[test]
fn every_gain_reads_back_what_was_set_in_its_shape() {
    for gain in Pid::GAINS {
        let mut pid = Pid::new();
        let default = pid.gain(gain.name).expect(gain.name);
        // A filter switch reads back as 1 (on) or 0 (off).
        let switch = gain.name.ends_with("_enable");
        let value = match gain.axes {
            Axes::Three => Vec3::new(1.5, 2.5, 3.5),
            Axes::One if switch => Vec3::repeat(1.0),
            Axes::One => Vec3::repeat(7.0),
        };
        assert!(pid.set_gain(gain.name, value), "{}", gain.name);
        assert_eq!(pid.gain(gain.name), Some(value), "{}", gain.name);
        assert_ne!(default, value, "{}", gain.name);
        if gain.axes == Axes::One && !switch {
            // A one-value gain takes `value.x`.
            pid.set_gain(gain.name, Vec3::new(4.0, 9.0, 9.0));
            assert_eq!(
                pid.gain(gain.name),
                Some(Vec3::repeat(4.0)),
                "{}",
                gain.name
            );
        }
    }
    let mut pid = Pid::new();
    assert_eq!(pid.gain("pos_kq"), None);
    assert!(!pid.set_gain("pos_kq", Vec3::zeros()));
    assert!(!pid.set_gain("kp", Vec3::zeros()));
    // The firmware's `uint16_t` counts: truncated and held in range.
    pid.set_gain("thrust_base", Vec3::repeat(70000.5));
    assert_eq!(pid.gain("thrust_base"), Some(Vec3::repeat(65535.0)));
    pid.set_gain("thrust_min", Vec3::repeat(12345.9));
    assert_eq!(pid.gain("thrust_min"), Some(Vec3::repeat(12345.0)));
}

/// A hover state at 1 m, level, with a full-state setpoint at it.
fn hover() -> (Setpoint, Sensors, FwState) {
    let setpoint = Setpoint {
        position: Vec3::new(0.0, 0.0, 1.0),
        mode: Modes::FULL_STATE,
        ..Setpoint::default()
    };
    let state = FwState {
        position: Vec3::new(0.0, 0.0, 1.0),
        ..FwState::default()
    };
    (setpoint, Sensors::default(), state)
}

#[test]
fn the_yaw_setpoint_in_yaw_rate_mode_stays_within_the_yaw_max_delta_of_the_estimate() {
    let (mut setpoint, sensors, mut state) = hover();
    setpoint.mode.yaw = AxisMode::Velocity;
    setpoint.attitude_rate.z = 1000.0;
    state.attitude.z = 170.0;
    let mut pid = Pid::new();
    assert!(pid.set_gain("yaw_max_delta", Vec3::repeat(15.0)));
    let mut control = Control::default();
    for tick in 1..=200 {
        pid.step(&mut control, &setpoint, &sensors, &state, tick);
    }
    // 170 + 15, wrapped.
    let yaw = pid.desired_attitude().unwrap().z;
    assert!((yaw - -175.0).abs() < 1e-4, "{yaw}");

    // Without the limit it runs on at 1000 deg/s, 2 deg an attitude tick,
    // from the estimate that each tick without thrust resets it to: the
    // attitude ticks 10, 12, 14 and 16 after the last reset at tick 9.
    let mut free = Pid::new();
    let mut control = Control::default();
    for tick in 1..=16 {
        free.step(&mut control, &setpoint, &sensors, &state, tick);
    }
    let yaw = free.desired_attitude().unwrap().z;
    assert!((yaw - 178.0).abs() < 1e-4, "{yaw}");
}

#[test]
fn a_fresh_controller_outputs_nothing_until_its_first_position_tick() {
    let (setpoint, sensors, mut state) = hover();
    state.attitude.x = 10.0;
    let mut pid = Pid::new();
    let mut control = Control::default();
    for tick in 1..=9 {
        pid.step(&mut control, &setpoint, &sensors, &state, tick);
        assert_eq!(control, Control::default(), "tick {tick}");
    }
    pid.step(&mut control, &setpoint, &sensors, &state, 10);
    let Control::Legacy { roll, thrust, .. } = control else {
        panic!("legacy")
    };
    assert!(roll < 0 && thrust == 36000.0, "{control:?}");
    // An odd tick keeps the commands.
    let before = control;
    pid.step(&mut control, &setpoint, &sensors, &state, 11);
    assert_eq!(control, before);
}

#[test]
fn a_derivative_filter_without_a_valid_cutoff_gives_a_zero_derivative() {
    // The firmware leaves a filter with a cutoff at or below zero unset,
    // its coefficients zero (its output 0); one with a NaN cutoff outputs
    // NaN, which the PID takes as 0.
    for cutoff in [0.0, -5.0, f32::NAN] {
        let filter = DerivativeFilter::new(true, 500.0, cutoff);
        let mut pid = Loop::new([0.0, 0.0, 1.0, 0.0], 0.0, 0.002, filter);
        for measured in [1.0, 3.0, -2.0] {
            assert_eq!(pid.update(0.0, measured, 0.0, false), 0.0, "{cutoff}");
        }
    }
    // Off, or at a valid cutoff, the same loop passes the derivative on.
    let mut pid = Loop::new([0.0, 0.0, 1.0, 0.0], 0.0, 0.002, DerivativeFilter::Off);
    assert_eq!(pid.update(0.0, 1.0, 0.0, false), -1.0 / 0.002);
    let filter = DerivativeFilter::new(true, 500.0, 30.0);
    let mut pid = Loop::new([0.0, 0.0, 1.0, 0.0], 0.0, 0.002, filter);
    assert!(pid.update(0.0, 1.0, 0.0, false) < 0.0);
}

/// The position loops' derivative filters (100 Hz, 20 Hz cutoff) took
/// ulps off the firmware's: built from constants, their `tan` was folded
/// by the compiler instead of computed by the C library's `tanf`.
#[test]
fn a_filter_built_from_constants_has_the_firmware_s_coefficients() {
    // b0 of the firmware's filter at 100 Hz with a 20 Hz cutoff, read from
    // its bindings: the first output for a unit step from rest.
    let mut filter = Lpf2p::new(100.0, 20.0);
    assert_eq!(filter.apply(1.0), 0.206_572_12_f32);
}
