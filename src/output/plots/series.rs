//! Time series kept for plotting: streamed in, decimated on the fly so that
//! memory stays flat for any run length, with non-finite values counted
//! rather than plotted.

/// Most points a series keeps for plotting. A run with more samples is cut
/// into equal buckets of consecutive samples, and each bucket keeps its
/// smallest and its largest value (in time order), so that peaks and
/// spikes survive: a 10-minute run at 60 fps (36,000 samples) becomes
/// 2,000 buckets of 18.
pub const MAX_POINTS_PER_SERIES: u64 = 4000;

/// Min/max decimation of a stream of `(t, y)` points into at most
/// [`MAX_POINTS_PER_SERIES`].
#[derive(Debug, Clone)]
pub struct Decimator {
    bucket_len: u64,
    in_bucket: u64,
    low: (f64, f64),
    high: (f64, f64),
    points: Vec<(f64, f64)>,
}

impl Decimator {
    /// A decimator for a stream of about `expected` points: all are kept
    /// when there are at most [`MAX_POINTS_PER_SERIES`].
    pub fn new(expected: u64) -> Self {
        let bucket_len = if expected <= MAX_POINTS_PER_SERIES {
            1
        } else {
            expected.div_ceil(MAX_POINTS_PER_SERIES / 2)
        };
        let capacity = expected.min(MAX_POINTS_PER_SERIES) as usize;
        Decimator {
            bucket_len,
            in_bucket: 0,
            low: (0.0, 0.0),
            high: (0.0, 0.0),
            points: Vec::with_capacity(capacity),
        }
    }

    /// Add a point; `t` must not decrease and `y` must be finite.
    pub fn push(&mut self, t: f64, y: f64) {
        if self.in_bucket == 0 {
            self.low = (t, y);
            self.high = (t, y);
        } else {
            if y < self.low.1 {
                self.low = (t, y);
            }
            if y > self.high.1 {
                self.high = (t, y);
            }
        }
        self.in_bucket += 1;
        if self.in_bucket == self.bucket_len {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.in_bucket == 0 {
            return;
        }
        let (first, second) = if self.low.0 <= self.high.0 {
            (self.low, self.high)
        } else {
            (self.high, self.low)
        };
        self.points.push(first);
        if second != first {
            self.points.push(second);
        }
        self.in_bucket = 0;
    }

    /// The kept points, in time order.
    pub fn finish(mut self) -> Vec<(f64, f64)> {
        self.flush();
        self.points
    }
}

/// One plotted quantity: its legend label, its kept points, and what was
/// dropped for not being a finite number.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label, with symbol and frame where they help.
    pub label: String,
    data: Decimator,
    dropped: u64,
    first_dropped: Option<f64>,
}

impl Series {
    /// An empty series of about `expected` points.
    pub fn new(label: impl Into<String>, expected: u64) -> Self {
        Series {
            label: label.into(),
            data: Decimator::new(expected),
            dropped: 0,
            first_dropped: None,
        }
    }

    /// Add the value `y` at time `t`; a non-finite `y` is counted, not kept.
    pub fn push(&mut self, t: f64, y: f64) {
        if y.is_finite() {
            self.data.push(t, y);
        } else {
            self.dropped += 1;
            self.first_dropped.get_or_insert(t);
        }
    }

    /// How many values were dropped, and the time of the first, s.
    pub fn dropped(&self) -> Option<(u64, f64)> {
        self.first_dropped.map(|t| (self.dropped, t))
    }

    /// The kept points, in time order.
    pub fn finish(self) -> (String, Vec<(f64, f64)>) {
        (self.label, self.data.finish())
    }
}

/// Phase unwrapping: an angle in (-pi, pi] made continuous by adding whole
/// turns wherever it jumps by more than half a turn between samples.
#[derive(Debug, Clone, Copy, Default)]
pub struct Unwrap {
    last: Option<(f64, f64)>,
}

impl Unwrap {
    /// The continuous angle for the next wrapped one, rad.
    pub fn next(&mut self, wrapped: f64) -> f64 {
        if !wrapped.is_finite() {
            return wrapped;
        }
        let unwrapped = match self.last {
            None => wrapped,
            Some((last_wrapped, last_unwrapped)) => {
                let turn = std::f64::consts::TAU;
                let step = wrapped - last_wrapped;
                last_unwrapped + step - turn * (step / turn).round()
            }
        };
        self.last = Some((wrapped, unwrapped));
        unwrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_are_kept_whole() {
        let mut d = Decimator::new(100);
        for k in 0..100 {
            d.push(k as f64, (k * k) as f64);
        }
        let points = d.finish();
        assert_eq!(points.len(), 100);
        assert_eq!(points[99], (99.0, 9801.0));
    }

    #[test]
    fn long_series_keep_their_extremes_in_order_within_the_limit() {
        let n = 36_000u64;
        let mut d = Decimator::new(n);
        for k in 0..n {
            // A single one-sample spike at k = 12345 and a dip at 30001.
            let y = match k {
                12_345 => 50.0,
                30_001 => -50.0,
                _ => (k as f64 * 0.01).sin(),
            };
            d.push(k as f64, y);
        }
        let points = d.finish();
        assert!(
            points.len() as u64 <= MAX_POINTS_PER_SERIES,
            "{}",
            points.len()
        );
        assert!(points.len() > 3000, "{}", points.len());
        assert!(points.contains(&(12_345.0, 50.0)));
        assert!(points.contains(&(30_001.0, -50.0)));
        assert!(points.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn non_finite_values_are_counted_with_the_first_time() {
        let mut s = Series::new("x", 10);
        s.push(0.0, 1.0);
        s.push(0.5, f64::NAN);
        s.push(1.0, f64::INFINITY);
        s.push(1.5, 2.0);
        assert_eq!(s.dropped(), Some((2, 0.5)));
        assert_eq!(s.finish().1, vec![(0.0, 1.0), (1.5, 2.0)]);
    }

    #[test]
    fn unwrap_removes_the_jump_at_plus_minus_pi() {
        let mut u = Unwrap::default();
        let wrapped = [3.0, 3.1, -3.1, -3.0, 3.1];
        let got: Vec<f64> = wrapped.iter().map(|&a| u.next(a)).collect();
        let turn = std::f64::consts::TAU;
        let expected = [3.0, 3.1, turn - 3.1, turn - 3.0, 3.1];
        for (g, e) in got.iter().zip(expected) {
            assert!((g - e).abs() < 1e-12, "{got:?}");
        }
    }
}
