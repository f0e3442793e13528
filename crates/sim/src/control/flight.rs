//! The per-run state of a closed-loop flight: the law, the command in
//! force, the rotor speeds, the saturation counters, and the update rule.
//! How a step uses it (one protocol for a lone drone, a flight through an
//! environment and a rig's vehicle) is in `flight_step.rs`.
//!
//! At a rate of r Hz the law (reference, [`Law::command`], mixer) runs at
//! the global step indices that are multiples of `steps_per_update` (the
//! grid of [`crate::run::RunSpec`] puts `t = k / r` on them), from the
//! state there and the reference at `k as f64 / r`, and its mixed rotor
//! speeds are held until the next update. The rotors follow the held
//! command through [`MotorLag::advance`] from their speeds at the update,
//! so the wrench at any stage offset is that of the speeds there (instant
//! motors: the held speeds, a constant wrench over the step). A continuous
//! law is evaluated at every integrator stage from the stage's own state
//! and time, with instant motors.

use nalgebra::Vector3;

use crate::dynamics::Wrench;
use crate::params::VehicleParams;
use crate::rotors::RotorLayout;
use crate::state::State;

use super::Law;
use super::closed_loop::{ClosedLoop, ControlRate, ControlSample, ControlStats, ControllerError};
use super::geometric::Flat;
use super::law::Actuation;
use super::mixer::{Mixed, Mixer};
use super::motor::MotorLag;
use super::reference::Reference;

#[path = "flight_step.rs"]
mod step;
pub(crate) use step::{FlightDrive, StepForcing};

/// The law, the mixer and the rotor map: what every evaluation needs.
#[derive(Debug, Clone)]
struct Loop {
    params: VehicleParams,
    layout: RotorLayout,
    law: Law,
    mixer: Mixer,
    reference: Reference,
    /// A force on the vehicle other than its thrust and gravity, N,
    /// inertial, held between updates: a world's cables on it, measured
    /// at the update (zero for a lone vehicle).
    external: Vector3<f64>,
}

impl Loop {
    /// The law's command at `state` and time `t`, and its mix.
    #[inline]
    fn evaluate(&mut self, state: &State, t: f64) -> (Wrench, Mixed) {
        let flat = self.reference.at(t);
        self.evaluate_on(state, &flat)
    }

    /// [`Loop::evaluate_on`] on a copy of the law: its memory, if it has
    /// any, is not advanced.
    fn peek_on(&self, state: &State, flat: &Flat) -> (Wrench, Mixed) {
        let mut law = self.law.clone();
        let actuation = law.command(&self.params, state, &self.adjusted(flat));
        self.actuate(actuation)
    }

    /// The law's command at `state` for the reference sample `flat`, and its mix.
    #[inline]
    fn evaluate_on(&mut self, state: &State, flat: &Flat) -> (Wrench, Mixed) {
        let adjusted = self.adjusted(flat);
        let actuation = self.law.command(&self.params, state, &adjusted);
        self.actuate(actuation)
    }

    /// The command and rotor speeds of a law's actuation: a wrench is
    /// mixed; rotor speeds the law chose are taken as they are, and the
    /// command is their wrench.
    #[inline]
    fn actuate(&self, actuation: Actuation) -> (Wrench, Mixed) {
        match actuation {
            Actuation::Wrench(command) => (command, self.mixer.mix(&command)),
            Actuation::Rotors(mixed) => (self.wrench(&mixed.rpm), mixed),
        }
    }

    /// The reference the law flies where an external force `F` acts:
    /// the law's `m xdd_d` becomes `m xdd_d - F`, which is the
    /// reference acceleration less `F / m` (and its model of `ev_dot`
    /// then holds with `F` in the dynamics); `flat` itself where `F` is
    /// zero (a lone vehicle, bit for bit).
    #[inline]
    fn adjusted(&self, flat: &Flat) -> Flat {
        if self.external == Vector3::zeros() {
            return *flat;
        }
        Flat {
            acceleration: flat.acceleration - self.external / self.params.mass,
            ..*flat
        }
    }

    /// The wrench of rotors at `rpm`.
    #[inline]
    fn wrench(&self, rpm: &[f64; 4]) -> Wrench {
        Wrench::from_rotors(&self.params, &self.layout, rpm)
    }
}

/// Saturation bookkeeping shared by both kinds of loop.
#[derive(Debug, Clone, Default)]
struct Counters {
    stats: ControlStats,
    /// Rotor `i` was saturated by the last evaluation.
    was_saturated: [bool; 4],
    /// Steps over which a saturated held command of rotor `i` was in force
    /// (sampled loops; the time is this times the step).
    saturated_steps: [u64; 4],
}

impl Counters {
    fn count(&mut self, saturated: &[bool; 4]) {
        self.stats.updates += 1;
        for (i, &now) in saturated.iter().enumerate() {
            if now {
                self.stats.saturated_updates[i] += 1;
                self.stats.saturation_episodes[i] += u64::from(!self.was_saturated[i]);
            }
        }
        self.was_saturated = *saturated;
    }
}

/// How the loop runs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Timing {
    /// Updates at the global step indices `k * steps_per_update`, at `t = k / rate`.
    Sampled { rate: f64, steps_per_update: u64 },
    /// The law at every stage.
    Continuous,
}

/// What a flight changes as it steps: everything a trial step must be
/// able to take back (with the law's own memory).
#[derive(Debug, Clone)]
pub(crate) struct Books {
    /// The command in force and its mix (sampled loops; for a continuous
    /// law the last one evaluated at a sample).
    held: (Wrench, Mixed),
    /// The wrench of the held speeds (instant motors).
    held_wrench: Wrench,
    /// Actual rotor speeds at the last update, rpm.
    rpm_at_update: [f64; 4],
    /// Global step index of the last update.
    last_update_step: u64,
    /// Index k of the next update.
    next_update: u64,
    counters: Counters,
}

/// A closed-loop flight in progress.
#[derive(Debug, Clone)]
pub(crate) struct Flight {
    lp: Loop,
    timing: Timing,
    motor: MotorLag,
    /// Integration step of the run, s.
    step: f64,
    books: Books,
}

impl Flight {
    /// Start `closed_loop` from `initial`: the update at t = 0 is made here.
    /// `steps_per_update` is the run's (unused for a continuous law).
    pub(crate) fn new(
        closed_loop: &ClosedLoop,
        params: &VehicleParams,
        initial: &State,
        step: f64,
        steps_per_update: u64,
    ) -> Result<Self, ControllerError> {
        let none = Vector3::zeros();
        Self::carrying(closed_loop, params, initial, step, steps_per_update, none)
    }

    /// [`Flight::new`] for a vehicle on which cables pull (a world's rig):
    /// the law feeds the cables' force forward as a force on the vehicle
    /// ([`Flight::set_external`], measured before each update; `external`
    /// is the estimate for the update at t = 0). A zero force is
    /// [`Flight::new`] bit for bit.
    // The clone: `Reference` stops being `Copy` where it holds a spline.
    #[allow(clippy::clone_on_copy)]
    pub(crate) fn carrying(
        closed_loop: &ClosedLoop,
        params: &VehicleParams,
        initial: &State,
        step: f64,
        steps_per_update: u64,
        external: Vector3<f64>,
    ) -> Result<Self, ControllerError> {
        let mixer = closed_loop.mixer(params)?;
        let mut lp = Loop {
            params: *params,
            layout: RotorLayout::of(params),
            law: closed_loop.law.clone(),
            mixer,
            reference: closed_loop.reference.clone(),
            external,
        };
        let (timing, motor) = match closed_loop.rate {
            ControlRate::Hz(rate) => (
                Timing::Sampled {
                    rate: f64::from(rate),
                    steps_per_update: steps_per_update.max(1),
                },
                closed_loop.motor,
            ),
            ControlRate::Continuous => (Timing::Continuous, MotorLag::INSTANT),
        };
        let held = lp.evaluate(initial, 0.0);
        let rpm_at_update = match (motor.time_constant(), closed_loop.initial_rpm) {
            (Some(_), Some(rpm)) => rpm,
            _ => held.1.rpm,
        };
        let mut counters = Counters::default();
        if let Timing::Sampled { .. } = timing {
            counters.count(&held.1.saturated);
        }
        Ok(Flight {
            books: Books {
                held_wrench: lp.wrench(&held.1.rpm),
                held,
                rpm_at_update,
                last_update_step: 0,
                next_update: 1,
                counters,
            },
            lp,
            timing,
            motor,
            step,
        })
    }

    /// Make the update due at global step index `n`, if one is.
    #[inline]
    fn update_if_due(&mut self, n: u64, state: &State) {
        let Timing::Sampled {
            rate,
            steps_per_update,
        } = self.timing
        else {
            return;
        };
        if n != self.books.next_update.saturating_mul(steps_per_update) {
            return;
        }
        let t = self.books.next_update as f64 / rate;
        self.books.rpm_at_update = self.rpm_at(n);
        let books = &mut self.books;
        books.held = self.lp.evaluate(state, t);
        books.held_wrench = self.lp.wrench(&books.held.1.rpm);
        books.counters.count(&books.held.1.saturated);
        books.last_update_step = n;
        books.next_update += 1;
    }

    /// Actual rotor speeds at global step index `n` (sampled loops).
    fn rpm_at(&self, n: u64) -> [f64; 4] {
        let b = &self.books;
        let elapsed = (n - b.last_update_step) as f64 * self.step;
        self.motor.advance(&b.rpm_at_update, &b.held.1.rpm, elapsed)
    }

    /// What a sample at time `t` (global step index `n`) shows: actual
    /// rotor speeds, the command in force, and the law's figures at the
    /// sample's own state and time. An update due at `n` is made first, so
    /// the command shown is the one in force from t.
    pub(crate) fn sample(
        &mut self,
        n: u64,
        t: f64,
        state: &State,
    ) -> ([f64; 4], Wrench, ControlSample) {
        let flat = self.lp.reference.at(t);
        let (rpm, (command, mixed)) = match self.timing {
            Timing::Sampled { .. } => {
                self.update_if_due(n, state);
                (self.rpm_at(n), self.books.held)
            }
            Timing::Continuous => {
                self.books.held = self.lp.evaluate_on(state, &flat);
                (self.books.held.1.rpm, self.books.held)
            }
        };
        (rpm, command, self.shown(state, &flat, &mixed))
    }

    /// What an integration step ending at time `t` (global step index
    /// `n`) shows, as [`Flight::sample`] but changing nothing, so that a
    /// run told every step is the same bit for bit: the actual rotor
    /// speeds at `n`; the command in force up to `t` (an update due at `n`
    /// is made when the next step begins; a continuous law is evaluated
    /// on a copy); and the law's figures at `state` and `t`.
    pub(crate) fn step_view(
        &self,
        n: u64,
        t: f64,
        state: &State,
    ) -> ([f64; 4], Wrench, ControlSample) {
        let flat = self.lp.reference.at(t);
        let (rpm, (command, mixed)) = match self.timing {
            Timing::Sampled { .. } => (self.rpm_at(n), self.books.held),
            Timing::Continuous => {
                let held = self.lp.peek_on(state, &flat);
                (held.1.rpm, held)
            }
        };
        (rpm, command, self.shown(state, &flat, &mixed))
    }

    /// The law's figures at `state` for the reference sample `flat`, with
    /// the mix `mixed` in force.
    fn shown(&self, state: &State, flat: &Flat, mixed: &Mixed) -> ControlSample {
        let adjusted = self.lp.adjusted(flat);
        let own = self.lp.law.sample(&self.lp.params, state, &adjusted);
        ControlSample {
            reference: flat.position,
            desired_rotation: own.desired_rotation,
            position_error: own.position_error,
            attitude_error: own.attitude_error,
            rpm_command: mixed.rpm,
            saturated: mixed.saturated,
        }
    }

    /// The figures so far.
    pub(crate) fn stats(&self) -> ControlStats {
        let counters = &self.books.counters;
        let mut stats = counters.stats;
        stats.capped_updates = self.lp.law.capped_updates();
        if let Timing::Sampled { .. } = self.timing {
            for i in 0..4 {
                stats.saturated_time[i] = counters.saturated_steps[i] as f64 * self.step;
            }
        }
        stats
    }
}
