//! The sampled run: steps the integrator and yields a [`Sample`] at every
//! output time `t = k / fps`. Every grid step is one call of the one
//! stepping protocol ([`super::environment::hooks`]): open loop or a
//! flight, through the environment's hooks, `()` where it is off. The
//! spec, its error and the run that reads it are kept together.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector3;

use super::control::{ClosedLoop, ControlRate, ControllerError, Flight};
use super::dynamics::{Model, Wrench};
use super::environment::hooks::{HeldSpeeds, Hooks};
use super::environment::split;
use super::environment::surroundings::Surroundings;
use super::environment::wind::WindError;
use super::integrator::Integrator;
use super::params::VehicleParams;
use super::rotors::{RotorCommand, RotorLayout};
use super::state::{Sample, State, StepSample};
pub use super::stats::{Invariants, RunStats};

use super::grid::{GridClock, gcd, sample_count, whole_steps};

/// What a run needs: the vehicle, its start, its rotors and the timing.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// State at t = 0.
    pub initial: State,
    /// Rotor speeds over the run, open loop (unused where `controller`
    /// flies it).
    pub rotors: RotorCommand,
    /// The closed loop that flies the run, if any.
    pub controller: Option<ClosedLoop>,
    /// Integration scheme.
    pub integrator: Integrator,
    /// Simulated span, s. Samples run from 0 to the last `k / fps` not past it.
    pub duration: f64,
    /// Largest integration step, s. The step used is the largest one that
    /// divides a frame interval `1/fps` into a whole number of steps; with
    /// a controller at r Hz, the largest that divides `1/lcm(fps, r)` so,
    /// putting both samples and updates on its grid.
    pub dt: f64,
    /// Output samples per second of simulated time.
    pub fps: u32,
    /// The ground, the air and the rotors' health; all off by default.
    pub environment: super::environment::Environment,
}

impl RunSpec {
    /// Number of integration steps per output interval (saturating at
    /// `u64::MAX` for a `dt` beyond reason; see [`RunSpec::step_count`]).
    pub fn steps_per_sample(&self) -> u64 {
        self.steps_per_interval() as u64
    }

    /// Steps per output interval as a float: the one rule behind
    /// [`RunSpec::steps_per_sample`] and [`RunSpec::step_count`]. With a
    /// controller at r Hz, `L = lcm(fps, r)` and `n` steps of `1/(L n)` per
    /// `1/L` (the smallest `n` with a step `<= dt`, by the rule of
    /// `whole_steps`): `(L / fps) n` a sample and `(L / r) n` an update.
    fn steps_per_interval(&self) -> f64 {
        match self.update_grid() {
            None => whole_steps(1.0 / f64::from(self.fps), self.dt),
            Some((l, n)) => (l / u64::from(self.fps)) as f64 * n,
        }
    }

    /// `(L, n)` of a controller at r Hz (see [`RunSpec::steps_per_interval`]).
    fn update_grid(&self) -> Option<(u64, f64)> {
        let rate = match self.controller.as_ref()?.rate {
            ControlRate::Hz(r) if r > 0 => u64::from(r),
            _ => return None,
        };
        let fps = u64::from(self.fps).max(1);
        let l = fps / gcd(fps, rate) * rate;
        Some((l, whole_steps(1.0 / l as f64, self.dt)))
    }

    /// Integration steps between two controller updates, where a controller
    /// runs at a rate in Hz: `(L / r) n` (saturating at `u64::MAX`).
    pub fn steps_per_update(&self) -> Option<u64> {
        let (l, n) = self.update_grid()?;
        let ControlRate::Hz(rate) = self.controller.as_ref()?.rate else {
            return None;
        };
        Some(((l / u64::from(rate)) as f64 * n) as u64)
    }

    /// Integration step actually used, s.
    pub fn step(&self) -> f64 {
        1.0 / (f64::from(self.fps) * self.steps_per_sample() as f64)
    }

    /// Number of output samples, counting the one at t = 0. Saturates at
    /// `u64::MAX` for a span beyond reason (validation refuses those).
    pub fn sample_count(&self) -> u64 {
        sample_count(self.duration, self.fps)
    }

    /// Total integration steps of the run, `(sample_count - 1) *
    /// steps_per_sample`, in floating point so that it neither wraps nor
    /// saturates where the integer forms would: exact below 2^53, and
    /// `+inf` only where the count itself is beyond f64 (a subnormal `dt`
    /// such as 1e-320 s, whose steps per 1/60 s interval are ~1.7e318).
    /// A rotor schedule point inside a step splits it, so a scheduled run
    /// may take up to one more step per point.
    pub fn step_count(&self) -> f64 {
        let intervals = (self.duration * f64::from(self.fps) * (1.0 + 1e-12)).floor();
        intervals * self.steps_per_interval()
    }

    /// True when no rotor command ever makes a torque, so that rotational
    /// energy and angular momentum are invariants of the exact motion.
    /// A closed-loop run never is, nor one with any environment on (drag,
    /// contact and failures make torques of their own).
    pub fn is_torque_free(&self) -> bool {
        if self.controller.is_some() || !self.environment.is_off() {
            return false;
        }
        let layout = RotorLayout::of(&self.params);
        let speeds = self.rotors.all_speeds();
        speeds.chunks_exact(4).all(|rpm| {
            let rpm = [rpm[0], rpm[1], rpm[2], rpm[3]];
            Wrench::from_rotors(&self.params, &layout, &rpm).torque == Vector3::zeros()
        })
    }
}

/// A run that went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state stopped being finite numbers.
    #[error(
        "the simulation state became non-finite at t = {t:.6} s (a step too large for the body rate, or rotor speeds too high); try a smaller dt"
    )]
    NonFinite {
        /// Time of the first sample found non-finite, s.
        t: f64,
    },
    /// The run's controller cannot fly its vehicle (yielded as the first
    /// item, before any sample).
    #[error("{0}")]
    Controller(#[from] ControllerError),
    /// A world's rig that cannot be stepped (yielded as the first item).
    #[error("{0}")]
    Rig(#[from] super::world::RigError),
    /// The run's environment cannot be set up: turbulence parameters out
    /// of range (yielded as the first item; scenario readers refuse them).
    #[error("{0}")]
    Environment(#[from] WindError),
}

impl SimError {
    /// Simulated time at which the run failed, s (0 for a controller that
    /// could not start).
    pub fn time(&self) -> f64 {
        match self {
            SimError::NonFinite { t } => *t,
            SimError::Controller(_) | SimError::Rig(_) | SimError::Environment(_) => 0.0,
        }
    }
}

/// Integration steps between two looks at the stop flag inside one sample
/// interval. A step takes ~0.1-0.3 us, so a stop is seen within ~20 ms; a
/// power of two, so that the check is a mask on the step counter.
pub const STOP_CHECK_INTERVAL: u64 = 1 << 16;

/// A run in progress: an iterator of samples. The first item is the
/// sample at t = 0; after an error, or once its stop flag is seen set, it
/// ends.
#[derive(Debug, Clone)]
pub struct Simulation {
    model: Model,
    layout: RotorLayout,
    rotors: RotorCommand,
    integrator: Integrator,
    clock: GridClock,
    sample_count: u64,
    state: State,
    next_index: u64,
    /// The open-loop speeds last held and their wrench (a cache).
    held: HeldSpeeds,
    invariants: Option<Invariants>,
    stats: RunStats,
    /// The closed loop flying the run, if any.
    flight: Option<Flight>,
    /// An error to yield first (a controller that cannot start).
    pending: Option<SimError>,
    failed: bool,
    stop: Option<&'static AtomicBool>,
    /// The environment, where any part of it is on (`None`: the plain rigid-body run).
    surroundings: Option<Box<Surroundings>>,
}

impl Simulation {
    /// Start a run. The spec is taken as valid (scenarios are checked where
    /// they are read), except that a controller that cannot fly the vehicle
    /// (see [`ClosedLoop::mixer`]) is yielded as the first item,
    /// [`SimError::Controller`], not a panic.
    pub fn new(spec: &RunSpec) -> Self {
        let model = Model::new(spec.params);
        let layout = RotorLayout::of(&spec.params);
        let wrench_rpm = spec.rotors.rpm_at(0.0);
        let invariants = Invariants::of(spec, &model);
        let flight = spec.controller.as_ref().map(|closed_loop| {
            let per_update = spec.steps_per_update().unwrap_or(1);
            Flight::new(
                closed_loop,
                &spec.params,
                &spec.initial,
                spec.step(),
                per_update,
            )
        });
        let (flight, mut pending) = match flight {
            None => (None, None),
            Some(Ok(flight)) => (Some(flight), None),
            Some(Err(e)) => (None, Some(SimError::Controller(e))),
        };
        let surroundings = if spec.environment.is_off() {
            None
        } else {
            match Surroundings::new(&spec.environment, &spec.params) {
                Ok(s) => Some(Box::new(s)),
                Err(e) => {
                    pending.get_or_insert(SimError::Environment(e));
                    None
                }
            }
        };
        Simulation {
            flight,
            pending,
            held: HeldSpeeds {
                wrench: Wrench::from_rotors(&spec.params, &layout, &wrench_rpm),
                rpm: wrench_rpm,
            },
            model,
            layout,
            rotors: spec.rotors.clone(),
            integrator: spec.integrator,
            clock: GridClock {
                fps: f64::from(spec.fps),
                steps_per_sample: spec.steps_per_sample(),
                step: spec.step(),
            },
            sample_count: spec.sample_count(),
            state: spec.initial,
            next_index: 0,
            invariants,
            stats: RunStats {
                energy_drift: invariants.map(|_| 0.0),
                momentum_drift: invariants.map(|_| 0.0),
                ..RunStats::default()
            },
            failed: false,
            stop: None,
            surroundings,
        }
    }

    /// Let `flag` stop the run: it is read before each sample and every
    /// [`STOP_CHECK_INTERVAL`] steps within one, and once it is seen set the
    /// iterator ends (`next()` gives `None`, partway through an interval if
    /// need be) and [`RunStats::stopped`] is true.
    pub fn with_stop(mut self, flag: &'static AtomicBool) -> Self {
        self.stop = Some(flag);
        self
    }

    /// True (and noted in the stats) when the stop flag is set.
    fn stop_requested(&mut self) -> bool {
        if self.stop.is_some_and(|flag| flag.load(Ordering::Relaxed)) {
            self.stats.stopped = true;
        }
        self.stats.stopped
    }

    /// Total samples the run yields when it does not fail.
    pub fn sample_count(&self) -> u64 {
        self.sample_count
    }

    /// Integration step in use, s.
    pub fn step_size(&self) -> f64 {
        self.clock.step
    }

    /// Figures so far.
    pub fn stats(&self) -> RunStats {
        RunStats {
            control: self.flight.as_ref().map(Flight::stats),
            ..self.stats
        }
    }

    /// The physical model of the run.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The open-loop wrench at time `t` (of the schedule's speeds there).
    fn wrench_at(&mut self, t: f64) -> Wrench {
        let rpm = self.rotors.rpm_at(t);
        if rpm != self.held.rpm {
            self.held = HeldSpeeds {
                rpm,
                wrench: Wrench::from_rotors(&self.model.params, &self.layout, &rpm),
            };
        }
        self.held.wrench
    }

    /// The grid step of global index `n`, `t0` to `t1`, through the
    /// environment where any part of it is on, else through `()`.
    #[inline]
    fn grid_step(&mut self, t0: f64, t1: f64, n: u64) {
        match self.surroundings.take() {
            None => self.grid_step_in(&mut (), t0, t1, n),
            Some(mut surroundings) => {
                self.grid_step_in(&mut *surroundings, t0, t1, n);
                self.surroundings = Some(surroundings);
            }
        }
    }

    /// [`Simulation::grid_step`] through `hooks`: the flight's step, or
    /// open loop the rotor schedule's pieces ([`split::open_loop`]).
    #[inline]
    fn grid_step_in<H: Hooks>(&mut self, hooks: &mut H, t0: f64, t1: f64, n: u64) {
        let done = match &mut self.flight {
            Some(flight) => flight.step_through(
                self.integrator,
                &self.model,
                hooks,
                &mut self.state,
                t0,
                t1,
                n,
            ),
            None => split::open_loop(
                hooks,
                self.integrator,
                &self.model,
                &self.layout,
                &self.rotors,
                &mut self.held,
                &mut self.state,
                (t0, t1),
            ),
        };
        self.stats.add_pieces(&done);
    }

    fn record(&mut self, t: f64) {
        let s = &self.state;
        self.stats.simulated_time = t;
        self.stats.max_orthogonality_error = self
            .stats
            .max_orthogonality_error
            .max(s.orthogonality_error());
        if let Some(inv) = self.invariants {
            let (energy, momentum) = inv.drift(&self.model, s);
            let drift = |old: Option<f64>, new: f64| old.map(|o| o.max(new));
            self.stats.energy_drift = drift(self.stats.energy_drift, energy);
            self.stats.momentum_drift = drift(self.stats.momentum_drift, momentum);
        }
    }
}

/// What is told of every integration step inside an output interval.
pub type StepObserver<'a> = &'a mut dyn FnMut(&StepSample);

impl Simulation {
    /// [`Iterator::next`], telling `observe` the state after every
    /// integration step before the sample's own (the last step of the
    /// interval is the sample). The run is the same bit for bit.
    pub fn next_observed(&mut self, observe: StepObserver<'_>) -> Option<Result<Sample, SimError>> {
        self.next_sample(Some(observe))
    }

    /// The step of global index `n - 1` that ended at `t`, for an
    /// observer; nothing the run goes on with is changed.
    fn step_sample(&mut self, n: u64, t: f64) -> StepSample {
        let environment = self.surroundings.as_mut().map(|s| s.sample(t, &self.state));
        let (rotor_rpm, command, control) = match &self.flight {
            Some(flight) => {
                let (rpm, command, control) = flight.step_view(n, t, &self.state);
                (rpm, command, Some(control))
            }
            None => {
                let rpm = self.rotors.rpm_at(t);
                let wrench = Wrench::from_rotors(&self.model.params, &self.layout, &rpm);
                (rpm, wrench, None)
            }
        };
        StepSample {
            t,
            state: self.state,
            rotor_rpm,
            command,
            control,
            environment,
        }
    }

    fn next_sample(
        &mut self,
        mut observe: Option<StepObserver<'_>>,
    ) -> Option<Result<Sample, SimError>> {
        if let Some(error) = self.pending.take() {
            self.failed = true;
            return Some(Err(error));
        }
        if self.failed || self.next_index >= self.sample_count || self.stop_requested() {
            return None;
        }
        let k = self.next_index;
        let t = self.clock.time(k);
        if k > 0 {
            for step in self.clock.interval(k) {
                if step.check_stop && self.stop_requested() {
                    return None;
                }
                self.grid_step(step.t0, step.t1, step.n);
                if let Some(observe) = observe.as_mut()
                    && !step.last
                {
                    let sample = self.step_sample(step.n + 1, step.t1);
                    observe(&sample);
                }
            }
        }
        self.next_index += 1;
        if !self.state.is_finite() {
            self.failed = true;
            return Some(Err(SimError::NonFinite { t }));
        }
        self.record(t);
        let environment = self.surroundings.as_mut().map(|s| {
            let sample = s.sample(t, &self.state);
            s.committed(t);
            sample
        });
        let (rotor_rpm, command, control) = match &mut self.flight {
            Some(flight) => {
                let n = k * self.clock.steps_per_sample;
                let (rpm, command, control) = flight.sample(n, t, &self.state);
                (rpm, command, Some(control))
            }
            None => (self.rotors.rpm_at(t), self.wrench_at(t), None),
        };
        Some(Ok(Sample {
            index: k,
            t,
            state: self.state,
            rotor_rpm,
            command,
            control,
            environment,
        }))
    }
}

impl Iterator for Simulation {
    type Item = Result<Sample, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_sample(None)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.sample_count - self.next_index) as usize;
        (0, Some(left))
    }
}

#[cfg(test)]
#[path = "run_tests.rs"]
mod tests;
