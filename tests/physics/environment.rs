//! The environment (issue 12) through `Simulation`, as a user's run is,
//! against exact results: ground effect's equilibrium height, drag's
//! terminal approach, a lost rotor's initial accelerations, ground contact
//! at rest, in a drop and at its first instant, turbulence repeating, and
//! every effect off being today's run.

use nalgebra::{Matrix3, Vector3};
use quadframe::sim::control::{ClosedLoop, Reference};
use quadframe::sim::environment::contact::GroundContact;
use quadframe::sim::environment::drag::Drag;
use quadframe::sim::environment::failure::{EfficiencyPoint, RotorHealth};
use quadframe::sim::environment::ground_effect::GroundEffect;
use quadframe::sim::environment::wind::{DrydenParams, MeanWind};
use quadframe::sim::environment::{Environment, Ground, Turbulence, Wind};
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Sample, Simulation, State, VehicleParams};

use super::{samples, spec_with};

/// A run of `duration` s at step `dt` and `fps` samples a second.
fn run(
    initial: State,
    rpm: [f64; 4],
    env: Environment,
    duration: f64,
    dt: f64,
    fps: u32,
) -> RunSpec {
    RunSpec {
        duration,
        dt,
        fps,
        environment: env,
        ..spec_with(initial, rpm, VehicleParams::default())
    }
}

fn at_height(z: f64) -> State {
    let mut s = State::at_rest();
    s.position.z = z;
    s
}

fn ground(height: f64) -> Option<Ground> {
    Some(Ground {
        height,
        contact: GroundContact::CRAZYFLIE,
    })
}

fn linear_drag(c: [f64; 3]) -> Option<Drag> {
    Some(Drag {
        body_linear: c,
        ..Drag::NONE
    })
}

/// Hover at 0.95 of the out-of-ground hover speed over a ground at z =
/// 0.5 m, with a little linear body drag; returns the final height of the
/// centre above the ground and the exact h*.
fn ground_effect_hover(effect: GroundEffect, start: f64) -> (f64, f64) {
    let p = VehicleParams::default();
    let w = 0.95 * p.hover_rpm();
    let h_star = effect
        .equilibrium_height(p.mass * p.gravity, p.thrust_coefficient * w * w)
        .expect("an equilibrium above the clip");
    let env = Environment {
        ground: ground(0.5),
        ground_effect: Some(effect),
        drag: linear_drag([0.05; 3]),
        ..Environment::default()
    };
    let spec = run(at_height(0.5 - start), [w; 4], env, 60.0, 1e-3, 10);
    let all = samples(&spec);
    let last = all.last().unwrap();
    let height = last.environment.unwrap().height.unwrap();
    (height, h_star)
}

#[test]
fn ground_effect_gym_law_at_95_percent_of_hover_settles_at_h_star_to_1e_9_m() {
    // Linear drag c = 0.05 N s/m: decay c/(2m) = 0.93/s, so after 60 s the
    // start's 41 mm offset is ~1e-24 of itself; what is left is the
    // roundoff of the fixed point (~1e-17 m). Level and symmetric: the four
    // hubs are at the centre's height, so h* is the centre's.
    let (h, h_star) = ground_effect_hover(GroundEffect::gym_crazyflie(), 0.1);
    eprintln!("gym ground effect: settled at {h} m, h* = {h_star} m");
    assert!((h_star - 0.059_25).abs() < 5e-5, "{h_star}");
    assert!((h - h_star).abs() < 1e-9, "{h} {h_star}");
}

#[test]
fn ground_effect_cheeseman_bennett_at_95_percent_of_hover_settles_at_its_h_star_to_1e_9_m() {
    let (h, h_star) = ground_effect_hover(GroundEffect::cheeseman_bennett_crazyflie(), 0.03);
    eprintln!("Cheeseman-Bennett ground effect: settled at {h} m, h* = {h_star} m");
    assert!((h_star - 0.018_495).abs() < 1e-6, "{h_star}");
    assert!((h - h_star).abs() < 1e-9, "{h} {h_star}");
}

/// Largest error of the vertical speed of a fall from rest under `drag`
/// against `exact(t)`, over 10 s at 1 ms, sampled at 100 Hz.
fn fall_error(drag: Drag, exact: impl Fn(f64) -> f64) -> f64 {
    let env = Environment {
        drag: Some(drag),
        ..Environment::default()
    };
    let spec = run(State::at_rest(), [0.0; 4], env, 10.0, 1e-3, 100);
    samples(&spec)
        .iter()
        .map(|s| (s.state.velocity.z - exact(s.t)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn linear_drag_only_a_fall_reaches_m_g_over_k_with_the_exact_exponential_approach() {
    // RK4 at h/tau = 3.7e-4: local error (h/tau)^5/120 of the terminal
    // speed, about 1e-14 m/s summed over 10 s; roundoff of a few ulp of
    // 26 m/s a step dominates. Bound 1e-10 m/s.
    let p = VehicleParams::default();
    let k = 0.01;
    let (vt, tau) = (p.mass * p.gravity / k, p.mass / k);
    let worst = fall_error(
        Drag {
            body_linear: [0.0, 0.0, k],
            ..Drag::NONE
        },
        |t| vt * -(-t / tau).exp_m1(),
    );
    eprintln!("linear drag fall: worst speed error {worst:e} m/s (terminal {vt} m/s)");
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn quadratic_drag_only_a_fall_follows_vt_tanh_g_t_over_vt() {
    // The same order argument with rate 2 g / vt = 1.2/s; bound 1e-10 m/s.
    let p = VehicleParams::default();
    let c = 1e-3;
    let vt = (p.mass * p.gravity / c).sqrt();
    let worst = fall_error(
        Drag {
            body_quadratic: [0.0, 0.0, c],
            ..Drag::NONE
        },
        |t| vt * (p.gravity * t / vt).tanh(),
    );
    eprintln!("quadratic drag fall: worst speed error {worst:e} m/s (vt {vt} m/s)");
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn rotor_2_lost_in_hover_open_loop_gives_the_torque_rows_and_g_over_4() {
    // Hover; rotor 2 (front-left) lost at 0.100_003_7 s, inside a step of
    // 10 us, which the run splits there. At the next sample, dt = 6.3 us
    // after the loss: w = alpha dt (the gyroscopic term w x Jw adds
    // alpha^2 dt^3 / 3, relative alpha dt^2 / 3 = 2e-9) and v_z = (g/4) dt
    // (the tilt changes it at second order in alpha dt^2). By hand: the
    // four healthy rotors cancel, so the torque is minus rotor 2's share,
    // -r_2 x (0, 0, -T) = (-a T, -a T, 0) and yaw -M, T = m g / 4.
    let p = VehicleParams::default();
    let lost_at = 0.100_003_7;
    let env = Environment {
        health: Some(RotorHealth::rotor_lost_at(2, lost_at).unwrap()),
        ..Environment::default()
    };
    let spec = run(
        State::at_rest(),
        [p.hover_rpm(); 4],
        env,
        0.1001,
        1e-5,
        100_000,
    );
    let all = samples(&spec);
    let before = &all[10_000];
    let after = &all[10_001];
    assert_eq!(before.state.body_rate, Vector3::zeros());
    assert_eq!(after.environment.unwrap().efficiency, [1.0, 0.0, 1.0, 1.0]);
    let dt = after.t - lost_at;
    let a = p.arm_length / 2f64.sqrt();
    let thrust = p.mass * p.gravity / 4.0;
    let moment = p.moment_coefficient * p.hover_rpm().powi(2);
    let exact = Vector3::new(
        -a * thrust / p.inertia[0],
        -a * thrust / p.inertia[1],
        -moment / p.inertia[2],
    );
    let alpha = after.state.body_rate / dt;
    eprintln!("rotor 2 lost: angular acceleration {alpha:?} rad/s^2, exact {exact:?}");
    for k in 0..3 {
        assert!(
            (alpha[k] - exact[k]).abs() < 1e-6 * exact[k].abs(),
            "{alpha} {exact}"
        );
    }
    assert!((exact - Vector3::new(-133.35, -129.55, -76.59)).abs().max() < 0.01);
    let az = (after.state.velocity.z - before.state.velocity.z) / dt;
    assert!((az - p.gravity / 4.0).abs() < 1e-6 * p.gravity, "{az}");
}

/// Level, resting on its arms at the exact static equilibrium over a
/// ground at z = `g`: the four hubs and the centre sink alike by m g / (5 k).
fn resting(g: f64) -> State {
    let p = VehicleParams::default();
    at_height(g + p.mass * p.gravity / (5.0 * GroundContact::CRAZYFLIE.stiffness))
}

#[test]
fn resting_on_its_arms_with_rotors_off_stays_within_1e_9_m_over_60_s() {
    let start = resting(0.5);
    let env = Environment {
        ground: ground(0.5),
        ..Environment::default()
    };
    let spec = run(start, [0.0; 4], env, 60.0, 1e-3, 100);
    let worst = samples(&spec)
        .iter()
        .map(|s| (s.state.position - start.position).abs().max())
        .fold(0.0, f64::max);
    eprintln!("resting on its arms: worst displacement over 60 s {worst:e} m");
    assert!(worst < 1e-9, "{worst}");
}

/// Mechanical energy of a run on a ground at z = `g`: kinetic (both
/// kinds), gravity (-m g z, NED) and the contact springs, J.
fn energy(p: &VehicleParams, g: f64, s: &State) -> f64 {
    let a = p.arm_length / 2f64.sqrt();
    let points = [
        Vector3::new(a, a, 0.0),
        Vector3::new(a, -a, 0.0),
        Vector3::new(-a, -a, 0.0),
        Vector3::new(-a, a, 0.0),
        Vector3::zeros(),
    ];
    let k = GroundContact::CRAZYFLIE.stiffness;
    let spring: f64 = points
        .iter()
        .map(|r| (s.position + s.rotation * r).z - g)
        .filter(|&d| d > 0.0)
        .map(|d| 0.5 * k * d * d)
        .sum();
    let w = &s.body_rate;
    let rotational = 0.5 * w.dot(&(p.inertia_matrix() * w));
    0.5 * p.mass * s.velocity.norm_squared() + rotational - p.mass * p.gravity * s.position.z
        + spring
}

/// A drop from 1 m, rolled 0.2 rad and sliding at 0.3 m/s north.
fn dropped() -> State {
    let mut s = at_height(0.0);
    let r: f64 = 0.2;
    s.rotation = Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    s.velocity.x = 0.3;
    s
}

fn drop_env() -> Environment {
    Environment {
        ground: ground(1.0),
        ..Environment::default()
    }
}

#[test]
fn a_drop_from_1_m_comes_to_rest_level_on_its_arms() {
    let spec = run(dropped(), [0.0; 4], drop_env(), 4.0, 1e-4, 50);
    let mut sim = Simulation::new(&spec);
    let all: Vec<Sample> = sim.by_ref().map(Result::unwrap).collect();
    let last = all.last().unwrap().state;
    let rest = resting(1.0).position.z;
    let tilt = (1.0 - last.rotation[(2, 2)]).abs();
    let stats = sim.stats();
    eprintln!(
        "drop from 1 m: {} touchdowns, first at {:?} s; final z - rest {:e} m, speed {:e} m/s, \
         rate {:e} rad/s, tilt 1 - cos {tilt:e}",
        stats.touchdowns,
        stats.first_contact,
        last.position.z - rest,
        last.velocity.norm(),
        last.body_rate.norm()
    );
    assert!(stats.touchdowns >= 2, "it bounces: {}", stats.touchdowns);
    assert!(last.velocity.norm() < 1e-6 && last.body_rate.norm() < 1e-5);
    assert!(
        (last.position.z - rest).abs() < 1e-8,
        "{}",
        last.position.z - rest
    );
    assert!(tilt < 1e-9, "{tilt}");
}

#[test]
fn the_mechanical_energy_never_rises_across_a_contact_at_any_step() {
    // One step a sample (dt = 10 us at 100,000 fps). Free flight keeps the
    // energy to roundoff (RKMK4 is exact for free fall; the spin's energy
    // is kept to ~1e-16 relative a step); inside the contact the damper
    // and friction take energy out every step. The bound is a few ulp of
    // the 0.27 J in play.
    let p = VehicleParams::default();
    let spec = run(dropped(), [0.0; 4], drop_env(), 1.5, 1e-5, 100_000);
    let all = samples(&spec);
    let mut worst = f64::NEG_INFINITY;
    for pair in all.windows(2) {
        let rise = energy(&p, 1.0, &pair[1].state) - energy(&p, 1.0, &pair[0].state);
        worst = worst.max(rise);
    }
    let lost = energy(&p, 1.0, &all[0].state) - energy(&p, 1.0, &all.last().unwrap().state);
    eprintln!("drop: worst energy rise in one step {worst:e} J; lost in all {lost} J");
    assert!(worst < 1e-14, "{worst}");
    assert!(lost > 0.2, "{lost}");
}

#[test]
fn the_first_contact_instant_is_the_exact_free_fall_time_to_the_ground() {
    // Level, from rest, the hubs and the centre touch together when the
    // centre has fallen the 1 m: t = sqrt(2 / g). Free fall is exact under
    // RKMK4, and the bisection goes down to the last bit of the step.
    let p = VehicleParams::default();
    let spec = run(at_height(0.0), [0.0; 4], drop_env(), 0.5, 1e-3, 60);
    let mut sim = Simulation::new(&spec);
    for s in sim.by_ref() {
        s.unwrap();
    }
    let t = sim.stats().first_contact.expect("it lands");
    let exact = (2.0 / p.gravity).sqrt();
    eprintln!(
        "first contact at {t} s, exact {exact} s, error {:e}",
        t - exact
    );
    assert!((t - exact).abs() < 1e-12, "{t} {exact}");
}

fn gusty(seed: u64) -> RunSpec {
    let p = VehicleParams::default();
    let env = Environment {
        drag: Some(Drag::CRAZYFLIE_ROTORS),
        wind: Some(Wind {
            mean: MeanWind::Constant(Vector3::new(1.0, 0.5, 0.0)),
            turbulence: Some(Turbulence {
                params: DrydenParams::low_altitude(1.0, 5.0),
                airspeed: 2.0,
                seed,
            }),
        }),
        ..Environment::default()
    };
    run(at_height(-1.0), [p.hover_rpm(); 4], env, 3.0, 1e-3, 60)
}

#[test]
fn turbulence_with_the_same_seed_repeats_bit_for_bit_and_another_seed_differs() {
    let (a, b, c) = (
        samples(&gusty(11)),
        samples(&gusty(11)),
        samples(&gusty(12)),
    );
    assert_eq!(a, b);
    assert_ne!(a.last().unwrap().state, c.last().unwrap().state);
    // The wind moves the body (through drag) and is reported.
    let wind = a[90].environment.unwrap().wind;
    assert_ne!(wind, Vector3::new(1.0, 0.5, 0.0));
    assert!(a.last().unwrap().state.velocity.norm() > 0.1);
}

#[test]
fn every_effect_off_has_no_environment_sample_and_is_todays_run() {
    // Today's hand-built spec (no environment field set) against the same
    // with Environment::default() spelled out; and a healthy schedule (on,
    // so through the environment's path) gives the same states: its
    // factors are exactly 1 and its extra force exactly 0.
    let p = VehicleParams::default();
    let mut start = at_height(-1.0);
    start.body_rate = Vector3::new(0.3, -0.2, 0.5);
    let rpm = [15_000.0, 14_000.0, 15_200.0, 14_100.0];
    let today = spec_with(start, rpm, p);
    let spelled = RunSpec {
        environment: Environment::default(),
        ..today.clone()
    };
    let (a, b) = (samples(&today), samples(&spelled));
    assert!(a.iter().all(|s| s.environment.is_none()));
    assert_eq!(a, b);
    let healthy = RunSpec {
        environment: Environment {
            health: Some(RotorHealth::healthy()),
            ..Environment::default()
        },
        ..today.clone()
    };
    let c = samples(&healthy);
    assert!(c.iter().all(|s| s.environment.is_some()));
    for (x, y) in a.iter().zip(&c) {
        assert_eq!(x.state, y.state, "t = {}", x.t);
    }
    // Closed loop likewise.
    let reference = Reference::Setpoint {
        position: Vector3::new(0.5, 0.0, -1.5),
        yaw: 0.0,
    };
    let flown = RunSpec {
        controller: Some(ClosedLoop::with_defaults(&p, reference)),
        ..today
    };
    let through = RunSpec {
        environment: healthy.environment.clone(),
        ..flown.clone()
    };
    for (x, y) in samples(&flown).iter().zip(&samples(&through)) {
        assert_eq!(x.state, y.state, "t = {}", x.t);
        assert_eq!(x.control, y.control);
    }
}

#[test]
fn with_a_controller_a_lost_rotor_is_mixed_for_as_if_healthy_and_it_falls() {
    // The controller does not know: it keeps mixing for four rotors, the
    // environment drops rotor 2's thrust after it, and the vehicle leaves
    // its setpoint (it rolls and yaws away, and sinks).
    let p = VehicleParams::default();
    let reference = Reference::Setpoint {
        position: Vector3::new(0.0, 0.0, -1.0),
        yaw: 0.0,
    };
    let mut spec = run(
        at_height(-1.0),
        [0.0; 4],
        Environment::default(),
        2.0,
        1e-3,
        100,
    );
    spec.controller = Some(ClosedLoop::with_defaults(&p, reference));
    spec.environment.health = Some(
        RotorHealth::new(vec![EfficiencyPoint {
            t: 0.5,
            efficiency: [1.0, 0.0, 1.0, 1.0],
        }])
        .unwrap(),
    );
    let all = samples(&spec);
    let at_loss = &all[50];
    assert!(
        (at_loss.state.position.z + 1.0).abs() < 1e-9,
        "hovering before"
    );
    assert_eq!(
        at_loss.environment.unwrap().efficiency,
        [1.0, 0.0, 1.0, 1.0]
    );
    let last = all.last().unwrap();
    let offset = (last.state.position - Vector3::new(0.0, 0.0, -1.0)).norm();
    eprintln!("rotor 2 lost under control: {offset} m off the setpoint after 1.5 s");
    assert!(offset > 0.1, "{offset}");
    // It mixed for a healthy rotor 2: its commanded speed stays up.
    assert!(last.control.unwrap().rpm_command[1] > 1_000.0);
}
