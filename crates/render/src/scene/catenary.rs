//! The curve a slack cable hangs in: a catenary of the cable's length
//! between its ends, under gravity along +e3, sampled by arc length (so
//! that it stays exact however tight or loose the cable is).

use nalgebra::Vector3;

/// The curve a slack cable hangs in: a catenary of its length between its
/// ends under gravity along +e3 (a vertical fold where the ends are one
/// above the other).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Catenary {
    from: Vector3<f64>,
    /// Unit horizontal direction from `from` towards the other end.
    across: Vector3<f64>,
    /// Horizontal distance between the ends, m.
    span: f64,
    length: f64,
    /// `None`: a vertical fold; else (c, x0, k, s1): height above `from`
    /// (up, m) at arc length s from the vertex is k + sqrt(c^2 + s^2),
    /// horizontal distance x0 + c asinh(s / c); the curve runs from s1
    /// to s1 + length.
    shape: Option<(f64, f64, f64, f64)>,
    /// Rise of the far end above `from`, m.
    rise: f64,
}

/// The slack curve between `from` and `to` of a cable `length` m long;
/// `None` where it is not longer than the distance between them (a taut
/// or stretched cable is straight) or anything is not finite.
pub fn catenary(from: Vector3<f64>, to: Vector3<f64>, length: f64) -> Option<Catenary> {
    let d = to - from;
    let chord = d.norm();
    if !(chord.is_finite() && length.is_finite() && length > chord * (1.0 + 1e-9)) {
        return None;
    }
    let rise = -d.z;
    let horizontal = Vector3::new(d.x, d.y, 0.0);
    let span = horizontal.norm();
    let across = horizontal.try_normalize(0.0).unwrap_or(Vector3::x());
    let mut curve = Catenary {
        from,
        across,
        span,
        length,
        shape: None,
        rise,
    };
    // sinh(xi) / xi = ratio, xi = span / (2 c), by bisection (it grows
    // with xi); a ratio beyond xi = 700 (sinh near overflow) is a fold.
    let ratio = (length * length - rise * rise).sqrt() / span;
    const XI_MAX: f64 = 700.0;
    if !(ratio.is_finite() && ratio < XI_MAX.sinh() / XI_MAX) {
        return Some(curve);
    }
    let (mut lo, mut hi) = (0.0f64, XI_MAX);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid.sinh() / mid < ratio {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    let xi = 0.5 * (lo + hi);
    let c = span / (2.0 * xi);
    let x0 = 0.5 * span - c * (rise / length).atanh();
    let s1 = c * (-x0 / c).sinh();
    let k = -(c * c + s1 * s1).sqrt();
    if [c, x0, s1, k].iter().all(|v| v.is_finite()) && c > 0.0 {
        curve.shape = Some((c, x0, k, s1));
    }
    Some(curve)
}

impl Catenary {
    /// The point a fraction `u` (0 to 1) of the cable's length from
    /// `from`, NED, m.
    pub fn at(&self, u: f64) -> Vector3<f64> {
        let s = u.clamp(0.0, 1.0) * self.length;
        let (x, up) = match self.shape {
            Some((c, x0, k, s1)) => {
                let s = s1 + s;
                (x0 + c * (s / c).asinh(), k + (c * c + s * s).sqrt())
            }
            None => {
                // Down from `from` to the bottom of the fold, then up.
                let bottom = 0.5 * (self.rise - self.length);
                let x = self.span * u.clamp(0.0, 1.0);
                if s < -bottom {
                    (x, -s)
                } else {
                    (x, bottom + (s + bottom))
                }
            }
        };
        self.from + self.across * x - Vector3::z() * up
    }

    /// The curve's lowest point (largest down coordinate), NED, m.
    pub fn lowest(&self) -> Vector3<f64> {
        let u = match self.shape {
            Some((_, _, _, s1)) => (-s1 / self.length).clamp(0.0, 1.0),
            None => (0.5 * (self.length - self.rise) / self.length).clamp(0.0, 1.0),
        };
        self.at(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn length_of(curve: &Catenary) -> f64 {
        (0..1000)
            .map(|k| (curve.at((k + 1) as f64 / 1000.0) - curve.at(k as f64 / 1000.0)).norm())
            .sum()
    }

    #[test]
    fn a_slack_cable_hangs_between_its_ends_with_its_length() {
        let a = Vector3::new(0.0, 0.0, -1.0);
        for b in [
            Vector3::new(0.3, 0.0, -1.0),
            Vector3::new(0.2, 0.1, -0.8),
            Vector3::new(0.0, 0.3, -0.7),
            Vector3::new(1e-13, 0.0, -0.9),
            Vector3::new(0.0, 0.0, -1.2),
        ] {
            let curve = catenary(a, b, 0.5).expect("slack");
            assert!((curve.at(0.0) - a).norm() < 1e-9, "{b:?}");
            assert!(
                (curve.at(1.0) - b).norm() < 1e-9,
                "{b:?}: {:?}",
                curve.at(1.0)
            );
            assert!((length_of(&curve) - 0.5).abs() < 1e-4, "{b:?}");
            // It sags: its lowest point is below both ends.
            let low = curve.lowest();
            assert!(low.z > a.z.max(b.z) + 1e-3, "{b:?}: {low:?}");
            // Symmetric ends: the lowest point halfway across.
        }
        let curve = catenary(a, Vector3::new(0.3, 0.0, -1.0), 0.5).unwrap();
        assert!((curve.lowest().x - 0.15).abs() < 1e-9);
        // Taut or stretched: straight, no curve.
        assert!(catenary(a, Vector3::new(0.5, 0.0, -1.0), 0.5).is_none());
        assert!(catenary(a, Vector3::new(0.6, 0.0, -1.0), 0.5).is_none());
        assert!(catenary(a, Vector3::repeat(f64::NAN), 0.5).is_none());
    }
}
