//! The sampled run: steps the integrator and yields a [`Sample`] at every
//! output time `t = k / fps`.

use nalgebra::Vector3;

use super::dynamics::{Model, Wrench};
use super::integrator::Integrator;
use super::params::VehicleParams;
use super::rotors::{RotorCommand, RotorLayout};
use super::state::{Sample, State};

/// What a run needs: the vehicle, its start, its rotors and the timing.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// State at t = 0.
    pub initial: State,
    /// Rotor speeds over the run.
    pub rotors: RotorCommand,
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
    /// Number of integration steps per output interval.
    pub fn steps_per_sample(&self) -> u64 {
        let interval = 1.0 / f64::from(self.fps);
        // The 1e-9 keeps a dt that divides the interval exactly (1 ms at
        // 60 fps does not; 1 ms at 50 fps does) from taking one step more.
        ((interval / self.dt) * (1.0 - 1e-9)).ceil().max(1.0) as u64
    }

    /// Integration step actually used, s.
    pub fn step(&self) -> f64 {
        1.0 / (f64::from(self.fps) * self.steps_per_sample() as f64)
    }

    /// Number of output samples, counting the one at t = 0.
    pub fn sample_count(&self) -> u64 {
        (self.duration * f64::from(self.fps) * (1.0 + 1e-12)).floor() as u64 + 1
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

/// Figures about a run, for the summary.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Integration steps taken.
    pub steps: u64,
    /// Simulated time reached, s.
    pub simulated_time: f64,
    /// Largest `max |R^T R - I|` over the samples.
    pub max_orthogonality_error: f64,
    /// Largest `|E - E0| / E0` of the rotational energy over the samples,
    /// where the run is torque-free and spinning.
    pub energy_drift: Option<f64>,
    /// Largest `|R J w - (R J w)0| / |J w0|` over the samples, where the run
    /// is torque-free and spinning.
    pub momentum_drift: Option<f64>,
}

/// Invariants of a torque-free, spinning run at t = 0, against which the
/// drift figures (summary and plots) are measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Invariants {
    /// Rotational energy `w.Jw/2` at t = 0, J.
    pub energy: f64,
    /// Inertial angular momentum `R J w` at t = 0, kg m^2/s.
    pub momentum: Vector3<f64>,
}

impl Invariants {
    /// The invariants of `spec`, where it is torque-free and spinning
    /// (otherwise relative drift is undefined or meaningless).
    pub fn of(spec: &RunSpec, model: &Model) -> Option<Self> {
        (spec.is_torque_free() && spec.initial.body_rate != Vector3::zeros()).then(|| Invariants {
            energy: model.rotational_energy(&spec.initial),
            momentum: model.angular_momentum(&spec.initial),
        })
    }

    /// Relative drift of `state` from these invariants:
    /// (`|E - E0| / E0`, `|R J w - (R J w)0| / |J w0|`), dimensionless.
    pub fn drift(&self, model: &Model, state: &State) -> (f64, f64) {
        let energy = (model.rotational_energy(state) - self.energy).abs() / self.energy;
        let momentum =
            (model.angular_momentum(state) - self.momentum).norm() / self.momentum.norm();
        (energy, momentum)
    }
}

/// A run in progress: an iterator of samples. The first item is the
/// sample at t = 0; after an error it ends.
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
        }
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
            let wrench = self.wrench_at(t0);
            self.state = self
                .integrator
                .step(&self.model, &self.state, &wrench, change - t0);
            self.stats.steps += 1;
            t0 = change;
        }
        let wrench = self.wrench_at(t0);
        self.state = self
            .integrator
            .step(&self.model, &self.state, &wrench, t1 - t0);
        self.stats.steps += 1;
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
        if self.failed || self.next_index >= self.sample_count {
            return None;
        }
        let k = self.next_index;
        let t = k as f64 / self.fps;
        if k > 0 {
            let t_prev = (k - 1) as f64 / self.fps;
            for j in 0..self.steps_per_sample {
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
        }))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.sample_count - self.next_index) as usize;
        (0, Some(left))
    }
}
