//! The closed-loop run's bookkeeping through `Simulation`: the step grid
//! that puts updates on time, the zero-order hold, the motor lag, the
//! saturation figures, and a controller that cannot fly.

use nalgebra::Vector3;
use quadframe::sim::control::mixer::{Mixer, RotorLimits};
use quadframe::sim::control::motor::MotorLag;
use quadframe::sim::control::{
    ControlRate, ControllerError, GeometricGains, Law, Reference, geometric,
};
use quadframe::sim::run::RunSpec;
use quadframe::sim::{RotorLayout, SimError, Simulation, State, VehicleParams};

use super::closed_loop::{WIDE, flown};
use super::samples;

/// A hold 0.3 m north and 0.2 m up of a start at rest at the origin, with
/// the default gains at `rate`, default rotor limits.
fn hold(rate: ControlRate, (duration, dt, fps): (f64, f64, u32)) -> RunSpec {
    let params = VehicleParams::default();
    let setpoint = Reference::Setpoint {
        position: Vector3::new(0.3, 0.0, -0.2),
        yaw: 0.2,
    };
    let gains = GeometricGains::default_for(&params);
    flown(
        State::at_rest(),
        setpoint,
        gains,
        rate,
        RotorLimits::CRAZYFLIE_2,
        (duration, dt, fps),
    )
}

fn with_lag(mut spec: RunSpec, tau: f64, initial_rpm: Option<[f64; 4]>) -> RunSpec {
    let closed_loop = spec.controller.as_mut().unwrap();
    closed_loop.motor = MotorLag::new(Some(tau)).unwrap();
    closed_loop.initial_rpm = initial_rpm;
    spec
}

#[test]
fn updates_and_samples_lie_on_one_step_grid() {
    // 60 fps with 500 Hz: L = lcm = 1500, dt = 1 ms gives n = 1 (1/1500 s
    // <= 1 ms): 25 steps a sample, 3 an update; the run takes exactly
    // step_count steps. Without a controller, or continuous: today's rule.
    let spec = hold(ControlRate::Hz(500), (1.0, 1e-3, 60));
    assert_eq!(spec.steps_per_sample(), 25);
    assert_eq!(spec.steps_per_update(), Some(3));
    assert_eq!(spec.step(), 1.0 / 1500.0);
    assert_eq!(spec.step_count(), 60.0 * 25.0);
    let mut sim = Simulation::new(&spec);
    sim.by_ref().for_each(|s| assert!(s.is_ok()));
    let stats = sim.stats();
    assert_eq!(stats.steps as f64, spec.step_count());
    // Updates at t = k / 500, k = 0..=500 (the one at the last sample too).
    assert_eq!(stats.control.unwrap().updates, 501);
    // dt = 0.1 ms: n = 7 (1/10500 s), 175 a sample, 21 an update.
    let fine = hold(ControlRate::Hz(500), (1.0, 1e-4, 60));
    assert_eq!(
        (fine.steps_per_sample(), fine.steps_per_update()),
        (175, Some(21))
    );
    // A dt that divides 1/L exactly takes no step more (the 1e-9 margin).
    let exact = hold(ControlRate::Hz(500), (1.0, 1e-3 / 3.0, 50));
    assert_eq!(
        (exact.steps_per_sample(), exact.steps_per_update()),
        (60, Some(6))
    );
    let continuous = hold(ControlRate::Continuous, (1.0, 1e-3, 60));
    assert_eq!(
        (continuous.steps_per_sample(), continuous.steps_per_update()),
        (17, None)
    );
    let open = RunSpec {
        controller: None,
        ..spec
    };
    assert_eq!(
        (open.steps_per_sample(), open.steps_per_update()),
        (17, None)
    );
}

#[test]
fn the_command_in_force_is_the_law_at_the_last_update() {
    // 20 Hz under 100 fps: every fifth sample is an update time, and the
    // command at sample k is the law at sample 5 floor(k / 5), its state
    // and the reference at that time, bit for bit (k/20 and 5k'/100 are the
    // same double: both are the correctly rounded same real).
    let spec = hold(ControlRate::Hz(20), (1.0, 1e-3, 100));
    let closed_loop = spec.controller.clone().unwrap();
    let mixer = closed_loop.mixer(&spec.params).unwrap();
    let run = samples(&spec);
    let Law::Geometric(gains) = &closed_loop.law else {
        panic!("a geometric law");
    };
    let mut changed = 0;
    for s in &run {
        let at = &run[(s.index - s.index % 5) as usize];
        let law = geometric(
            &spec.params,
            gains,
            &at.state,
            &closed_loop.reference.at(at.t),
        );
        assert_eq!(s.command, law.wrench(), "t {}", s.t);
        let control = s.control.unwrap();
        assert_eq!(control.rpm_command, mixer.mix(&law.wrench()).rpm);
        // Instant motors: the rotors turn at the held command.
        assert_eq!(s.rotor_rpm, control.rpm_command);
        // The sample's own figures are the law at its own state.
        let own = geometric(
            &spec.params,
            gains,
            &s.state,
            &closed_loop.reference.at(s.t),
        );
        assert_eq!(control.desired_rotation, own.desired);
        assert_eq!(control.position_error, own.errors.position);
        assert_eq!(control.attitude_error, own.errors.attitude);
        assert_eq!(control.reference, Vector3::new(0.3, 0.0, -0.2));
        changed += usize::from(s.index % 5 != 0 && s.command != run[s.index as usize - 1].command);
    }
    assert_eq!(changed, 0, "the command changes only at updates");
    // And it does change at them: the hold is a real feedback.
    assert_ne!(run[5].command, run[4].command);
}

#[test]
fn lagged_rotors_follow_the_held_command_exactly_sample_to_sample() {
    // Rate = fps: each sample is an update, and over the interval the held
    // command c drives each rotor as c + (rpm - c) exp(-1/(fps tau)). The
    // run takes the speed at each stage from the last update's with one
    // exp of the elapsed time (5 steps of 2 ms make the 10 ms), whose
    // roundoff against exp(-1/(fps tau)) is a few ulp of the speed: bound
    // 64 ulp of 21,702 rpm.
    let tau = 0.05;
    let spec = with_lag(hold(ControlRate::Hz(100), (1.0, 2e-3, 100)), tau, None);
    let run = samples(&spec);
    let decay = (-1.0 / (100.0 * tau)).exp();
    let mut moved = 0.0f64;
    for pair in run.windows(2) {
        let (before, after) = (&pair[0], &pair[1]);
        let command = before.control.unwrap().rpm_command;
        for (i, &c) in command.iter().enumerate() {
            let expected = c + (before.rotor_rpm[i] - c) * decay;
            let err = (after.rotor_rpm[i] - expected).abs();
            assert!(
                err < 64.0 * f64::EPSILON * 21_702.0,
                "t {} rotor {i}: {err:e}",
                after.t
            );
            moved = moved.max((after.rotor_rpm[i] - c).abs());
        }
    }
    // The lag is real: the speeds trail their commands by whole rpm.
    assert!(moved > 1.0, "{moved}");
    // initial_rpm None: the rotors start at the first command.
    assert_eq!(run[0].rotor_rpm, run[0].control.unwrap().rpm_command);
}

#[test]
fn a_step_from_initial_rpm_follows_one_minus_exp() {
    // A 1 Hz controller holds its first command c over [0, 1 s): from
    // initial_rpm = 0 each rotor is c (1 - exp(-t/tau)) at every sample,
    // to a few ulp of c (one exp of the elapsed time, no accumulation).
    let tau = 0.05;
    let spec = with_lag(
        hold(ControlRate::Hz(1), (0.99, 1e-3, 100)),
        tau,
        Some([0.0; 4]),
    );
    let run = samples(&spec);
    let command = run[0].control.unwrap().rpm_command;
    assert!(command.iter().all(|&c| c > 1e4), "{command:?}");
    for s in &run {
        assert_eq!(s.control.unwrap().rpm_command, command);
        for (i, &c) in command.iter().enumerate() {
            let expected = c * -(-s.t / tau).exp_m1();
            let err = (s.rotor_rpm[i] - expected).abs();
            assert!(
                err <= 8.0 * f64::EPSILON * c,
                "t {} rotor {i}: {err:e}",
                s.t
            );
        }
    }
}

#[test]
fn a_saturating_hold_counts_its_saturation_and_keeps_the_limits() {
    // A hold 50 m away with 100 times the position gains asks for far more
    // than the rotors give. 100 Hz over 1 s: every count is positive, the
    // saturated time is whole update periods (each saturated command is in
    // force for one whole period, except one made at the last sample, in
    // force for none), and no rotor ever leaves 0..21,702 rpm, lagged or not.
    let params = VehicleParams::default();
    let defaults = GeometricGains::default_for(&params);
    let gains = GeometricGains {
        kx: defaults.kx * 100.0,
        kv: defaults.kv * 100.0,
        ..defaults
    };
    let far = Reference::Setpoint {
        position: Vector3::new(50.0, -30.0, -20.0),
        yaw: 1.0,
    };
    let limits = RotorLimits::CRAZYFLIE_2;
    let base = flown(
        State::at_rest(),
        far,
        gains,
        ControlRate::Hz(100),
        limits,
        (1.0, 1e-3, 50),
    );
    for spec in [base.clone(), with_lag(base, 0.03, Some([0.0; 4]))] {
        let mut sim = Simulation::new(&spec);
        let run: Vec<_> = sim.by_ref().map(Result::unwrap).collect();
        let stats = sim.stats().control.expect("closed-loop stats");
        assert_eq!(stats.updates, 101);
        for i in 0..4 {
            assert!(stats.saturated_updates[i] > 0, "{stats:?}");
            assert!(stats.saturation_episodes[i] > 0, "{stats:?}");
            let periods = stats.saturated_time[i] / 0.01;
            assert!((periods - periods.round()).abs() < 1e-9, "{periods}");
            assert!(periods > 0.5 && periods.round() as u64 <= stats.saturated_updates[i]);
        }
        assert!(
            sim.stats().energy_drift.is_none(),
            "closed loop: not torque free"
        );
        for s in &run {
            let control = s.control.unwrap();
            for rpm in s.rotor_rpm.iter().chain(&control.rpm_command) {
                assert!(
                    (limits.min_rpm..=limits.max_rpm).contains(rpm),
                    "t {}: {rpm}",
                    s.t
                );
            }
        }
        assert!(
            run.iter()
                .any(|s| s.control.unwrap().saturated.contains(&true))
        );
    }
}

#[test]
fn a_closed_loop_run_repeats_bit_for_bit() {
    for rate in [ControlRate::DEFAULT, ControlRate::Continuous] {
        let spec = hold(rate, (1.0, 1e-3, 50));
        assert_eq!(samples(&spec), samples(&spec));
    }
    let lagged = with_lag(hold(ControlRate::DEFAULT, (1.0, 1e-3, 50)), 0.05, None);
    assert_eq!(samples(&lagged), samples(&lagged));
}

#[test]
fn a_controller_that_cannot_mix_is_an_error_not_a_panic() {
    // Symptom guarded: c_T = 0 (allowed open loop) made the mixer fail to
    // build; the run must say so as its first item and end.
    let mut spec = hold(ControlRate::DEFAULT, (1.0, 1e-3, 50));
    spec.params.thrust_coefficient = 0.0;
    let closed_loop = spec.controller.clone().unwrap();
    let expected = closed_loop.mixer(&spec.params).unwrap_err();
    assert!(
        matches!(expected, ControllerError::Mixer(_)),
        "{expected:?}"
    );
    let mut sim = Simulation::new(&spec);
    assert_eq!(sim.next(), Some(Err(SimError::Controller(expected))));
    assert_eq!(sim.next(), None);
    // A rate of 0 Hz is refused the same way.
    let mut zero = hold(ControlRate::Hz(0), (1.0, 1e-3, 50));
    assert_eq!(
        zero.controller.as_ref().unwrap().mixer(&zero.params),
        Err(ControllerError::ZeroRate)
    );
    assert_eq!(zero.steps_per_update(), None);
    let mut sim = Simulation::new(&zero);
    assert_eq!(
        sim.next(),
        Some(Err(SimError::Controller(ControllerError::ZeroRate)))
    );
    zero.controller = None;
    assert!(Simulation::new(&zero).all(|s| s.is_ok()));
    // The wide limits of the exact checks mix the Crazyflie.
    let params = VehicleParams::default();
    assert!(Mixer::new(&params, &RotorLayout::of(&params), WIDE).is_ok());
}

#[test]
fn every_scheme_flies_every_kind_of_loop_to_its_setpoint() {
    // LGVI with a continuous law holds the start-of-step wrench over the
    // step, and a continuous law with a motor lag flies instant motors
    // (both documented, both refused by the scenario layer): neither
    // panics, and every combination settles on the hold. The slowest pole
    // e^(-2 t) leaves 0.36 m e^(-8) ~ 1e-4 m at 4 s; bound 1e-2 m, which
    // a loop that did not fly (0.36 m off, or fallen) cannot meet.
    for integrator in quadframe::sim::Integrator::ALL {
        for rate in [ControlRate::DEFAULT, ControlRate::Continuous] {
            for tau in [None, Some(0.03)] {
                let mut spec = hold(rate, (4.0, 1e-3, 50));
                spec.integrator = integrator;
                if let Some(tau) = tau {
                    spec = with_lag(spec, tau, None);
                }
                let mut sim = Simulation::new(&spec);
                let last = sim.by_ref().last().unwrap().unwrap();
                let err = (last.state.position - Vector3::new(0.3, 0.0, -0.2)).norm();
                assert!(err < 1e-2, "{integrator} {rate:?} {tau:?}: {err}");
                assert_eq!(sim.stats().unconverged_steps, 0);
            }
        }
    }
}

#[test]
fn a_closed_loop_run_claims_no_open_loop_exact_solution() {
    // Symptom guarded: a closed-loop spec, whose open-loop rotors are all
    // off, was given the exact law "free fall" and compared against it.
    let spec = hold(ControlRate::DEFAULT, (1.0, 1e-3, 50));
    let exact = quadframe::sim::ExactSolution::of(&spec);
    assert_eq!((exact.position_law(), exact.attitude_law()), (None, None));
    let open = RunSpec {
        controller: None,
        ..spec
    };
    let exact = quadframe::sim::ExactSolution::of(&open);
    assert_eq!(exact.position_law(), Some("free fall"));
}
