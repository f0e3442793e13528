//! One recorded pose into quadframe's convention: the frame conversion
//! (ENU/FLU to NED/FRD, exact), and the attitude from a quaternion, ZYX
//! Euler angles or a rotation matrix, each checked.
//!
//! ENU/FLU to NED/FRD (docs/replay.md): `x_NED = P x_ENU` with
//! `P = [[0,1,0],[1,0,0],[0,0,-1]]` (north is ENU's y, east its x, down
//! its -z), and `R_NED = P R_ENU Q` with `Q = diag(1,-1,-1)`, the body
//! flip FRD to FLU (forward stays, right is -left, down is -up): a vector
//! in FRD body coordinates is `Q` of itself in FLU, turned by `R_ENU` into
//! ENU, and by `P` into NED. Both `P` and `Q` have entries 0 and +-1, so
//! the conversion only moves and negates numbers: it is exact.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use super::mapping::{AngleUnit, Frame};

/// How far a quaternion's length may be from 1 before it is refused
/// (relative): float32 logs are within 1e-6; anything farther is not a
/// unit quaternion that lost digits but something else.
pub const QUATERNION_TOLERANCE: f64 = 1e-2;

/// How far from orthonormal a recorded rotation matrix may be,
/// `max |R^T R - I|`; one within [`EXACT_ROTATION`] is kept as it is,
/// one farther (but within this) is made orthonormal.
pub const MATRIX_TOLERANCE: f64 = 1e-3;

/// A rotation matrix this close to orthonormal is kept bit for bit.
pub const EXACT_ROTATION: f64 = 1e-9;

/// Largest Euler angle accepted, in degrees (the scenario's own bound).
pub const MAX_EULER_DEG: f64 = 1e4;

/// Largest coordinate accepted, m (the scenario's own bound).
pub const MAX_POSITION: f64 = 1e6;

/// `P`: ENU coordinates to NED.
const P: Matrix3<f64> = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
/// `Q`: FRD body coordinates to FLU (its own inverse).
const Q: Matrix3<f64> = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);

/// A position in `frame` as NED.
pub fn position_to_ned(frame: Frame, p: Vector3<f64>) -> Vector3<f64> {
    match frame {
        Frame::Ned => p,
        Frame::Enu => Vector3::new(p.y, p.x, -p.z),
    }
}

/// A body-to-inertial rotation in `frame` (body FRD for NED, FLU for
/// ENU) as body FRD to NED: `P R Q` for ENU.
pub fn rotation_to_ned(frame: Frame, r: Matrix3<f64>) -> Matrix3<f64> {
    match frame {
        Frame::Ned => r,
        Frame::Enu => P * r * Q,
    }
}

/// `R = Rz(yaw) Ry(pitch) Rx(roll)`, the ZYX (yaw, pitch, roll) angles
/// in `unit`.
pub fn euler_zyx(angles: [f64; 3], unit: AngleUnit) -> Result<Matrix3<f64>, (usize, String)> {
    let limit = match unit {
        AngleUnit::Deg => MAX_EULER_DEG,
        AngleUnit::Rad => MAX_EULER_DEG.to_radians(),
    };
    if let Some(k) = angles.iter().position(|a| a.abs() > limit) {
        return Err((
            k,
            format!(
                "{} {} is more than the {} {} (about 28 turns) accepted",
                angles[k],
                unit.name(),
                limit,
                unit.name()
            ),
        ));
    }
    let [roll, pitch, yaw] = match unit {
        AngleUnit::Deg => angles.map(f64::to_radians),
        AngleUnit::Rad => angles,
    };
    Ok(Rotation3::from_euler_angles(roll, pitch, yaw).into_inner())
}

/// The rotation of the quaternion `(w, x, y, z)` (Hamilton, body to
/// inertial), normalised; refused where its length is zero or far from 1.
pub fn quaternion(q: [f64; 4]) -> Result<Matrix3<f64>, String> {
    let q = Quaternion::new(q[0], q[1], q[2], q[3]);
    let norm = q.norm();
    if norm == 0.0 {
        return Err("a quaternion of zero length; expected a unit quaternion".to_string());
    }
    if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(format!(
            "a quaternion of length {norm}; expected a unit quaternion (length 1 within {QUATERNION_TOLERANCE})"
        ));
    }
    Ok(UnitQuaternion::from_quaternion(q)
        .to_rotation_matrix()
        .into_inner())
}

/// A rotation matrix from its nine entries row by row: kept where it is
/// orthonormal to [`EXACT_ROTATION`], made orthonormal where it is within
/// [`MATRIX_TOLERANCE`], refused otherwise or where it is a reflection.
pub fn matrix(rows: [f64; 9]) -> Result<Matrix3<f64>, String> {
    let r = Matrix3::from_row_slice(&rows);
    let error = (r.transpose() * r - Matrix3::identity()).amax();
    if r.determinant() <= 0.0 {
        return Err(format!(
            "a matrix of determinant {}; expected a rotation (determinant +1)",
            r.determinant()
        ));
    }
    if error <= EXACT_ROTATION {
        return Ok(r);
    }
    if error > MATRIX_TOLERANCE {
        return Err(format!(
            "a matrix with max |R^T R - I| = {error:e}; expected a rotation (orthonormal within {MATRIX_TOLERANCE})"
        ));
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(q.to_rotation_matrix().into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rz(deg: f64) -> Matrix3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians()).into_inner()
    }
    fn ry(deg: f64) -> Matrix3<f64> {
        Rotation3::from_axis_angle(&Vector3::y_axis(), deg.to_radians()).into_inner()
    }
    fn rx(deg: f64) -> Matrix3<f64> {
        Rotation3::from_axis_angle(&Vector3::x_axis(), deg.to_radians()).into_inner()
    }
    fn close(a: Matrix3<f64>, b: Matrix3<f64>) -> bool {
        (a - b).amax() < 1e-15
    }

    #[test]
    fn enu_positions_swap_north_and_east_and_flip_up() {
        let p = position_to_ned(Frame::Enu, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(p, Vector3::new(2.0, 1.0, -3.0));
    }

    #[test]
    fn enu_level_nose_east_is_ned_yaw_ninety() {
        // ENU's identity: nose along x_ENU, east; in NED a yaw of +90 deg.
        assert_eq!(
            rotation_to_ned(Frame::Enu, Matrix3::identity()),
            rz(90.0).map(f64::round)
        );
        // ENU yaw +90 deg: nose north, level; NED's identity.
        let r = rotation_to_ned(Frame::Enu, rz(90.0));
        assert!(close(r, Matrix3::identity()), "{r}");
    }

    #[test]
    fn enu_roll_is_ned_roll_and_enu_pitch_is_ned_pitch_negated() {
        // Nose north in both; FLU's roll (left wing up) is FRD's roll
        // (right wing down); FLU's pitch about the left axis (nose down) is
        // FRD's pitch about the right axis negated.
        for a in [10.0, -35.0, 80.0] {
            assert!(close(rotation_to_ned(Frame::Enu, rz(90.0) * rx(a)), rx(a)));
            assert!(close(rotation_to_ned(Frame::Enu, rz(90.0) * ry(a)), ry(-a)));
            assert!(close(rotation_to_ned(Frame::Enu, rz(90.0 + a)), rz(-a)));
        }
    }

    #[test]
    fn the_conversion_maps_body_axes_exactly() {
        // Body forward, right, down of an ENU pose, in NED coordinates,
        // are the columns of P R Q.
        let r_enu = rz(30.0) * ry(20.0) * rx(-50.0);
        let r = rotation_to_ned(Frame::Enu, r_enu);
        let forward = P * r_enu * Vector3::x();
        let right = P * r_enu * -Vector3::y();
        let down = P * r_enu * -Vector3::z();
        assert_eq!(r.column(0), forward);
        assert_eq!(r.column(1), right);
        assert_eq!(r.column(2), down);
        assert!((r.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn euler_angles_are_zyx() {
        let r = euler_zyx([10.0, 20.0, 30.0], AngleUnit::Deg).unwrap();
        assert!(close(r, rz(30.0) * ry(20.0) * rx(10.0)));
        let r = euler_zyx([0.1, 0.2, 0.3], AngleUnit::Rad).unwrap();
        assert!(close(
            r,
            rz(0.3_f64.to_degrees()) * ry(0.2_f64.to_degrees()) * rx(0.1_f64.to_degrees())
        ));
        assert_eq!(euler_zyx([0.0, 2e4, 0.0], AngleUnit::Deg).unwrap_err().0, 1);
    }

    #[test]
    fn quaternions_are_hamilton_body_to_inertial() {
        let h = (0.5_f64).sqrt();
        // 90 deg about z: body x goes to inertial y.
        let r = quaternion([h, 0.0, 0.0, h]).unwrap();
        assert!(close(r, rz(90.0)));
        assert!(quaternion([0.0; 4]).unwrap_err().contains("zero length"));
        assert!(
            quaternion([2.0, 0.0, 0.0, 0.0])
                .unwrap_err()
                .contains("length 2")
        );
    }

    #[test]
    fn matrices_are_kept_or_refused() {
        let r = rz(40.0) * rx(10.0);
        let rows: Vec<f64> = r.transpose().iter().copied().collect();
        assert_eq!(matrix(rows.clone().try_into().unwrap()).unwrap(), r);
        let mut bad = rows;
        bad[0] += 0.1;
        assert!(
            matrix(bad.try_into().unwrap())
                .unwrap_err()
                .contains("orthonormal")
        );
        let flip = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0];
        assert!(matrix(flip).unwrap_err().contains("determinant"));
    }
}
