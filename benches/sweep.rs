//! Sweep throughput: a 1,000-case sweep of 10 s open-loop
//! tumbles at dt = 1 ms (10 M integration steps in all), initial body rates
//! drawn at random, run through the sweep's own pool with 1 and with 2
//! threads: cases per second, median of 3, and the 2-thread speed-up
//! (the issue asks for at least 1.8). Each run writes its table into a
//! temporary folder.
//!
//!   cargo bench --bench sweep
//!   QUADFRAME_SWEEP_BENCH_CASES=20 cargo bench --bench sweep   # a quick check

use std::time::Instant;

use quadframe::output::plots::PlotSize;
use quadframe::sweep::{self, CaseOutputs, Shard, Sweep, SweepOptions};

/// The sweep: `cases` tumbles of 10 s at 1 ms, rates drawn uniformly.
fn tumbles(cases: usize) -> Sweep {
    let text = format!(
        r#"name = "bench-tumbles"
scenario = "tumble"
[set]
duration = 10.0
dt = 0.001
[random]
seed = 14
count = {cases}
[[random.draw]]
field = "initial.angular_velocity[0]"
distribution = "uniform"
low = -6.0
high = 6.0
[[random.draw]]
field = "initial.angular_velocity[1]"
distribution = "uniform"
low = -6.0
high = 6.0
[[random.draw]]
field = "initial.angular_velocity[2]"
distribution = "uniform"
low = -12.0
high = 12.0
"#
    );
    Sweep::parse("benches/sweep.rs (bench-tumbles)", &text, "bench", None)
        .expect("the bench sweep is valid")
}

/// Cases per second of one run of `sweep` on `threads` threads.
fn rate(sweep: &Sweep, threads: usize) -> f64 {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let options = SweepOptions {
        out: dir.path().to_path_buf(),
        threads,
        shard: Shard::WHOLE,
        resume: false,
        outputs: CaseOutputs::default(),
        plot: None::<(String, PlotSize)>,
        verbose: false,
    };
    let started = Instant::now();
    let report = sweep::run(sweep, &options).expect("the bench sweep runs");
    assert_eq!(report.failed, 0, "every tumble runs to its end");
    report.cases as f64 / started.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // `cargo bench -- --flags` passes criterion-style flags; none apply.
    let cases = std::env::var("QUADFRAME_SWEEP_BENCH_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let sweep = tumbles(cases);
    let mut medians = Vec::new();
    for threads in [1, 2] {
        let runs: Vec<f64> = (0..3).map(|_| rate(&sweep, threads)).collect();
        let m = median(runs.clone());
        println!(
            "sweep/{cases} tumbles of 10 s at 1 ms, {threads} thread{}: {m:.1} cases/s (median of {:.1?})",
            if threads == 1 { "" } else { "s" },
            runs
        );
        medians.push(m);
    }
    println!(
        "sweep/speed-up 2 threads over 1: {:.2} (the issue asks for >= 1.8)",
        medians[1] / medians[0]
    );
}
