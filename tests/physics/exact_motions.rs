//! The motions with closed forms (`shared/physics.md`, exact solutions
//! 1-4), the rotor geometry and the sample grid.

use nalgebra::{Matrix3, Vector3};
use quadframe::sim::exact::ExactSolution;
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, RotorCommand, RotorLayout, State, VehicleParams, Wrench, so3};

use super::{built_in, samples, spec_with};

#[test]
fn the_built_ins_get_the_laws_of_their_physics() {
    // The exact solution is found from a spec's physics, not its name: the
    // files must state the physics they claim in their comments.
    let law = |n| {
        let e = ExactSolution::of(&built_in(n).spec());
        (e.position_law(), e.attitude_law())
    };
    let spin_e3 = Some("spin about body e3 under constant torque");
    let fixed = Some("constant thrust along a fixed axis");
    assert_eq!(law("yaw"), (fixed, spin_e3));
    assert_eq!(law("ascend"), (fixed, spin_e3));
    assert_eq!(law("hover"), (fixed, spin_e3));
    assert_eq!(law("tumble"), (Some("free fall"), None));
    assert_eq!(law("spin"), (Some("free fall"), None));
    assert_eq!(law("flip"), (Some("free fall"), None));
}

#[test]
fn free_fall_while_tumbling_is_a_parabola() {
    // Gravity is the only force, so RK4 and Stormer-Verlet integrate x
    // exactly (x is quadratic in t): only roundoff remains, ~1e-15 per step
    // on metre-sized values over ~1000 steps; 1e-12 m leaves a wide margin.
    let scenario = built_in("tumble");
    let spec = scenario.spec();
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
    let params = scenario.spec().params;
    assert!((scenario.spec().rotors.rpm_at(0.0)[0] - params.hover_rpm()).abs() < 1e-9);
    for s in samples(&scenario.spec()) {
        assert!((s.state.position - scenario.spec().initial.position).norm() < 1e-12);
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
    let spec = scenario.spec();
    let p = spec.params;
    let omega = spec.rotors.rpm_at(0.0)[0];
    let zddot = p.gravity - 4.0 * p.thrust_coefficient * omega * omega / p.mass;
    assert!(zddot < -2.0, "the scenario must climb: {zddot}");
    for s in samples(&spec) {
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
    let built = built_in("yaw").spec().rotors.rpm_at(0.0);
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
