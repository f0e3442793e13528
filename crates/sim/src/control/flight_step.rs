//! How a flight steps: one protocol for a lone drone, a flight through an
//! environment and a vehicle of a world's rig.
//!
//! [`Flight::begin_step`] makes the update due at the step and says where
//! the step's rotor speeds come from ([`StepForcing`]); a
//! [`FlightDrive`] gives them (and their plain wrench) at any offset into
//! the step, to the environment's [`Hooks`] (the `()` hooks where it is
//! off: the plain wrench itself); [`Flight::end_step`] closes the step's
//! books. A lone vehicle hands that to its one-body integrator
//! ([`Flight::step_through`], split where the environment needs it:
//! [`split::advance`]); a rig runs its own integrator over all its bodies
//! and asks each vehicle's drive stage by stage. The controller does not
//! know the environment: it mixes as if every rotor were healthy, out of
//! ground effect, in still air, and the environment scales after it.

use nalgebra::Vector3;

use super::{Books, Flight, Law, Timing};
use crate::dynamics::{Model, Wrench};
use crate::environment::hooks::{Forced, Hooks, RotorDrive, RotorSpeeds};
use crate::environment::split::{self, Advanced, Stepper};
use crate::integrator::Integrator;
use crate::state::State;

/// Where one step (or piece of a step) of a flight gets its rotor speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum StepForcing {
    /// A sampled loop with instant motors: the held command's speeds.
    Held,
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
            } => n == self.books.next_update.saturating_mul(steps_per_update),
            Timing::Continuous => true,
        }
    }

    /// The cables' force on the vehicle, N, inertial, that the law feeds
    /// forward from its next evaluation on.
    pub(crate) fn set_external(&mut self, force: Vector3<f64>) {
        self.lp.external = force;
    }

    /// Start a step (or a piece of one, `lead` s into it) of the grid
    /// step of global index `n`, from `state` at time `t0`: the update due
    /// at `n` is made, and the returned [`StepForcing`] gives the speeds at
    /// any offset through a [`FlightDrive`].
    #[inline]
    pub(crate) fn begin_step(&mut self, n: u64, state: &State, t0: f64, lead: f64) -> StepForcing {
        self.update_if_due(n, state);
        match self.timing {
            Timing::Sampled { .. } if self.motor.time_constant().is_none() => StepForcing::Held,
            Timing::Sampled { .. } => StepForcing::Lagged {
                elapsed: (n - self.books.last_update_step) as f64 * self.step + lead,
            },
            Timing::Continuous => StepForcing::Live {
                t0,
                stages: 0,
                saturated_stages: [0; 4],
            },
        }
    }

    /// The rotor speeds `offset` s into the step begun by `forcing`, at the
    /// (stage) `state`. A continuous law counts the evaluation in its
    /// figures only where `record` is true (trial integrations made to
    /// locate an event are not counted).
    #[inline]
    fn stage_rpm(
        &mut self,
        forcing: &mut StepForcing,
        offset: f64,
        state: &State,
        record: bool,
    ) -> [f64; 4] {
        let b = &self.books;
        match forcing {
            StepForcing::Held => b.held.1.rpm,
            StepForcing::Lagged { elapsed } => {
                self.motor
                    .advance(&b.rpm_at_update, &b.held.1.rpm, *elapsed + offset)
            }
            StepForcing::Live {
                t0,
                stages,
                saturated_stages,
            } => {
                let (_, mixed) = self.lp.evaluate(state, *t0 + offset);
                if record {
                    self.books.counters.count(&mixed.saturated);
                    *stages += 1;
                    for (count, &hit) in saturated_stages.iter_mut().zip(&mixed.saturated) {
                        *count += u32::from(hit);
                    }
                }
                mixed.rpm
            }
        }
    }

    /// Close the books of a step (or piece) of `h` s begun by
    /// [`Flight::begin_step`]; a held command's steps are counted once
    /// per grid step, on its `first_piece`.
    #[inline]
    pub(crate) fn end_step(&mut self, forcing: &StepForcing, h: f64, first_piece: bool) {
        let counters = &mut self.books.counters;
        match forcing {
            StepForcing::Held | StepForcing::Lagged { .. } => {
                if first_piece {
                    for i in 0..4 {
                        counters.saturated_steps[i] += u64::from(self.books.held.1.saturated[i]);
                    }
                }
            }
            StepForcing::Live {
                stages,
                saturated_stages,
                ..
            } => {
                let stages = (*stages).max(1);
                let time = &mut counters.stats.saturated_time;
                for (time, &count) in time.iter_mut().zip(saturated_stages) {
                    *time += f64::from(count) / f64::from(stages) * h;
                }
            }
        }
    }

    /// The grid step of global index `n` from `t0` to `t1` through the
    /// environment `hooks`, in place, split where it needs it
    /// ([`split::advance`]).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn step_through<H: Hooks>(
        &mut self,
        integrator: Integrator,
        model: &Model,
        hooks: &mut H,
        state: &mut State,
        t0: f64,
        t1: f64,
        n: u64,
    ) -> Advanced {
        let mut stepper = FlightStepper {
            flight: self,
            integrator,
            model,
            n,
        };
        split::advance(hooks, &mut stepper, state, t0, t1)
    }
}

/// A flight's rotors over one step begun by [`Flight::begin_step`].
pub(crate) struct FlightDrive<'a> {
    /// The flight.
    pub flight: &'a mut Flight,
    /// Its forcing for the step.
    pub forcing: &'a mut StepForcing,
    /// Count a continuous law's evaluations in its figures.
    pub record: bool,
}

impl RotorSpeeds for FlightDrive<'_> {
    #[inline]
    fn rpm_at(&mut self, offset: f64, state: &State) -> [f64; 4] {
        self.flight
            .stage_rpm(self.forcing, offset, state, self.record)
    }

    fn depends_on_state(&self) -> bool {
        matches!(self.forcing, StepForcing::Live { .. })
    }
}

impl RotorDrive for FlightDrive<'_> {
    #[inline]
    fn wrench_at(&mut self, offset: f64, state: &State) -> Wrench {
        match self.forcing {
            StepForcing::Held => self.flight.books.held_wrench,
            _ => {
                let rpm = self.rpm_at(offset, state);
                self.flight.lp.wrench(&rpm)
            }
        }
    }
}

/// A flight stepping the grid step of global index `n` with a one-body
/// integrator.
struct FlightStepper<'a> {
    flight: &'a mut Flight,
    integrator: Integrator,
    model: &'a Model,
    n: u64,
}

impl<H: Hooks> Stepper<H> for FlightStepper<'_> {
    /// The flight's books and the law's own memory.
    type Mark = (Books, Law);

    #[inline]
    fn step(&mut self, hooks: &mut H, state: &State, t: f64, lead: f64, h: f64) -> (State, bool) {
        let mut forcing = self.flight.begin_step(self.n, state, t, lead);
        let rotors = FlightDrive {
            flight: self.flight,
            forcing: &mut forcing,
            record: true,
        };
        let mut forced = Forced {
            hooks,
            rotors,
            t0: t,
        };
        let result = self
            .integrator
            .step_forced(self.model, state, &mut forced, h);
        self.flight.end_step(&forcing, h, lead == 0.0);
        result
    }

    fn mark(&self) -> (Books, Law) {
        (self.flight.books.clone(), self.flight.lp.law.clone())
    }

    fn restore(&mut self, (books, law): (Books, Law)) {
        self.flight.books = books;
        self.flight.lp.law = law;
    }
}
