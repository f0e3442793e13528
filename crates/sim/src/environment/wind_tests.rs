//! Tests of the wind models: schedules, seeds, and the Dryden statistics.

use super::*;

#[test]
fn a_schedule_is_linear_between_points_and_held_outside_them() {
    let w = MeanWind::schedule(vec![
        WindPoint {
            t: 1.0,
            velocity: Vector3::new(2.0, 0.0, 0.0),
        },
        WindPoint {
            t: 3.0,
            velocity: Vector3::new(0.0, 4.0, -2.0),
        },
    ])
    .unwrap();
    assert_eq!(w.at(-5.0), Vector3::new(2.0, 0.0, 0.0));
    assert_eq!(w.at(1.0), Vector3::new(2.0, 0.0, 0.0));
    assert_eq!(w.at(2.0), Vector3::new(1.0, 2.0, -1.0));
    assert_eq!(w.at(3.0), Vector3::new(0.0, 4.0, -2.0));
    assert_eq!(w.at(1e9), Vector3::new(0.0, 4.0, -2.0));
    let c = MeanWind::Constant(Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(c.at(7.0), Vector3::new(1.0, 2.0, 3.0));
}

#[test]
fn bad_schedules_and_turbulence_parameters_are_refused() {
    let p = |t: f64, x: f64| WindPoint {
        t,
        velocity: Vector3::new(x, 0.0, 0.0),
    };
    assert_eq!(MeanWind::schedule(vec![]), Err(WindError::Length(0)));
    assert_eq!(
        MeanWind::schedule(vec![p(1.0, 0.0), p(1.0, 1.0)]),
        Err(WindError::Time { index: 1, t: 1.0 })
    );
    assert!(MeanWind::schedule(vec![p(f64::NAN, 0.0)]).is_err());
    assert_eq!(
        MeanWind::schedule(vec![p(0.0, f64::INFINITY)]),
        Err(WindError::Velocity(0))
    );
    let d = DrydenParams::low_altitude(2.0, 7.7);
    assert!(Dryden::new(&d, 0.0, 0.01, 1).is_err());
    assert!(Dryden::new(&d, 5.0, -0.01, 1).is_err());
    assert!(Dryden::new(&d, 5.0, f64::NAN, 1).is_err());
    let mut bad = d;
    bad.scale_lengths[2] = 0.0;
    assert!(Dryden::new(&bad, 5.0, 0.01, 1).is_err());
    bad = d;
    bad.intensities[0] = -1.0;
    assert!(Dryden::new(&bad, 5.0, 0.01, 1).is_err());
}

#[test]
fn mil_f_8785c_low_altitude_values_at_1000_ft_and_below_10_ft() {
    // At 1000 ft the base 0.177 + 0.823 is exactly 1: L_u = L_v = L_w = h, sigmas equal.
    let d = DrydenParams::low_altitude(304.8, 10.0);
    for l in d.scale_lengths {
        assert!((l - 304.8).abs() < 1e-12, "{l}");
    }
    for s in d.intensities {
        assert!((s - 1.0).abs() < 1e-15, "{s}");
    }
    // Below 10 ft: held at 10 ft (3.048 m): L_u = 10/0.18523^1.2 ft.
    let low = DrydenParams::low_altitude(0.5, 10.0);
    assert_eq!(low, DrydenParams::low_altitude(3.048, 10.0));
    let l_u = 10.0 / 0.18523_f64.powf(1.2) * 0.3048;
    assert!(
        (low.scale_lengths[0] - l_u).abs() < 1e-12,
        "{}",
        low.scale_lengths[0]
    );
    assert!((low.intensities[0] - 1.0 / 0.18523_f64.powf(0.4)).abs() < 1e-14);
}

#[test]
fn the_same_seed_repeats_bit_for_bit_and_another_seed_differs() {
    let d = DrydenParams::low_altitude(2.0, 7.7);
    let run = |seed| {
        let mut t = Dryden::new(&d, 3.0, 0.002, seed).unwrap();
        (0..5_000).map(|_| t.advance()).collect::<Vec<_>>()
    };
    let (a, b, c) = (run(42), run(42), run(43));
    assert!(
        a.iter()
            .zip(&b)
            .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits))
    );
    assert!(a.iter().zip(&c).all(|(x, y)| x != y));
}

#[test]
fn the_two_state_kick_covariance_is_i_minus_phi_phi_t() {
    // The series branch (y < 1) and the closed form agree where they meet,
    // and L L^T rebuilds I - phi phi^T.
    for x in [1e-6, 1e-3, 0.1, 0.4999, 0.5, 0.5001, 2.0, 30.0] {
        let t = TwoState::new(x);
        let p = t.phi;
        let [l11, l21, l22] = t.chol;
        let q = [
            1.0 - (p[0][0] * p[0][0] + p[0][1] * p[0][1]),
            -(p[0][0] * p[1][0] + p[0][1] * p[1][1]),
            1.0 - (p[1][0] * p[1][0] + p[1][1] * p[1][1]),
        ];
        let rebuilt = [l11 * l11, l11 * l21, l21 * l21 + l22 * l22];
        for k in 0..3 {
            // Direct I - phi phi^T cancels to about eps, so compare to 1e-15 absolute.
            assert!(
                (q[k] - rebuilt[k]).abs() < 1e-15,
                "x {x} entry {k}: {q:?} {rebuilt:?}"
            );
        }
    }
}

/// Sample variance and autocorrelation at `lag` of `xs`.
fn variance_and_correlation(xs: &[f64], lag: usize) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    let cov = xs
        .windows(lag + 1)
        .map(|w| (w[0] - mean) * (w[lag] - mean))
        .sum::<f64>()
        / n;
    (var, cov / var)
}

/// Standard deviations of the sample variance (relative) and of the
/// sample autocorrelation at `lag` for `n` samples of a Gaussian process
/// of autocorrelation `rho(j)`: `Var(s^2)/sigma^4 = (2/n) sum_j rho_j^2`,
/// and Bartlett's formula
/// `Var(r_k) = (1/n) sum_j (rho_j^2 + rho_{j+k} rho_{j-k} - 4 rho_k rho_j rho_{j-k} + 2 rho_j^2 rho_k^2)`.
fn sampling_sds(rho: impl Fn(i64) -> f64, lag: i64, n: usize) -> (f64, f64) {
    let (mut var_sum, mut bartlett) = (0.0, 0.0);
    let rk = rho(lag);
    for j in -20_000..=20_000 {
        let rj = rho(j);
        var_sum += rj * rj;
        bartlett += rj * rj + rho(j + lag) * rho(j - lag) - 4.0 * rk * rj * rho(j - lag)
            + 2.0 * rj * rj * rk * rk;
    }
    (
        (2.0 * var_sum / n as f64).sqrt(),
        (bartlett / n as f64).sqrt(),
    )
}

#[test]
fn dryden_u_and_v_have_their_variance_and_correlation_at_one_time_constant() {
    // L = 10 m at V = 10 m/s: T = 1 s; h = 0.05 s; 10^6 samples (50,000 s).
    // Tolerance: 4 standard deviations of each estimator, from the exact
    // autocorrelations (sampling_sds); a fixed seed makes the test repeat.
    let params = DrydenParams {
        scale_lengths: [10.0; 3],
        intensities: [1.5, 1.5, 0.8],
    };
    let (h, n, lag) = (0.05, 1_000_000, 20);
    let mut t = Dryden::new(&params, 10.0, h, 2026).unwrap();
    let samples: Vec<Vector3<f64>> = (0..n).map(|_| t.advance()).collect();
    let rho_u = |j: i64| (-(j.abs() as f64) * h).exp();
    let rho_v = |j: i64| {
        let tau = j.abs() as f64 * h;
        (-tau).exp() * (1.0 - 0.5 * tau)
    };
    for (axis, rho) in [(0, &rho_u as &dyn Fn(i64) -> f64), (1, &rho_v), (2, &rho_v)] {
        let xs: Vec<f64> = samples.iter().map(|g| g[axis]).collect();
        let (var, corr) = variance_and_correlation(&xs, lag);
        let sigma2 = params.intensities[axis].powi(2);
        let (sd_var, sd_corr) = sampling_sds(rho, lag as i64, n);
        let expected_corr = rho(lag as i64);
        eprintln!(
            "Dryden axis {axis}: variance {var:.5} (exact {sigma2:.5}, rel err {:.4}, 4 sd {:.4}); \
             correlation at T {corr:.5} (exact {expected_corr:.5}, 4 sd {:.4})",
            (var / sigma2 - 1.0).abs(),
            4.0 * sd_var,
            4.0 * sd_corr
        );
        assert!(
            (var / sigma2 - 1.0).abs() < 4.0 * sd_var,
            "axis {axis}: {var}"
        );
        assert!(
            (corr - expected_corr).abs() < 4.0 * sd_corr,
            "axis {axis}: {corr}"
        );
    }
}
