//! The Crazyflie's own flight controllers, flown as they fly in its
//! firmware (bitcraze/crazyflie-firmware): the types its controllers read
//! and write, in the firmware's conventions and in `f32` as it computes,
//! and the [`Firmware`] interface each controller implements.
//!
//! Each controller here is this project's own implementation, written from
//! its paper and from the firmware's documented behaviour, gains, limits
//! and quirks (every number cites the firmware's file:line); none is a copy
//! or a transliteration of the firmware's source (GPL-3.0).
//!
//! Conventions, as the firmware's `stabilizer_types.h` documents them: the
//! world frame has x forward, y left and z up; the body frame is FLU (x
//! forward, y left, z up); attitude angles are in degrees, with pitch in
//! the legacy CF2 sign (the negative of the FLU angle about y: nose up is
//! positive); body rates from the gyro in deg/s; accelerations in g. One
//! call of a controller is one tick of the 1 kHz stabilizer loop, counted
//! from 1 at boot; a controller runs its inner loops on the ticks where
//! `tick % (1000 / rate) == 0`.

use nalgebra::{Quaternion, Vector3};

pub use super::law::{Axes, Gain};

pub mod any;
pub mod brescianini;
pub mod filter;
pub mod indi;
pub mod lee;
pub mod math3d;
pub mod mellinger;
pub mod pid;
pub mod power;
#[cfg(test)]
pub(crate) mod recorded;
pub mod stabilizer;

/// A vector in the firmware's units (`Axis3f`, `point_t`, ...).
pub type Vec3 = Vector3<f32>;

/// The main loop's rate, Hz (`RATE_MAIN_LOOP`).
pub const MAIN_LOOP_HZ: u32 = 1000;

/// Whether a loop at `rate_hz` runs at stabilizer tick `tick`
/// (`RATE_DO_EXECUTE`: every `1000 / rate` ticks, at multiples of it).
#[inline]
pub fn runs_at(rate_hz: u32, tick: u32) -> bool {
    tick.is_multiple_of(MAIN_LOOP_HZ / rate_hz)
}

/// The state estimate the controllers read (`state_t`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FwState {
    /// Position, m, world (z up).
    pub position: Vec3,
    /// Velocity, m/s, world.
    pub velocity: Vec3,
    /// Roll, pitch and yaw, deg; pitch in the legacy sign (negated).
    pub attitude: Vec3,
    /// Attitude as a unit quaternion, body FLU to world (`w`, `x`, `y`, `z`).
    pub quaternion: Quaternion<f32>,
    /// Acceleration, g, world, with z not counting gravity.
    pub acc: Vec3,
}

/// What the sensors read (`sensorData_t`): the filtered gyro and
/// accelerometer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensors {
    /// Body rates, deg/s, body FLU.
    pub gyro: Vec3,
    /// Specific force, g, body FLU (1 g up at rest).
    pub acc: Vec3,
}

/// How a setpoint gives one axis (`stab_mode_t`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AxisMode {
    /// Not controlled.
    #[default]
    Disable,
    /// An absolute value.
    Absolute,
    /// A rate (velocity, or attitude rate).
    Velocity,
}

/// The modes of a setpoint's axes (`setpoint_t.mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Modes {
    /// Position or velocity, x.
    pub x: AxisMode,
    /// Position or velocity, y.
    pub y: AxisMode,
    /// Position or velocity, z.
    pub z: AxisMode,
    /// Roll angle or rate.
    pub roll: AxisMode,
    /// Pitch angle or rate.
    pub pitch: AxisMode,
    /// Yaw angle or rate.
    pub yaw: AxisMode,
    /// The attitude given as a quaternion.
    pub quat: AxisMode,
}

impl Modes {
    /// Position, velocity and yaw absolute, as the high-level commander
    /// writes a full-state setpoint.
    pub const FULL_STATE: Modes = Modes {
        x: AxisMode::Absolute,
        y: AxisMode::Absolute,
        z: AxisMode::Absolute,
        roll: AxisMode::Disable,
        pitch: AxisMode::Disable,
        yaw: AxisMode::Absolute,
        quat: AxisMode::Disable,
    };
}

/// What the controller is asked to do (`setpoint_t`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setpoint {
    /// Roll, pitch and yaw, deg (absolute attitude modes; yaw for a
    /// full-state setpoint).
    pub attitude: Vec3,
    /// Roll, pitch and yaw rates, deg/s.
    pub attitude_rate: Vec3,
    /// Attitude as a quaternion, body to world (quaternion mode).
    pub quaternion: Quaternion<f32>,
    /// Thrust, in the legacy units (attitude modes).
    pub thrust: f32,
    /// Position, m, world.
    pub position: Vec3,
    /// Velocity, m/s, world.
    pub velocity: Vec3,
    /// Acceleration, m/s^2, world.
    pub acceleration: Vec3,
    /// Jerk, m/s^3, world.
    pub jerk: Vec3,
    /// The velocity is given in the body frame.
    pub velocity_body: bool,
    /// How each axis is given.
    pub mode: Modes,
}

/// What a controller commands (`control_t`): a tick it skips leaves it
/// as it was.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Control {
    /// The legacy mode: attitude commands in int16 counts and a thrust in
    /// PWM counts (0 to 65535), for the legacy mixer.
    Legacy {
        /// Roll command, counts.
        roll: i16,
        /// Pitch command, counts.
        pitch: i16,
        /// Yaw command, counts.
        yaw: i16,
        /// Thrust, PWM counts.
        thrust: f32,
    },
    /// Collective thrust and body torques in SI units.
    ForceTorque {
        /// Thrust, N, along body z.
        thrust_si: f32,
        /// Torques about body x, y and z, N m.
        torque: Vec3,
    },
}

impl Default for Control {
    /// All zero, legacy: the firmware's `control_t` before the first command.
    fn default() -> Self {
        Control::Legacy {
            roll: 0,
            pitch: 0,
            yaw: 0,
            thrust: 0.0,
        }
    }
}

/// A flight controller of the firmware: its state between calls is its
/// own (the firmware's statics, or its `controllerX_t`).
pub trait Firmware: std::fmt::Debug + Clone + PartialEq {
    /// Its `[controller] type`: `crazyflie-pid`, `crazyflie-mellinger`, ...
    const NAME: &'static str;

    /// Its loops and the rates they run at, for the run's summary.
    const LOOPS: &'static str;

    /// The gains a `[controller]` table may set.
    const GAINS: &'static [Gain];

    /// The controller as the firmware initialises it, with its default
    /// gains.
    fn new() -> Self;

    /// Gain `name` (one of [`Firmware::GAINS`]); a one-value gain as
    /// three equal values.
    fn gain(&self, name: &str) -> Option<Vec3>;

    /// Sets gain `name`; a one-value gain takes `value.x`. False where the
    /// controller has no such gain.
    fn set_gain(&mut self, name: &str, value: Vec3) -> bool;

    /// One call at stabilizer tick `tick` (1 kHz, from 1 at boot): updates
    /// `control` on the ticks its loops run, and leaves it as it was on
    /// the others.
    fn step(
        &mut self,
        control: &mut Control,
        setpoint: &Setpoint,
        sensors: &Sensors,
        state: &FwState,
        tick: u32,
    );

    /// The attitude the controller last asked for, as roll, pitch, yaw in
    /// deg (pitch in the legacy sign), where it keeps one.
    fn desired_attitude(&self) -> Option<Vec3> {
        None
    }
}
