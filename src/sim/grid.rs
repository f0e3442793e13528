//! The arithmetic of the step grid of [`super::RunSpec`]: whole steps of
//! at most `dt` in an interval, and the lcm of the sample and update rates.

/// Steps of at most `dt` in an interval, as a float.
pub(super) fn whole_steps(interval: f64, dt: f64) -> f64 {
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
pub(super) fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}
