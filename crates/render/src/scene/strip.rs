//! Paths as joined strips: the trace, the
//! reference path, the other bodies' traces and the cables' curves are
//! each drawn as one run of segments that know their neighbours, so that
//! the line shader mitres each join (no bead where two segments' caps
//! overlap, no gap) and caps only the path's two ends. A dashed path is
//! one strip a dash, each dash running through the path's own points.

use nalgebra::Vector3;

use super::geometry::{LineInstance, f32x3};
use super::{Builder, MAX_DASHES};

/// Least distance between two points of a strip on screen, pixels: a
/// closer point adds a segment (fill time on a CPU rasteriser) and a join
/// too short to mitre cleanly, but no shape. The ends are kept.
const THIN_PIXELS: f64 = 2.0;

/// A dash pattern: the period and the part of it drawn, metres.
#[derive(Debug, Clone, Copy)]
pub(super) struct Dashes {
    pub(super) period: f64,
    pub(super) on: f64,
}

impl Builder<'_> {
    /// One joined strip through `points` (NED, m, each with the colour of
    /// the segment that ends there; the first one's colour is unused),
    /// `width` pixels wide. Points closer than [`THIN_PIXELS`] on screen
    /// to the last one kept are dropped, and a point that is not finite
    /// ends one strip and starts the next. Returns the segments drawn.
    pub(super) fn strip(&mut self, points: &[(Vector3<f64>, [f32; 4])], width: f32) -> usize {
        let camera = self.camera;
        let mut run: Vec<([f32; 3], [f32; 4])> = Vec::new();
        let mut drawn = 0;
        let mut last: Option<(f64, f64)> = None;
        for (i, &(p, colour)) in points.iter().enumerate() {
            let q = f32x3(p);
            if !q.iter().all(|v| v.is_finite()) {
                drawn += self.flush_strip(&run, width);
                run.clear();
                last = None;
                continue;
            }
            let (x, y, _) = camera.project(p);
            let is_end =
                i + 1 == points.len() || !f32x3(points[i + 1].0).iter().all(|v| v.is_finite());
            let near = last.is_some_and(|(lx, ly)| (x - lx).hypot(y - ly) < THIN_PIXELS);
            if near && !is_end {
                continue;
            }
            if near && run.len() > 1 {
                // The end replaces the last kept point, so that the strip
                // still reaches it.
                run.pop();
            }
            run.push((q, colour));
            last = Some((x, y));
        }
        drawn + self.flush_strip(&run, width)
    }

    fn flush_strip(&mut self, run: &[([f32; 3], [f32; 4])], width: f32) -> usize {
        if run.len() < 2 {
            return 0;
        }
        let translucent = run[1..].iter().any(|(_, c)| c[3] < 0.99);
        let target = if translucent {
            &mut self.out.translucent_lines
        } else {
            &mut self.out.lines
        };
        let n = run.len() - 1;
        for k in 0..n {
            let (a, b) = (run[k].0, run[k + 1].0);
            let mut segment = LineInstance::segment(a, b, width, run[k + 1].1);
            if k > 0 {
                let p = run[k - 1].0;
                segment.previous = [p[0], p[1], p[2], 1.0];
            }
            if k + 1 < n {
                let p = run[k + 2].0;
                segment.next = [p[0], p[1], p[2], 1.0];
            }
            target.push(segment);
        }
        n
    }

    /// A dashed path through `path` (NED, m), in `colour`, `width` pixels
    /// wide: one strip a dash, each following the path through its
    /// points. With `halo`, each dash is first drawn `halo.1` pixels
    /// wider in `halo.0` under it, so that it reads over the grid.
    pub(super) fn dashed(
        &mut self,
        path: &[Vector3<f64>],
        dashes: Dashes,
        width: f32,
        colour: [f32; 4],
        halo: Option<([f32; 4], f32)>,
    ) -> usize {
        let mut drawn = 0;
        for dash in dash_pieces(path, dashes) {
            if let Some((halo_colour, more)) = halo {
                let points: Vec<_> = dash.iter().map(|&p| (p, halo_colour)).collect();
                drawn += self.strip(&points, width + more);
            }
            let points: Vec<_> = dash.iter().map(|&p| (p, colour)).collect();
            drawn += self.strip(&points, width);
        }
        drawn
    }
}

/// The dashes of `path`: the pieces of it drawn, each through the path's
/// own points between its ends. At most [`MAX_DASHES`] of them
/// (a longer path's period grows); each pass of the loop ends a segment
/// or a dash or a gap, so the work is bounded by the points and dashes.
pub(super) fn dash_pieces(path: &[Vector3<f64>], dashes: Dashes) -> Vec<Vec<Vector3<f64>>> {
    let total: f64 = path
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .filter(|l| l.is_finite())
        .sum();
    let period = dashes.period.max(total / MAX_DASHES as f64);
    let on = dashes.on / dashes.period * period;
    if !(period.is_finite() && period > 0.0 && on > 0.0) {
        return Vec::new();
    }
    let mut out: Vec<Vec<Vector3<f64>>> = Vec::new();
    let mut current: Vec<Vector3<f64>> = Vec::new();
    let mut phase = 0.0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let length = (b - a).norm();
        if !(length > 0.0 && length.is_finite()) {
            continue;
        }
        let at = |u: f64| a + (b - a) * (u / length);
        let mut u = 0.0;
        while u < length {
            if phase < on {
                if current.is_empty() {
                    current.push(at(u));
                }
                let end = u + (on - phase);
                if end <= length {
                    current.push(at(end));
                    out.push(std::mem::take(&mut current));
                    phase = on;
                    u = end;
                } else {
                    current.push(b);
                    phase += length - u;
                    u = length;
                }
            } else {
                let end = u + (period - phase);
                if end <= length {
                    phase = 0.0;
                    u = end;
                } else {
                    phase += length - u;
                    u = length;
                }
            }
        }
    }
    if current.len() > 1 {
        out.push(current);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::super::{SceneContent, TracePoint, build, stage};
    use super::*;
    use crate::text::GlyphAtlas;

    /// The segments of one colour, in the order drawn.
    fn of_colour(lines: &[LineInstance], colour: [f32; 4]) -> Vec<LineInstance> {
        lines
            .iter()
            .filter(|l| l.color == colour)
            .copied()
            .collect()
    }

    #[test]
    fn a_path_is_one_strip_whose_segments_meet_end_to_end_and_join_not_overlap() {
        let s = stage::tests::stage();
        let atlas = GlyphAtlas::new(s.font_size()).unwrap();
        // A zigzag, every point its own time, all at the picture's time
        // (so that the trace is one colour).
        let trace: Vec<TracePoint> = (0..40)
            .map(|k| TracePoint {
                t: 1.0,
                position: Vector3::new(0.05 * k as f64, if k % 2 == 0 { 0.0 } else { 0.1 }, -1.0),
            })
            .collect();
        let content = SceneContent {
            trace,
            time: 1.0,
            ..Default::default()
        };
        let g = build(&s, &content, &atlas);
        let colour = super::super::palette::srgb_to_linear(s.palette.trace, 1.0);
        let strip = of_colour(&g.lines, colour);
        assert_eq!(strip.len(), 39);
        // Capped only at the path's two ends: every join is mitred, so
        // no two quads overlap there (the shader puts both segments'
        // corners on the turn's bisector) and no bead shows.
        assert!(!strip[0].joins_previous() && strip[0].joins_next());
        assert!(strip[38].joins_previous() && !strip[38].joins_next());
        for w in strip.windows(2) {
            assert_eq!(w[0].end_pad[..3], w[1].start_width[..3]);
            assert!(w[0].joins_next() && w[1].joins_previous());
            assert_eq!(w[0].next[..3], w[1].end_pad[..3]);
            assert_eq!(w[1].previous[..3], w[0].start_width[..3]);
        }
    }

    #[test]
    fn dashes_follow_the_path_through_its_points_and_are_bounded() {
        let path: Vec<_> = (0..=100)
            .map(|k| Vector3::new(0.01 * k as f64, 0.0, 0.0))
            .collect();
        let pieces = dash_pieces(
            &path,
            Dashes {
                period: 0.1,
                on: 0.05,
            },
        );
        assert_eq!(pieces.len(), 10);
        // Each dash runs through the path's points inside it (one strip,
        // not a capped quad per segment).
        assert!(pieces.iter().all(|d| d.len() >= 5));
        let long: Vec<_> = (0..=100_000)
            .map(|k| Vector3::new(k as f64, 0.0, 0.0))
            .collect();
        assert!(
            dash_pieces(
                &long,
                Dashes {
                    period: 0.1,
                    on: 0.05
                }
            )
            .len()
                <= MAX_DASHES + 1
        );
        assert!(
            dash_pieces(
                &path,
                Dashes {
                    period: f64::NAN,
                    on: 0.05
                }
            )
            .is_empty()
        );
    }
}
