//! The slack-to-taut event: the instant `|xL - x| = L` inside a step.
//!
//! While slack, both bodies fall freely under gravity and constant forces
//! (the drone's thrust held over the step), so each moves on a parabola and
//! the relative position is a closed-form quadratic in time,
//! `r(t) = r0 + w0 t + a t^2 / 2` with `a = FL/mL - FQ/mQ` (gravity cancels).
//! Then `f(t) = |r(t)|^2 - L^2` is the quartic
//!
//! ```text
//! f(t) = c4 t^4 + c3 t^3 + c2 t^2 + c1 t + c0
//! c4 = |a|^2/4, c3 = w0.a, c2 = |w0|^2 + r0.a, c1 = 2 r0.w0, c0 = |r0|^2 - L^2
//! ```
//!
//! and the event is its first root in `[0, h]`. The roots of `f''` (a
//! quadratic, in closed form) split the step where `f'` is monotone; the
//! roots of `f'` found there by bisection split it where `f` is monotone;
//! the first piece whose end has `f >= 0` brackets the event, bisected to
//! [`EVENT_TOLERANCE`]. So a cable that comes taut and slack again inside
//! one step is not missed, as a test of the step's ends alone would.

use nalgebra::Vector3;

use super::{Forces, PairParams, PairState};

/// The width, s, to which the event's bracket is bisected: the instant
/// returned is at most this much after the true one (and never before it:
/// the cable has reached its length, to roundoff, at the instant returned).
pub const EVENT_TOLERANCE: f64 = 1e-13;

/// Bisection steps at most: `h / 2^n` reaches [`EVENT_TOLERANCE`] in 54
/// steps for any step up to 1000 s; 200 is a bound, not a count.
pub const EVENT_MAX_ITERATIONS: usize = 200;

/// The pair `t` seconds on from `state` with the cable slack: each body
/// exactly on its parabola, `x + v t + a t^2/2`, `a = g e3 + F/m`.
pub fn slack_motion(params: &PairParams, state: &PairState, forces: &Forces, t: f64) -> PairState {
    let g = Vector3::new(0.0, 0.0, params.gravity);
    let drone = g + forces.drone / params.drone_mass;
    let load = g + forces.load / params.load_mass;
    PairState {
        drone_position: state.drone_position + state.drone_velocity * t + drone * (0.5 * t * t),
        drone_velocity: state.drone_velocity + drone * t,
        load_position: state.load_position + state.load_velocity * t + load * (0.5 * t * t),
        load_velocity: state.load_velocity + load * t,
    }
}

/// The first instant in `[0, h]` (seconds after `state`, which is slack)
/// at which the cable reaches its length from inside, or `None` if it
/// stays slack over the whole step. A state at or just past the length
/// (a taut phase's drift of ~1e-11 m) counts as slack when closing (its
/// first re-entry to the length is found) and gives `Some(0.0)` when
/// separating. Found to [`EVENT_TOLERANCE`]; advance
/// the pair to it with [`slack_motion`], then apply [`super::jerk`].
pub fn taut_instant(
    params: &PairParams,
    state: &PairState,
    forces: &Forces,
    h: f64,
) -> Option<f64> {
    let r = state.relative_position();
    let w = state.relative_velocity();
    let a = forces.load / params.load_mass - forces.drone / params.drone_mass;
    let f = [
        r.norm_squared() - params.length * params.length,
        2.0 * r.dot(&w),
        w.norm_squared() + r.dot(&a),
        w.dot(&a),
        0.25 * a.norm_squared(),
    ];
    if h.is_nan() || h <= 0.0 {
        return None;
    }
    if f[0] >= 0.0 && f[1] > 0.0 {
        // At or past the length (a taut phase's drift, or a state built
        // so) and separating: the jerk is due now.
        return Some(0.0);
    }
    let df = [f[1], 2.0 * f[2], 3.0 * f[3], 4.0 * f[4]];
    // Pieces where f' is monotone, split by the roots of f'' (at most 2).
    let (p, q) = quadratic_roots(12.0 * f[4], 6.0 * f[3], 2.0 * f[2]);
    let mut f_ends = [h; 5];
    let mut count = 0;
    let mut lo = 0.0;
    for end in [p, q, Some(h)]
        .into_iter()
        .flatten()
        .filter(|t| *t > 0.0 && *t <= h)
    {
        if let Some(root) = bisect(&df, lo, end) {
            f_ends[count] = root;
            count += 1;
        }
        lo = end;
    }
    f_ends[count] = h;
    // Pieces where f is monotone: the first whose end reaches the length.
    let mut lo = 0.0;
    for &end in &f_ends[..=count] {
        if polynomial(&f, lo) < 0.0 && polynomial(&f, end) >= 0.0 {
            return bisect(&f, lo, end);
        }
        lo = end;
    }
    None
}

/// `sum c[i] t^i` by Horner's rule.
fn polynomial(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ci| acc * t + ci)
}

/// A sign change of the polynomial `c` on `[lo, hi]`, where it is
/// monotone: see [`bracketed_root`].
fn bisect(c: &[f64], lo: f64, hi: f64) -> Option<f64> {
    bracketed_root(|t| polynomial(c, t), lo, hi)
}

/// A root of `f` on `[lo, hi]` where `f(lo)` and `f(hi)` have opposite
/// signs (`None` where they do not), by bisection to a bracket of
/// [`EVENT_TOLERANCE`] (or until the midpoint is no longer inside it):
/// returns the bracket's end where `f` has the sign of `f(hi)`, so at most
/// the tolerance after the root. Where `f` crosses zero more than once in
/// `[lo, hi]` it returns one of the crossings; [`taut_instant`] first
/// splits the step where `f` is monotone, so it gets the first.
pub fn bracketed_root(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> Option<f64> {
    let (f_lo, f_hi) = (f(lo), f(hi));
    if (f_lo < 0.0) == (f_hi < 0.0) {
        return None;
    }
    let rising = f_hi >= 0.0;
    for _ in 0..EVENT_MAX_ITERATIONS {
        let mid = 0.5 * (lo + hi);
        if hi - lo <= EVENT_TOLERANCE || mid <= lo || mid >= hi {
            break;
        }
        if (f(mid) >= 0.0) == rising {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The instant in `[0, h]` at which a taut cable's tension falls to zero
/// (it would have to push: the cable goes slack), given `tension_at(s)`,
/// the tension `s` seconds into the step (the caller integrates from the
/// step's start by `s`: an RK4 step is a smooth function of its length).
/// `None` where the tension is not negative at the step's end or was
/// negative already at its start. One step is assumed short against the
/// swing, so the tension changes sign at most once inside it.
pub fn slack_instant(tension_at: impl Fn(f64) -> f64, h: f64) -> Option<f64> {
    if tension_at(0.0) < 0.0 || tension_at(h) >= 0.0 {
        return None;
    }
    bracketed_root(tension_at, 0.0, h)
}

/// The real roots of `a t^2 + b t + c`, ascending (the stable form
/// `q = -(b + sign(b) sqrt(b^2 - 4ac))/2`, roots `q/a` and `c/q`); a
/// linear one when `a = 0`; none when both vanish or there is no real one.
fn quadratic_roots(a: f64, b: f64, c: f64) -> (Option<f64>, Option<f64>) {
    if a == 0.0 {
        return (if b == 0.0 { None } else { Some(-c / b) }, None);
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return (None, None);
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    if q == 0.0 {
        return (Some(0.0), None);
    }
    let (r1, r2) = (q / a, c / q);
    (Some(r1.min(r2)), Some(r1.max(r2)))
}
