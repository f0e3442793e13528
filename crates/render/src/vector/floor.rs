//! The backdrop's opaque floor as the painter sees it: a flat polygon on
//! screen with its depth, to tell which marks lie behind it (and are
//! painted before it, so that it hides them as a depth buffer does).

/// Most opaque backdrop polygons a mark is tested against (a floor is
/// a few quads).
pub(super) const MAX_FLOORS: usize = 64;

/// An opaque backdrop polygon as a plane over its screen outline: depth
/// is affine in x and y (an orthographic camera, a flat polygon).
pub(super) struct Floor {
    outline: Vec<[f64; 2]>,
    /// depth = a x + b y + c.
    plane: [f64; 3],
}

impl Floor {
    pub(super) fn new(corners: &[[f64; 3]]) -> Option<Floor> {
        let p = corners.first()?;
        // The corner pair spanning the largest area fixes the plane best.
        let mut best: Option<([f64; 3], [f64; 3], f64)> = None;
        for q in &corners[1..] {
            for r in &corners[1..] {
                let (u, v) = (sub(*q, *p), sub(*r, *p));
                let det = u[0] * v[1] - u[1] * v[0];
                if best.is_none_or(|b| det.abs() > b.2.abs()) {
                    best = Some((u, v, det));
                }
            }
        }
        let (u, v, det) = best?;
        if det.abs() < 1e-9 {
            return None;
        }
        let a = (u[2] * v[1] - v[2] * u[1]) / det;
        let b = (u[0] * v[2] - v[0] * u[2]) / det;
        let c = p[2] - a * p[0] - b * p[1];
        Some(Floor {
            outline: corners.iter().map(|q| [q[0], q[1]]).collect(),
            plane: [a, b, c],
        })
    }

    /// The polygon's depth at pixel (x, y), where it covers it.
    pub(super) fn depth_at(&self, x: f64, y: f64) -> Option<f64> {
        let mut inside = false;
        let n = self.outline.len();
        for i in 0..n {
            let (p, q) = (self.outline[i], self.outline[(i + 1) % n]);
            if (p[1] > y) != (q[1] > y) && x < p[0] + (y - p[1]) / (q[1] - p[1]) * (q[0] - p[0]) {
                inside = !inside;
            }
        }
        let [a, b, c] = self.plane;
        inside.then_some(a * x + b * y + c)
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
