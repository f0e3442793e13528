//! The state a world's pictures keep from one sample to the next: each
//! body's path so far and when each cable last came taut.

use crate::sim::WorldSample;
use crate::sim::world::WorldSpec;
use crate::{Trace, TracePoint};

/// The paths so far of a world's bodies (vehicles, then loads), as the
/// frame content takes them: one [`Trace`] per body (`Vec<Trace>`, see
/// [`world_traces`]), or one `Trace`, the first vehicle's, for a single
/// drone.
pub trait BodyTraces {
    /// The trace of body `index`, if kept.
    fn body(&self, index: usize) -> Option<&Trace>;

    /// When cable `index` last came taut after being slack, s (`None`:
    /// never, or not kept).
    fn came_taut(&self, _index: usize) -> Option<f64> {
        None
    }
}

impl BodyTraces for Trace {
    fn body(&self, index: usize) -> Option<&Trace> {
        (index == 0).then_some(self)
    }
}

impl BodyTraces for [Trace] {
    fn body(&self, index: usize) -> Option<&Trace> {
        self.get(index)
    }
}

impl BodyTraces for Vec<Trace> {
    fn body(&self, index: usize) -> Option<&Trace> {
        self.get(index)
    }
}

impl BodyTraces for WorldTraces {
    fn body(&self, index: usize) -> Option<&Trace> {
        self.bodies.get(index)
    }

    fn came_taut(&self, index: usize) -> Option<f64> {
        self.came_taut.get(index).copied().flatten()
    }
}

/// What a picture of a world needs from the samples before its own: each
/// body's path so far (vehicles, then loads: [`WorldTraces::bodies`],
/// which it derefs to) and when each cable last came taut after being
/// slack, seen from one sample to the next (the renderer marks that
/// instant: [`CableMark::just_taut`](crate::CableMark::just_taut)).
#[derive(Debug, Clone, Default)]
pub struct WorldTraces {
    /// One trace per body, vehicles then loads.
    pub bodies: Vec<Trace>,
    /// Each cable taut at the last sample pushed.
    taut: Vec<bool>,
    /// When each cable last came taut after a sample with it slack, s.
    came_taut: Vec<Option<f64>>,
}

impl std::ops::Deref for WorldTraces {
    type Target = Vec<Trace>;

    fn deref(&self) -> &Vec<Trace> {
        &self.bodies
    }
}

impl std::ops::DerefMut for WorldTraces {
    fn deref_mut(&mut self) -> &mut Vec<Trace> {
        &mut self.bodies
    }
}

/// Paths that take a world's samples in turn ([`push_world`]).
pub trait PushWorld {
    /// Add `sample`, the one after the last pushed.
    fn push_world(&mut self, sample: &WorldSample);
}

impl PushWorld for [Trace] {
    fn push_world(&mut self, sample: &WorldSample) {
        let vehicles = sample.vehicles.iter().map(|v| v.state.position);
        let positions = vehicles.chain(sample.loads.iter().map(|l| l.position));
        for (trace, position) in self.iter_mut().zip(positions) {
            trace.push(TracePoint {
                t: sample.t,
                position,
            });
        }
    }
}

impl PushWorld for Vec<Trace> {
    fn push_world(&mut self, sample: &WorldSample) {
        self.as_mut_slice().push_world(sample);
    }
}

impl PushWorld for WorldTraces {
    fn push_world(&mut self, sample: &WorldSample) {
        self.bodies.push_world(sample);
        // A cable taut at the first sample was never slack: no instant.
        let first = self.taut.is_empty();
        self.taut.resize(sample.cables.len(), true);
        self.came_taut.resize(sample.cables.len(), None);
        for (c, cable) in sample.cables.iter().enumerate() {
            if cable.taut && !self.taut[c] && !first {
                self.came_taut[c] = Some(sample.t);
            }
            self.taut[c] = cable.taut;
        }
    }
}

/// One empty trace of `capacity` points per body of `world` (vehicles,
/// then loads), and no cable come taut yet.
pub fn world_traces(world: &WorldSpec, capacity: usize) -> WorldTraces {
    let bodies = world.vehicles.len() + world.loads.len();
    WorldTraces {
        bodies: (0..bodies).map(|_| Trace::new(capacity)).collect(),
        ..WorldTraces::default()
    }
}

/// Add `sample` to each body's trace (see [`world_traces`]) and note the
/// cables that came taut since the sample before.
pub fn push_world<T: PushWorld + ?Sized>(traces: &mut T, sample: &WorldSample) {
    traces.push_world(sample);
}
