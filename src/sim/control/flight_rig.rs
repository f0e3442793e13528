//! A rig's stepping of a closed-loop flight (issue 11): the world runs
//! one integrator over all the bodies of a rig, so it asks each vehicle's
//! flight for its wrench stage by stage instead of handing the flight the
//! integrator ([`Flight::step`]). Same updates, same wrench at each offset;
//! the cables' pull on the vehicle, measured by the rig before each update,
//! is fed forward.

use nalgebra::Vector3;

use super::{Flight, Timing};
use crate::sim::dynamics::Wrench;
use crate::sim::state::State;

/// Where one step of a rig's vehicle gets its wrench: see
/// [`Flight::begin_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepForcing {
    /// A sampled loop with instant motors: the held command's wrench.
    Held(Wrench),
    /// A sampled loop with lagging motors, `elapsed` s after the update.
    Lagged { elapsed: f64 },
    /// The continuous law, from the step's start time `t0`, with the
    /// stages counted for the saturation figures.
    Live {
        t0: f64,
        stages: u32,
        saturated_stages: [u32; 4],
    },
}

impl Flight {
    /// True where the law at global step index `n` will read the force of
    /// [`Flight::set_external`]: an update is due there, or the law is
    /// continuous (its force then held over the step).
    pub(crate) fn wants_external(&self, n: u64) -> bool {
        match self.timing {
            Timing::Sampled {
                steps_per_update, ..
            } => n == self.next_update.saturating_mul(steps_per_update),
            Timing::Continuous => true,
        }
    }

    /// The cables' force on the vehicle, N, inertial, that the law feeds
    /// forward from its next evaluation on.
    pub(crate) fn set_external(&mut self, force: Vector3<f64>) {
        self.law.external = force;
    }

    /// Start the step of global index `n` from `state` at time `t0` for a
    /// caller that runs its own integrator (a world's rig, whose bodies
    /// share the stages): the update due at `n` is made, and the returned
    /// [`StepForcing`] gives the wrench at any offset into the step through
    /// [`Flight::stage_wrench`]; [`Flight::end_step`] closes the step's
    /// books. The wrench at each offset is that of [`Flight::step`].
    pub(crate) fn begin_step(&mut self, n: u64, state: &State, t0: f64) -> StepForcing {
        self.update_if_due(n, state);
        match self.timing {
            Timing::Sampled { .. } if self.motor.time_constant().is_none() => {
                StepForcing::Held(self.held_wrench)
            }
            Timing::Sampled { .. } => StepForcing::Lagged {
                elapsed: (n - self.last_update_step) as f64 * self.step,
            },
            Timing::Continuous => StepForcing::Live {
                t0,
                stages: 0,
                saturated_stages: [0; 4],
            },
        }
    }

    /// The wrench `offset` s into the step begun by `forcing`, at the
    /// (stage) `state`. A continuous law counts the evaluation in its
    /// figures only where `record` is true (a rig's trial integrations,
    /// made to locate a cable event, are not counted).
    #[inline]
    pub(crate) fn stage_wrench(
        &mut self,
        forcing: &mut StepForcing,
        offset: f64,
        state: &State,
        record: bool,
    ) -> Wrench {
        match forcing {
            StepForcing::Held(wrench) => *wrench,
            StepForcing::Lagged { elapsed } => {
                let rpm =
                    self.motor
                        .advance(&self.rpm_at_update, &self.held.1.rpm, *elapsed + offset);
                self.law.wrench(&rpm)
            }
            StepForcing::Live {
                t0,
                stages,
                saturated_stages,
            } => {
                let (_, mixed) = self.law.evaluate(state, *t0 + offset);
                if record {
                    self.counters.count(&mixed.saturated);
                    *stages += 1;
                    for (count, &hit) in saturated_stages.iter_mut().zip(&mixed.saturated) {
                        *count += u32::from(hit);
                    }
                }
                self.law.wrench(&mixed.rpm)
            }
        }
    }

    /// Close the books of a step of `h` s begun by [`Flight::begin_step`].
    pub(crate) fn end_step(&mut self, forcing: &StepForcing, h: f64) {
        match forcing {
            StepForcing::Held(_) | StepForcing::Lagged { .. } => {
                for i in 0..4 {
                    self.counters.saturated_steps[i] += u64::from(self.held.1.saturated[i]);
                }
            }
            StepForcing::Live {
                stages,
                saturated_stages,
                ..
            } => {
                let stages = (*stages).max(1);
                let time = &mut self.counters.stats.saturated_time;
                for (time, &count) in time.iter_mut().zip(saturated_stages) {
                    *time += f64::from(count) / f64::from(stages) * h;
                }
            }
        }
    }
}
