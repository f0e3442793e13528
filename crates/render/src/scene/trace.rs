//! The centre-of-mass trace: its points, kept in bounded memory however
//! long the run.

use nalgebra::Vector3;

/// One point of the centre-of-mass trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Simulated time, s.
    pub t: f64,
    /// Centre of mass, NED, m.
    pub position: Vector3<f64>,
}

/// The centre-of-mass path so far, in bounded memory: at most `capacity`
/// points. Points are kept every `stride` samples; when the buffer fills,
/// every second point is dropped (the newest is always kept) and the
/// stride doubles, so the path stays evenly sampled in time over the whole
/// run and memory stays flat however long the run is. The newest sample
/// is always appended as the end point, so the trace reaches the vehicle.
#[derive(Debug, Clone)]
pub struct Trace {
    points: Vec<TracePoint>,
    capacity: usize,
    stride: u64,
    pushed: u64,
    latest: Option<TracePoint>,
}

impl Trace {
    /// Points kept by default: smooth at 1280x720 for any run length.
    pub const DEFAULT_CAPACITY: usize = 2048;
    /// Most points any trace keeps, whatever it is asked for (and the
    /// most of a [`SceneContent`](super::SceneContent)'s trace drawn).
    pub const MAX_CAPACITY: usize = 1 << 16;

    /// An empty trace holding at most `capacity` points (4 to
    /// [`Trace::MAX_CAPACITY`]).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.clamp(4, Self::MAX_CAPACITY);
        Trace {
            points: Vec::with_capacity(capacity),
            capacity,
            stride: 1,
            pushed: 0,
            latest: None,
        }
    }

    /// Add the next sample.
    pub fn push(&mut self, point: TracePoint) {
        if self.pushed.is_multiple_of(self.stride) {
            if self.points.len() == self.capacity {
                let mut i = 0;
                self.points.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
            if self.pushed.is_multiple_of(self.stride) {
                self.points.push(point);
            }
        }
        self.latest = Some(point);
        self.pushed += 1;
    }

    /// The kept points, oldest first, ending at the newest sample.
    pub fn points(&self) -> Vec<TracePoint> {
        let mut out = self.points.clone();
        if let Some(latest) = self.latest
            && out.last() != Some(&latest)
        {
            out.push(latest);
        }
        out
    }

    /// Points kept in memory, not counting the newest sample.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True before the first push.
    pub fn is_empty(&self) -> bool {
        self.latest.is_none()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trace_memory_is_bounded_and_reaches_the_newest_sample() {
        let mut trace = Trace::new(64);
        for k in 0..100_000u64 {
            let t = k as f64 / 60.0;
            trace.push(TracePoint {
                t,
                position: Vector3::new(t, 0.0, 0.0),
            });
            assert!(trace.len() <= 64);
        }
        let points = trace.points();
        assert_eq!(points.first().map(|p| p.t), Some(0.0));
        assert_eq!(points.last().map(|p| p.t), Some(99_999.0 / 60.0));
        assert!(points.windows(2).all(|w| w[1].t > w[0].t));
        assert!(points.len() >= 32);
    }
}
