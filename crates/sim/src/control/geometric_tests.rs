//! Exact checks of the geometric controller: the closed loop is integrated
//! with `Integrator::Rkmk4`, the controller evaluated at the start of every
//! step and its command held over the step (zero-order hold).

use nalgebra::{Matrix3, Vector3};

use super::*;
use crate::control::reference::Reference;
use crate::dynamics::Model;
use crate::integrator::Integrator;
use crate::so3::{exp, from_euler_zyx};

pub(super) fn crazyflie() -> (VehicleParams, Model) {
    let params = VehicleParams::default();
    (params, Model::new(params))
}

/// Gains equal on all three axes, as the Lyapunov identity needs.
fn scalar_gains(params: &VehicleParams, kr: f64, kw: f64) -> GeometricGains {
    GeometricGains {
        kr: Vector3::repeat(kr),
        kw: Vector3::repeat(kw),
        ..GeometricGains::default_for(params)
    }
}

/// The state exactly on the reference at `t`: x, v from the reference,
/// `R = Rd`, `w = wd`. Rd depends on R only through the predicted `ev_dot`,
/// which vanishes once `R = Rd`, so a few passes reach the fixed point.
pub(super) fn on_reference(params: &VehicleParams, gains: &GeometricGains, flat: &Flat) -> State {
    let mut state = State {
        position: flat.position,
        velocity: flat.velocity,
        ..State::at_rest()
    };
    for _ in 0..4 {
        let command = geometric(params, gains, &state, flat);
        state.rotation = command.desired;
        state.body_rate = command.desired_rate;
    }
    state
}

#[test]
fn default_gains_are_the_published_starting_point() {
    let params = VehicleParams::default();
    let gains = GeometricGains::default_for(&params);
    assert_eq!(gains.kx, Vector3::new(6.5, 6.5, 15.0) * 0.027);
    assert_eq!(gains.kv, Vector3::new(4.0, 4.0, 9.0) * 0.027);
    assert_eq!(gains.kr.x, 1.395e-5 * 544.0);
    assert_eq!(gains.kw.z, 2.173e-5 * 46.64);
    let command = Command {
        thrust: 0.3,
        moment: Vector3::new(1e-6, 2e-6, 3e-6),
        desired: Matrix3::identity(),
        desired_rate: Vector3::zeros(),
        desired_rate_dot: Vector3::zeros(),
        errors: geometric(
            &params,
            &gains,
            &State::at_rest(),
            &Flat::hold(Vector3::zeros(), 0.0),
        )
        .errors,
    };
    let wrench = Wrench::from(command);
    assert_eq!((wrench.thrust_total, wrench.torque), (0.3, command.moment));
}

#[test]
fn single_axis_roll_obeys_the_scalar_pendulum_equation() {
    // J11 th'' = -kR1 sin(th) - kW1 th', thrust m g held, Rd = I, w(0) = 0.
    let (params, model) = crazyflie();
    let gains = GeometricGains::default_for(&params);
    let (j, kr, kw) = (params.inertia[0], gains.kr.x, gains.kw.x);
    let theta0 = 2.5;
    let alpha = |th: f64, om: f64| (-kr * th.sin() - kw * om) / j;
    let span: f64 = 1.0;

    // The continuous ODE by RK4 at 1e-6 s: local error (h 23/s)^5 ~ 6e-27,
    // so the samples are exact to roundoff (1e-12 is far above it).
    let fine: f64 = 1e-6;
    let stride = 25; // a sample every 2.5e-5 s
    let mut exact = vec![theta0];
    let (mut th, mut om) = (theta0, 0.0);
    for k in 1..=(span / fine).round() as usize {
        let (k1t, k1o) = (om, alpha(th, om));
        let (k2t, k2o) = (
            om + 0.5 * fine * k1o,
            alpha(th + 0.5 * fine * k1t, om + 0.5 * fine * k1o),
        );
        let (k3t, k3o) = (
            om + 0.5 * fine * k2o,
            alpha(th + 0.5 * fine * k2t, om + 0.5 * fine * k2o),
        );
        let (k4t, k4o) = (om + fine * k3o, alpha(th + fine * k3t, om + fine * k3o));
        th += fine / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
        om += fine / 6.0 * (k1o + 2.0 * k2o + 2.0 * k3o + k4o);
        if k % stride == 0 {
            exact.push(th);
        }
    }

    let mut worst = [0.0f64; 2];
    for (run, h) in [1e-4f64, 5e-5].into_iter().enumerate() {
        let every = (h / (fine * stride as f64)).round() as usize;
        let mut state = State {
            rotation: exp(&Vector3::new(theta0, 0.0, 0.0)),
            ..State::at_rest()
        };
        // The same law in scalar form under the same hold: over a step the
        // torque is constant, so th, th' follow it exactly (and so does RKMK4,
        // which is exact for a constant torque about a fixed principal axis).
        let (mut th, mut om) = (theta0, 0.0);
        for k in 1..=(span / h).round() as usize {
            let (moment, e_r, _) = attitude_moment(
                &params,
                &gains,
                &state.rotation,
                &state.body_rate,
                &Matrix3::identity(),
                &Vector3::zeros(),
                &Vector3::zeros(),
            );
            // eR of a pure roll against Rd = I is sin(th) e1.
            assert!((e_r - Vector3::new(th.sin(), 0.0, 0.0)).norm() < 1e-12);
            let wrench = Wrench {
                thrust_total: params.mass * params.gravity,
                torque: moment,
            };
            state = Integrator::Rkmk4.step(&model, &state, &wrench, h);
            let acc = alpha(th, om);
            th += h * om + 0.5 * h * h * acc;
            om += h * acc;
            let roll = state.rotation[(2, 1)].atan2(state.rotation[(2, 2)]);
            // Roundoff over 2e4 steps of a quantity of size 3: ~1e-12.
            assert!((roll - th).abs() < 1e-11, "h {h} step {k}: {roll} vs {th}");
            assert!((state.body_rate.x - om).abs() < 1e-9 * om.abs().max(1.0));
            assert!(state.body_rate.y.abs() < 1e-12 && state.body_rate.z.abs() < 1e-12);
            worst[run] = worst[run].max((roll - exact[k * every]).abs());
        }
    }
    // The only difference from the continuous ODE is the hold, first order
    // in h: halving h halves it (ratio 2 within 5 %); measured 4.7e-4 rad
    // at 1e-4 s (2.3e-4 at 5e-5 s), bounded at 1e-3.
    let ratio = worst[0] / worst[1];
    assert!((ratio - 2.0).abs() < 0.1, "{worst:?} ratio {ratio}");
    assert!(worst[0] < 1e-3, "{worst:?}");
}

#[test]
fn regulation_to_a_fixed_attitude_dissipates_the_lyapunov_function_at_kw_w_squared() {
    // d/dt [w.Jw/2 + kR Psi] = -kW |w|^2, Psi = tr(I - Rd^T R)/2, scalar gains.
    let (params, model) = crazyflie();
    let (kr, kw) = (544.0 * 1.4e-5, 46.64 * 1.4e-5);
    let gains = scalar_gains(&params, kr, kw);
    let rd = from_euler_zyx(0.3, -0.2, 1.0);
    let lyapunov = |s: &State| {
        model.rotational_energy(s)
            + kr * (Matrix3::identity() - rd.transpose() * s.rotation).trace() / 2.0
    };
    let mut state = State {
        rotation: rd * exp(&Vector3::new(1.2, -1.0, 0.9)),
        body_rate: Vector3::new(3.0, -2.0, 5.0),
        ..State::at_rest()
    };
    let h = 1e-5;
    let step = |s: &State| {
        let zero = Vector3::zeros();
        let (moment, _, _) = attitude_moment(
            &params,
            &gains,
            &s.rotation,
            &s.body_rate,
            &rd,
            &zero,
            &zero,
        );
        let wrench = Wrench {
            thrust_total: params.mass * params.gravity,
            torque: moment,
        };
        Integrator::Rkmk4.step(&model, s, &wrench, h)
    };
    let (v_start, mut previous) = (lyapunov(&state), state);
    state = step(&state);
    let mut worst = 0.0f64;
    for _ in 0..50_000 {
        let next = step(&state);
        let rate = (lyapunov(&next) - lyapunov(&previous)) / (2.0 * h);
        let expected = -kw * state.body_rate.norm_squared();
        // The hold and the difference both err by O(h |M'|/|M|), about
        // 1e-5 s x 23/s x |w(0)| ~ 1e-3 relative at the start; measured 5.1e-4
        // of the initial dissipation rate, bounded at 1e-3.
        worst = worst.max((rate - expected).abs());
        (previous, state) = (state, next);
    }
    let scale = kw * 38.0; // kW |w(0)|^2
    assert!(worst < 1e-3 * scale, "worst {worst} of {scale}");
    assert!(lyapunov(&state) < 1e-3 * v_start);
}

#[test]
fn vertical_step_from_hover_is_the_damped_linear_ode() {
    // m z'' = -kx3 ez - kv3 ez' with R = I throughout (A stays on e3).
    let (params, model) = crazyflie();
    let gains = GeometricGains::default_for(&params);
    let (k, c) = (gains.kx.z / params.mass, gains.kv.z / params.mass);
    let target = Reference::Setpoint {
        position: Vector3::new(0.0, 0.0, -0.5),
        yaw: 0.0,
    };
    // Overdamped: ez = p e^{r1 t} + q e^{r2 t}, ez(0) = 0.5, ez'(0) = 0.
    let root = (c * c - 4.0 * k).sqrt();
    let (r1, r2) = ((-c + root) / 2.0, (-c - root) / 2.0);
    let closed_form = |t: f64| 0.5 * (r2 * (r1 * t).exp() - r1 * (r2 * t).exp()) / (r2 - r1);
    let mut worst = [0.0f64; 2];
    for (run, h) in [2e-4f64, 1e-4].into_iter().enumerate() {
        let mut state = State::at_rest();
        let (mut ez, mut ez_dot) = (0.5, 0.0);
        for n in 1..=(3.0 / h).round() as usize {
            let command = geometric(&params, &gains, &state, &target.at(0.0));
            assert_eq!(command.desired, Matrix3::identity());
            assert_eq!(command.moment, Vector3::zeros());
            state = Integrator::Rkmk4.step(&model, &state, &command.wrench(), h);
            // The held linear law in discrete form, exact under the hold.
            let acc = -k * ez - c * ez_dot;
            ez += h * ez_dot + 0.5 * h * h * acc;
            ez_dot += h * acc;
            let z_error = state.position.z + 0.5;
            assert!((z_error - ez).abs() < 1e-14, "h {h} step {n}");
            assert_eq!((state.position.x, state.position.y), (0.0, 0.0));
            assert_eq!(state.rotation, Matrix3::identity());
            worst[run] = worst[run].max((z_error - closed_form(n as f64 * h)).abs());
        }
    }
    // First order in h from the hold alone: ratio 2 within 5 %.
    let ratio = worst[0] / worst[1];
    assert!((ratio - 2.0).abs() < 0.1, "{worst:?} ratio {ratio}");
}

#[test]
fn free_fall_and_sideways_references_give_a_finite_command() {
    // Symptom guarded: |A| = 0 (the reference falls freely) or b3d along b1d
    // (a horizontal thrust towards the heading) would divide by zero in the
    // unit vectors b3d, b2d; the current body axes stand in instead.
    let params = VehicleParams::default();
    let gains = GeometricGains::default_for(&params);
    let state = State::at_rest();
    let mut falling = Flat::hold(Vector3::zeros(), 0.0);
    falling.acceleration = Vector3::new(0.0, 0.0, params.gravity);
    let command = geometric(&params, &gains, &state, &falling);
    assert_eq!(command.thrust, 0.0);
    assert_eq!(command.desired, Matrix3::identity());
    let mut sideways = falling;
    sideways.acceleration.x = -5.0; // A = m (-5, 0, 0): b3d = e1 = b1d
    let command = geometric(&params, &gains, &state, &sideways);
    assert!(command.moment.iter().all(|v| v.is_finite()), "{command:?}");
    let rd = command.desired;
    assert_eq!(rd.column(2).into_owned(), Vector3::x());
    assert!((rd.transpose() * rd - Matrix3::identity()).amax() < 1e-15);
}
