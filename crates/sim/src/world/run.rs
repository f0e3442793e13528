//! Stepping a world, one output interval at a time: each vehicle in no
//! cable by its own [`Simulation`] (so bit for bit as if it flew alone),
//! each rig ([`super::RigMembers`]) as one system (`rig.rs`), all in lock
//! step.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::rig::Rig;
use super::watch::{FirstVehicle, StepWatch};
use super::{CableSample, LoadSample, WorldSample, WorldSpec};
use crate::run::{RunStats, SimError, Simulation, StepObserver};
use crate::state::Sample;

/// What a world's cables did, over all its rigs (all zero for a world
/// without cables).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WorldStats {
    /// Cables that came taut in a slack-to-taut jerk.
    pub jerks: u64,
    /// Cables that went from taut to slack.
    pub slackenings: u64,
    /// Elastic cables going from stretched to not, or back (located, so
    /// that the kink of the law falls between two pieces of a step).
    pub elastic_switches: u64,
    /// Elastic cables going from stretched to not (slack): the summary's
    /// "gone slack" counts these with [`WorldStats::slackenings`].
    pub elastic_slackenings: u64,
    /// Event instants located (each may switch several cables at once).
    pub events: u64,
    /// Energy removed by the jerks, J.
    pub energy_lost: f64,
    /// Steps that met [`crate::cable::MAX_EVENTS_PER_STEP`] events
    /// and finished without looking for more.
    pub capped_steps: u64,
    /// Time of the first event located, s.
    pub first_event: Option<f64>,
    /// Largest `| |r| - L |` of a taut inextensible cable over the
    /// samples, m: the integrator's drift off the constraint.
    pub max_length_error: f64,
    /// Largest stretch `|r| - L` of an elastic cable over the samples, m
    /// (0 where none was stretched).
    pub max_stretch: f64,
}

impl WorldStats {
    fn add(&mut self, other: &WorldStats) {
        self.jerks += other.jerks;
        self.slackenings += other.slackenings;
        self.elastic_switches += other.elastic_switches;
        self.elastic_slackenings += other.elastic_slackenings;
        self.events += other.events;
        self.energy_lost += other.energy_lost;
        self.capped_steps += other.capped_steps;
        self.first_event = match (self.first_event, other.first_event) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self.max_length_error = self.max_length_error.max(other.max_length_error);
        self.max_stretch = self.max_stretch.max(other.max_stretch);
    }
}

/// Where a vehicle of the world is stepped.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Place {
    /// By its own `Simulation`, index into `solos`.
    Solo(usize),
    /// In rig `.0`, as its vehicle `.1`.
    Rig(usize, usize),
}

/// A world run in progress: an iterator of [`WorldSample`]s, the first at
/// t = 0; after an error, or once its stop flag is seen set, it ends.
/// [`WorldSimulation::advance_into`] is the same step without allocating.
#[derive(Debug, Clone)]
pub struct WorldSimulation {
    solos: Vec<(usize, Simulation)>,
    rigs: Vec<Rig>,
    places: Vec<Place>,
    sample_count: u64,
    fps: f64,
    next_index: u64,
    /// An error to yield first (a rig or a controller that cannot start).
    pending: Option<SimError>,
    failed: bool,
    /// The sizes of a sample's vehicles, loads and cables, and a vehicle
    /// sample to fill them with.
    shape: (usize, usize, usize),
    placeholder: Sample,
    /// The iterator's own sample buffer.
    buffer: WorldSample,
    /// A recorded motion yielded in place of the first vehicle's steps.
    replay: Option<Replay>,
}

/// A motion given in advance, which a world yields in place of stepping
/// a vehicle (a replay): the sample at each output time.
pub trait Prescribed: std::fmt::Debug + Send + Sync {
    /// Sample `index` at time `t`, s; `cursor` is the motion's own place,
    /// kept between calls (start it at 0, ask in increasing time).
    fn sample(&self, index: u64, t: f64, cursor: &mut usize) -> Sample;
}

/// A prescribed motion being replayed: where it is, and its figures.
#[derive(Debug, Clone)]
struct Replay {
    motion: Arc<dyn Prescribed>,
    cursor: usize,
    stop: Option<&'static AtomicBool>,
    stats: RunStats,
}

impl WorldSimulation {
    /// Start a world run (the spec is taken as valid, except that a rig
    /// that cannot be stepped, [`WorldSpec::check_rigs`], or a rig
    /// vehicle's controller that cannot fly is yielded as the first item).
    pub fn new(spec: &WorldSpec) -> Self {
        let mut places = vec![Place::Solo(0); spec.vehicles.len()];
        let mut rigs = Vec::new();
        let mut pending = None;
        for members in spec.rigs() {
            match Rig::new(spec, &members) {
                Ok(rig) => {
                    for (local, &v) in members.vehicles.iter().enumerate() {
                        places[v] = Place::Rig(rigs.len(), local);
                    }
                    rigs.push(rig);
                }
                Err(e) => {
                    pending.get_or_insert(e);
                    for &v in &members.vehicles {
                        places[v] = Place::Rig(usize::MAX, 0);
                    }
                }
            }
        }
        let mut solos = Vec::new();
        for (v, place) in places.iter_mut().enumerate() {
            if *place == Place::Solo(0) {
                *place = Place::Solo(solos.len());
                solos.push((v, Simulation::new(&spec.run(v))));
            }
        }
        WorldSimulation {
            solos,
            rigs,
            places,
            sample_count: spec.sample_count(),
            fps: f64::from(spec.timing.fps),
            next_index: 0,
            failed: false,
            shape: (spec.vehicles.len(), spec.loads.len(), spec.cables.len()),
            placeholder: first_sample(spec),
            buffer: WorldSample::empty(),
            pending,
            replay: None,
        }
    }

    /// A run of a one-vehicle world that yields `motion` (at the world's
    /// output times `k / fps`, `k` up to its sample count) in place of
    /// stepping the vehicle: no integration step is taken, and the stats
    /// count none.
    pub fn replay(spec: &WorldSpec, motion: Arc<dyn Prescribed>) -> Self {
        let mut world = WorldSimulation::new(&WorldSpec {
            vehicles: spec.vehicles[..1].to_vec(),
            loads: Vec::new(),
            cables: Vec::new(),
            ..spec.clone()
        });
        world.solos.clear();
        world.replay = Some(Replay {
            motion,
            cursor: 0,
            stop: None,
            stats: RunStats::default(),
        });
        world
    }

    /// Let `flag` stop the run, as [`Simulation::with_stop`].
    pub fn with_stop(mut self, flag: &'static AtomicBool) -> Self {
        self.solos = self
            .solos
            .into_iter()
            .map(|(v, s)| (v, s.with_stop(flag)))
            .collect();
        self.rigs = self.rigs.into_iter().map(|r| r.with_stop(flag)).collect();
        if let Some(replay) = self.replay.as_mut() {
            replay.stop = Some(flag);
        }
        self
    }

    /// Total samples the run yields when it does not fail.
    pub fn sample_count(&self) -> u64 {
        self.sample_count
    }

    /// Integration step of the first vehicle, s (its rig's, if it is in
    /// one; 0 for a replay, which takes no step).
    pub fn step_size(&self) -> f64 {
        if self.replay.is_some() {
            return 0.0;
        }
        match self.places[0] {
            Place::Solo(i) => self.solos[i].1.step_size(),
            Place::Rig(r, _) => self.rigs.get(r).map_or(0.0, |rig| rig.step),
        }
    }

    /// The world's figures: for one vehicle, its own; for several, the
    /// steps summed, the largest errors, and the first vehicle's
    /// invariants and controller.
    pub fn stats(&self) -> RunStats {
        if let Some(replay) = &self.replay {
            return replay.stats;
        }
        let all = self.vehicle_stats();
        let mut total = all[0];
        for s in &all[1..] {
            total.steps += s.steps;
            total.unconverged_steps += s.unconverged_steps;
            total.max_orthogonality_error =
                total.max_orthogonality_error.max(s.max_orthogonality_error);
            total.stopped |= s.stopped;
        }
        total
    }

    /// Each vehicle's own figures, in the order of the spec.
    pub fn vehicle_stats(&self) -> Vec<RunStats> {
        if let Some(replay) = &self.replay {
            return vec![replay.stats];
        }
        self.places
            .iter()
            .map(|place| match *place {
                Place::Solo(i) => self.solos[i].1.stats(),
                Place::Rig(r, local) => self
                    .rigs
                    .get(r)
                    .map_or_else(RunStats::default, |rig| rig.vehicle_stats(local)),
            })
            .collect()
    }

    /// What the cables did so far, over all rigs.
    pub fn world_stats(&self) -> WorldStats {
        let mut total = WorldStats::default();
        for rig in &self.rigs {
            total.add(&rig.world);
        }
        total
    }

    /// Advance to the next output time, writing the sample into `out`
    /// (its buffers resized to the world on the first call, then reused:
    /// no allocation). `None` at the end, after an error, or once stopped.
    pub fn advance_into(&mut self, out: &mut WorldSample) -> Option<Result<(), SimError>> {
        self.advance_observed(out, None, false)
    }

    /// Whether [`WorldSimulation::next_observed`] tells its observer the
    /// first vehicle's steps: where it flies alone (not in a rig) and is
    /// not a replay.
    pub fn observes_first_steps(&self) -> bool {
        self.replay.is_none() && self.solos.first().is_some_and(|(v, _)| *v == 0)
    }

    /// [`Iterator::next`], telling `observe` the first vehicle's state
    /// after every integration step before the sample's own, where
    /// [`WorldSimulation::observes_first_steps`]. The run is the same bit
    /// for bit.
    pub fn next_observed(
        &mut self,
        observe: StepObserver<'_>,
    ) -> Option<Result<WorldSample, SimError>> {
        let mut first = FirstVehicle(observe);
        self.next_with(Some(&mut first), false)
    }

    /// [`Iterator::next`], telling `watch` every integration step before
    /// the sample's own: the first vehicle's state (where it flies alone,
    /// or in a rig) and every cable of a rig. The run is the same bit for
    /// bit.
    pub fn next_watched(
        &mut self,
        watch: &mut dyn StepWatch,
    ) -> Option<Result<WorldSample, SimError>> {
        self.next_with(Some(watch), true)
    }

    fn next_with(
        &mut self,
        watch: Option<&mut dyn StepWatch>,
        rigs: bool,
    ) -> Option<Result<WorldSample, SimError>> {
        let mut out = std::mem::replace(&mut self.buffer, WorldSample::empty());
        let result = self.advance_observed(&mut out, watch, rigs);
        let item = result.map(|r| r.map(|()| out.clone()));
        self.buffer = out;
        item
    }

    /// One output interval; `watch` is told the first vehicle's steps
    /// where it flies alone, and the rigs' (their first vehicle's and
    /// their cables') where `rigs`.
    fn advance_observed(
        &mut self,
        out: &mut WorldSample,
        mut watch: Option<&mut dyn StepWatch>,
        rigs: bool,
    ) -> Option<Result<(), SimError>> {
        if let Some(error) = self.pending.take() {
            self.failed = true;
            return Some(Err(error));
        }
        if self.failed || self.next_index >= self.sample_count {
            return None;
        }
        let (nv, nl, nc) = self.shape;
        out.vehicles.resize(nv, self.placeholder);
        out.loads.resize(nl, LOAD_PLACEHOLDER);
        out.cables.resize(nc, CABLE_PLACEHOLDER);
        if let Some(replay) = self.replay.as_mut() {
            if replay.stop.is_some_and(|flag| flag.load(Ordering::Relaxed)) {
                replay.stats.stopped = true;
                self.failed = true;
                return None;
            }
            let k = self.next_index;
            let t = k as f64 / self.fps;
            let sample = replay.motion.sample(k, t, &mut replay.cursor);
            let stats = &mut replay.stats;
            stats.simulated_time = t;
            stats.max_orthogonality_error = stats
                .max_orthogonality_error
                .max(sample.state.orthogonality_error());
            out.vehicles[0] = sample;
        }
        let first_observed = self.replay.is_none();
        for (v, simulation) in &mut self.solos {
            let next = match watch.as_deref_mut() {
                Some(watch) if *v == 0 && first_observed => {
                    simulation.next_observed(&mut |step| watch.vehicle_step(step))
                }
                _ => simulation.next(),
            };
            match next? {
                Ok(sample) => out.vehicles[*v] = sample,
                Err(e) => {
                    self.failed = true;
                    return Some(Err(e));
                }
            }
        }
        for rig in &mut self.rigs {
            let next = match watch.as_mut() {
                Some(watch) if rigs => rig.advance_watched(out, &mut **watch),
                _ => rig.advance_watched(out, &mut ()),
            };
            if let Err(e) = next? {
                self.failed = true;
                return Some(Err(e));
            }
        }
        let k = self.next_index;
        self.next_index += 1;
        out.index = k;
        out.t = k as f64 / self.fps;
        out.energy_lost = self.rigs.iter().map(|r| r.world.energy_lost).sum();
        Some(Ok(()))
    }
}

const LOAD_PLACEHOLDER: LoadSample = LoadSample {
    position: nalgebra::Vector3::new(0.0, 0.0, 0.0),
    velocity: nalgebra::Vector3::new(0.0, 0.0, 0.0),
};

const CABLE_PLACEHOLDER: CableSample = CableSample {
    tension: 0.0,
    taut: false,
};

/// A placeholder vehicle sample for the buffers (overwritten before use).
fn first_sample(spec: &WorldSpec) -> Sample {
    Sample {
        index: 0,
        t: 0.0,
        state: spec.vehicles[0].initial,
        rotor_rpm: [0.0; 4],
        command: crate::dynamics::Wrench::ZERO,
        control: None,
        environment: None,
    }
}

impl Iterator for WorldSimulation {
    type Item = Result<WorldSample, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        let mut out = std::mem::replace(&mut self.buffer, WorldSample::empty());
        let result = self.advance_into(&mut out);
        let item = result.map(|r| r.map(|()| out.clone()));
        self.buffer = out;
        item
    }
}
