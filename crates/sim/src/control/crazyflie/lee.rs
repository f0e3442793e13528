//! The firmware's Lee controller (`crazyflie-lee`): the geometric tracking
//! law of Lee, Leok and McClamroch, "Geometric tracking control of a
//! quadrotor UAV on SE(3)" (CDC 2010), as `controller_lee.c` (firmware
//! 2a18fc2) runs it, in `f32`.
//!
//! At 500 Hz (`controller_lee.c:101`, `ATTITUDE_RATE`,
//! `stabilizer_types.h:372`), in force/torque mode:
//!
//! - **Position** (when any of x, y, z is absolute, `controller_lee.c:123`):
//!   errors `e_p = x_d - x`, `e_v = v_d - v`, each component clamped to
//!   +-`kpos_p_limit` and +-`kpos_d_limit` (`:133-134`); an integral
//!   `i_p += dt e_p` (`:135`, never clamped: `kpos_i_limit` is a parameter
//!   the law does not read); the desired force per unit mass
//!   `F_d = (a_d + g e3 + K_d e_v) + (K_p e_p + K_i i_p)` (`:128,139-143`);
//!   the thrust `f = m F_d . R e3` (`:148`); below 0.01 N both integrals
//!   reset (`:151-153`). The desired attitude has `b3d = F_d / |F_d|`
//!   where `f > 0` (else e3), `b2d = (b3d x b1c) / |b3d x b1c|` with
//!   `b1c = (cos psi_d, sin psi_d, 0)` (else e2), `b1d = b2d x b3d`
//!   (`:158-174`).
//! - **Attitude modes** (no absolute position axis): with z disabled and a
//!   setpoint thrust below 1000, zero thrust and torques and the integrals
//!   reset, and nothing else runs (`:177-186`); otherwise the thrust is the
//!   setpoint's PWM fraction of the four motors' `THRUST_MAX`
//!   (`f = thrust / 65535 * 4 * 0.12 N`, `:188-189`,
//!   `power_distribution_quadrotor.c:201-203`, `platform_defaults_cf2.h:74`)
//!   and `R_d` is the setpoint's roll, pitch (legacy sign, negated) and the
//!   desired yaw (`:191-195`).
//! - **Desired yaw** `psi_d` (`:111-120`): in yaw-rate mode the state's yaw
//!   advanced by one step of the rate; in absolute yaw mode the setpoint's;
//!   else in quaternion mode the yaw of the setpoint's quaternion; else 0.
//! - **Attitude**: `e_R = vee(R_d^T R - R^T R_d) / 2` (`:210-212`);
//!   `omega_d = (-h . b2d, h . b1d, r_d (b3d . e3))` with
//!   `h = m / f (j - (b3d . j) b3d)` from the setpoint's jerk `j` where
//!   `f != 0` (else 0) and `r_d` its yaw rate (`:221-234`); the rate error
//!   `e_w = w - R^T R_d omega_d` (`:236-238`); an integral `i_R += dt e_R`
//!   (`:241`); the torque
//!   `M = (-K_R e_R - K_w e_w) + (-K_I i_R + w x J w)` (`:245-249`). The
//!   paper's `-J (hat(w) R^T R_d omega_d - R^T R_d omega_d')` term is not
//!   there, nor any snap.
//!
//! Gains and mass are the firmware's defaults (`controller_lee.c:46-67`,
//! `CF_MASS` 0.029 kg at `platform_defaults_cf2.h:54`); all of them are
//! parameters of its `ctrlLee` group (`controller_lee.c:282-317`).

use super::math3d::{self, Mat3};
use super::{Axes, AxisMode, Control, Firmware, FwState, Gain, Sensors, Setpoint, Vec3, runs_at};

/// The loop's rate, Hz (`ATTITUDE_RATE`, `controller_lee.c:101`).
const RATE_HZ: u32 = 500;

/// Standard gravity, m/s^2 (`GRAVITY_MAGNITUDE`, `physicalConstants.h:29`).
const GRAVITY: f32 = 9.81;

/// The four motors' full thrust, N: `STABILIZER_NR_OF_MOTORS * THRUST_MAX`
/// (`power_distribution_quadrotor.c:202`, 0.12 N a motor for the 2.1+
/// propellers at `platform_defaults_cf2.h:74`), product in f32.
const MAX_THRUST: f32 = 4.0 * 0.12;

/// Below this collective thrust, N, the integrals reset (`controller_lee.c:151`).
const GROUND_THRUST: f32 = 0.01;

/// In attitude modes with z disabled, a setpoint thrust below this (PWM
/// counts) stops the law (`controller_lee.c:178`).
const IDLE_THRUST: f32 = 1000.0;

/// The firmware's Lee controller: its gains and its state between ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Lee {
    /// Mass m, kg (`mass`; default `CF_MASS`, 0.029 kg).
    pub mass: f32,
    /// Diagonal of the inertia J, kg m^2, body x, y, z (`J_x..z`; default
    /// 1.657_171e-5, 16.655602e-6, 29.261652e-6, `controller_lee.c:53`).
    pub inertia: Vec3,
    /// Position gain K_p, 1/s^2 (`Kpos_Px..z`; default 7, `:56`).
    pub kpos_p: Vec3,
    /// Clamp on each position error component, m (`Kpos_P_limit`; 100, `:57`).
    pub kpos_p_limit: f32,
    /// Velocity gain K_v, 1/s (`Kpos_Dx..z`; default 4, `:58`).
    pub kpos_d: Vec3,
    /// Clamp on each velocity error component, m/s (`Kpos_D_limit`; 100, `:59`).
    pub kpos_d_limit: f32,
    /// Position integral gain, 1/s^3 (`Kpos_Ix..z`; default 0, `:60`).
    pub kpos_i: Vec3,
    /// The firmware's position integral limit (`Kpos_I_limit`; 2, `:61`):
    /// settable, and read by nothing, as in the firmware.
    pub kpos_i_limit: f32,
    /// Attitude gain K_R, N m (`KR_x..z`; default 0.007, 0.007, 0.008, `:64`).
    pub kr: Vec3,
    /// Rate gain K_w, N m s (`Kw_x..z`; default 0.00115, 0.00115, 0.002, `:65`).
    pub kw: Vec3,
    /// Attitude integral gain K_I, N m/s (`KI_x..z`; default 0.03, `:66`).
    pub ki: Vec3,
    /// Integral of the clamped position error, m s.
    i_error_pos: Vec3,
    /// Integral of the attitude error e_R, s.
    i_error_att: Vec3,
    /// The last desired attitude R_d (body FLU to world), once one is set.
    r_des: Option<Mat3>,
}

impl Lee {
    /// Clears both integrals (`controllerLeeReset`, `controller_lee.c:76-80`).
    fn reset(&mut self) {
        self.i_error_pos = Vec3::zeros();
        self.i_error_att = Vec3::zeros();
    }
}

/// Each component of `v` held to [`min`, `max`]: below `min` gives `min`,
/// above `max` gives `max`, anything else (NaN included) passes
/// (`math3d.h:77-81`).
fn clamp_each(v: Vec3, min: f32, max: f32) -> Vec3 {
    v.map(|x| {
        if x < min {
            min
        } else if x > max {
            max
        } else {
            x
        }
    })
}

const GAINS: &[Gain] = &[
    Gain {
        name: "mass",
        axes: Axes::One,
    },
    Gain {
        name: "inertia",
        axes: Axes::Three,
    },
    Gain {
        name: "kpos_p",
        axes: Axes::Three,
    },
    Gain {
        name: "kpos_p_limit",
        axes: Axes::One,
    },
    Gain {
        name: "kpos_d",
        axes: Axes::Three,
    },
    Gain {
        name: "kpos_d_limit",
        axes: Axes::One,
    },
    Gain {
        name: "kpos_i",
        axes: Axes::Three,
    },
    Gain {
        name: "kpos_i_limit",
        axes: Axes::One,
    },
    Gain {
        name: "kr",
        axes: Axes::Three,
    },
    Gain {
        name: "kw",
        axes: Axes::Three,
    },
    Gain {
        name: "ki",
        axes: Axes::Three,
    },
];

impl Firmware for Lee {
    const NAME: &'static str = "crazyflie-lee";
    const LOOPS: &'static str = "position and attitude at 500 Hz";
    const GAINS: &'static [Gain] = GAINS;

    fn new() -> Self {
        Lee {
            mass: 0.029,
            inertia: Vec3::new(1.657_171e-5, 16.655602e-6, 29.261652e-6),
            kpos_p: Vec3::repeat(7.0),
            kpos_p_limit: 100.0,
            kpos_d: Vec3::repeat(4.0),
            kpos_d_limit: 100.0,
            kpos_i: Vec3::zeros(),
            kpos_i_limit: 2.0,
            kr: Vec3::new(0.007, 0.007, 0.008),
            kw: Vec3::new(0.00115, 0.00115, 0.002),
            ki: Vec3::repeat(0.03),
            i_error_pos: Vec3::zeros(),
            i_error_att: Vec3::zeros(),
            r_des: None,
        }
    }

    fn gain(&self, name: &str) -> Option<Vec3> {
        Some(match name {
            "mass" => Vec3::repeat(self.mass),
            "inertia" => self.inertia,
            "kpos_p" => self.kpos_p,
            "kpos_p_limit" => Vec3::repeat(self.kpos_p_limit),
            "kpos_d" => self.kpos_d,
            "kpos_d_limit" => Vec3::repeat(self.kpos_d_limit),
            "kpos_i" => self.kpos_i,
            "kpos_i_limit" => Vec3::repeat(self.kpos_i_limit),
            "kr" => self.kr,
            "kw" => self.kw,
            "ki" => self.ki,
            _ => return None,
        })
    }

    fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
        match name {
            "mass" => self.mass = value.x,
            "inertia" => self.inertia = value,
            "kpos_p" => self.kpos_p = value,
            "kpos_p_limit" => self.kpos_p_limit = value.x,
            "kpos_d" => self.kpos_d = value,
            "kpos_d_limit" => self.kpos_d_limit = value.x,
            "kpos_i" => self.kpos_i = value,
            "kpos_i_limit" => self.kpos_i_limit = value.x,
            "kr" => self.kr = value,
            "kw" => self.kw = value,
            "ki" => self.ki = value,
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
        if !runs_at(RATE_HZ, tick) {
            return;
        }
        // One period, 1 / 500 in f32 (`controller_lee.c:107`).
        let dt = 1.0f32 / RATE_HZ as f32;
        let mode = &setpoint.mode;
        let desired_yaw = if mode.yaw == AxisMode::Velocity {
            math3d::radians(state.attitude.z + setpoint.attitude_rate.z * dt)
        } else if mode.yaw == AxisMode::Absolute {
            math3d::radians(setpoint.attitude.z)
        } else if mode.quat == AxisMode::Absolute {
            math3d::quat_to_rpy(math3d::quat_of(&setpoint.quaternion)).z
        } else {
            0.0
        };
        let q = math3d::quat_of(&state.quaternion);
        let rotation = math3d::quat_to_matrix(q);

        let thrust;
        let r_des;
        if [mode.x, mode.y, mode.z].contains(&AxisMode::Absolute) {
            let acc = setpoint.acceleration;
            let acc_des = Vec3::new(acc.x, acc.y, acc.z + GRAVITY);
            let pos_error = clamp_each(
                setpoint.position - state.position,
                -self.kpos_p_limit,
                self.kpos_p_limit,
            );
            let vel_error = clamp_each(
                setpoint.velocity - state.velocity,
                -self.kpos_d_limit,
                self.kpos_d_limit,
            );
            self.i_error_pos += pos_error * dt;
            let force_des = math3d::add4(
                acc_des,
                self.kpos_d.component_mul(&vel_error),
                self.kpos_p.component_mul(&pos_error),
                self.kpos_i.component_mul(&self.i_error_pos),
            );
            let body_z = math3d::mat_vec(&rotation, Vec3::z());
            thrust = self.mass * math3d::dot(force_des, body_z);
            if thrust < GROUND_THRUST {
                self.reset();
            }
            let z_des = if thrust > 0.0 {
                math3d::normalize(force_des)
            } else {
                Vec3::z()
            };
            let x_course = Vec3::new(desired_yaw.cos(), desired_yaw.sin(), 0.0);
            let z_cross_x = math3d::cross(z_des, x_course);
            let y_des = if math3d::norm(z_cross_x) > 0.0 {
                math3d::normalize(z_cross_x)
            } else {
                Vec3::y()
            };
            let x_des = math3d::cross(y_des, z_des);
            r_des = math3d::from_columns(x_des, y_des, z_des);
        } else {
            if mode.z == AxisMode::Disable && setpoint.thrust < IDLE_THRUST {
                *control = Control::ForceTorque {
                    thrust_si: 0.0,
                    torque: Vec3::zeros(),
                };
                self.reset();
                return;
            }
            thrust = setpoint.thrust / f32::from(u16::MAX) * MAX_THRUST;
            let rpy = Vec3::new(
                math3d::radians(setpoint.attitude.x),
                -math3d::radians(setpoint.attitude.y),
                desired_yaw,
            );
            r_des = math3d::quat_to_matrix(math3d::rpy_to_quat(rpy));
        }
        self.r_des = Some(r_des);

        // e_R = vee(R_d^T R - R^T R_d) / 2.
        let r_des_t = math3d::transpose(&r_des);
        let rotation_t = math3d::transpose(&rotation);
        let a = math3d::mat_mul(&r_des_t, &rotation);
        let b = math3d::mat_mul(&rotation_t, &r_des);
        let att_error = Vec3::new(a[2][1] - b[2][1], a[0][2] - b[0][2], a[1][0] - b[1][0]) * 0.5;

        let omega = sensors.gyro.map(math3d::radians);
        let x_des = math3d::column(&r_des, 0);
        let y_des = math3d::column(&r_des, 1);
        let z_des = math3d::column(&r_des, 2);
        let jerk = setpoint.jerk;
        let h_omega = if thrust != 0.0 {
            (jerk - z_des * math3d::dot(z_des, jerk)) * (self.mass / thrust)
        } else {
            Vec3::zeros()
        };
        let yaw_rate_des =
            math3d::radians(setpoint.attitude_rate.z) * math3d::dot(z_des, Vec3::z());
        let omega_des = Vec3::new(
            -math3d::dot(h_omega, y_des),
            math3d::dot(h_omega, x_des),
            yaw_rate_des,
        );
        let omega_ref = math3d::mat_vec(&math3d::mat_mul(&rotation_t, &r_des), omega_des);
        let omega_error = omega - omega_ref;
        self.i_error_att += att_error * dt;

        let torque = math3d::add4(
            -self.kr.component_mul(&att_error),
            -self.kw.component_mul(&omega_error),
            -self.ki.component_mul(&self.i_error_att),
            math3d::cross(omega, self.inertia.component_mul(&omega)),
        );
        *control = Control::ForceTorque {
            thrust_si: thrust,
            torque,
        };
    }

    /// `R_d` as roll, pitch and yaw (the firmware's `rpy_des`,
    /// `controller_lee.c:206-207`, through a quaternion), in deg with
    /// pitch negated.
    fn desired_attitude(&self) -> Option<Vec3> {
        let rpy = math3d::quat_to_rpy(math3d::matrix_to_quat(self.r_des.as_ref()?));
        Some(Vec3::new(
            math3d::degrees(rpy.x),
            -math3d::degrees(rpy.y),
            math3d::degrees(rpy.z),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::crazyflie::recorded;

    /// 2000 ticks from boot (`tools/crazyflie/record_lee.py`): a circle
    /// with velocity, acceleration, jerk and yaw rate, the yaw through
    /// +-180 deg, a tilted and turning state; the attitude integral grows.
    const BOOT: &str = include_str!("../../../tests/data/crazyflie/lee-boot.csv");
    /// The same flight for 1000 ticks with every gain changed ([`set_recorded_gains`]).
    const GAINS_CHANGED: &str = include_str!("../../../tests/data/crazyflie/lee-gains.csv");
    /// 182 runs of 12 ticks from random start ticks: hover, small and large
    /// attitude errors, moving setpoints, yaw near +-180 deg, high speed
    /// and clamped errors, thrust below zero, attitude modes (zero thrust
    /// among them), a desired force along the heading, yaw rate,
    /// quaternion and no-yaw modes.
    const CASES: &str = include_str!("../../../tests/data/crazyflie/lee-cases.csv");

    /// The gains `record_lee.py` gives the firmware for `lee-gains.csv`.
    fn set_recorded_gains(law: &mut Lee) {
        let set = [
            ("kr", Vec3::new(0.009, 0.006, 0.01)),
            ("kw", Vec3::new(0.0013, 0.001, 0.0025)),
            ("ki", Vec3::new(0.05, 0.02, 0.04)),
            ("inertia", Vec3::new(18e-6, 15e-6, 31e-6)),
            ("kpos_p", Vec3::new(6.0, 8.0, 9.0)),
            ("kpos_d", Vec3::new(3.5, 4.5, 5.0)),
            ("kpos_i", Vec3::new(0.5, 0.7, 1.2)),
            ("kpos_p_limit", Vec3::repeat(0.3)),
            ("kpos_d_limit", Vec3::repeat(0.4)),
            ("kpos_i_limit", Vec3::repeat(0.1)),
            ("mass", Vec3::repeat(0.034)),
        ];
        for (name, value) in set {
            assert!(law.set_gain(name, value), "{name}");
        }
    }

    #[test]
    fn two_seconds_from_boot_match_the_firmware() {
        assert_eq!(recorded::check::<Lee>(BOOT), 2000);
    }

    #[test]
    fn every_kind_of_case_matches_the_firmware() {
        assert_eq!(recorded::check::<Lee>(CASES), 182 * 12);
    }

    /// Runs every case of `text` through a fresh [`Lee`] set up by
    /// `setup`; the number of ticks checked and the first that differs
    /// from the firmware's.
    fn replay(text: &str, setup: impl Fn(&mut Lee)) -> (usize, Option<u32>) {
        let mut checked = 0;
        for case in &recorded::cases(text) {
            let mut law = Lee::new();
            setup(&mut law);
            let mut control = Control::default();
            for t in case {
                law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
                if !recorded::close(&control, &t.expected) {
                    return (checked, Some(t.tick));
                }
                checked += 1;
            }
        }
        (checked, None)
    }

    #[test]
    fn changed_gains_match_the_firmware() {
        assert_eq!(replay(GAINS_CHANGED, set_recorded_gains), (1000, None));
        // The default gains fly the same ticks otherwise: the first output.
        assert_eq!(replay(GAINS_CHANGED, |_| ()), (1, Some(2)));
    }

    #[test]
    fn every_gain_reads_back_what_was_set_and_unknown_names_are_refused() {
        let mut law = Lee::new();
        assert_eq!(law.gain("kr"), Some(Vec3::new(0.007, 0.007, 0.008)));
        assert_eq!(law.gain("mass"), Some(Vec3::repeat(0.029)));
        for (n, gain) in Lee::GAINS.iter().enumerate() {
            let value = match gain.axes {
                Axes::One => Vec3::repeat(n as f32 + 0.5),
                Axes::Three => Vec3::new(n as f32, 2.0 * n as f32, 0.25),
            };
            assert!(law.set_gain(gain.name, value));
            assert_eq!(law.gain(gain.name), Some(value), "{}", gain.name);
        }
        assert!(!law.set_gain("Kpos_Px", Vec3::zeros()));
        assert_eq!(law.gain("kp"), None);
    }

    #[test]
    fn the_desired_attitude_is_level_at_the_setpoint_s_yaw_in_hover() {
        let mut law = Lee::new();
        assert_eq!(law.desired_attitude(), None);
        let setpoint = Setpoint {
            position: Vec3::new(0.0, 0.0, 1.0),
            attitude: Vec3::new(0.0, 0.0, 30.0),
            mode: crate::control::crazyflie::Modes::FULL_STATE,
            ..Setpoint::default()
        };
        let state = FwState {
            position: Vec3::new(0.0, 0.0, 1.0),
            quaternion: nalgebra::Quaternion::new(1.0, 0.0, 0.0, 0.0),
            ..FwState::default()
        };
        let mut control = Control::default();
        law.step(&mut control, &setpoint, &Sensors::default(), &state, 2);
        let rpy = law.desired_attitude().expect("one after a tick");
        assert!(
            (rpy - Vec3::new(0.0, 0.0, 30.0)).abs().max() < 1e-4,
            "{rpy:?}"
        );
        // Hover thrust m g, and a yaw torque towards the setpoint's yaw.
        let Control::ForceTorque { thrust_si, torque } = control else {
            panic!("{control:?}")
        };
        assert!((thrust_si - 0.029 * 9.81).abs() < 1e-6);
        assert!(torque.z > 0.0 && torque.x.abs() < 1e-9 && torque.y.abs() < 1e-9);
    }
}
