//! The physics against the exact solutions of `shared/physics.md`, through
//! the public API. Each tolerance says why it is what it is.

use nalgebra::{Matrix3, Vector3};
use quadframe::scenario::Scenario;
use quadframe::sim::dynamics::Model;
use quadframe::sim::run::RunSpec;
use quadframe::sim::{
    Integrator, RotorCommand, RotorLayout, Sample, Simulation, State, VehicleParams, Wrench, so3,
};

/// Every sample of a run; panics if the run fails.
fn samples(spec: &RunSpec) -> Vec<Sample> {
    Simulation::new(spec)
        .collect::<Result<Vec<_>, _>>()
        .expect("run stays finite")
}

fn built_in(name: &str) -> Scenario {
    Scenario::built_in(name)
        .expect("built-in exists")
        .expect("built-in parses")
}

fn spec_with(initial: State, rotors: [f64; 4], params: VehicleParams) -> RunSpec {
    RunSpec {
        params,
        initial,
        rotors: RotorCommand::Constant(rotors),
        integrator: Integrator::Rkmk4,
        duration: 2.0,
        dt: 0.001,
        fps: 50,
    }
}

#[test]
fn free_fall_while_tumbling_is_a_parabola() {
    // Gravity is the only force, so RK4 and Stormer-Verlet integrate x
    // exactly (x is quadratic in t): only roundoff remains, ~1e-15 per step
    // on metre-sized values over ~1000 steps; 1e-12 m leaves a wide margin.
    let scenario = built_in("tumble");
    let spec = &scenario.spec;
    let g = Vector3::new(0.0, 0.0, spec.params.gravity);
    for integrator in [Integrator::Rkmk4, Integrator::Lgvi] {
        let spec = RunSpec {
            integrator,
            ..spec.clone()
        };
        let run = samples(&spec);
        assert_eq!(run.len() as u64, spec.sample_count());
        for s in &run {
            let exact = spec.initial.position + spec.initial.velocity * s.t + g * (0.5 * s.t * s.t);
            let err = (s.state.position - exact).norm();
            assert!(err < 1e-12, "{integrator} t={}: {err}", s.t);
        }
        // The tumble is a real tumble: the attitude moved a lot.
        let last = run.last().unwrap();
        assert!(so3::angle(&last.state.rotation) > 1.0);
    }
}

#[test]
fn hover_at_exact_speed_holds_everything_still() {
    // The built-in writes Omega_h to the last digit: the residual vertical
    // acceleration is at the 1e-16 relative level (~1e-15 m/s^2), so over
    // 3 s the drift is far below 1e-12 m.
    let scenario = built_in("hover");
    let params = scenario.spec.params;
    assert!((scenario.spec.rotors.rpm_at(0.0)[0] - params.hover_rpm()).abs() < 1e-9);
    for s in samples(&scenario.spec) {
        assert!((s.state.position - scenario.spec.initial.position).norm() < 1e-12);
        assert!(s.state.velocity.norm() < 1e-12);
        assert_eq!(s.state.rotation, Matrix3::identity());
        assert_eq!(s.state.body_rate, Vector3::zeros());
    }
}

#[test]
fn balanced_ascent_climbs_at_constant_acceleration_without_rotating() {
    // Constant acceleration again: exact for RK4 up to roundoff (1e-12 m on
    // a ~10 m climb is 1e-13 relative).
    let scenario = built_in("ascend");
    let spec = &scenario.spec;
    let p = spec.params;
    let omega = spec.rotors.rpm_at(0.0)[0];
    let zddot = p.gravity - 4.0 * p.thrust_coefficient * omega * omega / p.mass;
    assert!(zddot < -2.0, "the scenario must climb: {zddot}");
    for s in samples(spec) {
        let z = spec.initial.position.z + 0.5 * zddot * s.t * s.t;
        assert!((s.state.position.z - z).abs() < 1e-12, "t={}", s.t);
        assert_eq!(s.state.position.x, 0.0);
        assert_eq!(s.state.position.y, 0.0);
        assert_eq!(s.state.rotation, Matrix3::identity());
        assert_eq!(s.state.body_rate, Vector3::zeros());
    }
}

#[test]
fn constant_yaw_torque_is_exact_for_rkmk4() {
    // w = (0,0,tau3 t/J3) is linear in t and the yaw angle quadratic, both
    // integrated exactly by RK4; RKMK4's rotation update is then exact too
    // (w stays parallel to e3, so all commutators vanish). Only roundoff
    // remains: 1e-12 relative on w3 and 1e-11 rad on an angle of ~20 rad.
    let p = VehicleParams::default();
    let b = 14_600.0f64;
    let a = (p.mass * p.gravity / (2.0 * p.thrust_coefficient) - b * b).sqrt();
    let mut initial = State::at_rest();
    initial.position = Vector3::new(1.0, -2.0, -3.0);
    let spec = RunSpec {
        duration: 3.0,
        ..spec_with(initial, [a, b, a, b], p)
    };
    let tau3 = 2.0 * p.moment_coefficient * (b * b - a * a);
    let j3 = p.inertia[2];
    for s in samples(&spec) {
        let w3 = tau3 * s.t / j3;
        let yaw = tau3 * s.t * s.t / (2.0 * j3);
        assert!((s.state.body_rate.z - w3).abs() <= 1e-12 * w3.abs().max(1.0));
        assert!(s.state.body_rate.x == 0.0 && s.state.body_rate.y == 0.0);
        let exact = so3::exp(&Vector3::new(0.0, 0.0, yaw));
        let err = so3::angle(&(exact.transpose() * s.state.rotation));
        assert!(err < 1e-11, "t={} attitude error {err}", s.t);
        assert!((s.state.position - initial.position).norm() < 1e-12);
    }
    // The built-in yaw scenario is this case.
    let built = built_in("yaw").spec.rotors.rpm_at(0.0);
    assert!((built[0] - a).abs() < 1e-9 && built[1] == b);
}

#[test]
fn lie_euler_yaw_error_is_minus_a_h_t_over_2() {
    // physics.md: under a constant yaw acceleration a the report's scheme
    // lags by exactly a h t / 2 (Euler on a linear w3 sums a left Riemann
    // sum). Exact up to roundoff: 1e-9 rad on ~20 rad.
    let p = VehicleParams::default();
    let b = 14_600.0f64;
    let a_rpm = (p.mass * p.gravity / (2.0 * p.thrust_coefficient) - b * b).sqrt();
    let spec = RunSpec {
        integrator: Integrator::LieEuler,
        ..spec_with(State::at_rest(), [a_rpm, b, a_rpm, b], p)
    };
    let accel = 2.0 * p.moment_coefficient * (b * b - a_rpm * a_rpm) / p.inertia[2];
    let h = spec.step();
    for s in samples(&spec) {
        let yaw_numeric = so3::to_euler_zyx(&s.state.rotation)[2];
        let yaw_exact = accel * s.t * s.t / 2.0 - accel * h * s.t / 2.0;
        let wrapped = (yaw_numeric - yaw_exact + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        assert!(wrapped.abs() < 1e-9, "t={}: {wrapped}", s.t);
    }
}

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

/// Complete elliptic integral of the first kind K(k), by the
/// arithmetic-geometric mean: `K = pi / (2 AGM(1, sqrt(1 - k^2)))`.
fn elliptic_k(k2: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k2).sqrt());
    for _ in 0..60 {
        let (an, bn) = (0.5 * (a + b), (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Period of w2 for a torque-free body with J1 < J2 < J3 (Landau & Lifshitz
/// section 37): `4 K(k) / lambda`, with k and lambda from E and M^2.
fn intermediate_axis_period(j: [f64; 3], w: Vector3<f64>) -> f64 {
    let [i1, i2, i3] = j;
    let two_e = i1 * w.x * w.x + i2 * w.y * w.y + i3 * w.z * w.z;
    let m2 = (i1 * w.x).powi(2) + (i2 * w.y).powi(2) + (i3 * w.z).powi(2);
    let (lambda2, k2) = if m2 > two_e * i2 {
        (
            (i3 - i2) * (m2 - two_e * i1) / (i1 * i2 * i3),
            (i2 - i1) * (two_e * i3 - m2) / ((i3 - i2) * (m2 - two_e * i1)),
        )
    } else {
        (
            (i2 - i1) * (two_e * i3 - m2) / (i1 * i2 * i3),
            (i3 - i2) * (m2 - two_e * i1) / ((i2 - i1) * (two_e * i3 - m2)),
        )
    };
    4.0 * elliptic_k(k2) / lambda2.sqrt()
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
        scenario.spec.params.inertia,
        scenario.spec.initial.body_rate,
    );
    let spec = RunSpec {
        fps: 2000,
        duration: 2.2 * expected,
        ..scenario.spec.clone()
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
    // physics.md's growth rate of a small perturbation sets the time scale.
    let [j1, j2, j3] = spec.params.inertia;
    let growth = 20.0 * ((j2 - j1) * (j3 - j2) / (j1 * j3)).sqrt();
    assert!(
        expected * growth > 4.0,
        "a flip takes several e-folding times"
    );
    // The built-in shows at least one whole flip in its own duration.
    assert!(scenario.spec.duration > expected);
}

/// Error of a run's final state against a reference: attitude angle (rad)
/// plus body-rate (rad/s, scaled by 0.01 s) plus position (m, by 1/s^0).
fn final_error(a: &Sample, b: &Sample) -> f64 {
    so3::angle(&(a.state.rotation.transpose() * b.state.rotation))
        + (a.state.body_rate - b.state.body_rate).norm() * 0.01
        + (a.state.position - b.state.position).norm()
}

#[test]
fn convergence_orders_match_each_scheme() {
    // A run that exercises everything: thrust, torque on all three axes,
    // an asymmetric rate. Errors at h = 10 ms and 5 ms against RKMK4 at
    // h/64 of the smaller; halving h divides the error by 2^p. Bands are
    // +-20% around 16 (RKMK4) and +-12% around 4 and 2: wide enough for
    // the higher-order terms at these steps, narrow enough to tell the
    // orders apart.
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(2.0, -1.5, 4.0);
    initial.velocity = Vector3::new(1.0, 0.0, -2.0);
    let base = RunSpec {
        params: VehicleParams::default(),
        initial,
        rotors: RotorCommand::Constant([15_000.0, 14_000.0, 15_500.0, 14_200.0]),
        integrator: Integrator::Rkmk4,
        duration: 1.0,
        dt: 0.01,
        fps: 10,
    };
    let last = |spec: &RunSpec| *samples(spec).last().unwrap();
    let reference = last(&RunSpec {
        dt: 0.005 / 64.0,
        ..base.clone()
    });
    for (integrator, expected, band) in [
        (Integrator::Rkmk4, 16.0, 0.2),
        (Integrator::Lgvi, 4.0, 0.12),
        (Integrator::LieEuler, 2.0, 0.12),
    ] {
        let coarse = last(&RunSpec {
            integrator,
            ..base.clone()
        });
        let fine = last(&RunSpec {
            integrator,
            dt: 0.005,
            ..base.clone()
        });
        let ratio = final_error(&coarse, &reference) / final_error(&fine, &reference);
        println!("{integrator}: error ratio on halving h = {ratio:.3}");
        assert!(
            (ratio / expected - 1.0).abs() < band,
            "{integrator}: ratio {ratio}, expected about {expected}"
        );
    }
}

#[test]
fn rotation_stays_orthogonal_for_a_million_steps() {
    // No re-orthonormalisation anywhere: the defect must stay at roundoff.
    // Torque-free (equal rotors) and a moderate rate, so that 1000 s stays
    // bounded even for the report's scheme, whose energy grows every step.
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(1.0, -0.7, 1.5);
    for integrator in Integrator::ALL {
        let spec = RunSpec {
            integrator,
            duration: 1000.0,
            dt: 0.001,
            fps: 1,
            ..spec_with(initial, [14_000.0; 4], VehicleParams::default())
        };
        let mut sim = Simulation::new(&spec);
        let last = sim.by_ref().last().unwrap().unwrap();
        let stats = sim.stats();
        assert_eq!(stats.steps, 1_000_000);
        let defect = last.state.orthogonality_error();
        println!("{integrator}: |R^T R - I| after 1e6 steps = {defect:.2e}");
        assert!(
            stats.max_orthogonality_error < 1e-12,
            "{integrator}: {defect:e}"
        );
    }
}

#[test]
fn torque_from_rotor_geometry_equals_the_reports_rows() {
    let p = VehicleParams::default();
    let layout = RotorLayout::of(&p);
    let d = p.arm_length / std::f64::consts::SQRT_2;
    for rpm in [
        [15_000.0, 14_000.0, 15_500.0, 14_200.0],
        [0.0, 21_000.0, 4_070.0, 9_999.0],
        [12_000.0; 4],
    ] {
        let t = rpm.map(|o| p.thrust_coefficient * o * o);
        let m = rpm.map(|o| p.moment_coefficient * o * o);
        let rows = Vector3::new(
            d * ((t[1] + t[2]) - (t[0] + t[3])),
            d * ((t[0] + t[1]) - (t[2] + t[3])),
            (m[1] + m[3]) - (m[0] + m[2]),
        );
        let w = Wrench::from_rotors(&p, &layout, &rpm);
        assert!(
            (w.torque - rows).norm() <= 1e-18 + 1e-13 * rows.norm(),
            "{rpm:?}"
        );
        assert!((w.thrust_total - t.iter().sum::<f64>()).abs() < 1e-15);
    }
}

#[test]
fn schedule_switches_speeds_at_its_points() {
    // Thrust on from t = 0.5 s: the drone falls freely until then, and the
    // step is split at 0.5 s, so RK4 stays exact on each piece.
    let p = VehicleParams::default();
    let up = 16_000.0;
    let spec = RunSpec {
        rotors: RotorCommand::Schedule(vec![
            quadframe::sim::rotors::SchedulePoint {
                t: 0.0,
                rpm: [0.0; 4],
            },
            quadframe::sim::rotors::SchedulePoint {
                t: 0.5123,
                rpm: [up; 4],
            },
        ]),
        ..spec_with(State::at_rest(), [0.0; 4], p)
    };
    let a2 = p.gravity - 4.0 * p.thrust_coefficient * up * up / p.mass;
    let t0 = 0.5123;
    for s in samples(&spec) {
        let z = if s.t <= t0 {
            0.5 * p.gravity * s.t * s.t
        } else {
            let dt = s.t - t0;
            0.5 * p.gravity * t0 * t0 + p.gravity * t0 * dt + 0.5 * a2 * dt * dt
        };
        assert!((s.state.position.z - z).abs() < 1e-12, "t={}", s.t);
        let expected_rpm = if s.t < t0 { 0.0 } else { up };
        assert_eq!(s.rotor_rpm[0], expected_rpm);
    }
}

#[test]
fn samples_fall_exactly_on_k_over_fps() {
    let spec = RunSpec {
        duration: 1.0,
        dt: 0.001,
        fps: 60,
        ..spec_with(State::at_rest(), [0.0; 4], VehicleParams::default())
    };
    // 1/60 s is not a multiple of 1 ms: the step shrinks to 1/1020 s.
    assert_eq!(spec.steps_per_sample(), 17);
    assert!(spec.step() <= 0.001);
    let run = samples(&spec);
    assert_eq!(run.len(), 61);
    for (k, s) in run.iter().enumerate() {
        assert_eq!(s.index, k as u64);
        assert_eq!(s.t, k as f64 / 60.0);
    }
}
