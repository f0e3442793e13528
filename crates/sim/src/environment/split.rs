//! Splitting a step of a run through its environment ([`Hooks`]; for `()`,
//! the environment that is off, there is nothing to split and a grid step
//! is one step): at efficiency schedule
//! changes (so that the efficiencies are constant over every piece, as
//! the rotor speeds are at rotor schedule changes), and at first contact.
//!
//! First contact: where the body starts a piece clear of the ground (no
//! contact point below it) and a trial step of the whole piece ends with
//! one below it, the instant is found by bisection on the length of
//! trial steps from the piece's start (each a real step of the scheme,
//! so the trial states are the scheme's own continuous extension): the
//! shortest trial length found that ends in contact, to the last bit the
//! bisection can split (at most [`MAX_BISECTIONS`] trials). The piece is
//! then stepped to that instant and on from it, so the contact's kink
//! falls between two steps, not inside one. Contacts that begin while a
//! point is already down (a second hub landing) are inside the contact's
//! own smooth-ish law and are not located.

use super::failure::MAX_EFFICIENCY_POINTS;
use super::hooks::{Forced, HeldSpeeds, Hooks};
use crate::dynamics::{Model, Wrench};
use crate::integrator::Integrator;
use crate::rotors::{RotorCommand, RotorLayout};
use crate::state::State;

/// Most bisection trials that locate one contact instant: 2^-64 of the
/// step is far below one ulp of the time.
pub const MAX_BISECTIONS: usize = 64;

/// The stepping a run does, one piece at a time, with a mark to take a
/// piece back (the trial steps of a contact search).
pub trait Stepper<H: Hooks> {
    /// What [`Stepper::restore`] needs to undo a step.
    type Mark;

    /// One step of `h` s from `state` at time `t` (`lead` s into the run's
    /// grid step), under the environment. Returns the state and whether
    /// the scheme's solve converged.
    fn step(
        &mut self,
        surroundings: &mut H,
        state: &State,
        t: f64,
        lead: f64,
        h: f64,
    ) -> (State, bool);

    /// The stepper's own state now.
    fn mark(&self) -> Self::Mark;

    /// Back to `mark`.
    fn restore(&mut self, mark: Self::Mark);
}

/// What stepping one grid step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Advanced {
    /// Pieces stepped (kept steps; trial steps not counted).
    pub steps: u64,
    /// Of those, the ones whose solve did not converge.
    pub unconverged: u64,
    /// The first contact instant located, s, if any.
    pub contact: Option<f64>,
    /// Contact instants located.
    pub touchdowns: u64,
}

/// Steps `state` from `t0` to `t1` (one grid step of the run) through
/// the environment, in place, splitting at efficiency changes and first
/// contact (hooks that never split, `()`, take the grid step whole).
#[inline]
pub fn advance<H: Hooks, S: Stepper<H>>(
    surroundings: &mut H,
    stepper: &mut S,
    state: &mut State,
    t0: f64,
    t1: f64,
) -> Advanced {
    let mut done = Advanced::default();
    if !H::SPLITS {
        let (next, ok) = stepper.step(surroundings, state, t0, 0.0, t1 - t0);
        *state = next;
        keep(&mut done, ok);
        return done;
    }
    let mut t = t0;
    // Bounded by the schedule's points (each piece ends at one, or at t1).
    for _ in 0..=MAX_EFFICIENCY_POINTS {
        let end = surroundings.health_change_in(t, t1).unwrap_or(t1);
        surroundings.set_efficiency_at(t);
        piece(surroundings, stepper, state, t, t - t0, end - t, &mut done);
        t = end;
        if end >= t1 {
            break;
        }
    }
    done
}

/// One piece of `h` s from `t` (`lead` s into the grid step), in place.
fn piece<H: Hooks, S: Stepper<H>>(
    surroundings: &mut H,
    stepper: &mut S,
    state: &mut State,
    t: f64,
    lead: f64,
    h: f64,
    done: &mut Advanced,
) {
    let s = *state;
    let clear = !surroundings.touching(&s);
    let mark = clear.then(|| stepper.mark());
    let (whole, ok) = stepper.step(surroundings, &s, t, lead, h);
    let Some(mark) = mark.filter(|_| surroundings.touching(&whole)) else {
        keep(done, ok);
        *state = whole;
        return;
    };
    stepper.restore(mark);
    // Bisection on the trial length: lo ends clear, hi ends in contact.
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..MAX_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let mark = stepper.mark();
        let (trial, _) = stepper.step(surroundings, &s, t, lead, mid);
        stepper.restore(mark);
        if surroundings.touching(&trial) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (first, ok) = stepper.step(surroundings, &s, t, lead, hi);
    keep(done, ok);
    done.contact.get_or_insert(t + hi);
    done.touchdowns += 1;
    if hi >= h {
        *state = first;
        return;
    }
    let (rest, ok) = stepper.step(surroundings, &first, t + hi, lead + hi, h - hi);
    keep(done, ok);
    *state = rest;
}

#[inline]
fn keep(done: &mut Advanced, converged: bool) {
    done.steps += 1;
    done.unconverged += u64::from(!converged);
}

/// An open-loop run's grid step `span` through the environment, in place: pieces
/// between rotor schedule changes (speeds held over each), each split by
/// [`advance`]. `held` is the cached plain wrench of the speeds last held
/// (`model`'s rotors of `layout`), recomputed only where they change.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn open_loop<H: Hooks>(
    surroundings: &mut H,
    integrator: Integrator,
    model: &Model,
    layout: &RotorLayout,
    rotors: &RotorCommand,
    held: &mut HeldSpeeds,
    state: &mut State,
    span: (f64, f64),
) -> Advanced {
    let (mut t0, t1) = span;
    let mut done = Advanced::default();
    let points = match rotors {
        RotorCommand::Constant(_) => 0,
        RotorCommand::Schedule(points) => points.len(),
    };
    // Each pass ends at a schedule point or at t1: at most points + 1.
    for _ in 0..=points {
        let end = rotors
            .next_change_after(t0)
            .filter(|&c| c < t1)
            .unwrap_or(t1);
        let rpm = rotors.rpm_at(t0);
        if rpm != held.rpm {
            *held = HeldSpeeds {
                rpm,
                wrench: Wrench::from_rotors(&model.params, layout, &rpm),
            };
        }
        let mut stepper = OpenLoop {
            integrator,
            model,
            held: *held,
        };
        let piece = advance(surroundings, &mut stepper, state, t0, end);
        done.steps += piece.steps;
        done.unconverged += piece.unconverged;
        done.touchdowns += piece.touchdowns;
        done.contact = done.contact.or(piece.contact);
        t0 = end;
        if end >= t1 {
            break;
        }
    }
    done
}

/// Open-loop stepping: speeds held over a piece.
struct OpenLoop<'a> {
    integrator: Integrator,
    model: &'a Model,
    held: HeldSpeeds,
}

impl<H: Hooks> Stepper<H> for OpenLoop<'_> {
    type Mark = ();

    #[inline]
    fn step(
        &mut self,
        surroundings: &mut H,
        state: &State,
        t: f64,
        _lead: f64,
        h: f64,
    ) -> (State, bool) {
        let mut forcing = Forced {
            hooks: surroundings,
            rotors: self.held,
            t0: t,
        };
        self.integrator
            .step_forced(self.model, state, &mut forcing, h)
    }

    #[inline]
    fn mark(&self) {}

    #[inline]
    fn restore(&mut self, _mark: ()) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::contact::GroundContact;
    use crate::environment::surroundings::Surroundings;
    use crate::environment::{Environment, Ground};
    use crate::params::VehicleParams;

    /// Free fall, exactly, counting its steps.
    struct Falling {
        steps: usize,
        undone: usize,
    }

    impl Stepper<Surroundings> for Falling {
        type Mark = usize;
        fn step(
            &mut self,
            _: &mut Surroundings,
            s: &State,
            _: f64,
            _: f64,
            h: f64,
        ) -> (State, bool) {
            self.steps += 1;
            let mut next = *s;
            next.position.z += s.velocity.z * h + 0.5 * 9.81 * h * h;
            next.velocity.z += 9.81 * h;
            (next, true)
        }
        fn mark(&self) -> usize {
            self.steps
        }
        fn restore(&mut self, _: usize) {
            self.undone += 1;
        }
    }

    #[test]
    fn a_contact_inside_a_step_is_located_in_a_bounded_number_of_trials() {
        let env = Environment {
            ground: Some(Ground {
                height: 1.0,
                contact: GroundContact::CRAZYFLIE,
            }),
            ..Environment::default()
        };
        let mut surroundings = Surroundings::new(&env, &VehicleParams::default()).unwrap();
        let mut stepper = Falling {
            steps: 0,
            undone: 0,
        };
        let mut s = State::at_rest();
        s.position.z = 0.999;
        s.velocity.z = 1.0;
        let mut end = s;
        let done = advance(&mut surroundings, &mut stepper, &mut end, 0.0, 0.01);
        // Touches at t with 0.999 + t + g t^2 / 2 = 1.
        let exact = (-1.0 + (1.0f64 + 2.0 * 9.81 * 1e-3).sqrt()) / 9.81;
        let t = done.contact.unwrap();
        assert!((t - exact).abs() < 1e-15, "{t} {exact}");
        assert_eq!((done.steps, done.touchdowns), (2, 1));
        assert!(stepper.steps <= MAX_BISECTIONS + 3, "{}", stepper.steps);
        assert_eq!(stepper.undone, stepper.steps - 2);
        assert!(end.position.z > 1.0);
        // Already in contact at the start: one step, nothing located.
        let mut stepper = Falling {
            steps: 0,
            undone: 0,
        };
        let done = advance(&mut surroundings, &mut stepper, &mut end, 0.01, 0.02);
        assert_eq!((done.steps, done.contact, stepper.steps), (1, None, 1));
    }
}
