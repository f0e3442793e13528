//! The firmware's power distribution for a quadrotor, as the stabilizer
//! runs it after each controller call (`stabilizer.c:255-260`): the
//! controller's [`Control`] mixed into four motor "thrusts" in PWM counts
//! ([`distribute`]), optionally compensated for the battery voltage
//! ([`compensate`]), then capped into the PWM range ([`cap`]); and the map
//! this project adds from a motor's PWM to its rotor speed ([`PwmMap`]).
//!
//! Motors are in the firmware's order, M1 to M4: M1 front-right, M2
//! back-right, M3 back-left, M4 front-left (the Crazyflie 2.x's
//! numbering, clockwise from the front right seen from above), as the
//! signs of the mixers below place them (`power_distribution_quadrotor.c:87-117`).
//!
//! Written from the firmware's documented formulas and its recorded
//! outputs (`tools/crazyflie/record_power.py`), in f32 as it computes and
//! in the same order of operations, so that the counts match it exactly.

use super::Control;

/// Arm length, centre to each motor axis, m (`platform_defaults_cf2.h:47`).
pub const ARM_LENGTH: f32 = 0.046;
/// Full-scale thrust of one motor, N: a count of 65535 in force/torque
/// mode (`platform_defaults_cf2.h:74`, the 2.1+ propellers the cf2
/// configuration selects).
pub const THRUST_MAX: f32 = 0.12;
/// Yaw torque per unit thrust, m (`platform_defaults_cf2.h:75`).
pub const THRUST2TORQUE: f32 = 0.006_992_894_7;
/// Smallest thrust the compensation inverts, N, per motor; below it the
/// motor is stopped (`platform_defaults_cf2.h:73`, `motors.c:199-201`).
pub const THRUST_MIN: f32 = 0.012_817_578;
/// The cubic from motor voltage v (V) to thrust (N, per motor),
/// `c0 + c1 v + c2 v^2 + c3 v^3` (`platform_defaults_cf2.h:58-72`; here and
/// above, the firmware's values written to f32 precision).
pub const VMOTOR2THRUST: [f32; 4] = [-0.024_765_38, 0.065_237_93, -0.026_792_505, 0.006_776_789];
/// The thrust every motor keeps at least, PWM counts: 0 for the cf2,
/// whose configuration neither sets an idle thrust nor requires arming
/// (`power_distribution_quadrotor.c:44-46,183-189`).
pub const IDLE_THRUST: u32 = 0;
/// Full scale, PWM counts (`UINT16_MAX`).
pub const PWM_FULL: i32 = u16::MAX as i32;
/// The battery voltage the stabilizer's filter starts from, V
/// (`stabilizer.c:212`).
pub const BATTERY_START: f32 = 4.2;
/// The weight of each new battery reading in its filter, per tick
/// (`stabilizer.c:211-213`).
pub const BATTERY_FILTER: f32 = 0.01;

/// The sign of the roll, pitch and yaw parts in each motor's legacy
/// thrust, M1 to M4 (`power_distribution_quadrotor.c:90-93`): roll
/// speeds up the left motors, the legacy pitch (negated) the front ones,
/// yaw the counter-clockwise pair M1, M3.
const LEGACY_SIGNS: [[f32; 3]; 4] = [
    [-1.0, 1.0, 1.0],
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, -1.0],
];

/// The same for force/torque mode, in FLU torques
/// (`power_distribution_quadrotor.c:105-108`): a positive torque about x
/// (left side up) speeds up the left motors, about y (nose down) the back
/// ones, about z (counter-clockwise seen from above) the pair M2, M4:
/// these spin clockwise, and their drag turns the body the other way.
const TORQUE_SIGNS: [[f32; 3]; 4] = [
    [-1.0, -1.0, -1.0],
    [-1.0, 1.0, 1.0],
    [1.0, 1.0, -1.0],
    [1.0, -1.0, 1.0],
];

/// The four motors' thrusts before capping, PWM counts, M1 to M4
/// (`motors_thrust_uncapped_t`), for the controller's command.
///
/// Legacy: with `r = trunc(roll / 2)` and `p = trunc(pitch / 2)` (the
/// halving truncates toward zero), motor i gets
/// `thrust + s_r r + s_p p + s_y yaw`, summed left to right in f32 and
/// truncated to an integer (`power_distribution_quadrotor.c:85-94`).
///
/// Force/torque: each motor's force is `T/4 + s_x tx / (4 a) + s_y ty /
/// (4 a) + s_z tz / (4 k)` with `a = ARM_LENGTH / sqrt 2` and `k =
/// THRUST2TORQUE`, clipped at 0 and scaled by `65535 / THRUST_MAX`
/// (`power_distribution_quadrotor.c:96-118`).
pub fn distribute(control: &Control) -> [i32; 4] {
    let mut out = [0; 4];
    match *control {
        Control::Legacy {
            roll,
            pitch,
            yaw,
            thrust,
        } => {
            let half_roll = (f32::from(roll) / 2.0) as i16;
            let half_pitch = (f32::from(pitch) / 2.0) as i16;
            for (motor, s) in out.iter_mut().zip(LEGACY_SIGNS) {
                let sum = thrust
                    + s[0] * f32::from(half_roll)
                    + s[1] * f32::from(half_pitch)
                    + s[2] * f32::from(yaw);
                *motor = sum as i32;
            }
        }
        Control::ForceTorque { thrust_si, torque } => {
            let arm = 0.707_106_77_f32 * ARM_LENGTH;
            let roll_part = 0.25 / arm * torque.x;
            let pitch_part = 0.25 / arm * torque.y;
            let thrust_part = 0.25 * thrust_si;
            let yaw_part = 0.25 * torque.z / THRUST2TORQUE;
            for (motor, s) in out.iter_mut().zip(TORQUE_SIGNS) {
                let force = thrust_part + s[0] * roll_part + s[1] * pitch_part + s[2] * yaw_part;
                *motor = (force.max(0.0) / THRUST_MAX * PWM_FULL as f32) as i32;
            }
        }
    }
    out
}

/// One motor's thrust `counts` (PWM counts, read as `counts / 65535`
/// of [`THRUST_MAX`]) compensated for a supply of `supply_voltage` V: the
/// PWM that gives that thrust (`motors.c:180-219`). The thrust is turned
/// into the motor voltage that makes it by inverting the cubic
/// [`VMOTOR2THRUST`] in closed form (Cardano's formula, the real root:
/// with `p = -c2 / (3 c3)`, `r = c1 / (3 c3)`,
/// `q = p^3 + (c2 c1 - 3 c3 (c0 - T)) / (6 c3^2)`,
/// `v = cbrt(q + s) + cbrt(q - s) + p`, `s = sqrt(q^2 + (r - p^2)^3)`),
/// and the PWM is `65535 v / V`. A thrust under [`THRUST_MIN`], where the
/// inverse is not unique, and a supply under 2 V (a damaged battery) give 0.
pub fn compensate_one(counts: i32, supply_voltage: f32) -> f32 {
    let [c0, c1, c2, c3] = VMOTOR2THRUST;
    if supply_voltage < 2.0 {
        return 0.0;
    }
    let thrust = (counts as f32 / PWM_FULL as f32) * THRUST_MAX;
    if thrust < THRUST_MIN {
        return 0.0;
    }
    let p = -c2 / (3.0 * c3);
    let r = c1 / (3.0 * c3);
    let q = p * p * p + (c2 * c1 - 3.0 * c3 * (c0 - thrust)) / (6.0 * c3 * c3);
    let rp = r - p * p;
    let s = (q * q + rp * rp * rp).sqrt();
    let motor_voltage = (q + s).cbrt() + (q - s).cbrt() + p;
    PWM_FULL as f32 * (motor_voltage / supply_voltage)
}

/// The four motors' thrusts compensated for a supply of `supply_voltage`
/// V ([`compensate_one`]), stored as the stabilizer stores them (an
/// integer, truncated; `stabilizer.c:215-218`).
pub fn compensate(uncapped: [i32; 4], supply_voltage: f32) -> [i32; 4] {
    uncapped.map(|counts| compensate_one(counts, supply_voltage) as i32)
}

/// The motors' PWM from their uncapped thrusts, and whether any was over
/// full scale (`powerDistributionCap`, `power_distribution_quadrotor.c:159-181`):
/// the excess of the highest motor over 65535 is taken from all four, so
/// that the differences between motors (the attitude command) are kept
/// and the collective thrust gives way; then each is raised to at least
/// `idle` (and so to at least 0).
pub fn cap(uncapped: [i32; 4], idle: u32) -> ([u16; 4], bool) {
    let highest = uncapped.iter().copied().fold(0, i32::max);
    let reduction = (highest - PWM_FULL).max(0);
    let pwm = uncapped.map(|thrust| {
        let lowered = (thrust - reduction) as f32;
        if lowered < idle as f32 {
            idle as u16
        } else {
            lowered as u16
        }
    });
    (pwm, reduction > 0)
}

/// The supply voltage the compensation sees: the stabilizer's first-order
/// filter on the battery reading, `V += 0.01 (V_read - V)` each tick from
/// 4.2 V (`stabilizer.c:210-213`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryFilter {
    /// The filtered voltage, V.
    pub voltage: f32,
}

impl Default for BatteryFilter {
    fn default() -> Self {
        BatteryFilter {
            voltage: BATTERY_START,
        }
    }
}

impl BatteryFilter {
    /// One tick with the battery reading `reading` V; the filtered voltage.
    #[inline]
    pub fn update(&mut self, reading: f32) -> f32 {
        self.voltage += BATTERY_FILTER * (reading - self.voltage);
        self.voltage
    }
}

/// An affine map from a motor's PWM to its rotor's speed,
/// `rpm = slope pwm + offset`, with the PWM first clamped into
/// `[pwm_min, pwm_max]`. Not the firmware's (it has no model of the
/// rotor): a fit measured on the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PwmMap {
    /// rpm per PWM count.
    pub slope: f64,
    /// rpm at PWM 0 (of the line; the clamp keeps the PWM at `pwm_min` or above).
    pub offset: f64,
    /// Lowest PWM the map takes, counts.
    pub pwm_min: f64,
    /// Highest PWM the map takes, counts.
    pub pwm_max: f64,
}

impl Default for PwmMap {
    fn default() -> Self {
        PwmMap::GYM
    }
}

impl PwmMap {
    /// gym-pybullet-drones' map (`PWM2RPM_SCALE`, `PWM2RPM_CONST`,
    /// `MIN_PWM`, `MAX_PWM`): 9440 to 21666 rpm. It meets quadframe's
    /// thrust coefficient at hover (14,480 rpm at PWM 38,770).
    pub const GYM: PwmMap = PwmMap {
        slope: 0.2685,
        offset: 4070.3,
        pwm_min: 20000.0,
        pwm_max: 65535.0,
    };

    /// Crazyswarm2's simulator's map, on the same PWM range.
    pub const CRAZYSWARM2: PwmMap = PwmMap {
        slope: 0.326536,
        offset: 3374.95,
        pwm_min: 20000.0,
        pwm_max: 65535.0,
    };

    /// The rotor speed, rpm, at `pwm`, and whether the PWM was at or past
    /// either end of the range (where `pwm_min > pwm_max`, the speed at
    /// `pwm_max`).
    #[inline]
    pub fn rpm(&self, pwm: u16) -> (f64, bool) {
        let pwm = f64::from(pwm);
        let at_limit = pwm <= self.pwm_min || pwm >= self.pwm_max;
        (
            self.slope * pwm.max(self.pwm_min).min(self.pwm_max) + self.offset,
            at_limit,
        )
    }

    /// The PWM whose speed is `rpm` on the line (unclamped, unrounded).
    pub fn pwm_for(&self, rpm: f64) -> f64 {
        (rpm - self.offset) / self.slope
    }
}

#[cfg(test)]
#[path = "power_tests.rs"]
mod tests;
