//! Closed-loop flight through `Simulation`: the geometric law against the
//! motions it must produce exactly, the zero-order hold, the motor lag and
//! the saturation figures; and the open-loop runs left bit for bit as they
//! were.

use nalgebra::{Matrix3, Vector3};
use quadframe::sim::control::mixer::RotorLimits;
use quadframe::sim::control::motor::MotorLag;
use quadframe::sim::control::{ClosedLoop, ControlRate, GeometricGains, Law, Reference, YawLaw};
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, RotorCommand, Sample, State, VehicleParams, so3};

use super::{built_in, samples};

/// Rotor limits wide enough that nothing here saturates (checked in each
/// test): 0 to 10^6 rpm, 2,000 times hover thrust.
pub(super) const WIDE: RotorLimits = RotorLimits {
    min_rpm: 0.0,
    max_rpm: 1e6,
};

/// A closed-loop run of the default vehicle from `initial`, flying
/// `reference` with `gains` at `rate`, instant motors, RKMK4.
pub(super) fn flown(
    initial: State,
    reference: Reference,
    gains: GeometricGains,
    rate: ControlRate,
    limits: RotorLimits,
    (duration, dt, fps): (f64, f64, u32),
) -> RunSpec {
    RunSpec {
        params: VehicleParams::default(),
        initial,
        rotors: RotorCommand::Constant([0.0; 4]),
        controller: Some(ClosedLoop {
            law: Law::Geometric(gains),
            rate,
            limits,
            motor: MotorLag::INSTANT,
            initial_rpm: None,
            reference,
        }),
        integrator: Integrator::Rkmk4,
        duration,
        dt,
        fps,
        environment: Default::default(),
    }
}

/// Every sample of `spec`, checking that no rotor saturated.
fn unsaturated(spec: &RunSpec) -> Vec<Sample> {
    let run = samples(spec);
    for s in &run {
        let control = s
            .control
            .expect("a closed-loop sample says what the law did");
        assert_eq!(control.saturated, [false; 4], "t {}", s.t);
    }
    run
}

/// Gains with the position loop off (`kx = kv = 0`, so `A = -m g e3`).
fn attitude_only(params: &VehicleParams) -> GeometricGains {
    GeometricGains {
        kx: Vector3::zeros(),
        kv: Vector3::zeros(),
        ..GeometricGains::default_for(params)
    }
}

/// Classic RK4 for `y' = f(y)` from `y0` over `[0, t_end]` in `n` steps,
/// the state at each multiple of `t_end / n`.
fn rk4<const N: usize>(
    f: impl Fn(&[f64; N]) -> [f64; N],
    y0: [f64; N],
    h: f64,
    n: usize,
) -> Vec<[f64; N]> {
    let axpy = |y: &[f64; N], k: &[f64; N], a: f64| {
        let mut out = *y;
        for i in 0..N {
            out[i] += a * k[i];
        }
        out
    };
    let mut out = vec![y0];
    let mut y = y0;
    for _ in 0..n {
        let k1 = f(&y);
        let k2 = f(&axpy(&y, &k1, h / 2.0));
        let k3 = f(&axpy(&y, &k2, h / 2.0));
        let k4 = f(&axpy(&y, &k3, h));
        for i in 0..N {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out.push(y);
    }
    out
}

/// Largest `|theta(t) - exact(t)|` of a single-axis attitude run at `dt`.
fn single_axis_error(dt: f64) -> f64 {
    let params = VehicleParams::default();
    let gains = attitude_only(&params);
    let theta0 = 0.4;
    let mut initial = State::at_rest();
    initial.rotation = so3::exp(&(Vector3::x() * theta0));
    let level = Reference::Setpoint {
        position: Vector3::zeros(),
        yaw: 0.0,
    };
    let spec = flown(
        initial,
        level,
        gains,
        ControlRate::Continuous,
        WIDE,
        (1.0, dt, 100),
    );
    let run = unsaturated(&spec);
    // J11 theta'' = -kR1 sin(theta) - kW1 theta', solved at h = 1e-5 s:
    // RK4's error (h w)^4 ~ (2.3e-4)^4 ~ 3e-15 per unit time, so the
    // reference is good to ~1e-13 rad, far inside the bounds below.
    let (j, kr, kw) = (params.inertia[0], gains.kr.x, gains.kw.x);
    let per_sample = 1_000;
    let exact = rk4(
        |y: &[f64; 2]| [y[1], (-kr * y[0].sin() - kw * y[1]) / j],
        [theta0, 0.0],
        1e-2 / per_sample as f64,
        per_sample * (run.len() - 1),
    );
    let mut worst = 0.0f64;
    for s in &run {
        let r = &s.state.rotation;
        // R = exp(theta hat(e1)) keeps e1 fixed: the motion stays on the axis.
        assert!((r.column(0) - Vector3::x()).norm() < 1e-14, "t {}", s.t);
        let theta = r[(2, 1)].atan2(r[(1, 1)]);
        worst = worst.max((theta - exact[s.index as usize * per_sample][0]).abs());
    }
    worst
}

#[test]
fn single_axis_attitude_is_the_pendulum_law_exactly() {
    // kx = kv = 0 makes A = -m g e3, so Rd = I, wd = wd_dot = 0, and about
    // e1 the law is J11 theta'' = -kR1 sin(theta) - kW1 theta'. The run's
    // error is RKMK4's own, fourth order in the step: halving dt divides it
    // by 16 (band +-25 %; measured 16.2), 1.15e-9 rad at dt = 1 ms (h w ~
    // 0.023), so 1e-12 at dt = 0.1 ms (predicted 1.2e-13, plus roundoff).
    let coarse = single_axis_error(1e-3);
    let fine = single_axis_error(5e-4);
    assert!(coarse < 2e-9, "{coarse:e}");
    assert!(
        (coarse / fine / 16.0 - 1.0).abs() < 0.25,
        "{coarse:e} {fine:e}"
    );
    let finest = single_axis_error(1e-4);
    assert!(finest < 1e-12, "{finest:e}");
}

/// Largest `|V(t) - V(0) + int_0^t kW |w|^2|`, relative to V(0), along a
/// regulation run sampled at `fps` (Simpson's rule on the samples), and the
/// ratio V(end) / V(0).
fn regulation_balance(fps: u32) -> (f64, f64) {
    let params = VehicleParams::default();
    // Scalar gains soft enough that the yaw moment (the weakest axis: at
    // most c_M/c_T f) never saturates: ~12 rad/s about roll and pitch.
    let (kr, kw) = (2e-3, 4e-4);
    let gains = GeometricGains {
        kr: Vector3::repeat(kr),
        kw: Vector3::repeat(kw),
        ..attitude_only(&params)
    };
    let yaw = 0.7;
    let mut initial = State::at_rest();
    initial.rotation = so3::from_euler_zyx(0.5, -0.4, 0.9);
    initial.body_rate = Vector3::new(2.0, -1.5, 0.5);
    let setpoint = Reference::Setpoint {
        position: Vector3::zeros(),
        yaw,
    };
    let spec = flown(
        initial,
        setpoint,
        gains,
        ControlRate::Continuous,
        WIDE,
        (1.0, 1e-4, fps),
    );
    let run = unsaturated(&spec);
    let rd = so3::exp(&(Vector3::z() * yaw));
    let j = params.inertia_matrix();
    let v = |s: &State| {
        let psi = 0.5 * (3.0 - (rd.transpose() * s.rotation).trace());
        0.5 * s.body_rate.dot(&(j * s.body_rate)) + kr * psi
    };
    let power = |s: &Sample| kw * s.state.body_rate.norm_squared();
    let v0 = v(&run[0].state);
    let h = 1.0 / f64::from(fps);
    let mut worst = 0.0f64;
    let mut dissipated = 0.0;
    for pair in 0..(run.len() - 1) / 2 {
        let (a, b, c) = (&run[2 * pair], &run[2 * pair + 1], &run[2 * pair + 2]);
        dissipated += h / 3.0 * (power(a) + 4.0 * power(b) + power(c));
        let balance = v(&c.state) - v0 + dissipated;
        worst = worst.max(balance.abs() / v0);
    }
    (worst, v(&run.last().unwrap().state) / v0)
}

#[test]
fn regulation_to_a_fixed_attitude_dissipates_exactly_kw_w_squared() {
    // Scalar gains, kx = kv = 0, a setpoint with yaw 0.7: Rd = exp(0.7
    // hat(e3)) fixed, wd = 0, so V = w.Jw/2 + kR Psi obeys V' = -kW |w|^2.
    // What is left of the balance is the quadrature's error, h^4/180
    // |d4/dt4 (kW |w|^2)| per unit time: measured 1.9e-8 V(0) at 1 ms and
    // 1/16 of it at 0.5 ms (fourth order, band +-30 %), so the balance
    // holds to Simpson's error; RKMK4 at 0.1 ms adds ~1e-11 (its (h w)^4).
    let (coarse, fell) = regulation_balance(1000);
    let (fine, _) = regulation_balance(2000);
    assert!(coarse < 4e-8 && fine < 4e-9, "{coarse:e} {fine:e}");
    assert!(
        (coarse / fine / 16.0 - 1.0).abs() < 0.3,
        "{coarse:e} {fine:e}"
    );
    // And it regulates: V fell by orders of magnitude.
    assert!(fell < 1e-3, "{fell:e}");
}

#[test]
fn a_vertical_step_from_hover_is_the_linear_second_order_law() {
    // From level hover at the origin to a setpoint 0.5 m up: A stays along
    // e3, so Rd = I, R = I throughout and m z'' = -kx3 ez - kv3 ez', whose
    // roots r1,2 = (-9 +- sqrt(21))/2 give ez = (r2 e^(r1 t) - r1 e^(r2 t))
    // / (r2 - r1) ez(0). RKMK4 integrates this linear ODE with error (h r)^4
    // ~ 2e-9 relative per unit time at 1 ms, times the decay: measured
    // 1.5e-12 m on the 0.5 m step; bound 1e-11 m.
    let params = VehicleParams::default();
    let gains = GeometricGains::default_for(&params);
    let target = Vector3::new(0.0, 0.0, -0.5);
    let setpoint = Reference::Setpoint {
        position: target,
        yaw: 0.0,
    };
    let spec = flown(
        State::at_rest(),
        setpoint,
        gains,
        ControlRate::Continuous,
        WIDE,
        (3.0, 1e-3, 100),
    );
    let run = unsaturated(&spec);
    let (kx, kv) = (gains.kx.z / params.mass, gains.kv.z / params.mass);
    let disc = (kv * kv - 4.0 * kx).sqrt();
    let (r1, r2) = ((-kv + disc) / 2.0, (-kv - disc) / 2.0);
    let ez0 = -target.z;
    let mut worst = 0.0f64;
    for s in &run {
        let t = s.t;
        let ez = ez0 * (r2 * (r1 * t).exp() - r1 * (r2 * t).exp()) / (r2 - r1);
        let err = (s.state.position - (target + Vector3::z() * ez)).norm();
        worst = worst.max(err);
        assert_eq!(s.state.body_rate, Vector3::zeros(), "t {t}");
        assert_eq!(s.state.rotation, Matrix3::identity(), "t {t}");
    }
    assert!(worst < 1e-11, "{worst:e}");
}

/// Largest position error over the last 2 s of a 12 s circle flown from
/// its start point and velocity, level, heading along the path, at `rate`.
fn circle_error_after_transient(rate: ControlRate) -> f64 {
    let params = VehicleParams::default();
    let circle = Reference::Circle {
        centre: [0.0, 0.0],
        radius: 1.0,
        period: 4.0,
        z: -1.0,
        yaw: YawLaw::Tangent,
    };
    let start = circle.at(0.0);
    let mut initial = State::at_rest();
    initial.position = start.position;
    initial.velocity = start.velocity;
    initial.rotation = so3::exp(&(Vector3::z() * start.yaw));
    let gains = GeometricGains::default_for(&params);
    let spec = flown(
        initial,
        circle.clone(),
        gains,
        rate,
        RotorLimits::CRAZYFLIE_2,
        (12.0, 1e-3, 50),
    );
    let run = unsaturated(&spec);
    run.iter()
        .filter(|s| s.t >= 10.0)
        .map(|s| (s.state.position - circle.at(s.t).position).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_circle_with_full_feedforward_is_tracked_to_roundoff_after_the_transient() {
    // Started level on the circle, the error decays at the slowest
    // position pole, e^(-2 t) (s^2 + 4 s + 6.5): from the ~0.25 rad tilt
    // transient to ~1e-9 m by t = 10 s. On a circle flown with its tangent
    // heading, thrust, body rate and moment are constant in the body
    // frame, so the 500 Hz hold adds nothing once on the path: the error
    // left is roundoff and the decaying transient, below 1e-9 m at the
    // default 500 Hz (and with the continuous law), within the default
    // Crazyflie rotor limits: measured 8.8e-11 m and 8.9e-11 m.
    let held = circle_error_after_transient(ControlRate::DEFAULT);
    let continuous = circle_error_after_transient(ControlRate::Continuous);
    assert!(held < 1e-9, "{held:e}");
    assert!(continuous < 1e-9, "{continuous:e}");
}

/// FNV-1a over the bits of everything a sample carries that the open-loop
/// run computes: time, state, rotor speeds, command.
fn digest(run: &[Sample]) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    let mut eat = |v: f64| {
        for byte in v.to_bits().to_le_bytes() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for s in run {
        eat(s.t);
        s.state.position.iter().for_each(|&v| eat(v));
        s.state.velocity.iter().for_each(|&v| eat(v));
        s.state.rotation.iter().for_each(|&v| eat(v));
        s.state.body_rate.iter().for_each(|&v| eat(v));
        s.rotor_rpm.iter().for_each(|&v| eat(v));
        eat(s.command.thrust_total);
        s.command.torque.iter().for_each(|&v| eat(v));
    }
    hash
}

#[test]
fn open_loop_runs_are_bit_for_bit_the_recorded_ones() {
    // Digests recorded before the integrators took a forcing source and the
    // run a controller: any change to the open-loop arithmetic shows here.
    let mut found = Vec::new();
    for name in ["yaw", "ascend", "hover", "tumble", "spin", "flip"] {
        for integrator in Integrator::ALL {
            let spec = RunSpec {
                integrator,
                duration: 1.0,
                ..built_in(name).spec()
            };
            found.push(format!(
                "{name}/{integrator}: {:016x}",
                digest(&samples(&spec))
            ));
        }
    }
    let found = found.join("\n");
    assert_eq!(found, RECORDED.trim());
}

const RECORDED: &str = "
yaw/rkmk4: f15f43d3c8beec91
yaw/lie-euler: f272cfb71c77d0fd
yaw/lgvi: 30dc96266f071778
ascend/rkmk4: 70356eeaf815398b
ascend/lie-euler: 6306d987009c37b1
ascend/lgvi: db91a10e217d0a17
hover/rkmk4: f354f934cd19eb26
hover/lie-euler: f354f934cd19eb26
hover/lgvi: f354f934cd19eb26
tumble/rkmk4: 35ba99ade9fbeb35
tumble/lie-euler: 2e5c11b79b67f7f7
tumble/lgvi: a0961e16be9b7ec5
spin/rkmk4: 12950f71b6ccadb7
spin/lie-euler: 10adab9db954f067
spin/lgvi: 59af8f22a4988033
flip/rkmk4: 773162f01738aa37
flip/lie-euler: 082e11f2dc12abaf
flip/lgvi: 500ab4515a6857ac
";
