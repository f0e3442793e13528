//! Rendering throughput on this machine's adapter (a CPU rasteriser where
//! no GPU exists): the whole `spin` run at 1280x720 with PNGs written,
//! split into simulate / build / submit / read back / encode, and one
//! frame drawn and read back without encoding.
//!
//! `cargo bench --bench render`. Prints the median split of the whole
//! runs after criterion's figures.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use quadframe::pipeline::{FrameSelection, Outputs, RunOptions, RunReport, run, trajectory_bounds};
use quadframe::render::content::frame_content;
use quadframe::render::{RenderOptions, Renderer, Stage, Trace, TracePoint};
use quadframe::scenario::Scenario;
use quadframe::sim::WorldSimulation;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

fn options() -> RenderOptions {
    RenderOptions {
        width: WIDTH,
        height: HEIGHT,
        ..RenderOptions::default()
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn whole_run(c: &mut Criterion) {
    let Ok(scenario) = Scenario::load("spin") else {
        return;
    };
    if Renderer::new(&options()).is_err() {
        eprintln!("SKIPPED: no graphics adapter");
        return;
    }
    let frames = scenario.spec().sample_count();
    let dir = tempfile::tempdir().expect("temporary folder");
    let run_options = RunOptions {
        outputs: Outputs {
            frames: Some(dir.path().to_path_buf()),
            ..Outputs::default()
        },
        selection: FrameSelection::default(),
        render: options(),
        workers: quadframe::pipeline::default_workers(),
        verbose: false,
    };
    let mut reports: Vec<RunReport> = Vec::new();
    let mut group = c.benchmark_group("spin_1280x720_png");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(30));
    group.throughput(Throughput::Elements(frames));
    group.bench_function("end_to_end", |b| {
        b.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                let report = run(black_box(&scenario), &run_options).expect("run");
                total += report.wall;
                reports.push(report);
            }
            total
        })
    });
    group.finish();

    let per_frame = |f: &dyn Fn(&RunReport) -> Duration| {
        median(
            reports
                .iter()
                .map(|r| f(r).as_secs_f64() * 1e3 / r.frames as f64)
                .collect(),
        )
    };
    eprintln!(
        "spin {WIDTH}x{HEIGHT}, {frames} frames, median of {} runs: {:.1} fps end to end; per frame: \
         simulate {:.3} ms, build {:.3} ms, submit {:.2} ms, read back {:.2} ms (render thread); \
         encode {:.2} ms of worker time on {} workers ({:.2} ms per frame of wall if perfectly parallel); \
         render thread waited {:.2} ms for the encoders",
        reports.len(),
        median(reports.iter().map(RunReport::fps).collect()),
        per_frame(&|r| r.simulate),
        per_frame(&|r| r.render.build),
        per_frame(&|r| r.render.submit),
        per_frame(&|r| r.render.readback),
        per_frame(&|r| r.write.encode),
        run_options.workers,
        per_frame(&|r| r.write.encode) / run_options.workers as f64,
        per_frame(&|r| r.write.blocked),
    );
}

fn one_frame(c: &mut Criterion) {
    let Ok(scenario) = Scenario::load("spin") else {
        return;
    };
    let Ok(mut renderer) = Renderer::new(&options()) else {
        eprintln!("SKIPPED: no graphics adapter");
        return;
    };
    let bounds = trajectory_bounds(&scenario);
    let stage = Stage::new(bounds, &scenario.spec().params, renderer.options());
    let mut trace = Trace::new(Trace::DEFAULT_CAPACITY);
    let mut content = None;
    for sample in WorldSimulation::new(&scenario.world).take(120) {
        let sample = sample.expect("sample");
        trace.push(TracePoint {
            t: sample.t,
            position: sample.first().state.position,
        });
        content = Some(frame_content(&scenario, &sample, &trace));
    }
    let Some(content) = content else { return };
    let mut group = c.benchmark_group("spin_1280x720_frame");
    group.throughput(Throughput::Elements(1));
    group.bench_function("scene_build", |b| {
        b.iter(|| {
            quadframe::render::scene::build(
                black_box(&stage),
                black_box(&content),
                renderer.atlas(),
            )
        })
    });
    // Pipelined as in a run: each call returns the frame submitted three
    // calls before.
    group.bench_function("render_and_read_back", |b| {
        b.iter(|| {
            renderer
                .render(black_box(&stage), black_box(&content))
                .expect("render")
        })
    });
    group.finish();
    let _ = renderer.finish();
}

criterion_group!(benches, one_frame, whole_run);
criterion_main!(benches);
