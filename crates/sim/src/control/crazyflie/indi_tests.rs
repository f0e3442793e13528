use super::*;
use crate::control::crazyflie::{Modes, recorded};

/// The firmware's INDI through its Python bindings
/// (`tools/crazyflie/record_indi.py`): thirteen cases from boot, 5150 ticks.
/// 0: 2 s of hover at a full-state setpoint while the vehicle sways
/// (rates, angles, accelerations, position and velocity all moving);
/// 1: a still hover; 2: small attitude errors on all axes (attitude
/// setpoint, thrust given); 3: 100 deg of roll error (the command bound);
/// 4: yaw at -179 deg, its setpoint at 179 (the error is not wrapped); 5:
/// yaw at 178, its setpoint at 541 (wrapped to -179);
/// 6: roll, pitch and yaw rate modes; 7: thrust under the threshold, at
/// zero and above it, changing on skipped ticks; 8: a circling position
/// setpoint with yaw; 9: velocity setpoints; 10: far position setpoints
/// (the tilt clamp, the thrust at 60000, then at 0); 11: height held with
/// roll and pitch given as angles; 12: the yaw rate mode from a zero
/// thrust, up and back to zero.
const RECORDING: &str = include_str!("../../../tests/data/crazyflie/indi.csv");

#[test]
fn every_recorded_tick_matches_the_firmware_s_indi_to_float32_roundoff() {
    assert_eq!(recorded::check::<Indi>(RECORDING), 5150);
}

#[test]
fn the_recording_covers_the_saturations_and_the_skipped_ticks() {
    let cases = recorded::cases(RECORDING);
    assert_eq!(cases.len(), 13);
    let commands = |n: usize| cases[n].iter().map(|t| t.expected).collect::<Vec<_>>();
    let legacy = |c: &Control| match *c {
        Control::Legacy {
            roll,
            pitch,
            yaw,
            thrust,
        } => (roll, pitch, yaw, thrust),
        other => panic!("INDI writes the legacy mode, not {other:?}"),
    };
    // The roll command at its bound, the yaw error unwrapped (case 4) and
    // wrapped (case 5), and the thrust at both of its clamps (case 10).
    assert!(commands(3).iter().any(|c| legacy(c).0 == 32000));
    assert!(commands(4).iter().skip(1).all(|c| legacy(c).2 == -32000));
    assert!(commands(5).iter().skip(1).all(|c| legacy(c).2 == 32000));
    assert!(commands(10).iter().any(|c| legacy(c).3 == 60000.0));
    assert!(commands(10).iter().any(|c| legacy(c).3 == 0.0));
    // Odd ticks repeat the even tick before them while the thrust is up.
    let hover = commands(0);
    assert!(
        (2..hover.len())
            .step_by(2)
            .all(|i| hover[i] == hover[i - 1])
    );
}

#[test]
fn a_pitch_rate_left_in_flu_is_caught_by_the_recording() {
    // The check is not vacuous: the same ticks with the pitch rate's sign
    // kept (FLU instead of FRD) differ from the firmware within ten ticks.
    let case = &recorded::cases(RECORDING)[6];
    let mut law = Indi::new();
    let mut control = Control::default();
    let mut differs = false;
    for t in case.iter().take(10) {
        let mut sensors = t.sensors;
        sensors.gyro.y = -sensors.gyro.y;
        law.step(&mut control, &t.setpoint, &sensors, &t.state, t.tick);
        differs |= !recorded::close(&control, &t.expected);
    }
    assert!(differs);
}

#[test]
fn the_butterworth_filter_has_its_bilinear_coefficients_and_unit_dc_gain() {
    // 8 Hz at 500 Hz: K = tan(pi fc / fs), in f64 for the reference.
    let k = (std::f64::consts::PI * 8.0 / 500.0).tan();
    let q = BUTTERWORTH_Q as f64;
    let poly = k * k + k / q + 1.0;
    let f = Butterworth2::new(8.0, 1.0 / 500.0, 0.0);
    let near = |a: f32, b: f64| ((a as f64) - b).abs() <= 1e-6 * b.abs().max(1e-3);
    assert!(near(f.b0, k * k / poly));
    assert!(near(f.b1, 2.0 * k * k / poly));
    assert!(near(f.a1, 2.0 * (k * k - 1.0) / poly));
    assert!(near(f.a2, (k * k - k / q + 1.0) / poly));
    let mut f = f;
    let mut out = 0.0;
    for _ in 0..2000 {
        out = f.update(1.5);
    }
    assert!((out - 1.5).abs() < 1e-5, "{out}");
    assert_eq!(f.last(), out);
    // Started at a value, it holds it.
    let mut held = Butterworth2::new(8.0, 1.0 / 500.0, 2.0);
    assert!((held.update(2.0) - 2.0).abs() < 1e-6);
}

#[test]
fn every_gain_reads_its_firmware_default_and_sets() {
    let law = Indi::new();
    let one = |v: f32| Some(Vec3::new(v, v, v));
    assert_eq!(law.gain("thrust_threshold"), one(300.0));
    assert_eq!(law.gain("bound_ctrl_input"), one(32000.0));
    assert_eq!(
        law.gain("g1"),
        Some(Vec3::new(0.0066146, 0.0052125, 0.001497))
    );
    assert_eq!(law.gain("g2"), one(0.000043475));
    assert_eq!(law.gain("ref_err"), one(5.0));
    assert_eq!(law.gain("ref_rate"), one(24.0));
    assert_eq!(law.gain("act_dyn"), one(0.03149));
    assert_eq!(law.gain("filt_cutoff"), one(8.0));
    assert_eq!(law.gain("filt_cutoff_r"), one(8.0));
    assert_eq!(law.gain("k_xi"), one(1.0));
    assert_eq!(law.gain("k_dxi"), one(5.0));
    assert_eq!(law.gain("pq_clamping"), one(10.0));
    assert_eq!(law.gain("k_thr"), one(0.00024730));
    assert_eq!(law.gain("kp"), None);
    assert_eq!(*law.gains(), IndiGains::default());
    for gain in Indi::GAINS {
        let mut law = Indi::new();
        let value = Vec3::new(1.5, 2.5, 3.5);
        assert!(law.set_gain(gain.name, value), "{}", gain.name);
        let want = match gain.axes {
            Axes::One => Vec3::new(1.5, 1.5, 1.5),
            Axes::Three => value,
        };
        assert_eq!(law.gain(gain.name), Some(want), "{}", gain.name);
    }
    assert!(!Indi::new().set_gain("kp", Vec3::zeros()));
}

/// Hover at 1 m, level, with the roll 5 deg off.
fn hover_rolled() -> (Setpoint, Sensors, FwState) {
    let setpoint = Setpoint {
        position: Vec3::new(0.0, 0.0, 1.0),
        mode: Modes::FULL_STATE,
        ..Setpoint::default()
    };
    let sensors = Sensors {
        gyro: Vec3::zeros(),
        acc: Vec3::new(0.0, 0.0, 1.0),
    };
    let state = FwState {
        position: Vec3::new(0.0, 0.0, 1.0),
        attitude: Vec3::new(5.0, 0.0, 0.0),
        ..FwState::default()
    };
    (setpoint, sensors, state)
}

fn fly(law: &mut Indi, ticks: u32) -> Control {
    let (setpoint, sensors, state) = hover_rolled();
    let mut control = Control::default();
    for tick in 1..=ticks {
        law.step(&mut control, &setpoint, &sensors, &state, tick);
    }
    control
}

#[test]
fn a_thrust_threshold_above_the_hover_thrust_holds_the_commands_at_zero() {
    let mut law = Indi::new();
    let Control::Legacy { roll, thrust, .. } = fly(&mut law, 20) else {
        panic!("legacy")
    };
    assert!(roll < -1000, "a 5 deg roll is corrected: {roll}");
    assert!(thrust > 20000.0, "{thrust}");
    let mut law = Indi::new();
    law.set_gain("thrust_threshold", Vec3::new(65536.0, 0.0, 0.0));
    let Control::Legacy {
        roll,
        pitch,
        yaw,
        thrust: held,
    } = fly(&mut law, 20)
    else {
        panic!("legacy")
    };
    assert_eq!((roll, pitch, yaw), (0, 0, 0));
    assert_eq!(held, thrust, "the thrust itself still goes out");
}

#[test]
fn a_lower_tilt_clamp_bounds_the_attitude_the_position_loop_asks_for() {
    let (mut setpoint, sensors, state) = hover_rolled();
    setpoint.position = Vec3::new(0.0, 5.0, 1.0);
    let desired_roll = |clamp: f32| {
        let mut law = Indi::new();
        law.set_gain("pq_clamping", Vec3::new(clamp, 0.0, 0.0));
        let mut control = Control::default();
        for tick in 1..=2 {
            law.step(&mut control, &setpoint, &sensors, &state, tick);
        }
        law.desired_attitude().expect("INDI keeps one").x
    };
    // 5 m to the left (y up in the world): roll left, negative, held at
    // the clamp.
    assert!((desired_roll(10.0) + 10.0).abs() < 1e-4);
    assert!((desired_roll(3.0) + 3.0).abs() < 1e-4);
}

#[test]
fn a_cutoff_rebuilds_the_gyro_and_actuator_filters() {
    let mut law = Indi::new();
    let before = law.rate[0];
    law.set_gain("filt_cutoff", Vec3::new(20.0, 0.0, 0.0));
    assert_ne!(law.rate[0], before);
    assert_eq!(law.rate[0], Butterworth2::new(20.0, DT, 0.0));
    assert_eq!(law.actuator[1], Butterworth2::new(20.0, DT, 0.0));
    assert_eq!(law.rate[2], before, "yaw keeps filt_cutoff_r");
}

/// The firmware's INDI with other gains than its defaults, set by name
/// before its init (`record_indi.py --gains`): 0, every gain but the two
/// limits, at a moving position setpoint, 400 ticks; 1, the thrust
/// threshold at 30000 and the command bound at 12000, a thrust crossing
/// the threshold, 400 ticks.
const GAINS_RECORDING: &str = include_str!("../../../tests/data/crazyflie/indi-gains.csv");

#[test]
fn gains_set_by_name_fly_as_the_firmware_s_parameters() {
    let v = Vec3::new;
    let all: &[(&str, Vec3)] = &[
        ("g1", v(0.005, 0.006, 0.002)),
        ("g2", v(0.00006, 0.0, 0.0)),
        ("ref_err", v(4.0, 6.0, 3.0)),
        ("ref_rate", v(20.0, 28.0, 15.0)),
        ("act_dyn", v(0.05, 0.02, 0.04)),
        ("filt_cutoff", v(12.0, 0.0, 0.0)),
        ("filt_cutoff_r", v(5.0, 0.0, 0.0)),
        ("k_xi", v(1.5, 0.8, 2.0)),
        ("k_dxi", v(4.0, 6.0, 3.0)),
        ("pq_clamping", v(20.0, 0.0, 0.0)),
        ("k_thr", v(0.0003, 0.0, 0.0)),
    ];
    let limits: &[(&str, Vec3)] = &[
        ("thrust_threshold", v(30000.0, 0.0, 0.0)),
        ("bound_ctrl_input", v(12000.0, 0.0, 0.0)),
    ];
    let cases = recorded::cases(GAINS_RECORDING);
    assert_eq!(cases.len(), 2);
    let mut checked = 0;
    for (n, (case, gains)) in cases.iter().zip([all, limits]).enumerate() {
        let mut law = Indi::new();
        for (name, value) in gains {
            assert!(law.set_gain(name, *value), "{name}");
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
    assert_eq!(checked, 800);
}
