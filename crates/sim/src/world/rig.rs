//! A rig: vehicles and loads that cables join, stepped as one system on
//! one step grid (see [`super::members::grid`]), sampled into the world's
//! [`WorldSample`]. Its stepping and events are in `rig_step.rs`, what
//! drives its bodies (rotors, environment) in `drive.rs`.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector3;

pub(super) use super::drive::Drive;
use super::members::{RigMembers, check_rig};
use super::run::WorldStats;
use super::stages::{Bodies, Link, Point, Scratch};
use super::watch::StepWatch;
use super::{CableSample, LoadSample, WorldSample, WorldSpec};
use crate::cable::{Cable, Phase, elastic_tension};
use crate::control::{Flight, StepForcing};
use crate::dynamics::{Model, Wrench};
use crate::environment::hooks::HeldSpeeds;
use crate::environment::surroundings::Surroundings;
use crate::grid::GridClock;
use crate::rotors::RotorLayout;
use crate::run::{Invariants, RunStats, SimError};
use crate::state::{Sample, State};

/// Relative band around a cable's length within which a state counts as
/// at the length (an initial state, a cable just gone slack).
pub(super) const AT_LENGTH: f64 = super::LENGTH_TOLERANCE;

/// A rig in progress.
#[derive(Debug, Clone)]
pub(super) struct Rig {
    /// World indices of its vehicles, loads and cables.
    pub vehicle_index: Vec<usize>,
    pub load_index: Vec<usize>,
    pub cable_index: Vec<usize>,
    pub models: Vec<Model>,
    pub load_masses: Vec<f64>,
    pub links: Vec<Link>,
    pub gravity: Vector3<f64>,
    pub drive: Drive,
    invariants: Vec<Option<Invariants>>,
    pub stats: Vec<RunStats>,
    pub world: WorldStats,
    /// The bodies now, and a trial integration.
    pub now: Bodies,
    pub trial: Bodies,
    pub scratch: Scratch,
    clock: GridClock,
    pub step: f64,
    sample_count: u64,
    next_index: u64,
    /// Events located in the step in progress.
    pub step_events: usize,
    /// Offset of `now` into the step of the drive's forcings, s.
    pub now_offset: f64,
    stop: Option<&'static AtomicBool>,
    stopped: bool,
}

impl Rig {
    /// The rig of `members` in `spec`, or why it cannot be stepped.
    pub fn new(spec: &WorldSpec, members: &RigMembers) -> Result<Rig, SimError> {
        check_rig(spec, members)?;
        let (steps_per_sample, step, per_update) = spec.rig_grid(members)?;
        let local_load = |j: usize| members.loads.iter().position(|&l| l == j).unwrap_or(0);
        let local_vehicle = |i: usize| members.vehicles.iter().position(|&v| v == i).unwrap_or(0);
        let now = Bodies {
            vehicles: members
                .vehicles
                .iter()
                .map(|&v| spec.vehicles[v].initial)
                .collect(),
            loads: members
                .loads
                .iter()
                .map(|&l| Point {
                    position: spec.loads[l].position,
                    velocity: spec.loads[l].velocity,
                })
                .collect(),
        };
        let links: Vec<Link> = members
            .cables
            .iter()
            .map(|&c| {
                let cable = &spec.cables[c];
                let (vehicle, load) = (local_vehicle(cable.vehicle), local_load(cable.load));
                let (phase, armed) = initial_phase(&now, vehicle, load, cable.length, cable.law);
                Link {
                    vehicle,
                    load,
                    length: cable.length,
                    law: cable.law,
                    phase,
                    armed,
                }
            })
            .collect();
        let load_masses: Vec<f64> = members.loads.iter().map(|&l| spec.loads[l].mass).collect();
        // The controller's estimate of the cables' pull for its first
        // update, at t = 0: an elastic cable's own tension; a taut
        // inextensible one's share of its load's weight (each load shared
        // equally among its taut cables); a slack one nothing.
        let g = Vector3::new(0.0, 0.0, spec.gravity);
        let pull = |i: usize| -> Vector3<f64> {
            let taut_on = |j: usize| links.iter().filter(|l| l.load == j && l.held()).count();
            let mut force = Vector3::zeros();
            for link in links.iter().filter(|l| l.vehicle == i) {
                let (v, p) = (&now.vehicles[i], &now.loads[link.load]);
                let (r, w) = (p.position - v.position, p.velocity - v.velocity);
                let q = r / r.norm();
                force += match link.law {
                    Cable::Elastic { stiffness, damping } => {
                        let delta = r.norm() - link.length;
                        q * elastic_tension(stiffness, damping, delta, q.dot(&w))
                    }
                    Cable::Inextensible if link.held() => {
                        g * (load_masses[link.load] / taut_on(link.load) as f64)
                    }
                    Cable::Inextensible => Vector3::zeros(),
                };
            }
            force
        };
        // A load feels the environment of the first vehicle of the rig,
        // in its order, that a cable joins it to and that has one.
        let load_hosts = (0..members.loads.len())
            .map(|j| {
                links
                    .iter()
                    .filter(|l| l.load == j)
                    .map(|l| l.vehicle)
                    .filter(|&i| !spec.run(members.vehicles[i]).environment.is_off())
                    .min()
            })
            .collect();
        let mut drive = Drive {
            layouts: Vec::new(),
            rotors: Vec::new(),
            flights: Vec::new(),
            forcings: Vec::new(),
            open: Vec::new(),
            surroundings: Vec::new(),
            load_hosts,
            t0: 0.0,
        };
        let (mut models, mut invariants) = (Vec::new(), Vec::new());
        for (i, &v) in members.vehicles.iter().enumerate() {
            let run = &spec.run(v);
            let model = Model::new(run.params);
            let layout = RotorLayout::of(&run.params);
            let mut forcing = StepForcing::Held;
            let flight = match &run.controller {
                None => None,
                Some(c) => {
                    let (initial, weight) = (&run.initial, pull(i));
                    let mut flight =
                        Flight::carrying(c, &run.params, initial, step, per_update[i], weight)?;
                    forcing = flight.begin_step(0, initial, 0.0, 0.0);
                    Some(flight)
                }
            };
            let rpm = run.rotors.rpm_at(0.0);
            let wrench = Wrench::from_rotors(&run.params, &layout, &rpm);
            drive.open.push(HeldSpeeds { rpm, wrench });
            let surroundings = if run.environment.is_off() {
                None
            } else {
                Some(Surroundings::new(&run.environment, &run.params)?)
            };
            drive.surroundings.push(surroundings);
            drive.layouts.push(layout);
            drive.rotors.push(run.rotors.clone());
            drive.flights.push(flight);
            drive.forcings.push(forcing);
            invariants.push(Invariants::of(run, &model));
            models.push(model);
        }
        let stats = invariants
            .iter()
            .map(|inv| RunStats {
                energy_drift: inv.map(|_| 0.0),
                momentum_drift: inv.map(|_| 0.0),
                ..RunStats::default()
            })
            .collect();
        Ok(Rig {
            vehicle_index: members.vehicles.clone(),
            load_index: members.loads.clone(),
            cable_index: members.cables.clone(),
            gravity: Vector3::new(0.0, 0.0, spec.gravity),
            scratch: Scratch::new(&now),
            trial: now.clone(),
            now,
            models,
            load_masses,
            links,
            drive,
            invariants,
            stats,
            world: WorldStats::default(),
            clock: GridClock {
                fps: f64::from(spec.timing.fps),
                steps_per_sample,
                step,
            },
            step,
            sample_count: spec.sample_count(),
            next_index: 0,
            step_events: 0,
            now_offset: 0.0,
            stop: None,
            stopped: false,
        })
    }

    /// Let `flag` stop the rig, as [`crate::Simulation::with_stop`].
    pub fn with_stop(mut self, flag: &'static AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    fn stop_requested(&mut self) -> bool {
        if self.stop.is_some_and(|flag| flag.load(Ordering::Relaxed)) {
            self.stopped = true;
            for s in &mut self.stats {
                s.stopped = true;
            }
        }
        self.stopped
    }

    /// Each vehicle's figures, in the rig's order.
    pub fn vehicle_stats(&self, i: usize) -> RunStats {
        RunStats {
            control: self.drive.flights[i].as_ref().map(Flight::stats),
            ..self.stats[i]
        }
    }

    /// Advance to the next output time and write the rig's bodies and
    /// cables into `out`, telling `watch` every step before the sample's
    /// own (`watch.rs`; `()` tells nothing); `None` at the end or once
    /// stopped.
    pub fn advance_watched<W: StepWatch + ?Sized>(
        &mut self,
        out: &mut WorldSample,
        watch: &mut W,
    ) -> Option<Result<(), SimError>> {
        if self.next_index >= self.sample_count || self.stop_requested() {
            return None;
        }
        let k = self.next_index;
        let t = self.clock.time(k);
        if k > 0 {
            for step in self.clock.interval(k) {
                if step.check_stop && self.stop_requested() {
                    return None;
                }
                self.grid_step(step.n, step.t0, step.t1);
                if watch.watching() && !step.last {
                    self.tell_step(step.n + 1, step.t1, watch);
                }
            }
        }
        self.next_index += 1;
        let finite = self.now.vehicles.iter().all(State::is_finite)
            && self
                .now
                .loads
                .iter()
                .flat_map(|p| p.position.iter().chain(p.velocity.iter()))
                .all(|x| x.is_finite());
        if !finite {
            return Some(Err(SimError::NonFinite { t }));
        }
        self.write(k, t, out);
        Some(Ok(()))
    }

    /// The sample at index `k`, time `t`, into `out`, and the figures.
    fn write(&mut self, k: u64, t: f64, out: &mut WorldSample) {
        let n = k * self.clock.steps_per_sample;
        self.drive.open_at(&self.models, t);
        self.drive.efficiency_at(t);
        self.feed_cable_forces(n);
        for (i, state) in self.now.vehicles.iter().enumerate() {
            let stats = &mut self.stats[i];
            stats.simulated_time = t;
            stats.max_orthogonality_error = stats
                .max_orthogonality_error
                .max(state.orthogonality_error());
            if let Some(inv) = self.invariants[i] {
                let (energy, momentum) = inv.drift(&self.models[i], state);
                stats.energy_drift = stats.energy_drift.map(|o| o.max(energy));
                stats.momentum_drift = stats.momentum_drift.map(|o| o.max(momentum));
            }
            let environment = self.drive.surroundings[i].as_mut().map(|s| {
                let sample = s.sample(t, state);
                s.committed(t);
                sample
            });
            let (rotor_rpm, command, control) = match &mut self.drive.flights[i] {
                Some(flight) => {
                    let (rpm, command, control) = flight.sample(n, t, state);
                    self.drive.forcings[i] = flight.begin_step(n, state, t, 0.0);
                    (rpm, command, Some(control))
                }
                None => (self.drive.open[i].rpm, self.drive.open[i].wrench, None),
            };
            out.vehicles[self.vehicle_index[i]] = Sample {
                index: k,
                t,
                state: *state,
                rotor_rpm,
                command,
                control,
                environment,
            };
        }
        self.now_offset = 0.0;
        self.drive.t0 = t;
        // The tensions at the sample, under the wrenches in force from t.
        let tensions = self.tensions_now();
        for (c, link) in self.links.iter().enumerate() {
            let (v, l) = (&self.now.vehicles[link.vehicle], &self.now.loads[link.load]);
            let distance = (l.position - v.position).norm();
            let taut = super::watch::taut(link, distance);
            if link.held() {
                let error = (distance - link.length).abs();
                self.world.max_length_error = self.world.max_length_error.max(error);
            }
            if taut && matches!(link.law, Cable::Elastic { .. }) {
                self.world.max_stretch = self.world.max_stretch.max(distance - link.length);
            }
            out.cables[self.cable_index[c]] = CableSample {
                tension: if taut { tensions[c].max(0.0) } else { 0.0 },
                taut,
            };
        }
        for (j, p) in self.now.loads.iter().enumerate() {
            out.loads[self.load_index[j]] = LoadSample {
                position: p.position,
                velocity: p.velocity,
            };
        }
    }
}

/// An inextensible cable's phase and arming at t = 0: at its length (to
/// [`AT_LENGTH`]) and neither closing nor separating (to 1e-9 of the
/// relative speed, plus 1e-12 m/s), taut; at its length and separating,
/// slack and armed (the jerk comes at once); at its length and closing,
/// slack, not armed (it goes inside); shorter, slack and armed. An
/// elastic cable: `Taut` where stretched (its tension is its law's; the
/// phase marks the side of the kink the step is on).
fn initial_phase(
    now: &Bodies,
    vehicle: usize,
    load: usize,
    length: f64,
    law: Cable,
) -> (Phase, bool) {
    let (v, l) = (&now.vehicles[vehicle], &now.loads[load]);
    let (r, w) = (l.position - v.position, l.velocity - v.velocity);
    let distance = r.norm();
    if law != Cable::Inextensible {
        let stretched = distance > length;
        return (if stretched { Phase::Taut } else { Phase::Slack }, false);
    }
    if distance < length * (1.0 - AT_LENGTH) {
        return (Phase::Slack, true);
    }
    let rate = r.dot(&w) / distance;
    let tolerance = 1e-9 * w.norm() + 1e-12;
    if rate > tolerance {
        (Phase::Slack, true)
    } else if rate < -tolerance {
        (Phase::Slack, false)
    } else {
        (Phase::Taut, false)
    }
}
