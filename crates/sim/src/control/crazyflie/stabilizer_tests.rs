//! The stabilizer loop with test controllers of its own: the frame
//! conversions, the sensor path, the setpoint and its 100 Hz update, the
//! motor map, hover, the cap count and the settings.

use super::*;
use crate::control::crazyflie::filter::Lpf2p;
use crate::dynamics::Wrench;
use crate::rotors::RotorLayout;
use crate::so3::from_euler_zyx;
use std::f64::consts::FRAC_PI_2;

/// A controller that writes one fixed command on every tick and keeps
/// what it was last given.
#[derive(Debug, Clone, PartialEq)]
struct Fixed {
    command: Control,
    scale: f32,
    seen: Option<(Setpoint, Sensors, FwState, u32)>,
}

impl Firmware for Fixed {
    const NAME: &'static str = "test-fixed";
    const LOOPS: &'static str = "a fixed command";
    const GAINS: &'static [Gain] = &[Gain::one("scale")];

    fn new() -> Self {
        Fixed {
            command: Control::default(),
            scale: 1.0,
            seen: None,
        }
    }

    fn gain(&self, name: &str) -> Option<Vec3> {
        (name == "scale").then(|| Vec3::repeat(self.scale))
    }

    fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
        if name != "scale" {
            return false;
        }
        self.scale = value.x;
        true
    }

    fn step(
        &mut self,
        control: &mut Control,
        setpoint: &Setpoint,
        sensors: &Sensors,
        state: &FwState,
        tick: u32,
    ) {
        *control = self.command;
        self.seen = Some((*setpoint, *sensors, *state, tick));
    }

    fn desired_attitude(&self) -> Option<Vec3> {
        Some(Vec3::new(10.0, 20.0, 30.0))
    }
}

fn with(command: Control) -> Crazyflie<Fixed> {
    let mut fixed = Fixed::new();
    fixed.command = command;
    Crazyflie::new(fixed)
}

fn legacy(thrust: f32, roll: i16, pitch: i16, yaw: i16) -> Control {
    Control::Legacy {
        roll,
        pitch,
        yaw,
        thrust,
    }
}

fn rotors(actuation: Actuation) -> Mixed {
    match actuation {
        Actuation::Rotors(mixed) => mixed,
        Actuation::Wrench(w) => panic!("a wrench {w:?}, not rotor speeds"),
    }
}

fn hold() -> Flat {
    Flat::hold(Vector3::new(0.0, 0.0, -1.0), 0.0)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn the_law_names_its_rate_gains_and_settings() {
    assert_eq!(<Crazyflie<Fixed> as ControlLaw>::NAME, "test-fixed");
    assert_eq!(<Crazyflie<Fixed> as ControlLaw>::RATE, Some(1000));
    assert_eq!(
        <Crazyflie<Fixed> as ControlLaw>::GAINS,
        [Gain::one("scale")]
    );
    assert_eq!(<Crazyflie<Fixed> as ControlLaw>::SETTINGS, SETTINGS);
    for setting in SETTINGS {
        assert!(<Crazyflie<Fixed> as ControlLaw>::gain_bound(setting.name).is_some());
    }
    // A firmware gain: not negative, and finite in f32.
    let scale = <Crazyflie<Fixed> as ControlLaw>::gain_bound("scale").unwrap();
    assert_eq!((scale.min, scale.max), (0.0, 1e6));
    assert_eq!(
        <Crazyflie<Fixed> as ControlLaw>::gain_bound("no-such"),
        None
    );
}

#[test]
fn a_level_hover_reads_as_the_firmware_reads_it() {
    let p = VehicleParams::default();
    let mut state = State::at_rest();
    state.position = Vector3::new(1.0, 2.0, -3.0);
    state.velocity = Vector3::new(0.5, -0.25, -1.0);
    let fw = firmware_state(&state, &Vector3::zeros(), p.gravity);
    assert_eq!(fw.position, Vec3::new(1.0, -2.0, 3.0));
    assert_eq!(fw.velocity, Vec3::new(0.5, 0.25, 1.0));
    assert_eq!(fw.attitude, Vec3::zeros());
    assert_eq!(fw.quaternion, Quaternion::new(1.0, 0.0, 0.0, 0.0));
    assert_eq!(fw.acc, Vec3::zeros());
    // At rest the accelerometer reads 1 g up.
    assert_eq!(
        specific_force_g(&state, &Vector3::zeros(), p.gravity),
        Vector3::new(0.0, 0.0, 1.0)
    );
    // Climbing at 0.5 g: the estimate's acceleration is +0.5 g, z up.
    let climb = Vector3::new(0.0, 0.0, -0.5 * p.gravity);
    assert_eq!(
        firmware_state(&state, &climb, p.gravity).acc,
        Vec3::new(0.0, 0.0, 0.5)
    );
    assert!(close(
        specific_force_g(&state, &climb, p.gravity).z,
        1.5,
        1e-15
    ));
}

#[test]
fn a_90_degree_yaw_east_is_minus_90_degrees_in_the_firmware() {
    let mut state = State::at_rest();
    state.rotation = from_euler_zyx(0.0, 0.0, FRAC_PI_2);
    let fw = firmware_state(&state, &Vector3::zeros(), 9.81);
    assert!(
        close(fw.attitude.z.into(), -90.0, 1e-5),
        "{:?}",
        fw.attitude
    );
    assert!(close(fw.attitude.x.into(), 0.0, 1e-6) && close(fw.attitude.y.into(), 0.0, 1e-6));
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let q = fw.quaternion;
    assert!(
        (q.w - h).abs() < 1e-7 && (q.k + h).abs() < 1e-7 && q.i == 0.0 && q.j == 0.0,
        "{q:?}"
    );
    // The nose (body x) points east: -y in the firmware's world.
    let r = firmware_rotation(&state.rotation);
    assert!(close(r[(1, 0)], -1.0, 1e-15));
}

#[test]
fn a_roll_is_the_same_angle_and_a_nose_up_pitch_is_positive_in_the_legacy_sign() {
    let mut state = State::at_rest();
    state.rotation = from_euler_zyx(30f64.to_radians(), 0.0, 0.0);
    let fw = firmware_state(&state, &Vector3::zeros(), 9.81);
    assert!(close(fw.attitude.x.into(), 30.0, 1e-5), "{:?}", fw.attitude);
    let (c, s) = (15f32.to_radians().cos(), 15f32.to_radians().sin());
    let q = fw.quaternion;
    assert!((q.w - c).abs() < 1e-7 && (q.i - s).abs() < 1e-7, "{q:?}");
    assert!(q.j.abs() < 1e-8 && q.k.abs() < 1e-8);
    // Right side down in both frames: the body's y (left) rises in the z-up world.
    assert!(firmware_rotation(&state.rotation)[(2, 1)] > 0.0);

    state.rotation = from_euler_zyx(0.0, 20f64.to_radians(), 0.0);
    let fw = firmware_state(&state, &Vector3::zeros(), 9.81);
    assert!(close(fw.attitude.y.into(), 20.0, 1e-5), "{:?}", fw.attitude);
    // The FLU pitch is -20 deg: q = (cos -10 deg, 0, sin -10 deg, 0), nose up.
    let q = fw.quaternion;
    let (c, s) = (10f32.to_radians().cos(), 10f32.to_radians().sin());
    assert!((q.w - c).abs() < 1e-7 && (q.j + s).abs() < 1e-7, "{q:?}");
    assert!(firmware_rotation(&state.rotation)[(2, 0)] > 0.0);
    // Back from the firmware's angles to the same rotation.
    let back = rotation_from_firmware(&fw.attitude);
    assert!((back - state.rotation).abs().max() < 1e-6);
}

#[test]
fn the_gyro_reads_a_step_of_body_rate_through_the_80_hz_filter() {
    let p = VehicleParams::default();
    let mut law = with(Control::default());
    let mut state = State::at_rest();
    state.body_rate = Vector3::new(1.0, 0.5, -0.25);
    let truth = [1.0f64, -0.5, 0.25].map(|w| w.to_degrees() as f32);
    let mut filters = [Lpf2p::new(1000.0, 80.0); 3];
    for tick in 1..=60 {
        law.command(&p, &state, &hold());
        let gyro = law.last_tick().sensors.gyro;
        for axis in 0..3 {
            assert_eq!(gyro[axis], filters[axis].apply(truth[axis]), "tick {tick}");
        }
    }
    // A second-order filter: the first tick reads a small part of the step,
    // 60 ticks (about five time constants) all of it.
    let gyro = law.last_tick().sensors.gyro;
    for axis in 0..3 {
        assert!(
            (gyro[axis] - truth[axis]).abs() < 1e-3 * truth[axis].abs(),
            "{gyro:?}"
        );
    }
    let mut fresh = with(Control::default());
    fresh.command(&p, &state, &hold());
    assert!(fresh.last_tick().sensors.gyro.x < 0.1 * truth[0]);
    // Unfiltered where the cutoff is 0.
    let mut raw = with(Control::default());
    assert!(raw.set_gain("gyro_cutoff", Vector3::repeat(0.0)));
    raw.command(&p, &state, &hold());
    assert_eq!(raw.last_tick().sensors.gyro, Vec3::from(truth));
}

#[test]
fn the_accelerometer_reads_the_velocitys_change_over_the_tick() {
    let p = VehicleParams::default();
    let mut law = with(Control::default());
    assert!(law.set_gain("acc_cutoff", Vector3::repeat(0.0)));
    let mut state = State::at_rest();
    law.command(&p, &state, &hold());
    assert_eq!(law.last_tick().sensors.acc, Vec3::new(0.0, 0.0, 1.0));
    // 1 mm/s more northward after 1 ms: 1 m/s^2 forward.
    state.velocity.x = 1e-3;
    law.command(&p, &state, &hold());
    let acc = law.last_tick().sensors.acc;
    assert!(
        (acc.x - (1.0 / p.gravity) as f32).abs() < 1e-6 && acc.z == 1.0,
        "{acc:?}"
    );
    assert!((law.last_tick().state.acc.x - acc.x).abs() < 1e-6);
}

#[test]
fn the_setpoint_is_null_until_tick_10_and_then_updated_at_100_hz() {
    let p = VehicleParams::default();
    let mut law = with(Control::default());
    let state = State::at_rest();
    let mut reference = Flat {
        position: Vector3::new(1.0, 2.0, -3.0),
        velocity: Vector3::new(0.1, 0.2, -0.3),
        acceleration: Vector3::new(0.5, -0.5, -1.0),
        jerk: Vector3::new(0.0, 2.0, 0.0),
        snap: Vector3::zeros(),
        yaw: 0.5,
        yaw_rate: 0.2,
        yaw_acceleration: 0.0,
    };
    for tick in 1..=9 {
        law.command(&p, &state, &reference);
        let (setpoint, _, _, seen) = law.firmware.seen.unwrap();
        assert_eq!((seen, setpoint), (tick, Setpoint::default()));
    }
    law.command(&p, &state, &reference);
    let (setpoint, ..) = law.firmware.seen.unwrap();
    assert_eq!(setpoint, full_state_setpoint(&reference));
    assert_eq!(setpoint.mode, Modes::FULL_STATE);
    assert_eq!(setpoint.position, Vec3::new(1.0, -2.0, 3.0));
    assert_eq!(setpoint.velocity, Vec3::new(0.1, -0.2, 0.3));
    assert_eq!(setpoint.acceleration, Vec3::new(0.5, 0.5, 1.0));
    assert_eq!(setpoint.jerk, Vec3::new(0.0, -2.0, 0.0));
    assert!((setpoint.attitude.z - (-0.5f32).to_degrees()).abs() < 1e-5);
    let first = setpoint;
    reference.position.x = 5.0;
    for _ in 11..=19 {
        law.command(&p, &state, &reference);
        assert_eq!(law.firmware.seen.unwrap().0, first);
    }
    law.command(&p, &state, &reference);
    assert_eq!(law.firmware.seen.unwrap().0.position.x, 5.0);
}

#[test]
fn the_setpoints_body_rates_are_the_flat_trajectorys() {
    // Hovering, turning at 0.1 rad/s east of north: -0.1 rad/s about z up.
    let mut flat = hold();
    flat.yaw_rate = 0.1;
    let sp = full_state_setpoint(&flat);
    assert_eq!(sp.attitude_rate.x, 0.0);
    assert_eq!(sp.attitude_rate.y, 0.0);
    assert!((sp.attitude_rate.z - (-0.1f32).to_degrees()).abs() < 1e-5);
    // A forward jerk at hover pitches the nose down (positive about y left)
    // at |j| / g.
    let mut flat = hold();
    flat.jerk = Vector3::new(1.0, 0.0, 0.0);
    let sp = full_state_setpoint(&flat);
    assert!(
        (sp.attitude_rate.y - (1.0 / 9.81f32).to_degrees()).abs() < 1e-5,
        "{sp:?}"
    );
    assert!(sp.attitude_rate.x.abs() < 1e-6);
    // A jerk east rolls it right: negative about x forward... in FLU the
    // right side goes down, which is positive about x.
    let mut flat = hold();
    flat.jerk = Vector3::new(0.0, 1.0, 0.0);
    let sp = full_state_setpoint(&flat);
    assert!(
        (sp.attitude_rate.x - (1.0 / 9.81f32).to_degrees()).abs() < 1e-5,
        "{sp:?}"
    );
}

/// The body moment (FRD, N m) of quadframe rotor speeds `rpm` with spin
/// signs `spin`.
fn moment(p: &VehicleParams, rpm: &[f64; 4], spin: [f64; 4]) -> Vector3<f64> {
    let layout = RotorLayout::of(p);
    let mut tau = Vector3::zeros();
    for i in 0..4 {
        let thrust = p.thrust_coefficient * rpm[i] * rpm[i];
        tau += layout.positions[i].cross(&Vector3::new(0.0, 0.0, -thrust));
        tau.z += spin[i] * p.moment_coefficient * rpm[i] * rpm[i];
    }
    tau
}

/// The Crazyflie's spin senses in quadframe's rotor order and sign
/// convention (reaction moment along body e3, down): M1 (rotor 1) and M3
/// (rotor 3) spin counter-clockwise seen from above, so their drag turns
/// the body clockwise, `+e3`.
const CRAZYFLIE_SPIN: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

#[test]
fn roll_pitch_and_yaw_commands_turn_the_body_the_firmwares_way() {
    let p = VehicleParams::default();
    let state = State::at_rest();
    let quadframe = RotorLayout::of(&p).spin_signs;
    let crazyflie = RotorLayout::of(&VehicleParams {
        spin: crate::params::RotorSpin::Crazyflie,
        ..p
    })
    .spin_signs;
    assert_eq!(crazyflie, CRAZYFLIE_SPIN);
    let base = {
        let mut law = with(legacy(40_000.0, 0, 0, 0));
        rotors(law.command(&p, &state, &hold())).rpm
    };
    assert!(base.iter().all(|&r| r == base[0]));
    assert_eq!(moment(&p, &base, CRAZYFLIE_SPIN), Vector3::zeros());
    // Legacy: roll right side down (+x FRD), pitch nose up (+y FRD, the
    // legacy sign), yaw nose right (+z FRD, the firmware's negated yaw).
    // Force/torque in FLU: +x right side down, +y nose down, +z nose left.
    let cases = [
        (legacy(40_000.0, 2_000, 0, 0), Vector3::x(), false),
        (legacy(40_000.0, 0, 2_000, 0), Vector3::y(), false),
        (legacy(40_000.0, 0, 0, 2_000), Vector3::z(), true),
        (torque(Vec3::new(1e-3, 0.0, 0.0)), Vector3::x(), false),
        (torque(Vec3::new(0.0, 1e-3, 0.0)), -Vector3::y(), false),
        (torque(Vec3::new(0.0, 0.0, 1e-4)), -Vector3::z(), true),
    ];
    for (command, axis, is_yaw) in cases {
        let mut law = with(command);
        let rpm = rotors(law.command(&p, &state, &hold())).rpm;
        let tau = moment(&p, &rpm, CRAZYFLIE_SPIN);
        let along = tau.dot(&axis);
        let across = (tau - axis * along).norm();
        assert!(along > 0.0 && across < 1e-9 * along, "{command:?}: {tau:?}");
        // A vehicle with the Crazyflie's spin senses is the firmware's;
        // the report's rotors spin the other way: the same speeds give the
        // opposite yaw moment, and the same roll and pitch moments.
        assert_eq!(moment(&p, &rpm, crazyflie), tau);
        let own = moment(&p, &rpm, quadframe);
        let expected = if is_yaw { -along } else { along };
        assert!(
            close(own.dot(&axis), expected, 1e-12 * along.abs()),
            "{command:?}: {own:?}"
        );
    }
}

fn torque(torque: Vec3) -> Control {
    Control::ForceTorque {
        thrust_si: 0.3,
        torque,
    }
}

#[test]
fn the_pwm_of_quadframes_hover_speed_holds_the_vehicle() {
    let p = VehicleParams::default();
    let map = PwmMap::GYM;
    let hover_rpm = (p.mass * p.gravity / (4.0 * p.thrust_coefficient)).sqrt();
    let pwm = map.pwm_for(hover_rpm).round();
    let mut law = with(legacy(pwm as f32, 0, 0, 0));
    let mixed = rotors(law.command(&p, &State::at_rest(), &hold()));
    assert_eq!(mixed.saturated, [false; 4]);
    let wrench = Wrench::from_rotors(&p, &RotorLayout::of(&p), &mixed.rpm);
    // Within half a PWM count of the speed: 2 * 0.5 * 0.2685 / 14,480 of the weight.
    let weight = p.mass * p.gravity;
    assert!(
        (wrench.thrust_total - weight).abs() < 2e-5 * weight,
        "{wrench:?}"
    );
    assert!(wrench.torque.norm() < 1e-18, "{wrench:?}");
}

#[test]
fn capped_ticks_are_counted_and_their_rotors_marked() {
    let p = VehicleParams::default();
    let mut law = with(legacy(65_000.0, 4_000, 0, 0));
    for _ in 0..7 {
        let mixed = rotors(law.command(&p, &State::at_rest(), &hold()));
        // M3 and M4 (rotors 3 and 2) at 67,000, over full scale: all four
        // lowered by 1,465.
        assert_eq!(mixed.saturated, [false, true, true, false]);
    }
    assert_eq!(law.capped_ticks(), 7);
    assert!(law.last_tick().capped);
    assert_eq!(law.last_tick().pwm, [61_535, 61_535, 65_535, 65_535]);
    // No thrust at all: the motors at PWM 0, below the map's range.
    let mut off = with(Control::default());
    let mixed = rotors(off.command(&p, &State::at_rest(), &hold()));
    assert_eq!(mixed.saturated, [true; 4]);
    assert_eq!(mixed.rpm, [PwmMap::GYM.rpm(20_000).0; 4]);
    assert_eq!(off.capped_ticks(), 0);
}

#[test]
fn the_battery_compensation_follows_the_filtered_voltage() {
    let p = VehicleParams::default();
    let mut law = with(legacy(36_000.0, 0, 0, 0));
    assert!(law.set_gain("battery_voltage", Vector3::repeat(3.7)));
    assert_eq!(
        law.gain("battery_voltage"),
        Some(Vector3::repeat(3.7f32 as f64))
    );
    let mut battery = power::BatteryFilter::default();
    for _ in 0..20 {
        law.command(&p, &State::at_rest(), &hold());
        let supply = battery.update(3.7);
        let expected = power::compensate([36_000; 4], supply);
        assert_eq!(law.last_tick().uncapped, expected);
    }
    // At 4.2 V (the filter's start) the recorded firmware gives 35,861.
    let mut full = with(legacy(36_000.0, 0, 0, 0));
    full.set_gain("battery_voltage", Vector3::repeat(4.2));
    full.command(&p, &State::at_rest(), &hold());
    assert_eq!(full.last_tick().pwm, [35_861; 4]);
}

#[test]
fn settings_and_gains_are_read_and_written_by_name() {
    let mut law = with(Control::default());
    assert_eq!(law.gain("pwm_slope"), Some(Vector3::repeat(0.2685)));
    for (name, value) in [("pwm_slope", 0.326536), ("pwm_offset", 3374.95)] {
        assert!(law.set_gain(name, Vector3::repeat(value)));
    }
    assert_eq!(law.settings().pwm_map, PwmMap::CRAZYSWARM2);
    assert!(law.set_gain("gyro_bias", Vector3::new(1.0, 2.0, 3.0)));
    assert_eq!(law.gain("gyro_bias"), Some(Vector3::new(1.0, 2.0, 3.0)));
    assert!(law.set_gain("scale", Vector3::repeat(2.5)));
    assert_eq!(law.gain("scale"), Some(Vector3::repeat(2.5)));
    assert_eq!(law.firmware.scale, 2.5);
    assert!(!law.set_gain("nonsense", Vector3::zeros()));
    assert_eq!(law.gain("nonsense"), None);
}

#[test]
fn sensor_noise_is_seeded_and_off_by_default() {
    let p = VehicleParams::default();
    let run = |seed: f64, sigma: f64| {
        let mut law = with(Control::default());
        law.set_gain("gyro_noise", Vector3::repeat(sigma));
        law.set_gain("acc_noise", Vector3::repeat(sigma / 100.0));
        law.set_gain("noise_seed", Vector3::repeat(seed));
        (0..200)
            .map(|_| {
                law.command(&p, &State::at_rest(), &hold());
                law.last_tick().sensors
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(3.0, 2.0), run(3.0, 2.0));
    assert_ne!(run(3.0, 2.0), run(4.0, 2.0));
    assert!(run(3.0, 0.0).iter().all(|s| s.gyro == Vec3::zeros()));
    // White noise of 2 deg/s through the 80 Hz filter: about
    // 2 sqrt(pi/2 * 80 / 500) = 1 deg/s left.
    let noisy = run(3.0, 2.0);
    let rms = (noisy.iter().map(|s| s.gyro.x * s.gyro.x).sum::<f32>() / 200.0).sqrt();
    assert!(rms > 0.5 && rms < 1.5, "{rms}");
    // A bias passes the filter unchanged in the steady state.
    let mut biased = with(Control::default());
    biased.set_gain("gyro_bias", Vector3::new(0.5, 0.0, 0.0));
    for _ in 0..100 {
        biased.command(&p, &State::at_rest(), &hold());
    }
    assert!((biased.last_tick().sensors.gyro.x - 0.5).abs() < 1e-5);
}

#[test]
fn the_sample_shows_the_controllers_desired_attitude_in_quadframes_frame() {
    let p = VehicleParams::default();
    let law = with(Control::default());
    let mut state = State::at_rest();
    state.position = Vector3::new(0.5, 0.0, -1.5);
    let shown = law.sample(&p, &state, &hold());
    assert_eq!(shown.position_error, Vector3::new(0.5, 0.0, -0.5));
    // Roll 10, legacy pitch 20 (nose up), firmware yaw 30 (nose left):
    // quadframe's roll 10, pitch 20, yaw -30 deg.
    let expected = from_euler_zyx(10f64.to_radians(), 20f64.to_radians(), -30f64.to_radians());
    assert!((shown.desired_rotation - expected).abs().max() < 1e-6);
    assert!(shown.attitude_error.norm() > 0.1);
    state.rotation = expected;
    assert!(law.sample(&p, &state, &hold()).attitude_error.norm() < 1e-6);
}

/// An altitude-hold P-D law on the setpoint's z at 100 Hz, in legacy or
/// force/torque mode, with no attitude command.
#[derive(Debug, Clone, PartialEq)]
struct Altitude {
    force_torque: bool,
}

impl Firmware for Altitude {
    const NAME: &'static str = "test-altitude";
    const LOOPS: &'static str = "altitude at 1000 Hz";
    const GAINS: &'static [Gain] = &[];

    fn new() -> Self {
        Altitude {
            force_torque: false,
        }
    }

    fn gain(&self, _: &str) -> Option<Vec3> {
        None
    }

    fn set_gain(&mut self, _: &str, _: Vec3) -> bool {
        false
    }

    fn step(
        &mut self,
        control: &mut Control,
        setpoint: &Setpoint,
        _: &Sensors,
        state: &FwState,
        tick: u32,
    ) {
        if !runs_at(100, tick) || setpoint.mode.z != super::super::AxisMode::Absolute {
            return;
        }
        let error = setpoint.position.z - state.position.z;
        // About 16 m/s^2 per m and 8 per m/s at quadframe's hover on the
        // gym map: 3.64e-4 m/s^2 a PWM count, 1.34 N of thrust a newton of
        // thrust_si.
        *control = if self.force_torque {
            Control::ForceTorque {
                thrust_si: 0.284 + 0.322 * error - 0.161 * state.velocity.z,
                torque: Vec3::zeros(),
            }
        } else {
            legacy(
                38_770.0 + 44_000.0 * error - 22_000.0 * state.velocity.z,
                0,
                0,
                0,
            )
        };
    }
}

#[test]
fn an_altitude_law_through_the_loop_climbs_to_its_setpoint_in_either_mode() {
    use crate::dynamics::Model;
    use crate::integrator::Integrator;
    let p = VehicleParams::default();
    let model = Model::new(p);
    let layout = RotorLayout::of(&p);
    for force_torque in [false, true] {
        let mut law = Crazyflie::new(Altitude { force_torque });
        let mut state = State::at_rest();
        state.position.z = -0.9;
        let reference = hold();
        for _ in 0..4000 {
            let mixed = rotors(law.command(&p, &state, &reference));
            let wrench = Wrench::from_rotors(&p, &layout, &mixed.rpm);
            state = Integrator::Rkmk4.step(&model, &state, &wrench, 1e-3);
        }
        // Up is -z in NED, +z for the firmware: the law climbed 0.1 m.
        assert!(
            (state.position.z + 1.0).abs() < 2e-3,
            "{force_torque}: {state:?}"
        );
        assert!(state.velocity.norm() < 1e-2, "{force_torque}: {state:?}");
        assert_eq!(law.capped_ticks(), 0);
    }
}
