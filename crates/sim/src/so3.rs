//! The rotation group SO(3): the hat map, its inverse, and the exponential
//! and logarithm maps.

use nalgebra::{Matrix3, Vector3};

/// Skew matrix of `v`: `hat(v) w = v x w`.
#[inline]
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Inverse of [`hat`]: the vector of a skew matrix (its skew part if it is not).
#[inline]
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// Rodrigues' formula, `exp(hat(v)) = I + a hat(v) + b hat(v)^2` with
/// `a = sin(th)/th`, `b = (1 - cos th)/th^2`, `th = |v|` (the report's
/// "Legendre polynomials" formula). Below `th = 1e-3` the coefficients come
/// from their Taylor series, which there are exact to roundoff, so that
/// small steps lose no digits to cancellation in `1 - cos th`.
#[inline]
pub fn exp(v: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b) = rodrigues_coefficients(v.norm_squared());
    let k = hat(v);
    Matrix3::identity() + k * a + k * k * b
}

/// The coefficients `(sin(th)/th, (1 - cos th)/th^2)` of Rodrigues' formula,
/// from `th^2`.
#[inline]
pub fn rodrigues_coefficients(th2: f64) -> (f64, f64) {
    if th2 < 1e-6 {
        // Truncation error of the series is below th^6/5040 < 1e-21.
        (
            1.0 - th2 / 6.0 * (1.0 - th2 / 20.0),
            0.5 - th2 / 24.0 * (1.0 - th2 / 30.0),
        )
    } else {
        let th = th2.sqrt();
        let half = 0.5 * th;
        // 1 - cos th = 2 sin^2(th/2), without cancellation.
        (th.sin() / th, 2.0 * (half.sin() / th).powi(2))
    }
}

/// Logarithm: the rotation vector `v` with `exp(hat(v)) = r`, `|v| <= pi`.
/// `r` must be a rotation matrix.
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let cos_th = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let skew = vee(r); // = sin(th) * axis
    let sin_th = skew.norm();
    let th = sin_th.atan2(cos_th);
    if th < 1e-4 {
        // sin(th)/th -> 1: series th/sin th = 1 + th^2/6.
        return skew * (1.0 + th * th / 6.0);
    }
    if th < std::f64::consts::PI - 1e-4 {
        return skew * (th / sin_th);
    }
    // Near pi the skew part vanishes; recover the axis from the symmetric
    // part, (R + R^T)/2 = cos th I + (1 - cos th) a a^T, taking the column
    // of a a^T with the largest diagonal entry for accuracy.
    let outer = ((r + r.transpose()) * 0.5 - Matrix3::identity() * cos_th) / (1.0 - cos_th);
    let i = (0..3)
        .max_by(|&i, &j| outer[(i, i)].total_cmp(&outer[(j, j)]))
        .unwrap_or(0);
    let mut axis = outer.column(i).into_owned();
    axis /= axis.norm();
    // Fix the sign from the (small) skew part.
    if axis.dot(&skew) < 0.0 {
        axis = -axis;
    }
    axis * th
}

/// Rotation angle of `r`, rad, in [0, pi].
pub fn angle(r: &Matrix3<f64>) -> f64 {
    log(r).norm()
}

/// Rotation from ZYX Euler angles (roll phi about e1, pitch theta about e2,
/// yaw psi about e3), radians: `R = Rz(psi) Ry(theta) Rx(phi)`.
pub fn from_euler_zyx(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    exp(&Vector3::new(0.0, 0.0, yaw))
        * exp(&Vector3::new(0.0, pitch, 0.0))
        * exp(&Vector3::new(roll, 0.0, 0.0))
}

/// ZYX Euler angles (roll, pitch, yaw), radians, of a rotation matrix.
pub fn to_euler_zyx(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    [roll, pitch, yaw]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hat_is_cross_product_and_vee_inverts_it() {
        let v = Vector3::new(0.3, -1.2, 2.5);
        let w = Vector3::new(-0.7, 0.4, 1.1);
        assert!((hat(&v) * w - v.cross(&w)).norm() < 1e-15);
        assert_eq!(vee(&hat(&v)), v);
    }

    #[test]
    fn exp_is_orthogonal_and_log_inverts_it_across_angles() {
        for &scale in &[
            1e-9,
            1e-5,
            9.9e-4,
            1.1e-3,
            0.1,
            1.0,
            3.0,
            std::f64::consts::PI - 1e-5,
        ] {
            let v = Vector3::new(0.48, -0.6, 0.64) * scale; // unit direction
            let r = exp(&v);
            let defect = (r.transpose() * r - Matrix3::identity()).amax();
            assert!(defect < 4e-16, "scale {scale}: {defect}");
            assert!((r.determinant() - 1.0).abs() < 1e-15);
            let back = log(&r);
            assert!((back - v).norm() < 1e-12 * scale.max(1e-3), "scale {scale}");
        }
    }

    #[test]
    fn series_and_closed_form_agree_at_the_switch() {
        let v = Vector3::new(1e-3, 0.0, 0.0);
        let below = exp(&(v * (1.0 - 1e-9)));
        let above = exp(&(v * (1.0 + 1e-9)));
        assert!((below - above).amax() < 1e-11);
    }

    #[test]
    fn euler_round_trip() {
        let r = from_euler_zyx(0.1, -0.4, 2.0);
        let e = to_euler_zyx(&r);
        assert!((e[0] - 0.1).abs() < 1e-14 && (e[1] + 0.4).abs() < 1e-14);
        assert!((e[2] - 2.0).abs() < 1e-14);
    }
}
