//! The firmware's Brescianini controller (`crazyflie-brescianini`): the
//! tilt-prioritised attitude control of Brescianini and D'Andrea,
//! "Tilt-prioritized quadrocopter attitude control" (IEEE TCST 2018; the
//! firmware cites the earlier report of Brescianini, Hehn and D'Andrea,
//! "Nonlinear quadrocopter attitude control", ETH 2013), with a linear
//! position loop, as `controller_brescianini.c` (firmware 2a18fc2) runs
//! it, in `f32`.
//!
//! Two loops (`controller_brescianini.c:96,115`):
//!
//! - **Outer, 100 Hz** (ticks that are multiples of 10): the position loop
//!   is a second-order system per axis with time constant `tau` and damping
//!   `zeta`, `a = e_p / tau^2 + 2 zeta / tau e_v + a_d` (plus g on z), each
//!   component held to +-18 m/s^2 (`:178-194`). The collective
//!   acceleration is `a_z / R_22`; above 18 m/s^2 the demand is scaled back
//!   by the largest `r` in [0, 1] with `|(r a_x, r a_y, (r f + 1 - f) a_z' + g)| = 18`
//!   (`a_z' = a_z - g`, `f` the fairness, `:202-232`), and the collective is
//!   then held to [1, 18] m/s^2 (`:233`). The attitude error is the full
//!   one, from `q_d`, the tilt from world z to the desired thrust direction
//!   and the setpoint's yaw, taken with `w >= 0` (`:286-319`); with a
//!   mixing factor below 1 it is the reduced (tilt only) error turned
//!   towards the full one by that fraction of the yaw angle between them
//!   (`:253-280,326-350`). The rate command is
//!   `2 / tau_rp` times the error's vector part, plus the setpoint's yaw
//!   rate on z (`:355-357`); an axis turning faster than 12 rad/s (yaw:
//!   5 rad/s) against the command is commanded instead to 30 rad/s (yaw:
//!   10 rad/s) the way it turns, and the command is scaled down to within
//!   30, 30, 10 rad/s (`:360-380`).
//! - **Rate, every tick (1 kHz)**: `M = J (w_c - w) / tau_rate`, with the
//!   firmware's full inertia matrix and time constants 0.015 s (roll,
//!   pitch) and 0.0075 s (yaw); thrust `m a_c` at `CF_MASS` (`:391-401`).
//!   With z disabled the output is zero, while the outer loop still runs
//!   (`:384-388`).
//!
//! Its quirks, kept: the firmware's quaternion product `qqmul(a, b)` is the
//! Hamilton product `b a` (`math3d.h:745-751`, whatever its comment says;
//! [`math3d::quat_mul_reversed`]), so that, in Hamilton terms, its desired
//! attitude is `q_d = q_yaw q_tilt`, the tilt and then the yaw about world z,
//! whose body z is the desired thrust direction turned by the yaw, and its
//! errors are `q_d q^-1` (full), `q_full q_reduced^-1` and `q_share
//! q_reduced` (mixed), in the world frame, fed to the body rates as they are
//! (`:307,310,337,349`). A demand that normalises to within roundoff of
//! straight up, but not exactly (z = 1 - 2^-24), is 3.45e-4 rad from world z,
//! over one arc minute, and its tilt axis is then the normalised zero vector:
//! the torques are NaN (`:240,291-292`). It always flies the position,
//! velocity and acceleration of the setpoint and the yaw of
//! `setpoint.attitude`, whatever their modes (only a disabled z stops it);
//! its loops keep their last commands from before boot as zero, so the ticks
//! before the first outer tick command zero thrust and damp the rates towards
//! zero.
//!
//! The gains are the seven parameters of its `ctrlAtt` group
//! (`:412-419`); its other constants are not parameters in the firmware
//! (`:420-427`) and are fixed here.

use super::math3d::{self, Quat};
use super::{Axes, AxisMode, Control, Firmware, FwState, Gain, Sensors, Setpoint, Vec3, runs_at};

/// The outer loop's rate, Hz (`UPDATE_RATE`, `controller_brescianini.c:96`).
const OUTER_RATE_HZ: u32 = 100;

/// Standard gravity, m/s^2 (`GRAVITY_MAGNITUDE`, `physicalConstants.h:29`).
const GRAVITY: f32 = 9.81;

/// The vehicle's mass, kg (`CF_MASS`, `platform_defaults_cf2.h:54`).
const MASS: f32 = 0.029;

/// The inertia the rate loop uses, kg m^2, body FLU
/// (`CRAZYFLIE_INERTIA`, `controller_brescianini.c:45-48`).
const INERTIA: math3d::Mat3 = [
    [16.6e-6, 0.83e-6, 0.72e-6],
    [0.83e-6, 16.6e-6, 1.8e-6],
    [0.72e-6, 1.8e-6, 29.3e-6],
];

/// Rate-loop time constants, s: roll and pitch, yaw
/// (`controller_brescianini.c:66-67`).
const TAU_RP_RATE: f32 = 0.015;
const TAU_YAW_RATE: f32 = 0.0075;

/// Collective acceleration limits, m/s^2 (`controller_brescianini.c:70-71`);
/// the upper one also bounds each desired acceleration component.
const COLL_MIN: f32 = 1.0;
const COLL_MAX: f32 = 18.0;

/// Body-rate limits, rad/s: roll and pitch, yaw (`controller_brescianini.c:78-79`).
const OMEGA_RP_MAX: f32 = 30.0;
const OMEGA_YAW_MAX: f32 = 10.0;

/// Rates, rad/s, above which a command against the turn is replaced by
/// the limit in the turn's direction: roll and pitch, yaw
/// (`controller_brescianini.c:80-81`).
const HEURISTIC_RP: f32 = 12.0;
const HEURISTIC_YAW: f32 = 5.0;

/// One arc minute, rad: below it a tilt has no axis and (1, 1, 0) is
/// taken (`ARCMINUTE`, `physicalConstants.h:48`; `controller_brescianini.c:259,291`).
const ARCMINUTE: f32 = std::f32::consts::PI / 10800.0;

/// The firmware's Brescianini controller: its gains and the commands its
/// outer loop holds for the rate loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Brescianini {
    /// Horizontal position time constant, s (`tau_xy`; default 0.3,
    /// `controller_brescianini.c:54`).
    pub tau_xy: f32,
    /// Horizontal damping ratio (`zeta_xy`; default 0.85, `:55`).
    pub zeta_xy: f32,
    /// Vertical position time constant, s (`tau_z`; default 0.3, `:57`).
    pub tau_z: f32,
    /// Vertical damping ratio (`zeta_z`; default 0.85, `:58`).
    pub zeta_z: f32,
    /// Attitude time constant, s (`tau_rp`; default 0.25, `:61`).
    pub tau_rp: f32,
    /// How much of the yaw error is controlled, 0 (tilt only) to 1 (full
    /// attitude) (`mixing_factor`; default 1, `:63`).
    pub mixing_factor: f32,
    /// Which share of a too-large thrust demand the vertical axis gives
    /// up, 0 (none: height first) to 1 (even) (`coll_fairness`; default
    /// 0.25, `:75`; used held to [0, 1], `:210`).
    pub coll_fairness: f32,
    /// Commanded body rates, rad/s, body FLU, from the last outer tick.
    rate_command: Vec3,
    /// Commanded collective acceleration, m/s^2, from the last outer tick.
    collective: f32,
    /// The full attitude controller's last desired attitude.
    desired: Option<Quat>,
}

const GAINS: &[Gain] = &[
    Gain {
        name: "tau_xy",
        axes: Axes::One,
    },
    Gain {
        name: "zeta_xy",
        axes: Axes::One,
    },
    Gain {
        name: "tau_z",
        axes: Axes::One,
    },
    Gain {
        name: "zeta_z",
        axes: Axes::One,
    },
    Gain {
        name: "tau_rp",
        axes: Axes::One,
    },
    Gain {
        name: "mixing_factor",
        axes: Axes::One,
    },
    Gain {
        name: "coll_fairness",
        axes: Axes::One,
    },
];

/// `value` held to [`min`, `max`] as `min(max_value, max(min_value, value))`
/// (`constrain`, `num.c:103-106`): NaN gives `min`.
fn constrain(value: f32, min: f32, max: f32) -> f32 {
    max.min(min.max(value))
}

/// The unit quaternion of a rotation by `angle` about the unit `axis`,
/// from the half angle's sine and cosine.
fn about_axis(axis: Vec3, angle: f32) -> Quat {
    let s = (angle / 2.0).sin();
    [s * axis.x, s * axis.y, s * axis.z, (angle / 2.0).cos()]
}

/// The angle between two unit vectors (their dot product held to
/// [-1, 1]) and the unit axis about which the first turns into the
/// second; (1, 1, 0) below one arc minute.
fn tilt(from: Vec3, to: Vec3) -> (f32, Vec3) {
    let angle = constrain(math3d::dot(from, to), -1.0, 1.0).acos();
    let axis = if angle.abs() > ARCMINUTE {
        math3d::normalize(math3d::cross(from, to))
    } else {
        Vec3::new(1.0, 1.0, 0.0)
    };
    (angle, axis)
}

impl Brescianini {
    /// The desired acceleration, m/s^2, world (z up, gravity included):
    /// per axis `e_p / tau^2 + (2 zeta / tau) e_v + a_d`, summed in that
    /// order, held to +-`COLL_MAX` (`controller_brescianini.c:178-194`).
    fn desired_acceleration(&self, setpoint: &Setpoint, state: &FwState) -> Vec3 {
        let pos_error = setpoint.position - state.position;
        let vel_error = setpoint.velocity - state.velocity;
        let axis = |start: f32, tau: f32, zeta: f32, i: usize| {
            let sum = start
                + 1.0 / tau / tau * pos_error[i]
                + 2.0 * zeta / tau * vel_error[i]
                + setpoint.acceleration[i];
            constrain(sum, -COLL_MAX, COLL_MAX)
        };
        Vec3::new(
            axis(0.0, self.tau_xy, self.zeta_xy, 0),
            axis(0.0, self.tau_xy, self.zeta_xy, 1),
            axis(GRAVITY, self.tau_z, self.zeta_z, 2),
        )
    }

    /// A demand `acc` whose collective exceeds `COLL_MAX`, scaled back:
    /// with `z = a_z - g` and the fairness `f`, the largest `r` in [0, 1]
    /// with `(r a_x)^2 + (r a_y)^2 + ((r f + 1 - f) z + g)^2 = COLL_MAX^2`,
    /// the root `(-b + sqrt(b^2 + 4 a c)) / 2a` of that quadratic, with its
    /// `a` and `c` taken as at least 0 and `r = 0` where `a < 1e-6`
    /// (`controller_brescianini.c:206-231`).
    fn reduce(&self, acc: Vec3) -> Vec3 {
        let (x, y, z) = (acc.x, acc.y, acc.z - GRAVITY);
        let f = constrain(self.coll_fairness, 0.0, 1.0);
        let zf = z * f;
        let kept = (1.0 - f) * z + GRAVITY;
        let at_least_zero = |v: f32| if v < 0.0 { 0.0 } else { v };
        let a = at_least_zero(x * x + y * y + zf * zf);
        let b = 2.0 * z * f * kept;
        let c = at_least_zero(COLL_MAX * COLL_MAX - kept * kept);
        let r = if a.abs() < 1e-6 {
            0.0
        } else {
            constrain((-b + (b * b + 4.0 * a * c).sqrt()) / (2.0 * a), 0.0, 1.0)
        };
        Vec3::new(r * x, r * y, (r * f + (1.0 - f)) * z + GRAVITY)
    }

    /// The attitude error the rate command follows, given the attitude `q`,
    /// the current and desired thrust directions, and the setpoint's yaw
    /// (rad). Also keeps the full desired attitude.
    fn attitude_error(&mut self, q: Quat, thrust_now: Vec3, thrust_des: Vec3, yaw: f32) -> Quat {
        // Full: tilt from world z to the thrust direction, then the yaw.
        let (tilt_angle, tilt_axis) = tilt(Vec3::z(), thrust_des);
        let yaw_turn = [0.0, 0.0, (yaw / 2.0).sin(), (yaw / 2.0).cos()];
        let desired = math3d::quat_mul_reversed(about_axis(tilt_axis, tilt_angle), yaw_turn);
        self.desired = Some(math3d::quat_normalize(desired));
        // The error, qqmul(q^-1, q_d), the shorter way round (w >= 0). The
        // firmware then recomputes q_d from it and q, the same rotation.
        let mut full = math3d::quat_mul_reversed(math3d::quat_conj(q), desired);
        if full[3] < 0.0 {
            full = math3d::quat_neg(full);
        }
        let full = math3d::quat_normalize(full);
        if self.mixing_factor >= 1.0 {
            return full;
        }

        // Reduced: the shortest tilt from the current thrust direction to
        // the desired one, about an axis in the world frame.
        let (angle, axis) = tilt(thrust_now, thrust_des);
        let mut reduced = about_axis(axis, angle);
        if (angle / 2.0).cos() < 0.0 {
            reduced = math3d::quat_neg(reduced);
        }
        let reduced = math3d::quat_normalize(reduced);
        if self.mixing_factor <= 0.0 {
            return reduced;
        }

        // Between them a turn about z: take the mixing factor's share of it.
        let between =
            math3d::quat_normalize(math3d::quat_mul_reversed(math3d::quat_conj(reduced), full));
        let angle = 2.0 * constrain(between[3], -1.0, 1.0).acos();
        let share = angle * self.mixing_factor / 2.0;
        let direction = if between[2] < 0.0 { -1.0 } else { 1.0 };
        let partial = [0.0, 0.0, share.sin() * direction, share.cos()];
        math3d::quat_normalize(math3d::quat_mul_reversed(reduced, partial))
    }

    /// One outer tick: the collective acceleration and the body-rate
    /// command for the rate loop (`controller_brescianini.c:117-381`).
    fn outer(&mut self, setpoint: &Setpoint, state: &FwState, omega: Vec3) {
        let q = math3d::quat_of(&state.quaternion);
        let [qx, qy, qz, qw] = q;
        // The third column of the rotation matrix, body z in the world.
        let r02 = 2.0 * qx * qz + 2.0 * qw * qy;
        let r12 = 2.0 * qy * qz - 2.0 * qw * qx;
        let r22 = qw * qw - qx * qx - qy * qy + qz * qz;

        let mut acc = self.desired_acceleration(setpoint, state);
        if (acc.z / r22).abs() > COLL_MAX {
            acc = self.reduce(acc);
        }
        self.collective = constrain(acc.z / r22, COLL_MIN, COLL_MAX);

        let thrust_des = math3d::normalize(acc);
        let thrust_now = math3d::normalize(Vec3::new(r02, r12, r22));
        let yaw = math3d::radians(setpoint.attitude.z);
        let error = self.attitude_error(q, thrust_now, thrust_des, yaw);

        let gain = 2.0 / self.tau_rp;
        let mut command = Vec3::new(
            gain * error[0],
            gain * error[1],
            gain * error[2] + math3d::radians(setpoint.attitude_rate.z),
        );
        let limits = [
            (OMEGA_RP_MAX, HEURISTIC_RP),
            (OMEGA_RP_MAX, HEURISTIC_RP),
            (OMEGA_YAW_MAX, HEURISTIC_YAW),
        ];
        for (i, &(limit, heuristic)) in limits.iter().enumerate() {
            if command[i] * omega[i] < 0.0 && omega[i].abs() > heuristic {
                command[i] = if omega[i] < 0.0 { -limit } else { limit };
            }
        }
        let mut scaling = 1.0f32;
        for (i, &(limit, _)) in limits.iter().enumerate() {
            scaling = scaling.max(command[i].abs() / limit);
        }
        self.rate_command = command.map(|c| c / scaling);
    }
}

impl Firmware for Brescianini {
    const NAME: &'static str = "crazyflie-brescianini";
    const LOOPS: &'static str = "position and attitude at 100 Hz, rate at 1000 Hz";
    const GAINS: &'static [Gain] = GAINS;

    fn new() -> Self {
        Brescianini {
            tau_xy: 0.3,
            zeta_xy: 0.85,
            tau_z: 0.3,
            zeta_z: 0.85,
            tau_rp: 0.25,
            mixing_factor: 1.0,
            coll_fairness: 0.25,
            rate_command: Vec3::zeros(),
            collective: 0.0,
            desired: None,
        }
    }

    fn gain(&self, name: &str) -> Option<Vec3> {
        let value = match name {
            "tau_xy" => self.tau_xy,
            "zeta_xy" => self.zeta_xy,
            "tau_z" => self.tau_z,
            "zeta_z" => self.zeta_z,
            "tau_rp" => self.tau_rp,
            "mixing_factor" => self.mixing_factor,
            "coll_fairness" => self.coll_fairness,
            _ => return None,
        };
        Some(Vec3::repeat(value))
    }

    fn set_gain(&mut self, name: &str, value: Vec3) -> bool {
        let field = match name {
            "tau_xy" => &mut self.tau_xy,
            "zeta_xy" => &mut self.zeta_xy,
            "tau_z" => &mut self.tau_z,
            "zeta_z" => &mut self.zeta_z,
            "tau_rp" => &mut self.tau_rp,
            "mixing_factor" => &mut self.mixing_factor,
            "coll_fairness" => &mut self.coll_fairness,
            _ => return false,
        };
        *field = value.x;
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
        let omega = sensors.gyro.map(math3d::radians);
        if runs_at(OUTER_RATE_HZ, tick) {
            self.outer(setpoint, state, omega);
        }
        *control = if setpoint.mode.z == AxisMode::Disable {
            Control::ForceTorque {
                thrust_si: 0.0,
                torque: Vec3::zeros(),
            }
        } else {
            let rate_error = self.rate_command - omega;
            let scaled = Vec3::new(
                rate_error.x / TAU_RP_RATE,
                rate_error.y / TAU_RP_RATE,
                rate_error.z / TAU_YAW_RATE,
            );
            Control::ForceTorque {
                thrust_si: self.collective * MASS,
                torque: math3d::mat_vec(&INERTIA, scaled),
            }
        };
    }

    /// The full attitude controller's desired attitude: the tilt to the
    /// desired thrust direction, then the setpoint's yaw
    /// (`controller_brescianini.c:298-319`), as roll, pitch, yaw in deg
    /// with pitch negated. With a mixing factor below 1 the rate loop
    /// follows a blend of it and the tilt alone.
    fn desired_attitude(&self) -> Option<Vec3> {
        let rpy = math3d::quat_to_rpy(self.desired?);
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

    /// 2000 ticks from boot (`tools/crazyflie/record_brescianini.py`): a
    /// circle with velocity, acceleration and yaw rate, the yaw through
    /// +-180 deg, a tilted and turning state; ticks 1 to 9 before the first
    /// outer tick.
    const BOOT: &str = include_str!("../../../tests/data/crazyflie/brescianini-boot.csv");
    /// 117 runs of 25 ticks from random start ticks: hover, small and large
    /// attitude errors, upside down (and exactly so under a setpoint above),
    /// moving setpoints, yaw near +-180 deg, high speed, thrust saturation
    /// (and tilted at the setpoint's height, nothing to scale back),
    /// the rate heuristic, yaw rates beyond the limit, z disabled.
    const CASES: &str = include_str!("../../../tests/data/crazyflie/brescianini-cases.csv");
    /// A 1000-tick flight from boot and 52 runs of 20 ticks, case n with
    /// gain set n % 4 ([`GAIN_SETS`]): the mixed and the reduced attitude
    /// errors, rate commands beyond the limits, fairness beyond [0, 1].
    const GAINS_CHANGED: &str = include_str!("../../../tests/data/crazyflie/brescianini-gains.csv");

    /// 20 ticks from boot, level and at rest 0.3 m below the setpoint: NaN
    /// torques from the first outer tick on.
    const VERTICAL: &str = include_str!("../../../tests/data/crazyflie/brescianini-nan.csv");

    /// The gain sets `record_brescianini.py` gives the firmware.
    const GAIN_SETS: [&[(&str, f32)]; 4] = [
        &[
            ("tau_xy", 0.4),
            ("zeta_xy", 0.7),
            ("tau_z", 0.5),
            ("zeta_z", 1.0),
            ("tau_rp", 0.3),
            ("mixing_factor", 0.5),
            ("coll_fairness", 0.6),
        ],
        &[("mixing_factor", 0.0)],
        &[
            ("mixing_factor", 0.3),
            ("coll_fairness", 0.0),
            ("tau_rp", 0.05),
        ],
        &[
            ("coll_fairness", 1.5),
            ("tau_xy", 0.25),
            ("zeta_z", 0.6),
            ("mixing_factor", 1.2),
        ],
    ];

    /// Runs every case of `text` through a fresh [`Brescianini`] set up by
    /// `setup(case number)`; the number of ticks checked and the case and
    /// tick of the first that differs from the firmware's.
    fn replay(
        text: &str,
        setup: impl Fn(usize, &mut Brescianini),
    ) -> (usize, Option<(usize, u32)>) {
        let mut checked = 0;
        for (n, case) in recorded::cases(text).iter().enumerate() {
            let mut law = Brescianini::new();
            setup(n, &mut law);
            let mut control = Control::default();
            for t in case {
                law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
                if !matches(&control, &t.expected) {
                    return (checked, Some((n, t.tick)));
                }
                checked += 1;
            }
        }
        (checked, None)
    }

    /// Whether `got` is the firmware's `want` to float32 roundoff (as
    /// [`recorded::close`]), a NaN matching a NaN.
    fn matches(got: &Control, want: &Control) -> bool {
        let near = |a: f32, b: f32| {
            (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-5 * a.abs().max(b.abs()) + 1e-9
        };
        match (got, want) {
            (
                Control::ForceTorque { thrust_si, torque },
                Control::ForceTorque {
                    thrust_si: t,
                    torque: q,
                },
            ) => near(*thrust_si, *t) && (0..3).all(|i| near(torque[i], q[i])),
            _ => recorded::close(got, want),
        }
    }

    fn set_recorded_gains(n: usize, law: &mut Brescianini) {
        for &(name, value) in GAIN_SETS[n % GAIN_SETS.len()] {
            assert!(law.set_gain(name, Vec3::repeat(value)), "{name}");
        }
    }

    #[test]
    fn two_seconds_from_boot_match_the_firmware() {
        assert_eq!(recorded::check::<Brescianini>(BOOT), 2000);
    }

    #[test]
    fn every_kind_of_case_matches_the_firmware() {
        assert_eq!(recorded::check::<Brescianini>(CASES), 117 * 25);
    }

    #[test]
    fn mixed_and_reduced_attitude_errors_and_other_gains_match_the_firmware() {
        assert_eq!(
            replay(GAINS_CHANGED, set_recorded_gains),
            (1000 + 52 * 20, None)
        );
        // With the default gains the same flight differs from its first
        // outer tick on.
        assert_eq!(replay(GAINS_CHANGED, |_, _| ()), (9, Some((0, 10))));
    }

    /// Level, at rest, 0.3 m below the setpoint, the torques are NaN, as
    /// the firmware's are: the demand straight up, 13.143333 m/s^2,
    /// normalises to (0, 0, 0.99999994), 3.45e-4 rad from world z, which is
    /// over one arc minute, so its tilt axis is the normalised zero vector.
    #[test]
    fn a_demand_straight_up_that_normalises_below_one_gives_nan_torques_as_in_the_firmware() {
        assert_eq!(replay(VERTICAL, |_, _| ()), (20, None));
        let ticks = &recorded::cases(VERTICAL)[0];
        let mut law = Brescianini::new();
        let mut control = Control::default();
        for t in ticks {
            law.step(&mut control, &t.setpoint, &t.sensors, &t.state, t.tick);
        }
        let Control::ForceTorque { thrust_si, torque } = control else {
            panic!("{control:?}")
        };
        assert!((thrust_si - MASS * 13.143333).abs() < 1e-6);
        assert!(torque.iter().all(|m| m.is_nan()), "{torque:?}");
    }

    #[test]
    fn every_gain_reads_back_what_was_set_and_unknown_names_are_refused() {
        let mut law = Brescianini::new();
        assert_eq!(law.gain("tau_rp"), Some(Vec3::repeat(0.25)));
        assert_eq!(law.gain("coll_fairness"), Some(Vec3::repeat(0.25)));
        for (n, gain) in Brescianini::GAINS.iter().enumerate() {
            assert_eq!(gain.axes, Axes::One);
            let value = Vec3::repeat(n as f32 + 0.5);
            assert!(law.set_gain(gain.name, value));
            assert_eq!(law.gain(gain.name), Some(value), "{}", gain.name);
        }
        assert!(!law.set_gain("tau_rp_rate", Vec3::zeros()));
        assert_eq!(law.gain("coll_max"), None);
    }

    #[test]
    fn hover_at_the_setpoint_holds_the_weight_and_asks_for_the_setpoint_s_yaw() {
        let mut law = Brescianini::new();
        assert_eq!(law.desired_attitude(), None);
        let setpoint = Setpoint {
            position: Vec3::new(0.0, 0.0, 1.0),
            attitude: Vec3::new(0.0, 0.0, -40.0),
            mode: crate::control::crazyflie::Modes::FULL_STATE,
            ..Setpoint::default()
        };
        let state = FwState {
            position: Vec3::new(0.0, 0.0, 1.0),
            quaternion: nalgebra::Quaternion::new(1.0, 0.0, 0.0, 0.0),
            ..FwState::default()
        };
        let mut control = Control::default();
        // Before the first outer tick: no thrust yet.
        law.step(&mut control, &setpoint, &Sensors::default(), &state, 9);
        assert_eq!(
            control,
            Control::ForceTorque {
                thrust_si: 0.0,
                torque: Vec3::zeros()
            }
        );
        law.step(&mut control, &setpoint, &Sensors::default(), &state, 10);
        let rpy = law.desired_attitude().expect("one after an outer tick");
        assert!(
            (rpy - Vec3::new(0.0, 0.0, -40.0)).abs().max() < 1e-4,
            "{rpy:?}"
        );
        let Control::ForceTorque { thrust_si, torque } = control else {
            panic!("{control:?}")
        };
        assert!((thrust_si - MASS * GRAVITY).abs() < 1e-6);
        // Yawing right (negative about z up), limited to 10 rad/s.
        assert!(torque.z < 0.0, "{torque:?}");
    }
}
