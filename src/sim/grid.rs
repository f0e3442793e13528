//! The arithmetic of the step grid of [`super::run::RunSpec`] and of a
//! world's rigs: whole steps of at most `dt` in an interval, the gcd behind
//! the lcm of the sample and update rates, and the span of each step.

/// Steps of at most `dt` in an interval, as a float.
pub(crate) fn whole_steps(interval: f64, dt: f64) -> f64 {
    let exact = interval / dt;
    // The margin keeps a dt that divides the interval exactly (1 ms at
    // 60 fps does not; 1 ms at 50 fps does) from taking one step more
    // through the roundoff of the division: 1e-9 relative, but never
    // more than half a step, so that above 5e8 steps an interval (dt =
    // 1e-12 s at 1 fps) does not lose steps to it and outrun dt.
    let below = if exact < 5e8 {
        exact * (1.0 - 1e-9)
    } else {
        exact - 0.5
    };
    below.ceil().max(1.0)
}

/// Greatest common divisor (of positive numbers).
pub(crate) fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Start and end, s, of step `j` of the `n` steps of `h` seconds from
/// `t_prev` to `t`: the last one ends exactly at `t`, so that no sample
/// drifts off `k / fps`.
#[inline]
pub(crate) fn step_span(t_prev: f64, t: f64, j: u64, n: u64, h: f64) -> (f64, f64) {
    let t0 = t_prev + j as f64 * h;
    let t1 = if j + 1 == n {
        t
    } else {
        t_prev + (j + 1) as f64 * h
    };
    (t0, t1)
}
