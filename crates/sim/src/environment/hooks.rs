//! The one stepping protocol's two halves, as traits: where a step's
//! rotors come from ([`RotorDrive`]: an open-loop schedule or a flight's
//! command), and what the environment makes of them ([`Hooks`]). Every
//! stepping in the crate (a lone drone, a flight, a rig's vehicle) asks
//! `hooks.load(rotors, ...)` at each stage; `()` is the environment that
//! is off, a no-op whose load is the rotors' plain wrench (as rapier's
//! `impl PhysicsHooks for ()`), so that a run with no environment is
//! compiled to exactly the arithmetic it had before there was one.

use nalgebra::Vector3;

use super::surroundings::Surroundings;
use crate::dynamics::Wrench;
use crate::integrator::Forcing;
use crate::state::State;

/// Where a step's rotor speeds come from: a function of the offset into
/// the step and of the (stage) state there.
pub trait RotorSpeeds {
    /// Rotor speeds, rpm, `offset` s into the step at `state`.
    fn rpm_at(&mut self, offset: f64, state: &State) -> [f64; 4];

    /// True where the speeds depend on the state (a law at every stage).
    fn depends_on_state(&self) -> bool;
}

/// Rotor speeds and the plain wrench they make (thrust and torque of
/// healthy rotors out of ground effect), which a source may keep cached.
pub trait RotorDrive: RotorSpeeds {
    /// The plain wrench of the speeds `offset` s into the step at `state`.
    fn wrench_at(&mut self, offset: f64, state: &State) -> Wrench;
}

/// The environment's part of a step's right-hand side.
pub trait Hooks {
    /// True where [`Hooks::load`] may return a force besides thrust and
    /// gravity ([`Forcing::EXTRA_FORCE`]).
    const EXTRA_FORCE: bool;

    /// True where a step may have to be split (at efficiency changes, at
    /// first contact); false: a grid step is one step, with no mark taken.
    const SPLITS: bool;

    /// The wrench and the inertial force (N, NED) on a vehicle at `state`,
    /// `offset` s into a step (or piece) that starts at time `t0`, with
    /// its rotors driven by `rotors`.
    fn load<D: RotorDrive>(
        &mut self,
        rotors: &mut D,
        t0: f64,
        offset: f64,
        state: &State,
    ) -> (Wrench, Vector3<f64>);

    /// True where the load depends on the state besides the rotors.
    fn depends_on_state(&self) -> bool;

    /// The next change of the rotors' efficiencies strictly after `t` and
    /// before `end` (a step is split there).
    fn health_change_in(&self, t: f64, end: f64) -> Option<f64>;

    /// Sets the efficiencies in force from `t` on.
    fn set_efficiency_at(&mut self, t: f64);

    /// True where some contact point of `state` lies below the ground.
    fn touching(&self, state: &State) -> bool;
}

/// No environment: the rotors' own wrench, no extra force, no splits.
impl Hooks for () {
    const EXTRA_FORCE: bool = false;
    const SPLITS: bool = false;

    #[inline(always)]
    fn load<D: RotorDrive>(
        &mut self,
        rotors: &mut D,
        _t0: f64,
        offset: f64,
        state: &State,
    ) -> (Wrench, Vector3<f64>) {
        (rotors.wrench_at(offset, state), Vector3::zeros())
    }

    #[inline(always)]
    fn depends_on_state(&self) -> bool {
        false
    }

    #[inline(always)]
    fn health_change_in(&self, _t: f64, _end: f64) -> Option<f64> {
        None
    }

    #[inline(always)]
    fn set_efficiency_at(&mut self, _t: f64) {}

    #[inline(always)]
    fn touching(&self, _state: &State) -> bool {
        false
    }
}

impl Hooks for Surroundings {
    const EXTRA_FORCE: bool = true;
    const SPLITS: bool = true;

    #[inline]
    fn load<D: RotorDrive>(
        &mut self,
        rotors: &mut D,
        t0: f64,
        offset: f64,
        state: &State,
    ) -> (Wrench, Vector3<f64>) {
        let rpm = rotors.rpm_at(offset, state);
        Surroundings::load(self, t0 + offset, &rpm, state)
    }

    fn depends_on_state(&self) -> bool {
        Surroundings::depends_on_state(self)
    }

    fn health_change_in(&self, t: f64, end: f64) -> Option<f64> {
        Surroundings::health_change_in(self, t, end)
    }

    fn set_efficiency_at(&mut self, t: f64) {
        Surroundings::set_efficiency_at(self, t)
    }

    fn touching(&self, state: &State) -> bool {
        Surroundings::touching(self, state)
    }
}

/// One step's (or piece's) forcing for a one-body integrator: `rotors`
/// through `hooks`, from time `t0`.
pub struct Forced<'a, H, D> {
    /// The environment.
    pub hooks: &'a mut H,
    /// The rotors.
    pub rotors: D,
    /// Time of the start of the step (or piece), s.
    pub t0: f64,
}

impl<H: Hooks, D: RotorDrive> Forcing for Forced<'_, H, D> {
    const EXTRA_FORCE: bool = H::EXTRA_FORCE;

    #[inline(always)]
    fn wrench_at(&mut self, offset: f64, state: &State) -> Wrench {
        self.load_at(offset, state).0
    }

    #[inline(always)]
    fn load_at(&mut self, offset: f64, state: &State) -> (Wrench, Vector3<f64>) {
        self.hooks.load(&mut self.rotors, self.t0, offset, state)
    }

    fn depends_on_state(&self) -> bool {
        self.hooks.depends_on_state() || self.rotors.depends_on_state()
    }
}

/// Speeds held over a step, with their plain wrench (an open-loop piece).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeldSpeeds {
    /// Rotor speeds, rpm.
    pub rpm: [f64; 4],
    /// Their plain wrench.
    pub wrench: Wrench,
}

impl RotorSpeeds for HeldSpeeds {
    #[inline(always)]
    fn rpm_at(&mut self, _offset: f64, _state: &State) -> [f64; 4] {
        self.rpm
    }

    fn depends_on_state(&self) -> bool {
        false
    }
}

impl RotorDrive for HeldSpeeds {
    #[inline(always)]
    fn wrench_at(&mut self, _offset: f64, _state: &State) -> Wrench {
        self.wrench
    }
}
