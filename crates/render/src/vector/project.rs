//! From a picture's [`SceneGeometry`] to flat 2D shapes in painter's
//! order, with the camera's own projection and the shaders' own rules:
//!
//! - a line instance is a segment `width` pixels wide with round caps
//!   (`shaders/line.wgsl`: coverage falls off over the pixel at half the
//!   width from the segment, caps included);
//! - a mesh triangle is filled with its colour times the Lambert shade
//!   `0.6 + 0.4 |n . light|` (`shaders/mesh.wgsl`), alpha unchanged;
//! - colours arrive in linear RGB and leave as sRGB, as the GPU's sRGB
//!   target writes them ([`super::paint`]).
//!
//! Order: the backdrop (ground, grid, shadows) first, in the GPU's pass
//! order (opaque triangles, opaque lines, translucent lines, translucent
//! triangles), since it lies behind everything and its marks lie in one
//! plane; then every other mark sorted by depth, the farthest first. A
//! mark behind the backdrop's opaque floor where it falls (an axis
//! pointing down through the ground) is painted before the backdrop, so
//! the floor hides it as the depth buffer does.
//! A depth buffer needs no order; a painter does, and sorts whole shapes
//! by their middle: so long opaque lines are cut into short pieces first
//! (a 1 m axis and a drone beside it each get the right order where they
//! overlap), and a fan of triangles in one colour and plane (a rotor
//! disc, a hub face) becomes one polygon, which shows no seams.

use nalgebra::Vector3;

use super::floor::{Floor, MAX_FLOORS};
use super::paint::Paint;
use crate::camera::Camera;
use crate::scene::{LineInstance, MeshVertex, SceneGeometry, Srgb, srgb_to_linear};

/// Longest piece an opaque line is cut into for sorting, pixels.
const PIECE_PX: f64 = 24.0;
/// Most pieces one line is cut into.
const MAX_PIECES: usize = 128;
/// Most pieces all of a picture's lines are cut into together: past
/// this, lines are kept whole, so that the shapes stay bounded whatever
/// the scene holds (a picture has some thousands of lines).
const MAX_CUT_PIECES: usize = 1 << 18;
/// How far beyond the image a shape may reach and still be kept, over
/// the image's larger side: farther marks are not drawn.
const REACH: f64 = 1.0;

/// One flat mark, in pixels (origin top left, y down).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A segment with round caps.
    Line {
        /// Start, pixels.
        from: [f64; 2],
        /// End, pixels.
        to: [f64; 2],
        /// Width, pixels.
        width: f64,
        /// Colour.
        paint: Paint,
    },
    /// A filled polygon (a triangle, or a fan of them merged).
    Polygon {
        /// Corners, pixels.
        points: Vec<[f64; 2]>,
        /// Colour.
        paint: Paint,
    },
}

/// A shape and the depth it is sorted by (0 near, 1 far).
struct Placed {
    depth: f64,
    shape: Shape,
    /// An opaque polygon's corners with their depths (pixels, depth),
    /// for the backdrop to hide what lies behind it.
    floor: Option<Vec<[f64; 3]>>,
}

/// The projected scene: the backdrop, then the rest in painter's order;
/// translucent marks' opacity set for `background` ([`Paint::over`]).
pub fn shapes(geometry: &SceneGeometry, camera: &Camera, background: Srgb) -> Vec<Shape> {
    let bg = srgb_to_linear(background, 1.0);
    let view = View::new(camera, [bg[0], bg[1], bg[2]]);
    let [opaque, lines, translucent_lines, translucent] = geometry.backdrop;
    let split = |n: usize, len: usize| n.min(len);
    let (o, l, tl, t) = (
        split(opaque, geometry.opaque.len()),
        split(lines, geometry.lines.len()),
        split(translucent_lines, geometry.translucent_lines.len()),
        split(translucent, geometry.translucent.len()),
    );
    let mut out = Vec::new();
    // The backdrop, in pass order, as built.
    let mut backdrop = Vec::new();
    view.triangles(&geometry.opaque[..o], &mut backdrop);
    let mut whole = 0;
    view.lines(&geometry.lines[..l], &mut whole, &mut backdrop);
    view.lines(&geometry.translucent_lines[..tl], &mut whole, &mut backdrop);
    view.triangles(&geometry.translucent[..t], &mut backdrop);
    // The opaque backdrop (a floor) hides what lies behind it, as the
    // depth buffer does: a mark farther than the floor where it falls
    // (an axis pointing down through the ground) is painted before it.
    let floors: Vec<Floor> = backdrop
        .iter()
        .take(MAX_FLOORS)
        .filter_map(|p| p.floor.as_deref())
        .filter_map(Floor::new)
        .collect();
    // The rest, sorted: stable, so that marks at one depth keep pass order.
    let mut rest = Vec::new();
    view.triangles(&geometry.opaque[o..], &mut rest);
    let mut budget = MAX_CUT_PIECES;
    view.lines(&geometry.lines[l..], &mut budget, &mut rest);
    view.lines(&geometry.translucent_lines[tl..], &mut whole, &mut rest);
    view.triangles(&geometry.translucent[t..], &mut rest);
    rest.sort_by(|a, b| b.depth.total_cmp(&a.depth));
    let (hidden, seen): (Vec<Placed>, Vec<Placed>) = rest.into_iter().partition(|p| {
        let (x, y) = p.shape.centre();
        floors
            .iter()
            .any(|f| f.depth_at(x, y).is_some_and(|d| p.depth > d))
    });
    out.extend(hidden.into_iter().map(|p| p.shape));
    out.extend(backdrop.into_iter().map(|p| p.shape));
    out.extend(seen.into_iter().map(|p| p.shape));
    out
}

impl Shape {
    /// The middle of the shape, pixels.
    fn centre(&self) -> (f64, f64) {
        match self {
            Shape::Line { from, to, .. } => (0.5 * (from[0] + to[0]), 0.5 * (from[1] + to[1])),
            Shape::Polygon { points, .. } => {
                let n = points.len().max(1) as f64;
                let (x, y) = points
                    .iter()
                    .fold((0.0, 0.0), |(x, y), p| (x + p[0], y + p[1]));
                (x / n, y / n)
            }
        }
    }
}

/// The camera and what it keeps.
struct View<'a> {
    camera: &'a Camera,
    light: Vector3<f64>,
    /// The box shapes must touch to be kept, pixels: x0, y0, x1, y1.
    keep: [f64; 4],
    /// The background, linear RGB.
    background: [f32; 3],
}

impl View<'_> {
    fn new(camera: &Camera, background: [f32; 3]) -> View<'_> {
        let (w, h) = (f64::from(camera.width), f64::from(camera.height));
        let reach = REACH * w.max(h);
        View {
            camera,
            light: crate::renderer::light(),
            keep: [-reach, -reach, w + reach, h + reach],
            background,
        }
    }

    fn project(&self, p: [f32; 3]) -> Option<[f64; 3]> {
        let (x, y, z) = self.camera.project(Vector3::new(
            f64::from(p[0]),
            f64::from(p[1]),
            f64::from(p[2]),
        ));
        [x, y, z].iter().all(|v| v.is_finite()).then_some([x, y, z])
    }

    /// Project `lines`, each cut into pieces of at most [`PIECE_PX`]
    /// while `budget` (pieces beyond the first of each line) lasts: 0
    /// keeps every line whole.
    fn lines(&self, lines: &[LineInstance], budget: &mut usize, out: &mut Vec<Placed>) {
        for line in lines {
            let [ax, ay, az, width] = line.start_width;
            let [bx, by, bz, _] = line.end_pad;
            let (Some(a), Some(b)) = (self.project([ax, ay, az]), self.project([bx, by, bz]))
            else {
                continue;
            };
            let width = f64::from(width);
            // Outside the depth range the GPU clips the segment away.
            if !width.is_finite() || width <= 0.0 || (a[2].max(b[2]) < 0.0 || a[2].min(b[2]) > 1.0)
            {
                continue;
            }
            let Some((a, b)) = clip(a, b, self.keep) else {
                continue;
            };
            let paint = Paint::over(line.color, self.background);
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            let pieces = ((length / PIECE_PX).ceil() as usize)
                .clamp(1, MAX_PIECES)
                .min(*budget + 1);
            *budget -= pieces - 1;
            let at = |u: f64| std::array::from_fn::<f64, 3, _>(|k| a[k] + (b[k] - a[k]) * u);
            for i in 0..pieces {
                let (p, q) = (
                    at(i as f64 / pieces as f64),
                    at((i + 1) as f64 / pieces as f64),
                );
                out.push(Placed {
                    depth: 0.5 * (p[2] + q[2]),
                    floor: None,
                    shape: Shape::Line {
                        from: [p[0], p[1]],
                        to: [q[0], q[1]],
                        width,
                        paint,
                    },
                });
            }
        }
    }

    /// Triangles, each fan of consecutive ones in one colour and plane
    /// sharing its first corner merged into one polygon.
    fn triangles(&self, vertices: &[MeshVertex], out: &mut Vec<Placed>) {
        let mut fan: Option<Fan> = None;
        for tri in vertices.chunks_exact(3) {
            if let Some(f) = &mut fan
                && f.extends(tri)
            {
                f.corners.push(tri[2].position);
                continue;
            }
            if let Some(f) = fan.take() {
                self.fan(f, out);
            }
            fan = Some(Fan {
                first: tri[0],
                corners: vec![tri[0].position, tri[1].position, tri[2].position],
            });
        }
        if let Some(f) = fan {
            self.fan(f, out);
        }
    }

    fn fan(&self, fan: Fan, out: &mut Vec<Placed>) {
        let v = fan.first;
        let projected: Option<Vec<[f64; 3]>> =
            fan.corners.iter().map(|&p| self.project(p)).collect();
        let Some(projected) = projected else {
            return;
        };
        let depth = projected.iter().map(|p| p[2]).sum::<f64>() / projected.len() as f64;
        let (lo, hi) = projected
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[2]), hi.max(p[2]))
            });
        let [x0, y0, x1, y1] = self.keep;
        let inside = projected
            .iter()
            .all(|p| (x0..=x1).contains(&p[0]) && (y0..=y1).contains(&p[1]));
        if hi < 0.0 || lo > 1.0 || !inside {
            return;
        }
        let n = Vector3::new(
            f64::from(v.normal[0]),
            f64::from(v.normal[1]),
            f64::from(v.normal[2]),
        );
        let diffuse = n
            .try_normalize(1e-12)
            .map_or(0.0, |n| n.dot(&self.light).abs());
        let shade = (0.6 + 0.4 * diffuse) as f32;
        let c = v.color;
        let paint = Paint::over(
            [c[0] * shade, c[1] * shade, c[2] * shade, c[3]],
            self.background,
        );
        let opaque = paint.is_opaque();
        out.push(Placed {
            depth,
            shape: Shape::Polygon {
                points: projected.iter().map(|p| [p[0], p[1]]).collect(),
                paint,
            },
            floor: opaque.then_some(projected),
        });
    }
}

/// Triangles that share their first corner, each the next one round.
struct Fan {
    first: MeshVertex,
    corners: Vec<[f32; 3]>,
}

/// Most corners one merged polygon takes.
const MAX_FAN: usize = 256;

impl Fan {
    /// True where `tri` continues the fan: the same first corner, colour
    /// and normal, and its second corner this fan's last.
    fn extends(&self, tri: &[MeshVertex]) -> bool {
        let last = self.corners[self.corners.len() - 1];
        // A fan closing on itself (a whole disc) ends at its second corner.
        let closed = self.corners.len() > 3 && last == self.corners[1];
        !closed
            && self.corners.len() < MAX_FAN
            && tri[0] == self.first
            && tri[1].position == last
            && tri[1].color == self.first.color
            && tri[2].color == self.first.color
            && tri[1].normal == self.first.normal
            && tri[2].normal == self.first.normal
    }
}

/// The part of segment `a`-`b` inside `keep` (Liang-Barsky), depth
/// carried along; `None` where none of it is.
fn clip(a: [f64; 3], b: [f64; 3], keep: [f64; 4]) -> Option<([f64; 3], [f64; 3])> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a[0] - keep[0]),
        (dx, keep[2] - a[0]),
        (-dy, a[1] - keep[1]),
        (dy, keep[3] - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t);
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_is_clipped_to_the_kept_box() {
        let keep = [0.0, 0.0, 10.0, 10.0];
        let (a, b) = clip([-10.0, 5.0, 0.0], [20.0, 5.0, 1.0], keep).unwrap();
        assert_eq!((a[0], b[0]), (0.0, 10.0));
        assert!((a[2] - 1.0 / 3.0).abs() < 1e-12 && (b[2] - 2.0 / 3.0).abs() < 1e-12);
        assert!(clip([-10.0, -5.0, 0.0], [20.0, -5.0, 0.0], keep).is_none());
        assert!(clip([1e300, 1.0, 0.0], [1e300, 2.0, 0.0], keep).is_none());
    }
}
