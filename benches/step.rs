//! One integration step of each scheme, open loop, with the geometric
//! controller evaluated at every step and under the firmware's PID and
//! Mellinger in the Crazyflie's stabilizer loop, whole 10 s runs, and worlds of
//! bodies: 100 independent drones, and one drone swinging a
//! load, in body-steps a second.

use std::hint::black_box;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use quadframe::scenario::Scenario;
use quadframe::sim::cable::Cable;
use quadframe::sim::control::crazyflie::Firmware;
use quadframe::sim::control::crazyflie::mellinger::Mellinger;
use quadframe::sim::control::crazyflie::pid::Pid;
use quadframe::sim::control::crazyflie::stabilizer::Crazyflie;
use quadframe::sim::control::mixer::{Mixer, RotorLimits};
use quadframe::sim::control::{
    Actuation, ClosedLoop, ControlLaw, ControlRate, Flat, GeometricGains, Reference, YawLaw,
    geometric,
};
use quadframe::sim::dynamics::Model;
use quadframe::sim::run::RunSpec;
use quadframe::sim::world::{CableSpec, LoadSpec, WorldSample, WorldSpec};
use quadframe::sim::{
    Integrator, RotorCommand, RotorLayout, RotorSpin, Simulation, State, VehicleParams,
    WorldSimulation, Wrench,
};

fn one_step(c: &mut Criterion) {
    let params = VehicleParams::default();
    let model = Model::new(params);
    let wrench = Wrench::from_rotors(
        &params,
        &RotorLayout::of(&params),
        &[15_000.0, 14_000.0, 15_500.0, 14_200.0],
    );
    let mut state = State::at_rest();
    state.body_rate = Vector3::new(3.0, -2.0, 5.0);
    let mut group = c.benchmark_group("step");
    group.throughput(Throughput::Elements(1));
    for integrator in Integrator::ALL {
        group.bench_function(integrator.name(), |b| {
            b.iter(|| {
                integrator.step(
                    black_box(&model),
                    black_box(&state),
                    black_box(&wrench),
                    black_box(1e-3),
                )
            })
        });
    }
    group.finish();
}

/// The 1 m, 4 s circle with its tangent heading.
fn circle() -> Reference {
    Reference::Circle {
        centre: [0.0, 0.0],
        radius: 1.0,
        period: 4.0,
        z: -1.0,
        yaw: YawLaw::Tangent,
    }
}

/// The worst case of a closed-loop step: the controller at every step
/// (reference, law with full feedforward, mixer, rotor map) and an RKMK4
/// step under the wrench of the mixed speeds.
fn closed_loop_step(c: &mut Criterion) {
    let params = VehicleParams::default();
    let model = Model::new(params);
    let layout = RotorLayout::of(&params);
    let gains = GeometricGains::default_for(&params);
    let mixer = Mixer::new(&params, &layout, RotorLimits::CRAZYFLIE_2).unwrap();
    let reference = circle();
    // Flying the circle: on it (R = Rd, w = wd, by a few passes of the law)
    // and then 1 cm and 1 cm/s off, so that every term of the law is live
    // and the mixer meets the command within the limits (its usual case;
    // a saturated command costs more).
    let t = 0.37;
    let flat = reference.at(t);
    let mut state = State::at_rest();
    (state.position, state.velocity) = (flat.position, flat.velocity);
    for _ in 0..4 {
        let command = geometric(&params, &gains, &state, &flat);
        (state.rotation, state.body_rate) = (command.desired, command.desired_rate);
    }
    state.position += Vector3::new(0.01, -0.01, 0.01);
    state.velocity += Vector3::new(-0.01, 0.01, 0.0);
    let command = geometric(&params, &gains, &state, &flat);
    assert_eq!(mixer.mix(&command.wrench()).saturated, [false; 4]);
    let mut group = c.benchmark_group("step");
    group.throughput(Throughput::Elements(1));
    group.bench_function("rkmk4_closed_loop", |b| {
        b.iter(|| {
            let (state, t) = (black_box(&state), black_box(t));
            let command = geometric(&params, &gains, state, &reference.at(t));
            let mixed = mixer.mix(&command.wrench());
            let wrench = Wrench::from_rotors(&params, &layout, &mixed.rpm);
            Integrator::Rkmk4.step(black_box(&model), state, &wrench, black_box(1e-3))
        })
    });
    group.finish();
}

/// A closed-loop step under a firmware law: one stabilizer tick (sensors
/// through the gyro and accelerometer filters, the setpoint on its 100 Hz
/// ticks, the controller's loops on theirs, power distribution, PWM map)
/// and an RKMK4 step of 1 ms under the wrench of the rotor speeds it
/// chose. The vehicle flies in closed loop (the state carried from step
/// to step), from a 1 m step north into the hover it settles in, so the
/// ticks cycle through every mix of loops the firmware runs.
fn firmware_step<L: ControlLaw>(group: &mut BenchmarkGroup<'_, WallTime>, law: L) {
    let params = VehicleParams {
        spin: RotorSpin::Crazyflie,
        ..VehicleParams::default()
    };
    let model = Model::new(params);
    let layout = RotorLayout::of(&params);
    let reference = Flat::hold(Vector3::new(1.0, 0.0, -1.0), 0.0);
    let mut start = State::at_rest();
    start.position = Vector3::new(0.0, 0.0, -1.0);
    let mut law = law;
    let mut state = start;
    group.bench_function(format!("rkmk4_closed_loop_{}", L::NAME), |b| {
        b.iter(|| {
            let Actuation::Rotors(mixed) = law.command(&params, black_box(&state), &reference)
            else {
                unreachable!("a firmware law chooses its rotor speeds")
            };
            let wrench = Wrench::from_rotors(&params, &layout, &mixed.rpm);
            state = Integrator::Rkmk4.step(black_box(&model), &state, &wrench, black_box(1e-3));
        })
    });
    assert!(state.position.iter().all(|x| x.is_finite()));
}

/// The closed-loop step under `crazyflie-pid` and `crazyflie-mellinger`.
fn firmware_closed_loop_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    group.throughput(Throughput::Elements(1));
    firmware_step(&mut group, Crazyflie::new(Pid::new()));
    firmware_step(&mut group, Crazyflie::new(Mellinger::new()));
    group.finish();
}

fn tumble_run(c: &mut Criterion) {
    let scenario = Scenario::built_in("tumble").unwrap().unwrap();
    let spec = RunSpec {
        duration: 10.0,
        dt: 1e-3,
        fps: 50, // 20 steps of exactly 1 ms per sample
        ..scenario.spec()
    };
    let steps = 10_000;
    assert_eq!(spec.steps_per_sample() * (spec.sample_count() - 1), steps);
    let mut group = c.benchmark_group("run");
    group.throughput(Throughput::Elements(steps));
    group.bench_function("tumble_10s_dt1ms", |b| {
        b.iter(|| {
            let mut sim = Simulation::new(black_box(&spec));
            let last = sim.by_ref().last();
            black_box(last)
        })
    });
    group.finish();
}

/// 10 s of the circle through `Simulation` with the controller at every
/// 1 ms step (1 kHz), and with the continuous law (four evaluations a step).
fn circle_run(c: &mut Criterion) {
    let params = VehicleParams::default();
    let mut initial = State::at_rest();
    initial.position = circle().at(0.0).position;
    let spec = |rate| RunSpec {
        params,
        initial,
        rotors: RotorCommand::Constant([0.0; 4]),
        controller: Some(ClosedLoop {
            rate,
            ..ClosedLoop::with_defaults(&params, circle())
        }),
        integrator: Integrator::Rkmk4,
        duration: 10.0,
        dt: 1e-3,
        fps: 50,
        environment: Default::default(),
    };
    let steps = 10_000;
    let mut group = c.benchmark_group("run");
    group.throughput(Throughput::Elements(steps));
    for (name, rate) in [
        ("circle_10s_1khz", ControlRate::Hz(1000)),
        ("circle_10s_continuous", ControlRate::Continuous),
    ] {
        let spec = spec(rate);
        assert_eq!(spec.steps_per_sample() * (spec.sample_count() - 1), steps);
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut sim = Simulation::new(black_box(&spec));
                let last = sim.by_ref().last();
                black_box(last)
            })
        });
    }
    group.finish();
}

/// Every sample of a world run, into one reused buffer.
fn run_world(spec: &WorldSpec) -> WorldSample {
    let mut sim = WorldSimulation::new(spec);
    let mut out = WorldSample::empty();
    while let Some(result) = sim.advance_into(&mut out) {
        result.unwrap();
    }
    out
}

/// 1 s (1000 steps of 1 ms) of a world of 100 tumbling drones, open loop,
/// RKMK4, each by its own `Simulation` in lock step; and of one drone
/// swinging a 10 g load on a taut 0.5 m cable (two bodies, one rig).
fn world_run(c: &mut Criterion) {
    let params = VehicleParams::default();
    let run = |initial: State, rotors: [f64; 4]| RunSpec {
        params,
        initial,
        rotors: RotorCommand::Constant(rotors),
        controller: None,
        integrator: Integrator::Rkmk4,
        duration: 1.0,
        dt: 1e-3,
        fps: 50,
        environment: Default::default(),
    };
    let drones = (0..100)
        .map(|i| {
            let mut initial = State::at_rest();
            initial.position = Vector3::new(f64::from(i % 10), f64::from(i / 10), -1.0);
            initial.body_rate = Vector3::new(3.0, -2.0, 5.0 + f64::from(i) * 0.01);
            let rpm = [15_000.0, 14_000.0, 15_500.0, 14_200.0];
            (format!("d{i}"), run(initial, rpm))
        })
        .collect::<Vec<_>>();
    let swarm = WorldSpec::of_runs(&drones, Vec::new(), Vec::new());
    let (mq, ml, l) = (0.027, 0.010, 0.5);
    let hover = ((mq + ml) * 9.81 / (4.0 * params.thrust_coefficient)).sqrt();
    let phi: f64 = 10f64.to_radians();
    let slung = WorldSpec::of_runs(
        &[("d", run(State::at_rest(), [hover; 4]))],
        vec![LoadSpec {
            name: "m".to_string(),
            mass: ml,
            radius: 0.02,
            position: Vector3::new(phi.sin(), 0.0, phi.cos()) * l,
            velocity: Vector3::zeros(),
        }],
        vec![CableSpec {
            name: "d-m".to_string(),
            vehicle: 0,
            load: 0,
            length: l,
            law: Cable::Inextensible,
        }],
    );
    let mut group = c.benchmark_group("world");
    for (name, spec, bodies) in [
        ("100_drones_1s", &swarm, 100u64),
        ("slung_load_1s", &slung, 2),
    ] {
        group.throughput(Throughput::Elements(bodies * 1000));
        group.bench_function(name, |b| b.iter(|| black_box(run_world(black_box(spec)))));
    }
    group.finish();
}

criterion_group!(
    benches,
    one_step,
    closed_loop_step,
    firmware_closed_loop_step,
    tumble_run,
    circle_run,
    world_run
);
criterion_main!(benches);
