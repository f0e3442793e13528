//! Exact checks of the hybrid step: taut to slack where the tension falls
//! to zero, and a whole drop-jerk-swing run's energy and momentum.

use nalgebra::Vector3;

use super::*;

const G: f64 = 9.81;
const MQ: f64 = 0.027;
const ML: f64 = 0.010;
const L: f64 = 0.5;

fn params() -> PairParams {
    PairParams {
        drone_mass: MQ,
        load_mass: ML,
        length: L,
        gravity: G,
    }
}

#[test]
fn taut_cable_goes_slack_where_the_tension_falls_to_zero_at_120_degrees() {
    // Centre of mass held (thrust (mQ + mL) g): r is a pendulum in g' =
    // g (mQ + mL)/mQ, T = mu (v^2/L + g' cos phi). From the bottom at
    // v0^2 = 3.5 g' L, energy gives v^2 = v0^2 - 2 g' L (1 - cos phi), so
    // T = 0 at cos phi = (2 g' L - v0^2)/(3 g' L) = -1/2: phi = 120 deg.
    let p = params();
    let f = Forces {
        drone: Vector3::new(0.0, 0.0, -(MQ + ML) * G),
        load: Vector3::zeros(),
    };
    let g1 = G * (MQ + ML) / MQ;
    let vr = Vector3::new((3.5 * g1 * L).sqrt(), 0.0, 0.0);
    let m = MQ + ML;
    let mut s = PairState {
        drone_position: Vector3::new(0.0, 0.0, -L * ML / m),
        drone_velocity: -vr * (ML / m),
        load_position: Vector3::new(0.0, 0.0, L * MQ / m),
        load_velocity: vr * (MQ / m),
    };
    let e0 = energy(&p, Cable::Inextensible, &s, &f);
    let h = 1e-3;
    for _ in 0..2000 {
        let start = s;
        let at = |t: f64| {
            taut_tension(
                &p,
                &rk4_step(&p, Cable::Inextensible, Phase::Taut, &start, &f, t).0,
                &f,
            )
        };
        if let Some(t) = slack_instant(at, h) {
            let event = rk4_step(&p, Cable::Inextensible, Phase::Taut, &start, &f, t).0;
            let r = event.relative_position();
            let cos_phi = r.z / r.norm();
            let de = (energy(&p, Cable::Inextensible, &event, &f) - e0) / e0;
            println!("taut to slack: cos phi {cos_phi:.15} (exact -0.5), energy drift {de:e}");
            assert!((cos_phi + 0.5).abs() < 1e-9, "{cos_phi}");
            let step = hybrid_step(&p, Phase::Taut, &start, &f, h);
            assert_eq!(
                (step.phase, step.events, step.energy_lost),
                (Phase::Slack, 1, 0.0)
            );
            return;
        }
        s = rk4_step(&p, Cable::Inextensible, Phase::Taut, &s, &f, h).0;
    }
    panic!("the cable never went slack");
}

#[test]
fn dropped_load_jerks_taut_loses_the_formula_and_the_world_keeps_its_books() {
    // Drone hovering on its own weight, load dropped from 0.3 m beside it:
    // taut at t* = sqrt(2 sqrt(L^2 - d^2)/g) closing at q.(vL - v) =
    // (g t*^2/2)(g t*)/L. Then the pair swings and falls: the net force is
    // mL g e3, so p(t) = mL g t e3, and E(t) + lost = E(0) (= 0),
    // checked relative to mL g L.
    let p = params();
    let f = Forces {
        drone: Vector3::new(0.0, 0.0, -MQ * G),
        load: Vector3::zeros(),
    };
    let d = 0.3;
    let mut s = PairState {
        drone_position: Vector3::zeros(),
        drone_velocity: Vector3::zeros(),
        load_position: Vector3::new(d, 0.0, 0.0),
        load_velocity: Vector3::zeros(),
    };
    let t_star = (2.0 * (L * L - d * d).sqrt() / G).sqrt();
    let closing = (G * t_star * t_star / 2.0) * (G * t_star) / L;
    let formula = 0.5 * p.reduced_mass() * closing * closing;
    let e0 = energy(&p, Cable::Inextensible, &s, &f);
    let (h, steps) = (1e-3, 1000);
    let (mut phase, mut lost, mut events, mut worst) =
        (Phase::Slack, 0.0, 0, (0.0f64, 0.0f64, 0.0f64));
    for i in 1..=steps {
        let step = hybrid_step(&p, phase, &s, &f, h);
        (s, phase, lost, events) = (
            step.state,
            step.phase,
            lost + step.energy_lost,
            events + step.events,
        );
        if step.events > 0 {
            assert!(
                ((i - 1) as f64 * h) < t_star && t_star <= i as f64 * h,
                "jerk in step {i}"
            );
        }
        let t = i as f64 * h;
        let de = ((energy(&p, Cable::Inextensible, &s, &f) + lost - e0) / (ML * G * L)).abs();
        let dp = (momentum(&p, &s) - Vector3::new(0.0, 0.0, ML * G * t)).norm() / (ML * G * t);
        let dl = if phase == Phase::Taut {
            (s.distance() - L).abs()
        } else {
            0.0
        };
        worst = (worst.0.max(de), worst.1.max(dp), worst.2.max(dl));
    }
    println!(
        "drop: lost {lost:e} J vs formula {formula:e} J ({:e} rel); {events} events; worst energy {:e}, momentum {:e}, length {:e} m",
        (lost - formula) / formula,
        worst.0,
        worst.1,
        worst.2
    );
    assert_eq!((phase, events), (Phase::Taut, 1));
    assert!(((lost - formula) / formula).abs() < 1e-12);
    assert!(
        worst.0 < 1e-10 && worst.1 < 1e-12 && worst.2 < 1e-10,
        "{worst:?}"
    );
}
