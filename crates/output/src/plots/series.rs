//! Time series kept for plotting: streamed in (every integration step),
//! decimated on the fly so that memory stays flat for any run length, with non-finite values counted
//! rather than plotted.

/// Most points a series keeps for plotting: half as many buckets, each
/// keeping its smallest and its largest value. A series with more values
/// is cut into equal buckets of consecutive values (twice as long each
/// time the buckets fill up), so that memory stays flat for any run
/// length, yet a series always has at least a quarter as many buckets
/// (4,000): more than a figure has pixel columns of data up to 4,000 px
/// wide, so that every column draws the whole span of its values and a
/// peak shorter than a pixel (a touchdown's force) is never lost.
pub const MAX_POINTS_PER_SERIES: u64 = 16_000;

/// Buckets kept before they are merged in pairs.
const MAX_BUCKETS: usize = (MAX_POINTS_PER_SERIES / 2) as usize;

/// The smallest and the largest point of a bucket.
type Bucket = ((f64, f64), (f64, f64));

/// Min/max decimation of a stream of `(t, y)` points into at most
/// [`MAX_POINTS_PER_SERIES`], for a stream of any length.
#[derive(Debug, Clone)]
pub struct Decimator {
    bucket_len: u64,
    in_bucket: u64,
    current: Bucket,
    buckets: Vec<Bucket>,
    count: u64,
}

impl Decimator {
    /// A decimator for a stream of about `expected` points (room is made
    /// for as many, up to the limit; more or fewer are fine).
    pub fn new(expected: u64) -> Self {
        let capacity = expected.min(MAX_BUCKETS as u64) as usize;
        Decimator {
            bucket_len: 1,
            in_bucket: 0,
            current: ((0.0, 0.0), (0.0, 0.0)),
            buckets: Vec::with_capacity(capacity),
            count: 0,
        }
    }

    /// Add a point; `t` must not decrease and `y` must be finite.
    pub fn push(&mut self, t: f64, y: f64) {
        let (low, high) = &mut self.current;
        if self.in_bucket == 0 {
            *low = (t, y);
            *high = (t, y);
        } else {
            if y < low.1 {
                *low = (t, y);
            }
            if y > high.1 {
                *high = (t, y);
            }
        }
        self.in_bucket += 1;
        self.count += 1;
        if self.in_bucket == self.bucket_len {
            self.flush();
            if self.buckets.len() == MAX_BUCKETS {
                self.merge_pairs();
            }
        }
    }

    fn flush(&mut self) {
        if self.in_bucket > 0 {
            self.buckets.push(self.current);
            self.in_bucket = 0;
        }
    }

    /// Halve the buckets: each pair becomes one of twice the length.
    fn merge_pairs(&mut self) {
        let merged: Vec<Bucket> = self
            .buckets
            .chunks(2)
            .map(|pair| {
                let (mut low, mut high) = pair[0];
                if let Some(&(l, h)) = pair.get(1) {
                    if l.1 < low.1 {
                        low = l;
                    }
                    if h.1 > high.1 {
                        high = h;
                    }
                }
                (low, high)
            })
            .collect();
        self.buckets.clear();
        self.buckets.extend(merged);
        self.bucket_len *= 2;
    }

    /// Values per bucket: 1 while every value is kept.
    pub fn bucket_len(&self) -> u64 {
        self.bucket_len
    }

    /// Values pushed.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The kept points, in time order.
    pub fn finish(mut self) -> Vec<(f64, f64)> {
        self.flush();
        let mut points = Vec::with_capacity(2 * self.buckets.len());
        for (low, high) in self.buckets {
            let (first, second) = if low.0 <= high.0 {
                (low, high)
            } else {
                (high, low)
            };
            points.push(first);
            if second != first {
                points.push(second);
            }
        }
        points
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

    /// An empty series of about `expected` points for each of `labels`.
    pub fn each(labels: &[&str], expected: u64) -> Vec<Series> {
        labels.iter().map(|l| Series::new(*l, expected)).collect()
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

    /// Values kept per bucket (1 while every value is kept), and values
    /// kept in all.
    pub fn decimation(&self) -> (u64, u64) {
        (self.data.bucket_len(), self.data.count())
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
        let n = 360_000u64;
        let mut d = Decimator::new(n);
        for k in 0..n {
            // A single one-sample spike at k = 12345 and a dip at 30001.
            let y = match k {
                12_345 => 50.0,
                300_001 => -50.0,
                _ => (k as f64 * 0.001).sin(),
            };
            d.push(k as f64, y);
        }
        let points = d.finish();
        assert!(
            points.len() as u64 <= MAX_POINTS_PER_SERIES,
            "{}",
            points.len()
        );
        // At least a quarter of the limit in buckets, whatever the length.
        assert!(
            points.len() as u64 > MAX_POINTS_PER_SERIES / 4,
            "{}",
            points.len()
        );
        assert!(points.contains(&(12_345.0, 50.0)));
        assert!(points.contains(&(300_001.0, -50.0)));
        assert!(points.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn a_stream_longer_than_expected_stays_within_the_limit_and_keeps_a_one_value_peak() {
        // Told 100, given a million: a spike one value wide survives.
        let mut d = Decimator::new(100);
        for k in 0..1_000_000u64 {
            d.push(k as f64, if k == 777_777 { 24.4 } else { 0.0 });
            assert!(d.buckets.len() <= MAX_BUCKETS);
        }
        assert_eq!(d.count(), 1_000_000);
        let points = d.finish();
        assert!(points.len() as u64 <= MAX_POINTS_PER_SERIES);
        assert!(points.contains(&(777_777.0, 24.4)));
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
