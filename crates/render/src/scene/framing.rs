//! Framing: where the subject, the title band, the
//! legend panel and the inset gizmo go in a picture, and the fit camera
//! that puts the subject there.
//!
//! The subject is what the fit camera frames: the bodies' swept volume,
//! the reference path and the loads ([`Stage::fit_spheres`]), never the
//! origin. Its screen box is scaled so that its binding dimension fills a
//! target share of the image ([`Figure::fill`]), then moved as little as
//! it must from the middle to leave the title band and the legend's
//! corner free: the legend goes in the corner that needs the least move,
//! the one farthest from the subject's marks where several need none. A
//! subject that cannot fit at the target share is shrunk a step at a
//! time until it does.

use nalgebra::Vector3;

use super::stage::Stage;
use crate::camera::{Camera, CameraMode};

/// What a picture is: a frame of a video or a still for a report. Each
/// has its own framing targets and legend size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Figure {
    /// A frame of a run (video, PNG frames).
    #[default]
    Frame,
    /// The stroboscopic still.
    Still,
}

impl Figure {
    /// Share of the image (its width or its height, whichever binds) the
    /// subject's box is given, and the least it is shrunk to before the
    /// layout gives up on the target: a still 80 % (at least 60 % of the
    /// width or 65 % of the height), a frame 66 % (at least 55 %).
    pub fn fill(self) -> (f64, f64) {
        match self {
            Figure::Still => (0.80, 0.60),
            Figure::Frame => (0.66, 0.55),
        }
    }

    /// Most legend entries drawn: 5 in a still, 3 in a frame.
    pub fn legend_entries(self) -> usize {
        match self {
            Figure::Still => 5,
            Figure::Frame => 3,
        }
    }
}

/// How much title a picture has (`--title`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Title {
    /// One short line: the scenario's name and the time (a still: and
    /// its poses).
    #[default]
    Short,
    /// The short line and the details under it: the frame number, the
    /// integrator and its step, the description (a still).
    Full,
    /// No title: the caption file says what the picture is.
    None,
}

crate::names::named!(Title, "title", {
    Short => "short",
    Full => "full",
    None => "none",
});

impl Title {
    /// How many of `lines` (the short line first, then the details) the
    /// title shows.
    pub fn shown(self, lines: usize) -> usize {
        match self {
            Title::Short => lines.min(1),
            Title::Full => lines,
            Title::None => 0,
        }
    }
}

/// A corner of the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    /// Bottom left.
    BottomLeft,
    /// Bottom right.
    BottomRight,
    /// Top right, under the title band.
    TopRight,
    /// Top left, under the title band.
    TopLeft,
}

impl Corner {
    /// Every corner, in the order preferred where they tie.
    pub const ALL: [Corner; 4] = [
        Corner::BottomRight,
        Corner::BottomLeft,
        Corner::TopRight,
        Corner::TopLeft,
    ];

    fn right(self) -> bool {
        matches!(self, Corner::BottomRight | Corner::TopRight)
    }

    fn bottom(self) -> bool {
        matches!(self, Corner::BottomRight | Corner::BottomLeft)
    }
}

/// Where everything goes in one picture, pixels (x0, y0, x1, y1, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// The camera.
    pub camera: Camera,
    /// The subject's screen box (the fit spheres' box under `camera`).
    pub subject: [f64; 4],
    /// The title band at the top (empty where there is no title).
    pub title: [f64; 4],
    /// The corner the legend is in.
    pub corner: Corner,
    /// The legend panel's room (its largest size over the run); the
    /// panel drawn lies in it, against its corner.
    pub legend: [f64; 4],
    /// The inset gizmo's square (in another corner), where the inertial
    /// triad is drawn as one.
    pub gizmo: Option<[f64; 4]>,
}

impl Stage {
    /// Pixels kept free along every edge: 3 % of the width (72 px in a
    /// 2400 px still).
    pub fn margin(&self) -> f64 {
        0.03 * f64::from(self.width)
    }

    /// Side of the inset gizmo's square, pixels: 9 % of the width (115 px
    /// in a 1280 px frame, 216 px in a 2400 px still).
    pub fn gizmo_size(&self) -> f64 {
        0.09 * f64::from(self.width)
    }

    /// The inertial triad is drawn as an inset gizmo rather than at the
    /// origin: where the origin lies outside the framed volume, or within
    /// 1.2 triad lengths of a body's path (where the triad would sit
    /// under the drone).
    pub fn uses_gizmo(&self) -> bool {
        let t = &self.trajectory;
        let inside = (0..3).all(|i| t.min[i] <= 0.0 && 0.0 <= t.max[i]);
        let clear = self.origin_gap >= 1.2 * self.inertial_axis_length;
        !inside || !clear
    }

    /// Height of the title band, pixels: its lines and their padding (0
    /// without a title).
    pub fn title_height(&self) -> f64 {
        if self.overlay_lines == 0 {
            return 0.0;
        }
        let em = f64::from(self.font_size());
        self.overlay_lines as f64 * (1.17 * em).round() + em
    }

    /// Where everything goes in a picture: for the fit camera, the layout
    /// described in the module's documentation; for the follow camera,
    /// the legend bottom left, the gizmo bottom right and the camera on
    /// the first pose. `title_width` is the title's width, pixels (the
    /// still's: a frame's title band spans the image, so that its camera
    /// stays put while the time in it changes).
    pub fn framing(&self, follow: Option<Vector3<f64>>, title_width: f64) -> Framing {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let m = self.margin();
        let title_w = match self.figure {
            Figure::Still if self.title_height() > 0.0 => title_width.min(w),
            Figure::Still => 0.0,
            Figure::Frame => w,
        };
        let title = [0.0, 0.0, title_w, self.title_height()];
        let (lw, lh) = self.legend_room();
        let g = self.gizmo_size();
        let gizmo = self.uses_gizmo();
        let top_of = |x0: f64, x1: f64| {
            // Under the title where it is above, else at the margin.
            if x0 < title[2] && title[0] < x1 {
                title[3] + 0.5 * m
            } else {
                m
            }
        };
        let place = |corner: Corner, rw: f64, rh: f64| {
            let x0 = if corner.right() { w - m - rw } else { m };
            let y0 = if corner.bottom() {
                h - m - rh
            } else {
                top_of(x0, x0 + rw)
            };
            [x0, y0, x0 + rw, y0 + rh]
        };
        let square = |corner: Corner| gizmo.then(|| place(corner, g, g));
        if let (CameraMode::Follow, Some(target)) = (self.camera, follow) {
            let camera = Camera::follow(
                target,
                1.6 * self.body_axis_length,
                self.scene.size().norm() + (target - self.scene.center()).norm(),
                self.view,
                self.width,
                self.height,
            );
            return Framing {
                camera,
                subject: camera.screen_box(&self.fit_spheres),
                title,
                corner: Corner::BottomLeft,
                legend: place(Corner::BottomLeft, lw, lh),
                gizmo: square(Corner::BottomRight),
            };
        }
        let fit = |region: [f64; 4]| {
            Camera::fit_region(
                &self.fit_spheres,
                &self.scene,
                self.view,
                self.width,
                self.height,
                region,
            )
        };
        // The subject's aspect, from a camera that fits it to the image.
        let whole = fit([0.0, 0.0, w, h]);
        let b = whole.screen_box(&self.fit_spheres);
        let (bw0, bh0) = ((b[2] - b[0]).max(1e-9), (b[3] - b[1]).max(1e-9));
        let aspect = if (bw0 / bh0).is_finite() {
            bw0 / bh0
        } else {
            1.0
        };
        // Each way of placing the legend and the gizmo: their boxes, and
        // how empty of the subject their corners are.
        let mut layouts = Vec::new();
        for corner in Corner::ALL {
            let legend = place(corner, lw, lh);
            let others = Corner::ALL.into_iter().filter(|c| *c != corner);
            let gizmos: Vec<Option<Corner>> = if gizmo {
                others.map(Some).collect()
            } else {
                vec![None]
            };
            for gc in gizmos {
                let sq = gc.and_then(square);
                let clear = self.clearance(&whole, &legend)
                    + sq.map_or(0.0, |q| self.clearance(&whole, &q));
                layouts.push((corner, legend, sq, clear));
            }
        }
        let (target, least) = self.figure.fill();
        let top = title[3] + 0.25 * m;
        let centre = (0.5 * w, 0.5 * (m + h - m));
        let mut best: Option<(f64, usize, [f64; 4])> = None;
        // From the target share down, 1 % a step, to a floor that always
        // fits beside the panels.
        let mut share = target;
        while best.is_none() && share > 0.05 {
            let (bw, bh) = if aspect >= w / h {
                (share * w, share * w / aspect)
            } else {
                (share * h * aspect, share * h)
            };
            for (k, (_, legend, sq, clear)) in layouts.iter().enumerate() {
                let mut xs = vec![centre.0 - 0.5 * bw, m, w - m - bw];
                let mut ys = vec![centre.1 - 0.5 * bh, m, top, h - m - bh];
                for r in std::iter::once(legend).chain(sq).chain([&title]) {
                    xs.extend([r[2] + 0.25 * m, r[0] - 0.25 * m - bw]);
                    ys.extend([r[3] + 0.25 * m, r[1] - 0.25 * m - bh]);
                }
                for &x0 in &xs {
                    for &y0 in &ys {
                        let s = [x0, y0, x0 + bw, y0 + bh];
                        let inside = s[0] >= m - 1e-6
                            && s[2] <= w - m + 1e-6
                            && s[1] >= m - 1e-6
                            && s[3] <= h - m + 1e-6;
                        let blocked = overlaps(&s, legend)
                            || sq.is_some_and(|q| overlaps(&s, &q))
                            || overlaps(&s, &title);
                        if !inside || blocked {
                            continue;
                        }
                        let cost = (0.5 * (s[0] + s[2]) - centre.0)
                            .hypot(0.5 * (s[1] + s[3]) - centre.1)
                            - 1e-3 * clear;
                        if best.as_ref().is_none_or(|(c, _, _)| cost < *c - 1e-9) {
                            best = Some((cost, k, s));
                        }
                    }
                }
            }
            if share > least + 1e-9 {
                share = (share - 0.01).max(least);
            } else {
                share -= 0.01;
            }
        }
        let (k, region) = match best {
            Some((_, k, s)) => (k, s),
            // Nothing fits (an image too small for its text): the whole
            // image below the title.
            None => (0, [m, top, w - m, h - m]),
        };
        let (corner, legend, gizmo, _) = layouts[k];
        let camera = fit(region);
        Framing {
            camera,
            subject: camera.screen_box(&self.fit_spheres),
            title,
            corner,
            legend,
            gizmo,
        }
    }

    /// How far the room `r` lies from the nearest of the subject's
    /// centres seen by `camera` (a whole-image fit), pixels, at most
    /// the image's width: the emptier corner scores more.
    fn clearance(&self, camera: &Camera, r: &[f64; 4]) -> f64 {
        let (w, h) = (f64::from(camera.width), f64::from(camera.height));
        self.fit_spheres
            .iter()
            .map(|(c, _)| {
                let (x, y, _) = camera.project(*c);
                let dx = x - x.clamp(r[0], r[2]);
                let dy = y - y.clamp(r[1], r[3]);
                dx.hypot(dy)
            })
            .filter(|d| d.is_finite())
            .fold(w.max(h), f64::min)
    }
}

/// Whether two boxes (x0, y0, x1, y1) overlap.
pub fn overlaps(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}
