//! The three integrators. Each maps a state to the state one step later
//! under a wrench from a [`Forcing`] source (a constant [`Wrench`] in the
//! open-loop case); none re-orthonormalises R.

use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::dynamics::{Model, Wrench};
use super::so3::{exp, hat, rodrigues_coefficients};
use super::state::State;

/// Choice of integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Runge-Kutta-Munthe-Kaas, fourth order; R stays orthogonal to roundoff.
    #[default]
    Rkmk4,
    /// The report's scheme: hold w over the step, `R+ = R exp(h hat(w))`,
    /// explicit Euler for the vectors. First order.
    LieEuler,
    /// Lee-Leok-McClamroch Lie group variational integrator: second order,
    /// keeps the free body's angular momentum to roundoff and its energy
    /// bounded over any span.
    Lgvi,
}

impl Integrator {
    /// Every integrator, default first.
    pub const ALL: [Integrator; 3] = [Integrator::Rkmk4, Integrator::LieEuler, Integrator::Lgvi];

    /// The name used in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rkmk4 => "rkmk4",
            Integrator::LieEuler => "lie-euler",
            Integrator::Lgvi => "lgvi",
        }
    }

    /// Order of accuracy of the scheme.
    pub fn order(self) -> u32 {
        match self {
            Integrator::Rkmk4 => 4,
            Integrator::LieEuler => 1,
            Integrator::Lgvi => 2,
        }
    }

    /// Advance `state` by `h` seconds under the wrench of `forcing`, asked
    /// at the stages each scheme evaluates: RKMK4 at offsets 0, h/2, h/2, h
    /// with its stage states; Lie-Euler at 0 only; LGVI at 0 and, where the
    /// forcing depends on time only ([`Forcing::depends_on_state`] false),
    /// at h for the end-of-step half kick. LGVI's end-of-step wrench of a
    /// state-dependent forcing would make the step implicit in it: the
    /// start-of-step wrench serves both halves instead (first order in the
    /// forcing's change over the step; likewise its extra force, where
    /// [`Forcing::EXTRA_FORCE`] says it has one: drag and contact). A
    /// constant [`Wrench`] gives exactly the floating-point operations of
    /// [`Integrator::step_checked`].
    /// Returns the new state and whether LGVI's solve converged.
    #[inline]
    pub fn step_forced<F: Forcing>(
        self,
        model: &Model,
        state: &State,
        forcing: &mut F,
        h: f64,
    ) -> (State, bool) {
        match self {
            Integrator::Rkmk4 => (rkmk4_step(model, state, forcing, h), true),
            Integrator::LieEuler => (lie_euler_step(model, state, forcing, h), true),
            Integrator::Lgvi => lgvi_step(model, state, forcing, h),
        }
    }

    /// Advance `state` by `h` seconds under a constant `wrench`.
    #[inline]
    pub fn step(self, model: &Model, state: &State, wrench: &Wrench, h: f64) -> State {
        self.step_checked(model, state, wrench, h).0
    }

    /// [`Integrator::step`], and whether its implicit solve converged: always
    /// true for the explicit schemes; for LGVI, false where the Newton solve
    /// for the attitude step ended (after [`LGVI_MAX_ITERATIONS`], or on a
    /// singular Jacobian) with a correction above [`LGVI_TOLERANCE`].
    #[inline]
    pub fn step_checked(
        self,
        model: &Model,
        state: &State,
        wrench: &Wrench,
        h: f64,
    ) -> (State, bool) {
        self.step_forced(model, state, &mut { *wrench }, h)
    }
}

/// Where the wrench of a step comes from: a function of the offset into
/// the step and of the (stage) state there.
pub trait Forcing {
    /// The wrench `offset` s (0 <= offset <= h) into the step, at `state`
    /// (the integrator's stage state at that offset).
    fn wrench_at(&mut self, offset: f64, state: &State) -> Wrench;

    /// True where the wrench depends on the state, not on time alone.
    fn depends_on_state(&self) -> bool;

    /// True where the forcing also puts a force on the centre of mass
    /// besides thrust and gravity ([`Forcing::load_at`]): the schemes then
    /// ask `load_at` instead of `wrench_at` and add that force. False (the
    /// default) compiles the schemes to exactly their floating-point
    /// operations without it.
    const EXTRA_FORCE: bool = false;

    /// The wrench and an inertial force on the centre of mass, N, NED
    /// (drag, contact), at `offset` and `state`; asked only where
    /// [`Forcing::EXTRA_FORCE`] is true.
    #[inline]
    fn load_at(&mut self, offset: f64, state: &State) -> (Wrench, Vector3<f64>) {
        (self.wrench_at(offset, state), Vector3::zeros())
    }
}

/// The wrench of `forcing` at `offset` and `s`, and its extra force
/// (zero, and not asked, where it has none).
#[inline(always)]
fn load<F: Forcing>(forcing: &mut F, offset: f64, s: &State) -> (Wrench, Vector3<f64>) {
    if F::EXTRA_FORCE {
        forcing.load_at(offset, s)
    } else {
        (forcing.wrench_at(offset, s), Vector3::zeros())
    }
}

/// The wrench of `forcing` at `offset` and the stage state `s`, and the
/// acceleration it gives there (with the extra force of a forcing that
/// has one: `xddot += F / m`).
#[inline(always)]
fn evaluate<F: Forcing>(
    model: &Model,
    forcing: &mut F,
    offset: f64,
    s: &State,
) -> (Wrench, Vector3<f64>) {
    if F::EXTRA_FORCE {
        let (wrench, force) = forcing.load_at(offset, s);
        let a = model.acceleration(&s.rotation, &wrench) + force / model.params.mass;
        (wrench, a)
    } else {
        let wrench = forcing.wrench_at(offset, s);
        (wrench, model.acceleration(&s.rotation, &wrench))
    }
}

/// A wrench held constant over the step.
impl Forcing for Wrench {
    #[inline]
    fn wrench_at(&mut self, _offset: f64, _state: &State) -> Wrench {
        *self
    }

    #[inline]
    fn depends_on_state(&self) -> bool {
        false
    }
}

impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error for an integrator name that is not one of [`Integrator::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown integrator `{0}`; expected one of: rkmk4, lie-euler, lgvi")]
pub struct UnknownIntegrator(pub String);

impl FromStr for Integrator {
    type Err = UnknownIntegrator;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Integrator::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| UnknownIntegrator(s.to_string()))
    }
}

/// RKMK4 for `Rdot = R hat(w)` with RK4 on x, v, w (`shared/physics.md`):
/// stage rotations `R_i = R exp(hat(s_i))` with `s2 = h/2 k1`,
/// `s3 = h/2 k2 + h^2/8 (k1 x k2)`, `s4 = h k3`, and
/// `R+ = R exp(hat(h/6 (k1 + 2k2 + 2k3 + k4) + h^2/12 (k1 x k4)))`.
#[inline]
fn rkmk4_step<F: Forcing>(model: &Model, s: &State, forcing: &mut F, h: f64) -> State {
    let half = 0.5 * h;
    let r = &s.rotation;

    let k1 = s.body_rate;
    let (w1, a1) = evaluate(model, forcing, 0.0, s);
    let al1 = model.angular_acceleration(&k1, &w1);

    let r2 = r * exp(&(k1 * half));
    let v2 = s.velocity + a1 * half;
    let k2 = s.body_rate + al1 * half;
    let s2 = stage(s.position + s.velocity * half, v2, r2, k2);
    let (w2, a2) = evaluate(model, forcing, half, &s2);
    let al2 = model.angular_acceleration(&k2, &w2);

    let r3 = r * exp(&(k2 * half + k1.cross(&k2) * (h * h / 8.0)));
    let v3 = s.velocity + a2 * half;
    let k3 = s.body_rate + al2 * half;
    let s3 = stage(s.position + v2 * half, v3, r3, k3);
    let (w3, a3) = evaluate(model, forcing, half, &s3);
    let al3 = model.angular_acceleration(&k3, &w3);

    let r4 = r * exp(&(k3 * h));
    let v4 = s.velocity + a3 * h;
    let k4 = s.body_rate + al3 * h;
    let s4 = stage(s.position + v3 * h, v4, r4, k4);
    let (w4, a4) = evaluate(model, forcing, h, &s4);
    let al4 = model.angular_acceleration(&k4, &w4);

    let sixth = h / 6.0;
    let theta = (k1 + (k2 + k3) * 2.0 + k4) * sixth + k1.cross(&k4) * (h * h / 12.0);
    State {
        position: s.position + (s.velocity + (v2 + v3) * 2.0 + v4) * sixth,
        velocity: s.velocity + (a1 + (a2 + a3) * 2.0 + a4) * sixth,
        rotation: r * exp(&theta),
        body_rate: s.body_rate + (al1 + (al2 + al3) * 2.0 + al4) * sixth,
    }
}

/// An RKMK4 stage state (`x` by RK4 from the previous stage's velocity).
#[inline]
fn stage(
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    rotation: Matrix3<f64>,
    body_rate: Vector3<f64>,
) -> State {
    State {
        position,
        velocity,
        rotation,
        body_rate,
    }
}

/// The report's first-order scheme.
#[inline]
fn lie_euler_step<F: Forcing>(model: &Model, s: &State, forcing: &mut F, h: f64) -> State {
    let (wrench, acceleration) = evaluate(model, forcing, 0.0, s);
    State {
        position: s.position + s.velocity * h,
        velocity: s.velocity + acceleration * h,
        rotation: s.rotation * exp(&(s.body_rate * h)),
        body_rate: s.body_rate + model.angular_acceleration(&s.body_rate, &wrench) * h,
    }
}

/// Most Newton iterations the LGVI attitude solve takes. Each cuts the
/// error by about `|h w|^2`, so at `|h w| < 0.3` twenty are ample.
pub const LGVI_MAX_ITERATIONS: usize = 30;

/// Largest last Newton correction, relative to `|f|`, of a solve that
/// counts as converged. The loop itself stops only at `1e-16`, below one
/// ulp, so a solve that has converged often ends its iterations trading
/// corrections of an ulp or two (about 1.4 % of the steps of a torque-free
/// spin at `h |w| = 0.006`, with last corrections near 1.3e-16 |f|); 1e-12
/// counts those as converged and leaves four orders of magnitude between
/// roundoff and a solve that is really failing (whose corrections stay at
/// a few tenths of `|f|` once `h |w|` nears 1).
pub const LGVI_TOLERANCE: f64 = 1e-12;

/// Lee, Leok & McClamroch (2005), body-frame form:
/// `h hat(J w_k) + h^2/2 hat(tau) = F J_d - J_d F^T` solved for
/// `F = exp(hat(f))`, that is `g = a J f + b f x J f` with
/// `g = h J w_k + h^2/2 tau` and Rodrigues' `a`, `b`; then `R+ = R F`,
/// `J w+ = F^T (J w_k + h/2 tau) + h/2 tau`, and Stormer-Verlet for x, v.
/// The flag says whether the solve converged (see [`LGVI_TOLERANCE`]).
#[inline]
fn lgvi_step<F: Forcing>(model: &Model, s: &State, forcing: &mut F, h: f64) -> (State, bool) {
    let j = &model.inertia;
    let (wrench, force) = load(forcing, 0.0, s);
    let tau = wrench.torque;
    let momentum_half = j * s.body_rate + tau * (0.5 * h);
    let g = momentum_half * h;

    let mut f = model.inertia_inv * g;
    let mut converged = false;
    for _ in 0..LGVI_MAX_ITERATIONS {
        let (a, b) = rodrigues_coefficients(f.norm_squared());
        let jf = j * f;
        let residual = g - (jf * a + f.cross(&jf) * b);
        // Jacobian of J f + f x J f / 2, the residual's leading terms.
        let jacobian: Matrix3<f64> = j + (hat(&f) * j - hat(&jf)) * 0.5;
        let Some(correction) = jacobian.lu().solve(&residual) else {
            break;
        };
        f += correction;
        let (size, scale) = (correction.norm(), f.norm());
        if size <= 1e-16 * scale {
            converged = true;
            break;
        }
        converged = size <= LGVI_TOLERANCE * scale;
    }
    let step_rotation = exp(&f);
    let rotation = s.rotation * step_rotation;
    // The end-of-step wrench: the forcing at h where it depends on time
    // only, else (it would be implicit) the start-of-step one, and so its
    // extra force (where it has one) likewise.
    let (end, end_force) = if forcing.depends_on_state() {
        (wrench, force)
    } else {
        load(forcing, h, s)
    };
    let momentum = step_rotation.transpose() * momentum_half + end.torque * (0.5 * h);

    let mut a0 = model.acceleration(&s.rotation, &wrench);
    let mut a1 = model.acceleration(&rotation, &end);
    if F::EXTRA_FORCE {
        a0 += force / model.params.mass;
        a1 += end_force / model.params.mass;
    }
    let next = State {
        position: s.position + s.velocity * h + a0 * (0.5 * h * h),
        velocity: s.velocity + (a0 + a1) * (0.5 * h),
        rotation,
        body_rate: model.inertia_inv * momentum,
    };
    (next, converged)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::VehicleParams;
    use crate::rotors::RotorLayout;

    fn model() -> Model {
        Model::new(VehicleParams::default())
    }

    /// Residual of Lee, Leok & McClamroch's implicit equation in its matrix
    /// form, `h hat(J w) + h^2/2 hat(tau) - (F J_d - J_d F^T)` with the
    /// nonstandard inertia `J_d = tr(J)/2 I - J`, at the `F` the step took,
    /// relative to `h |J w| + h^2/2 |tau|`. The step solves the vector form
    /// `g = a J f + b f x J f`; this is the other derivation of the same
    /// equation, so a wrong solve (or a wrong vector form) shows here.
    fn implicit_residual(model: &Model, w: Vector3<f64>, wrench: &Wrench, h: f64) -> f64 {
        let mut s = State::at_rest();
        s.body_rate = w;
        let (next, converged) = lgvi_step(model, &s, &mut { *wrench }, h);
        assert!(converged, "w={w:?} h={h}");
        let f = next.rotation; // R_k = I, so R_{k+1} = F.
        let j = model.inertia;
        let j_d = Matrix3::identity() * (0.5 * j.trace()) - j;
        let lhs = hat(&(j * w)) * h + hat(&wrench.torque) * (0.5 * h * h);
        let rhs = f * j_d - j_d * f.transpose();
        let scale = (j * w).norm() * h + wrench.torque.norm() * 0.5 * h * h;
        (lhs - rhs).amax() / scale
    }

    #[test]
    fn lgvi_step_solves_its_implicit_equation() {
        // Symptom guarded: a wrong implicit solve still keeps R J w (any F
        // does, R F F^T Pi = R Pi), so only the equation itself can see it.
        // Roundoff in F (~1e-16) times |J_d| / |J w| h, over the three
        // cases: 1e-12 holds with room; stopping Newton one iteration
        // early leaves ~|h w|^2 ~ 1e-5 (h |w| = 0.006) to 1e-2.
        let m = model();
        let params = VehicleParams::default();
        let torque = Wrench::from_rotors(
            &params,
            &RotorLayout::of(&params),
            &[15_000.0, 14_000.0, 15_500.0, 14_200.0],
        );
        for (w, wrench, h) in [
            (Vector3::new(3.0, -2.0, 5.0), Wrench::ZERO, 1e-3),
            (Vector3::new(2.0, -1.5, 4.0), torque, 1e-2),
            (Vector3::new(30.0, -20.0, 50.0), Wrench::ZERO, 1e-2),
        ] {
            let r = implicit_residual(&m, w, &wrench, h);
            assert!(r < 1e-12, "w={w:?} h={h}: relative residual {r:e}");
        }
        // The check can fail: the first Newton guess F = exp(J^-1 g) is off.
        let w = Vector3::new(30.0, -20.0, 50.0);
        let (h, j) = (1e-2, m.inertia);
        let f = exp(&(m.inertia_inv * (j * w) * h));
        let j_d = Matrix3::identity() * (0.5 * j.trace()) - j;
        let wrong =
            (hat(&(j * w)) * h - (f * j_d - j_d * f.transpose())).amax() / ((j * w).norm() * h);
        assert!(wrong > 1e-4, "{wrong:e}");
    }

    #[test]
    fn lgvi_reports_a_newton_solve_that_does_not_converge() {
        // Symptom guarded: a solve that ran out of iterations passed as a
        // good step. At h |w| = 4 rad a step the Newton iteration (with its
        // approximate Jacobian) does not settle; at 0.06 rad it does.
        let m = model();
        let mut s = State::at_rest();
        s.body_rate = Vector3::new(2.0, -1.5, 4.0);
        let (_, ok) = Integrator::Lgvi.step_checked(&m, &s, &Wrench::ZERO, 0.01);
        assert!(ok);
        s.body_rate = Vector3::new(120.0, -80.0, 200.0);
        let (_, ok) = Integrator::Lgvi.step_checked(&m, &s, &Wrench::ZERO, 0.016);
        assert!(!ok, "h |w| = 4 must not pass as converged");
        for i in [Integrator::Rkmk4, Integrator::LieEuler] {
            assert!(i.step_checked(&m, &s, &Wrench::ZERO, 0.016).1);
        }
    }
}
