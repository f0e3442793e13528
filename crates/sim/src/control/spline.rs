//! A smooth path through timed knots, for waypoints and user-given samples:
//! one seventh-order polynomial per leg, per axis and for yaw, C3 at the
//! joints, evaluated exactly with its derivatives up to snap.
//!
//! Each leg `[t_i, t_i+1]` is the degree-7 Hermite interpolant of position,
//! velocity, acceleration and jerk given at its two ends (eight conditions,
//! eight coefficients). The derivatives at a knot are shared by the two legs
//! that meet there, so position, velocity, acceleration and jerk are
//! continuous (C3); snap jumps at a knot (the ends included: the held
//! knot before the first has snap 0, the first leg leaves with some). The derivatives at the knots
//! are chosen, not optimised: this is **not** a minimum-snap trajectory.
//!
//! - End knots: at rest, `v = a = j = 0`.
//! - Interior knot `i`: velocity and acceleration of the quadratic through
//!   knots `i-1`, `i`, `i+1` (the three-point formulas on non-uniform
//!   times, exact for a quadratic): with `h1 = t_i - t_i-1`,
//!   `h2 = t_i+1 - t_i`, `d1 = (p_i - p_i-1)/h1`, `d2 = (p_i+1 - p_i)/h2`,
//!   `v_i = (h2 d1 + h1 d2)/(h1 + h2)`, `a_i = 2 (d2 - d1)/(h1 + h2)`; jerk 0.
//!
//! So knots taken from a polynomial of degree two or less in time give that
//! polynomial exactly on every leg between two interior knots (the Hermite
//! interpolant is unique); the end legs start and stop at rest instead.
//!
//! Yaw is splined as given, with no wrapping: a user writes continuous yaw
//! values (3.0 then 3.3, not 3.0 then -2.98), or the drone turns the long
//! way round.
//!
//! Before the first knot the first is held ([`Flat::hold`]); after the last,
//! the last. A sample finds its leg by binary search over the knot times.

use nalgebra::Vector3;

use super::geometric::Flat;

/// The most knots a spline takes (a bound on input-sized work and memory:
/// about 260 bytes per leg).
pub const MAX_KNOTS: usize = 10_000;

/// One knot: where the path is at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Knot {
    /// Time, s.
    pub t: f64,
    /// Position, m, inertial NED.
    pub position: Vector3<f64>,
    /// Heading, rad, from north towards east (continuous from knot to knot:
    /// not wrapped).
    pub yaw: f64,
}

/// Why knots do not make a spline. `index` counts from 0 in the slice given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// Fewer than two knots.
    #[error("a spline needs at least 2 knots, got {0}")]
    TooFew(usize),
    /// More than [`MAX_KNOTS`].
    #[error("a spline takes at most {MAX_KNOTS} knots, got {0}")]
    TooMany(usize),
    /// A knot's time is not after the one before it.
    #[error("knot {index}: time {t} s is not after the previous knot's {previous} s")]
    NotIncreasing {
        /// The knot, from 0.
        index: usize,
        /// Its time, s.
        t: f64,
        /// The previous knot's time, s.
        previous: f64,
    },
    /// A knot holds a NaN or an infinity.
    #[error("knot {index}: {field} is not a finite number")]
    NotFinite {
        /// The knot, from 0.
        index: usize,
        /// `"t"`, `"position"` or `"yaw"`.
        field: &'static str,
    },
    /// The leg from knot `index` is so short, or its step so large, that its
    /// derivatives overflow.
    #[error(
        "knot {index}: the leg to the next knot is too short for its change in position or yaw"
    )]
    Overflow {
        /// The knot the leg starts at, from 0.
        index: usize,
    },
}

/// Channels splined: north, east, down, yaw.
const CHANNELS: usize = 4;

/// One leg: for each channel the coefficients `c_k` of
/// `p(s) = sum c_k s^k`, `s = (t - t_i)/h` in `[0, 1]`.
#[derive(Debug, Clone, PartialEq)]
struct Leg {
    /// `1/h`, 1/s.
    inv_h: f64,
    coefficients: [[f64; 8]; CHANNELS],
}

/// A C3 path through knots (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    knots: Vec<Knot>,
    /// `legs[i]` joins `knots[i]` to `knots[i + 1]`.
    legs: Vec<Leg>,
}

impl Spline {
    /// The spline through `knots`, which must number 2 to [`MAX_KNOTS`],
    /// be finite and have strictly increasing times.
    pub fn through(knots: &[Knot]) -> Result<Spline, SplineError> {
        if knots.len() < 2 {
            return Err(SplineError::TooFew(knots.len()));
        }
        if knots.len() > MAX_KNOTS {
            return Err(SplineError::TooMany(knots.len()));
        }
        for (index, knot) in knots.iter().enumerate() {
            let field = if !knot.t.is_finite() {
                Some("t")
            } else if !knot.position.iter().all(|x| x.is_finite()) {
                Some("position")
            } else if !knot.yaw.is_finite() {
                Some("yaw")
            } else {
                None
            };
            if let Some(field) = field {
                return Err(SplineError::NotFinite { index, field });
            }
            if index > 0 && knot.t <= knots[index - 1].t {
                return Err(SplineError::NotIncreasing {
                    index,
                    t: knot.t,
                    previous: knots[index - 1].t,
                });
            }
        }
        let values = |k: &Knot| [k.position.x, k.position.y, k.position.z, k.yaw];
        // Velocity and acceleration per knot and channel (jerk is 0 at every knot).
        let mut slopes = vec![[[0.0; 2]; CHANNELS]; knots.len()];
        for i in 1..knots.len() - 1 {
            let (before, here, after) = (knots[i - 1], knots[i], knots[i + 1]);
            let (h1, h2) = (here.t - before.t, after.t - here.t);
            let (p0, p1, p2) = (values(&before), values(&here), values(&after));
            for c in 0..CHANNELS {
                let d1 = (p1[c] - p0[c]) / h1;
                let d2 = (p2[c] - p1[c]) / h2;
                slopes[i][c] = [(h2 * d1 + h1 * d2) / (h1 + h2), 2.0 * (d2 - d1) / (h1 + h2)];
            }
        }
        let mut legs = Vec::with_capacity(knots.len() - 1);
        for i in 0..knots.len() - 1 {
            let h = knots[i + 1].t - knots[i].t;
            let (p0, p1) = (values(&knots[i]), values(&knots[i + 1]));
            let mut coefficients = [[0.0; 8]; CHANNELS];
            for c in 0..CHANNELS {
                let [v0, a0] = slopes[i][c];
                let [v1, a1] = slopes[i + 1][c];
                coefficients[c] = hermite7(
                    [p0[c], h * v0, h * h * a0, 0.0],
                    [p1[c], h * v1, h * h * a1, 0.0],
                );
            }
            let leg = Leg {
                inv_h: 1.0 / h,
                coefficients,
            };
            let finite = leg.inv_h.powi(4).is_finite()
                && leg.coefficients.iter().flatten().all(|x| x.is_finite());
            if !finite {
                return Err(SplineError::Overflow { index: i });
            }
            legs.push(leg);
        }
        Ok(Spline {
            knots: knots.to_vec(),
            legs,
        })
    }

    /// The knots it was built through.
    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    /// Its time span: the first and last knot times, s.
    pub fn span(&self) -> (f64, f64) {
        (self.knots[0].t, self.knots[self.knots.len() - 1].t)
    }

    /// The path and its derivatives up to snap at time `t`, s (the first
    /// knot held before it, the last after it; a NaN time holds the first).
    pub fn at(&self, t: f64) -> Flat {
        // Knots at or before t: leg `after - 1` holds t.
        let after = self.knots.partition_point(|k| k.t <= t);
        if after == 0 || after == self.knots.len() {
            let knot = if after == 0 {
                self.knots[0]
            } else {
                self.knots[self.knots.len() - 1]
            };
            return Flat::hold(knot.position, knot.yaw);
        }
        let i = after - 1;
        let leg = &self.legs[i];
        leg.flat((t - self.knots[i].t) * leg.inv_h)
    }
}

impl Leg {
    /// Channel `c`'s derivatives 0 to 4 with respect to t at `s`.
    fn derivatives(&self, c: usize, s: f64) -> [f64; 5] {
        let coefficients = &self.coefficients[c];
        let mut out = [0.0; 5];
        let mut scale = 1.0;
        for (order, slot) in out.iter_mut().enumerate() {
            // Horner on sum_k c_k k!/(k-order)! s^(k-order).
            let mut sum = 0.0;
            for k in (order..8).rev() {
                sum = sum * s + coefficients[k] * falling(k, order);
            }
            *slot = sum * scale;
            scale *= self.inv_h;
        }
        out
    }

    /// The flat outputs at `s` in `[0, 1]`.
    fn flat(&self, s: f64) -> Flat {
        let [x, y, z, yaw] = [0, 1, 2, 3].map(|c| self.derivatives(c, s));
        let d = |k: usize| Vector3::new(x[k], y[k], z[k]);
        Flat {
            position: d(0),
            velocity: d(1),
            acceleration: d(2),
            jerk: d(3),
            snap: d(4),
            yaw: yaw[0],
            yaw_rate: yaw[1],
            yaw_acceleration: yaw[2],
        }
    }
}

/// `k (k-1) ... (k-order+1)`.
fn falling(k: usize, order: usize) -> f64 {
    ((k + 1 - order)..=k).product::<usize>() as f64
}

/// Coefficients of the degree-7 polynomial on `s` in `[0, 1]` whose value
/// and first three derivatives (with respect to s) are `start` at 0 and
/// `end` at 1.
fn hermite7(start: [f64; 4], end: [f64; 4]) -> [f64; 8] {
    let c0 = start[0];
    let c1 = start[1];
    let c2 = start[2] / 2.0;
    let c3 = start[3] / 6.0;
    // What c4..c7 must supply at s = 1 for each derivative.
    let r0 = end[0] - (c0 + c1 + c2 + c3);
    let r1 = end[1] - (c1 + 2.0 * c2 + 3.0 * c3);
    let r2 = end[2] - (2.0 * c2 + 6.0 * c3);
    let r3 = end[3] - 6.0 * c3;
    // The inverse of [[1,1,1,1],[4,5,6,7],[12,20,30,42],[24,60,120,210]].
    let c4 = 35.0 * r0 - 15.0 * r1 + 2.5 * r2 - r3 / 6.0;
    let c5 = -84.0 * r0 + 39.0 * r1 - 7.0 * r2 + r3 / 2.0;
    let c6 = 70.0 * r0 - 34.0 * r1 + 6.5 * r2 - r3 / 2.0;
    let c7 = -20.0 * r0 + 10.0 * r1 - 2.0 * r2 + r3 / 6.0;
    [c0, c1, c2, c3, c4, c5, c6, c7]
}

#[cfg(test)]
#[path = "spline_tests.rs"]
mod tests;
