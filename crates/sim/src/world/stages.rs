//! The coupled RKMK4 of a rig: every vehicle's rigid body (its attitude
//! by the RKMK4 stages of [`crate::Integrator::Rkmk4`]) and every
//! load's translation, through the same four stages, so that the rig is
//! fourth order; at each stage the cable tensions of the stage state:
//!
//! - elastic: `T = max(0, k delta + c delta')`;
//! - inextensible and taut: all together, from the constraints' second
//!   derivatives, `sum_c' A_cc' T_c' = |r'_c|^2/|r_c| + q_c.(FL_j/mL_j -
//!   FQ_i/mQ_i)` with `A_cc' = (q_c.q_c') ([c' on load j]/mL_j + [c' on
//!   vehicle i]/mQ_i)` for cable c from vehicle i to load j (`FQ`, `FL`:
//!   every force but gravity and the taut cables: thrust, elastic cables);
//!   not clamped (a negative tension is the sign that the cable goes
//!   slack, which the caller locates);
//! - inextensible and slack: 0.
//!
//! The cable force `T q` acts on the drone's translation only. Where the
//! rig has an environment, each body's force besides thrust, gravity and
//! the cables (drag, ground contact: [`RigForcing`]) enters `FQ` and `FL`
//! like any other force. Fixed-size arrays and the rig's own buffers:
//! nothing allocates.

use nalgebra::{Matrix3, Vector3};

use super::MAX_CABLES_PER_RIG;
pub(super) use super::accel::accelerations;
pub(super) use super::solve::solve;
use crate::cable::{Cable, Phase};
use crate::dynamics::{Model, Wrench};
use crate::so3::exp;
use crate::state::State;

type V3 = Vector3<f64>;

/// A load: a point mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Point {
    /// Position, m, inertial NED.
    pub position: V3,
    /// Velocity, m/s.
    pub velocity: V3,
}

/// The state of every body of a rig, in the rig's own order.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Bodies {
    pub vehicles: Vec<State>,
    pub loads: Vec<Point>,
}

impl Bodies {
    /// Copy `other` in (same sizes: no allocation).
    pub fn copy_from(&mut self, other: &Bodies) {
        self.vehicles.copy_from_slice(&other.vehicles);
        self.loads.copy_from_slice(&other.loads);
    }
}

/// A cable of a rig, by the rig's own indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Link {
    pub vehicle: usize,
    pub load: usize,
    pub length: f64,
    pub law: Cable,
    /// An inextensible cable's phase; for an elastic one, `Taut` while
    /// stretched (the side of its law's kink the piece is on).
    pub phase: Phase,
    /// A slack inextensible cable that may come taut: false from the
    /// instant it goes slack at its length until it is seen inside it, so
    /// that its own drift of ~1e-11 m past the length is no new jerk.
    pub armed: bool,
}

impl Link {
    /// Taut and inextensible: its tension is solved for.
    pub fn held(&self) -> bool {
        self.law == Cable::Inextensible && self.phase == Phase::Taut
    }
}

/// What the stages need and do not change: masses and the cables.
pub(super) struct Frame<'a> {
    pub models: &'a [Model],
    pub load_masses: &'a [f64],
    pub links: &'a [Link],
    pub gravity: V3,
}

/// What drives a rig's bodies at each stage: each vehicle's wrench and
/// extra force, and each load's force, `offset` s into the step.
pub(super) trait RigForcing {
    /// True where some body has a force besides thrust, gravity and the
    /// cables (the rig has an environment); false: none is asked for.
    fn forced(&self) -> bool;

    /// Vehicle `i`'s wrench and inertial force (N, NED) at `state`.
    fn vehicle(&mut self, i: usize, offset: f64, state: &State) -> (Wrench, V3);

    /// Load `j`'s force (N, NED) at `point`.
    fn load(&mut self, j: usize, offset: f64, point: &Point) -> V3;
}

/// The stage values of one RKMK4 step, per body, and the stage tensions.
#[derive(Debug, Clone)]
pub(super) struct Scratch {
    stage: Bodies,
    wrenches: Vec<Wrench>,
    /// Extra forces on the vehicles and the loads at the stage, N.
    forces_v: Vec<V3>,
    forces_l: Vec<V3>,
    acc_v: Vec<[V3; 4]>,
    alpha: Vec<[V3; 4]>,
    rate: Vec<[V3; 4]>,
    vel_v: Vec<[V3; 4]>,
    acc_l: Vec<[V3; 4]>,
    vel_l: Vec<[V3; 4]>,
    one_v: Vec<V3>,
    one_a: Vec<V3>,
    one_l: Vec<V3>,
    /// Tensions at each stage of the last step, N.
    pub tensions: [[f64; MAX_CABLES_PER_RIG]; 4],
}

impl Scratch {
    /// Buffers for a rig of `vehicles` and `loads` bodies.
    pub fn new(like: &Bodies) -> Self {
        let (nv, nl) = (like.vehicles.len(), like.loads.len());
        let zero = [V3::zeros(); 4];
        Scratch {
            stage: like.clone(),
            wrenches: vec![Wrench::ZERO; nv],
            forces_v: vec![V3::zeros(); nv],
            forces_l: vec![V3::zeros(); nl],
            acc_v: vec![zero; nv],
            alpha: vec![zero; nv],
            rate: vec![zero; nv],
            vel_v: vec![zero; nv],
            acc_l: vec![zero; nl],
            vel_l: vec![zero; nl],
            one_v: vec![V3::zeros(); nv],
            one_a: vec![V3::zeros(); nv],
            one_l: vec![V3::zeros(); nl],
            tensions: [[0.0; MAX_CABLES_PER_RIG]; 4],
        }
    }

    /// The relative acceleration `aL - aQ` of cable `link` at the first
    /// stage of the last step.
    pub fn first_relative_acceleration(&self, link: &Link) -> V3 {
        self.acc_l[link.load][0] - self.acc_v[link.vehicle][0]
    }

    /// Evaluate stage `k` at `self.stage`, the wrenches already set.
    fn evaluate(&mut self, frame: &Frame, k: usize, forced: bool) {
        let extra = forced.then_some((&self.forces_v[..], &self.forces_l[..]));
        accelerations(
            frame,
            &self.stage,
            &self.wrenches,
            extra,
            &mut self.one_v,
            &mut self.one_a,
            &mut self.one_l,
            &mut self.tensions[k],
        );
        for (i, s) in self.stage.vehicles.iter().enumerate() {
            self.acc_v[i][k] = self.one_v[i];
            self.alpha[i][k] = self.one_a[i];
            self.rate[i][k] = s.body_rate;
            self.vel_v[i][k] = s.velocity;
        }
        for (j, p) in self.stage.loads.iter().enumerate() {
            self.acc_l[j][k] = self.one_l[j];
            self.vel_l[j][k] = p.velocity;
        }
    }

    /// The tensions at `state` under `forcing` at `offset` s into the step.
    pub fn tensions_at(
        &mut self,
        frame: &Frame,
        state: &Bodies,
        forcing: &mut impl RigForcing,
        offset: f64,
    ) -> [f64; MAX_CABLES_PER_RIG] {
        let forced = drive(
            forcing,
            offset,
            state,
            &mut self.wrenches,
            &mut self.forces_v,
            &mut self.forces_l,
        );
        let extra = forced.then_some((&self.forces_v[..], &self.forces_l[..]));
        let mut out = [0.0; MAX_CABLES_PER_RIG];
        accelerations(
            frame,
            state,
            &self.wrenches,
            extra,
            &mut self.one_v,
            &mut self.one_a,
            &mut self.one_l,
            &mut out,
        );
        out
    }
}

/// The wrenches and forces of `forcing` at `state`, `offset` s into the
/// step, into the buffers; true where the forces were asked for.
#[inline]
fn drive(
    forcing: &mut impl RigForcing,
    offset: f64,
    state: &Bodies,
    wrenches: &mut [Wrench],
    forces_v: &mut [V3],
    forces_l: &mut [V3],
) -> bool {
    let forced = forcing.forced();
    for (i, s) in state.vehicles.iter().enumerate() {
        let (wrench, force) = forcing.vehicle(i, offset, s);
        wrenches[i] = wrench;
        if forced {
            forces_v[i] = force;
        }
    }
    if forced {
        for (j, p) in state.loads.iter().enumerate() {
            forces_l[j] = forcing.load(j, offset, p);
        }
    }
    forced
}

/// One RKMK4 step of `h` s of the whole rig from `from` into `to`, the
/// bodies driven by `forcing` at each stage's offset into the step. The
/// same arithmetic as the one-body RKMK4 for each vehicle, with the cable
/// forces in its translation.
pub(super) fn rkmk4(
    frame: &Frame,
    from: &Bodies,
    h: f64,
    to: &mut Bodies,
    scratch: &mut Scratch,
    forcing: &mut impl RigForcing,
) {
    let half = 0.5 * h;
    let offsets = [0.0, half, half, h];
    scratch.stage.copy_from(from);
    for (k, &offset) in offsets.iter().enumerate() {
        if k > 0 {
            stage_state(from, scratch_view(scratch), k, h);
        }
        let forced = drive(
            forcing,
            offset,
            &scratch.stage,
            &mut scratch.wrenches,
            &mut scratch.forces_v,
            &mut scratch.forces_l,
        );
        scratch.evaluate(frame, k, forced);
    }
    let sixth = h / 6.0;
    for (i, (s, out)) in from.vehicles.iter().zip(&mut to.vehicles).enumerate() {
        let (k, v, a, al) = (
            &scratch.rate[i],
            &scratch.vel_v[i],
            &scratch.acc_v[i],
            &scratch.alpha[i],
        );
        let theta =
            (k[0] + (k[1] + k[2]) * 2.0 + k[3]) * sixth + k[0].cross(&k[3]) * (h * h / 12.0);
        *out = State {
            position: s.position + (v[0] + (v[1] + v[2]) * 2.0 + v[3]) * sixth,
            velocity: s.velocity + (a[0] + (a[1] + a[2]) * 2.0 + a[3]) * sixth,
            rotation: s.rotation * exp(&theta),
            body_rate: s.body_rate + (al[0] + (al[1] + al[2]) * 2.0 + al[3]) * sixth,
        };
    }
    for (j, (p, out)) in from.loads.iter().zip(&mut to.loads).enumerate() {
        let (v, a) = (&scratch.vel_l[j], &scratch.acc_l[j]);
        *out = Point {
            position: p.position + (v[0] + (v[1] + v[2]) * 2.0 + v[3]) * sixth,
            velocity: p.velocity + (a[0] + (a[1] + a[2]) * 2.0 + a[3]) * sixth,
        };
    }
}

/// The stage values `rkmk4` reads while it writes the stage state.
struct StageView<'a> {
    rate: &'a [[V3; 4]],
    vel_v: &'a [[V3; 4]],
    acc_v: &'a [[V3; 4]],
    alpha: &'a [[V3; 4]],
    vel_l: &'a [[V3; 4]],
    acc_l: &'a [[V3; 4]],
}

fn scratch_view(s: &mut Scratch) -> (StageView<'_>, &mut Bodies) {
    (
        StageView {
            rate: &s.rate,
            vel_v: &s.vel_v,
            acc_v: &s.acc_v,
            alpha: &s.alpha,
            vel_l: &s.vel_l,
            acc_l: &s.acc_l,
        },
        &mut s.stage,
    )
}

/// Stage state `k` (1, 2, 3) of the RKMK4 step from `from`:
/// `R2 = R exp(h/2 k1)`, `R3 = R exp(h/2 k2 + h^2/8 k1 x k2)`,
/// `R4 = R exp(h k3)`; the vectors by the RK4 stages.
fn stage_state(from: &Bodies, (view, stage): (StageView<'_>, &mut Bodies), k: usize, h: f64) {
    let c = if k == 3 { h } else { 0.5 * h };
    for (i, (s, out)) in from.vehicles.iter().zip(&mut stage.vehicles).enumerate() {
        let (kk, v, a, al) = (
            &view.rate[i],
            &view.vel_v[i],
            &view.acc_v[i],
            &view.alpha[i],
        );
        let rotation: Matrix3<f64> = match k {
            1 => s.rotation * exp(&(kk[0] * c)),
            2 => s.rotation * exp(&(kk[1] * c + kk[0].cross(&kk[1]) * (h * h / 8.0))),
            _ => s.rotation * exp(&(kk[2] * c)),
        };
        *out = State {
            position: s.position + v[k - 1] * c,
            velocity: s.velocity + a[k - 1] * c,
            rotation,
            body_rate: s.body_rate + al[k - 1] * c,
        };
    }
    for (j, (p, out)) in from.loads.iter().zip(&mut stage.loads).enumerate() {
        *out = Point {
            position: p.position + view.vel_l[j][k - 1] * c,
            velocity: p.velocity + view.acc_l[j][k - 1] * c,
        };
    }
}
