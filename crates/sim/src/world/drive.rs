//! What drives a rig's bodies: each vehicle's rotors (its flight's
//! command or its open-loop schedule) through its environment, by the
//! same protocol as a lone vehicle's step ([`Hooks`], `()` where its
//! environment is off), and each load's drag and ground contact.
//!
//! A load is a point mass with no aerodynamic data of its own: it takes
//! the environment of the first vehicle (in the rig's order) that a cable
//! joins it to and that has one: that vehicle's ground (the point-contact
//! law of [`crate::environment::contact::GroundContact::force`] at the
//! load's centre), its wind, and its `[drag]` table's body drag applied
//! per inertial axis to the load's airspeed `v_L - wind`:
//! `F = -C_lin v_a - C_quad |v_a| v_a` (a point mass has no attitude, so
//! the body axes of the coefficients are taken as the inertial ones; the
//! rotor drag, an effect of spinning rotors, does not apply to it).

use nalgebra::Vector3;

use super::stages::{Point, RigForcing};
use crate::control::{Flight, FlightDrive, StepForcing};
use crate::dynamics::{Model, Wrench};
use crate::environment::hooks::{HeldSpeeds, Hooks};
use crate::environment::surroundings::Surroundings;
use crate::rotors::{RotorCommand, RotorLayout};
use crate::state::State;

/// How the bodies of a rig are driven.
#[derive(Debug, Clone)]
pub(super) struct Drive {
    pub layouts: Vec<RotorLayout>,
    pub rotors: Vec<RotorCommand>,
    pub flights: Vec<Option<Flight>>,
    /// The step forcing of each flown vehicle (for the step in progress).
    pub forcings: Vec<StepForcing>,
    /// The open-loop speeds in force over the piece in progress, and
    /// their wrench.
    pub open: Vec<HeldSpeeds>,
    /// Each vehicle's environment, where any part of it is on.
    pub surroundings: Vec<Option<Surroundings>>,
    /// Each load's host: the vehicle whose environment it feels, if any.
    pub load_hosts: Vec<Option<usize>>,
    /// Start time of the step in progress, s (the environment's clock).
    pub t0: f64,
}

impl Drive {
    /// True where some vehicle of the rig has an environment.
    pub fn has_environment(&self) -> bool {
        self.surroundings.iter().any(Option::is_some)
    }

    /// Vehicle `i`'s wrench and extra force `offset` s into the step, at
    /// `state`; a continuous law's evaluation counts where `record`.
    #[inline]
    pub fn vehicle(
        &mut self,
        i: usize,
        offset: f64,
        state: &State,
        record: bool,
    ) -> (Wrench, Vector3<f64>) {
        let (flight, forcing, open, t0) = (
            &mut self.flights[i],
            &mut self.forcings[i],
            &mut self.open[i],
            self.t0,
        );
        match &mut self.surroundings[i] {
            None => through(&mut (), flight, forcing, open, t0, offset, state, record),
            Some(s) => through(s, flight, forcing, open, t0, offset, state, record),
        }
    }

    /// Load `j`'s drag and contact force, N, NED, `offset` s into the step.
    pub fn load(&mut self, j: usize, offset: f64, point: &Point) -> Vector3<f64> {
        let Some(host) = self.load_hosts[j] else {
            return Vector3::zeros();
        };
        let Some(surroundings) = self.surroundings[host].as_mut() else {
            return Vector3::zeros();
        };
        let (drag, ground) = {
            let e = surroundings.environment();
            (e.drag, e.ground)
        };
        let mut force = Vector3::zeros();
        if let Some(drag) = drag {
            let wind = surroundings.wind_at(self.t0 + offset);
            force += drag.body_force(&(point.velocity - wind));
        }
        if let Some(ground) = ground {
            force += ground
                .contact
                .force(ground.height, &point.position, &point.velocity);
        }
        force
    }

    /// Set the open-loop speeds in force from time `t`.
    pub fn open_at(&mut self, models: &[Model], t: f64) {
        for (i, model) in models.iter().enumerate() {
            if self.flights[i].is_none() {
                let rpm = self.rotors[i].rpm_at(t);
                if rpm != self.open[i].rpm {
                    let wrench = Wrench::from_rotors(&model.params, &self.layouts[i], &rpm);
                    self.open[i] = HeldSpeeds { rpm, wrench };
                }
            }
        }
    }

    /// The earliest change after `t` and before `end` of an open-loop
    /// schedule or of a rotor efficiency schedule (a piece ends there).
    pub fn next_change(&self, t: f64, end: f64) -> Option<f64> {
        let schedules = (0..self.flights.len())
            .filter(|&i| self.flights[i].is_none())
            .filter_map(|i| self.rotors[i].next_change_after(t));
        let health = self
            .surroundings
            .iter()
            .flatten()
            .filter_map(|s| s.health_change_in(t, end));
        schedules
            .chain(health)
            .filter(|&c| c < end)
            .min_by(f64::total_cmp)
    }

    /// Set every vehicle's rotor efficiencies in force from `t`.
    pub fn efficiency_at(&mut self, t: f64) {
        for s in self.surroundings.iter_mut().flatten() {
            s.set_efficiency_at(t);
        }
    }

    /// The drive `base` s into the step, as the coupled integrator asks it.
    pub fn at(&mut self, base: f64, record: bool) -> DriveAt<'_> {
        DriveAt {
            forced: self.has_environment(),
            drive: self,
            base,
            record,
        }
    }
}

/// One vehicle's load through `hooks`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn through<H: Hooks>(
    hooks: &mut H,
    flight: &mut Option<Flight>,
    forcing: &mut StepForcing,
    open: &mut HeldSpeeds,
    t0: f64,
    offset: f64,
    state: &State,
    record: bool,
) -> (Wrench, Vector3<f64>) {
    match flight {
        Some(flight) => {
            let mut rotors = FlightDrive {
                flight,
                forcing,
                record,
            };
            hooks.load(&mut rotors, t0, offset, state)
        }
        None => hooks.load(open, t0, offset, state),
    }
}

/// A rig's drive from `base` s into the step on.
pub(super) struct DriveAt<'a> {
    drive: &'a mut Drive,
    base: f64,
    record: bool,
    forced: bool,
}

impl RigForcing for DriveAt<'_> {
    #[inline]
    fn forced(&self) -> bool {
        self.forced
    }

    #[inline]
    fn vehicle(&mut self, i: usize, offset: f64, state: &State) -> (Wrench, Vector3<f64>) {
        self.drive
            .vehicle(i, self.base + offset, state, self.record)
    }

    #[inline]
    fn load(&mut self, j: usize, offset: f64, point: &Point) -> Vector3<f64> {
        self.drive.load(j, self.base + offset, point)
    }
}
