//! Stepping a world: every vehicle in lock step, one output interval at a
//! time.

use std::sync::atomic::AtomicBool;

use super::{WorldSample, WorldSpec};
use crate::sim::run::{RunStats, SimError, Simulation};

/// A world run in progress: an iterator of [`WorldSample`]s, the first at
/// t = 0; after an error, or once its stop flag is seen set, it ends.
#[derive(Debug, Clone)]
pub struct WorldSimulation {
    vehicles: Vec<Simulation>,
    failed: bool,
}

impl WorldSimulation {
    /// Start a world run (the spec is taken as valid).
    pub fn new(spec: &WorldSpec) -> Self {
        debug_assert!(
            spec.cables.is_empty() && spec.loads.is_empty(),
            "loads and cables are stepped by the coupled rig (issue 11, in progress)"
        );
        WorldSimulation {
            vehicles: spec
                .vehicles
                .iter()
                .map(|v| Simulation::new(&v.run))
                .collect(),
            failed: false,
        }
    }

    /// Let `flag` stop the run, as [`Simulation::with_stop`].
    pub fn with_stop(mut self, flag: &'static AtomicBool) -> Self {
        self.vehicles = self
            .vehicles
            .into_iter()
            .map(|v| v.with_stop(flag))
            .collect();
        self
    }

    /// Total samples the run yields when it does not fail.
    pub fn sample_count(&self) -> u64 {
        self.vehicles[0].sample_count()
    }

    /// Integration step of the first vehicle, s.
    pub fn step_size(&self) -> f64 {
        self.vehicles[0].step_size()
    }

    /// The world's figures: for one vehicle, its own; for several, the
    /// steps summed, the largest errors, and the first vehicle's
    /// invariants and controller.
    pub fn stats(&self) -> RunStats {
        let mut total = self.vehicles[0].stats();
        for v in &self.vehicles[1..] {
            let s = v.stats();
            total.steps += s.steps;
            total.unconverged_steps += s.unconverged_steps;
            total.max_orthogonality_error =
                total.max_orthogonality_error.max(s.max_orthogonality_error);
            total.stopped |= s.stopped;
        }
        total
    }

    /// Each vehicle's own figures.
    pub fn vehicle_stats(&self) -> Vec<RunStats> {
        self.vehicles.iter().map(Simulation::stats).collect()
    }
}

impl Iterator for WorldSimulation {
    type Item = Result<WorldSample, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed {
            return None;
        }
        let mut samples = Vec::with_capacity(self.vehicles.len());
        for vehicle in &mut self.vehicles {
            match vehicle.next()? {
                Ok(sample) => samples.push(sample),
                Err(e) => {
                    self.failed = true;
                    return Some(Err(e));
                }
            }
        }
        let first = samples[0];
        Some(Ok(WorldSample {
            index: first.index,
            t: first.t,
            vehicles: samples,
            loads: Vec::new(),
            cables: Vec::new(),
        }))
    }
}
