//! Unit tests of the sampled run: the stop flag and the step counts.

use std::time::{Duration, Instant};

use super::*;

fn free_spin(dt: f64, fps: u32, duration: f64) -> RunSpec {
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(3.0, -2.0, 5.0);
    RunSpec {
        params: VehicleParams::default(),
        initial,
        rotors: RotorCommand::Constant([0.0; 4]),
        integrator: Integrator::Rkmk4,
        duration,
        dt,
        fps,
        controller: None,
        environment: Default::default(),
    }
}

#[test]
fn a_huge_sample_interval_stops_promptly_when_the_flag_is_set() {
    // Symptom guarded: a tiny dt ran on after Ctrl-C, because the flag
    // was read only between samples. 2e8 steps a sample take 10 s or
    // more (a step is 50-300 ns), so without the check this fails
    // rather than hangs.
    static STOP: AtomicBool = AtomicBool::new(false);
    let spec = free_spin(5e-9, 1, 1.0);
    assert_eq!(spec.steps_per_sample(), 200_000_000);
    let mut sim = Simulation::new(&spec).with_stop(&STOP);
    assert!(matches!(sim.next(), Some(Ok(_))), "sample 0 costs no step");
    let setter = std::thread::spawn(|| {
        std::thread::sleep(Duration::from_millis(50));
        STOP.store(true, Ordering::Relaxed);
    });
    let start = Instant::now();
    assert!(sim.next().is_none(), "a stopped run yields no more samples");
    let waited = start.elapsed();
    setter.join().unwrap();
    // 50 ms, plus at most one check interval (~20 ms) and a busy
    // machine's scheduling: 2 s, against 10 s or more for the interval.
    assert!(waited < Duration::from_secs(2), "took {waited:?}");
    let stats = sim.stats();
    assert!(stats.stopped);
    assert!(stats.steps >= STOP_CHECK_INTERVAL - 1 && stats.steps < spec.steps_per_sample());
    assert!(sim.next().is_none(), "and stays ended");
}

#[test]
fn a_run_without_its_flag_set_is_not_stopped() {
    static NEVER: AtomicBool = AtomicBool::new(false);
    let spec = free_spin(1e-3, 60, 0.5);
    let with = Simulation::new(&spec).with_stop(&NEVER);
    let without = Simulation::new(&spec);
    let (a, b): (Vec<_>, Vec<_>) = (with.collect(), without.collect());
    assert_eq!(a, b, "the flag leaves the run bit for bit unchanged");
    let mut sim = Simulation::new(&spec).with_stop(&NEVER);
    sim.by_ref().for_each(drop);
    assert!(!sim.stats().stopped);
}

#[test]
fn step_count_is_the_steps_a_run_takes() {
    // 60 fps at dt = 1 ms: 17 steps a sample, 60 intervals a second.
    let spec = free_spin(1e-3, 60, 2.0);
    assert_eq!(spec.step_count(), 120.0 * 17.0);
    let mut sim = Simulation::new(&spec);
    sim.by_ref().for_each(drop);
    assert_eq!(sim.stats().steps as f64, spec.step_count());
    assert_eq!(sim.stats().unconverged_steps, 0);
}

#[test]
fn step_count_of_a_subnormal_dt_is_beyond_any_limit_not_wrapped() {
    // Symptom guarded: dt = 1e-320 s ran forever; the count that lets
    // validation refuse it must not wrap, saturate low or be NaN.
    let spec = free_spin(1e-320, 60, 0.2);
    let n = spec.step_count();
    assert!(n > 1e10 && !n.is_nan(), "{n}");
    let spec = free_spin(1e-12, 60, 1e6);
    let n = spec.step_count();
    assert!((n / 1e18 - 1.0).abs() < 1e-6, "{n}");
    // Above 5e8 steps an interval the margin is half a step, not 1e-9
    // of the count (which lost 1,000 steps of 1e12 and outran dt).
    assert_eq!(
        free_spin(1e-12, 1, 1.0).steps_per_sample(),
        1_000_000_000_000
    );
    assert!(free_spin(1e-12, 1, 1.0).step() <= 1e-12);
    // A duration beyond reason saturates the sample count, not wraps it.
    assert_eq!(free_spin(1e-3, 60, 1e300).sample_count(), u64::MAX);
}

#[test]
fn turbulence_out_of_range_is_yielded_as_the_first_item_not_a_panic() {
    // Symptom guarded: a spec the scenario reader did not check (an
    // airspeed of 0 makes the filters' time constants infinite) must end
    // the run with its reason, not panic or run on without turbulence.
    use crate::environment::wind::{DrydenParams, MeanWind, WindError};
    use crate::environment::{Turbulence, Wind};
    let mut spec = free_spin(1e-3, 60, 1.0);
    spec.environment.wind = Some(Wind {
        mean: MeanWind::Constant(Vector3::zeros()),
        turbulence: Some(Turbulence {
            params: DrydenParams::low_altitude(1.0, 5.0),
            airspeed: 0.0,
            seed: 1,
        }),
    });
    let mut sim = Simulation::new(&spec);
    assert!(matches!(
        sim.next(),
        Some(Err(SimError::Environment(WindError::Turbulence {
            name: "airspeed",
            ..
        })))
    ));
    assert_eq!(sim.next(), None);
}

#[test]
fn an_environment_turns_the_drift_invariants_off_and_counts_its_pieces() {
    // A torque-free spin has energy and momentum invariants; with a drag
    // on they are not invariants, so no drift is reported. A rotor
    // schedule point and an efficiency point inside steps add a piece each.
    use crate::environment::drag::Drag;
    use crate::environment::failure::{EfficiencyPoint, RotorHealth};
    let spec = free_spin(1e-3, 60, 1.0);
    assert!(Simulation::new(&spec).stats().energy_drift.is_some());
    let mut on = spec.clone();
    on.environment.drag = Some(Drag::NONE);
    assert!(!on.is_torque_free());
    let stats = Simulation::new(&on).stats();
    assert_eq!((stats.energy_drift, stats.momentum_drift), (None, None));
    on.environment.health = Some(
        RotorHealth::new(vec![EfficiencyPoint {
            t: 0.500_01,
            efficiency: [1.0; 4],
        }])
        .unwrap(),
    );
    let mut sim = Simulation::new(&on);
    sim.by_ref().for_each(drop);
    assert_eq!(sim.stats().steps as f64, spec.step_count() + 1.0);
}
