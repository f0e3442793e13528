//! The relaxed hover on three rotors: the exact steady
//! state of `quadframe::sim::environment::relaxed`, run by the real
//! integrator, and its solution's balances by the torque rows of
//! `shared/physics.md`.

use nalgebra::Vector3;
use quadframe::sim::environment::relaxed::{
    DEFAULT_RATIO, RelaxedHover, RelaxedHoverError, thrust_shares,
};
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, VehicleParams};

use super::{built_in, samples, spec_with};

fn solved(lost: usize, ratio: f64) -> RelaxedHover {
    RelaxedHover::solve(&VehicleParams::default(), lost, ratio).expect("a relaxed hover")
}

/// The run of the exact steady state from `start`, RKMK4 at the default
/// dt (1 ms), 10 s, sampled at 50 Hz.
fn steady_run(hover: &RelaxedHover, start: Vector3<f64>) -> RunSpec {
    RunSpec {
        duration: 10.0,
        ..spec_with(hover.state_at(start), hover.rpm, VehicleParams::default())
    }
}

#[test]
fn relaxed_hover_keeps_body_rates_and_altitude_constant_over_10_s() {
    // In the steady state wdot = 0 to roundoff, so every RKMK4 stage has the
    // same w and R advances by exp(h hat(w)), which keeps R^T e3; the thrust's
    // vertical part is then F n3 = m g each stage, so z has no truncation
    // error either. What is left is roundoff (~1e-16 per step) and the
    // state's own instability (growth 0.054/s: a factor 1.7 over 10 s), far
    // below 1e-9. The horizontal circle does carry RK4's truncation error,
    // at most ~(omega h)^5 r / 120 ~ 2e-12 m a step, 2e-8 m over 10,000
    // steps (1.3e-9 m measured): 1e-7 m.
    for lost in 1..=4 {
        let hover = solved(lost, DEFAULT_RATIO);
        let start = Vector3::new(0.5, -0.25, -1.0);
        let spec = steady_run(&hover, start);
        assert_eq!(spec.integrator, Integrator::Rkmk4);
        let centre = start + hover.to_centre;
        let run = samples(&spec);
        assert_eq!(run.len(), 501);
        let w0 = hover.body_rate();
        let (mut rate_err, mut z_err, mut axis_err, mut radius_err) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for s in &run {
            rate_err = rate_err.max((s.state.body_rate - w0).amax());
            z_err = z_err.max((s.state.position.z - start.z).abs());
            let down = s.state.rotation.transpose() * Vector3::z();
            axis_err = axis_err.max((down - hover.axis).amax());
            let r = (s.state.position - centre).xy().norm();
            radius_err = radius_err.max((r - hover.radius).abs());
        }
        eprintln!(
            "rotor {lost} lost: |w - w0| {rate_err:e} rad/s, |z - z0| {z_err:e} m, axis {axis_err:e}, radius {radius_err:e} m over 10 s"
        );
        assert!(
            rate_err < 1e-9,
            "rotor {lost}: body rate off by {rate_err:e}"
        );
        assert!(z_err < 1e-9, "rotor {lost}: altitude off by {z_err:e}");
        assert!(
            axis_err < 1e-9,
            "rotor {lost}: spin axis off by {axis_err:e}"
        );
        assert!(
            radius_err < 1e-7,
            "rotor {lost}: circle radius off by {radius_err:e}"
        );
        // The body really spins: about 77 turns in 10 s at the default ratio.
        assert!(hover.omega.abs() * 10.0 > 400.0);
        let last = run.last().unwrap();
        assert!(last.state.orthogonality_error() < 1e-12);
    }
}

#[test]
fn relaxed_hover_balances_torque_and_weight_to_roundoff_by_the_torque_rows() {
    // The rows of shared/physics.md, written out, not the crate's wrench.
    let p = VehicleParams::default();
    let a = p.arm_length / 2f64.sqrt();
    let j = p.inertia_matrix();
    for lost in 1..=4 {
        for ratio in [1.96, DEFAULT_RATIO, 1.98, 1.99] {
            let h = solved(lost, ratio);
            let t = h.rpm.map(|r| p.thrust_coefficient * r * r);
            let m = h.rpm.map(|r| p.moment_coefficient * r * r);
            let tau = Vector3::new(
                a * ((t[1] + t[2]) - (t[0] + t[3])),
                a * ((t[0] + t[1]) - (t[2] + t[3])),
                (m[1] + m[3]) - (m[0] + m[2]),
            );
            let w = h.body_rate();
            let torque = (tau - w.cross(&(j * w))).norm() / tau.norm();
            let weight = p.mass * p.gravity;
            let total: f64 = t.iter().sum();
            let vertical = (total * h.axis.z - weight).abs() / weight;
            assert!(
                torque < 1e-14,
                "rotor {lost}, ratio {ratio}: torque {torque:e}"
            );
            assert!(
                vertical < 1e-14,
                "rotor {lost}, ratio {ratio}: vertical {vertical:e}"
            );
            let own = h.residuals(&p);
            assert!(own.torque < 1e-14 && own.vertical < 1e-14, "{own:?}");
            // The thrust split asked for: lost 0, beside equal, opposite ratio.
            let shares = thrust_shares(lost, ratio);
            let beside = t[lost % 4];
            for i in 0..4 {
                assert!((t[i] - shares[i] * beside).abs() < 1e-15 * beside, "{t:?}");
            }
            assert_eq!(h.rpm[lost - 1], 0.0);
            // R^T e3 = n, and the start velocity is the circle's.
            assert!((h.rotation.transpose() * Vector3::z() - h.axis).amax() < 1e-16);
            assert!((h.velocity.norm() - h.speed).abs() < 1e-15);
            assert!((h.speed - h.radius * h.omega.abs()).abs() < 1e-15);
            assert!(h.velocity.dot(&h.to_centre).abs() < 1e-18);
        }
    }
}

#[test]
fn relaxed_hover_is_the_same_whichever_rotor_is_lost() {
    // Mirror (y -> -y) maps rotor 1 to 2 and 3 to 4 and reverses the spins;
    // a half turn about e3 maps 1 to 3 and 2 to 4. J is unchanged by both,
    // so omega, the tilt and the stability are the same for each rotor.
    let p = VehicleParams::default();
    let two = solved(2, DEFAULT_RATIO);
    let growth = two.growth_rate(&p);
    eprintln!(
        "rotor 2 lost: rpm {:?}, omega {} rad/s, axis {:?}, tilt {} deg, radius {} m, speed {} m/s, growth {growth} 1/s",
        two.rpm,
        two.omega,
        two.axis,
        two.tilt_deg(),
        two.radius,
        two.speed
    );
    assert!(growth > 0.0 && growth < 0.1, "{growth}");
    for lost in 1..=4 {
        let h = solved(lost, DEFAULT_RATIO);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        assert!(
            close(h.omega.abs(), two.omega.abs()),
            "{} {}",
            h.omega,
            two.omega
        );
        assert!(close(h.axis.z, two.axis.z));
        assert!(close(h.radius, two.radius));
        assert!(close(h.growth_rate(&p), growth));
        let mut speeds = h.rpm;
        speeds.sort_by(f64::total_cmp);
        let mut expected = two.rpm;
        expected.sort_by(f64::total_cmp);
        for (s, e) in speeds.iter().zip(expected) {
            assert!((s - e).abs() <= 1e-9 * e, "{speeds:?} {expected:?}");
        }
    }
}

#[test]
fn a_bad_ratio_or_rotor_has_no_relaxed_hover() {
    let p = VehicleParams::default();
    for ratio in [-0.5, f64::NAN, f64::INFINITY, 1e3] {
        assert_eq!(
            RelaxedHover::solve(&p, 2, ratio)
                .map(|_| ())
                .map_err(|e| matches!(e, RelaxedHoverError::Ratio(_))),
            Err(true),
            "ratio {ratio}"
        );
    }
    // Mueller & D'Andrea's 0.5 needs their body's aerodynamic yaw drag: here
    // the yaw torque must come from J2 - J1 alone, which needs a spin axis
    // 89 degrees from the vertical and seven times the rotors' top speed.
    match RelaxedHover::solve(&p, 2, 0.5) {
        Err(RelaxedHoverError::TooFast { rpm, tilt_deg, .. }) => {
            assert!(rpm > 100_000.0 && tilt_deg > 85.0, "{rpm} {tilt_deg}");
        }
        other => panic!("expected too fast, got {other:?}"),
    }
    // Two rotors beside (ratio 0): their torque is pure yaw, along a principal
    // axis, which no steady spin balances; ratio 2 cancels the yaw torque, and
    // then the axis is e3 and the gyroscopic torque zero.
    for ratio in [0.0, 2.0] {
        assert_eq!(
            RelaxedHover::solve(&p, 2, ratio),
            Err(RelaxedHoverError::NoBalance { ratio })
        );
    }
    for lost in [0, 5] {
        assert_eq!(
            RelaxedHover::solve(&p, lost, DEFAULT_RATIO),
            Err(RelaxedHoverError::Rotor(lost))
        );
    }
    // A body with J1 = J2 has no yaw torque to spare at any ratio but 2.
    let round = VehicleParams {
        inertia: [1.4e-5, 1.4e-5, 2.2e-5],
        ..p
    };
    for ratio in [0.5, 1.5, 1.97, 2.0] {
        assert!(
            RelaxedHover::solve(&round, 2, ratio).is_err(),
            "ratio {ratio}"
        );
    }
    // The speed limit is the vehicle's top speed given.
    assert!(matches!(
        RelaxedHover::solve_within(&p, 2, DEFAULT_RATIO, 20_000.0),
        Err(RelaxedHoverError::TooFast { rotor: 4, .. })
    ));
    assert!(RelaxedHover::solve_within(&p, 2, DEFAULT_RATIO, 0.0).is_err());
}

#[test]
fn the_relaxed_hover_built_in_starts_in_the_exact_steady_state() {
    let scenario = built_in("relaxed-hover");
    let spec = scenario.spec();
    let hover = solved(2, DEFAULT_RATIO);
    let start = spec.initial.position;
    assert_eq!(spec.initial, hover.state_at(start));
    assert_eq!(spec.rotors.rpm_at(0.0), hover.rpm);
    assert_eq!(spec.rotors.rpm_at(spec.duration), hover.rpm);
    assert_eq!(spec.environment.health, Some(hover.health()));
    assert!(spec.controller.is_none());
    let w0 = hover.body_rate();
    for s in samples(&spec) {
        assert!((s.state.body_rate - w0).amax() < 1e-9, "t={}", s.t);
        assert!((s.state.position.z - start.z).abs() < 1e-9, "t={}", s.t);
    }
}
