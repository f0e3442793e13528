//! The Crazyflie's stabilizer loop around one of its firmware controllers,
//! as a quadframe control law ([`Crazyflie`]): each [`ControlLaw::command`]
//! is one tick of the firmware's 1 kHz loop (`stabilizer.c:286-383`),
//! counted from 1 (`stabilizer.c:305`). A tick:
//!
//! 1. reads the sensors: the true body rates (deg/s, FLU) and specific
//!    force (g, FLU), each with an optional bias and seeded white noise,
//!    through the firmware's second-order low-pass filters, 80 Hz for the
//!    gyro and 30 Hz for the accelerometer at 1 kHz
//!    (`sensors_bmi088_bmp3xx.c:140-141,546-547`);
//! 2. takes the true state as the state estimate (no estimator is
//!    modelled), in the firmware's frames ([`firmware_state`]);
//! 3. on the ticks where the high-level commander runs (100 Hz: ticks 10,
//!    20, ...; `stabilizer_types.h:367,374`, `crtp_commander_high_level.c:347`)
//!    writes the setpoint from quadframe's reference sample
//!    ([`full_state_setpoint`]); before tick 10 the setpoint is the
//!    commander's null setpoint (all zero, every axis disabled,
//!    `commander.c:41-44,61`), and between updates it holds;
//! 4. runs the controller ([`Firmware::step`]), which updates the command
//!    on the ticks its loops run and leaves it on the others;
//! 5. distributes the command to the motors, compensates for the battery
//!    where a voltage is set, and caps ([`power`]);
//! 6. turns each motor's PWM into its rotor's speed ([`PwmMap`]) and
//!    hands the four speeds to quadframe in its rotor order
//!    ([`MOTOR_OF_ROTOR`]).
//!
//! Frames. quadframe: world NED, body FRD, rad. The firmware: world x
//! forward (north), y left (west), z up; body FLU; deg. Both changes are
//! the reflection `S = diag(1, -1, -1)`, so a vector `v` is `S v` and the
//! body-to-world rotation `R` is `S R S`. The firmware's roll is
//! quadframe's roll `phi`, its yaw is `-psi`, and its legacy pitch (the
//! FLU pitch negated) is quadframe's pitch `theta`: nose up is positive
//! in both.
//!
//! The motors: the firmware's M1 front-right, M2 back-right, M3
//! back-left, M4 front-left (`power_distribution_quadrotor.c:90-93,105-108`),
//! are quadframe's rotors 1, 4, 3 and 2 (front-right, front-left,
//! rear-left, rear-right). The firmware's mixers make M1 and M3 spin
//! counter-clockwise seen from above and M2 and M4 clockwise (a yaw
//! torque about z up speeds up M2 and M4); quadframe's layout
//! (`rotors.rs`) spins its front-right and rear-left rotors clockwise:
//! the mirror image. Roll and pitch act as on a Crazyflie; a yaw command
//! turns a quadframe vehicle the other way (see `docs/controllers.md`).

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use super::filter::Lpf2p;
use super::power::{self, BatteryFilter, IDLE_THRUST, PWM_FULL, PwmMap};
use super::{Control, Firmware, FwState, MAIN_LOOP_HZ, Modes, Sensors, Setpoint, Vec3, runs_at};
use crate::control::Flat;
use crate::control::law::{Actuation, ControlLaw, Gain, GainBound, LawSample};
use crate::control::mixer::Mixed;
use crate::params::{RotorSpin, VehicleParams};
use crate::rng::Xoshiro256pp;
use crate::so3::{from_euler_zyx, to_euler_zyx, vee};
use crate::state::State;

/// The high-level commander's rate, Hz (`stabilizer_types.h:367,374`).
pub const SETPOINT_HZ: u32 = 100;
/// The gyro's low-pass cutoff, Hz (`sensors_bmi088_bmp3xx.c:140`).
pub const GYRO_CUTOFF_HZ: f32 = 80.0;
/// The accelerometer's low-pass cutoff, Hz (`sensors_bmi088_bmp3xx.c:141`).
pub const ACC_CUTOFF_HZ: f32 = 30.0;
/// The gravity of the high-level commander's flatness formulas, m/s^2
/// (`pptraj.c:42`).
pub const PLANNER_GRAVITY: f32 = 9.81;
/// The firmware motor (0 for M1, ..., 3 for M4) that drives each of
/// quadframe's rotors 1 to 4 (front-right, front-left, rear-left,
/// rear-right): M1, M4, M3, M2.
pub const MOTOR_OF_ROTOR: [usize; 4] = [0, 3, 2, 1];

/// The reflection between quadframe's frames and the firmware's.
const FLIP: Vector3<f64> = Vector3::new(1.0, -1.0, -1.0);

/// The stabilizer's own settings, which a `[controller]` table sets as it
/// sets gains ([`SETTINGS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The battery's voltage, V, held constant over the run; the
    /// compensation sees it through the firmware's filter from 4.2 V.
    /// 0 (the default): no battery compensation (the motors take the
    /// distributed PWM as it is, as the simulators that fitted the PWM
    /// maps do). Below 2 V the firmware stops the motors (`motors.c:193-196`).
    pub battery_voltage: f32,
    /// PWM to rotor speed (default gym-pybullet-drones').
    pub pwm_map: PwmMap,
    /// The gyro's low-pass cutoff, Hz (default 80; 0: unfiltered).
    pub gyro_cutoff_hz: f32,
    /// The accelerometer's low-pass cutoff, Hz (default 30; 0: unfiltered).
    pub acc_cutoff_hz: f32,
    /// Standard deviation of the gyro's white noise, deg/s, each axis,
    /// before the filter (default 0).
    pub gyro_noise: f32,
    /// The gyro's bias, deg/s, body FLU (default 0).
    pub gyro_bias: Vec3,
    /// Standard deviation of the accelerometer's white noise, g (default 0).
    pub acc_noise: f32,
    /// The accelerometer's bias, g, body FLU (default 0).
    pub acc_bias: Vec3,
    /// The noise's seed (default 0).
    pub noise_seed: u64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            battery_voltage: 0.0,
            pwm_map: PwmMap::GYM,
            gyro_cutoff_hz: GYRO_CUTOFF_HZ,
            acc_cutoff_hz: ACC_CUTOFF_HZ,
            gyro_noise: 0.0,
            gyro_bias: Vec3::zeros(),
            acc_noise: 0.0,
            acc_bias: Vec3::zeros(),
            noise_seed: 0,
        }
    }
}

/// The stabilizer's settings as `[controller]` keys, after the
/// controller's own gains.
pub const SETTINGS: &[Gain] = &[
    Gain::one("battery_voltage"),
    Gain::one("pwm_slope"),
    Gain::one("pwm_offset"),
    Gain::one("pwm_min"),
    Gain::one("pwm_max"),
    Gain::one("gyro_cutoff"),
    Gain::one("acc_cutoff"),
    Gain::one("gyro_noise"),
    Gain::three("gyro_bias"),
    Gain::one("acc_noise"),
    Gain::three("acc_bias"),
    Gain::one("noise_seed"),
];

/// What each setting accepts.
fn setting_bound(name: &str) -> Option<GainBound> {
    let (min, max, unit) = match name {
        "battery_voltage" => (0.0, 5.0, "V"),
        "pwm_slope" => (1e-6, 100.0, "rpm per count"),
        "pwm_offset" => (-1e6, 1e6, "rpm"),
        "pwm_min" | "pwm_max" => (0.0, f64::from(u16::MAX), "counts"),
        // Below the Nyquist frequency of the 1 kHz loop.
        "gyro_cutoff" | "acc_cutoff" => (0.0, 499.0, "Hz"),
        "gyro_noise" => (0.0, 1e4, "deg/s"),
        "gyro_bias" => (-1e4, 1e4, "deg/s"),
        "acc_noise" => (0.0, 100.0, "g"),
        "acc_bias" => (-100.0, 100.0, "g"),
        "noise_seed" => (0.0, 9_007_199_254_740_992.0, ""),
        _ => return None,
    };
    Some(GainBound { min, max, unit })
}

/// The bound on a firmware controller's gain `name`: not negative (the
/// firmware's gains, masses, limits and cutoffs all are at least 0) and at
/// most 1e6 (its largest default, Mellinger's 70,000 counts per rad, with
/// room), so that every value is finite in the f32 it computes in; a
/// thrust in PWM counts at most 65535, the register it is stored in.
fn firmware_gain_bound(name: &str) -> GainBound {
    let counts = name.starts_with("thrust_base") || name.starts_with("thrust_min");
    GainBound {
        min: 0.0,
        max: if counts { f64::from(u16::MAX) } else { 1e6 },
        unit: if counts { "counts" } else { "" },
    }
}

/// What the loop read and sent at its last tick, for inspection.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickRecord {
    /// The tick, from 1 (0 before the first).
    pub tick: u32,
    /// The state estimate the controller read.
    pub state: FwState,
    /// The filtered sensors it read.
    pub sensors: Sensors,
    /// The setpoint it read.
    pub setpoint: Setpoint,
    /// Its command after the tick.
    pub control: Control,
    /// The motors' thrusts before capping, PWM counts, M1 to M4 (after
    /// the battery compensation, where it is on).
    pub uncapped: [i32; 4],
    /// The motors' PWM, M1 to M4.
    pub pwm: [u16; 4],
    /// The power distribution capped at this tick.
    pub capped: bool,
}

/// A firmware controller `F` flown in the stabilizer's loop: a quadframe
/// control law at 1 kHz that chooses its own rotor speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Crazyflie<F> {
    /// The controller, with its memory.
    pub firmware: F,
    settings: Settings,
    gyro_filter: [Lpf2p; 3],
    acc_filter: [Lpf2p; 3],
    battery: BatteryFilter,
    noise: Xoshiro256pp,
    /// The velocity at the previous tick, m/s, NED: the acceleration is
    /// its difference over the tick.
    previous_velocity: Option<Vector3<f64>>,
    last: TickRecord,
    capped_ticks: u64,
}

impl<F: Firmware> Crazyflie<F> {
    /// The stabilizer at boot around `firmware`, with the default settings.
    pub fn new(firmware: F) -> Self {
        Self::with_settings(firmware, Settings::default())
    }

    /// The stabilizer at boot around `firmware`, with `settings`.
    pub fn with_settings(firmware: F, settings: Settings) -> Self {
        let hz = MAIN_LOOP_HZ as f32;
        Crazyflie {
            firmware,
            settings,
            gyro_filter: [Lpf2p::new(hz, settings.gyro_cutoff_hz); 3],
            acc_filter: [Lpf2p::new(hz, settings.acc_cutoff_hz); 3],
            battery: BatteryFilter::default(),
            noise: Xoshiro256pp::seeded(settings.noise_seed),
            previous_velocity: None,
            last: TickRecord::default(),
            capped_ticks: 0,
        }
    }

    /// Its settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// How many ticks the power distribution has capped so far.
    pub fn capped_ticks(&self) -> u64 {
        self.capped_ticks
    }

    /// What the loop read and sent at its last tick.
    pub fn last_tick(&self) -> &TickRecord {
        &self.last
    }

    /// One draw of standard normal noise (Box-Muller on two uniform draws
    /// in (0, 1]).
    fn normal(&mut self) -> f64 {
        let unit = |bits: u64| ((bits >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let (u1, u2) = (unit(self.noise.next_u64()), unit(self.noise.next_u64()));
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// A reading `truth` with `bias` and white noise of deviation `sigma`
    /// added, through `filters`.
    fn sense(&mut self, truth: Vector3<f64>, bias: Vec3, sigma: f32, gyro: bool) -> Vec3 {
        let mut out = Vec3::zeros();
        for axis in 0..3 {
            let noise = if sigma > 0.0 {
                f64::from(sigma) * self.normal()
            } else {
                0.0
            };
            let reading = (truth[axis] + f64::from(bias[axis]) + noise) as f32;
            let filter = if gyro {
                &mut self.gyro_filter[axis]
            } else {
                &mut self.acc_filter[axis]
            };
            out[axis] = filter.apply(reading);
        }
        out
    }

    /// One stabilizer tick at `state` with the reference sample
    /// `reference`: the motors' PWM, M1 to M4. The tick's record is
    /// written in place, field by field, and the controller reads the
    /// setpoint where the record holds it: a tick copies no setpoint or
    /// record (a few hundred bytes) whole.
    #[inline]
    fn tick(&mut self, params: &VehicleParams, state: &State, reference: &Flat) -> [u16; 4] {
        let tick = self.last.tick + 1;
        let dt = 1.0 / f64::from(MAIN_LOOP_HZ);
        let acceleration = self
            .previous_velocity
            .map_or(Vector3::zeros(), |v| (state.velocity - v) / dt);
        self.previous_velocity = Some(state.velocity);
        let g = params.gravity;
        let gyro_truth = body_rates_deg(state);
        let acc_truth = specific_force_g(state, &acceleration, g);
        let (gyro_bias, gyro_noise) = (self.settings.gyro_bias, self.settings.gyro_noise);
        let (acc_bias, acc_noise) = (self.settings.acc_bias, self.settings.acc_noise);
        self.last.sensors = Sensors {
            gyro: self.sense(gyro_truth, gyro_bias, gyro_noise, true),
            acc: self.sense(acc_truth, acc_bias, acc_noise, false),
        };
        self.last.state = firmware_state(state, &acceleration, g);
        // Between the commander's ticks the setpoint holds.
        if runs_at(SETPOINT_HZ, tick) {
            self.last.setpoint = full_state_setpoint(reference);
        }
        let last = &mut self.last;
        self.firmware.step(
            &mut last.control,
            &last.setpoint,
            &last.sensors,
            &last.state,
            tick,
        );
        let mut uncapped = power::distribute(&last.control);
        let battery_voltage = self.settings.battery_voltage;
        if battery_voltage > 0.0 {
            let supply = self.battery.update(battery_voltage);
            uncapped = power::compensate(uncapped, supply);
        }
        let (pwm, capped) = power::cap(uncapped, IDLE_THRUST);
        self.capped_ticks += u64::from(capped);
        let last = &mut self.last;
        last.tick = tick;
        last.uncapped = uncapped;
        last.pwm = pwm;
        last.capped = capped;
        pwm
    }

    /// quadframe's rotor speeds for the motors' `pwm` (M1 to M4), with the
    /// rotors whose motor was over full scale or held at the idle thrust
    /// before capping, or at either end of the PWM map, marked saturated.
    fn rotors(&self, pwm: [u16; 4]) -> Mixed {
        let mut mixed = Mixed {
            rpm: [0.0; 4],
            saturated: [false; 4],
        };
        for (rotor, &motor) in MOTOR_OF_ROTOR.iter().enumerate() {
            let (rpm, at_limit) = self.settings.pwm_map.rpm(pwm[motor]);
            let uncapped = self.last.uncapped[motor];
            mixed.rpm[rotor] = rpm;
            mixed.saturated[rotor] =
                at_limit || uncapped > PWM_FULL || uncapped < IDLE_THRUST as i32;
        }
        mixed
    }
}

impl<F: Firmware> ControlLaw for Crazyflie<F> {
    const NAME: &'static str = F::NAME;
    const GAINS: &'static [Gain] = F::GAINS;
    const SETTINGS: &'static [Gain] = SETTINGS;
    const RATE: Option<u32> = Some(MAIN_LOOP_HZ);
    const SPIN: Option<RotorSpin> = Some(RotorSpin::Crazyflie);
    const LOOPS: Option<&'static str> = Some(F::LOOPS);

    fn gain_bound(name: &str) -> Option<GainBound> {
        setting_bound(name).or_else(|| {
            F::GAINS
                .iter()
                .any(|g| g.name == name)
                .then(|| firmware_gain_bound(name))
        })
    }

    /// The firmware at boot: it flies with its own assumed mass and
    /// gains, not `params`.
    fn default_for(_params: &VehicleParams) -> Self {
        Crazyflie::new(F::new())
    }

    fn gain(&self, name: &str) -> Option<Vector3<f64>> {
        let s = &self.settings;
        let one = |v: f64| Some(Vector3::repeat(v));
        match name {
            "battery_voltage" => one(f64::from(s.battery_voltage)),
            "pwm_slope" => one(s.pwm_map.slope),
            "pwm_offset" => one(s.pwm_map.offset),
            "pwm_min" => one(s.pwm_map.pwm_min),
            "pwm_max" => one(s.pwm_map.pwm_max),
            "gyro_cutoff" => one(f64::from(s.gyro_cutoff_hz)),
            "acc_cutoff" => one(f64::from(s.acc_cutoff_hz)),
            "gyro_noise" => one(f64::from(s.gyro_noise)),
            "gyro_bias" => Some(s.gyro_bias.cast()),
            "acc_noise" => one(f64::from(s.acc_noise)),
            "acc_bias" => Some(s.acc_bias.cast()),
            "noise_seed" => one(s.noise_seed as f64),
            _ => self.firmware.gain(name).map(|v| v.cast()),
        }
    }

    /// Sets a setting (the stabilizer is rebuilt at boot with it: set
    /// before a run) or one of the controller's gains.
    fn set_gain(&mut self, name: &str, value: Vector3<f64>) -> bool {
        let mut s = self.settings;
        let x = value.x;
        match name {
            "battery_voltage" => s.battery_voltage = x as f32,
            "pwm_slope" => s.pwm_map.slope = x,
            "pwm_offset" => s.pwm_map.offset = x,
            "pwm_min" => s.pwm_map.pwm_min = x,
            "pwm_max" => s.pwm_map.pwm_max = x,
            "gyro_cutoff" => s.gyro_cutoff_hz = x as f32,
            "acc_cutoff" => s.acc_cutoff_hz = x as f32,
            "gyro_noise" => s.gyro_noise = x as f32,
            "gyro_bias" => s.gyro_bias = value.cast(),
            "acc_noise" => s.acc_noise = x as f32,
            "acc_bias" => s.acc_bias = value.cast(),
            "noise_seed" => s.noise_seed = x as u64,
            _ => return self.firmware.set_gain(name, value.cast()),
        }
        *self = Crazyflie::with_settings(self.firmware.clone(), s);
        true
    }

    #[inline]
    fn command(&mut self, params: &VehicleParams, state: &State, reference: &Flat) -> Actuation {
        let pwm = self.tick(params, state, reference);
        Actuation::Rotors(self.rotors(pwm))
    }

    /// The position error, the attitude the controller last asked for
    /// (the current attitude where it keeps none) and the error to it.
    fn capped_updates(&self) -> Option<u64> {
        Some(self.capped_ticks)
    }

    fn sample(&self, _params: &VehicleParams, state: &State, reference: &Flat) -> LawSample {
        let desired = self
            .firmware
            .desired_attitude()
            .map_or(state.rotation, |rpy| rotation_from_firmware(&rpy));
        let r = state.rotation;
        LawSample {
            desired_rotation: desired,
            position_error: state.position - reference.position,
            attitude_error: vee(&(desired.transpose() * r - r.transpose() * desired)) / 2.0,
        }
    }
}

/// A vector of quadframe's (NED, or FRD) in the firmware's frame (z up,
/// or FLU), as f32.
pub fn to_firmware(v: &Vector3<f64>) -> Vec3 {
    v.component_mul(&FLIP).cast()
}

/// The body-to-world rotation in the firmware's frames, `S R S`.
pub fn firmware_rotation(rotation: &Matrix3<f64>) -> Matrix3<f64> {
    let s = Matrix3::from_diagonal(&FLIP);
    s * rotation * s
}

/// The body rates, deg/s, body FLU.
pub fn body_rates_deg(state: &State) -> Vector3<f64> {
    state.body_rate.component_mul(&FLIP).map(f64::to_degrees)
}

/// The specific force (what an accelerometer reads), g, body FLU, for the
/// inertial acceleration `acceleration` (m/s^2, NED) and gravity `g`:
/// `S R^T (a - g e3) / g`; 1 g up at rest.
pub fn specific_force_g(state: &State, acceleration: &Vector3<f64>, g: f64) -> Vector3<f64> {
    let force = acceleration - Vector3::new(0.0, 0.0, g);
    (state.rotation.transpose() * force).component_mul(&FLIP) / g
}

/// The state as the firmware's estimator would give it, from quadframe's
/// true state and its inertial acceleration `acceleration` (m/s^2, NED):
/// position and velocity in the z-up world; roll, legacy pitch and yaw in
/// deg (ZYX angles of `S R S`, the pitch negated); the quaternion of
/// `S R` S (body FLU to world, `w >= 0`); the acceleration in g, z up,
/// without gravity.
pub fn firmware_state(state: &State, acceleration: &Vector3<f64>, g: f64) -> FwState {
    let rotation = firmware_rotation(&state.rotation);
    let [roll, pitch, yaw] = to_euler_zyx(&rotation);
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rotation));
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    FwState {
        position: to_firmware(&state.position),
        velocity: to_firmware(&state.velocity),
        attitude: Vector3::new(roll, -pitch, yaw).map(f64::to_degrees).cast(),
        quaternion: Quaternion::new(q.w as f32, q.i as f32, q.j as f32, q.k as f32),
        acc: (to_firmware(acceleration).cast::<f64>() / g).cast(),
    }
}

/// The rotation, body FRD to NED, of the firmware's roll, legacy pitch and
/// yaw `rpy` (deg): `S R(roll, -pitch, yaw) S`.
pub fn rotation_from_firmware(rpy: &Vec3) -> Matrix3<f64> {
    let [roll, pitch, yaw] = [rpy.x, rpy.y, rpy.z].map(|a| f64::from(a).to_radians());
    firmware_rotation(&from_euler_zyx(roll, -pitch, yaw))
}

/// The setpoint the high-level commander writes for the reference sample
/// `reference` (`crtp_commander_high_level.c:374-398`): position,
/// velocity, acceleration and jerk in the z-up world, yaw in deg (`-psi`,
/// not wrapped), the body rates of the flat trajectory in deg/s, and the
/// full-state modes. The rates are the differential-flatness ones of
/// Mellinger & Kumar (2011), with the commander's gravity
/// ([`PLANNER_GRAVITY`]): with `t = a + g e_z`, `z_b = t / |t|`,
/// `y_b = z_b x (cos yaw, sin yaw, 0)` normalised, `x_b = y_b x z_b` and
/// `h = (j - (j . z_b) z_b) / |t|`: `omega = (-h . y_b, h . x_b, z_b.z
/// yaw_rate)`.
pub fn full_state_setpoint(reference: &Flat) -> Setpoint {
    let acceleration = to_firmware(&reference.acceleration);
    let jerk = to_firmware(&reference.jerk);
    let yaw = -reference.yaw as f32;
    let yaw_rate = -reference.yaw_rate as f32;
    let thrust = acceleration + Vec3::new(0.0, 0.0, PLANNER_GRAVITY);
    let z_body = thrust.normalize();
    let heading = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
    let y_body = z_body.cross(&heading).normalize();
    let x_body = y_body.cross(&z_body);
    let h = (jerk - z_body * jerk.dot(&z_body)) / thrust.norm();
    let omega = Vec3::new(-h.dot(&y_body), h.dot(&x_body), z_body.z * yaw_rate);
    Setpoint {
        attitude: Vec3::new(0.0, 0.0, yaw.to_degrees()),
        attitude_rate: omega.map(f32::to_degrees),
        position: to_firmware(&reference.position),
        velocity: to_firmware(&reference.velocity),
        acceleration,
        jerk,
        mode: Modes::FULL_STATE,
        ..Setpoint::default()
    }
}

#[cfg(test)]
#[path = "stabilizer_tests.rs"]
mod tests;
