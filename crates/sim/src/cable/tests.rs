//! Exact checks of the cable physics, each run with a
//! plain RK4 of [`pair_rhs`] where a run is needed. Figures printed with
//! `--nocapture`.

use nalgebra::Vector3;

use super::*;
use crate::elliptic::complete_k;

const G: f64 = 9.81;
const MQ: f64 = 0.027;
const ML: f64 = 0.010;
const L: f64 = 0.5;

fn params(gravity: f64) -> PairParams {
    PairParams {
        drone_mass: MQ,
        load_mass: ML,
        length: L,
        gravity,
    }
}

/// Level drone, total thrust `(mQ + mL) g` up: the pair's net force is zero.
fn hover_all() -> Forces {
    Forces {
        drone: Vector3::new(0.0, 0.0, -(MQ + ML) * G),
        load: Vector3::zeros(),
    }
}

fn pair(x: Vector3<f64>, v: Vector3<f64>, xl: Vector3<f64>, vl: Vector3<f64>) -> PairState {
    PairState {
        drone_position: x,
        drone_velocity: v,
        load_position: xl,
        load_velocity: vl,
    }
}

use super::rk4_step as rk4;

/// The root in `[0, h]` of the cubic Hermite through `(0, y0, d0)` and
/// `(h, y1, d1)` (error `O(h^4)`), by bisection to 1e-15 s.
fn hermite_root(h: f64, y0: f64, y1: f64, d0: f64, d1: f64) -> f64 {
    let at = |t: f64| {
        let s = t / h;
        let (h00, h10) = (
            2.0 * s * s * s - 3.0 * s * s + 1.0,
            s * s * s - 2.0 * s * s + s,
        );
        let (h01, h11) = (-2.0 * s * s * s + 3.0 * s * s, s * s * s - s * s);
        h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1
    };
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..200 {
        if hi - lo < 1e-15 {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if (at(mid) < 0.0) == (y0 < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A run of the pair: `steps` RK4 steps of `h` under constant forces.
struct Run {
    p: PairParams,
    cable: Cable,
    forces: Forces,
    h: f64,
    steps: usize,
}

impl Run {
    /// The instants at which `y(state)` falls through zero (with `dy` its
    /// rate), from `s`; and the largest relative drift of `watch(state)`
    /// from its start.
    fn falling_crossings(
        &self,
        mut s: PairState,
        y: impl Fn(&PairState) -> f64,
        dy: impl Fn(&PairState) -> f64,
        watch: impl Fn(&PairState) -> f64,
    ) -> (Vec<f64>, f64) {
        let h = self.h;
        let (mut crossings, mut drift, w0) = (Vec::new(), 0.0f64, watch(&s));
        for i in 0..self.steps {
            let (next, _) = rk4(&self.p, self.cable, Phase::Taut, &s, &self.forces, h);
            let (y0, y1) = (y(&s), y(&next));
            if y0 > 0.0 && y1 <= 0.0 {
                crossings.push(i as f64 * h + hermite_root(h, y0, y1, dy(&s), dy(&next)));
            }
            drift = drift.max(((watch(&next) - w0) / w0.abs().max(1e-300)).abs());
            s = next;
        }
        (crossings, drift)
    }
}

#[test]
fn static_hover_tension_is_the_load_weight_and_nothing_moves() {
    let p = params(G);
    let s = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, L),
        Vector3::zeros(),
    );
    let (rate, t) = pair_rhs(&p, Cable::Inextensible, Phase::Taut, &s, &hover_all());
    println!("static hover: T = {t:e} N, mL g = {:e} N", ML * G);
    assert!((t - ML * G).abs() <= 4.0 * f64::EPSILON * ML * G, "{t}");
    assert!(
        rate.drone_velocity.norm() <= 1e-14 && rate.load_velocity.norm() <= 1e-14,
        "{rate:?}"
    );
}

#[test]
fn pendulum_period_is_the_elliptic_one_and_the_centre_of_mass_stays() {
    // phi'' = -w0^2 sin(phi), w0^2 = g (mQ + mL)/(mQ L): period 4 K(k^2)/w0,
    // k = sin(phi0/2) (complete_k takes the parameter m = k^2).
    let p = params(G);
    let phi0 = 10f64.to_radians();
    let w0 = (G * (MQ + ML) / (MQ * L)).sqrt();
    let expected = 4.0 * complete_k((phi0 / 2.0).sin().powi(2)) / w0;
    assert!((expected - 1.21406).abs() < 5e-6, "{expected}");
    let r0 = Vector3::new(phi0.sin(), 0.0, phi0.cos()) * L;
    // Centre of mass at the origin: x = -mL/M r0, xL = mQ/M r0.
    let s = pair(
        -r0 * (ML / (MQ + ML)),
        Vector3::zeros(),
        r0 * (MQ / (MQ + ML)),
        Vector3::zeros(),
    );
    let h = 1e-3;
    let com_x = |s: &PairState| centre_of_mass(&p, s).xy().norm();
    let (crossings, _) = Run {
        p,
        cable: Cable::Inextensible,
        forces: hover_all(),
        h,
        steps: (1.5 * expected / h) as usize,
    }
    .falling_crossings(
        s,
        |s| s.relative_position().x,
        |s| s.relative_velocity().x,
        |_| 1.0,
    );
    assert_eq!(crossings.len(), 2, "{crossings:?}");
    let period = crossings[1] - crossings[0];
    println!(
        "pendulum: period {period:.12} s, 4K/w0 {expected:.12} s, error {:e}",
        period - expected
    );
    assert!((period - expected).abs() < 1e-9, "{period} vs {expected}");
    // The centre of mass, after the run: horizontally fixed to roundoff.
    let mut s = s;
    for _ in 0..(1.5 * expected / h) as usize {
        s = rk4(&p, Cable::Inextensible, Phase::Taut, &s, &hover_all(), h).0;
    }
    println!(
        "pendulum: centre of mass moved {:e} m horizontally",
        com_x(&s)
    );
    assert!(com_x(&s) < 1e-15, "{}", com_x(&s));
}

#[test]
fn spinning_pair_without_rotors_keeps_energy_momentum_and_tension() {
    let p = params(0.0);
    let none = Forces {
        drone: Vector3::zeros(),
        load: Vector3::zeros(),
    };
    let (drift, spin) = (Vector3::new(0.3, -0.2, 0.1), Vector3::new(0.0, 1.5, 0.8));
    let m = MQ + ML;
    let mut s = pair(
        Vector3::zeros(),
        drift - spin * (ML / m),
        Vector3::new(L, 0.0, 0.0),
        drift + spin * (MQ / m),
    );
    let tension0 = p.reduced_mass() * spin.norm_squared() / L;
    let (e0, p0) = (energy(&p, Cable::Inextensible, &s, &none), momentum(&p, &s));
    let (h, steps) = (1e-4, 60_000); // 6 s: about 3.2 turns at |w|/L = 3.4 rad/s
    let (mut de, mut dp, mut dt) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..steps {
        let (next, t) = rk4(&p, Cable::Inextensible, Phase::Taut, &s, &none, h);
        dt = dt.max(((t - tension0) / tension0).abs());
        s = next;
        de = de.max(((energy(&p, Cable::Inextensible, &s, &none) - e0) / e0).abs());
        dp = dp.max((momentum(&p, &s) - p0).norm() / p0.norm());
    }
    println!("spinning pair: relative drift energy {de:e}, momentum {dp:e}, tension {dt:e}");
    assert!(de < 1e-10 && dp < 1e-10 && dt < 1e-10, "{de} {dp} {dt}");
}

#[test]
fn slack_to_taut_jerk_is_found_to_1e12_conserves_momentum_and_loses_the_formula() {
    // Drone hovering on its own weight, load dropped from beside it at rest:
    // r(t) = (d, 0, g t^2/2), taut at t* = sqrt(2 sqrt(L^2 - d^2)/g).
    let p = params(G);
    let f = Forces {
        drone: Vector3::new(0.0, 0.0, -MQ * G),
        load: Vector3::zeros(),
    };
    let d = 0.3;
    let s = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(d, 0.0, 0.0),
        Vector3::zeros(),
    );
    let exact = (2.0 * (L * L - d * d).sqrt() / G).sqrt();
    let found = taut_instant(&p, &s, &f, 1.0).unwrap();
    let t0 = 0.28;
    let later = taut_instant(&p, &slack_motion(&p, &s, &f, t0), &f, 0.01).unwrap() + t0;
    println!(
        "jerk: t* {exact:.15} s, found {:e} s and {:e} s off",
        found - exact,
        later - exact
    );
    assert!((found - exact).abs() < 1e-12 && (later - exact).abs() < 1e-12);
    assert_eq!(taut_instant(&p, &s, &f, 0.9 * exact), None);
    let before = slack_motion(&p, &s, &f, found);
    assert!(
        (before.distance() - L).abs() < 1e-12,
        "{}",
        before.distance()
    );
    let j = jerk(&p, &before);
    let (p0, p1) = (momentum(&p, &before), momentum(&p, &j.state));
    let ke = |s: &PairState| energy(&p, Cable::Inextensible, s, &f);
    let lost = ke(&before) - ke(&j.state);
    let closing = before
        .relative_position()
        .normalize()
        .dot(&before.relative_velocity());
    let formula = 0.5 * p.reduced_mass() * closing * closing;
    println!(
        "jerk: momentum change {:e}, energy lost {lost:e} J vs {formula:e} J ({:e} rel), closing after {:e}",
        (p1 - p0).norm(),
        (lost - formula) / formula,
        j.state.stretch_rate()
    );
    assert!((p1 - p0).norm() <= 4.0 * f64::EPSILON * (MQ + ML) * before.load_velocity.norm());
    assert!(((lost - formula) / formula).abs() < 1e-12 && (j.energy_lost - formula).abs() == 0.0);
    assert!(j.state.stretch_rate().abs() < 1e-15 && j.load_impulse > 0.0);
}

#[test]
fn a_cable_taut_and_slack_again_inside_one_step_is_not_missed() {
    // r_x(t) = 0.45 + 2 t - 10 t^2: at 0.45 m at both ends of a 0.2 s step,
    // past L = 0.5 m between; first at t = (2 - sqrt 2)/20.
    let p = params(G);
    let f = Forces {
        drone: Vector3::new(20.0 * MQ, 0.0, 0.0),
        load: Vector3::zeros(),
    };
    let s = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.45, 0.0, 0.0),
        Vector3::new(2.0, 0.0, 0.0),
    );
    let end = slack_motion(&p, &s, &f, 0.2);
    assert!((end.distance() - 0.45).abs() < 1e-15);
    let found = taut_instant(&p, &s, &f, 0.2).unwrap();
    let exact = (2.0 - 2f64.sqrt()) / 20.0;
    assert!((found - exact).abs() < 1e-12, "{found} vs {exact}");
}

fn elastic() -> (PairParams, Cable, f64, f64) {
    let (k, p) = (20.0, params(G));
    (
        p,
        Cable::Elastic {
            stiffness: k,
            damping: 0.0,
        },
        (k / p.reduced_mass()).sqrt(),
        ML * G / k,
    )
}

#[test]
fn elastic_cable_oscillates_axially_at_sqrt_k_over_mu() {
    // mu delta'' = mL g - k delta: about the static stretch mL g/k at w.
    let (p, cable, w, stretch) = elastic();
    let s = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, L + 1.5 * stretch),
        Vector3::zeros(),
    );
    let expected = 2.0 * std::f64::consts::PI / w;
    let h = 1e-4;
    let (crossings, _) = Run {
        p,
        cable,
        forces: hover_all(),
        h,
        steps: (1.5 * expected / h) as usize,
    }
    .falling_crossings(
        s,
        |s| s.stretch(L) - stretch,
        PairState::stretch_rate,
        |_| 1.0,
    );
    assert_eq!(crossings.len(), 2, "{crossings:?}");
    let period = crossings[1] - crossings[0];
    println!(
        "elastic: axial period {period:.12} s, 2 pi/w {expected:.12} s, error {:e}",
        period - expected
    );
    assert!((period - expected).abs() < 1e-9);
}

#[test]
fn elastic_cable_stretched_three_times_goes_slack_at_2pi_over_3w_and_keeps_energy() {
    // delta = s (1 + 2 cos w t) from 3 s at rest: zero at w t = 2 pi/3; then
    // free flight and back. E + k delta^2/2 is conserved through both.
    let (p, cable, w, stretch) = elastic();
    let s = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, L + 3.0 * stretch),
        Vector3::zeros(),
    );
    let expected = 2.0 * std::f64::consts::PI / (3.0 * w);
    let h = 1e-5;
    let (crossings, drift) = Run {
        p,
        cable,
        forces: hover_all(),
        h,
        steps: (8.0 * expected / h) as usize,
    }
    .falling_crossings(
        s,
        |s| s.stretch(L),
        PairState::stretch_rate,
        |s| energy(&p, cable, s, &hover_all()),
    );
    println!(
        "elastic: first slack at {:.12} s, 2 pi/(3 w) {expected:.12} s, error {:e}; slack {} times, energy drift {drift:e}",
        crossings[0],
        crossings[0] - expected,
        crossings.len()
    );
    assert!((crossings[0] - expected).abs() < 1e-9);
    assert!(
        crossings.len() >= 2,
        "it comes taut again and goes slack again"
    );
    assert!(drift < 1e-9, "{drift}");
}

#[test]
fn a_state_just_past_the_length_is_slack_when_closing_and_jerks_when_separating() {
    // r_x(t) = (L + 1e-12) - t + 10 t^2 (drone pushed at -20 m/s^2 along x):
    // inside at once, back at the length at the larger root of
    // 10 t^2 - t + 1e-12 = 0, about 0.1 s; separating at the length: now.
    let p = params(G);
    let f = Forces {
        drone: Vector3::new(-20.0 * MQ, 0.0, 0.0),
        load: Vector3::zeros(),
    };
    let x0 = Vector3::new(L + 1e-12, 0.0, 0.0);
    let s = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        x0,
        Vector3::new(-1.0, 0.0, 0.0),
    );
    let disc: f64 = 1.0 - 40.0 * 1e-12;
    let exact = (1.0 + disc.sqrt()) / 20.0;
    let found = taut_instant(&p, &s, &f, 0.2).unwrap();
    assert!((found - exact).abs() < 1e-12, "{found} vs {exact}");
    let out = pair(
        Vector3::zeros(),
        Vector3::zeros(),
        x0,
        Vector3::new(1.0, 0.0, 0.0),
    );
    assert_eq!(taut_instant(&p, &out, &f, 0.2), Some(0.0));
}
