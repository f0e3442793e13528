//! The firmware's default controller, `crazyflie-pid`: a cascade of PID
//! loops, position (100 Hz) -> velocity (same tick) -> attitude (500 Hz)
//! -> body rate (500 Hz), with legacy outputs: roll, pitch and yaw
//! commands in int16 counts and a thrust in PWM counts.
//!
//! Written from the firmware's documented behaviour at commit 2a18fc2
//! (`controller_pid.c`, `position_controller_pid.c`,
//! `attitude_pid_controller.c`, `pid.c`, `num.c`) and its cf2 platform
//! defaults (`platform_defaults_cf2.h`, `platform_defaults.h`); every number
//! and rule cites the file and line it comes from.
//!
//! What it computes, per loop:
//!
//! - **One PID** (`pid.c:58-145`): error `e = r - y`; output
//!   `kp e + kd d + ki I + kff r`, summed in that order, where the
//!   derivative is taken on the measurement, `d = -(y - y_prev) / dt`
//!   (no kick when the setpoint jumps), optionally through a second-order
//!   low pass, and set to 0 where it is NaN; the integral `I += e dt` is
//!   clamped to `+-i_limit` and the output to `+-output_limit` (a limit of
//!   0 means none). For yaw, the error and the measurement step are each
//!   wrapped once into [-180, 180] deg.
//! - **Position** (`position_controller_pid.c:193-234`): the position
//!   error in x and y is taken in the yaw-aligned frame (the world rotated
//!   by the estimated yaw), z in the world; each PID gives a velocity
//!   setpoint, limited to `1.1 vel_max` (z to at least `1.1 * 0.5` m/s).
//! - **Velocity** (`position_controller_pid.c:236-267`): PIDs on the
//!   yaw-aligned velocity give the pitch (from x, negated) and roll (from y,
//!   negated) to fly, each limited to its tilt limit; the z PID, times 1000,
//!   plus the thrust base, gives the thrust, held at or above the thrust
//!   minimum and within [0, 65535].
//! - **Attitude and rate** (`attitude_pid_controller.c:141-171`): PIDs on
//!   roll, pitch and yaw (deg) give body-rate setpoints (deg/s), and PIDs on
//!   the gyro (pitch with its sign flipped to the legacy sign) give the
//!   commands, each saturated to +-32767 and truncated to an integer; the
//!   yaw command is negated (`controller_pid.c:149`).
//!
//! The setpoint's modes (`controller_pid.c:85-139`,
//! `position_controller_pid.c:211-231`): an x, y or z not in absolute mode
//! takes the setpoint's velocity instead of a position loop's (x and y
//! rotated from the world into the yaw-aligned frame, unless given in the
//! body frame); with x or y disabled the roll and pitch to fly are the
//! setpoint's (the velocity loops still run), with z disabled the thrust is
//! the setpoint's; roll and pitch in velocity mode fly the setpoint's rates;
//! the yaw to fly follows a yaw rate (velocity mode), the setpoint's yaw
//! (absolute), or else the yaw of its quaternion (quaternion mode), and is
//! kept between ticks. The setpoint's acceleration and jerk are not used,
//! and nothing feeds its velocity forward in absolute mode (only `kff`
//! times each loop's own setpoint).
//!
//! Ticks and resets (`controller_pid.c:74-180`): the attitude and rate
//! loops run on even ticks (500 Hz), the position and velocity loops on
//! multiples of 10 (100 Hz), before them; an attitude tick between position
//! ticks flies the last tilt and thrust the velocity loop gave, and an odd
//! tick leaves the commands as they were. A setpoint whose modes differ
//! from the last tick's resets every loop (a fresh controller's last modes
//! are all disabled, so a first tick with any axis enabled resets it). A
//! tick where the thrust is 0 outputs nothing, resets every loop and takes
//! the yaw to fly from the estimate; so a fresh controller outputs nothing
//! until its first position tick (tick 10) gives a thrust.
//!
//! Everything is computed in `f32`, in the firmware's order of operations;
//! sines, cosines, `tan` and `atan2` are the C library's (`sinf`, `cosf`,
//! `tanf`, `atan2f`, which Rust's `f32` methods call at run time), as in
//! the firmware's bindings, where the outputs were recorded.

use super::filter::Lpf2p;
use super::{Axes, AxisMode, Control, Firmware, FwState, Gain, Sensors, Setpoint, Vec3, runs_at};

/// The attitude and rate loops' rate, Hz (`ATTITUDE_RATE`,
/// `stabilizer_types.h:372`).
const ATTITUDE_HZ: u32 = 500;
/// The position and velocity loops' rate, Hz (`POSITION_RATE`,
/// `stabilizer_types.h:373`).
const POSITION_HZ: u32 = 100;
/// The attitude loops' time step, s: `1/500` in f32
/// (`controller_pid.c:13`).
const ATTITUDE_DT: f32 = 1.0 / ATTITUDE_HZ as f32;
/// The position loops' time step, s: `1/100` in f32
/// (`position_controller_pid.c:72`).
const POSITION_DT: f32 = 1.0 / POSITION_HZ as f32;

/// The integral limit of a PID no one sets one for
/// (`DEFAULT_PID_INTEGRATION_LIMIT`, `pid.h:33`): the position and
/// velocity loops'.
const DEFAULT_INTEGRAL_LIMIT: f32 = 5000.0;
/// The velocity setpoints may exceed `vel_max` by this factor
/// (`velMaxOverhead`, `position_controller_pid.c:68`).
const VELOCITY_LIMIT_OVERHEAD: f32 = 1.10;
/// The velocity PIDs' roll and pitch outputs may exceed the tilt limits
/// by this factor before the limits clamp them (`rpLimitOverhead`,
/// `position_controller_pid.c:63`).
const TILT_LIMIT_OVERHEAD: f32 = 1.10;
/// The z velocity setpoint's limit is at least this, m/s, before the
/// overhead (`position_controller_pid.c:200`).
const MIN_Z_VELOCITY_LIMIT: f32 = 0.5;
/// PWM counts per unit of the z velocity PID's output
/// (`thrustScale`, `position_controller_pid.c:70`).
const THRUST_SCALE: f32 = 1000.0;
/// The z velocity PID's output limit: half the PWM range in units of
/// [`THRUST_SCALE`], `(65535 / 2) / 1000` with the first division in
/// integers (`position_controller_pid.c:242`).
const Z_VELOCITY_OUTPUT_LIMIT: f32 = (u16::MAX / 2) as f32 / THRUST_SCALE;
/// The largest thrust, PWM counts (`UINT16_MAX`,
/// `position_controller_pid.c:266`).
const THRUST_MAX: f32 = u16::MAX as f32;
/// The largest magnitude of a command, counts (`INT16_MAX`; not
/// `INT16_MIN`, so that the yaw command can be negated,
/// `attitude_pid_controller.c:46-55`).
const COMMAND_MAX: f32 = i16::MAX as f32;

/// The derivative low-pass filters of the position and velocity loops,
/// on by default at 20 Hz (`PID_POS_XY_FILT_*`, `PID_POS_Z_FILT_*`,
/// `PID_VEL_XY_FILT_*`, `PID_VEL_Z_FILT_*`, `platform_defaults.h:122-144`;
/// read at `position_controller_pid.c:73-84`). They are no parameters
/// in the firmware.
const POSITION_FILTER_CUTOFF_HZ: f32 = 20.0;
const VELOCITY_FILTER_CUTOFF_HZ: f32 = 20.0;

/// The low pass on a PID's derivative term.
#[derive(Debug, Clone, Copy, PartialEq)]
enum DerivativeFilter {
    /// No filter: the derivative as it is.
    Off,
    /// A second-order low pass, and the same filter at rest (what a reset
    /// of the position loops' filters returns it to,
    /// `position_controller_pid.c:279-286`, `pid.c:205-211`).
    On { filter: Lpf2p, at_rest: Lpf2p },
    /// Enabled with a cutoff at or below zero: the firmware then never sets
    /// the filter's coefficients (`filter.c:67`), which stay zero, and the
    /// filtered derivative is 0 (or NaN, which `pid.c:102` makes 0).
    Unset,
}

impl DerivativeFilter {
    /// The filter a PID sampled at `sample_hz` gets at its initialisation
    /// (`pid.c:51-55`).
    fn new(enabled: bool, sample_hz: f32, cutoff_hz: f32) -> Self {
        if !enabled {
            DerivativeFilter::Off
        } else if cutoff_hz <= 0.0 {
            DerivativeFilter::Unset
        } else {
            let filter = Lpf2p::new(sample_hz, cutoff_hz);
            DerivativeFilter::On {
                filter,
                at_rest: filter,
            }
        }
    }

    #[inline]
    fn apply(&mut self, derivative: f32) -> f32 {
        match self {
            DerivativeFilter::Off => derivative,
            DerivativeFilter::On { filter, .. } => filter.apply(derivative),
            DerivativeFilter::Unset => 0.0,
        }
    }

    /// Back to rest: the delay line zeroed, the coefficients kept.
    fn come_to_rest(&mut self) {
        if let DerivativeFilter::On { filter, at_rest } = self {
            *filter = *at_rest;
        }
    }
}

/// One PID loop of the cascade: its gains and its memory.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Loop {
    /// Proportional gain.
    kp: f32,
    /// Integral gain.
    ki: f32,
    /// Derivative gain (on the measurement).
    kd: f32,
    /// Feedforward gain, on the setpoint.
    kff: f32,
    /// The integral's bound, `+-` this; 0: none.
    integral_limit: f32,
    /// Time step, s.
    dt: f32,
    /// The last measurement, for the derivative.
    previous_measured: f32,
    /// The integral of the error.
    integral: f32,
    /// The derivative's low pass.
    filter: DerivativeFilter,
}

impl Loop {
    /// A loop as `pidInit` leaves it (`pid.c:34-56`): memory zeroed.
    fn new(gains: [f32; 4], integral_limit: f32, dt: f32, filter: DerivativeFilter) -> Self {
        let [kp, ki, kd, kff] = gains;
        Loop {
            kp,
            ki,
            kd,
            kff,
            integral_limit,
            dt,
            previous_measured: 0.0,
            integral: 0.0,
            filter,
        }
    }

    /// The output for the setpoint `desired` and the measurement
    /// `measured`, limited to `+-output_limit` (0: no limit); `yaw` wraps
    /// the error and the measurement step into [-180, 180] deg, once
    /// (`pid.c:58-145`).
    #[inline]
    fn update(&mut self, desired: f32, measured: f32, output_limit: f32, yaw: bool) -> f32 {
        let mut error = desired - measured;
        if yaw {
            error = wrap_once(error);
        }
        let mut output = self.kp * error;

        let mut step = -(measured - self.previous_measured);
        if yaw {
            step = wrap_once(step);
        }
        let mut derivative = self.filter.apply(step / self.dt);
        if derivative.is_nan() {
            derivative = 0.0;
        }
        output += self.kd * derivative;

        self.integral += error * self.dt;
        if self.integral_limit != 0.0 {
            self.integral = constrain(self.integral, -self.integral_limit, self.integral_limit);
        }
        output += self.ki * self.integral;

        output += self.kff * desired;

        if output_limit != 0.0 {
            output = constrain(output, -output_limit, output_limit);
        }
        self.previous_measured = measured;
        output
    }

    /// Memory cleared, the last measurement set to `actual`
    /// (`pidReset`, `pid.c:151-157`); the filter is untouched.
    fn reset(&mut self, actual: f32) {
        self.previous_measured = actual;
        self.integral = 0.0;
    }
}

/// `e` brought into [-180, 180] by at most one turn (`pid.c:64-70`,
/// `pid.c:85-91`).
#[inline]
fn wrap_once(e: f32) -> f32 {
    if e > 180.0 {
        e - 360.0
    } else if e < -180.0 {
        e + 360.0
    } else {
        e
    }
}

/// An angle, deg, brought into [-180, 180] by whole turns
/// (`capAngle`, `controller_pid.c:52-64`).
#[inline]
fn cap_angle(mut angle: f32) -> f32 {
    while angle > 180.0 {
        angle -= 360.0;
    }
    while angle < -180.0 {
        angle += 360.0;
    }
    angle
}

/// `value` within [`min`, `max`], with a NaN `value` taken to `min`
/// (`constrain` = `fminf(max, fmaxf(min, value))`, `num.c:103-106`).
#[inline]
fn constrain(value: f32, min: f32, max: f32) -> f32 {
    value.max(min).min(max)
}

/// A command saturated to `+-32767` and truncated toward zero
/// (`attitude_pid_controller.c:46-55`).
#[inline]
fn saturate_i16(value: f32) -> i16 {
    if value > COMMAND_MAX {
        i16::MAX
    } else if value < -COMMAND_MAX {
        -i16::MAX
    } else {
        value as i16
    }
}

/// The firmware's cascaded PID controller, with its state between ticks
/// (the firmware's statics).
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    /// Position loops, x and y in the yaw-aligned frame, z in the world;
    /// m in, m/s out.
    position: [Loop; 3],
    /// Velocity loops, same frames; m/s in, deg (x, y) or thrust / 1000
    /// (z) out.
    velocity: [Loop; 3],
    /// Attitude loops, roll, pitch, yaw; deg in, deg/s out.
    attitude: [Loop; 3],
    /// Body-rate loops, roll, pitch, yaw; deg/s in, counts out.
    rate: [Loop; 3],
    /// Velocity limits, m/s, yaw-aligned x, y and world z (`xVelMax`...).
    velocity_max: Vec3,
    /// Roll limit, deg (`rLimit`).
    roll_limit: f32,
    /// Pitch limit, deg (`pLimit`).
    pitch_limit: f32,
    /// Thrust at hover, PWM counts (`thrustBase`, a `uint16_t`).
    thrust_base: u16,
    /// The least thrust the velocity loop gives, PWM counts
    /// (`thrustMin`, a `uint16_t`).
    thrust_min: u16,
    /// If not 0, the yaw setpoint in yaw-rate mode is held within this of
    /// the estimated yaw, deg (`yawMaxDelta`).
    yaw_max_delta: f32,
    /// The attitude loops' derivative filter is on (`attFiltEn`).
    attitude_filter_enabled: bool,
    /// Its cutoff, Hz (`attFiltCut`).
    attitude_filter_cutoff: f32,
    /// The rate loops' derivative filters are on (`rateFiltEn`).
    rate_filter_enabled: bool,
    /// Their cutoffs, Hz, roll, pitch, yaw (`omxFiltCut`...).
    rate_filter_cutoff: Vec3,
    /// The attitude to fly, roll, pitch, yaw, deg, legacy pitch sign
    /// (`attitudeDesired`): roll and pitch from the velocity loop (or the
    /// setpoint), yaw from the setpoint; kept between ticks.
    attitude_desired: Vec3,
    /// The thrust from the velocity loop (or the setpoint), PWM counts
    /// (`actuatorThrust`); kept between ticks.
    actuator_thrust: f32,
    /// The setpoint's modes at the last tick (`controller_pid.c:68`).
    previous_mode: super::Modes,
}

/// Which of the four loops a gain belongs to.
#[derive(Clone, Copy)]
enum Stage {
    Position,
    Velocity,
    Attitude,
    Rate,
}

/// Which term of a loop a gain sets.
#[derive(Clone, Copy)]
enum Term {
    Kp,
    Ki,
    Kd,
    Kff,
    IntegralLimit,
}

/// Splits `pos_kp`, `rate_i_limit`, ... into the loop and the term.
fn loop_gain(name: &str) -> Option<(Stage, Term)> {
    let (stage, term) = name.split_once('_')?;
    let stage = match stage {
        "pos" => Stage::Position,
        "vel" => Stage::Velocity,
        "att" => Stage::Attitude,
        "rate" => Stage::Rate,
        _ => return None,
    };
    let term = match term {
        "kp" => Term::Kp,
        "ki" => Term::Ki,
        "kd" => Term::Kd,
        "kff" => Term::Kff,
        "i_limit" => Term::IntegralLimit,
        _ => return None,
    };
    Some((stage, term))
}

impl Loop {
    fn value(&self, term: Term) -> f32 {
        match term {
            Term::Kp => self.kp,
            Term::Ki => self.ki,
            Term::Kd => self.kd,
            Term::Kff => self.kff,
            Term::IntegralLimit => self.integral_limit,
        }
    }

    fn term(&mut self, term: Term) -> &mut f32 {
        match term {
            Term::Kp => &mut self.kp,
            Term::Ki => &mut self.ki,
            Term::Kd => &mut self.kd,
            Term::Kff => &mut self.kff,
            Term::IntegralLimit => &mut self.integral_limit,
        }
    }
}

const fn three(name: &'static str) -> Gain {
    Gain {
        name,
        axes: Axes::Three,
    }
}

const fn one(name: &'static str) -> Gain {
    Gain {
        name,
        axes: Axes::One,
    }
}

impl Pid {
    fn stage(&mut self, stage: Stage) -> &mut [Loop; 3] {
        match stage {
            Stage::Position => &mut self.position,
            Stage::Velocity => &mut self.velocity,
            Stage::Attitude => &mut self.attitude,
            Stage::Rate => &mut self.rate,
        }
    }

    /// The attitude loops' derivative filter as the firmware sets it up
    /// at boot (`attitude_pid_controller.c:122-127`).
    fn attitude_filter(&self) -> DerivativeFilter {
        DerivativeFilter::new(
            self.attitude_filter_enabled,
            ATTITUDE_HZ as f32,
            self.attitude_filter_cutoff,
        )
    }

    /// The rate loops' derivative filters as the firmware sets them up at
    /// boot (`attitude_pid_controller.c:111-116`).
    fn rate_filter(&self, axis: usize) -> DerivativeFilter {
        DerivativeFilter::new(
            self.rate_filter_enabled,
            ATTITUDE_HZ as f32,
            self.rate_filter_cutoff[axis],
        )
    }

    /// Every loop reset at the estimated state, the position and velocity
    /// loops' filters back at rest, and roll and pitch to fly set to the
    /// estimate's (`controller_pid.c:43-50`, with
    /// `position_controller_pid.c:269-286` and
    /// `attitude_pid_controller.c:183-191`): the position loops remember
    /// the world position (not the yaw-aligned one), the attitude loops the
    /// attitude, the velocity and rate loops 0. The attitude and rate
    /// loops' filters keep their memory.
    fn reinitialize(&mut self, state: &FwState) {
        for axis in 0..3 {
            self.position[axis].reset(state.position[axis]);
            self.velocity[axis].reset(0.0);
            self.position[axis].filter.come_to_rest();
            self.velocity[axis].filter.come_to_rest();
            self.attitude[axis].reset(state.attitude[axis]);
            self.rate[axis].reset(0.0);
        }
        self.attitude_desired.x = state.attitude.x;
        self.attitude_desired.y = state.attitude.y;
    }

    /// The yaw to fly at an attitude tick (`controller_pid.c:85-113`):
    /// moved by the yaw rate in yaw-velocity mode (and held within
    /// `yaw_max_delta` of the estimate where that is not 0), the
    /// setpoint's yaw in absolute mode, else the yaw of its quaternion in
    /// quaternion mode; always wrapped into [-180, 180].
    fn update_yaw_desired(&mut self, setpoint: &Setpoint, state: &FwState) {
        let mut yaw = self.attitude_desired.z;
        if setpoint.mode.yaw == AxisMode::Velocity {
            yaw = cap_angle(yaw + setpoint.attitude_rate.z * ATTITUDE_DT);
            if self.yaw_max_delta != 0.0 {
                let delta = cap_angle(yaw - state.attitude.z);
                if delta > self.yaw_max_delta {
                    yaw = state.attitude.z + self.yaw_max_delta;
                } else if delta < -self.yaw_max_delta {
                    yaw = state.attitude.z - self.yaw_max_delta;
                }
            }
        } else if setpoint.mode.yaw == AxisMode::Absolute {
            yaw = setpoint.attitude.z;
        } else if setpoint.mode.quat == AxisMode::Absolute {
            // The ZYX yaw of a unit quaternion,
            // atan2(2 (w z + x y), 1 - 2 (y^2 + z^2)) (`math3d.h:686`),
            // in deg (`math3d.h:47`).
            let q = &setpoint.quaternion;
            let radians =
                (2.0 * (q.w * q.k + q.i * q.j)).atan2(1.0 - 2.0 * (q.j * q.j + q.k * q.k));
            yaw = (180.0 / std::f32::consts::PI) * radians;
        }
        self.attitude_desired.z = cap_angle(yaw);
    }

    /// The position loop and the velocity loop behind it
    /// (`position_controller_pid.c:193-267`): sets the roll and pitch to
    /// fly and the thrust.
    fn position_and_velocity(&mut self, setpoint: &Setpoint, state: &FwState) {
        // The yaw-aligned frame: the world turned by the estimated yaw
        // (`position_controller_pid.c:202-209`, `245-248`).
        let yaw = state.attitude.z * std::f32::consts::PI / 180.0;
        let cos_yaw = yaw.cos();
        let sin_yaw = yaw.sin();
        let to_yaw_frame = |x: f32, y: f32| (x * cos_yaw + y * sin_yaw, -x * sin_yaw + y * cos_yaw);

        let (setpoint_x, setpoint_y) = to_yaw_frame(setpoint.position.x, setpoint.position.y);
        let (state_x, state_y) = to_yaw_frame(state.position.x, state.position.y);

        // Velocity setpoint, m/s (`position_controller_pid.c:211-231`).
        let mut velocity_setpoint = setpoint.velocity;
        let (global_vx, global_vy) = (setpoint.velocity.x, setpoint.velocity.y);
        if setpoint.mode.x == AxisMode::Absolute {
            let limit = self.velocity_max.x * VELOCITY_LIMIT_OVERHEAD;
            velocity_setpoint.x = self.position[0].update(setpoint_x, state_x, limit, false);
        } else if !setpoint.velocity_body {
            velocity_setpoint.x = global_vx * cos_yaw + global_vy * sin_yaw;
        }
        if setpoint.mode.y == AxisMode::Absolute {
            let limit = self.velocity_max.y * VELOCITY_LIMIT_OVERHEAD;
            velocity_setpoint.y = self.position[1].update(setpoint_y, state_y, limit, false);
        } else if !setpoint.velocity_body {
            velocity_setpoint.y = global_vy * cos_yaw - global_vx * sin_yaw;
        }
        if setpoint.mode.z == AxisMode::Absolute {
            let limit = self.velocity_max.z.max(MIN_Z_VELOCITY_LIMIT) * VELOCITY_LIMIT_OVERHEAD;
            velocity_setpoint.z =
                self.position[2].update(setpoint.position.z, state.position.z, limit, false);
        }

        // Velocity loop (`position_controller_pid.c:239-266`).
        let (state_vx, state_vy) = to_yaw_frame(state.velocity.x, state.velocity.y);
        let pitch_output_limit = self.pitch_limit * TILT_LIMIT_OVERHEAD;
        let roll_output_limit = self.roll_limit * TILT_LIMIT_OVERHEAD;
        let pitch =
            -self.velocity[0].update(velocity_setpoint.x, state_vx, pitch_output_limit, false);
        let roll =
            -self.velocity[1].update(velocity_setpoint.y, state_vy, roll_output_limit, false);
        self.attitude_desired.x = constrain(roll, -self.roll_limit, self.roll_limit);
        self.attitude_desired.y = constrain(pitch, -self.pitch_limit, self.pitch_limit);

        let thrust_raw = self.velocity[2].update(
            velocity_setpoint.z,
            state.velocity.z,
            Z_VELOCITY_OUTPUT_LIMIT,
            false,
        );
        let mut thrust = thrust_raw * THRUST_SCALE + f32::from(self.thrust_base);
        if thrust < f32::from(self.thrust_min) {
            thrust = f32::from(self.thrust_min);
        }
        self.actuator_thrust = constrain(thrust, 0.0, THRUST_MAX);
    }

    /// The attitude and rate loops (`controller_pid.c:119-149`): the
    /// roll, pitch and yaw commands, counts.
    fn attitude_and_rate(
        &mut self,
        setpoint: &Setpoint,
        sensors: &Sensors,
        state: &FwState,
    ) -> (i16, i16, i16) {
        // Axes the setpoint disables take its thrust and its roll and
        // pitch instead (`controller_pid.c:121-127`).
        if setpoint.mode.z == AxisMode::Disable {
            self.actuator_thrust = setpoint.thrust;
        }
        if setpoint.mode.x == AxisMode::Disable || setpoint.mode.y == AxisMode::Disable {
            self.attitude_desired.x = setpoint.attitude.x;
            self.attitude_desired.y = setpoint.attitude.y;
        }

        let desired = self.attitude_desired;
        let mut rate_desired = Vec3::new(
            self.attitude[0].update(desired.x, state.attitude.x, 0.0, false),
            self.attitude[1].update(desired.y, state.attitude.y, 0.0, false),
            self.attitude[2].update(desired.z, state.attitude.z, 0.0, true),
        );
        // Roll and pitch in rate mode fly the setpoint's rates
        // (`controller_pid.c:134-139`).
        if setpoint.mode.roll == AxisMode::Velocity {
            rate_desired.x = setpoint.attitude_rate.x;
        }
        if setpoint.mode.pitch == AxisMode::Velocity {
            rate_desired.y = setpoint.attitude_rate.y;
        }

        // The gyro's pitch rate in the legacy sign (`controller_pid.c:142`).
        let roll = saturate_i16(self.rate[0].update(rate_desired.x, sensors.gyro.x, 0.0, false));
        let pitch = saturate_i16(self.rate[1].update(rate_desired.y, -sensors.gyro.y, 0.0, false));
        let yaw = saturate_i16(self.rate[2].update(rate_desired.z, sensors.gyro.z, 0.0, false));
        (roll, pitch, -yaw)
    }
}

impl Firmware for Pid {
    const NAME: &'static str = "crazyflie-pid";
    const LOOPS: &'static str = "position and velocity at 100 Hz, attitude and rate at 500 Hz";

    /// Every gain the firmware's parameters set (`PARAM_ADD`,
    /// `position_controller_pid.c:462-603`, `attitude_pid_controller.c:318-450`)
    /// and the loops' integral limits (`*_i_limit`), which it fixes at
    /// build time (`attitude_pid_controller.c:118-131`, `pid.c:48`): x, y, z for the position and velocity loops (x and
    /// y in the yaw-aligned frame), roll, pitch, yaw for the attitude and
    /// rate loops.
    const GAINS: &'static [Gain] = &[
        three("pos_kp"),
        three("pos_ki"),
        three("pos_kd"),
        three("pos_kff"),
        three("pos_i_limit"),
        three("vel_kp"),
        three("vel_ki"),
        three("vel_kd"),
        three("vel_kff"),
        three("vel_i_limit"),
        three("vel_max"),
        one("roll_limit"),
        one("pitch_limit"),
        one("thrust_base"),
        one("thrust_min"),
        three("att_kp"),
        three("att_ki"),
        three("att_kd"),
        three("att_kff"),
        three("att_i_limit"),
        one("yaw_max_delta"),
        one("att_filter_enable"),
        one("att_filter_cutoff"),
        three("rate_kp"),
        three("rate_ki"),
        three("rate_kd"),
        three("rate_kff"),
        three("rate_i_limit"),
        one("rate_filter_enable"),
        three("rate_filter_cutoff"),
    ];

    /// The controller as `controllerPidInit` leaves it at boot
    /// (`controller_pid.c:28-32`), with the cf2 defaults.
    fn new() -> Self {
        let position_filter =
            DerivativeFilter::new(true, POSITION_HZ as f32, POSITION_FILTER_CUTOFF_HZ);
        let velocity_filter =
            DerivativeFilter::new(true, POSITION_HZ as f32, VELOCITY_FILTER_CUTOFF_HZ);
        let position =
            |gains| Loop::new(gains, DEFAULT_INTEGRAL_LIMIT, POSITION_DT, position_filter);
        let velocity =
            |gains| Loop::new(gains, DEFAULT_INTEGRAL_LIMIT, POSITION_DT, velocity_filter);
        let mut pid = Pid {
            // kp, ki, kd, kff (`platform_defaults_cf2.h:158-171`).
            position: [
                position([2.0, 0.0, 0.0, 0.0]),
                position([2.0, 0.0, 0.0, 0.0]),
                position([2.0, 0.5, 0.0, 0.0]),
            ],
            // `platform_defaults_cf2.h:132-145`.
            velocity: [
                velocity([25.0, 1.0, 0.0, 0.0]),
                velocity([25.0, 1.0, 0.0, 0.0]),
                velocity([25.0, 15.0, 0.0, 0.0]),
            ],
            // Gains and integral limits, `platform_defaults_cf2.h:114-130`;
            // the filters are set below.
            attitude: [
                Loop::new(
                    [6.0, 3.0, 0.0, 0.0],
                    20.0,
                    ATTITUDE_DT,
                    DerivativeFilter::Off,
                ),
                Loop::new(
                    [6.0, 3.0, 0.0, 0.0],
                    20.0,
                    ATTITUDE_DT,
                    DerivativeFilter::Off,
                ),
                Loop::new(
                    [6.0, 1.0, 0.35, 0.0],
                    360.0,
                    ATTITUDE_DT,
                    DerivativeFilter::Off,
                ),
            ],
            // `platform_defaults_cf2.h:96-112`.
            rate: [
                Loop::new(
                    [250.0, 500.0, 2.5, 0.0],
                    33.3,
                    ATTITUDE_DT,
                    DerivativeFilter::Off,
                ),
                Loop::new(
                    [250.0, 500.0, 2.5, 0.0],
                    33.3,
                    ATTITUDE_DT,
                    DerivativeFilter::Off,
                ),
                Loop::new(
                    [120.0, 16.7, 0.0, 0.0],
                    166.7,
                    ATTITUDE_DT,
                    DerivativeFilter::Off,
                ),
            ],
            // `PID_POS_VEL_*_MAX`, `platform_defaults_cf2.h:173-175`.
            velocity_max: Vec3::new(1.0, 1.0, 1.0),
            // `PID_VEL_ROLL_MAX`, `PID_VEL_PITCH_MAX`,
            // `platform_defaults_cf2.h:152-153`.
            roll_limit: 20.0,
            pitch_limit: 20.0,
            // `PID_VEL_THRUST_BASE`, `PID_VEL_THRUST_MIN`,
            // `platform_defaults_cf2.h:154,156`.
            thrust_base: 36000,
            thrust_min: 20000,
            // `YAW_MAX_DELTA`, `platform_defaults.h:119`.
            yaw_max_delta: 0.0,
            // `ATTITUDE_LPF_*`, `ATTITUDE_*_RATE_LPF_*`,
            // `platform_defaults.h:97-114`.
            attitude_filter_enabled: false,
            attitude_filter_cutoff: 15.0,
            rate_filter_enabled: false,
            rate_filter_cutoff: Vec3::new(30.0, 30.0, 30.0),
            attitude_desired: Vec3::zeros(),
            actuator_thrust: 0.0,
            previous_mode: super::Modes::default(),
        };
        pid.rebuild_attitude_filters();
        pid
    }

    fn gain(&self, name: &str) -> Option<Vec3> {
        let same = |v: f32| Some(Vec3::new(v, v, v));
        let flag = |on: bool| same(if on { 1.0 } else { 0.0 });
        if let Some((stage, term)) = loop_gain(name) {
            let loops = match stage {
                Stage::Position => &self.position,
                Stage::Velocity => &self.velocity,
                Stage::Attitude => &self.attitude,
                Stage::Rate => &self.rate,
            };
            return Some(Vec3::from_fn(|axis, _| loops[axis].value(term)));
        }
        match name {
            "vel_max" => Some(self.velocity_max),
            "roll_limit" => same(self.roll_limit),
            "pitch_limit" => same(self.pitch_limit),
            "thrust_base" => same(f32::from(self.thrust_base)),
            "thrust_min" => same(f32::from(self.thrust_min)),
            "yaw_max_delta" => same(self.yaw_max_delta),
            "att_filter_enable" => flag(self.attitude_filter_enabled),
            "att_filter_cutoff" => same(self.attitude_filter_cutoff),
            "rate_filter_enable" => flag(self.rate_filter_enabled),
            "rate_filter_cutoff" => Some(self.rate_filter_cutoff),
            _ => None,
        }
    }

    /// Sets a gain. The thrust base and minimum are `uint16_t` counts in
    /// the firmware: the value is truncated and held within [0, 65535].
    /// The filter switches and cutoffs take effect as the firmware's
    /// persistent parameters do, at boot: the filters are set up anew, at
    /// rest (set them before the first tick to match a firmware booted
    /// with them). A filter switch is on for any value but 0.
    fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
        if let Some((stage, term)) = loop_gain(name) {
            for (axis, l) in self.stage(stage).iter_mut().enumerate() {
                *l.term(term) = value[axis];
            }
            return true;
        }
        match name {
            "vel_max" => self.velocity_max = value,
            "roll_limit" => self.roll_limit = value.x,
            "pitch_limit" => self.pitch_limit = value.x,
            "thrust_base" => self.thrust_base = value.x as u16,
            "thrust_min" => self.thrust_min = value.x as u16,
            "yaw_max_delta" => self.yaw_max_delta = value.x,
            "att_filter_enable" => {
                self.attitude_filter_enabled = value.x != 0.0;
                self.rebuild_attitude_filters();
            }
            "att_filter_cutoff" => {
                self.attitude_filter_cutoff = value.x;
                self.rebuild_attitude_filters();
            }
            "rate_filter_enable" => {
                self.rate_filter_enabled = value.x != 0.0;
                self.rebuild_attitude_filters();
            }
            "rate_filter_cutoff" => {
                self.rate_filter_cutoff = value;
                self.rebuild_attitude_filters();
            }
            _ => return false,
        }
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
        // A change of any axis's mode resets every loop, so that the new
        // mode starts without a bump (`controller_pid.c:66-83`).
        if setpoint.mode != self.previous_mode {
            self.previous_mode = setpoint.mode;
            self.reinitialize(state);
        }

        // The commands a tick without the attitude loops keeps. The
        // firmware's `control_t` is a union: one last written in another
        // mode has no legacy commands, taken here as 0.
        let (mut roll, mut pitch, mut yaw) = match *control {
            Control::Legacy {
                roll, pitch, yaw, ..
            } => (roll, pitch, yaw),
            Control::ForceTorque { .. } => (0, 0, 0),
        };

        let attitude_tick = runs_at(ATTITUDE_HZ, tick);
        if attitude_tick {
            self.update_yaw_desired(setpoint, state);
        }
        if runs_at(POSITION_HZ, tick) {
            self.position_and_velocity(setpoint, state);
        }
        if attitude_tick {
            (roll, pitch, yaw) = self.attitude_and_rate(setpoint, sensors, state);
        }

        let mut thrust = self.actuator_thrust;
        // No thrust: no commands, every loop reset, and the yaw to fly
        // taken from the estimate (`controller_pid.c:163-179`).
        if thrust == 0.0 {
            thrust = 0.0;
            (roll, pitch, yaw) = (0, 0, 0);
            self.reinitialize(state);
            self.attitude_desired.z = state.attitude.z;
        }
        *control = Control::Legacy {
            roll,
            pitch,
            yaw,
            thrust,
        };
    }

    fn desired_attitude(&self) -> Option<Vec3> {
        Some(self.attitude_desired)
    }
}

impl Pid {
    /// The attitude and rate loops' derivative filters set up from the
    /// filter gains, at rest.
    fn rebuild_attitude_filters(&mut self) {
        let attitude = self.attitude_filter();
        for l in &mut self.attitude {
            l.filter = attitude;
        }
        for axis in 0..3 {
            self.rate[axis].filter = self.rate_filter(axis);
        }
    }
}

#[cfg(test)]
#[path = "pid_tests.rs"]
mod tests;
