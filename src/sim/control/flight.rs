//! The per-run state of a closed-loop flight: the command in force, the
//! rotor speeds, the saturation counters, and the update and forcing rules
//! the run ([`crate::sim::Simulation`]) steps with.
//!
//! At a rate of r Hz the law (reference, [`geometric`], mixer) runs at the
//! global step indices that are multiples of `steps_per_update` (the grid
//! of [`crate::sim::run::RunSpec`] puts `t = k / r` on them), from the
//! state there and the reference at `k as f64 / r`, and its mixed rotor
//! speeds are held until the next update. The rotors follow the held
//! command through [`MotorLag::advance`] from their speeds at the update,
//! so the wrench at any stage offset is that of the speeds there (instant
//! motors: the held speeds, a constant wrench over the step). A continuous
//! law is evaluated at every integrator stage from the stage's own state
//! and time, with instant motors.

use nalgebra::Vector3;

use crate::sim::dynamics::{Model, Wrench};
use crate::sim::environment::surroundings::RotorSpeeds;
use crate::sim::integrator::{Forcing, Integrator};
use crate::sim::params::VehicleParams;
use crate::sim::rotors::RotorLayout;
use crate::sim::state::State;

use super::closed_loop::{ClosedLoop, ControlRate, ControlSample, ControlStats, ControllerError};
use super::geometric::{Command, Flat, GeometricGains, geometric};
use super::mixer::{Mixed, Mixer};
use super::motor::MotorLag;
use super::reference::Reference;

#[path = "flight_env.rs"]
mod env;
#[path = "flight_rig.rs"]
mod rig;
pub(crate) use rig::StepForcing;

/// The law, the mixer and the rotor map: what every evaluation needs.
#[derive(Debug, Clone)]
struct Law {
    params: VehicleParams,
    layout: RotorLayout,
    gains: GeometricGains,
    mixer: Mixer,
    reference: Reference,
    /// A force on the vehicle other than its thrust and gravity, N,
    /// inertial, held between updates: a world's cables on it, measured
    /// at the update (zero for a lone vehicle).
    external: Vector3<f64>,
}

impl Law {
    /// The law at `state` and time `t`, and its mix.
    #[inline]
    fn evaluate(&self, state: &State, t: f64) -> (Command, Mixed) {
        self.evaluate_on(state, &self.reference.at(t))
    }

    /// The law at `state` for the reference sample `flat`, and its mix.
    #[inline]
    fn evaluate_on(&self, state: &State, flat: &Flat) -> (Command, Mixed) {
        let command = geometric(&self.params, &self.gains, state, &self.adjusted(flat));
        let mixed = self.mixer.mix(&command.wrench());
        (command, mixed)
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

/// A closed-loop flight in progress.
#[derive(Debug, Clone)]
pub(crate) struct Flight {
    law: Law,
    timing: Timing,
    motor: MotorLag,
    /// Integration step of the run, s.
    step: f64,
    /// The command in force and its mix (sampled loops; for a continuous
    /// law the last one evaluated at a sample).
    held: (Command, Mixed),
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

impl Flight {
    /// Start `closed_loop` from `initial`: the update at t = 0 is made here.
    /// `steps_per_update` is the run's (unused for a continuous law).
    // The clone: `Reference` stops being `Copy` where it holds a spline.
    #[allow(clippy::clone_on_copy)]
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
    pub(crate) fn carrying(
        closed_loop: &ClosedLoop,
        params: &VehicleParams,
        initial: &State,
        step: f64,
        steps_per_update: u64,
        external: Vector3<f64>,
    ) -> Result<Self, ControllerError> {
        let mixer = closed_loop.mixer(params)?;
        let law = Law {
            params: *params,
            layout: RotorLayout::of(params),
            gains: closed_loop.gains,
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
        let held = law.evaluate(initial, 0.0);
        let rpm_at_update = match (motor.time_constant(), closed_loop.initial_rpm) {
            (Some(_), Some(rpm)) => rpm,
            _ => held.1.rpm,
        };
        let mut counters = Counters::default();
        if let Timing::Sampled { .. } = timing {
            counters.count(&held.1.saturated);
        }
        Ok(Flight {
            held_wrench: law.wrench(&held.1.rpm),
            law,
            timing,
            motor,
            step,
            held,
            rpm_at_update,
            last_update_step: 0,
            next_update: 1,
            counters,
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
        if n != self.next_update.saturating_mul(steps_per_update) {
            return;
        }
        let t = self.next_update as f64 / rate;
        self.rpm_at_update = self.rpm_at(n);
        self.held = self.law.evaluate(state, t);
        self.held_wrench = self.law.wrench(&self.held.1.rpm);
        self.counters.count(&self.held.1.saturated);
        self.last_update_step = n;
        self.next_update += 1;
    }

    /// Actual rotor speeds at global step index `n` (sampled loops).
    fn rpm_at(&self, n: u64) -> [f64; 4] {
        let elapsed = (n - self.last_update_step) as f64 * self.step;
        self.motor
            .advance(&self.rpm_at_update, &self.held.1.rpm, elapsed)
    }

    /// Integrate one step of `h` s from `state` at time `t0`, the step of
    /// global index `n`. Returns the new state and whether the scheme's
    /// solve converged.
    #[inline]
    pub(crate) fn step(
        &mut self,
        integrator: Integrator,
        model: &Model,
        state: &State,
        t0: f64,
        h: f64,
        n: u64,
    ) -> (State, bool) {
        self.update_if_due(n, state);
        match self.timing {
            Timing::Sampled { .. } => {
                let result = if self.motor.time_constant().is_none() {
                    integrator.step_forced(model, state, &mut { self.held_wrench }, h)
                } else {
                    let mut lagged = Lagged {
                        flight: self,
                        elapsed: (n - self.last_update_step) as f64 * self.step,
                    };
                    integrator.step_forced(model, state, &mut lagged, h)
                };
                for i in 0..4 {
                    self.counters.saturated_steps[i] += u64::from(self.held.1.saturated[i]);
                }
                result
            }
            Timing::Continuous => {
                let mut live = Live {
                    law: &self.law,
                    counters: &mut self.counters,
                    t0,
                    stages: 0,
                    saturated_stages: [0; 4],
                };
                let result = integrator.step_forced(model, state, &mut live, h);
                let (stages, saturated) = (live.stages.max(1), live.saturated_stages);
                let time = &mut self.counters.stats.saturated_time;
                for (time, &count) in time.iter_mut().zip(&saturated) {
                    *time += f64::from(count) / f64::from(stages) * h;
                }
                result
            }
        }
    }

    /// What a sample at time `t` (global step index `n`) shows: actual
    /// rotor speeds, the command in force, and the controller's figures
    /// from the law at the sample's own state and time. An update due at
    /// `n` is made first, so the command shown is the one in force from t.
    pub(crate) fn sample(
        &mut self,
        n: u64,
        t: f64,
        state: &State,
    ) -> ([f64; 4], Wrench, ControlSample) {
        let flat = self.law.reference.at(t);
        let (rpm, command, mixed, own) = match self.timing {
            Timing::Sampled { .. } => {
                self.update_if_due(n, state);
                let own = geometric(
                    &self.law.params,
                    &self.law.gains,
                    state,
                    &self.law.adjusted(&flat),
                );
                (self.rpm_at(n), self.held.0, self.held.1, own)
            }
            Timing::Continuous => {
                self.held = self.law.evaluate_on(state, &flat);
                (self.held.1.rpm, self.held.0, self.held.1, self.held.0)
            }
        };
        let control = ControlSample {
            reference: flat.position,
            desired_rotation: own.desired,
            position_error: own.errors.position,
            attitude_error: own.errors.attitude,
            rpm_command: mixed.rpm,
            saturated: mixed.saturated,
        };
        (rpm, command.wrench(), control)
    }

    /// The figures so far.
    pub(crate) fn stats(&self) -> ControlStats {
        let mut stats = self.counters.stats;
        if let Timing::Sampled { .. } = self.timing {
            for i in 0..4 {
                stats.saturated_time[i] = self.counters.saturated_steps[i] as f64 * self.step;
            }
        }
        stats
    }
}

/// Rotors lagging behind the held command: the wrench at a stage offset is
/// that of the speeds there, so the scheme keeps its order.
struct Lagged<'a> {
    flight: &'a Flight,
    /// Time from the last update to the start of the step, s.
    elapsed: f64,
}

impl Forcing for Lagged<'_> {
    #[inline]
    fn wrench_at(&mut self, offset: f64, state: &State) -> Wrench {
        let rpm = RotorSpeeds::rpm_at(self, offset, state);
        self.flight.law.wrench(&rpm)
    }

    fn depends_on_state(&self) -> bool {
        false
    }
}

/// The continuous law: evaluated at each stage from its state and time.
struct Live<'a> {
    law: &'a Law,
    counters: &'a mut Counters,
    /// Time of the start of the step, s.
    t0: f64,
    /// Stages evaluated in this step, and those that saturated rotor `i`.
    stages: u32,
    saturated_stages: [u32; 4],
}

impl Forcing for Live<'_> {
    #[inline]
    fn wrench_at(&mut self, offset: f64, state: &State) -> Wrench {
        let rpm = self.rpm_at(offset, state);
        self.law.wrench(&rpm)
    }

    fn depends_on_state(&self) -> bool {
        true
    }
}
