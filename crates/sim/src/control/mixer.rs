//! The mixer: from a commanded total thrust `f` and body moment `M` to four
//! rotor speeds within their limits.
//!
//! The forward map is [`Wrench::from_rotors`]: with `T_i = c_T Omega_i^2`
//! and `M_i = c_M Omega_i^2`, `f = sum T_i` and
//! `M = sum r_i x (-T_i e3) + s_i M_i e3`. In the thrusts it is linear,
//! `(f, M1, M2, M3) = A (T_1..T_4)`, with column `i` of `A` equal to
//! `(1, -r_i2, r_i1, s_i c_M / c_T)`; `A` is inverted once, when the mixer
//! is built.
//!
//! Limits. A command whose thrusts all lie in `[c_T min^2, c_T max^2]` is
//! mixed exactly. Otherwise, writing the thrusts as
//! `T = T_f + a T_rp + b T_yaw` (the shares of f, of (M1, M2) and of M3),
//! the command is given up in this order: yaw first (the largest `b` in
//! [0, 1] that fits, thrust and roll/pitch whole), then roll/pitch (scaled
//! together, so the moment keeps its direction: the largest `a` for which
//! some `b` fits, then the largest such `b`; a 2-variable linear programme
//! solved by eliminating `b`), the collective thrust last (brought into what
//! four rotors can give, where `T_f` alone does not fit). A limit is never
//! exceeded, for any input.
//!
//! Note on the Crazyflie firmware: its `power_distribution_quadrotor.c`
//! (bitcraze/crazyflie-firmware, `powerDistributionCap`, since PR #1147)
//! clamps negative rotor forces to zero and, where a rotor would exceed its
//! maximum, lowers all four by the same amount: it keeps the moments and
//! gives up thrust at the top, and has no separate yaw priority. The order
//! here is yaw, then roll/pitch, thrust last.

use nalgebra::{Matrix4, Vector4};

use crate::dynamics::Wrench;
use crate::params::VehicleParams;
use crate::rotors::RotorLayout;

/// Rotor speed range, rpm. Default 0 to 21,702 rpm (the gym-pybullet-drones
/// Crazyflie model: 2.25 times hover thrust; `shared/physics.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorLimits {
    /// Lowest speed a rotor may turn at, rpm, `>= 0`. Default 0.
    pub min_rpm: f64,
    /// Highest speed a rotor may turn at, rpm, `> min_rpm`. Default 21,702.
    pub max_rpm: f64,
}

impl RotorLimits {
    /// The gym-pybullet-drones Crazyflie range, 0 to 21,702 rpm.
    pub const CRAZYFLIE_2: RotorLimits = RotorLimits {
        min_rpm: 0.0,
        max_rpm: 21_702.0,
    };
}

impl Default for RotorLimits {
    fn default() -> Self {
        Self::CRAZYFLIE_2
    }
}

/// Why a mixer cannot be built for a vehicle.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MixerError {
    /// The speed limits are not `0 <= min < max`, both finite.
    #[error("rotor limits {min_rpm} to {max_rpm} rpm: expected finite speeds with 0 <= min < max")]
    Limits {
        /// The given minimum, rpm.
        min_rpm: f64,
        /// The given maximum, rpm.
        max_rpm: f64,
    },
    /// A rotor coefficient is not a positive finite number.
    #[error(
        "rotor coefficients c_T = {thrust_coefficient}, c_M = {moment_coefficient}: expected positive finite numbers"
    )]
    Coefficients {
        /// c_T, N/rpm^2.
        thrust_coefficient: f64,
        /// c_M, N m/rpm^2.
        moment_coefficient: f64,
    },
    /// The rotor geometry cannot produce every thrust and moment.
    #[error(
        "the rotor layout cannot produce every thrust and moment (its allocation matrix is singular)"
    )]
    Singular,
    /// Pure thrust needs some rotor to push the wrong way: the centre of mass
    /// is not strictly inside the rotors' footprint.
    #[error(
        "the centre of mass is not strictly inside the rotors' footprint: a pure thrust needs a rotor to pull down"
    )]
    Unbalanced,
}

/// Four rotor speeds from the mixer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixed {
    /// Rotor speeds, rpm, rotors 1..4, each within the limits.
    pub rpm: [f64; 4],
    /// Rotor `i` is held at a speed limit because the command could not be
    /// met in full. All false when the command was met.
    pub saturated: [bool; 4],
}

/// The map from a commanded thrust and moment to rotor speeds, built once
/// per vehicle. `Copy`; mixing allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer {
    /// `A^-1`: rotor thrusts, N, from `(f, M1, M2, M3)`, N and N m.
    allocation_inverse: Matrix4<f64>,
    /// c_T, N/rpm^2.
    thrust_coefficient: f64,
    /// The speed limits, rpm.
    limits: RotorLimits,
    /// `c_T min_rpm^2`, N.
    thrust_min: f64,
    /// `c_T max_rpm^2`, N.
    thrust_max: f64,
}

/// Rotor thrusts, N, rotors 1..4.
type Thrusts = [f64; 4];

/// Distance from a limit, as a fraction of the largest thrust, within which
/// a rotor of a command not met in full is put on the limit: 64 ulp, the
/// roundoff of the few operations that compute the scales.
const SNAP: f64 = 64.0 * f64::EPSILON;

/// 2^-256: the exact scale of a command component beyond 1e200.
const TAME: f64 = 8.636_168_555_094_445e-78;

impl Mixer {
    /// The mixer of a vehicle with this rotor layout and these limits.
    pub fn new(
        params: &VehicleParams,
        layout: &RotorLayout,
        limits: RotorLimits,
    ) -> Result<Self, MixerError> {
        let RotorLimits { min_rpm, max_rpm } = limits;
        if !(min_rpm.is_finite() && max_rpm.is_finite() && 0.0 <= min_rpm && min_rpm < max_rpm) {
            return Err(MixerError::Limits { min_rpm, max_rpm });
        }
        let (c_t, c_m) = (params.thrust_coefficient, params.moment_coefficient);
        let positive = |c: f64| c.is_finite() && c > 0.0;
        if !(positive(c_t) && positive(c_m)) {
            return Err(MixerError::Coefficients {
                thrust_coefficient: c_t,
                moment_coefficient: c_m,
            });
        }
        let mut allocation = Matrix4::zeros();
        for (i, (r, s)) in layout.positions.iter().zip(&layout.spin_signs).enumerate() {
            let column = Vector4::new(1.0, -r.y, r.x, s * c_m / c_t);
            allocation.set_column(i, &column);
        }
        let allocation_inverse = allocation.try_inverse().ok_or(MixerError::Singular)?;
        if !allocation_inverse.iter().all(|a| a.is_finite()) {
            return Err(MixerError::Singular);
        }
        if !allocation_inverse.column(0).iter().all(|&a| a > 0.0) {
            return Err(MixerError::Unbalanced);
        }
        let thrust_min = c_t * min_rpm * min_rpm;
        let thrust_max = c_t * max_rpm * max_rpm;
        if !(thrust_max.is_finite() && thrust_min < thrust_max) {
            return Err(MixerError::Limits { min_rpm, max_rpm });
        }
        Ok(Mixer {
            allocation_inverse,
            thrust_coefficient: c_t,
            limits,
            thrust_min,
            thrust_max,
        })
    }

    /// The speed limits, rpm.
    pub fn limits(&self) -> RotorLimits {
        self.limits
    }

    /// Rotor speeds for the command `(f, M)` = (`thrust_total`, `torque`):
    /// exactly the inverse of [`Wrench::from_rotors`] where every rotor is
    /// within its limits; otherwise yaw, then roll/pitch, then thrust are
    /// given up (see the module comment). A non-finite command gives every
    /// rotor its minimum speed, all flagged saturated.
    pub fn mix(&self, command: &Wrench) -> Mixed {
        let f = command.thrust_total;
        let m = command.torque;
        if !(f.is_finite() && m.iter().all(|c| c.is_finite())) {
            return Mixed {
                rpm: [self.limits.min_rpm; 4],
                saturated: [true; 4],
            };
        }
        // A moment beyond 1e200 N m (ten orders past anything four rotors
        // give) is scaled by 2^-256, exactly, so that its thrust shares stay
        // finite: it is given up to the same limit either way.
        let tame = |v: f64| if v.abs() > 1e200 { v * TAME } else { v };
        let thrust_part = self.part(0, tame(f));
        let roll_pitch_part = add(&self.part(1, tame(m.x)), &self.part(2, tame(m.y)));
        let yaw_part = self.part(3, tame(m.z));

        let full = add(&add(&thrust_part, &roll_pitch_part), &yaw_part);
        let (thrusts, met) = if self.fits(&full) {
            (full, true)
        } else {
            // Thrust last: f brought into what the rotors give together.
            let (base, thrust_met) = if self.fits(&thrust_part) {
                (thrust_part, true)
            } else {
                (self.clamped_thrust(f), false)
            };
            let (mut thrusts, whole) = self.scaled(&base, &roll_pitch_part, &yaw_part);
            for t in &mut thrusts {
                // Within roundoff of a limit is on it: the rotors that set
                // the scales sit there exactly.
                let near = SNAP * self.thrust_max;
                if (*t - self.thrust_max).abs() <= near {
                    *t = self.thrust_max;
                } else if (*t - self.thrust_min).abs() <= near {
                    *t = self.thrust_min;
                }
                *t = t.clamp(self.thrust_min, self.thrust_max);
            }
            let met = thrust_met && whole;
            (thrusts, met)
        };

        let mut rpm = [0.0; 4];
        let mut saturated = [false; 4];
        for i in 0..4 {
            let t = thrusts[i];
            rpm[i] = if t <= self.thrust_min {
                self.limits.min_rpm
            } else if t >= self.thrust_max {
                self.limits.max_rpm
            } else {
                (t / self.thrust_coefficient)
                    .sqrt()
                    .clamp(self.limits.min_rpm, self.limits.max_rpm)
            };
            let at_limit = rpm[i] == self.limits.min_rpm || rpm[i] == self.limits.max_rpm;
            saturated[i] = !met && at_limit;
        }
        Mixed { rpm, saturated }
    }

    /// Rotor thrusts, N, of one component of the command alone:
    /// column `k` of `A^-1` times `value`.
    fn part(&self, k: usize, value: f64) -> Thrusts {
        let c = self.allocation_inverse.column(k);
        [c[0] * value, c[1] * value, c[2] * value, c[3] * value]
    }

    /// Every thrust within the limits.
    fn fits(&self, thrusts: &Thrusts) -> bool {
        thrusts
            .iter()
            .all(|&t| self.thrust_min <= t && t <= self.thrust_max)
    }

    /// Pure thrust with `f` brought into the range the rotors can give
    /// together; the rotors that set that bound are put exactly on their
    /// limit.
    fn clamped_thrust(&self, f: f64) -> Thrusts {
        let share = self.allocation_inverse.column(0);
        // `share` is positive (checked at build): `f share_i` is within the
        // limits for f in [max_i min/share_i, min_i max/share_i].
        let lowest = (0..4)
            .map(|i| self.thrust_min / share[i])
            .fold(0.0, f64::max);
        let highest = (0..4)
            .map(|i| self.thrust_max / share[i])
            .fold(f64::INFINITY, f64::min);
        let mut thrusts;
        if f > highest {
            thrusts = self.part(0, highest);
            for i in 0..4 {
                if self.thrust_max / share[i] == highest {
                    thrusts[i] = self.thrust_max;
                }
            }
        } else {
            thrusts = self.part(0, lowest);
            for i in 0..4 {
                if self.thrust_min / share[i] == lowest {
                    thrusts[i] = self.thrust_min;
                }
            }
        }
        // Where no pure thrust fits at all (an unequal share with a positive
        // minimum), the rotors are simply held within their limits.
        thrusts.map(|t| t.clamp(self.thrust_min, self.thrust_max))
    }

    /// The thrusts `base + a roll_pitch + b yaw` for the largest `a` in
    /// `[0, 1]` for which some `b` in `[0, 1]` fits, then the largest such
    /// `b`, and whether both are 1. `base` fits. Roll/pitch are given up
    /// only where no share of yaw, down to none, lets them fit whole.
    fn scaled(&self, base: &Thrusts, roll_pitch: &Thrusts, yaw: &Thrusts) -> (Thrusts, bool) {
        // Each part as a unit direction u (largest entry 1) times its size;
        // the unknowns become A = a |rp| in [0, |rp|] and B = b |yaw| in
        // [0, |yaw|], and every product below stays finite.
        let (rp_size, rp_unit) = unit(roll_pitch);
        let (yaw_size, yaw_unit) = unit(yaw);
        // Rotor i fits where lo_i <= rp_i A + yaw_i B <= hi_i (lo_i <= 0 <=
        // hi_i, as base fits). As bounds on B, each reads w B >= c - d A
        // (a lower) or w B <= c - d A (an upper), w > 0; B's own range adds
        // B >= 0 and B <= |yaw|. Rotors with no yaw share bound A alone.
        let mut lower = [(0.0, 0.0, 1.0); 5];
        let mut upper = [(yaw_size, 0.0, 1.0); 5];
        let mut a_top = rp_size;
        for i in 0..4 {
            let (r, y) = (rp_unit[i], yaw_unit[i]);
            let lo = self.thrust_min - base[i];
            let hi = self.thrust_max - base[i];
            if y > 0.0 {
                lower[i + 1] = (lo, r, y);
                upper[i + 1] = (hi, r, y);
            } else if y < 0.0 {
                lower[i + 1] = (-hi, -r, -y);
                upper[i + 1] = (-lo, -r, -y);
            } else if r > 0.0 {
                a_top = a_top.min(hi / r);
            } else if r < 0.0 {
                a_top = a_top.min(lo / r);
            }
        }
        // Some B fits at A iff every lower bound is below every upper one:
        // w2 (c1 - d1 A) <= w1 (c2 - d2 A). Each pair holds at A = 0 and
        // fails past its crossing where it closes (Fourier-Motzkin on B).
        for &(c1, d1, w1) in &lower {
            for &(c2, d2, w2) in &upper {
                let closing = w1 * d2 - w2 * d1;
                if closing > 0.0 {
                    a_top = a_top.min((w1 * c2 - w2 * c1) / closing);
                }
            }
        }
        let a_top = a_top.max(0.0);
        let bound = |&(c, d, w): &(f64, f64, f64)| (c - d * a_top) / w;
        let b_low = lower.iter().map(bound).fold(0.0, f64::max);
        let b_top = upper.iter().map(bound).fold(yaw_size, f64::min).max(b_low);
        let mut thrusts = [0.0; 4];
        for i in 0..4 {
            let t = base[i] + a_top * rp_unit[i] + b_top * yaw_unit[i];
            thrusts[i] = if t.is_finite() { t } else { base[i] };
        }
        (thrusts, a_top == rp_size && b_top == yaw_size)
    }
}

/// A thrust set as its largest magnitude and the set divided by it (all
/// zeros for a zero set).
fn unit(t: &Thrusts) -> (f64, Thrusts) {
    let size = t.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    if size > 0.0 && size.is_finite() {
        (size, t.map(|x| x / size))
    } else {
        (0.0, [0.0; 4])
    }
}

/// Element-wise sum of two thrust sets.
fn add(a: &Thrusts, b: &Thrusts) -> Thrusts {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

#[cfg(test)]
#[path = "mixer_tests.rs"]
mod tests;
