//! Tracking checks of the geometric controller along moving references: the
//! feedforward against differences of Rd, closed-loop tracking of a circle
//! and a figure eight (with and without feedforward), and the rotor limits.

use nalgebra::Vector3;

use super::tests::{crazyflie, on_reference};
use super::*;
use crate::control::reference::{Reference, YawLaw};
use crate::integrator::Integrator;

#[test]
fn desired_rate_and_its_derivative_are_the_derivatives_of_the_desired_attitude() {
    // On the reference (zero errors), wd = vee(Rd^T Rd') and
    // wd_dot = d/dt wd: compared with central differences at d = 1e-5 s,
    // whose error d^2/6 |wd'''| ~ 1e-10 sets the 1e-8 bound.
    let params = VehicleParams::default();
    let gains = GeometricGains::default_for(&params);
    let references = [
        Reference::Circle {
            centre: [0.0, 0.0],
            radius: 1.0,
            period: 4.0,
            z: -1.0,
            yaw: YawLaw::Tangent,
        },
        Reference::FigureEight {
            centre: [0.0, 0.0],
            half_length: 1.0,
            half_width: 0.6,
            period: 5.0,
            z: -1.0,
            yaw: YawLaw::Fixed(0.3),
        },
    ];
    let d = 1e-5;
    for reference in references {
        let desired = |t: f64| {
            let flat = reference.at(t);
            geometric(
                &params,
                &gains,
                &on_reference(&params, &gains, &flat),
                &flat,
            )
        };
        for n in 0..25 {
            let t = 0.21 * n as f64;
            let (lo, mid, hi) = (desired(t - d), desired(t), desired(t + d));
            let rd_dot = (hi.desired - lo.desired) / (2.0 * d);
            let wd = crate::so3::vee(&(mid.desired.transpose() * rd_dot));
            assert!(
                (wd - mid.desired_rate).norm() < 1e-8,
                "t {t}: {wd} vs {}",
                mid.desired_rate
            );
            let wd_dot = (hi.desired_rate - lo.desired_rate) / (2.0 * d);
            assert!((wd_dot - mid.desired_rate_dot).norm() < 1e-7, "t {t}");
        }
    }
}

/// Flies `reference` from the exact state on it for `span` s at step `h`;
/// returns the largest position error. Without `feedforward` the moment is
/// recomputed with `wd = wd_dot = 0`.
fn track(reference: &Reference, h: f64, span: f64, feedforward: bool) -> f64 {
    let (params, model) = crazyflie();
    let gains = GeometricGains::default_for(&params);
    let mut state = on_reference(&params, &gains, &reference.at(0.0));
    let mut worst = 0.0f64;
    for n in 1..=(span / h).round() as usize {
        let command = geometric(&params, &gains, &state, &reference.at((n - 1) as f64 * h));
        let mut wrench = command.wrench();
        if !feedforward {
            let zero = Vector3::zeros();
            let (moment, _, _) = attitude_moment(
                &params,
                &gains,
                &state.rotation,
                &state.body_rate,
                &command.desired,
                &zero,
                &zero,
            );
            wrench.torque = moment;
        }
        state = Integrator::Rkmk4.step(&model, &state, &wrench, h);
        worst = worst.max((state.position - reference.at(n as f64 * h).position).norm());
    }
    worst
}

#[test]
fn circle_with_full_feedforward_is_tracked_to_roundoff() {
    // On a circle with tangent heading, thrust, body rate and moment are
    // constant in the body frame, so the hold is exact: from the exact
    // initial state the error stays at roundoff (measured 1.4e-13 m at the
    // 500 Hz step, 4e-14 at 1 kHz). Without the feedforward the attitude
    // lags the turning Rd: 4.6e-2 m, whatever the step.
    let circle = Reference::Circle {
        centre: [0.0, 0.0],
        radius: 1.0,
        period: 4.0,
        z: -1.0,
        yaw: YawLaw::Tangent,
    };
    for h in [2e-3, 1e-3] {
        let with = track(&circle, h, 4.0, true);
        let without = track(&circle, h, 4.0, false);
        assert!(with < 1e-9, "h {h}: {with:e}");
        assert!(without > 1e-2, "h {h}: {without:e}");
    }
}

#[test]
fn figure_eight_with_full_feedforward_is_tracked_to_the_first_order_hold_error() {
    // On the eight the command changes along the path, so holding it over
    // the step costs O(h): measured 5.9e-5 m at 2 ms, 2.9e-5 m at 1 ms
    // (ratio 2 within 5 %). Without feedforward: 9.4e-2 m at either step.
    let eight = Reference::FigureEight {
        centre: [0.0, 0.0],
        half_length: 1.0,
        half_width: 0.6,
        period: 5.0,
        z: -1.0,
        yaw: YawLaw::Tangent,
    };
    let coarse = track(&eight, 2e-3, 5.0, true);
    let fine = track(&eight, 1e-3, 5.0, true);
    let without = track(&eight, 1e-3, 5.0, false);
    assert!((coarse / fine - 2.0).abs() < 0.1, "{coarse:e} {fine:e}");
    assert!(coarse < 1e-4 && without > 5e-2, "{coarse:e} {without:e}");
}

#[test]
fn default_gains_keep_the_test_paths_inside_the_rotor_limits() {
    // The command on the circle and eight above, turned into rotor speeds by
    // the mixer (the exact inverse of `Wrench::from_rotors`), is met in full
    // strictly inside 0..21,702 rpm (gym-pybullet-drones' Crazyflie limit).
    use crate::control::mixer::{Mixer, RotorLimits};
    use crate::rotors::RotorLayout;
    let params = VehicleParams::default();
    let gains = GeometricGains::default_for(&params);
    let limits = RotorLimits::CRAZYFLIE_2;
    let mixer = Mixer::new(&params, &RotorLayout::of(&params), limits)
        .expect("the Crazyflie's X layout mixes");
    let paths = [
        Reference::Circle {
            centre: [0.0, 0.0],
            radius: 1.0,
            period: 4.0,
            z: -1.0,
            yaw: YawLaw::Tangent,
        },
        Reference::FigureEight {
            centre: [0.0, 0.0],
            half_length: 1.0,
            half_width: 0.6,
            period: 5.0,
            z: -1.0,
            yaw: YawLaw::Tangent,
        },
    ];
    for path in paths {
        for n in 0..100 {
            let flat = path.at(0.05 * n as f64);
            let command = geometric(
                &params,
                &gains,
                &on_reference(&params, &gains, &flat),
                &flat,
            );
            let mixed = mixer.mix(&command.wrench());
            assert_eq!(mixed.saturated, [false; 4], "{path:?} n {n}: {mixed:?}");
            for rpm in mixed.rpm {
                assert!(
                    rpm > limits.min_rpm && rpm < limits.max_rpm,
                    "{path:?} n {n}: {rpm}"
                );
            }
        }
    }
}
