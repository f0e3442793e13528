//! One loop for every pass of a simulation: [`drive`] steps the run, stops
//! at the stop flag, at a failure or when a sink asks, and hands every
//! sample to each [`Sink`] (a writer, a figure, the feed of the renderer,
//! a collection), which never steps the run itself.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crate::sim::run::RunStats;
use crate::sim::world::{CableStep, StepWatch, WorldStats};
use crate::sim::{SimError, StepSample, WorldSample, WorldSimulation};

/// What takes the samples of a run, in order, the first at t = 0.
pub trait Sink {
    /// Take the next sample. `Break` ends the run at it (the sink keeps
    /// why); the sinks after it do not see it.
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()>;

    /// True where the sink wants every integration step between two
    /// samples ([`Sink::step`], [`Sink::cable_step`]), so that an event
    /// shorter than a sample interval is not lost.
    fn watches_steps(&self) -> bool {
        false
    }

    /// The first vehicle's state after an integration step, where
    /// [`Sink::watches_steps`].
    fn step(&mut self, _step: &StepSample) {}

    /// A cable after an integration step, where [`Sink::watches_steps`].
    fn cable_step(&mut self, _step: &CableStep) {}
}

/// A sink that is not there takes nothing.
impl<S: Sink> Sink for Option<S> {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        self.as_mut()
            .map_or(ControlFlow::Continue(()), |sink| sink.sample(sample))
    }

    fn watches_steps(&self) -> bool {
        self.as_ref().is_some_and(S::watches_steps)
    }

    fn step(&mut self, step: &StepSample) {
        if let Some(sink) = self {
            sink.step(step);
        }
    }

    fn cable_step(&mut self, step: &CableStep) {
        if let Some(sink) = self {
            sink.cable_step(step);
        }
    }
}

/// A closure of each sample is a sink.
impl<F: FnMut(&WorldSample) -> ControlFlow<()>> Sink for F {
    fn sample(&mut self, sample: &WorldSample) -> ControlFlow<()> {
        self(sample)
    }
}

/// How a run driven by [`drive`] ended.
#[derive(Debug, Clone, Default)]
pub struct End {
    /// Samples handed to the sinks.
    pub samples: u64,
    /// Set when the state became non-finite (or a rig or controller could
    /// not be stepped); the samples before it were handed over.
    pub failure: Option<SimError>,
    /// Set when the stop flag ended the run early.
    pub interrupted: bool,
    /// Time spent stepping, the step-watching sinks' own time left out.
    pub busy: Duration,
    /// The world's figures ([`WorldSimulation::stats`]).
    pub stats: RunStats,
    /// Each vehicle's own figures, in the world's order.
    pub vehicle_stats: Vec<RunStats>,
    /// The cables' figures, over all rigs.
    pub world_stats: WorldStats,
}

/// Run `simulation` to its end, handing each sample to every sink in
/// order. `stop` set (by a signal or
/// another thread) ends it before the next sample, or inside a long
/// sample interval; a failure ends it at the failing sample, and a sink's
/// `Break` at its sample.
pub fn drive(
    simulation: WorldSimulation,
    sinks: &mut [&mut dyn Sink],
    stop: &'static AtomicBool,
) -> End {
    let mut simulation = simulation.with_stop(stop);
    let watching = sinks.iter().any(|s| s.watches_steps());
    let mut sample = WorldSample::empty();
    let mut end = End::default();
    loop {
        if stop.load(Ordering::Relaxed) {
            end.interrupted = true;
            break;
        }
        let started = Instant::now();
        let mut steps = Steps {
            sinks,
            watched: Duration::ZERO,
        };
        // Told every step, the run is the same bit for bit; untold, it
        // allocates nothing.
        let next = match watching {
            true => simulation
                .next_watched(&mut steps)
                .map(|next| next.map(|s| sample = s)),
            false => simulation.advance_into(&mut sample),
        };
        end.busy += started.elapsed().saturating_sub(steps.watched);
        match next {
            None => break,
            Some(Err(e)) => {
                end.failure = Some(e);
                break;
            }
            Some(Ok(())) => {}
        }
        end.samples += 1;
        if sinks.iter_mut().any(|s| s.sample(&sample).is_break()) {
            break;
        }
    }
    // A stop inside a long sample interval ends the simulation too.
    end.interrupted |= simulation.stats().stopped;
    end.stats = simulation.stats();
    end.vehicle_stats = simulation.vehicle_stats();
    end.world_stats = simulation.world_stats();
    end
}

/// The sinks told every integration step, timed.
struct Steps<'a, 'b> {
    sinks: &'a mut [&'b mut dyn Sink],
    watched: Duration,
}

impl StepWatch for Steps<'_, '_> {
    fn vehicle_step(&mut self, step: &StepSample) {
        let t = Instant::now();
        for sink in self.sinks.iter_mut() {
            sink.step(step);
        }
        self.watched += t.elapsed();
    }

    fn cable_step(&mut self, step: &CableStep) {
        let t = Instant::now();
        for sink in self.sinks.iter_mut() {
            sink.cable_step(step);
        }
        self.watched += t.elapsed();
    }
}
