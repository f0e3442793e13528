//! The firmware's INDI controller (`crazyflie-indi`): incremental nonlinear
//! dynamic inversion of the attitude (Smeur, Chu & de Croon 2016, "Adaptive
//! incremental nonlinear dynamic inversion for attitude control of micro
//! air vehicles", JGCD 39(3)) with its cascaded INDI position loop (Smeur,
//! de Croon & Chu 2018, "Cascaded incremental nonlinear dynamic inversion
//! for MAV disturbance rejection", CEP 73), as `controller_indi.c` and
//! `position_controller_indi.c` run them (firmware 2a18fc2; every
//! file:line below is at that commit).
//!
//! Both loops run at the attitude rate, 500 Hz (`controller_indi.c:153,177`,
//! `stabilizer_types.h:372`), on the even ticks; on the others the
//! controller writes its last command again, unless the thrust threshold
//! below clears it. It works in its own frame: NED for the world and FRD
//! for the body, so it negates the firmware's y and z (position, velocity,
//! acceleration, pitch and yaw rates) and its yaw (`controller_indi.c:166,
//! 221,240-241`, `position_controller_indi.c:125-134,158-159,167`); roll
//! and the legacy pitch angle keep their sign (`controller_indi.c:197,209`).
//!
//! **Attitude (inner) loop**, per axis (p, q, r): a rate reference
//! `omega_ref = K_att (eta_d - eta)` (`controller_indi.c:219-221`; the yaw
//! error is not wrapped), or the setpoint's rate in the roll and pitch rate
//! modes (`:226-233`); a reference angular acceleration
//! `nu = K_rate (omega_ref - omega)` from the raw gyro (`:266-273`); the
//! measured angular acceleration `alpha_f` as the finite difference of the
//! gyro through a second-order Butterworth low pass (8 Hz, `:243,249,98`);
//! the increment `du = G1^-1 (nu - alpha_f)`, with the yaw axis solving
//! `(G1r + G2) du_r = nu_r - alpha_f,r + G2 du_r,prev` for the rotor
//! inertia's reaction torque (`:283-285`); the command
//! `u = u_f + du`, where `u_f` is the actuator estimate through the same
//! low pass as the gyro, so that both are delayed alike (`:254,292-294`),
//! bounded to `+-bound_ctrl_input` (`:297-299`); and the actuator estimate
//! `u_act += act_dyn (u - u_act)`, a first-order motor model
//! (`:303-305`). The commands go out in the legacy mode, truncated to
//! int16 counts, with the thrust in PWM counts (`:150,329-332`).
//!
//! **Position (outer) loop**: a velocity reference `K_xi (xi_d - xi)` on
//! the axes with an absolute position setpoint, the setpoint velocity on
//! the others (`position_controller_indi.c:132-148`); an acceleration
//! reference `K_dxi (v_ref - v)` (`:151-153`); the accelerometer (specific
//! force, body) and the attitude through 8 Hz Butterworth low passes
//! (`:157-168`); the filtered specific force rotated to NED plus gravity
//! as the measured acceleration (`:180-185`); and the increments of roll,
//! pitch and thrust from the pseudo-inverse of the control effectiveness
//! `G = [-g dr3/dphi, -g dr3/dtheta, r3]`, with `r3` the body z axis in NED
//! (`:195-245`). The thrust increment is scaled from m/s^2 to PWM counts by
//! `1 / K_thr` (`:245`) and added to the previous thrust command through
//! the same low pass and actuator model (`:248-254`); the thrust is clamped
//! to `[0, 60000]` (`:261`, `position_controller_indi.h:31-32`) and the
//! roll and pitch commands to `+-pq_clamping` deg (`:262-263`).
//!
//! **Thrust threshold** (`controller_indi.c:309-326`), every tick: below
//! `thrust_threshold` the actuator estimate and the command are zeroed
//! (and the reference acceleration, which is formed afresh before each
//! use; not the filters nor the yaw increment's memory); at a thrust of exactly zero the yaw setpoint is reset to the
//! state's yaw, in degrees where the loop keeps radians (`:324`), a quirk
//! kept here: the next attitude tick overwrites it in the absolute yaw
//! mode, and carries it on in the rate mode.
//!
//! **Yaw rate mode** (`controller_indi.c:155-162`): the setpoint's yaw rate
//! (deg/s) is integrated into the yaw setpoint, which is wrapped to
//! [-180, 180] and then converted to radians, at each attitude tick: the
//! firmware keeps the result in radians and adds degrees to it at the next
//! tick, so in this mode the yaw setpoint is scaled by pi/180 at every
//! tick. Kept as the firmware computes it.
//!
//! Not here: the firmware's switch `ctrlINDI.outerLoopActive = 0`
//! (`controller_indi.c:37,170-172,419`), which hands the position loop to
//! the cascaded PID's position controller (`position_controller_pid.c`);
//! this controller always flies its own INDI position loop, the firmware's
//! default. The PID resets the firmware calls (`controller_indi.c:228,232,
//! 320-321`) touch only that PID's state and change nothing here.
//!
//! All arithmetic is in f32, in the firmware's order of operations where
//! it changes the roundoff, with std's `sin`, `cos` and `tan` (the
//! firmware's `sinf`, `cosf`, `tanf`).

use std::f32::consts::PI;

use super::math3d::{clamp, radians};
use super::{Axes, AxisMode, Control, Firmware, FwState, Gain, Sensors, Setpoint, Vec3, runs_at};

/// Both loops' rate, Hz (`ATTITUDE_RATE`, `stabilizer_types.h:365,372`).
pub const RATE_HZ: u32 = 500;

/// Their period, s (`ATTITUDE_UPDATE_DT`, `controller_indi.h:38`).
const DT: f32 = 1.0 / RATE_HZ as f32;

/// Gravity as the position loop writes it, m/s^2
/// (`position_controller_indi.c:157,185,195`).
const GRAVITY: f32 = 9.81;

/// The thrust command's limits, PWM counts (`MIN_THRUST`, `MAX_THRUST`,
/// `position_controller_indi.h:31-32`).
const THRUST_LIMITS: (f32, f32) = (0.0, 60000.0);

/// The position loop's low-pass cutoff, Hz (`POSITION_INDI_FILT_CUTOFF`,
/// `position_controller_indi.h:35`); not a parameter.
const OUTER_CUTOFF_HZ: f32 = 8.0;

/// The position loop's actuator model coefficient, set from the attitude
/// loop's default roll value (`position_controller_indi.c:55`,
/// `controller_indi.h:69`) and not from its parameter.
const OUTER_ACT_DYN: f32 = 0.03149;

/// The Butterworth quality factor the firmware passes, `0.7071`
/// (`filter.h:169`), as the f32 its argument holds: four digits, not
/// `1 / sqrt(2)`, and its roundoff is the firmware's.
#[allow(clippy::approx_constant)]
const BUTTERWORTH_Q: f32 = 0.7071;

/// `angle` (deg) brought into [-180, 180] by whole turns
/// (`controller_indi.c:102-114,157-160`).
#[inline]
fn wrap_degrees(mut angle: f32) -> f32 {
    while angle > 180.0 {
        angle -= 360.0;
    }
    while angle < -180.0 {
        angle += 360.0;
    }
    angle
}

/// The second-order low pass INDI filters with (`filter.h:51-139`, from
/// Paparazzi), not the `lpf2p` of the gyro driver: the continuous
/// `H(s) = 1 / (s^2/w^2 + s/(w Q) + 1)` made discrete by the bilinear
/// transform with `K = tan(Ts / (2 tau))` (`tau = 1 / w`), run in direct
/// form I on its last two inputs and outputs:
/// `y = b0 x + b1 x1 + b0 x2 - a1 y1 - a2 y2`, with
/// `a1 = 2 (K^2 - 1) / P`, `a2 = (K^2 - K/Q + 1) / P`, `b0 = K^2 / P`,
/// `b1 = 2 b0` and `P = K^2 + K/Q + 1` (`filter.h:101-135`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Butterworth2 {
    a1: f32,
    a2: f32,
    b0: f32,
    b1: f32,
    /// The last two inputs, newest first.
    input: [f32; 2],
    /// The last two outputs, newest first.
    output: [f32; 2],
}

impl Butterworth2 {
    /// The Butterworth case (`Q = 0.7071`, `filter.h:167-170`) with its
    /// cutoff at `cutoff_hz`, sampled every `sample_time` s, its history
    /// all at `value`. The time constant is `tau = 1 / (2 pi fc)`
    /// (`controller_indi.c:64-65`).
    pub fn new(cutoff_hz: f32, sample_time: f32, value: f32) -> Self {
        let tau = 1.0 / (2.0 * PI * cutoff_hz);
        let k = (sample_time / (2.0 * tau)).tan();
        let poly = k * k + k / BUTTERWORTH_Q + 1.0;
        let b0 = k * k / poly;
        Butterworth2 {
            a1: 2.0 * (k * k - 1.0) / poly,
            a2: (k * k - k / BUTTERWORTH_Q + 1.0) / poly,
            b0,
            b1: 2.0 * b0,
            input: [value; 2],
            output: [value; 2],
        }
    }

    /// Filters `value` and returns the new output.
    #[inline]
    pub fn update(&mut self, value: f32) -> f32 {
        let out = self.b0 * value + self.b1 * self.input[0] + self.b0 * self.input[1]
            - self.a1 * self.output[0]
            - self.a2 * self.output[1];
        self.input = [value, self.input[0]];
        self.output = [out, self.output[0]];
        out
    }

    /// The newest output.
    #[inline]
    pub fn last(&self) -> f32 {
        self.output[0]
    }

    /// The newest output less the one before it.
    #[inline]
    fn step_change(&self) -> f32 {
        self.output[0] - self.output[1]
    }
}

/// Three filters at one rate, at rest, the third with its own cutoff.
fn filters(cutoff_hz: f32, cutoff_third_hz: f32) -> [Butterworth2; 3] {
    [
        Butterworth2::new(cutoff_hz, DT, 0.0),
        Butterworth2::new(cutoff_hz, DT, 0.0),
        Butterworth2::new(cutoff_third_hz, DT, 0.0),
    ]
}

/// The gains and limits of INDI, with the firmware's defaults: its
/// `ctrlINDI` and `posCtrlIndi` parameters, and the position loop's thrust
/// map. Per-axis values are roll, pitch, yaw (p, q, r) in INDI's FRD
/// frame, or x, y, z in its NED frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndiGains {
    /// Below this thrust (PWM counts) the command and the actuator
    /// estimate are held at zero (`ctrlINDI.thrust_threshold`, default 300,
    /// `controller_indi.c:29,345`).
    pub thrust_threshold: f32,
    /// Bound of the roll, pitch and yaw commands, counts
    /// (`ctrlINDI.bound_ctrl_input`, default 32000, `controller_indi.c:30,349`).
    pub bound_ctrl_input: f32,
    /// Control effectiveness, rad/s^2 per count, p, q, r
    /// (`ctrlINDI.g1_p`, `g1_q`, `g1_r`, defaults 0.0066146, 0.0052125,
    /// 0.001497, `controller_indi.h:47-49`, `controller_indi.c:354-362`).
    pub g1: Vec3,
    /// Yaw effectiveness of a change of the command, the rotors' inertia,
    /// rad/s^2 per count (`ctrlINDI.g2`, default 0.000043475,
    /// `controller_indi.h:50`, `controller_indi.c:366`).
    pub g2: f32,
    /// Attitude error to rate reference gains, 1/s, p, q, r
    /// (`ctrlINDI.ref_err_p`, `_q`, `_r`, default 5, `controller_indi.h:59-61`,
    /// `controller_indi.c:371-379`).
    pub ref_err: Vec3,
    /// Rate error to angular acceleration reference gains, 1/s, p, q, r
    /// (`ctrlINDI.ref_rate_p`, `_q`, `_r`, default 24,
    /// `controller_indi.h:64-66`, `controller_indi.c:384-392`).
    pub ref_rate: Vec3,
    /// Actuator model coefficient per attitude tick, p, q, r
    /// (`ctrlINDI.act_dyn_p`, `_q`, `_r`, default 0.03149,
    /// `controller_indi.h:69-71`, `controller_indi.c:397-405`).
    pub act_dyn: Vec3,
    /// Low-pass cutoff of the gyro and the actuator estimate for roll and
    /// pitch, Hz (`ctrlINDI.filt_cutoff`, default 8, `controller_indi.h:41`,
    /// `controller_indi.c:410`).
    pub filt_cutoff: f32,
    /// The same for yaw, Hz (`ctrlINDI.filt_cutoff_r`, default 8,
    /// `controller_indi.h:44`, `controller_indi.c:414`).
    pub filt_cutoff_r: f32,
    /// Position error to velocity reference gains, 1/s, x, y, z
    /// (`posCtrlIndi.K_xi_x`, `_y`, `_z`, default 1,
    /// `position_controller_indi.c:32-34,282-290`).
    pub k_xi: Vec3,
    /// Velocity error to acceleration reference gains, 1/s, x, y, z
    /// (`posCtrlIndi.K_dxi_x`, `_y`, `_z`, default 5,
    /// `position_controller_indi.c:36-38,295-303`).
    pub k_dxi: Vec3,
    /// Bound of the roll and pitch the position loop asks for, deg
    /// (`posCtrlIndi.pq_clamping`, default 10,
    /// `position_controller_indi.c:43,308`).
    pub pq_clamping: f32,
    /// Acceleration per PWM count of thrust, m/s^2 per count (`K_thr`,
    /// default 0.00024730, `position_controller_indi.c:40`; a global of the
    /// firmware, not one of its parameters).
    pub k_thr: f32,
}

impl Default for IndiGains {
    fn default() -> Self {
        IndiGains {
            thrust_threshold: 300.0,
            bound_ctrl_input: 32000.0,
            g1: Vec3::new(0.0066146, 0.0052125, 0.001497),
            g2: 0.000043475,
            ref_err: Vec3::new(5.0, 5.0, 5.0),
            ref_rate: Vec3::new(24.0, 24.0, 24.0),
            act_dyn: Vec3::new(0.03149, 0.03149, 0.03149),
            filt_cutoff: 8.0,
            filt_cutoff_r: 8.0,
            k_xi: Vec3::new(1.0, 1.0, 1.0),
            k_dxi: Vec3::new(5.0, 5.0, 5.0),
            pq_clamping: 10.0,
            k_thr: 0.00024730,
        }
    }
}

/// The position loop's memory: its filters and its last thrust.
#[derive(Debug, Clone, PartialEq)]
struct OuterLoop {
    /// Specific force, m/s^2, body FRD.
    accel: [Butterworth2; 3],
    /// Roll, pitch, yaw, rad, FRD/NED.
    attitude: [Butterworth2; 3],
    /// The thrust command (the firmware keeps three, filters one).
    thrust: Butterworth2,
    /// The thrust command through the low pass and the actuator model,
    /// counts.
    thrust_inner: f32,
    /// The last thrust command, clamped, counts.
    thrust_command: f32,
}

impl OuterLoop {
    fn new() -> Self {
        OuterLoop {
            accel: filters(OUTER_CUTOFF_HZ, OUTER_CUTOFF_HZ),
            attitude: filters(OUTER_CUTOFF_HZ, OUTER_CUTOFF_HZ),
            thrust: Butterworth2::new(OUTER_CUTOFF_HZ, DT, 0.0),
            thrust_inner: 0.0,
            thrust_command: 0.0,
        }
    }

    /// One attitude tick: roll and pitch (rad) and thrust (counts) for
    /// the inner loop.
    fn step(
        &mut self,
        gains: &IndiGains,
        setpoint: &Setpoint,
        sensors: &Sensors,
        state: &FwState,
    ) -> Vec3 {
        // World z up and body FLU to NED and FRD: y and z change sign.
        let ned = |v: Vec3| Vec3::new(v.x, -v.y, -v.z);
        let position = ned(state.position);
        let velocity = ned(state.velocity);
        let target = ned(setpoint.position);
        let mut velocity_ref = ned(setpoint.velocity);
        let axis_modes = [setpoint.mode.x, setpoint.mode.y, setpoint.mode.z];
        for i in 0..3 {
            if axis_modes[i] == AxisMode::Absolute {
                velocity_ref[i] = gains.k_xi[i] * (target[i] - position[i]);
            }
        }
        let accel_ref = Vec3::from_fn(|i, _| gains.k_dxi[i] * (velocity_ref[i] - velocity[i]));

        let specific_force = Vec3::new(
            sensors.acc.x * GRAVITY,
            (-sensors.acc.y) * GRAVITY,
            (-sensors.acc.z) * GRAVITY,
        );
        let force_f = Vec3::from_fn(|i, _| self.accel[i].update(specific_force[i]));
        let attitude = Vec3::new(
            radians(state.attitude.x),
            radians(state.attitude.y),
            -radians(state.attitude.z),
        );
        let att = Vec3::from_fn(|i, _| self.attitude[i].update(attitude[i]));

        let (s_phi, c_phi) = (att.x.sin(), att.x.cos());
        let (s_th, c_th) = (att.y.sin(), att.y.cos());
        let (s_psi, c_psi) = (att.z.sin(), att.z.cos());
        // Body FRD to NED, R = Rz(psi) Ry(theta) Rx(phi), row by row.
        let r = [
            [
                c_th * c_psi,
                s_phi * s_th * c_psi - c_phi * s_psi,
                c_phi * s_th * c_psi + s_phi * s_psi,
            ],
            [
                c_th * s_psi,
                s_phi * s_th * s_psi + c_phi * c_psi,
                c_phi * s_th * s_psi - s_phi * c_psi,
            ],
            [-s_th, s_phi * c_th, c_phi * c_th],
        ];
        let mut accel = [0.0f32; 3];
        for i in 0..3 {
            accel[i] = r[i][0] * force_f.x + r[i][1] * force_f.y + r[i][2] * force_f.z;
        }
        accel[2] += GRAVITY;
        let err = Vec3::from_fn(|i, _| accel_ref[i] - accel[i]);

        // d(-T r3 / m)/d(phi, theta, T/m) at T/m = g: the columns
        // -g dr3/dphi, -g dr3/dtheta and r3 (r3: the body z axis in NED).
        let minus_g = -GRAVITY;
        let g = [
            [
                (c_phi * s_psi - s_phi * s_th * c_psi) * minus_g,
                (c_phi * c_th * c_psi) * minus_g,
                s_phi * s_psi + c_phi * s_th * c_psi,
            ],
            [
                (-c_phi * c_psi - s_phi * s_th * s_psi) * minus_g,
                (c_phi * c_th * s_psi) * minus_g,
                -s_phi * c_psi + c_phi * s_th * s_psi,
            ],
            [
                (-s_phi * c_th) * minus_g,
                (-c_phi * s_th) * minus_g,
                c_phi * c_th,
            ],
        ];
        let increments = pseudo_inverse_times(&g, &err);
        let thrust_increment = -increments[2] / gains.k_thr;

        let filtered = self.thrust.update(self.thrust_command);
        self.thrust_inner += OUTER_ACT_DYN * (filtered - self.thrust_inner);
        self.thrust_command = clamp(
            thrust_increment + self.thrust_inner,
            THRUST_LIMITS.0,
            THRUST_LIMITS.1,
        );
        let tilt = radians(gains.pq_clamping);
        Vec3::new(
            clamp(att.x + increments[0], -tilt, tilt),
            clamp(att.y + increments[1], -tilt, tilt),
            self.thrust_command,
        )
    }
}

/// `(G^T G)^-1 G^T e`, the least-squares solution of `G x = e`, with
/// `(G^T G)^-1` as its adjugate over its determinant (the rule of Sarrus),
/// each sum of products left to right as the firmware forms them
/// (`position_controller_indi.c:207-245`).
fn pseudo_inverse_times(g: &[[f32; 3]; 3], e: &Vec3) -> [f32; 3] {
    let mut a = [[0.0f32; 3]; 3];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, aij) in row.iter_mut().enumerate() {
            *aij = g[0][i] * g[0][j] + g[1][i] * g[1][j] + g[2][i] * g[2][j];
        }
    }
    let det = (a[0][0] * a[1][1] * a[2][2]
        + a[0][1] * a[1][2] * a[2][0]
        + a[1][0] * a[2][1] * a[0][2])
        - (a[0][2] * a[1][1] * a[2][0] + a[0][0] * a[2][1] * a[1][2] + a[0][1] * a[1][0] * a[2][2]);
    // Entry (i, j) of the inverse: the cofactor of (j, i) over det.
    let mut inv = [[0.0f32; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let (j1, j2, i1, i2) = ((j + 1) % 3, (j + 2) % 3, (i + 1) % 3, (i + 2) % 3);
            *v = (a[j1][i1] * a[j2][i2] - a[j1][i2] * a[j2][i1]) / det;
        }
    }
    // (G^T G)^-1 G^T, then times e.
    let mut out = [0.0f32; 3];
    for (i, o) in out.iter_mut().enumerate() {
        let mut row = [0.0f32; 3];
        for (j, r) in row.iter_mut().enumerate() {
            *r = inv[i][0] * g[j][0] + inv[i][1] * g[j][1] + inv[i][2] * g[j][2];
        }
        *o = row[0] * e.x + row[1] * e.y + row[2] * e.z;
    }
    out
}

/// The firmware's INDI controller with its INDI position loop: its gains
/// and the memory of its filters, actuator models and increments.
#[derive(Debug, Clone, PartialEq)]
pub struct Indi {
    /// Gains and limits (set through [`Firmware::set_gain`], which
    /// rebuilds the filters when a cutoff changes).
    gains: IndiGains,
    /// Roll, pitch, yaw asked for, rad, FRD/NED (see the module's notes on
    /// the yaw in degrees).
    attitude_desired: Vec3,
    /// The thrust for the next command, counts.
    thrust: f32,
    /// The gyro, rad/s, FRD, through the low pass.
    rate: [Butterworth2; 3],
    /// The actuator estimate through the low pass.
    actuator: [Butterworth2; 3],
    /// The actuator estimate, counts.
    actuator_estimate: Vec3,
    /// The last increment, counts.
    increment: Vec3,
    /// The last command, counts.
    command: Vec3,
    /// The position loop.
    outer: OuterLoop,
}

impl Indi {
    /// Its gains and limits.
    pub fn gains(&self) -> &IndiGains {
        &self.gains
    }

    /// The inner loop at an attitude tick.
    fn attitude_tick(&mut self, setpoint: &Setpoint, sensors: &Sensors, state: &FwState) {
        let gains = self.gains;
        let reference = self.outer.step(&gains, setpoint, sensors, state);
        if setpoint.mode.z == AxisMode::Disable {
            self.thrust = setpoint.thrust;
        } else {
            self.thrust = reference.z;
        }
        self.attitude_desired.x = if setpoint.mode.x == AxisMode::Disable {
            radians(setpoint.attitude.x)
        } else {
            reference.x
        };
        self.attitude_desired.y = if setpoint.mode.y == AxisMode::Disable {
            radians(setpoint.attitude.y)
        } else {
            reference.y
        };

        let attitude = Vec3::new(
            radians(state.attitude.x),
            radians(state.attitude.y),
            -radians(state.attitude.z),
        );
        let mut rate_ref =
            Vec3::from_fn(|i, _| gains.ref_err[i] * (self.attitude_desired[i] - attitude[i]));
        if setpoint.mode.roll == AxisMode::Velocity {
            rate_ref.x = radians(setpoint.attitude_rate.x);
        }
        if setpoint.mode.pitch == AxisMode::Velocity {
            rate_ref.y = radians(setpoint.attitude_rate.y);
        }

        // The gyro in FRD: pitch and yaw rates change sign.
        let rates = Vec3::new(
            radians(sensors.gyro.x),
            -radians(sensors.gyro.y),
            -radians(sensors.gyro.z),
        );
        for i in 0..3 {
            self.rate[i].update(rates[i]);
            self.actuator[i].update(self.actuator_estimate[i]);
        }
        let angular_accel = Vec3::from_fn(|i, _| self.rate[i].step_change() * RATE_HZ as f32);
        let accel_ref = Vec3::from_fn(|i, _| gains.ref_rate[i] * (rate_ref[i] - rates[i]));

        self.increment.x = 1.0 / gains.g1.x * (accel_ref.x - angular_accel.x);
        self.increment.y = 1.0 / gains.g1.y * (accel_ref.y - angular_accel.y);
        self.increment.z = 1.0 / (gains.g1.z + gains.g2)
            * (accel_ref.z - angular_accel.z + gains.g2 * self.increment.z);

        let bound = gains.bound_ctrl_input;
        for i in 0..3 {
            self.command[i] = clamp(self.actuator[i].last() + self.increment[i], -bound, bound);
            self.actuator_estimate[i] +=
                gains.act_dyn[i] * (self.command[i] - self.actuator_estimate[i]);
        }
    }
}

/// A command in counts as C converts a float to `int16_t`: toward zero;
/// out of range (only with a bound above 32767) held at the int16 limit.
#[inline]
fn counts(value: f32) -> i16 {
    value as i16
}

impl Firmware for Indi {
    const NAME: &'static str = "crazyflie-indi";
    const LOOPS: &'static str = "position and attitude at 500 Hz";

    const GAINS: &'static [Gain] = &[
        Gain {
            name: "thrust_threshold",
            axes: Axes::One,
        },
        Gain {
            name: "bound_ctrl_input",
            axes: Axes::One,
        },
        Gain {
            name: "g1",
            axes: Axes::Three,
        },
        Gain {
            name: "g2",
            axes: Axes::One,
        },
        Gain {
            name: "ref_err",
            axes: Axes::Three,
        },
        Gain {
            name: "ref_rate",
            axes: Axes::Three,
        },
        Gain {
            name: "act_dyn",
            axes: Axes::Three,
        },
        Gain {
            name: "filt_cutoff",
            axes: Axes::One,
        },
        Gain {
            name: "filt_cutoff_r",
            axes: Axes::One,
        },
        Gain {
            name: "k_xi",
            axes: Axes::Three,
        },
        Gain {
            name: "k_dxi",
            axes: Axes::Three,
        },
        Gain {
            name: "pq_clamping",
            axes: Axes::One,
        },
        Gain {
            name: "k_thr",
            axes: Axes::One,
        },
    ];

    /// As at boot (`controllerINDIInit`, `controller_indi.c:117-134`, on
    /// zeroed statics): filters at rest, every memory zero.
    fn new() -> Self {
        let gains = IndiGains::default();
        Indi {
            gains,
            attitude_desired: Vec3::zeros(),
            thrust: 0.0,
            rate: filters(gains.filt_cutoff, gains.filt_cutoff_r),
            actuator: filters(gains.filt_cutoff, gains.filt_cutoff_r),
            actuator_estimate: Vec3::zeros(),
            increment: Vec3::zeros(),
            command: Vec3::zeros(),
            outer: OuterLoop::new(),
        }
    }

    fn gain(&self, name: &str) -> Option<Vec3> {
        let g = &self.gains;
        let one = |v: f32| Some(Vec3::new(v, v, v));
        match name {
            "thrust_threshold" => one(g.thrust_threshold),
            "bound_ctrl_input" => one(g.bound_ctrl_input),
            "g1" => Some(g.g1),
            "g2" => one(g.g2),
            "ref_err" => Some(g.ref_err),
            "ref_rate" => Some(g.ref_rate),
            "act_dyn" => Some(g.act_dyn),
            "filt_cutoff" => one(g.filt_cutoff),
            "filt_cutoff_r" => one(g.filt_cutoff_r),
            "k_xi" => Some(g.k_xi),
            "k_dxi" => Some(g.k_dxi),
            "pq_clamping" => one(g.pq_clamping),
            "k_thr" => one(g.k_thr),
            _ => None,
        }
    }

    /// Sets a gain. A cutoff rebuilds the gyro and actuator filters at
    /// rest, as the firmware's init does with the parameter's value
    /// (`controller_indi.c:61-73,129`): the firmware reads the cutoffs only
    /// there.
    fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
        let g = &mut self.gains;
        match name {
            "thrust_threshold" => g.thrust_threshold = value.x,
            "bound_ctrl_input" => g.bound_ctrl_input = value.x,
            "g1" => g.g1 = value,
            "g2" => g.g2 = value.x,
            "ref_err" => g.ref_err = value,
            "ref_rate" => g.ref_rate = value,
            "act_dyn" => g.act_dyn = value,
            "filt_cutoff" | "filt_cutoff_r" => {
                if name == "filt_cutoff" {
                    g.filt_cutoff = value.x;
                } else {
                    g.filt_cutoff_r = value.x;
                }
                self.rate = filters(g.filt_cutoff, g.filt_cutoff_r);
                self.actuator = filters(g.filt_cutoff, g.filt_cutoff_r);
            }
            "k_xi" => g.k_xi = value,
            "k_dxi" => g.k_dxi = value,
            "pq_clamping" => g.pq_clamping = value.x,
            "k_thr" => g.k_thr = value.x,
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
        if runs_at(RATE_HZ, tick) {
            // The yaw setpoint: integrated from the rate (deg/s) in the
            // rate mode, else the absolute yaw, wrapped, to NED radians
            // (`controller_indi.c:155-167`).
            self.attitude_desired.z = if setpoint.mode.yaw == AxisMode::Velocity {
                radians(wrap_degrees(
                    self.attitude_desired.z + setpoint.attitude_rate.z * DT,
                ))
            } else {
                -radians(wrap_degrees(setpoint.attitude.z))
            };
            self.attitude_tick(setpoint, sensors, state);
        }
        if self.thrust < self.gains.thrust_threshold {
            self.actuator_estimate = Vec3::zeros();
            self.command = Vec3::zeros();
            if self.thrust == 0.0 {
                self.attitude_desired.z = -state.attitude.z;
            }
        }
        *control = Control::Legacy {
            roll: counts(self.command.x),
            pitch: counts(self.command.y),
            yaw: counts(self.command.z),
            thrust: self.thrust,
        };
    }

    /// The roll, pitch and yaw the inner loop last aimed at, deg, in the
    /// firmware's sign (pitch legacy); after a zero thrust the yaw is the
    /// state's as the firmware holds it (see the module's notes).
    fn desired_attitude(&self) -> Option<Vec3> {
        let a = self.attitude_desired;
        Some(Vec3::new(
            a.x.to_degrees(),
            a.y.to_degrees(),
            -a.z.to_degrees(),
        ))
    }
}

#[cfg(test)]
#[path = "indi_tests.rs"]
mod tests;
