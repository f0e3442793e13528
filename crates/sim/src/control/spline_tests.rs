//! Exact checks of the C3 spline: knots hit, continuity at the joints,
//! derivatives against differences, quadratics reproduced, rest at the
//! ends, and the errors for bad knots.

use nalgebra::Vector3;

use super::*;

/// Irregular knots on a wandering path with a turning heading.
fn wandering() -> Vec<Knot> {
    let times = [0.0, 0.7, 1.5, 2.1, 3.4, 4.0, 5.2, 5.9];
    times
        .iter()
        .enumerate()
        .map(|(i, &t)| {
            let i = i as f64;
            Knot {
                t,
                position: Vector3::new(
                    (0.9 * i).sin() * 2.0,
                    1.0 - 0.3 * i + 0.1 * i * i,
                    -1.0 - (0.5 * i).cos(),
                ),
                yaw: 0.4 * i - 0.05 * i * i,
            }
        })
        .collect()
}

/// The four channels of a flat sample's derivative `k` (position: 0 to 4;
/// yaw: 0 to 2, higher yaw orders read as 0).
fn derivative(flat: &Flat, k: usize) -> [f64; 4] {
    let v = [
        flat.position,
        flat.velocity,
        flat.acceleration,
        flat.jerk,
        flat.snap,
    ][k];
    let yaw = [flat.yaw, flat.yaw_rate, flat.yaw_acceleration, 0.0, 0.0][k];
    [v.x, v.y, v.z, yaw]
}

#[test]
fn every_knot_is_hit_exactly() {
    let knots = wandering();
    let spline = Spline::through(&knots).expect("valid knots");
    for knot in &knots {
        let flat = spline.at(knot.t);
        assert_eq!(flat.position, knot.position, "t {}", knot.t);
        assert_eq!(flat.yaw, knot.yaw, "t {}", knot.t);
    }
    assert_eq!(spline.knots(), &knots[..]);
    assert_eq!(spline.span(), (0.0, 5.9));
}

#[test]
fn position_velocity_acceleration_and_jerk_agree_from_both_sides_of_every_joint() {
    // The left leg at s = 1 against the right leg at s = 0 (exact there):
    // what is left is the roundoff of summing the left leg's terms
    // `c_k k!/(k-order)! / h^order`, a few ulps of the sum of their sizes:
    // 64 ulps of it is the bound (an error in a coefficient is far above).
    let knots = wandering();
    let spline = Spline::through(&knots).expect("valid knots");
    for i in 1..knots.len() - 1 {
        let (left, right) = (&spline.legs[i - 1], &spline.legs[i]);
        for c in 0..4 {
            let (l, r) = (left.derivatives(c, 1.0), right.derivatives(c, 0.0));
            for k in 0..4 {
                let size: f64 = (k..8)
                    .map(|n| (left.coefficients[c][n] * falling(n, k)).abs())
                    .sum::<f64>()
                    * left.inv_h.powi(k as i32);
                let err = (l[k] - r[k]).abs();
                assert!(
                    err <= 64.0 * f64::EPSILON * size,
                    "knot {i} channel {c} order {k}: {l:?} vs {r:?}, size {size}"
                );
            }
            // Not C4: snap is free to jump, and here it does.
            assert!((l[4] - r[4]).abs() > 1e-6, "knot {i} channel {c}");
        }
    }
}

#[test]
fn each_derivative_of_the_spline_is_the_central_difference_of_the_one_below() {
    // Within a leg, away from the joints (where snap jumps). The error of a
    // central difference is d^2/6 times the next derivative: at most about
    // 1e4 here (fifth and sixth derivatives of the shortest legs), 2e-7 at
    // d = 1e-5, plus roundoff eps |y|/d ~ 1e-10: the bound 1e-6 is far below
    // an error of a factor or a sign (order 1 or more).
    let d = 1e-5;
    let knots = wandering();
    let spline = Spline::through(&knots).expect("valid knots");
    let mut checked = 0;
    for window in knots.windows(2) {
        let (t0, t1) = (window[0].t, window[1].t);
        for n in 1..10 {
            let t = t0 + (t1 - t0) * n as f64 / 10.0;
            let (lo, mid, hi) = (spline.at(t - d), spline.at(t), spline.at(t + d));
            for k in 0..4 {
                let (below_lo, below_hi) = (derivative(&lo, k), derivative(&hi, k));
                let exact = derivative(&mid, k + 1);
                // Yaw has derivatives only to its acceleration.
                let channels = if k < 2 { 4 } else { 3 };
                for c in 0..channels {
                    let numeric = (below_hi[c] - below_lo[c]) / (2.0 * d);
                    let err = (numeric - exact[c]).abs();
                    assert!(
                        err < 1e-6 * (1.0 + exact[c].abs()),
                        "t {t} order {} channel {c}: {numeric} vs {}",
                        k + 1,
                        exact[c]
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 7 * 9 * (4 + 4 + 3 + 3));
}

/// `p(t) = p0 + v t + a t^2 / 2` per channel.
fn quadratic(t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let p0 = [0.5, -1.0, -2.0, 0.3];
    let v = [1.2, -0.4, 0.7, 0.9];
    let a = [-0.6, 0.25, 0.0, -0.2];
    let mut out = ([0.0; 4], v, a);
    for c in 0..4 {
        out.0[c] = p0[c] + v[c] * t + 0.5 * a[c] * t * t;
        out.1[c] = v[c] + a[c] * t;
    }
    out
}

fn knots_of(path: impl Fn(f64) -> [f64; 4], times: &[f64]) -> Vec<Knot> {
    times
        .iter()
        .map(|&t| {
            let p = path(t);
            Knot {
                t,
                position: Vector3::new(p[0], p[1], p[2]),
                yaw: p[3],
            }
        })
        .collect()
}

#[test]
fn knots_of_a_quadratic_give_that_quadratic_between_interior_knots() {
    // The three-point formulas are exact for a quadratic, its jerk is 0,
    // and the Hermite interpolant is unique: every leg between two interior
    // knots is the quadratic itself, to roundoff (values of a few units).
    let times = [0.0, 0.4, 1.3, 1.9, 3.0, 3.25, 4.5];
    let knots = knots_of(|t| quadratic(t).0, &times);
    let spline = Spline::through(&knots).expect("valid knots");
    for &t in &times[1..times.len() - 1] {
        let flat = spline.at(t);
        let (_, v, a) = quadratic(t);
        for c in 0..4 {
            assert!(
                (derivative(&flat, 1)[c] - v[c]).abs() < 1e-13,
                "knot at {t}"
            );
            assert!(
                (derivative(&flat, 2)[c] - a[c]).abs() < 1e-12,
                "knot at {t}"
            );
        }
    }
    // Each leg from its start up to (not at) its end: at a knot the leg to
    // its right is evaluated, and the last interior knot starts an end leg.
    for i in 1..times.len() - 2 {
        for n in 0..20 {
            let t = times[i] + (times[i + 1] - times[i]) * n as f64 / 20.0;
            let flat = spline.at(t);
            let (p, v, a) = quadratic(t);
            for c in 0..4 {
                let got = [0, 1, 2, 3].map(|k| derivative(&flat, k)[c]);
                assert!((got[0] - p[c]).abs() < 1e-13, "t {t} channel {c}: {got:?}");
                assert!((got[1] - v[c]).abs() < 1e-12, "t {t} channel {c}: {got:?}");
                assert!((got[2] - a[c]).abs() < 1e-11, "t {t} channel {c}: {got:?}");
                if c < 3 {
                    assert!(got[3].abs() < 1e-10, "t {t} channel {c}: {got:?}");
                    assert!(derivative(&flat, 4)[c].abs() < 1e-9, "t {t} channel {c}");
                }
            }
        }
    }
}

#[test]
fn knots_on_a_straight_line_at_constant_speed_give_that_line_between_interior_knots() {
    let line = |t: f64| [1.0 + 2.0 * t, -0.5 * t, -1.0 - 0.25 * t, 0.1 * t];
    let times = [0.0, 1.0, 1.5, 2.75, 4.0];
    let spline = Spline::through(&knots_of(line, &times)).expect("valid knots");
    for t in [1.0, 1.2, 1.5, 2.0, 2.5, 2.75] {
        let flat = spline.at(t);
        let p = line(t);
        let got = derivative(&flat, 0);
        let v = derivative(&flat, 1);
        for c in 0..4 {
            assert!((got[c] - p[c]).abs() < 1e-13, "t {t}: {got:?} vs {p:?}");
            assert!(
                (v[c] - (line(1.0)[c] - line(0.0)[c])).abs() < 1e-12,
                "t {t}"
            );
        }
        assert!(flat.acceleration.norm() < 1e-11, "t {t}");
    }
}

#[test]
fn spline_is_at_rest_at_both_ends_and_holds_them_outside_its_span() {
    let knots = wandering();
    let spline = Spline::through(&knots).expect("valid knots");
    let (first, last) = (knots[0], knots[knots.len() - 1]);
    // Leaving: position to jerk those of the held knot, exactly (snap
    // jumps there, as at every knot).
    let start = spline.at(first.t);
    let held = Flat::hold(first.position, first.yaw);
    for k in 0..4 {
        assert_eq!(derivative(&start, k), derivative(&held, k), "order {k}");
    }
    assert!(start.snap.norm() > 1.0);
    assert_eq!(spline.at(-3.0), Flat::hold(first.position, first.yaw));
    assert_eq!(spline.at(f64::NAN), Flat::hold(first.position, first.yaw));
    assert_eq!(spline.at(last.t), Flat::hold(last.position, last.yaw));
    assert_eq!(spline.at(1e9), Flat::hold(last.position, last.yaw));
    // Arriving: the last leg at s = 1, at rest to the roundoff of summing
    // its terms (coefficients of some units times k!/(k-order)! <= 210,
    // over h^order with h = 0.7 s: sums near 1e4, so some 1e-12).
    let end = spline.legs[spline.legs.len() - 1].flat(1.0);
    assert!((end.position - last.position).norm() < 1e-13);
    for k in 1..4 {
        let got = derivative(&end, k);
        assert!(got.iter().all(|x| x.abs() < 1e-10), "order {k}: {got:?}");
    }
}

#[test]
fn binary_search_picks_the_leg_a_scan_over_all_knots_would() {
    let knots = wandering();
    let spline = Spline::through(&knots).expect("valid knots");
    for n in 0..600 {
        let t = 0.01 * n as f64;
        let i = (0..knots.len() - 1)
            .rev()
            .find(|&i| knots[i].t <= t)
            .expect("t >= the first knot");
        if t >= knots[knots.len() - 1].t {
            continue;
        }
        let leg = &spline.legs[i];
        assert_eq!(
            spline.at(t),
            leg.flat((t - knots[i].t) * leg.inv_h),
            "t {t}"
        );
    }
}

#[test]
fn bad_knots_are_refused_with_the_knot_and_the_reason() {
    let good = wandering();
    let knot = good[0];
    assert_eq!(Spline::through(&[]), Err(SplineError::TooFew(0)));
    assert_eq!(Spline::through(&[knot]), Err(SplineError::TooFew(1)));
    let many: Vec<Knot> = (0..=MAX_KNOTS)
        .map(|i| Knot {
            t: i as f64,
            ..knot
        })
        .collect();
    assert_eq!(
        Spline::through(&many),
        Err(SplineError::TooMany(MAX_KNOTS + 1))
    );
    assert!(Spline::through(&many[..MAX_KNOTS]).is_ok());

    let with = |index: usize, change: &dyn Fn(&mut Knot)| {
        let mut knots = good.clone();
        change(&mut knots[index]);
        Spline::through(&knots)
    };
    assert_eq!(
        with(3, &|k| k.t = 1.5),
        Err(SplineError::NotIncreasing {
            index: 3,
            t: 1.5,
            previous: 1.5
        })
    );
    assert_eq!(
        with(1, &|k| k.t = -1.0),
        Err(SplineError::NotIncreasing {
            index: 1,
            t: -1.0,
            previous: 0.0
        })
    );
    for (index, field, change) in [
        (
            2,
            "t",
            &(|k: &mut Knot| k.t = f64::NAN) as &dyn Fn(&mut Knot),
        ),
        (4, "position", &|k: &mut Knot| k.position.y = f64::INFINITY),
        (7, "yaw", &|k: &mut Knot| k.yaw = f64::NAN),
    ] {
        assert_eq!(
            with(index, change),
            Err(SplineError::NotFinite { index, field })
        );
    }
    let tiny = [knot, Knot { t: 1e-100, ..knot }, Knot { t: 1.0, ..knot }];
    assert_eq!(
        Spline::through(&tiny),
        Err(SplineError::Overflow { index: 0 })
    );
    let message = SplineError::NotIncreasing {
        index: 3,
        t: 1.5,
        previous: 1.5,
    }
    .to_string();
    assert_eq!(
        message,
        "knot 3: time 1.5 s is not after the previous knot's 1.5 s"
    );
}
