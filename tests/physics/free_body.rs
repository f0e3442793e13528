//! The torque-free body (`shared/physics.md`, exact solutions 5-7): its
//! precession, its invariants, its rates as Jacobi elliptic functions and
//! the intermediate-axis flip.

use nalgebra::Vector3;
use quadframe::sim::dynamics::Model;
use quadframe::sim::elliptic::{complete_k, jacobi};
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, Simulation, State, VehicleParams};

use super::{built_in, samples, spec_with};

#[test]
fn axisymmetric_body_precesses_at_the_body_cone_rate() {
    // w3 is constant and w1 + i w2 turns at Omega_b = (J3 - Ip) w3 / Ip.
    // RKMK4 at h = 1 ms: local error ~ (h |w|)^5 ~ 1e-10 per step relative,
    // so ~1e-8 relative after 2000 steps; 1e-7 rad/s on |w| ~ 10 rad/s.
    let ip = 1.4e-5;
    let params = VehicleParams {
        inertia: [ip, ip, 2.2e-5],
        ..VehicleParams::default()
    };
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(1.0, 0.5, 10.0);
    let spec = spec_with(initial, [0.0; 4], params);
    let omega_b = (params.inertia[2] - ip) * 10.0 / ip;
    for s in samples(&spec) {
        let (c, sn) = ((omega_b * s.t).cos(), (omega_b * s.t).sin());
        let w1 = 1.0 * c - 0.5 * sn;
        let w2 = 1.0 * sn + 0.5 * c;
        let w = s.state.body_rate;
        assert!(
            (w.x - w1).abs() < 1e-7 && (w.y - w2).abs() < 1e-7,
            "t={}",
            s.t
        );
        assert!((w.z - 10.0).abs() < 1e-12);
    }
}

fn asymmetric_spin() -> RunSpec {
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(3.0, -2.0, 5.0);
    RunSpec {
        duration: 10.0,
        ..spec_with(initial, [0.0; 4], VehicleParams::default())
    }
}

#[test]
fn asymmetric_free_body_keeps_its_invariants() {
    // Energy, |J w| and R J w are invariants of the exact motion.
    // RKMK4, 10 s at h = 1 ms, |w| ~ 6 rad/s: its error per step is
    // ~(h|w|)^5 ~ 1e-11 relative and does not cancel, so allow 1e-8 over
    // 10,000 steps. LGVI keeps R J w by construction (discrete Noether):
    // only roundoff, 1e-12 after 10,000 steps; its energy error is bounded
    // and O(h^2) ~ 4e-5 relative: 1e-4.
    let model = Model::new(VehicleParams::default());
    let base = asymmetric_spin();
    for (integrator, energy_tol, momentum_tol) in [
        (Integrator::Rkmk4, 1e-8, 1e-8),
        (Integrator::Lgvi, 1e-4, 1e-12),
    ] {
        let spec = RunSpec {
            integrator,
            ..base.clone()
        };
        let run = samples(&spec);
        let e0 = model.rotational_energy(&spec.initial);
        let m0 = model.angular_momentum(&spec.initial);
        let j = model.inertia;
        for s in &run {
            let e = model.rotational_energy(&s.state);
            let m = model.angular_momentum(&s.state);
            assert!(
                (e - e0).abs() / e0 < energy_tol,
                "{integrator} energy t={}",
                s.t
            );
            assert!(
                (m - m0).norm() / m0.norm() < momentum_tol,
                "{integrator} R J w"
            );
            let body_momentum = (j * s.state.body_rate).norm();
            assert!((body_momentum - m0.norm()).abs() / m0.norm() < momentum_tol);
        }
        let stats = {
            let mut sim = Simulation::new(&spec);
            sim.by_ref().for_each(drop);
            sim.stats()
        };
        assert!(stats.energy_drift.unwrap() < energy_tol);
        assert!(stats.momentum_drift.unwrap() < momentum_tol);
    }
}

/// Landau & Lifshitz (Mechanics, section 37) for a torque-free body with
/// J1 < J2 < J3 and rates w: the amplitudes `A` of the three rates, the
/// rate `lambda` of the argument `tau = lambda t`, the parameter `m = k^2`,
/// and which case holds (`M^2 > 2 E J2`: w1 follows cn and w3 dn; below:
/// the other way round).
struct Jacobi {
    amplitude: [f64; 3],
    lambda: f64,
    m: f64,
    about_e3: bool,
}

fn jacobi_parameters(j: [f64; 3], w: Vector3<f64>) -> Jacobi {
    let [i1, i2, i3] = j;
    let two_e = i1 * w.x * w.x + i2 * w.y * w.y + i3 * w.z * w.z;
    let m2 = (i1 * w.x).powi(2) + (i2 * w.y).powi(2) + (i3 * w.z).powi(2);
    let (high, low) = (two_e * i3 - m2, m2 - two_e * i1); // both > 0
    let about_e3 = m2 > two_e * i2;
    let amplitude = [
        (high / (i1 * (i3 - i1))).sqrt(),
        if about_e3 {
            (high / (i2 * (i3 - i2))).sqrt()
        } else {
            (low / (i2 * (i2 - i1))).sqrt()
        },
        (low / (i3 * (i3 - i1))).sqrt(),
    ];
    let (lambda2, m) = if about_e3 {
        (
            (i3 - i2) * low / (i1 * i2 * i3),
            (i2 - i1) * high / ((i3 - i2) * low),
        )
    } else {
        (
            (i2 - i1) * high / (i1 * i2 * i3),
            (i3 - i2) * low / ((i2 - i1) * high),
        )
    };
    Jacobi {
        amplitude,
        lambda: lambda2.sqrt(),
        m,
        about_e3,
    }
}

/// Period of w2, `4 K(m) / lambda`.
fn intermediate_axis_period(j: [f64; 3], w: Vector3<f64>) -> f64 {
    let p = jacobi_parameters(j, w);
    4.0 * complete_k(p.m) / p.lambda
}

/// The exact rates at `t` of a run that starts with `w2 = 0` (so that the
/// argument starts at 0): `w1 = s1 A1 cn`, `w2 = s1 s3 A2 sn`, `w3 = s3 A3
/// dn` about e3 (cn and dn swapped about e1), `s_i` the signs of w1, w3.
fn jacobi_rates(j: [f64; 3], w0: Vector3<f64>, t: f64) -> Vector3<f64> {
    assert_eq!(w0.y, 0.0, "the phase is fixed by w2(0) = 0");
    let p = jacobi_parameters(j, w0);
    let (sn, cn, dn) = jacobi(p.lambda * t, p.m);
    let (s1, s3) = (w0.x.signum(), w0.z.signum());
    let (c1, c3) = if p.about_e3 { (cn, dn) } else { (dn, cn) };
    let [a1, a2, a3] = p.amplitude;
    Vector3::new(s1 * a1 * c1, s1 * s3 * a2 * sn, s3 * a3 * c3)
}

#[test]
fn asymmetric_free_body_rates_follow_jacobis_elliptic_functions() {
    // physics.md item 6. Four starts: about e3 (M^2 > 2 E J2, m = 0.013),
    // about e1 (M^2 < 2 E J2, m = 0.28), and one on each side near the
    // separatrix (m = 0.93), with both signs. RKMK4 at h = 10 ms and 5 ms
    // (h |w| <= 0.1): its error, measured 3e-10 to 6e-8 of |w0| at 10 ms,
    // must fall by 2^4 = 16 (+-20 %) on halving h, which it does only if the
    // reference is exact to well below it (a wrong amplitude, lambda or m
    // leaves an error that does not fall: ratio ~1). 2e-7 caps the 10 ms
    // error with a margin of three.
    let j = VehicleParams::default().inertia;
    for w0 in [
        Vector3::new(3.0, 0.0, 5.0),
        Vector3::new(-10.0, 0.0, 1.0),
        Vector3::new(5.1, 0.0, 1.0),
        Vector3::new(-5.5, 0.0, -1.0),
    ] {
        let worst = |dt: f64| {
            let mut initial = State::at_rest();
            initial.body_rate = w0;
            let spec = RunSpec {
                duration: 10.0,
                dt,
                ..spec_with(initial, [0.0; 4], VehicleParams::default())
            };
            samples(&spec)
                .iter()
                .map(|s| (s.state.body_rate - jacobi_rates(j, w0, s.t)).norm() / w0.norm())
                .fold(0.0, f64::max)
        };
        let p = jacobi_parameters(j, w0);
        let (coarse, fine) = (worst(1e-2), worst(5e-3));
        println!(
            "w0 = {w0:?} (m = {:.3}): error {coarse:.2e}, {fine:.2e} at h/2",
            p.m
        );
        assert!(coarse < 2e-7, "w0 = {w0:?}: {coarse:e}");
        assert!(
            (12.8..19.2).contains(&(coarse / fine)),
            "w0 = {w0:?}: ratio {}",
            coarse / fine
        );
    }
}

#[test]
fn intermediate_axis_flip_has_the_elliptic_period() {
    // The built-in flip: w2 reverses and returns with period 4K(k)/lambda.
    // Sampled at 2 kHz with linear interpolation of the zero crossings of w2
    // (slope ~ 20 rad/s per ~0.1 s there), the crossing times are good to
    // ~1e-6 s; RKMK4's phase error is ~1e-9 relative. 1e-4 relative on a
    // period of seconds is a wide but meaningful margin (a wrong inertia
    // entry shifts it by percent).
    let scenario = built_in("flip");
    let expected = intermediate_axis_period(
        scenario.spec().params.inertia,
        scenario.spec().initial.body_rate,
    );
    let spec = RunSpec {
        fps: 2000,
        duration: 2.2 * expected,
        ..scenario.spec()
    };
    let run = samples(&spec);
    let rising: Vec<f64> = run
        .windows(2)
        .filter(|p| p[0].state.body_rate.y < 0.0 && p[1].state.body_rate.y >= 0.0)
        .map(|p| {
            let (a, b) = (p[0].state.body_rate.y, p[1].state.body_rate.y);
            p[0].t + (p[1].t - p[0].t) * (-a / (b - a))
        })
        .collect();
    assert!(rising.len() >= 2, "w2 must come back up twice: {rising:?}");
    let measured = rising[1] - rising[0];
    assert!(
        (measured - expected).abs() / expected < 1e-4,
        "measured {measured} s, expected {expected} s"
    );
    // The built-in, run as it is, shows a whole flip: w2 turns over to
    // near -w2(0) and comes back past +0.9 w2(0) within its own duration.
    let w20 = scenario.spec().initial.body_rate.y;
    let own = samples(&scenario.spec());
    let over = own.iter().position(|s| s.state.body_rate.y < -0.9 * w20);
    let back = over.and_then(|k| {
        own[k..]
            .iter()
            .position(|s| s.state.body_rate.y > 0.9 * w20)
    });
    assert!(back.is_some(), "the built-in flip must turn over and back");
}

#[test]
fn a_small_perturbation_of_the_intermediate_axis_grows_at_physics_mds_rate() {
    // physics.md item 7: a perturbation of a spin w2 about e2 grows like
    // exp(sigma t), sigma = w2 sqrt((J2-J1)(J3-J2)/(J1 J3)). From w1 = 1e-6
    // rad/s the decaying mode is down by exp(-2 sigma t) ~ 6e-6 at 3 s, and
    // w1 stays below 2e-2 rad/s (1e-3 of w2) up to 5 s, so the slope of
    // ln |w1| over [3 s, 5 s] is sigma to ~1e-5; RKMK4's error is far
    // smaller. 1e-4 relative; a wrong J entry moves sigma by percent.
    let params = VehicleParams {
        gravity: 0.0,
        ..VehicleParams::default()
    };
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(1e-6, 20.0, 0.0);
    let spec = RunSpec {
        duration: 5.0,
        fps: 10,
        ..spec_with(initial, [0.0; 4], params)
    };
    let run = samples(&spec);
    let w1 = |t: f64| run[(t * 10.0).round() as usize].state.body_rate.x.abs();
    let measured = (w1(5.0) / w1(3.0)).ln() / 2.0;
    let [j1, j2, j3] = params.inertia;
    let sigma = 20.0 * ((j2 - j1) * (j3 - j2) / (j1 * j3)).sqrt();
    assert!(
        (measured / sigma - 1.0).abs() < 1e-4,
        "measured {measured} /s, expected {sigma} /s"
    );
    assert!(w1(5.0) < 2e-2, "still in the linear regime: {}", w1(5.0));
}
