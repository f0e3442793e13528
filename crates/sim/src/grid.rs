//! The arithmetic of the step grid of [`super::run::RunSpec`] and of a
//! world's rigs: whole steps of at most `dt` in an interval, the gcd behind
//! the lcm of the sample and update rates, the span of each step, and the
//! one clock ([`GridClock`]) both walk their output intervals with.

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

/// Number of output samples of `duration` s at `fps`, counting the one at
/// t = 0. Saturates at `u64::MAX` for a span beyond reason (validation
/// refuses those).
pub(crate) fn sample_count(duration: f64, fps: u32) -> u64 {
    ((duration * f64::from(fps) * (1.0 + 1e-12)).floor() as u64).saturating_add(1)
}

/// Greatest common divisor (of positive numbers).
pub(crate) fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// The step grid of a run or a rig: samples at `k / fps`, each output
/// interval cut into `steps_per_sample` steps of `step` s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridClock {
    /// Output samples per second.
    pub fps: f64,
    /// Steps per output interval.
    pub steps_per_sample: u64,
    /// The step, s.
    pub step: f64,
}

/// One step of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridStep {
    /// Global index of the step from t = 0.
    pub n: u64,
    /// Start and end, s.
    pub t0: f64,
    pub t1: f64,
    /// True on every [`crate::run::STOP_CHECK_INTERVAL`]-th step of
    /// an interval: the stop flag is read before it.
    pub check_stop: bool,
    /// The interval's last step (it ends at the sample itself).
    pub last: bool,
}

impl GridClock {
    /// Time of sample `k`, s.
    #[inline]
    pub fn time(&self, k: u64) -> f64 {
        k as f64 / self.fps
    }

    /// The steps of the output interval that ends at sample `k >= 1`.
    #[inline]
    pub fn interval(&self, k: u64) -> impl Iterator<Item = GridStep> + use<> {
        use crate::run::STOP_CHECK_INTERVAL;
        let (t_prev, t) = (self.time(k - 1), self.time(k));
        let (per, h) = (self.steps_per_sample, self.step);
        (0..per).map(move |j| {
            let (t0, t1) = step_span(t_prev, t, j, per, h);
            GridStep {
                n: (k - 1) * per + j,
                t0,
                t1,
                check_stop: j % STOP_CHECK_INTERVAL == STOP_CHECK_INTERVAL - 1,
                last: j + 1 == per,
            }
        })
    }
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
