//! The firmware's Mellinger controller (`crazyflie-mellinger`): the
//! geometric tracking law of Mellinger & Kumar 2011 ("Minimum snap
//! trajectory generation and control for quadrotors", ICRA), as
//! `controller_mellinger.c` flies it at firmware commit 2a18fc2, with the
//! terms the firmware adds to the paper (`controller_mellinger.c:32-35`):
//! integrals of the position and attitude errors, a derivative of the
//! roll and pitch rate errors, and an attitude-only mode for manual
//! flight.
//!
//! One run, every second stabilizer tick (500 Hz):
//!
//! 1. Position and velocity errors `e_p = p_d - p`, `e_v = v_d - v`
//!    (world, z up); position integrals `i_p += e_p dt`, each clamped.
//! 2. The desired force `F_d = m a_d + m g e3 + K_p e_p + K_d e_v + K_i i_p`
//!    (paper eq. 4, gains in N/m), the commanded thrust its projection on
//!    the body z axis, `F = F_d . z_B` (eq. 5), and the desired body axes
//!    `z_d = F_d / |F_d|`, `y_d = (z_d x x_c) / |z_d x x_c|`, `x_d = y_d x z_d`
//!    with `x_c = [cos yaw_d, sin yaw_d, 0]` (eq. 6-8).
//! 3. The attitude error `e_R = vee(R_d^T R - R^T R_d)` (eq. 9, without the
//!    paper's 1/2), its y component negated into the firmware's legacy
//!    pitch sign; the rate error `e_w = w_d - w` in the same frame; the
//!    moment `M = -K_R e_R + K_w e_w + K_iM i_R + K_dw d(e_w)/dt`, in the
//!    units of the legacy mixer (counts).
//! 4. Thrust `F` times `mass_thrust` in PWM counts; the moments clamped to
//!    +-32000 and truncated to int16. A thrust at or below zero zeroes the
//!    moments and resets every integral.
//!
//! This is this project's implementation of that maths, from the paper
//! and from the firmware's documented behaviour; each number and rule
//! cites the firmware's file:line (paths under `src/` of
//! bitcraze/crazyflie-firmware at 2a18fc2).

use nalgebra::Quaternion;

use super::math3d::{clamp, cross, degrees, dot, normalize, radians};
use super::{Axes, AxisMode, Control, Firmware, FwState, Gain, Sensors, Setpoint, Vec3, runs_at};

/// The rate the controller runs at, Hz: `ATTITUDE_RATE`
/// (`stabilizer_types.h:372`), gated by `RATE_DO_EXECUTE`
/// (`controller_mellinger.c:135`, `stabilizer_types.h:377`).
pub const RATE_HZ: u32 = 500;

/// Its time step, s: `1 / ATTITUDE_RATE` in f32 (`controller_mellinger.c:139`).
const DT: f32 = 1.0 / RATE_HZ as f32;

/// Gravity, m/s^2 (`GRAVITY_MAGNITUDE`, `utils/interface/physicalConstants.h:29`).
const GRAVITY: f32 = 9.81;

/// The bound of the legacy moment commands, counts
/// (`controller_mellinger.c:315-317`).
const MOMENT_LIMIT: f32 = 32000.0;

/// The controller's gains and limits: the `ctrlMel` parameters
/// (`controller_mellinger.c:359-436`), with the firmware's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Vehicle mass the law assumes, kg. Default `CF_MASS` = 0.029 kg
    /// (`controller_mellinger.c:51`, `platform_defaults_cf2.h:54`: the
    /// CF2 without the thrust upgrade kit).
    pub mass: f32,
    /// PWM counts per newton of thrust. Default 132000
    /// (`controller_mellinger.c:52`).
    pub mass_thrust: f32,
    /// Position gain, x and y, N/m. Default 0.4 (`controller_mellinger.c:55`).
    pub kp_xy: f32,
    /// Velocity gain, x and y, N s/m. Default 0.2 (`controller_mellinger.c:56`).
    pub kd_xy: f32,
    /// Position integral gain, x and y, N/(m s). Default 0.05
    /// (`controller_mellinger.c:57`).
    pub ki_xy: f32,
    /// Bound of the x and y position integrals, m s. Default 2.0
    /// (`controller_mellinger.c:58`).
    pub i_range_xy: f32,
    /// Position gain, z, N/m. Default 1.25 (`controller_mellinger.c:61`).
    pub kp_z: f32,
    /// Velocity gain, z, N s/m. Default 0.4 (`controller_mellinger.c:62`).
    pub kd_z: f32,
    /// Position integral gain, z, N/(m s). Default 0.05
    /// (`controller_mellinger.c:63`).
    pub ki_z: f32,
    /// Bound of the z position integral, m s. Default 0.4
    /// (`controller_mellinger.c:64`).
    pub i_range_z: f32,
    /// Attitude gain, roll and pitch, counts (per unit of `e_R`). Default
    /// 70000 (`controller_mellinger.c:67`).
    pub kr_xy: f32,
    /// Attitude gain, yaw, counts. Default 60000 (`controller_mellinger.c:73`).
    pub kr_z: f32,
    /// Rate gain, roll and pitch, counts s/rad. Default 20000
    /// (`controller_mellinger.c:68`).
    pub kw_xy: f32,
    /// Rate gain, yaw, counts s/rad. Default 12000 (`controller_mellinger.c:74`).
    pub kw_z: f32,
    /// Attitude integral gain, roll and pitch, counts/s. Default 0
    /// (`controller_mellinger.c:69`).
    pub ki_m_xy: f32,
    /// Attitude integral gain, yaw, counts/s. Default 500
    /// (`controller_mellinger.c:75`).
    pub ki_m_z: f32,
    /// Gain on the derivative of the roll and pitch rate errors,
    /// counts s^2/rad. Default 200 (`controller_mellinger.c:79`).
    pub kd_omega_rp: f32,
    /// Bound of the roll and pitch attitude integrals, s. Default 1.0
    /// (`controller_mellinger.c:70`).
    pub i_range_m_xy: f32,
    /// Bound of the yaw attitude integral, s. Default 1500
    /// (`controller_mellinger.c:76`).
    pub i_range_m_z: f32,
}

impl Default for Gains {
    fn default() -> Self {
        Gains {
            mass: 0.029,
            mass_thrust: 132000.0,
            kp_xy: 0.4,
            kd_xy: 0.2,
            ki_xy: 0.05,
            i_range_xy: 2.0,
            kp_z: 1.25,
            kd_z: 0.4,
            ki_z: 0.05,
            i_range_z: 0.4,
            kr_xy: 70000.0,
            kr_z: 60000.0,
            kw_xy: 20000.0,
            kw_z: 12000.0,
            ki_m_xy: 0.0,
            ki_m_z: 500.0,
            kd_omega_rp: 200.0,
            i_range_m_xy: 1.0,
            i_range_m_z: 1500.0,
        }
    }
}

impl Gains {
    /// The gain called `name` in [`Mellinger::GAINS`].
    fn slot(&mut self, name: &str) -> Option<&mut f32> {
        Some(match name {
            "mass" => &mut self.mass,
            "mass_thrust" => &mut self.mass_thrust,
            "kp_xy" => &mut self.kp_xy,
            "kd_xy" => &mut self.kd_xy,
            "ki_xy" => &mut self.ki_xy,
            "i_range_xy" => &mut self.i_range_xy,
            "kp_z" => &mut self.kp_z,
            "kd_z" => &mut self.kd_z,
            "ki_z" => &mut self.ki_z,
            "i_range_z" => &mut self.i_range_z,
            "kr_xy" => &mut self.kr_xy,
            "kr_z" => &mut self.kr_z,
            "kw_xy" => &mut self.kw_xy,
            "kw_z" => &mut self.kw_z,
            "ki_m_xy" => &mut self.ki_m_xy,
            "ki_m_z" => &mut self.ki_m_z,
            "kd_omega_rp" => &mut self.kd_omega_rp,
            "i_range_m_xy" => &mut self.i_range_m_xy,
            "i_range_m_z" => &mut self.i_range_m_z,
            _ => return None,
        })
    }
}

/// The firmware's Mellinger controller: its gains and what it keeps
/// between runs (`controllerMellinger_t`, `controller_mellinger.h:32-88`).
#[derive(Debug, Clone, PartialEq)]
pub struct Mellinger {
    /// The gains and limits.
    pub gains: Gains,
    /// Integral of the position error, m s, world.
    position_integral: Vec3,
    /// Integral of `-e_R` (roll, pitch in the legacy sign, yaw), s.
    attitude_integral: Vec3,
    /// Roll and pitch rates measured at the last run, rad/s, in the
    /// controller's frame (pitch negated). Zero at boot, so the first run
    /// differentiates against rest: the firmware's first derivative kick
    /// (`controllerMellinger_t` starts zeroed and the reset leaves these
    /// alone, `controller_mellinger.c:93-109`).
    last_rate: [f32; 2],
    /// Roll and pitch rate setpoints at the last run, rad/s, in the same
    /// frame.
    last_rate_setpoint: [f32; 2],
    /// The body axes the last run asked for (`x_d`, `y_d`, `z_d`, world);
    /// none before the first run.
    desired_axes: Option<[Vec3; 3]>,
}

/// The columns of the rotation matrix of quaternion `(w, x, y, z)`,
/// `R = I + 2 w hat(v) + 2 hat(v)^2` written out with
/// `R_00 = 1 - 2 y^2 - 2 z^2`, `R_10 = 2 x y + 2 z w`, ... (`math3d.h:709-726`);
/// a quaternion off unit norm gives the same polynomial, not a rotation.
fn rotation_columns(w: f32, x: f32, y: f32, z: f32) -> [Vec3; 3] {
    [
        Vec3::new(
            1.0 - 2.0 * y * y - 2.0 * z * z,
            2.0 * x * y + 2.0 * z * w,
            2.0 * x * z - 2.0 * y * w,
        ),
        Vec3::new(
            2.0 * x * y - 2.0 * z * w,
            1.0 - 2.0 * x * x - 2.0 * z * z,
            2.0 * y * z + 2.0 * x * w,
        ),
        Vec3::new(
            2.0 * x * z + 2.0 * y * w,
            2.0 * y * z - 2.0 * x * w,
            1.0 - 2.0 * x * x - 2.0 * y * y,
        ),
    ]
}

/// The quaternion `(w, x, y, z)` of Tait-Bryan angles in rad (yaw about
/// z, then pitch about the new y, then roll about the new x), from the
/// half angles (`math3d.h:631-645`).
fn quaternion_from_euler(roll: f32, pitch: f32, yaw: f32) -> [f32; 4] {
    let (sr, cr) = ((roll / 2.0).sin(), (roll / 2.0).cos());
    let (sp, cp) = ((pitch / 2.0).sin(), (pitch / 2.0).cos());
    let (sy, cy) = ((yaw / 2.0).sin(), (yaw / 2.0).cos());
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// The yaw of quaternion `q`, rad:
/// `atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))` (`math3d.h:686`).
fn yaw_of(q: &Quaternion<f32>) -> f32 {
    (2.0 * (q.w * q.k + q.i * q.j)).atan2(1.0 - 2.0 * (q.j * q.j + q.k * q.k))
}

/// `control` in the legacy mode. The firmware marks its `control_t`
/// legacy on every tick, the skipped ones too (`controller_mellinger.c:133`),
/// and the union's bytes then read as the legacy fields
/// (`stabilizer_types.h:193-223`, little endian): roll and pitch are the
/// two halves of `thrustSi`, yaw the low half of `torqueX`, the thrust is
/// `torqueY`.
fn as_legacy(control: Control) -> Control {
    match control {
        Control::Legacy { .. } => control,
        Control::ForceTorque { thrust_si, torque } => {
            let bits = thrust_si.to_bits();
            Control::Legacy {
                roll: bits as u16 as i16,
                pitch: (bits >> 16) as u16 as i16,
                yaw: torque.x.to_bits() as u16 as i16,
                thrust: torque.y,
            }
        }
    }
}

/// A gain of one value.
const fn one(name: &'static str) -> Gain {
    Gain {
        name,
        axes: Axes::One,
    }
}

impl Mellinger {
    /// Zeroes the position and attitude integrals
    /// (`controller_mellinger.c:93-101`); the rate memory stays.
    fn reset(&mut self) {
        self.position_integral = Vec3::zeros();
        self.attitude_integral = Vec3::zeros();
    }

    /// The yaw the setpoint asks for, deg (`controller_mellinger.c:161-170`):
    /// for a yaw rate, the state's yaw advanced by the rate over one run;
    /// for an absolute yaw, that yaw; else for an absolute quaternion, its
    /// yaw; else 0.
    fn desired_yaw(setpoint: &Setpoint, state: &FwState) -> f32 {
        if setpoint.mode.yaw == AxisMode::Velocity {
            state.attitude.z + setpoint.attitude_rate.z * DT
        } else if setpoint.mode.yaw == AxisMode::Absolute {
            setpoint.attitude.z
        } else if setpoint.mode.quat == AxisMode::Absolute {
            degrees(yaw_of(&setpoint.quaternion))
        } else {
            0.0
        }
    }

    /// The desired body axes for force `force` (world, N) and heading
    /// `yaw` (deg): `z_d` along the force, `y_d` normal to `z_d` and to the
    /// heading, `x_d = y_d x z_d` (paper eq. 6-8; `controller_mellinger.c:188-198`).
    fn axes_along(force: Vec3, yaw: f32) -> [Vec3; 3] {
        let z_d = normalize(force);
        let heading = Vec3::new(radians(yaw).cos(), radians(yaw).sin(), 0.0);
        let y_d = normalize(cross(z_d, heading));
        [cross(y_d, z_d), y_d, z_d]
    }
}

impl Firmware for Mellinger {
    const NAME: &'static str = "crazyflie-mellinger";
    const LOOPS: &'static str = "position and attitude at 500 Hz";

    /// The `ctrlMel` parameters, in the order the firmware lists them
    /// (`controller_mellinger.c:363-435`), named in snake case.
    const GAINS: &'static [Gain] = &[
        one("kp_xy"),
        one("kd_xy"),
        one("ki_xy"),
        one("i_range_xy"),
        one("kp_z"),
        one("kd_z"),
        one("ki_z"),
        one("i_range_z"),
        one("mass"),
        one("mass_thrust"),
        one("kr_xy"),
        one("kr_z"),
        one("kw_xy"),
        one("kw_z"),
        one("ki_m_xy"),
        one("ki_m_z"),
        one("kd_omega_rp"),
        one("i_range_m_xy"),
        one("i_range_m_z"),
    ];

    /// The default gains, the integrals and the rate memory at zero
    /// (`controller_mellinger.c:103-109`).
    fn new() -> Self {
        Mellinger {
            gains: Gains::default(),
            position_integral: Vec3::zeros(),
            attitude_integral: Vec3::zeros(),
            last_rate: [0.0; 2],
            last_rate_setpoint: [0.0; 2],
            desired_axes: None,
        }
    }

    fn gain(&self, name: &str) -> Option<Vec3> {
        let mut gains = self.gains;
        gains.slot(name).map(|v| Vec3::repeat(*v))
    }

    fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
        match self.gains.slot(name) {
            Some(slot) => {
                *slot = value.x;
                true
            }
            None => false,
        }
    }

    fn step(
        &mut self,
        control: &mut Control,
        setpoint: &Setpoint,
        sensors: &Sensors,
        state: &FwState,
        tick: u32,
    ) {
        *control = as_legacy(*control);
        if !runs_at(RATE_HZ, tick) {
            return;
        }
        let g = self.gains;

        // Position and velocity errors and the position integrals
        // (`controller_mellinger.c:146-159`).
        let position_error = setpoint.position - state.position;
        let velocity_error = setpoint.velocity - state.velocity;
        let range = Vec3::new(g.i_range_xy, g.i_range_xy, g.i_range_z);
        for axis in 0..3 {
            let integral = self.position_integral[axis] + position_error[axis] * DT;
            self.position_integral[axis] = clamp(integral, -range[axis], range[axis]);
        }
        let integral = self.position_integral;

        let yaw = Self::desired_yaw(setpoint, state);
        let q = &state.quaternion;
        let body = rotation_columns(q.w, q.i, q.j, q.k);

        // The desired axes and the thrust along the body z axis, by the
        // setpoint's modes (`controller_mellinger.c:178-235`).
        let (thrust, desired) = if setpoint.mode.x == AxisMode::Absolute {
            // The full law: the force of paper eq. 4, in the firmware's
            // sum order (`controller_mellinger.c:180-182`).
            let force = Vec3::new(
                g.mass * setpoint.acceleration.x
                    + g.kp_xy * position_error.x
                    + g.kd_xy * velocity_error.x
                    + g.ki_xy * integral.x,
                g.mass * setpoint.acceleration.y
                    + g.kp_xy * position_error.y
                    + g.kd_xy * velocity_error.y
                    + g.ki_xy * integral.y,
                g.mass * (setpoint.acceleration.z + GRAVITY)
                    + g.kp_z * position_error.z
                    + g.kd_z * velocity_error.z
                    + g.ki_z * integral.z,
            );
            (dot(force, body[2]), Self::axes_along(force, yaw))
        } else if setpoint.mode.pitch == AxisMode::Absolute
            && setpoint.mode.roll == AxisMode::Absolute
            && setpoint.mode.z == AxisMode::Disable
        {
            // Attitude only: the axes of the commanded roll, pitch (legacy
            // sign, so negated) and yaw; the thrust is the setpoint's
            // (`controller_mellinger.c:199-214,302-303`).
            let [w, x, y, z] = quaternion_from_euler(
                radians(setpoint.attitude.x),
                -radians(setpoint.attitude.y),
                radians(yaw),
            );
            (0.0, rotation_columns(w, x, y, z))
        } else {
            // Any other combination: hold the z setpoint level, at the
            // state's own yaw (`controller_mellinger.c:215-235`).
            let force = Vec3::new(
                0.0,
                0.0,
                g.mass * GRAVITY
                    + g.kp_z * position_error.z
                    + g.kd_z * velocity_error.z
                    + g.ki_z * integral.z,
            );
            let axes = Self::axes_along(force, state.attitude.z);
            (dot(force, body[2]), axes)
        };
        self.desired_axes = Some(desired);

        // e_R = vee(R_d^T R - R^T R_d) (paper eq. 9 without its 1/2): entry
        // (i, j) of R_d^T R is d_i . b_j. The firmware evaluates the same
        // polynomial in the quaternion and the desired axes, expanded
        // (`controller_mellinger.c:255-261`; its matrix form at :240-252),
        // then negates y into the legacy pitch sign (:264).
        let [x_d, y_d, z_d] = desired;
        let attitude_error = Vec3::new(
            dot(z_d, body[1]) - dot(body[2], y_d),
            -(dot(x_d, body[2]) - dot(body[0], z_d)),
            dot(y_d, body[0]) - dot(body[1], x_d),
        );

        // Rate errors in the same frame, rad/s (`controller_mellinger.c:270-276`),
        // and the difference quotient of the roll and pitch ones against the
        // last run, skipped while the roll rate remembered is NaN (:277-284).
        let rate = [radians(sensors.gyro.x), -radians(sensors.gyro.y)];
        let rate_setpoint = [
            radians(setpoint.attitude_rate.x),
            -radians(setpoint.attitude_rate.y),
        ];
        let rate_error = Vec3::new(
            rate_setpoint[0] - rate[0],
            rate_setpoint[1] - rate[1],
            radians(setpoint.attitude_rate.z) - radians(sensors.gyro.z),
        );
        let mut rate_error_change = [0.0f32; 2];
        if !self.last_rate[0].is_nan() {
            for axis in 0..2 {
                rate_error_change[axis] = ((rate_setpoint[axis] - self.last_rate_setpoint[axis])
                    - (rate[axis] - self.last_rate[axis]))
                    / DT;
            }
        }
        self.last_rate = rate;
        self.last_rate_setpoint = rate_setpoint;

        // Integrals of -e_R (`controller_mellinger.c:287-294`).
        let range = Vec3::new(g.i_range_m_xy, g.i_range_m_xy, g.i_range_m_z);
        for axis in 0..3 {
            let integral = self.attitude_integral[axis] + (-attitude_error[axis]) * DT;
            self.attitude_integral[axis] = clamp(integral, -range[axis], range[axis]);
        }
        let ie = self.attitude_integral;

        // The moments, counts (`controller_mellinger.c:297-299`).
        let moment = Vec3::new(
            -g.kr_xy * attitude_error.x
                + g.kw_xy * rate_error.x
                + g.ki_m_xy * ie.x
                + g.kd_omega_rp * rate_error_change[0],
            -g.kr_xy * attitude_error.y
                + g.kw_xy * rate_error.y
                + g.ki_m_xy * ie.y
                + g.kd_omega_rp * rate_error_change[1],
            -g.kr_z * attitude_error.z + g.kw_z * rate_error.z + g.ki_m_z * ie.z,
        );

        // The thrust in PWM counts, the setpoint's where z is off
        // (`controller_mellinger.c:302-306`); the moments bounded and
        // truncated to int16, yaw negated, or all zero with the integrals
        // reset where the thrust is not positive (:314-333).
        let thrust = if setpoint.mode.z == AxisMode::Disable {
            setpoint.thrust
        } else {
            g.mass_thrust * thrust
        };
        *control = if thrust > 0.0 {
            Control::Legacy {
                roll: clamp(moment.x, -MOMENT_LIMIT, MOMENT_LIMIT) as i16,
                pitch: clamp(moment.y, -MOMENT_LIMIT, MOMENT_LIMIT) as i16,
                yaw: clamp(-moment.z, -MOMENT_LIMIT, MOMENT_LIMIT) as i16,
                thrust,
            }
        } else {
            self.reset();
            Control::Legacy {
                roll: 0,
                pitch: 0,
                yaw: 0,
                thrust,
            }
        };
    }

    /// The attitude of the body axes the last run asked for, as Tait-Bryan
    /// roll, pitch and yaw in deg (pitch in the legacy sign: negated, as
    /// `kalman_core.c:807` reports it): `roll = atan2(y_d.z, z_d.z)`,
    /// `pitch = asin(x_d.z)` (the true pitch is `-asin(x_d.z)`),
    /// `yaw = atan2(x_d.y, x_d.x)`. None before the first run.
    fn desired_attitude(&self) -> Option<Vec3> {
        let [x_d, y_d, z_d] = self.desired_axes?;
        Some(Vec3::new(
            degrees(y_d.z.atan2(z_d.z)),
            degrees(clamp(x_d.z, -1.0, 1.0).asin()),
            degrees(x_d.y.atan2(x_d.x)),
        ))
    }
}

#[cfg(test)]
#[path = "mellinger_tests.rs"]
mod tests;
