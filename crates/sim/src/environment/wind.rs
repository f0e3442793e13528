//! Wind: a mean wind (constant or a piecewise-linear schedule) and Dryden
//! turbulence on top of it.
//!
//! Mean wind: the air's inertial velocity, m/s, NED. A schedule is linear
//! between its points and held at its first point's value before it and at
//! its last point's after it (piecewise-linear, so the wind has no jumps
//! that a step would have to resolve).
//!
//! Turbulence: the Dryden forming filters of MIL-F-8785C (section 3.7.4),
//! at airspeed V, scale lengths L and intensities sigma per axis, driven
//! by unit white noise:
//! - `H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + T_u s)`,
//! - `H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt3 T_v s) / (1 + T_v s)^2`,
//!   `H_w` likewise with `L_w, sigma_w`; `T = L / V` throughout.
//!
//! Their outputs are stationary Gaussian processes of variance sigma^2 with
//! autocorrelations `R_u(tau) = sigma_u^2 exp(-tau/T_u)` and
//! `R_v(tau) = sigma_v^2 exp(-tau/T_v) (1 - tau/(2 T_v))`. They are sampled
//! here exactly at a fixed step h (no discretisation error at all): the
//! filter state advances by its transition matrix `exp(A h)` and a Gaussian
//! kick whose covariance is `P - exp(A h) P exp(A h)^T`, P the stationary
//! covariance (the discrete Lyapunov identity). For u this is
//! `u' = a u + sigma sqrt(1 - a^2) n`, `a = exp(-h/T)`; for v and w a
//! two-state filter in coordinates scaled to unit stationary variance
//! (see [`Dryden::advance`]). The samples start from the stationary law.
//!
//! Intensities and scale lengths at low altitude (MIL-F-8785C, h in ft,
//! 10 ft <= h <= 1000 ft; below 10 ft the 10 ft values are used):
//! `L_w = h`, `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`,
//! `sigma_w = 0.1 W20`, `sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4`,
//! W20 the wind speed at 20 ft (light 15 kt, moderate 30 kt, severe 45 kt).
//! (MIL-HDBK-1797 halves L_v and L_w; pass explicit values for it.)
//! The components are along the turbulence axes (u along the mean
//! airspeed, w down); the caller rotates them into NED.
//!
//! The noise is a seeded xoshiro256++ generator (Blackman & Vigna 2018,
//! seeded through splitmix64) with Box-Muller normals, written here so the
//! crate needs no RNG dependency: the same seed repeats bit for bit.

use nalgebra::Vector3;

use crate::rng::Xoshiro256pp;

/// Most points a wind schedule may have.
pub const MAX_WIND_POINTS: usize = 100_000;

/// Metres per foot.
const M_PER_FT: f64 = 0.3048;

/// A wind model input that is out of range.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum WindError {
    /// A schedule with no points or more than [`MAX_WIND_POINTS`].
    #[error("wind schedule of {0} points: expected 1 to {MAX_WIND_POINTS}")]
    Length(usize),
    /// A point's time not finite, or not after the previous point's.
    #[error(
        "wind schedule point {index}: time {t} s must be finite and after the previous point's"
    )]
    Time {
        /// Index of the point.
        index: usize,
        /// Its time, s.
        t: f64,
    },
    /// A wind component not finite.
    #[error("wind schedule point {0}: the wind must be finite")]
    Velocity(usize),
    /// Airspeed, step, scale length or intensity out of range.
    #[error("turbulence {name} = {value}: expected {expected}")]
    Turbulence {
        /// Which quantity.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
}

/// One point of a wind schedule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindPoint {
    /// Time, s.
    pub t: f64,
    /// Wind (the air's velocity), m/s, inertial NED.
    pub velocity: Vector3<f64>,
}

/// The mean wind over a run.
#[derive(Debug, Clone, PartialEq)]
pub enum MeanWind {
    /// The same wind throughout, m/s, NED.
    Constant(Vector3<f64>),
    /// Piecewise-linear in time (module docs); built by [`MeanWind::schedule`].
    Schedule(Vec<WindPoint>),
}

impl MeanWind {
    /// A checked schedule: 1 to [`MAX_WIND_POINTS`] points, finite, at
    /// strictly increasing times.
    pub fn schedule(points: Vec<WindPoint>) -> Result<Self, WindError> {
        if points.is_empty() || points.len() > MAX_WIND_POINTS {
            return Err(WindError::Length(points.len()));
        }
        for (index, p) in points.iter().enumerate() {
            let after_previous = index == 0 || p.t > points[index - 1].t;
            if !(p.t.is_finite() && after_previous) {
                return Err(WindError::Time { index, t: p.t });
            }
            if !p.velocity.iter().all(|v| v.is_finite()) {
                return Err(WindError::Velocity(index));
            }
        }
        Ok(MeanWind::Schedule(points))
    }

    /// The wind at time `t` s, m/s, NED.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        match self {
            MeanWind::Constant(w) => *w,
            MeanWind::Schedule(points) => {
                let after = points.partition_point(|p| p.t <= t);
                match (after.checked_sub(1).map(|i| &points[i]), points.get(after)) {
                    (Some(a), Some(b)) => {
                        let s = (t - a.t) / (b.t - a.t);
                        a.velocity + (b.velocity - a.velocity) * s
                    }
                    (Some(a), None) => a.velocity,
                    (None, Some(b)) => b.velocity,
                    (None, None) => Vector3::zeros(),
                }
            }
        }
    }
}

/// Dryden scale lengths and intensities, per turbulence axis (u, v, w).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenParams {
    /// Scale lengths L_u, L_v, L_w, m.
    pub scale_lengths: [f64; 3],
    /// Intensities sigma_u, sigma_v, sigma_w, m/s.
    pub intensities: [f64; 3],
}

impl DrydenParams {
    /// MIL-F-8785C low-altitude values (module docs) at `height` m above
    /// the ground, for the wind speed `w20` m/s at 20 ft.
    pub fn low_altitude(height: f64, w20: f64) -> Self {
        let h_ft = (height / M_PER_FT).clamp(10.0, 1000.0);
        let base = 0.177 + 0.000823 * h_ft;
        let l_u = h_ft / base.powf(1.2) * M_PER_FT;
        let sigma_w = 0.1 * w20;
        let sigma_u = sigma_w / base.powf(0.4);
        DrydenParams {
            scale_lengths: [l_u, l_u, h_ft * M_PER_FT],
            intensities: [sigma_u, sigma_u, sigma_w],
        }
    }
}

/// The seeded noise source: xoshiro256++ with Box-Muller normals.
#[derive(Debug, Clone, PartialEq)]
struct Normals {
    bits: Xoshiro256pp,
    spare: Option<f64>,
}

impl Normals {
    fn new(seed: u64) -> Self {
        Normals {
            bits: Xoshiro256pp::seeded(seed),
            spare: None,
        }
    }

    /// Uniform in (0, 1], 53 bits.
    fn uniform(&mut self) -> f64 {
        ((self.bits.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal.
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let radius = (-2.0 * self.uniform().ln()).sqrt();
        let angle = std::f64::consts::TAU * self.uniform();
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

/// The exact one-step update of the two-state (v or w) filter, in
/// coordinates of unit stationary variance.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TwoState {
    /// Transition `e^-x [[1+x, x], [-x, 1-x]]`, x = h/T.
    phi: [[f64; 2]; 2],
    /// Lower Cholesky factor (l11, l21, l22) of `I - phi phi^T`.
    chol: [f64; 3],
}

impl TwoState {
    fn new(x: f64) -> Self {
        let y = 2.0 * x;
        let e = (-x).exp();
        let e2 = (-y).exp();
        // Q11 = 1 - e^-y (1 + y + y^2/2) = e^-y sum_{k>=3} y^k/k!: the
        // series for y < 1 avoids cancelling (30 terms reach 1e-32).
        let q11 = if y < 1.0 {
            let (mut term, mut sum) = (y * y * y / 6.0, 0.0);
            for k in 4..34 {
                sum += term;
                term *= y / k as f64;
            }
            e2 * sum
        } else {
            1.0 - e2 * (1.0 + y + 0.5 * y * y)
        };
        let q12 = 0.5 * y * y * e2;
        let q22 = -(-y).exp_m1() + e2 * (y - 0.5 * y * y);
        let l11 = q11.sqrt();
        let l21 = q12 / l11;
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        TwoState {
            phi: [[e * (1.0 + x), e * x], [-e * x, e * (1.0 - x)]],
            chol: [l11, l21, l22],
        }
    }

    fn advance(&self, s: &mut [f64; 2], n1: f64, n2: f64) {
        let p = &self.phi;
        let a = p[0][0] * s[0] + p[0][1] * s[1] + self.chol[0] * n1;
        let b = p[1][0] * s[0] + p[1][1] * s[1] + self.chol[1] * n1 + self.chol[2] * n2;
        *s = [a, b];
    }
}

/// Dryden turbulence sampled at a fixed step, seeded.
#[derive(Debug, Clone, PartialEq)]
pub struct Dryden {
    intensities: [f64; 3],
    /// u: `a = exp(-h/T_u)` and `sqrt(1 - a^2)`.
    u_decay: f64,
    u_kick: f64,
    v: TwoState,
    w: TwoState,
    /// Filter states, unit stationary variance: u, then (s1, s2) for v and w.
    u_state: f64,
    v_state: [f64; 2],
    w_state: [f64; 2],
    noise: Normals,
}

impl Dryden {
    /// Turbulence at airspeed `airspeed` m/s (> 0: the filters' time
    /// constants are L/V), sampled every `step` s (> 0), from `seed`.
    pub fn new(
        params: &DrydenParams,
        airspeed: f64,
        step: f64,
        seed: u64,
    ) -> Result<Self, WindError> {
        let check = |name, value: f64, ok: bool, expected| {
            if ok {
                Ok(())
            } else {
                Err(WindError::Turbulence {
                    name,
                    value,
                    expected,
                })
            }
        };
        let positive = "a positive finite number";
        check(
            "airspeed",
            airspeed,
            airspeed.is_finite() && airspeed > 0.0,
            positive,
        )?;
        check("step", step, step.is_finite() && step > 0.0, positive)?;
        for (&l, &sigma) in params.scale_lengths.iter().zip(&params.intensities) {
            check("scale length", l, l.is_finite() && l > 0.0, positive)?;
            check(
                "intensity",
                sigma,
                sigma.is_finite() && sigma >= 0.0,
                "a finite number >= 0",
            )?;
        }
        let x = params.scale_lengths.map(|l| step * airspeed / l);
        let u_decay = (-x[0]).exp();
        let mut noise = Normals::new(seed);
        let (u_state, v_state, w_state) = (
            noise.normal(),
            [noise.normal(), noise.normal()],
            [noise.normal(), noise.normal()],
        );
        Ok(Dryden {
            intensities: params.intensities,
            u_decay,
            u_kick: (-(-2.0 * x[0]).exp_m1()).sqrt(),
            v: TwoState::new(x[1]),
            w: TwoState::new(x[2]),
            u_state,
            v_state,
            w_state,
            noise,
        })
    }

    /// The gust now (u, v, w), m/s, turbulence axes.
    pub fn gust(&self) -> Vector3<f64> {
        let [su, sv, sw] = self.intensities;
        let half_sqrt3 = 0.5 * 3f64.sqrt();
        // y = sigma (s1 + sqrt3 s2) / 2: variance sigma^2 (s1, s2 independent, unit).
        Vector3::new(
            su * self.u_state,
            sv * (0.5 * self.v_state[0] + half_sqrt3 * self.v_state[1]),
            sw * (0.5 * self.w_state[0] + half_sqrt3 * self.w_state[1]),
        )
    }

    /// Advances one step and returns the new gust, m/s.
    ///
    /// v and w: the filter `p'' T^2 + 2 T p' + p = n` in coordinates
    /// `s1 = 2 sqrt(T) p`, `s2 = 2 T^(3/2) p'` (stationary covariance I)
    /// has transition `e^-x [[1+x, x], [-x, 1-x]]` and output
    /// `sigma sqrt(T) (p + sqrt3 T p') = sigma (s1 + sqrt3 s2) / 2`.
    pub fn advance(&mut self) -> Vector3<f64> {
        let n = self.noise.normal();
        self.u_state = self.u_decay * self.u_state + self.u_kick * n;
        let (a, b) = (self.noise.normal(), self.noise.normal());
        self.v.advance(&mut self.v_state, a, b);
        let (a, b) = (self.noise.normal(), self.noise.normal());
        self.w.advance(&mut self.w_state, a, b);
        self.gust()
    }
}

#[cfg(test)]
#[path = "wind_tests.rs"]
mod tests;
