//! One step of a rig, and its cable events located inside it.
//!
//! A step of the grid is split where an open-loop vehicle's rotor
//! schedule changes (so that its wrench is constant over each piece), and
//! each piece where a cable switches phase:
//!
//! - slack to taut: an armed slack inextensible cable reaching its length
//!   (`|r| >= L`); an unarmed one (just gone slack at its length) past
//!   `L (1 + 1e-9)`;
//! - taut to slack: a taut inextensible cable whose solved tension is
//!   negative;
//! - an elastic cable's stretch `delta` changing sign: no switch of law,
//!   but the step is split there, so that the kink of `max(0, k delta)`
//!   falls between two pieces and costs RK4 nothing (the kink of the
//!   damping term, where `k delta + c delta'` falls to zero while
//!   stretched, is not located: it costs that step its order).
//!
//! A piece is integrated whole (one coupled RKMK4, [`super::stages`]);
//! where its end shows an event, the first instant is found by bisection
//! on the length of the piece (each trial a fresh RKMK4 from the piece's
//! start, a smooth function of its length) to
//! [`EVENT_TOLERANCE`](crate::cable::EVENT_TOLERANCE), the rig is
//! advanced to it, the switch is made (the joint jerk of
//! [`super::impulse`], or the phase set slack) and the rest of the piece
//! goes on. An armed slack cable's first crossing that the piece's end
//! would miss (taut and slack again inside it) is caught by the closed
//! form of [`taut_instant`] with the relative acceleration of the piece's
//! start held. The tension at a piece's end is solved only where one of
//! its stage tensions falls below half its start (or to zero): a tension
//! that stays above half its start over the four stages cannot be
//! negative at the end of a step short against the swing. At most
//! [`MAX_EVENTS_PER_STEP`] events a step; past them the piece left is
//! integrated in its phases without looking (counted in
//! [`super::WorldStats::capped_steps`]).

use super::MAX_CABLES_PER_RIG;
use super::impulse::jerk;
use super::rig::{AT_LENGTH, Rig};
use super::stages::{Frame, rkmk4};
use crate::cable::{
    Cable, EVENT_MAX_ITERATIONS, EVENT_TOLERANCE, Forces, MAX_EVENTS_PER_STEP, PairParams,
    PairState, Phase, taut_instant,
};
use crate::control::Flight;
use nalgebra::Vector3;

/// Which cables switch, at a state.
type Mask = [bool; MAX_CABLES_PER_RIG];

impl Rig {
    /// The grid step of global index `n`, from `t0` to `t1`.
    pub(super) fn grid_step(&mut self, n: u64, t0: f64, t1: f64) {
        let h = t1 - t0;
        self.feed_cable_forces(n);
        self.drive.t0 = t0;
        for (i, flight) in self.drive.flights.iter_mut().enumerate() {
            if let Some(flight) = flight {
                self.drive.forcings[i] = flight.begin_step(n, &self.now.vehicles[i], t0, 0.0);
            }
        }
        self.step_events = 0;
        // Pieces between schedule changes (open-loop speeds, rotor
        // efficiencies), by the change's own time (each strictly after the
        // last: the loop ends within the schedules).
        let (mut t, mut a) = (t0, 0.0);
        loop {
            self.drive.open_at(&self.models, t);
            self.drive.efficiency_at(t);
            let change = self.drive.next_change(t, t1);
            let b = change.map_or(h, |c| c - t0);
            self.piece(t0, a, b);
            match change {
                Some(c) => (t, a) = (c, b),
                None => break,
            }
        }
        for (i, flight) in self.drive.flights.iter_mut().enumerate() {
            if let Some(flight) = flight {
                flight.end_step(&self.drive.forcings[i], h, true);
            }
        }
        for s in &mut self.stats {
            s.steps += 1;
        }
        self.now_offset = h;
    }

    /// The cables' tensions at `now`, under the forcings of the step in
    /// force at its offset `now_offset` into it: what a controller is told
    /// of its cables and what a watched step reports.
    pub(super) fn tensions_now(&mut self) -> [f64; MAX_CABLES_PER_RIG] {
        self.tensions(false, 0.0, self.now_offset)
    }

    /// The cables' tensions at `trial` (else `now`), under the drive from
    /// offset `a` into the step, `offset` s after it. Only the solve's
    /// buffers change.
    fn tensions(&mut self, trial: bool, a: f64, offset: f64) -> [f64; MAX_CABLES_PER_RIG] {
        let frame = Frame {
            models: &self.models,
            load_masses: &self.load_masses,
            links: &self.links,
            gravity: self.gravity,
        };
        let state = if trial { &self.trial } else { &self.now };
        let mut drive = self.drive.at(a, false);
        self.scratch.tensions_at(&frame, state, &mut drive, offset)
    }

    /// Tell each controller whose law reads it at global step index `n`
    /// the cables' force on its vehicle now, `sum T q` under the wrenches
    /// in force (the command held until this update).
    pub(super) fn feed_cable_forces(&mut self, n: u64) {
        let wants = |f: &Option<Flight>| f.as_ref().is_some_and(|f| f.wants_external(n));
        if !self.drive.flights.iter().any(wants) {
            return;
        }
        let tensions = self.tensions_now();
        for (i, flight) in self.drive.flights.iter_mut().enumerate() {
            let Some(flight) = flight.as_mut().filter(|f| f.wants_external(n)) else {
                continue;
            };
            let mut force = Vector3::zeros();
            for (c, link) in self
                .links
                .iter()
                .enumerate()
                .filter(|(_, l)| l.vehicle == i)
            {
                let r = self.now.loads[link.load].position - self.now.vehicles[i].position;
                force += r * (tensions[c] / r.norm());
            }
            flight.set_external(force);
        }
    }

    /// Integrate `now` by `s` from offset `a` into the step into `trial`.
    fn integrate(&mut self, a: f64, s: f64, record: bool) {
        let frame = Frame {
            models: &self.models,
            load_masses: &self.load_masses,
            links: &self.links,
            gravity: self.gravity,
        };
        let mut drive = self.drive.at(a, record);
        rkmk4(
            &frame,
            &self.now,
            s,
            &mut self.trial,
            &mut self.scratch,
            &mut drive,
        );
    }

    /// The cables that switch at `trial`, `s` s after offset `a`; the
    /// tensions there are solved only where `solve_tension`.
    fn switching(&mut self, a: f64, s: f64, solve_tension: bool) -> Mask {
        let mut mask = [false; MAX_CABLES_PER_RIG];
        let tensions = if solve_tension {
            self.tensions(true, a, s)
        } else {
            [0.0; MAX_CABLES_PER_RIG]
        };
        for (c, link) in self.links.iter().enumerate() {
            let v = &self.trial.vehicles[link.vehicle];
            let l = &self.trial.loads[link.load];
            let distance = (l.position - v.position).norm();
            mask[c] = match (link.law, link.phase) {
                (Cable::Elastic { .. }, phase) => {
                    (distance > link.length) != (phase == Phase::Taut)
                }
                (Cable::Inextensible, Phase::Taut) => solve_tension && tensions[c] < 0.0,
                (Cable::Inextensible, Phase::Slack) => distance >= reach(link.length, link.armed),
            };
        }
        mask
    }

    /// Advance `now` over the piece from offset `a` to `b` of the step
    /// that starts at `t0`, locating its events.
    fn piece(&mut self, t0: f64, mut a: f64, b: f64) {
        while b - a > 0.0 {
            let look = self.step_events < MAX_EVENTS_PER_STEP;
            if look && self.jerk_now(t0 + a) {
                continue;
            }
            self.integrate(a, b - a, true);
            if look {
                let slackening = self.starts_slackening();
                if slackening != [false; MAX_CABLES_PER_RIG] {
                    self.switch(&slackening, t0 + a);
                    continue;
                }
            }
            let event = if look {
                self.first_event(a, b - a)
            } else {
                None
            };
            let Some(hi) = event else {
                if !look {
                    self.world.capped_steps += 1;
                }
                self.now.copy_from(&self.trial);
                self.arm();
                return;
            };
            self.integrate(a, hi, false);
            let mask = self.switching(a, hi, true);
            self.now.copy_from(&self.trial);
            self.switch(&mask, t0 + a + hi);
            a += hi;
        }
    }

    /// The jerk due at once, at time `t`: armed slack cables at (or past)
    /// their length and separating. True where one was made.
    fn jerk_now(&mut self, t: f64) -> bool {
        let mut coming = [false; MAX_CABLES_PER_RIG];
        for (c, link) in self.links.iter().enumerate() {
            if link.law != Cable::Inextensible || link.phase != Phase::Slack {
                continue;
            }
            let (v, l) = (&self.now.vehicles[link.vehicle], &self.now.loads[link.load]);
            let r = l.position - v.position;
            let rate = r.dot(&(l.velocity - v.velocity));
            coming[c] = r.norm() >= reach(link.length, link.armed) && rate > 0.0;
        }
        if coming == [false; MAX_CABLES_PER_RIG] {
            return false;
        }
        self.switch(&coming, t);
        true
    }

    /// Taut cables whose tension at the piece's start (the last
    /// integration's first stage) is negative.
    fn starts_slackening(&self) -> Mask {
        let mut mask = [false; MAX_CABLES_PER_RIG];
        for (c, link) in self.links.iter().enumerate() {
            mask[c] = link.held() && self.scratch.tensions[0][c] < 0.0;
        }
        mask
    }

    /// The first event inside the piece just integrated (into `trial`,
    /// `len` s from offset `a`), as its offset from `a`, found by
    /// bisection; `None` where the piece has none.
    fn first_event(&mut self, a: f64, len: f64) -> Option<f64> {
        // Where a taut cable's stage tension dips, its end tension is solved.
        let dips = self.links.iter().enumerate().any(|(c, link)| {
            let t = &self.scratch.tensions;
            let start = t[0][c];
            link.held() && (1..4).any(|k| t[k][c] <= 0.0 || t[k][c] < 0.5 * start)
        });
        let predicted = self.predicted_taut(len);
        let mut hi = if self.switching(a, len, dips) != [false; MAX_CABLES_PER_RIG] {
            len
        } else {
            let tp = predicted?;
            self.integrate(a, tp, false);
            if self.switching(a, tp, true) == [false; MAX_CABLES_PER_RIG] {
                // A graze the closed form saw and the rig does not reach:
                // the piece's whole integration stands.
                self.integrate(a, len, false);
                return None;
            }
            tp
        };
        let mut lo = 0.0;
        for _ in 0..EVENT_MAX_ITERATIONS {
            let mid = 0.5 * (lo + hi);
            if hi - lo <= EVENT_TOLERANCE || mid <= lo || mid >= hi {
                break;
            }
            self.integrate(a, mid, false);
            if self.switching(a, mid, true) != [false; MAX_CABLES_PER_RIG] {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }

    /// The earliest instant inside `len` at which an armed slack cable's
    /// closed-form relative motion (its start's relative acceleration
    /// held) reaches the length, by [`taut_instant`].
    fn predicted_taut(&self, len: f64) -> Option<f64> {
        let unit = |length| PairParams {
            drone_mass: 1.0,
            load_mass: 1.0,
            length,
            gravity: 0.0,
        };
        let mut first: Option<f64> = None;
        for link in &self.links {
            if link.law != Cable::Inextensible || link.phase != Phase::Slack || !link.armed {
                continue;
            }
            let (v, l) = (&self.now.vehicles[link.vehicle], &self.now.loads[link.load]);
            let pair = PairState {
                drone_position: v.position,
                drone_velocity: v.velocity,
                load_position: l.position,
                load_velocity: l.velocity,
            };
            let forces = Forces {
                drone: nalgebra::Vector3::zeros(),
                load: self.scratch.first_relative_acceleration(link),
            };
            if let Some(t) = taut_instant(&unit(link.length), &pair, &forces, len)
                .filter(|&t| t > 0.0 && t < len)
            {
                first = Some(first.map_or(t, |f| f.min(t)));
            }
        }
        first
    }

    /// Make the switches of `mask` at time `t` on `now`: taut cables go
    /// slack (not armed), then slack ones come taut in one joint jerk.
    fn switch(&mut self, mask: &Mask, t: f64) {
        let mut coming = [false; MAX_CABLES_PER_RIG];
        for (c, link) in self.links.iter_mut().enumerate() {
            if !mask[c] {
                continue;
            }
            if let Cable::Elastic { .. } = link.law {
                link.phase = match link.phase {
                    Phase::Taut => {
                        self.world.elastic_slackenings += 1;
                        Phase::Slack
                    }
                    Phase::Slack => Phase::Taut,
                };
                self.world.elastic_switches += 1;
                continue;
            }
            match link.phase {
                Phase::Taut => {
                    (link.phase, link.armed) = (Phase::Slack, false);
                    self.world.slackenings += 1;
                }
                Phase::Slack => coming[c] = true,
            }
        }
        if coming != [false; MAX_CABLES_PER_RIG] {
            let mut held = [false; MAX_CABLES_PER_RIG];
            for (c, link) in self.links.iter().enumerate() {
                held[c] = link.held();
            }
            self.world.energy_lost += jerk(
                &self.models,
                &self.load_masses,
                &mut self.links,
                &mut self.now,
                &coming,
            );
            for (c, link) in self.links.iter().enumerate() {
                self.world.jerks += u64::from(coming[c] && link.held());
                self.world.slackenings += u64::from(held[c] && !link.held());
            }
        }
        self.world.events += 1;
        self.world.first_event.get_or_insert(t);
        self.step_events += 1;
    }

    /// Arm the slack cables now inside their length.
    fn arm(&mut self) {
        for link in &mut self.links {
            if link.phase == Phase::Slack && !link.armed {
                let (v, l) = (&self.now.vehicles[link.vehicle], &self.now.loads[link.load]);
                link.armed = (l.position - v.position).norm() < link.length;
            }
        }
    }
}

/// The distance at which a slack cable counts as come taut: its length
/// when armed, `L (1 + AT_LENGTH)` when not.
fn reach(length: f64, armed: bool) -> f64 {
    if armed {
        length
    } else {
        length * (1.0 + AT_LENGTH)
    }
}
