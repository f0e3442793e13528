//! What a run reports about itself: its figures for the summary, and the
//! invariants its drift is measured against.

use nalgebra::Vector3;

use super::control::ControlStats;
use super::dynamics::Model;
use super::environment::split::Advanced;
use super::run::RunSpec;
use super::state::State;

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
    /// Steps whose implicit solve (LGVI's attitude Newton iteration) ended
    /// without converging: their attitude is not the scheme's. Zero for the
    /// explicit schemes, and for LGVI wherever `h |w|` is moderate.
    pub unconverged_steps: u64,
    /// True when the run ended early because its stop flag was set
    /// ([`Simulation::with_stop`](super::run::Simulation::with_stop)).
    pub stopped: bool,
    /// The controller's figures, where one flies the run.
    pub control: Option<ControlStats>,
    /// Time of the first contact with the ground located (the instant a
    /// contact point first reached it, found by bisection), s.
    pub first_contact: Option<f64>,
    /// Touchdowns located: each time the body, clear of the ground at
    /// the start of a step, reached it inside the step.
    pub touchdowns: u64,
}

impl RunStats {
    /// Counts the pieces of a step through the environment.
    pub(crate) fn add_pieces(&mut self, done: &Advanced) {
        self.steps += done.steps;
        self.unconverged_steps += done.unconverged;
        if let Some(t) = done.contact {
            self.first_contact.get_or_insert(t);
        }
        self.touchdowns += done.touchdowns;
    }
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
