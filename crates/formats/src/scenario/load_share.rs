//! The share of a hanging load's weight that each of its cables takes at
//! rest: the tensions `T_k >= 0` of cables along the unit directions
//! `u_k` (from the load toward the vehicle that holds it) with
//!
//! ```text
//! sum_k T_k u_k = -W e3        (NED: the cables hold the weight W up)
//! ```
//!
//! Two cables in a vertical plane, at angles a and b from the vertical on
//! either side, give the exact `T1 = W sin b / sin(a + b)`,
//! `T2 = W sin a / sin(a + b)`. In general the tensions are the
//! least-squares solution with every tension non-negative (a cable only
//! pulls): the minimum-norm solution where it is non-negative (more than
//! three cables share a load in more ways than one: the least tensions),
//! else Lawson and Hanson's active-set solution (Solving Least Squares
//! Problems, 1974, ch. 23), which leaves a cable that would have to push
//! at zero.

use nalgebra::{DMatrix, DVector, Vector3};
use toml::Spanned;

use super::format::FileCable;
use crate::sim::WorldSpec;
use crate::sim::world::CableSpec;

/// Least tension counted as pulling, relative to the weight (roundoff of
/// the solve).
const TENSION_ROUNDOFF: f64 = 1e-12;

/// The tensions, N, of cables along `directions` (unit vectors from the
/// load toward each holder) that hold a weight of `weight` N at rest, in
/// the order given; all zero where no direction is given.
pub fn static_tensions(directions: &[Vector3<f64>], weight: f64) -> Vec<f64> {
    let n = directions.len();
    if n == 0 {
        return Vec::new();
    }
    let a = DMatrix::from_fn(3, n, |row, k| directions[k][row]);
    let b = DVector::from_column_slice(&[0.0, 0.0, -weight]);
    let tolerance = TENSION_ROUNDOFF * weight.abs().max(f64::MIN_POSITIVE);
    if let Some(x) = least_squares(&a, &b)
        && x.iter().all(|&t| t >= -tolerance)
    {
        return x.iter().map(|&t| t.max(0.0)).collect();
    }
    non_negative(&a, &b, tolerance)
        .iter()
        .map(|&t| t.max(0.0))
        .collect()
}

/// The force each cable pulls its vehicle with at t = 0, N, NED: along
/// the cable toward the load, its tension in the static equilibrium of
/// the load under the taut cables that meet it (all its cables where none
/// is taut: the load falls onto them).
pub(super) fn cable_pulls(
    world: &WorldSpec,
    cables: &[(&Spanned<FileCable>, CableSpec)],
) -> Vec<nalgebra::Vector3<f64>> {
    let mut pulls = vec![nalgebra::Vector3::zeros(); cables.len()];
    for (j, load) in world.loads.iter().enumerate() {
        let mine: Vec<usize> = (0..cables.len())
            .filter(|&k| cables[k].1.load == j)
            .collect();
        let toward = |k: usize| {
            let x = world.vehicles[cables[k].1.vehicle].initial.position;
            (x - load.position).try_normalize(0.0).unwrap_or_default()
        };
        let taut = |k: &usize| {
            let c = &cables[*k].1;
            let x = world.vehicles[c.vehicle].initial.position;
            let slack = super::limits::STRETCH_TOLERANCE * c.length
                + 4.0 * f64::EPSILON * (x.norm() + load.position.norm());
            (x - load.position).norm() >= c.length - slack
        };
        let mut holding: Vec<usize> = mine.iter().copied().filter(taut).collect();
        if holding.is_empty() {
            holding = mine;
        }
        if holding.is_empty() {
            continue;
        }
        let g = world.gravity;
        let directions: Vec<_> = holding.iter().map(|&k| toward(k)).collect();
        let tensions = static_tensions(&directions, load.mass * g);
        for ((&k, u), t) in holding.iter().zip(&directions).zip(tensions) {
            pulls[k] = -u * t;
        }
    }
    pulls
}

/// The minimum-norm least-squares solution of `a x = b`.
fn least_squares(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let svd = a.clone().svd(true, true);
    let largest = svd.singular_values.max();
    svd.solve(b, largest * 1e-12).ok()
}

/// Lawson and Hanson's non-negative least squares of `a x = b`.
fn non_negative(a: &DMatrix<f64>, b: &DVector<f64>, tolerance: f64) -> DVector<f64> {
    let n = a.ncols();
    let mut x = DVector::zeros(n);
    let mut passive = vec![false; n];
    // Each outer round adds a column; each inner one drops at least one:
    // 3n rounds bound both.
    for _ in 0..3 * n + 3 {
        let gradient = a.transpose() * (b - a * &x);
        let next = (0..n)
            .filter(|&k| !passive[k] && gradient[k] > tolerance)
            .max_by(|&i, &j| gradient[i].total_cmp(&gradient[j]));
        let Some(entering) = next else { break };
        passive[entering] = true;
        for _ in 0..=n {
            let z = restricted(a, b, &passive);
            let bad: Vec<usize> = (0..n).filter(|&k| passive[k] && z[k] <= 0.0).collect();
            if bad.is_empty() {
                x = z;
                break;
            }
            let alpha = bad
                .iter()
                .map(|&k| x[k] / (x[k] - z[k]))
                .fold(f64::INFINITY, f64::min);
            x += (z - &x) * alpha;
            for k in 0..n {
                if passive[k] && x[k] <= tolerance {
                    passive[k] = false;
                    x[k] = 0.0;
                }
            }
        }
    }
    x
}

/// The least-squares solution of `a x = b` over the `passive` columns,
/// the others zero.
fn restricted(a: &DMatrix<f64>, b: &DVector<f64>, passive: &[bool]) -> DVector<f64> {
    let columns: Vec<usize> = (0..passive.len()).filter(|&k| passive[k]).collect();
    let sub = a.select_columns(&columns);
    let solved = least_squares(&sub, b).unwrap_or_else(|| DVector::zeros(columns.len()));
    let mut z = DVector::zeros(passive.len());
    for (slot, &k) in columns.iter().enumerate() {
        z[k] = solved[slot];
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit direction `angle` rad from the up vertical, toward +e2
    /// (positive) or -e2 (negative angles).
    fn toward(angle: f64) -> Vector3<f64> {
        Vector3::new(0.0, angle.sin(), -angle.cos())
    }

    #[test]
    fn two_cables_in_a_plane_take_w_sin_b_over_sin_a_plus_b() {
        let w = 0.05 * 9.81;
        for (a, b) in [(0.3_f64, 0.9_f64), (0.05, 1.2), (0.5, 0.5), (1.0, 0.2)] {
            let t = static_tensions(&[toward(-a), toward(b)], w);
            let exact = [w * b.sin() / (a + b).sin(), w * a.sin() / (a + b).sin()];
            for k in 0..2 {
                assert!((t[k] - exact[k]).abs() < 1e-14, "{a} {b}: {t:?} {exact:?}");
            }
        }
    }

    #[test]
    fn one_vertical_cable_takes_the_whole_weight_and_equal_ones_share_it() {
        let t = static_tensions(&[toward(0.0)], 2.0);
        assert!((t[0] - 2.0).abs() < 1e-14, "{t:?}");
        let t = static_tensions(&[toward(0.0); 4], 2.0);
        for share in t {
            assert!((share - 0.5).abs() < 1e-14, "{share}");
        }
    }

    #[test]
    fn a_cable_that_would_have_to_push_takes_nothing() {
        // A cable 36.87 deg off the vertical, u1 = (0, 0.6, -0.8), and one
        // straight down, u2 = e3: the least-squares solution has the
        // second push (T2 = -1); with T2 = 0 the best T1 minimises
        // (0.6 T1)^2 + (1 - 0.8 T1)^2, at T1 = 0.8.
        let slanted = Vector3::new(0.0, 0.6, -0.8);
        let t = static_tensions(&[slanted, Vector3::z()], 1.0);
        assert!((t[0] - 0.8).abs() < 1e-14, "{t:?}");
        assert_eq!(t[1], 0.0);
        // Three cables fanned around the vertical, one far off to the side
        // of the other two: every tension is non-negative and they hold
        // the weight.
        let dirs = [
            toward(-0.2),
            toward(0.3),
            Vector3::new(0.9, 0.0, -0.1).normalize(),
        ];
        let t = static_tensions(&dirs, 1.0);
        let total: Vector3<f64> = dirs.iter().zip(&t).map(|(u, t)| u * *t).sum();
        assert!(t.iter().all(|&v| v >= 0.0), "{t:?}");
        assert!(
            (total - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12,
            "{total}"
        );
    }
}
