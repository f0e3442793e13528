//! One integration step of each scheme, and a whole 10 s `tumble` run.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector3;
use quadframe::scenario::Scenario;
use quadframe::sim::dynamics::Model;
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, RotorLayout, Simulation, State, VehicleParams, Wrench};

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

fn tumble_run(c: &mut Criterion) {
    let scenario = Scenario::built_in("tumble").unwrap().unwrap();
    let spec = RunSpec {
        duration: 10.0,
        dt: 1e-3,
        fps: 50, // 20 steps of exactly 1 ms per sample
        ..scenario.spec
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

criterion_group!(benches, one_step, tumble_run);
criterion_main!(benches);
