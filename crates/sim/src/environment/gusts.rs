//! Turbulence as a deterministic function of time: the Dryden process of
//! [`super::wind::Dryden`] sampled exactly on a fixed grid `t_k = k g`
//! from its seed, and linearly interpolated between grid points.
//!
//! Why a grid: the integrator asks for the wind at its stage times (0,
//! h/2, h/2, h into each step) and, at a contact, at the ends of trial
//! steps; a process drawn afresh at each request would give each stage a
//! different, discontinuous wind, and a run that depended on how often it
//! was asked. On a fixed grid the wind at any time is one number whatever
//! the step, continuous (piecewise linear), and the same seed repeats the
//! run bit for bit; changing `dt` does not change the wind.
//!
//! The grid step is `g = max(T_min / 20, 1e-4 s)`, `T_min = min_i L_i / V`
//! the shortest time constant of the three filters: the interpolation's
//! low-pass (its response falls to 0.5 at `1 / (2 g)`) then sits about
//! 60 times above the fastest filter's corner `1 / (2 pi T_min)`, so the
//! spectrum is the Dryden one where it carries its power; the floor of
//! 0.1 ms bounds the work of a very short scale length.
//!
//! Axes: the process's components (u, v, w) are along the mean wind's
//! horizontal direction at that time (north where it has none), to its
//! right (`e3 x u`), and down; they are turned into NED here.
//!
//! Only a window of the grid is kept: the points from the last committed
//! time on ([`Gusts::forget_before`]), so the memory of a long run stays
//! a few points.

use std::collections::VecDeque;

use nalgebra::Vector3;

use super::Turbulence;
use super::wind::{Dryden, MeanWind, WindError};

/// Smallest grid step, s.
pub const MIN_GRID_STEP: f64 = 1e-4;

/// Grid steps per shortest filter time constant.
pub const GRID_POINTS_PER_TIME_CONSTANT: f64 = 20.0;

/// Largest grid index drawn: beyond `2^40` grid steps (3.5 years at the
/// finest grid) the wind holds its last value.
const MAX_GRID_INDEX: u64 = 1 << 40;

/// Dryden turbulence on a fixed time grid (module docs).
#[derive(Debug, Clone)]
pub struct Gusts {
    process: Dryden,
    /// Grid step g, s.
    step: f64,
    /// Grid index of `window[0]`.
    first: u64,
    /// Gusts at grid points `first, first + 1, ...`, m/s, turbulence axes.
    window: VecDeque<Vector3<f64>>,
}

impl Gusts {
    /// The grid of `turbulence` (its seed, scales and airspeed).
    pub fn new(turbulence: &Turbulence) -> Result<Self, WindError> {
        let params = &turbulence.params;
        let shortest = params
            .scale_lengths
            .iter()
            .fold(f64::INFINITY, |m, &l| m.min(l / turbulence.airspeed));
        let step = (shortest / GRID_POINTS_PER_TIME_CONSTANT).max(MIN_GRID_STEP);
        let step = if step.is_finite() {
            step
        } else {
            MIN_GRID_STEP
        };
        let process = Dryden::new(params, turbulence.airspeed, step, turbulence.seed)?;
        let mut window = VecDeque::with_capacity(8);
        window.push_back(process.gust());
        Ok(Gusts {
            process,
            step,
            first: 0,
            window,
        })
    }

    /// Grid step g, s.
    pub fn grid_step(&self) -> f64 {
        self.step
    }

    /// Grid index at or before `t`, and the fraction past it.
    fn locate(&self, t: f64) -> (u64, f64) {
        let x = (t / self.step).max(0.0);
        let k = (x.floor() as u64).min(MAX_GRID_INDEX);
        let frac = if k == MAX_GRID_INDEX {
            0.0
        } else {
            x - k as f64
        };
        (k, frac)
    }

    /// The gust at grid point `k` (drawing the points up to it).
    fn point(&mut self, k: u64) -> Vector3<f64> {
        let k = k.max(self.first);
        // Bounded: k <= MAX_GRID_INDEX, and each pass draws one point.
        while self.first + (self.window.len() as u64) <= k {
            self.window.push_back(self.process.advance());
        }
        self.window[(k - self.first) as usize]
    }

    /// The gust at time `t` s, m/s, turbulence axes: linear between the
    /// grid points around it.
    pub fn at(&mut self, t: f64) -> Vector3<f64> {
        let (k, frac) = self.locate(t);
        let a = self.point(k);
        if frac == 0.0 {
            return a;
        }
        let b = self.point(k + 1);
        a + (b - a) * frac
    }

    /// The wind at `t`: `mean` plus the gust turned into NED (module docs).
    pub fn wind(&mut self, mean: &MeanWind, t: f64) -> Vector3<f64> {
        let m = mean.at(t);
        m + to_ned(&m, &self.at(t))
    }

    /// Drops the grid points no request from time `t` on needs.
    pub fn forget_before(&mut self, t: f64) {
        let (k, _) = self.locate(t);
        while self.first < k && self.window.len() > 1 {
            self.window.pop_front();
            self.first += 1;
        }
    }
}

/// A gust (u, v, w) along the turbulence axes of the mean wind `mean`,
/// in NED: u along its horizontal direction (north where it has none),
/// v to the right of it, w down.
pub fn to_ned(mean: &Vector3<f64>, gust: &Vector3<f64>) -> Vector3<f64> {
    let horizontal = mean.x.hypot(mean.y);
    let (c, s) = if horizontal > 0.0 {
        (mean.x / horizontal, mean.y / horizontal)
    } else {
        (1.0, 0.0)
    };
    Vector3::new(c * gust.x - s * gust.y, s * gust.x + c * gust.y, gust.z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::wind::DrydenParams;

    fn turbulence(seed: u64) -> Turbulence {
        Turbulence {
            params: DrydenParams::low_altitude(2.0, 7.7),
            airspeed: 3.0,
            seed,
        }
    }

    #[test]
    fn the_gust_is_one_function_of_time_whatever_order_it_is_asked_in() {
        // Symptom guarded: a wind drawn afresh at each request would differ
        // between the stages of a step and between runs with other steps.
        let mut a = Gusts::new(&turbulence(7)).unwrap();
        let mut b = Gusts::new(&turbulence(7)).unwrap();
        let times: Vec<f64> = (0..2_000).map(|i| i as f64 * 1.37e-3).collect();
        let forward: Vec<_> = times.iter().map(|&t| a.at(t)).collect();
        // b: coarse first (draws far ahead), then fine, back to front within the window.
        let _ = b.at(3.0);
        for (i, &t) in times.iter().enumerate().rev() {
            assert_eq!(b.at(t), forward[i], "t = {t}");
        }
        // Continuous: grid points agree with the interpolation's ends.
        let g = a.grid_step();
        let (left, right) = (a.at(5.0 * g), a.at(5.0 * g + 1e-9 * g));
        assert!((left - right).norm() < 1e-6, "{left} {right}");
        let mut c = Gusts::new(&turbulence(8)).unwrap();
        assert_ne!(c.at(0.5), forward[365]);
    }

    #[test]
    fn forgetting_keeps_the_window_small_and_the_values_the_same() {
        let mut a = Gusts::new(&turbulence(3)).unwrap();
        let mut b = Gusts::new(&turbulence(3)).unwrap();
        for i in 0..20_000 {
            let t = i as f64 * 1e-3;
            let value = a.at(t);
            a.forget_before(t);
            assert!(a.window.len() < 4 + (1e-3 / a.grid_step()) as usize);
            assert_eq!(value, b.at(t));
        }
    }

    #[test]
    fn the_grid_points_are_the_dryden_process_at_the_grid_step() {
        // So the process the run sees at the grid points is the one whose
        // variance, correlation and spectrum `wind_tests.rs` checks (at
        // that step), not a resampled one.
        let t = turbulence(21);
        let mut gusts = Gusts::new(&t).unwrap();
        let g = gusts.grid_step();
        let mut process = Dryden::new(&t.params, t.airspeed, g, t.seed).unwrap();
        assert_eq!(gusts.at(0.0), process.gust());
        for k in 1..500u32 {
            assert_eq!(gusts.point(u64::from(k)), process.advance(), "k = {k}");
            let near = gusts.at(f64::from(k) * g);
            assert!((near - gusts.point(u64::from(k))).norm() < 1e-12, "k = {k}");
        }
        // The grid: a twentieth of the shortest time constant L_w / V.
        let expected = t.params.scale_lengths[2] / t.airspeed / GRID_POINTS_PER_TIME_CONSTANT;
        assert!((g - expected).abs() < 1e-15, "{g} {expected}");
    }

    #[test]
    fn the_axes_follow_the_mean_wind() {
        let g = Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(to_ned(&Vector3::zeros(), &g), g);
        // Wind from the west blowing east: u east, v south.
        let east = to_ned(&Vector3::new(0.0, 5.0, 1.0), &g);
        assert_eq!(east, Vector3::new(-2.0, 1.0, 3.0));
    }
}
