//! The environment (issue 12) through `Simulation`, as a user's run is,
//! against exact results: ground effect's equilibrium height, drag's
//! terminal approach, a lost rotor's initial accelerations, turbulence
//! repeating, and every effect off being today's run (ground contact:
//! `environment_contact.rs`).

use nalgebra::Vector3;
use quadframe::sim::control::{ClosedLoop, Reference};
use quadframe::sim::environment::contact::GroundContact;
use quadframe::sim::environment::drag::Drag;
use quadframe::sim::environment::failure::{EfficiencyPoint, RotorHealth};
use quadframe::sim::environment::ground_effect::GroundEffect;
use quadframe::sim::environment::wind::{DrydenParams, MeanWind};
use quadframe::sim::environment::{Environment, Ground, Turbulence, Wind};
use quadframe::sim::run::RunSpec;
use quadframe::sim::{State, VehicleParams};

use super::{samples, spec_with};

/// A run of `duration` s at step `dt` and `fps` samples a second.
pub(crate) fn run(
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

pub(crate) fn at_height(z: f64) -> State {
    let mut s = State::at_rest();
    s.position.z = z;
    s
}

pub(crate) fn ground(height: f64) -> Option<Ground> {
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

#[test]
fn a_solo_vehicle_with_an_environment_flies_in_a_world_as_it_flies_alone() {
    // A vehicle in no cable runs its own Simulation, environment and all
    // (vehicles joined by cables: `world_environment.rs`).
    use super::world::{Parts, vehicle};
    use quadframe::sim::WorldSimulation;
    let mut solo = vehicle("s", State::at_rest(), [0.0; 4], 1e-3, 50);
    solo.run.environment.ground = ground(1.0);
    solo.run.duration = 1.0;
    let lone = Parts {
        vehicles: vec![solo.clone()],
        loads: vec![],
        cables: vec![],
    }
    .world();
    let out: Vec<_> = WorldSimulation::new(&lone).map(Result::unwrap).collect();
    let alone = samples(&solo.run);
    assert_eq!(out.last().unwrap().first(), alone.last().unwrap());
    assert!(alone.last().unwrap().environment.unwrap().height.unwrap() < 0.0);
}

#[test]
fn every_kind_of_loop_flies_a_healthy_schedule_as_today_and_a_split_step_as_a_whole_one() {
    // Sampled with instant motors, sampled with lagging motors, continuous:
    // a healthy schedule takes the environment's path and gives today's
    // states bit for bit; a schedule point inside a step (0.1234 s, no
    // change of efficiency) splits it in two, and the flight goes on as
    // the whole step's to the scheme's error over the halves (RKMK4:
    // ~1e-13 m here). A piece that restarted the motors' lag from the
    // update (its `lead` lost) would be ~1e-6 m off.
    use quadframe::sim::control::ControlRate;
    use quadframe::sim::control::motor::MotorLag;
    let p = VehicleParams::default();
    let reference = Reference::Setpoint {
        position: Vector3::new(0.3, -0.2, -1.4),
        yaw: 0.4,
    };
    let loops = [
        (ControlRate::Hz(500), MotorLag::INSTANT),
        (ControlRate::Hz(500), MotorLag::new(Some(0.03)).unwrap()),
        (ControlRate::Continuous, MotorLag::INSTANT),
    ];
    for (rate, motor) in loops {
        let mut spec = run(
            at_height(-1.0),
            [0.0; 4],
            Environment::default(),
            1.0,
            1e-3,
            50,
        );
        spec.controller = Some(ClosedLoop {
            rate,
            motor,
            initial_rpm: Some([p.hover_rpm(); 4]),
            ..ClosedLoop::with_defaults(&p, reference.clone())
        });
        let today = samples(&spec);
        let healthy = RunSpec {
            environment: Environment {
                health: Some(RotorHealth::healthy()),
                ..Environment::default()
            },
            ..spec.clone()
        };
        let split = RunSpec {
            environment: Environment {
                health: Some(
                    RotorHealth::new(vec![EfficiencyPoint {
                        t: 0.1234,
                        efficiency: [1.0; 4],
                    }])
                    .unwrap(),
                ),
                ..Environment::default()
            },
            ..spec.clone()
        };
        let (a, b) = (samples(&healthy), samples(&split));
        let mut worst = 0.0_f64;
        for ((x, y), z) in today.iter().zip(&a).zip(&b) {
            assert_eq!(x.state, y.state, "{rate:?} {motor:?} t = {}", x.t);
            worst = worst.max((x.state.position - z.state.position).norm());
        }
        eprintln!("{rate:?}, {motor:?}: a split step moves the flight by {worst:e} m");
        assert!(worst < 1e-10, "{rate:?} {motor:?}: {worst:e}");
    }
}
