//! The small dense solve of a rig's tensions and impulses: at most
//! [`MAX_CABLES_PER_RIG`] unknowns, in fixed-size arrays.

use super::MAX_CABLES_PER_RIG;

/// Solve `a x = b` in place (`x` into `b`) for the leading `n` x `n`
/// block, by Gaussian elimination with partial pivoting. A pivot below
/// `1e-12` of the largest diagonal entry (dependent constraints: two
/// cables that hold the same distance) leaves that unknown 0.
pub(super) fn solve(
    a: &mut [[f64; MAX_CABLES_PER_RIG]; MAX_CABLES_PER_RIG],
    b: &mut [f64; MAX_CABLES_PER_RIG],
    n: usize,
) {
    if n == 1 {
        b[0] = if a[0][0] > 0.0 { b[0] / a[0][0] } else { 0.0 };
        return;
    }
    let scale = (0..n).map(|i| a[i][i].abs()).fold(0.0, f64::max);
    let tiny = 1e-12 * scale;
    let mut dead = [false; MAX_CABLES_PER_RIG];
    for col in 0..n {
        let pivot = (col..n)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap_or(col);
        if a[pivot][col].abs() <= tiny {
            dead[col] = true;
            continue;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let (top, rest) = a.split_at_mut(col + 1);
        let pivot_row = &top[col];
        for (offset, row) in rest[..n - col - 1].iter_mut().enumerate() {
            let factor = row[col] / pivot_row[col];
            if factor != 0.0 {
                for (x, p) in row[col..n].iter_mut().zip(&pivot_row[col..n]) {
                    *x -= factor * p;
                }
                b[col + 1 + offset] -= factor * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        if dead[col] {
            b[col] = 0.0;
            continue;
        }
        let mut sum = b[col];
        for k in col + 1..n {
            sum -= a[col][k] * b[k];
        }
        b[col] = sum / a[col][col];
    }
}
