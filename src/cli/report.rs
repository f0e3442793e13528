//! The closing report on stderr: the simulation's summary, the figures
//! written, the pipeline's stages, bytes written and peak memory.

use std::time::Duration;

use crate::output::human_bytes;
use crate::output::plots::PlotReport;
use crate::pipeline::{RunOptions, RunReport};
use crate::scenario::Scenario;
use crate::sim::cable::Cable;
use crate::sim::control::{ControlRate, ControlStats, Law};

/// The closing line: frames, wall time, frames per second, bytes written
/// and where they went, and the peak memory.
pub(super) fn print_written(report: &RunReport) {
    let places: Vec<String> = report
        .written
        .iter()
        .map(|(path, _)| path.display().to_string())
        .collect();
    if places.is_empty() {
        return;
    }
    let mut line = String::new();
    if report.frames > 0 {
        line += &format!(
            "{} frames in {:.2} s ({:.1} frames/s), ",
            report.frames,
            report.wall.as_secs_f64(),
            report.fps()
        );
    }
    line += &format!(
        "{} written to {}",
        human_bytes(report.bytes() as f64),
        places.join(", ")
    );
    if let Some(peak) = peak_memory_bytes() {
        line += &format!("; peak memory {}", human_bytes(peak as f64));
    }
    crate::note!("{line}");
}

/// Peak resident memory of this process (`VmHWM`), bytes, where Linux
/// tells it.
pub fn peak_memory_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

pub(super) fn print_plot_report(what: &str, report: &PlotReport, dir: &std::path::Path) {
    for dropped in &report.dropped {
        crate::note!("{what}: {dropped}");
    }
    if let Some(t) = report.ended_at {
        crate::note!("{what}: the figures end at t = {t:.6} s, where the state became non-finite");
    }
    for skipped in &report.skipped {
        crate::note!("{what}: {skipped}");
    }
    for drift in &report.drifts {
        crate::note!(
            "{what}: largest {} over the run: {:.2e}",
            drift.quantity,
            drift.largest
        );
    }
    crate::note!(
        "{what}: wrote {} files into {}",
        report.files.len(),
        dir.display()
    );
}

/// The simulation's summary: steps (summed over the vehicles), simulated time, the
/// time spent stepping and the whole run's wall time, steps per second of
/// stepping, and the invariants; for a world, its bodies and cables; and
/// each controller's line.
pub(super) fn print_summary(scenario: &Scenario, report: &RunReport) {
    let spec = scenario.spec();
    let stats = &report.stats;
    let stepping = report.simulate.as_secs_f64();
    let world = &scenario.world;
    let steps = if world.is_single() {
        "steps"
    } else {
        "vehicle-steps"
    };
    crate::note!(
        "{}: {} {steps} of {:.3e} s ({}), {:.3} s simulated; stepping took {:.4} s ({:.3e} {steps}/s), the whole run {:.3} s wall",
        scenario.name,
        stats.steps,
        spec.step(),
        spec.integrator,
        stats.simulated_time,
        stepping,
        stats.steps as f64 / stepping.max(1e-9),
        report.wall.as_secs_f64(),
    );
    crate::note_inline!("max |R^T R - I| = {:.2e}", stats.max_orthogonality_error);
    if let (Some(e), Some(m)) = (stats.energy_drift, stats.momentum_drift) {
        crate::note_inline!(
            ", torque-free drift: energy {e:.2e}, angular momentum {m:.2e} (relative)"
        );
    }
    crate::note!();
    if !world.is_single() {
        crate::note_inline!(
            "world: {}, {}, {}",
            count(world.vehicles.len(), "vehicle"),
            count(world.loads.len(), "load"),
            count(world.cables.len(), "cable")
        );
        match &report.world_stats {
            Some(w) => {
                // An elastic cable's going slack counts as an inextensible
                // one's does, and its stretch is its own figure: the
                // constraint error means nothing for it.
                let elastic = world
                    .cables
                    .iter()
                    .filter(|c| matches!(c.law, Cable::Elastic { .. }))
                    .count();
                let inextensible = world.cables.len() - elastic;
                let mut lengths = Vec::new();
                if inextensible > 0 {
                    lengths.push(format!(
                        "largest |r| - L of a taut inextensible cable {:.1e} m",
                        w.max_length_error
                    ));
                }
                if elastic > 0 {
                    lengths.push(format!(
                        "largest stretch of an elastic cable {:.3e} m",
                        w.max_stretch
                    ));
                }
                let slack = w.slackenings + w.elastic_slackenings;
                crate::note!(
                    "; {} ({:.3e} J lost), gone slack {}, {}",
                    count(w.jerks as usize, "jerk"),
                    w.energy_lost,
                    count(slack as usize, "time"),
                    lengths.join(", ")
                );
            }
            None => crate::note!(),
        }
    }
    for (vehicle, stats) in world.vehicles.iter().zip(&report.vehicle_stats) {
        if let (Some(control), Some(closed)) = (&stats.control, &vehicle.controller) {
            if !world.is_single() {
                crate::note_inline!("{}: ", vehicle.name);
            }
            print_control(control, &closed.law, closed.rate);
        }
    }
    for flight in &report.flights {
        let name = &world.vehicles[flight.vehicle].name;
        if !world.is_single() {
            crate::note_inline!("{name}: ");
        }
        crate::note_inline!(
            "flight: largest |x - xd| {:.3} m, largest tilt {:.1} deg; at the end {:.3} m and {:.1} deg",
            flight.max_error,
            flight.max_tilt_deg,
            flight.last_error,
            flight.last_tilt_deg
        );
        match flight.lost() {
            Some(why) => crate::note!("\nLOST: {name} {why}"),
            None => crate::note!(),
        }
    }
    if stats.unconverged_steps > 0 {
        crate::note!(
            "warning: {} of {} steps ended their implicit (LGVI) solve unconverged: \
             their attitude is not the scheme's; a smaller --dt converges",
            stats.unconverged_steps,
            stats.steps
        );
    }
}

/// `n thing` or `n things`.
fn count(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

/// The controller's line: its law, its rate, its updates and how long
/// each rotor was held at a speed limit.
fn print_control(control: &ControlStats, law: &Law, rate: ControlRate) {
    let rate = match rate {
        ControlRate::Hz(hz) => format!("at {hz} Hz"),
        ControlRate::Continuous => "continuous".to_string(),
    };
    let loops = law.loops().map(|l| format!(" ({l})")).unwrap_or_default();
    crate::note_inline!(
        "controller: {} {rate}{loops}, {} updates; ",
        law.name(),
        control.updates
    );
    if let Some(capped) = control.capped_updates {
        crate::note_inline!(
            "power distribution capped on {}; ",
            count(capped as usize, "tick")
        );
    }
    if control.saturated_updates.iter().all(|&n| n == 0) {
        crate::note!("no rotor reached a speed limit");
        return;
    }
    let rotors: Vec<String> = (0..4)
        .filter(|&i| control.saturated_updates[i] > 0)
        .map(|i| {
            format!(
                "rotor {} {:.3} s in {} spell{}",
                i + 1,
                control.saturated_time[i],
                control.saturation_episodes[i],
                if control.saturation_episodes[i] == 1 {
                    ""
                } else {
                    "s"
                }
            )
        })
        .collect();
    crate::note!("held at a speed limit: {}", rotors.join(", "));
}

/// Per-frame time of each stage of a run that drew pictures.
pub(super) fn print_stages(scenario: &Scenario, options: &RunOptions, r: &RunReport) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3 / r.frames.max(1) as f64;
    crate::note!(
        "{}: {} frames {}x{}; per frame: simulate {:.2} ms, build {:.2} ms, submit {:.2} ms, \
         read back {:.2} ms, encode {:.2} ms on {} threads (render thread waited {:.2} ms)",
        scenario.name,
        r.frames,
        options.render.width,
        options.render.height,
        ms(r.simulate),
        ms(r.render.build),
        ms(r.render.submit),
        ms(r.render.readback),
        ms(r.write.encode),
        r.write.workers,
        ms(r.write.blocked),
    );
}
