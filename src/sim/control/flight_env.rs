//! A closed-loop flight through an environment (issue 12): the law, its
//! updates and the rotor speeds at each stage are those of
//! [`Flight::step`]; the environment then makes the wrench from those
//! speeds ([`crate::sim::environment::surroundings`]). The controller does
//! not know the environment: it mixes as if every rotor were healthy, out
//! of ground effect, in still air, and the environment scales after it.
//! A step may be split into pieces (at efficiency changes and first
//! contact); `lead` is how far into the run's grid step a piece starts.

use super::{Counters, Flight, Lagged, Live, Timing};
use crate::sim::control::geometric::Command;
use crate::sim::control::mixer::Mixed;
use crate::sim::dynamics::{Model, Wrench};
use crate::sim::environment::split::{self, Advanced, Stepper};
use crate::sim::environment::surroundings::{HeldSpeeds, RotorSpeeds, Surroundings};
use crate::sim::integrator::Integrator;
use crate::sim::state::State;

/// A flight's own state, to take back a trial step.
#[derive(Debug, Clone)]
pub(crate) struct FlightMark {
    held: (Command, Mixed),
    held_wrench: Wrench,
    rpm_at_update: [f64; 4],
    last_update_step: u64,
    next_update: u64,
    counters: Counters,
}

/// A flight stepping the grid step of global index `n` through an
/// environment.
struct FlightStepper<'a> {
    flight: &'a mut Flight,
    integrator: Integrator,
    model: &'a Model,
    n: u64,
}

impl Flight {
    /// [`Flight::step`] through `surroundings`: the grid step of global
    /// index `n` from `t0` to `t1`, split where the environment needs it
    /// ([`split::advance`]).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step_through(
        &mut self,
        integrator: Integrator,
        model: &Model,
        surroundings: &mut Surroundings,
        state: State,
        t0: f64,
        t1: f64,
        n: u64,
    ) -> (State, Advanced) {
        let mut stepper = FlightStepper {
            flight: self,
            integrator,
            model,
            n,
        };
        split::advance(surroundings, &mut stepper, state, t0, t1)
    }
}

impl Stepper for FlightStepper<'_> {
    type Mark = FlightMark;

    fn step(
        &mut self,
        surroundings: &mut Surroundings,
        state: &State,
        t: f64,
        lead: f64,
        h: f64,
    ) -> (State, bool) {
        let (f, n) = (&mut *self.flight, self.n);
        f.update_if_due(n, state);
        let (integrator, model) = (self.integrator, self.model);
        match f.timing {
            Timing::Sampled { .. } => {
                let result = if f.motor.time_constant().is_none() {
                    let mut forcing = surroundings.forcing(HeldSpeeds(f.held.1.rpm), t);
                    integrator.step_forced(model, state, &mut forcing, h)
                } else {
                    let lagged = Lagged {
                        flight: f,
                        elapsed: (n - f.last_update_step) as f64 * f.step + lead,
                    };
                    integrator.step_forced(model, state, &mut surroundings.forcing(lagged, t), h)
                };
                if lead == 0.0 {
                    for i in 0..4 {
                        f.counters.saturated_steps[i] += u64::from(f.held.1.saturated[i]);
                    }
                }
                result
            }
            Timing::Continuous => {
                let mut live = Live {
                    law: &f.law,
                    counters: &mut f.counters,
                    t0: t,
                    stages: 0,
                    saturated_stages: [0; 4],
                };
                let result = integrator.step_forced(
                    model,
                    state,
                    &mut surroundings.forcing(&mut live, t),
                    h,
                );
                let (stages, saturated) = (live.stages.max(1), live.saturated_stages);
                let time = &mut f.counters.stats.saturated_time;
                for (time, &count) in time.iter_mut().zip(&saturated) {
                    *time += f64::from(count) / f64::from(stages) * h;
                }
                result
            }
        }
    }

    fn mark(&self) -> FlightMark {
        let f = &self.flight;
        FlightMark {
            held: f.held,
            held_wrench: f.held_wrench,
            rpm_at_update: f.rpm_at_update,
            last_update_step: f.last_update_step,
            next_update: f.next_update,
            counters: f.counters.clone(),
        }
    }

    fn restore(&mut self, mark: FlightMark) {
        let f = &mut self.flight;
        f.held = mark.held;
        f.held_wrench = mark.held_wrench;
        f.rpm_at_update = mark.rpm_at_update;
        f.last_update_step = mark.last_update_step;
        f.next_update = mark.next_update;
        f.counters = mark.counters;
    }
}

impl RotorSpeeds for Lagged<'_> {
    #[inline]
    fn rpm_at(&mut self, offset: f64, _state: &State) -> [f64; 4] {
        let f = self.flight;
        f.motor
            .advance(&f.rpm_at_update, &f.held.1.rpm, self.elapsed + offset)
    }

    fn depends_on_state(&self) -> bool {
        false
    }
}

impl RotorSpeeds for &mut Live<'_> {
    #[inline]
    fn rpm_at(&mut self, offset: f64, state: &State) -> [f64; 4] {
        (**self).rpm_at(offset, state)
    }

    fn depends_on_state(&self) -> bool {
        true
    }
}

impl Live<'_> {
    /// The law at the stage `state`, `offset` s into the step: its mixed
    /// speeds, counted in the saturation figures.
    #[inline]
    pub(super) fn rpm_at(&mut self, offset: f64, state: &State) -> [f64; 4] {
        let (_, mixed) = self.law.evaluate(state, self.t0 + offset);
        self.counters.count(&mixed.saturated);
        self.stages += 1;
        for i in 0..4 {
            self.saturated_stages[i] += u32::from(mixed.saturated[i]);
        }
        mixed.rpm
    }
}
