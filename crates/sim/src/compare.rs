//! The integrator comparison: the same run with every integrator at the
//! same step, each measured against the exact solution where the scenario
//! has one ([`ExactSolution`]) or else against RKMK4 at a step
//! [`REFERENCE_REFINEMENT`] times smaller.
//!
//! The errors are streamed to a sink as they are computed, so memory stays
//! flat for any run length. Nothing here does I/O.

use std::fmt;
use std::sync::atomic::AtomicBool;

use nalgebra::{Matrix3, Vector3};

use super::exact::ExactSolution;
use super::integrator::Integrator;
use super::run::{RunSpec, Simulation};
use super::so3;

/// How much smaller the reference run's step is than the compared runs',
/// where there is no exact solution. RKMK4's error at `h/16` is about
/// `16^4 = 65536` times smaller than at `h`, so the reference's own error
/// is invisible on the figure's log axis even against RKMK4 at `h`.
pub const REFERENCE_REFINEMENT: u32 = 16;

/// What the errors of one quantity are measured against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// A closed-form solution, named.
    Exact(&'static str),
    /// A run of `integrator` at `step` seconds.
    Fine {
        /// Integrator of the reference run.
        integrator: Integrator,
        /// Its step, s.
        step: f64,
    },
}

impl fmt::Display for Reference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reference::Exact(law) => write!(f, "exact solution ({law})"),
            Reference::Fine { integrator, step } => {
                write!(f, "{integrator} at h/{REFERENCE_REFINEMENT} = {step:.3e} s")
            }
        }
    }
}

/// The errors of one run at one output time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorSample {
    /// Simulated time, s.
    pub t: f64,
    /// Attitude error: the angle of `R_ref^T R`, rad.
    pub attitude: f64,
    /// Position error `|x - x_ref|`, m.
    pub position: f64,
}

/// Summary of one integrator's errors over the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunErrors {
    /// The integrator.
    pub integrator: Integrator,
    /// Largest attitude error, rad.
    pub max_attitude: f64,
    /// Largest position error, m.
    pub max_position: f64,
    /// Errors at the last compared time.
    pub last: Option<ErrorSample>,
    /// Where the run's state became non-finite, the time, s.
    pub ended_at: Option<f64>,
}

/// The outcome of [`compare_integrators`].
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The step every compared run used, s.
    pub step: f64,
    /// What the attitude errors are measured against.
    pub attitude_reference: Reference,
    /// What the position errors are measured against.
    pub position_reference: Reference,
    /// One entry per integrator, in [`Integrator::ALL`] order.
    pub runs: Vec<RunErrors>,
    /// Where the reference run itself became non-finite (and the
    /// comparison stopped), the time, s.
    pub reference_ended_at: Option<f64>,
    /// True when the stop flag ended the comparison early
    /// ([`compare_integrators_until`]).
    pub stopped: bool,
}

impl Comparison {
    /// The entry of `integrator`.
    pub fn run(&self, integrator: Integrator) -> Option<&RunErrors> {
        self.runs.iter().find(|r| r.integrator == integrator)
    }
}

/// Run `spec` with every integrator at `spec.step()` and hand each output
/// sample's errors to `sink`, in time order (all integrators at one time,
/// then the next time).
pub fn compare_integrators(
    spec: &RunSpec,
    sink: impl FnMut(Integrator, &ErrorSample),
) -> Comparison {
    compare_integrators_until(spec, None, sink)
}

/// [`compare_integrators`], ending early (with [`Comparison::stopped`])
/// once `stop` is set: every run reads it as [`Simulation::with_stop`]
/// does, so that a tiny step stays interruptible here too.
pub fn compare_integrators_until(
    spec: &RunSpec,
    stop: Option<&'static AtomicBool>,
    mut sink: impl FnMut(Integrator, &ErrorSample),
) -> Comparison {
    let start = |run_spec: &RunSpec| match stop {
        Some(flag) => Simulation::new(run_spec).with_stop(flag),
        None => Simulation::new(run_spec),
    };
    let exact = ExactSolution::of(spec);
    let step = spec.step();
    let fine_reference = Reference::Fine {
        integrator: Integrator::Rkmk4,
        step: step / f64::from(REFERENCE_REFINEMENT),
    };
    let attitude_reference = exact
        .attitude_law()
        .map_or(fine_reference, Reference::Exact);
    let position_reference = exact
        .position_law()
        .map_or(fine_reference, Reference::Exact);
    let needs_fine = [attitude_reference, position_reference]
        .iter()
        .any(|r| matches!(r, Reference::Fine { .. }));
    let mut fine = needs_fine.then(|| {
        let mut fine_spec = spec.clone();
        fine_spec.integrator = Integrator::Rkmk4;
        fine_spec.dt = step / f64::from(REFERENCE_REFINEMENT);
        start(&fine_spec)
    });

    let mut runs: Vec<(Simulation, RunErrors)> = Integrator::ALL
        .iter()
        .map(|&integrator| {
            let mut run_spec = spec.clone();
            run_spec.integrator = integrator;
            run_spec.dt = step;
            let errors = RunErrors {
                integrator,
                max_attitude: 0.0,
                max_position: 0.0,
                last: None,
                ended_at: None,
            };
            (start(&run_spec), errors)
        })
        .collect();

    let mut reference_ended_at = None;
    for _ in 0..spec.sample_count() {
        if runs.iter().any(|(s, _)| s.stats().stopped) {
            break;
        }
        let fine_state = match fine.as_mut().map(Iterator::next) {
            None => None,
            Some(Some(Ok(sample))) => Some(sample.state),
            Some(Some(Err(error))) => {
                reference_ended_at = Some(error.time());
                break;
            }
            Some(None) => break,
        };
        for (simulation, errors) in &mut runs {
            if errors.ended_at.is_some() {
                continue;
            }
            let sample = match simulation.next() {
                Some(Ok(sample)) => sample,
                Some(Err(error)) => {
                    errors.ended_at = Some(error.time());
                    continue;
                }
                None => continue,
            };
            let t = sample.t;
            let reference_rotation: Option<Matrix3<f64>> =
                exact.rotation(t).or_else(|| fine_state.map(|s| s.rotation));
            let reference_position: Option<Vector3<f64>> =
                exact.position(t).or_else(|| fine_state.map(|s| s.position));
            let (Some(r_ref), Some(x_ref)) = (reference_rotation, reference_position) else {
                continue;
            };
            let e = ErrorSample {
                t,
                attitude: so3::angle(&(r_ref.transpose() * sample.state.rotation)),
                position: (sample.state.position - x_ref).norm(),
            };
            // NaN never wins a max; the sink sees it and reports it.
            errors.max_attitude = errors.max_attitude.max(e.attitude);
            errors.max_position = errors.max_position.max(e.position);
            errors.last = Some(e);
            sink(errors.integrator, &e);
        }
    }
    // A run that saw the flag says so; one that finished first does not.
    let stopped = runs.iter().any(|(s, _)| s.stats().stopped)
        || fine.as_ref().is_some_and(|s| s.stats().stopped);
    Comparison {
        step,
        attitude_reference,
        position_reference,
        runs: runs.into_iter().map(|(_, e)| e).collect(),
        reference_ended_at,
        stopped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Wrench;
    use crate::rotors::{RotorCommand, RotorLayout};
    use crate::test_specs;

    #[test]
    fn lie_euler_yaw_error_is_a_h_t_over_2_and_rkmk4_is_exact() {
        // physics.md: under a constant yaw acceleration a, lie-euler's yaw
        // error after time t is exactly a h t / 2.
        let spec = test_specs::yaw();
        let mut samples = 0;
        let c = compare_integrators(&spec, |_, _| samples += 1);
        assert_eq!(samples, 3 * spec.sample_count());
        assert_eq!(
            c.attitude_reference,
            Reference::Exact("spin about body e3 under constant torque")
        );
        let RotorCommand::Constant(rpm) = spec.rotors else {
            panic!()
        };
        let layout = RotorLayout::of(&spec.params);
        let a = Wrench::from_rotors(&spec.params, &layout, &rpm).torque.z / spec.params.inertia[2];
        let lie = c.run(Integrator::LieEuler).unwrap().last.unwrap();
        let expected = a * c.step * lie.t / 2.0;
        assert!(
            (lie.attitude - expected).abs() < 1e-3 * expected,
            "{} vs {expected}",
            lie.attitude
        );
        let rk = c.run(Integrator::Rkmk4).unwrap();
        assert!(rk.max_attitude < 1e-12, "{}", rk.max_attitude);
        assert!(rk.max_position < 1e-12, "{}", rk.max_position);
    }

    #[test]
    fn spin_is_measured_against_a_fine_rkmk4_run() {
        let mut spec = test_specs::spin();
        spec.duration = 1.0;
        let c = compare_integrators(&spec, |_, e| assert!(e.attitude.is_finite()));
        assert!(matches!(c.attitude_reference, Reference::Fine { .. }));
        assert_eq!(c.position_reference, Reference::Exact("free fall"));
        let rk = c.run(Integrator::Rkmk4).unwrap().max_attitude;
        let lgvi = c.run(Integrator::Lgvi).unwrap().max_attitude;
        let lie = c.run(Integrator::LieEuler).unwrap().max_attitude;
        assert!(
            rk < lgvi && lgvi < lie,
            "rkmk4 {rk}, lgvi {lgvi}, lie-euler {lie}"
        );
        assert!(rk > 0.0, "a fine reference differs from rkmk4 at h");
    }

    #[test]
    fn a_comparison_at_a_tiny_step_stops_promptly_when_the_flag_is_set() {
        // Symptom guarded: the comparison's four runs (one at h/16) ran on
        // after Ctrl-C at a tiny dt, as the main run did. At dt = 1e-7 s the
        // reference takes 1.6e8 steps a sample, 8 s or more: without the
        // check this fails rather than hangs.
        use std::sync::atomic::Ordering;
        use std::time::{Duration, Instant};
        static STOP: AtomicBool = AtomicBool::new(false);
        let mut spec = test_specs::spin();
        (spec.dt, spec.fps, spec.duration) = (1e-7, 1, 1.0);
        let setter = std::thread::spawn(|| {
            std::thread::sleep(Duration::from_millis(50));
            STOP.store(true, Ordering::Relaxed);
        });
        let start = Instant::now();
        let c = compare_integrators_until(&spec, Some(&STOP), |_, _| {});
        let waited = start.elapsed();
        setter.join().unwrap();
        assert!(waited < Duration::from_secs(2), "took {waited:?}");
        assert!(c.stopped);
        // Without the flag set, a comparison is not stopped.
        static NEVER: AtomicBool = AtomicBool::new(false);
        let mut short = test_specs::yaw();
        short.duration = 0.1;
        assert!(!compare_integrators_until(&short, Some(&NEVER), |_, _| {}).stopped);
    }
}
