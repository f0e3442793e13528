//! The vector, matrix and quaternion operations the firmware's geometric
//! controllers compute with (its `math3d.h`), in `f32` and in the order of
//! operations that fixes their roundoff: a dot product sums its terms from
//! x to z, a matrix product accumulates each entry from zero, a sum of four
//! vectors adds them in pairs. Written from the formulas they implement.
//!
//! Matrices are row-major, `m[row][col]`. Quaternions are `[x, y, z, w]`,
//! as the firmware stores them.

use super::Vec3;

/// A 3x3 matrix, row-major.
pub type Mat3 = [[f32; 3]; 3];

/// A quaternion, `[x, y, z, w]`.
pub type Quat = [f32; 4];

/// Degrees to radians: `(pi / 180) deg`, the factor rounded to f32 first
/// (`math3d.h:46`).
#[inline]
pub fn radians(degrees: f32) -> f32 {
    (std::f32::consts::PI / 180.0) * degrees
}

/// Radians to degrees: `(180 / pi) rad` (`math3d.h:47`).
#[inline]
pub fn degrees(radians: f32) -> f32 {
    (180.0 / std::f32::consts::PI) * radians
}

/// `value` held to `[min, max]` as the firmware's `clamp` holds it
/// (`math3d.h:77-81`): below `min` gives `min`, else above `max` gives
/// `max`, else the value itself (a NaN passes through; `min > max` gives
/// `min` for values below it).
#[inline]
pub fn clamp(value: f32, min: f32, max: f32) -> f32 {
    if value < min {
        min
    } else if value > max {
        max
    } else {
        value
    }
}

/// `a . b = ax bx + ay by + az bz`, summed left to right (`math3d.h:157`).
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f32 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// `a x b` (`math3d.h:201`).
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `|v| = sqrt(v . v)` (`math3d.h:177`).
#[inline]
pub fn norm(v: Vec3) -> f32 {
    dot(v, v).sqrt()
}

/// `v / |v|`, as `v` scaled by the reciprocal of its norm (`math3d.h:145,189`);
/// no check for zero.
#[inline]
pub fn normalize(v: Vec3) -> Vec3 {
    v * (1.0 / norm(v))
}

/// `(a + b) + (c + d)`, the grouping of `vadd4` (`math3d.h:292`).
#[inline]
pub fn add4(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Vec3 {
    (a + b) + (c + d)
}

/// `M v`, each row summed left to right (`math3d.h:465`).
#[inline]
pub fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    Vec3::new(
        m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
        m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
        m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
    )
}

/// `A B`, each entry accumulated from zero over k (`math3d.h:472`).
#[inline]
pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut ab = [[0.0; 3]; 3];
    for (i, row) in ab.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            let mut sum = 0.0f32;
            for k in 0..3 {
                sum += a[i][k] * b[k][j];
            }
            *entry = sum;
        }
    }
    ab
}

/// `A^T`.
#[inline]
pub fn transpose(m: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for (i, row) in m.iter().enumerate() {
        for (j, &entry) in row.iter().enumerate() {
            t[j][i] = entry;
        }
    }
    t
}

/// The matrix with columns `a`, `b`, `c`.
#[inline]
pub fn from_columns(a: Vec3, b: Vec3, c: Vec3) -> Mat3 {
    [[a.x, b.x, c.x], [a.y, b.y, c.y], [a.z, b.z, c.z]]
}

/// Column `j` of `m`.
#[inline]
pub fn column(m: &Mat3, j: usize) -> Vec3 {
    Vec3::new(m[0][j], m[1][j], m[2][j])
}

/// The rotation matrix of a unit quaternion `[x, y, z, w]`: diagonal
/// `1 - 2(b^2 + c^2)` written `1 - 2b b - 2c c`, off-diagonal `2ab -+ 2cw`
/// (`math3d.h:709-727`).
#[inline]
pub fn quat_to_matrix(q: Quat) -> Mat3 {
    let [x, y, z, w] = q;
    [
        [
            1.0 - 2.0 * y * y - 2.0 * z * z,
            2.0 * x * y - 2.0 * z * w,
            2.0 * x * z + 2.0 * y * w,
        ],
        [
            2.0 * x * y + 2.0 * z * w,
            1.0 - 2.0 * x * x - 2.0 * z * z,
            2.0 * y * z - 2.0 * x * w,
        ],
        [
            2.0 * x * z - 2.0 * y * w,
            2.0 * y * z + 2.0 * x * w,
            1.0 - 2.0 * x * x - 2.0 * y * y,
        ],
    ]
}

/// The quaternion of a rotation matrix, each component's magnitude from
/// the diagonal, `|q_i| = sqrt(max(0, 1 +- m00 +- m11 +- m22)) / 2`, and
/// the signs of x, y, z from the antisymmetric part with w >= 0
/// (`math3d.h:664-673`).
#[inline]
pub fn matrix_to_quat(m: &Mat3) -> Quat {
    let half_root = |s: f32| s.max(0.0).sqrt() / 2.0;
    let w = half_root(1.0 + m[0][0] + m[1][1] + m[2][2]);
    let x = half_root(1.0 + m[0][0] - m[1][1] - m[2][2]);
    let y = half_root(1.0 - m[0][0] + m[1][1] - m[2][2]);
    let z = half_root(1.0 - m[0][0] - m[1][1] + m[2][2]);
    [
        x.copysign(m[2][1] - m[1][2]),
        y.copysign(m[0][2] - m[2][0]),
        z.copysign(m[1][0] - m[0][1]),
        w,
    ]
}

/// Roll, pitch and yaw (rad; ZYX Tait-Bryan, pitch in the true sign) of a
/// unit quaternion (`math3d.h:681-688`).
#[inline]
pub fn quat_to_rpy(q: Quat) -> Vec3 {
    let [x, y, z, w] = q;
    Vec3::new(
        (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y)),
        (2.0 * (w * y - x * z)).asin(),
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)),
    )
}

/// The quaternion of roll, pitch and yaw (rad; ZYX Tait-Bryan), from the
/// half-angle sines and cosines (`math3d.h:631-646`).
#[inline]
pub fn rpy_to_quat(rpy: Vec3) -> Quat {
    let (cr, sr) = ((rpy.x / 2.0).cos(), (rpy.x / 2.0).sin());
    let (cp, sp) = ((rpy.y / 2.0).cos(), (rpy.y / 2.0).sin());
    let (cy, sy) = ((rpy.z / 2.0).cos(), (rpy.z / 2.0).sin());
    [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ]
}

/// The firmware's quaternion product `qqmul(q, p)` (`math3d.h:745-751`),
/// each component summed in its order: the Hamilton product `p q`, its
/// factors the reverse of their written order, so that its rotation
/// matrix is `R(p) R(q)` (the rotation `q`, then `p`, both about the
/// fixed axes).
#[inline]
pub fn quat_mul_reversed(q: Quat, p: Quat) -> Quat {
    let [qx, qy, qz, qw] = q;
    let [px, py, pz, pw] = p;
    [
        qw * px + qz * py - qy * pz + qx * pw,
        -qz * px + qw * py + qx * pz + qy * pw,
        qy * px - qx * py + qw * pz + qz * pw,
        -qx * px - qy * py - qz * pz + qw * pw,
    ]
}

/// The conjugate `[-x, -y, -z, w]`, the inverse of a unit quaternion
/// (`math3d.h:753`).
#[inline]
pub fn quat_conj(q: Quat) -> Quat {
    [-q[0], -q[1], -q[2], q[3]]
}

/// `-q`, the same rotation (`math3d.h:758`).
#[inline]
pub fn quat_neg(q: Quat) -> Quat {
    [-q[0], -q[1], -q[2], -q[3]]
}

/// `q / |q|`, as `q` scaled by `1 / sqrt(x^2 + y^2 + z^2 + w^2)`
/// (`math3d.h:769,784-787`).
#[inline]
pub fn quat_normalize(q: Quat) -> Quat {
    let s = 1.0 / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [s * q[0], s * q[1], s * q[2], s * q[3]]
}

/// The state's or a setpoint's quaternion (`w`, `x`, `y`, `z`) as `[x, y, z, w]`.
#[inline]
pub fn quat_of(q: &nalgebra::Quaternion<f32>) -> Quat {
    [q.i, q.j, q.k, q.w]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_survives_the_round_trips_through_matrix_and_angles() {
        let rpy = Vec3::new(0.3, -0.7, 2.9);
        let q = rpy_to_quat(rpy);
        let back = quat_to_rpy(matrix_to_quat(&quat_to_matrix(q)));
        assert!((back - rpy).abs().max() < 1e-5, "{back:?}");
        // The matrix is orthonormal and its columns are the body axes.
        let m = quat_to_matrix(q);
        let mtm = mat_mul(&transpose(&m), &m);
        for (i, row) in mtm.iter().enumerate() {
            for (j, &entry) in row.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((entry - want).abs() < 1e-6);
            }
        }
        let x_body = mat_vec(&m, Vec3::x());
        assert_eq!(x_body, column(&m, 0));
        assert!((cross(column(&m, 0), column(&m, 1)) - column(&m, 2)).norm() < 1e-6);
    }

    #[test]
    fn the_firmware_s_quaternion_product_composes_its_factors_in_reverse() {
        let q = rpy_to_quat(Vec3::new(0.2, 0.1, -1.0));
        let p = rpy_to_quat(Vec3::new(-0.5, 0.4, 0.3));
        let product = quat_to_matrix(quat_mul_reversed(q, p));
        let composed = mat_mul(&quat_to_matrix(p), &quat_to_matrix(q));
        for i in 0..3 {
            for j in 0..3 {
                assert!((product[i][j] - composed[i][j]).abs() < 1e-6);
            }
        }
        let unit = quat_mul_reversed(q, quat_conj(q));
        assert!((unit[3] - 1.0).abs() < 1e-6 && unit[..3].iter().all(|c| c.abs() < 1e-6));
        let n = quat_normalize([2.0, 0.0, 0.0, 0.0]);
        assert_eq!(n, [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(quat_neg([0.0, 0.0, 0.0, 1.0]), [0.0, 0.0, 0.0, -1.0]);
    }
}
