//! What a valid scenario value is: one check per kind of field, used both
//! for scenario files and for the command-line flags that override them.
//! Each returns the end of a sentence that starts with the field's name.

use nalgebra::Matrix3;

/// Default integration step, s.
pub const DEFAULT_DT: f64 = 0.001;
/// Default output samples per second.
pub const DEFAULT_FPS: u32 = 60;
/// Longest simulated span accepted, s (one day: far past any battery).
pub const MAX_DURATION: f64 = 86_400.0;
/// Largest integration step accepted, s.
pub const MAX_DT: f64 = 1.0;
/// Largest output rate accepted, samples per second.
pub const MAX_FPS: i64 = 10_000;
/// How far from orthonormal a given initial rotation may be, `max |R^T R - I|`.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

fn finite(v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("must be a finite number, got {v}"))
    }
}

/// A simulated span: positive and at most [`MAX_DURATION`].
pub fn duration(v: f64) -> Result<(), String> {
    positive(v)?;
    if v > MAX_DURATION {
        return Err(format!(
            "is {v} s, more than the {MAX_DURATION} s (one day) accepted"
        ));
    }
    Ok(())
}

/// An integration step: positive and at most [`MAX_DT`].
pub fn dt(v: f64) -> Result<(), String> {
    positive(v)?;
    if v > MAX_DT {
        return Err(format!("is {v} s, more than the {MAX_DT} s accepted"));
    }
    Ok(())
}

/// An output rate: a whole number from 1 to [`MAX_FPS`].
pub fn fps(v: i64) -> Result<(), String> {
    if (1..=MAX_FPS).contains(&v) {
        Ok(())
    } else {
        Err(format!(
            "must be a whole number of samples per second from 1 to {MAX_FPS}, got {v}"
        ))
    }
}

/// Finite and greater than zero.
pub fn positive(v: f64) -> Result<(), String> {
    finite(v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(format!("must be greater than zero, got {v}"))
    }
}

/// Finite and not negative.
pub fn non_negative(v: f64) -> Result<(), String> {
    finite(v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(format!("must not be negative, got {v}"))
    }
}

/// Every component finite.
pub fn finite_all<const N: usize>(v: [f64; N]) -> Result<(), String> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(format!(
            "must hold finite numbers, but entry {} is {}",
            i + 1,
            v[i]
        )),
    }
}

/// Rotor speeds: finite and not negative, rpm.
pub fn rpm(v: [f64; 4]) -> Result<(), String> {
    finite_all(v)?;
    match v.iter().position(|&x| x < 0.0) {
        None => Ok(()),
        Some(i) => Err(format!(
            "must not be negative, but rotor {} is {} rpm",
            i + 1,
            v[i]
        )),
    }
}

/// Principal moments of inertia: positive, and each at most the sum of the
/// other two (the triangle inequality every rigid body satisfies).
pub fn inertia(j: [f64; 3]) -> Result<(), String> {
    finite_all(j)?;
    if let Some(i) = j.iter().position(|&x| x <= 0.0) {
        return Err(format!(
            "must be positive, but J{} is {} kg m^2",
            i + 1,
            j[i]
        ));
    }
    for k in 0..3 {
        let others = j[(k + 1) % 3] + j[(k + 2) % 3];
        // A thin plate has J3 = J1 + J2 exactly; allow it within rounding.
        if j[k] > others * (1.0 + 1e-12) {
            return Err(format!(
                "violates the triangle inequality: J{} = {} kg m^2 exceeds the sum of the other two, {} kg m^2; no rigid body has such moments",
                k + 1,
                j[k],
                others
            ));
        }
    }
    Ok(())
}

/// A proper rotation within [`ROTATION_TOLERANCE`]: returns the nearest
/// exact rotation (polar factor) so that the run starts orthogonal to roundoff.
pub fn proper_rotation(m: &Matrix3<f64>) -> Result<Matrix3<f64>, String> {
    let defect = (m.transpose() * m - Matrix3::identity()).amax();
    if defect > ROTATION_TOLERANCE {
        return Err(format!(
            "is not orthonormal: max |R^T R - I| is {defect:.3e}, more than the {ROTATION_TOLERANCE:e} accepted"
        ));
    }
    let det = m.determinant();
    if det < 0.0 {
        return Err(format!(
            "has determinant {det:.6}, not +1: it is a reflection, not a rotation"
        ));
    }
    if defect <= f64::EPSILON {
        return Ok(*m);
    }
    let svd = m.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => Ok(u * v_t),
        _ => Err("could not be decomposed".to_string()),
    }
}
