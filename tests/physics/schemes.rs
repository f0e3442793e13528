//! What sets the schemes apart: their orders, their orthogonality over a
//! million steps, Lie-Euler's energy growth and LGVI's solve.

use nalgebra::Vector3;
use quadframe::sim::dynamics::Model;
use quadframe::sim::run::RunSpec;
use quadframe::sim::{Integrator, RotorCommand, Sample, Simulation, State, VehicleParams, so3};

use super::{samples, spec_with};

/// Error of a run's final state against a reference: attitude angle (rad)
/// plus body-rate (rad/s, scaled by 0.01 s) plus position (m, by 1/s^0).
fn final_error(a: &Sample, b: &Sample) -> f64 {
    so3::angle(&(a.state.rotation.transpose() * b.state.rotation))
        + (a.state.body_rate - b.state.body_rate).norm() * 0.01
        + (a.state.position - b.state.position).norm()
}

#[test]
fn convergence_orders_match_each_scheme() {
    // A run that exercises everything: thrust, torque on all three axes,
    // an asymmetric rate. Errors at h = 10 ms and 5 ms against RKMK4 at
    // h/64 of the smaller; halving h divides the error by 2^p. Bands are
    // +-20% around 16 (RKMK4) and +-12% around 4 and 2: wide enough for
    // the higher-order terms at these steps, narrow enough to tell the
    // orders apart.
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(2.0, -1.5, 4.0);
    initial.velocity = Vector3::new(1.0, 0.0, -2.0);
    let base = RunSpec {
        params: VehicleParams::default(),
        initial,
        rotors: RotorCommand::Constant([15_000.0, 14_000.0, 15_500.0, 14_200.0]),
        integrator: Integrator::Rkmk4,
        duration: 1.0,
        dt: 0.01,
        fps: 10,
        controller: None,
        environment: Default::default(),
    };
    let last = |spec: &RunSpec| *samples(spec).last().unwrap();
    let reference = last(&RunSpec {
        dt: 0.005 / 64.0,
        ..base.clone()
    });
    for (integrator, expected, band) in [
        (Integrator::Rkmk4, 16.0, 0.2),
        (Integrator::Lgvi, 4.0, 0.12),
        (Integrator::LieEuler, 2.0, 0.12),
    ] {
        let coarse = last(&RunSpec {
            integrator,
            ..base.clone()
        });
        let fine = last(&RunSpec {
            integrator,
            dt: 0.005,
            ..base.clone()
        });
        let ratio = final_error(&coarse, &reference) / final_error(&fine, &reference);
        println!("{integrator}: error ratio on halving h = {ratio:.3}");
        assert!(
            (ratio / expected - 1.0).abs() < band,
            "{integrator}: ratio {ratio}, expected about {expected}"
        );
    }
}

#[test]
fn rotation_stays_orthogonal_for_a_million_steps() {
    // No re-orthonormalisation anywhere: the defect must stay at roundoff.
    // Torque-free (equal rotors) and a moderate rate, so that 1000 s stays
    // bounded even for the report's scheme, whose energy grows every step.
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(1.0, -0.7, 1.5);
    for integrator in Integrator::ALL {
        let spec = RunSpec {
            integrator,
            duration: 1000.0,
            dt: 0.001,
            fps: 1,
            ..spec_with(initial, [14_000.0; 4], VehicleParams::default())
        };
        let mut sim = Simulation::new(&spec);
        let last = sim.by_ref().last().unwrap().unwrap();
        let stats = sim.stats();
        assert_eq!(stats.steps, 1_000_000);
        let defect = last.state.orthogonality_error();
        println!("{integrator}: |R^T R - I| after 1e6 steps = {defect:.2e}");
        assert!(
            stats.max_orthogonality_error < 1e-12,
            "{integrator}: {defect:e}"
        );
    }
}

#[test]
fn lie_euler_energy_grows_by_h2_over_2_q_dot_j_inverse_q_each_step() {
    // physics.md: for the torque-free body the report's scheme adds
    // exactly (h^2/2) q . J^-1 q, q = w x Jw, to the energy every step
    // (w+ = w - h J^-1 q and w . q = 0). One step a sample at h = 10 ms,
    // |w| ~ 6 rad/s: the increment is ~2e-4 of E, and the roundoff of the
    // difference of two energies (a few ulps of E, ~1e-19 J) is ~1e-12 of
    // it (measured: 1.7e-12 at worst); 1e-9 relative per step holds with
    // room and sees any other law (RKMK4's whole change over the run is
    // 1e-8 of Lie-Euler's 1.9 % growth).
    let model = Model::new(VehicleParams::default());
    let mut initial = State::at_rest();
    initial.body_rate = Vector3::new(3.0, -2.0, 5.0);
    let spec = RunSpec {
        integrator: Integrator::LieEuler,
        duration: 1.0,
        dt: 0.01,
        fps: 100,
        ..spec_with(initial, [0.0; 4], VehicleParams::default())
    };
    assert_eq!(spec.steps_per_sample(), 1);
    let h = spec.step();
    let run = samples(&spec);
    let growth = |w: &Vector3<f64>| {
        let q = w.cross(&(model.inertia * w));
        0.5 * h * h * q.dot(&(model.inertia_inv * q))
    };
    let (mut total, mut predicted, mut worst) = (0.0, 0.0, 0.0f64);
    for pair in run.windows(2) {
        let (before, after) = (&pair[0].state, &pair[1].state);
        let change = model.rotational_energy(after) - model.rotational_energy(before);
        let expected = growth(&before.body_rate);
        assert!(expected > 0.0, "the growth is positive definite");
        assert!(
            (change - expected).abs() <= 1e-9 * expected,
            "t={}: {change:e} vs {expected:e}",
            pair[0].t
        );
        worst = worst.max((change - expected).abs() / expected);
        total += change;
        predicted += expected;
    }
    // Over the run the energy has grown, and by the sum of the steps'.
    assert!(total > 1e-3 * model.rotational_energy(&initial));
    assert!((total - predicted).abs() <= 1e-9 * predicted);
    // RKMK4 at the same step does not grow that way.
    let rk = samples(&RunSpec {
        integrator: Integrator::Rkmk4,
        ..spec.clone()
    });
    let rk_change =
        model.rotational_energy(&rk.last().unwrap().state) - model.rotational_energy(&initial);
    println!(
        "largest relative miss {worst:.1e}; growth {:.2e} of E0; rkmk4's change {:.1e} of lie-euler's",
        total / model.rotational_energy(&initial),
        rk_change.abs() / total
    );
    assert!(rk_change.abs() < 1e-3 * total, "{rk_change:e} vs {total:e}");
}

#[test]
fn lgvi_counts_steps_whose_solve_did_not_converge() {
    // Symptom guarded: a Newton solve that ran out of iterations passed
    // silently as a good step. At h |w| ~ 0.06 every solve converges; at
    // h |w| ~ 4 rad a step (a 60 Hz step on a 250 rad/s spin) they do not,
    // and the run's stats say how many.
    for (rate, dt, fps, unconverged) in [
        (Vector3::new(3.0, -2.0, 5.0), 0.01, 100, false),
        (Vector3::new(120.0, -80.0, 200.0), 1.0 / 60.0, 60, true),
    ] {
        let mut initial = State::at_rest();
        initial.body_rate = rate;
        let spec = RunSpec {
            integrator: Integrator::Lgvi,
            duration: 1.0,
            dt,
            fps,
            ..spec_with(initial, [0.0; 4], VehicleParams::default())
        };
        let mut sim = Simulation::new(&spec);
        sim.by_ref().for_each(drop);
        let stats = sim.stats();
        println!(
            "|w| = {:.0}, h = {dt:.4}: {} of {} unconverged",
            rate.norm(),
            stats.unconverged_steps,
            stats.steps
        );
        assert_eq!(stats.unconverged_steps > 0, unconverged, "{stats:?}");
    }
}
