//! The camera: orthographic views of the NED world with down drawn down.
//!
//! World coordinates are the inertial NED frame (e1 north, e2 east, e3
//! down, metres). Every view keeps `-e3` (up) pointing up the screen,
//! except `top`, which looks down along `+e3` with north up the screen and
//! east to the right, as on a map. Depth is WebGPU's `[0, 1]`.

use nalgebra::{Matrix4, Point3, Vector3};

/// Where the camera looks from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum View {
    /// From south-west and above, looking north-east and down.
    #[default]
    Iso,
    /// From the south, looking north: east to the right, down down.
    Front,
    /// From the east, looking west: north to the right, down down.
    Side,
    /// From above, looking down: north up, east to the right.
    Top,
}

crate::names::named!(View, "view", {
    Iso => "iso",
    Front => "front",
    Side => "side",
    Top => "top",
});

impl View {
    /// Unit vector from the target towards the eye, and the world direction
    /// that is up on screen.
    pub fn axes(self) -> (Vector3<f64>, Vector3<f64>) {
        let up = -Vector3::z();
        match self {
            View::Iso => (Vector3::new(-1.0, -0.75, -0.8).normalize(), up),
            View::Front => (-Vector3::x(), up),
            View::Side => (Vector3::y(), up),
            View::Top => (-Vector3::z(), Vector3::x()),
        }
    }
}

/// How the camera moves over a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraMode {
    /// Fixed: frames the bounding box of the whole run.
    #[default]
    Fit,
    /// Centred on the vehicle, at a fixed zoom.
    Follow,
}

crate::names::named!(CameraMode, "camera", {
    Fit => "fit",
    Follow => "follow",
});

/// An axis-aligned box in the NED frame, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest north, east, down coordinates.
    pub min: Vector3<f64>,
    /// Largest north, east, down coordinates.
    pub max: Vector3<f64>,
}

impl Bounds {
    /// The box holding one point.
    pub fn point(p: Vector3<f64>) -> Self {
        Bounds { min: p, max: p }
    }

    /// Grow to hold `p`.
    pub fn include(&mut self, p: Vector3<f64>) {
        self.min = self.min.inf(&p);
        self.max = self.max.sup(&p);
    }

    /// This box grown to hold every one of `points`.
    pub fn including(mut self, points: impl IntoIterator<Item = Vector3<f64>>) -> Self {
        for p in points {
            self.include(p);
        }
        self
    }

    /// Grow by `margin` metres on every side.
    pub fn expanded(&self, margin: f64) -> Self {
        let m = Vector3::repeat(margin);
        Bounds {
            min: self.min - m,
            max: self.max + m,
        }
    }

    /// Edge lengths, metres.
    pub fn size(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// Centre, metres.
    pub fn center(&self) -> Vector3<f64> {
        (self.min + self.max) * 0.5
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vector3<f64>; 8] {
        let (a, b) = (self.min, self.max);
        std::array::from_fn(|i| {
            Vector3::new(
                if i & 1 == 0 { a.x } else { b.x },
                if i & 2 == 0 { a.y } else { b.y },
                if i & 4 == 0 { a.z } else { b.z },
            )
        })
    }
}

/// An orthographic camera for a target of `width` x `height` pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    view: Matrix4<f64>,
    projection: Matrix4<f64>,
    /// Target width, pixels.
    pub width: u32,
    /// Target height, pixels.
    pub height: u32,
}

/// Fraction of the image left free around a fitted box on each side.
const FIT_MARGIN: f64 = 0.06;

impl Camera {
    /// A camera that shows every sphere of `spheres` (centre, radius, m)
    /// from `view`, centred in the band of the image between `insets`
    /// (pixels kept free at the top and at the bottom, for text panels),
    /// with a small margin; everything in `depth_box` lies within the depth
    /// range.
    pub fn fit(
        spheres: &[(Vector3<f64>, f64)],
        depth_box: &Bounds,
        view: View,
        width: u32,
        height: u32,
        insets: (f64, f64),
    ) -> Camera {
        let (look, radius) = looking(view, depth_box);
        // Extent of the spheres in view space.
        let (mut lo, mut hi) = sphere_extent(&look, spheres);
        if spheres.is_empty() {
            (lo, hi) = (-Vector3::repeat(1.0), Vector3::repeat(1.0));
        }
        let full = f64::from(height.max(1));
        let (top, bottom) = insets;
        let band = (full - top - bottom).max(0.25 * full);
        let band_aspect = f64::from(width) / band;
        let half_w = 0.5 * (hi.x - lo.x);
        let half_h = 0.5 * (hi.y - lo.y);
        let band_half = (half_h.max(half_w / band_aspect)).max(1e-3) / (1.0 - 2.0 * FIT_MARGIN);
        let half_height = band_half * full / band;
        let aspect = f64::from(width) / full;
        // Move the picture's centre to the middle of the band.
        let band_centre = top + 0.5 * band;
        let ndc_y = 1.0 - 2.0 * band_centre / full;
        let half = (half_height * aspect, half_height);
        Camera::centred(look, radius, (lo, hi), (0.0, ndc_y), half, (width, height))
    }

    /// The camera of `look` (from [`looking`], at `radius`) with the view
    /// space box `lo`..`hi` re-centred and drawn at `ndc` (normalised
    /// device coordinates), `half` its half width and height, m.
    fn centred(
        look: Matrix4<f64>,
        radius: f64,
        (lo, hi): (Vector3<f64>, Vector3<f64>),
        ndc: (f64, f64),
        half: (f64, f64),
        (width, height): (u32, u32),
    ) -> Camera {
        let shift = Vector3::new(0.5 * (hi.x + lo.x), 0.5 * (hi.y + lo.y), 0.0);
        // The eye sits 2 r from the box centre: the box lies within r of it,
        // and so do the spheres, which it holds.
        let projection = Matrix4::new_translation(&Vector3::new(ndc.0, ndc.1, 0.0))
            * orthographic(half.0, half.1, 0.5 * radius, 3.5 * radius);
        Camera {
            view: Matrix4::new_translation(&-shift) * look,
            projection,
            width,
            height,
        }
    }

    /// A camera that draws the spheres of `spheres` (centre, radius, m)
    /// from `view` with their screen box exactly `region` (pixels: x0, y0,
    /// x1, y1, y down) in its binding dimension, centred in `region` in
    /// the other; everything in `depth_box` lies within the depth range.
    pub fn fit_region(
        spheres: &[(Vector3<f64>, f64)],
        depth_box: &Bounds,
        view: View,
        width: u32,
        height: u32,
        region: [f64; 4],
    ) -> Camera {
        let (look, radius) = looking(view, depth_box);
        let (lo, hi) = view_extent(&look, spheres);
        let (rw, rh) = (
            (region[2] - region[0]).max(1.0),
            (region[3] - region[1]).max(1.0),
        );
        // Metres per pixel: the binding dimension fills the region.
        let mpp = ((hi.x - lo.x) / rw).max((hi.y - lo.y) / rh).max(1e-9);
        let full = f64::from(height.max(1));
        let half_height = 0.5 * full * mpp;
        let aspect = f64::from(width.max(1)) / full;
        // The region's centre in normalised device coordinates.
        let ndc_x = 2.0 * (0.5 * (region[0] + region[2])) / f64::from(width.max(1)) - 1.0;
        let ndc_y = 1.0 - 2.0 * (0.5 * (region[1] + region[3])) / full;
        let half = (half_height * aspect, half_height);
        Camera::centred(
            look,
            radius,
            (lo, hi),
            (ndc_x, ndc_y),
            half,
            (width, height),
        )
    }

    /// Screen box (pixels: x0, y0, x1, y1) of the spheres `spheres`.
    pub fn screen_box(&self, spheres: &[(Vector3<f64>, f64)]) -> [f64; 4] {
        let per_metre = 1.0 / self.metres_per_pixel().max(1e-300);
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for (c, r) in spheres {
            let (x, y, _) = self.project(*c);
            let r = r * per_metre;
            b = [
                b[0].min(x - r),
                b[1].min(y - r),
                b[2].max(x + r),
                b[3].max(y + r),
            ];
        }
        b
    }

    /// The world point (NED, m) drawn at pixel `(x, y)` at depth `depth`
    /// (0 near, 1 far): the inverse of [`Camera::project`].
    pub fn unproject(&self, x: f64, y: f64, depth: f64) -> Vector3<f64> {
        let ndc = Vector3::new(
            2.0 * x / f64::from(self.width.max(1)) - 1.0,
            1.0 - 2.0 * y / f64::from(self.height.max(1)),
            depth,
        );
        let inverse = self
            .view_projection()
            .try_inverse()
            .unwrap_or_else(Matrix4::identity);
        let p = inverse * ndc.push(1.0);
        p.xyz() / p.w
    }

    /// A camera centred on `target` that shows `half_height` metres above
    /// and below it, from `view`; `depth` m of scene either side of the
    /// target stay inside the depth range.
    pub fn follow(
        target: Vector3<f64>,
        half_height: f64,
        depth: f64,
        view: View,
        width: u32,
        height: u32,
    ) -> Camera {
        let aspect = f64::from(width) / f64::from(height.max(1));
        let (towards_eye, up) = view.axes();
        let distance = depth.max(half_height).max(1e-3) * 2.0;
        let view_matrix = look_at(target + towards_eye * distance, target, up);
        let half = half_height.max(1e-3) / (1.0 - 2.0 * FIT_MARGIN);
        Camera {
            view: view_matrix,
            projection: orthographic(half * aspect, half, 1e-3 * distance, 2.0 * distance),
            width,
            height,
        }
    }

    /// World-to-clip matrix, for the shaders.
    pub fn view_projection(&self) -> Matrix4<f64> {
        self.projection * self.view
    }

    /// Pixel position (x right, y down, origin at the top-left corner of
    /// the image, pixel centres at half-integers) and depth in `[0, 1]` of
    /// a world point (NED, metres).
    pub fn project(&self, p: Vector3<f64>) -> (f64, f64, f64) {
        let clip = self.view_projection() * p.push(1.0);
        let ndc = clip.xyz() / clip.w;
        let x = (ndc.x + 1.0) * 0.5 * f64::from(self.width);
        let y = (1.0 - ndc.y) * 0.5 * f64::from(self.height);
        (x, y, ndc.z)
    }

    /// Metres per pixel on screen.
    pub fn metres_per_pixel(&self) -> f64 {
        2.0 / (self.projection[(1, 1)] * f64::from(self.height))
    }

    /// Unit vector from the scene towards the camera, world frame.
    pub fn towards_eye(&self) -> Vector3<f64> {
        // The third row of the view rotation is the eye's +z (towards it).
        Vector3::new(self.view[(2, 0)], self.view[(2, 1)], self.view[(2, 2)])
    }
}

/// Smallest and largest view-space coordinates of `spheres` seen through
/// `look` (a unit box round the origin where there are none).
fn view_extent(
    look: &Matrix4<f64>,
    spheres: &[(Vector3<f64>, f64)],
) -> (Vector3<f64>, Vector3<f64>) {
    let (lo, hi) = sphere_extent(look, spheres);
    if !(lo.iter().chain(hi.iter()).all(|v| v.is_finite())) {
        return (-Vector3::repeat(1.0), Vector3::repeat(1.0));
    }
    (lo, hi)
}

/// Smallest and largest view-space coordinates of `spheres` seen through
/// `look`, as they are (infinite where there are none).
fn sphere_extent(
    look: &Matrix4<f64>,
    spheres: &[(Vector3<f64>, f64)],
) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for (c, r) in spheres {
        let v = look.transform_point(&Point3::from(*c)).coords;
        lo = lo.inf(&(v - Vector3::repeat(*r)));
        hi = hi.sup(&(v + Vector3::repeat(*r)));
    }
    (lo, hi)
}

/// Right-handed look-at: the eye looks along its -z, with +y up.
/// The view matrix of `view` looking at the centre of `depth_box` from
/// twice its radius `r` (its diagonal, at least 1 µm), and `r`.
fn looking(view: View, depth_box: &Bounds) -> (Matrix4<f64>, f64) {
    let (towards_eye, up) = view.axes();
    let center = depth_box.center();
    let radius = depth_box.size().norm().max(1e-6);
    (
        look_at(center + towards_eye * radius * 2.0, center, up),
        radius,
    )
}

fn look_at(eye: Vector3<f64>, target: Vector3<f64>, up: Vector3<f64>) -> Matrix4<f64> {
    Matrix4::look_at_rh(&Point3::from(eye), &Point3::from(target), &up)
}

/// Orthographic projection with WebGPU depth: view-space z = -near maps
/// to 0 and z = -far to 1.
fn orthographic(half_width: f64, half_height: f64, near: f64, far: f64) -> Matrix4<f64> {
    let depth = (far - near).max(1e-9);
    Matrix4::new(
        1.0 / half_width,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0 / half_height,
        0.0,
        0.0,
        0.0,
        0.0,
        -1.0 / depth,
        -near / depth,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corners(b: &Bounds) -> Vec<(Vector3<f64>, f64)> {
        b.corners().iter().map(|c| (*c, 0.0)).collect()
    }

    fn unit_box() -> Bounds {
        let mut b = Bounds::point(Vector3::new(-1.0, -1.0, -1.0));
        b.include(Vector3::new(1.0, 1.0, 1.0));
        b
    }

    #[test]
    fn down_is_down_on_screen_in_side_views() {
        for view in [View::Iso, View::Front, View::Side] {
            let cam = Camera::fit(
                &corners(&unit_box()),
                &unit_box(),
                view,
                320,
                180,
                (0.0, 0.0),
            );
            let (_, y_up, _) = cam.project(Vector3::new(0.0, 0.0, -1.0));
            let (_, y_down, _) = cam.project(Vector3::new(0.0, 0.0, 1.0));
            assert!(y_down > y_up + 10.0, "{view:?}: {y_up} {y_down}");
        }
    }

    #[test]
    fn screen_directions_of_each_view() {
        let cam = |v| Camera::fit(&corners(&unit_box()), &unit_box(), v, 200, 200, (0.0, 0.0));
        let o = Vector3::zeros();
        let (n, e) = (Vector3::x(), Vector3::y());
        let d = |c: &Camera, p| {
            let (x0, y0, _) = c.project(o);
            let (x, y, _) = c.project(p);
            (x - x0, y - y0)
        };
        // Front: east to the right. Side: north to the right.
        assert!(d(&cam(View::Front), e).0 > 10.0);
        assert!(d(&cam(View::Side), n).0 > 10.0);
        // Top: north up the screen, east to the right.
        let top = cam(View::Top);
        assert!(d(&top, n).1 < -10.0);
        assert!(d(&top, e).0 > 10.0);
    }

    #[test]
    fn fit_keeps_every_corner_inside_with_depth_in_range() {
        let mut b = Bounds::point(Vector3::new(0.0, 0.0, 0.0));
        b.include(Vector3::new(2.0, 0.3, -1.3));
        for view in [View::Iso, View::Front, View::Side, View::Top] {
            let cam = Camera::fit(&corners(&b), &b, view, 320, 180, (20.0, 30.0));
            for c in b.corners() {
                let (x, y, z) = cam.project(c);
                assert!(
                    (0.0..=320.0).contains(&x) && (20.0..=150.0).contains(&y),
                    "{view:?} {x} {y}"
                );
                assert!((0.0..=1.0).contains(&z), "{view:?} depth {z}");
            }
        }
    }
}
