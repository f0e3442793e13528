//! The sampled run: steps the integrator and yields a [`Sample`] at every
//! output time `t = k / fps`.

use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::Vector3;

use super::control::ClosedLoop;
use super::dynamics::{Model, Wrench};
use super::integrator::Integrator;
use super::params::VehicleParams;
use super::rotors::{RotorCommand, RotorLayout};
use super::state::{Sample, State};
pub use super::stats::{Invariants, RunStats};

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
    /// divides a frame interval `1/fps` into a whole number of steps.
    pub dt: f64,
    /// Output samples per second of simulated time.
    pub fps: u32,
}

impl RunSpec {
    /// Number of integration steps per output interval (saturating at
    /// `u64::MAX` for a `dt` beyond reason; see [`RunSpec::step_count`]).
    pub fn steps_per_sample(&self) -> u64 {
        self.steps_per_interval() as u64
    }

    /// Steps per output interval as a float: the one rule behind
    /// [`RunSpec::steps_per_sample`] and [`RunSpec::step_count`].
    fn steps_per_interval(&self) -> f64 {
        let exact = (1.0 / f64::from(self.fps)) / self.dt;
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

    /// Integration step actually used, s.
    pub fn step(&self) -> f64 {
        1.0 / (f64::from(self.fps) * self.steps_per_sample() as f64)
    }

    /// Number of output samples, counting the one at t = 0. Saturates at
    /// `u64::MAX` for a span beyond reason (validation refuses those).
    pub fn sample_count(&self) -> u64 {
        ((self.duration * f64::from(self.fps) * (1.0 + 1e-12)).floor() as u64).saturating_add(1)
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
    pub fn is_torque_free(&self) -> bool {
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
    fps: f64,
    steps_per_sample: u64,
    step: f64,
    sample_count: u64,
    state: State,
    next_index: u64,
    /// Rotor speeds of the cached wrench, rpm.
    wrench_rpm: [f64; 4],
    wrench: Wrench,
    invariants: Option<Invariants>,
    stats: RunStats,
    failed: bool,
    stop: Option<&'static AtomicBool>,
}

impl Simulation {
    /// Start a run. The spec is taken as valid (scenarios are checked where
    /// they are read).
    pub fn new(spec: &RunSpec) -> Self {
        let model = Model::new(spec.params);
        let layout = RotorLayout::of(&spec.params);
        let wrench_rpm = spec.rotors.rpm_at(0.0);
        let invariants = Invariants::of(spec, &model);
        Simulation {
            wrench: Wrench::from_rotors(&spec.params, &layout, &wrench_rpm),
            wrench_rpm,
            model,
            layout,
            rotors: spec.rotors.clone(),
            integrator: spec.integrator,
            fps: f64::from(spec.fps),
            steps_per_sample: spec.steps_per_sample(),
            step: spec.step(),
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
        self.step
    }

    /// Figures so far.
    pub fn stats(&self) -> RunStats {
        self.stats
    }

    /// The physical model of the run.
    pub fn model(&self) -> &Model {
        &self.model
    }

    fn wrench_at(&mut self, t: f64) -> Wrench {
        let rpm = self.rotors.rpm_at(t);
        if rpm != self.wrench_rpm {
            self.wrench_rpm = rpm;
            self.wrench = Wrench::from_rotors(&self.model.params, &self.layout, &rpm);
        }
        self.wrench
    }

    /// Integrate from `t0` to `t1`, splitting at rotor schedule changes so
    /// that the wrench is constant over every step.
    fn advance(&mut self, mut t0: f64, t1: f64) {
        while let Some(change) = self.rotors.next_change_after(t0).filter(|&c| c < t1) {
            self.step_once(t0, change - t0);
            t0 = change;
        }
        self.step_once(t0, t1 - t0);
    }

    /// One step of `h` seconds from time `t0`.
    #[inline]
    fn step_once(&mut self, t0: f64, h: f64) {
        let wrench = self.wrench_at(t0);
        let (state, converged) = self
            .integrator
            .step_checked(&self.model, &self.state, &wrench, h);
        self.state = state;
        self.stats.steps += 1;
        self.stats.unconverged_steps += u64::from(!converged);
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

impl Iterator for Simulation {
    type Item = Result<Sample, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.failed || self.next_index >= self.sample_count || self.stop_requested() {
            return None;
        }
        let k = self.next_index;
        let t = k as f64 / self.fps;
        if k > 0 {
            let t_prev = (k - 1) as f64 / self.fps;
            for j in 0..self.steps_per_sample {
                if j % STOP_CHECK_INTERVAL == STOP_CHECK_INTERVAL - 1 && self.stop_requested() {
                    return None;
                }
                let t0 = t_prev + j as f64 * self.step;
                let t1 = if j + 1 == self.steps_per_sample {
                    t
                } else {
                    t_prev + (j + 1) as f64 * self.step
                };
                self.advance(t0, t1);
            }
        }
        self.next_index += 1;
        if !self.state.is_finite() {
            self.failed = true;
            return Some(Err(SimError::NonFinite { t }));
        }
        self.record(t);
        Some(Ok(Sample {
            index: k,
            t,
            state: self.state,
            rotor_rpm: self.rotors.rpm_at(t),
            command: self.wrench_at(t),
            control: None,
        }))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.sample_count - self.next_index) as usize;
        (0, Some(left))
    }
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

    use super::*;

    fn free_spin(dt: f64, fps: u32, duration: f64) -> RunSpec {
        let mut initial = State::at_rest();
        initial.body_rate = Vector3::new(3.0, -2.0, 5.0);
        RunSpec {
            params: VehicleParams::default(),
            initial,
            rotors: RotorCommand::Constant([0.0; 4]),
            integrator: Integrator::Rkmk4,
            duration,
            dt,
            fps,
            controller: None,
        }
    }

    #[test]
    fn a_huge_sample_interval_stops_promptly_when_the_flag_is_set() {
        // Symptom guarded: a tiny dt ran on after Ctrl-C, because the flag
        // was read only between samples. 2e8 steps a sample take 10 s or
        // more (a step is 50-300 ns), so without the check this fails
        // rather than hangs.
        static STOP: AtomicBool = AtomicBool::new(false);
        let spec = free_spin(5e-9, 1, 1.0);
        assert_eq!(spec.steps_per_sample(), 200_000_000);
        let mut sim = Simulation::new(&spec).with_stop(&STOP);
        assert!(matches!(sim.next(), Some(Ok(_))), "sample 0 costs no step");
        let setter = std::thread::spawn(|| {
            std::thread::sleep(Duration::from_millis(50));
            STOP.store(true, Ordering::Relaxed);
        });
        let start = Instant::now();
        assert!(sim.next().is_none(), "a stopped run yields no more samples");
        let waited = start.elapsed();
        setter.join().unwrap();
        // 50 ms, plus at most one check interval (~20 ms) and a busy
        // machine's scheduling: 2 s, against 10 s or more for the interval.
        assert!(waited < Duration::from_secs(2), "took {waited:?}");
        let stats = sim.stats();
        assert!(stats.stopped);
        assert!(stats.steps >= STOP_CHECK_INTERVAL - 1 && stats.steps < spec.steps_per_sample());
        assert!(sim.next().is_none(), "and stays ended");
    }

    #[test]
    fn a_run_without_its_flag_set_is_not_stopped() {
        static NEVER: AtomicBool = AtomicBool::new(false);
        let spec = free_spin(1e-3, 60, 0.5);
        let with = Simulation::new(&spec).with_stop(&NEVER);
        let without = Simulation::new(&spec);
        let (a, b): (Vec<_>, Vec<_>) = (with.collect(), without.collect());
        assert_eq!(a, b, "the flag leaves the run bit for bit unchanged");
        let mut sim = Simulation::new(&spec).with_stop(&NEVER);
        sim.by_ref().for_each(drop);
        assert!(!sim.stats().stopped);
    }

    #[test]
    fn step_count_is_the_steps_a_run_takes() {
        // 60 fps at dt = 1 ms: 17 steps a sample, 60 intervals a second.
        let spec = free_spin(1e-3, 60, 2.0);
        assert_eq!(spec.step_count(), 120.0 * 17.0);
        let mut sim = Simulation::new(&spec);
        sim.by_ref().for_each(drop);
        assert_eq!(sim.stats().steps as f64, spec.step_count());
        assert_eq!(sim.stats().unconverged_steps, 0);
    }

    #[test]
    fn step_count_of_a_subnormal_dt_is_beyond_any_limit_not_wrapped() {
        // Symptom guarded: dt = 1e-320 s ran forever; the count that lets
        // validation refuse it must not wrap, saturate low or be NaN.
        let spec = free_spin(1e-320, 60, 0.2);
        let n = spec.step_count();
        assert!(n > 1e10 && !n.is_nan(), "{n}");
        let spec = free_spin(1e-12, 60, 1e6);
        let n = spec.step_count();
        assert!((n / 1e18 - 1.0).abs() < 1e-6, "{n}");
        // Above 5e8 steps an interval the margin is half a step, not 1e-9
        // of the count (which lost 1,000 steps of 1e12 and outran dt).
        assert_eq!(
            free_spin(1e-12, 1, 1.0).steps_per_sample(),
            1_000_000_000_000
        );
        assert!(free_spin(1e-12, 1, 1.0).step() <= 1e-12);
        // A duration beyond reason saturates the sample count, not wraps it.
        assert_eq!(free_spin(1e-3, 60, 1e300).sample_count(), u64::MAX);
    }
}
