//! One step of the inextensible cable's hybrid system: slack phases
//! advanced exactly (two parabolas), taut phases by RK4 of [`pair_rhs`],
//! and both switches located inside the step as events.

use super::{
    Cable, Forces, PairParams, PairState, Phase, jerk, pair_rhs, slack_instant, slack_motion,
    taut_instant, taut_tension,
};

/// Phase switches handled inside one step at most: slack to taut to slack
/// to taut... each takes a piece of the step; 8 is a bound, not a count
/// (a step short against the swing sees at most one).
pub const MAX_EVENTS_PER_STEP: usize = 8;

/// What one [`hybrid_step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridStep {
    /// The pair at the step's end.
    pub state: PairState,
    /// The phase at the step's end.
    pub phase: Phase,
    /// Energy removed by jerks inside the step, J.
    pub energy_lost: f64,
    /// Phase switches inside the step.
    pub events: usize,
}

/// One classical RK4 step of [`pair_rhs`] with the forces held; returns
/// the state and the tension at the step's start.
pub fn rk4_step(
    params: &PairParams,
    cable: Cable,
    phase: Phase,
    state: &PairState,
    forces: &Forces,
    h: f64,
) -> (PairState, f64) {
    let rhs = |s: &PairState| pair_rhs(params, cable, phase, s, forces);
    let (k1, t) = rhs(state);
    let (k2, _) = rhs(&state.add_scaled(&k1, h / 2.0));
    let (k3, _) = rhs(&state.add_scaled(&k2, h / 2.0));
    let (k4, _) = rhs(&state.add_scaled(&k3, h));
    let next = state
        .add_scaled(&k1, h / 6.0)
        .add_scaled(&k2, h / 3.0)
        .add_scaled(&k3, h / 3.0)
        .add_scaled(&k4, h / 6.0);
    (next, t)
}

/// Advances an inextensible cable's pair by `h` from `phase`:
/// - slack: exactly by [`slack_motion`] unless [`taut_instant`] finds the
///   cable reaching its length first; there the pair takes the [`jerk`]
///   and goes on taut for the rest of the step;
/// - taut: by RK4 unless the tension is negative at the end; then
///   [`slack_instant`] locates the zero (re-integrating the piece by RK4
///   to each trial instant) and the pair goes on slack from there.
///
/// A state that starts taut with negative tension goes slack at once. At
/// most [`MAX_EVENTS_PER_STEP`] switches; past them the piece left is
/// advanced in its phase without looking for more.
pub fn hybrid_step(
    params: &PairParams,
    phase: Phase,
    state: &PairState,
    forces: &Forces,
    h: f64,
) -> HybridStep {
    let cable = Cable::Inextensible;
    let mut out = HybridStep {
        state: *state,
        phase,
        energy_lost: 0.0,
        events: 0,
    };
    let mut left = h;
    while left > 0.0 {
        let look = out.events < MAX_EVENTS_PER_STEP;
        match out.phase {
            Phase::Slack => match taut_instant(params, &out.state, forces, left).filter(|_| look) {
                Some(t) => {
                    let j = jerk(params, &slack_motion(params, &out.state, forces, t));
                    out.state = j.state;
                    out.energy_lost += j.energy_lost;
                    (out.phase, out.events, left) = (Phase::Taut, out.events + 1, left - t);
                }
                None => {
                    out.state = slack_motion(params, &out.state, forces, left);
                    left = 0.0;
                }
            },
            Phase::Taut => {
                let start = out.state;
                let at = |s: f64| {
                    let end = rk4_step(params, cable, Phase::Taut, &start, forces, s).0;
                    taut_tension(params, &end, forces)
                };
                if look && taut_tension(params, &start, forces) < 0.0 {
                    (out.phase, out.events) = (Phase::Slack, out.events + 1);
                    continue;
                }
                // One RK4 over the piece; only where it ends with the cable
                // pushing is the zero searched (by [`slack_instant`]).
                let end = rk4_step(params, cable, Phase::Taut, &start, forces, left).0;
                let event = if look && taut_tension(params, &end, forces) < 0.0 {
                    slack_instant(at, left)
                } else {
                    None
                };
                match event {
                    Some(t) => {
                        out.state = rk4_step(params, cable, Phase::Taut, &start, forces, t).0;
                        (out.phase, out.events, left) = (Phase::Slack, out.events + 1, left - t);
                    }
                    None => {
                        out.state = end;
                        left = 0.0;
                    }
                }
            }
        }
    }
    out
}
