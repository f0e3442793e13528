//! The legend: a boxed panel of at most a few entries,
//! each a small drawn sample of a mark (a line, a mini triad, a rotor
//! icon, a scale bar) and a few words, listing only marks that are in
//! the picture. Which marks are in it is decided from the content drawn
//! ([`marks_drawn`]); the entries are the first of them in the figure's
//! order of importance ([`Figure::legend_entries`] at most). The full key
//! (every mark, in words) goes to the caption file ([`Stage::caption`]).
//!
//! The legend is set at 6 pt, the labels at 8 pt
//! ([`crate::print::PrintWidth`]): [`LEGEND_SCALE`] of the atlas's size.

use super::framing::Figure;
use super::{SceneContent, Stage};
use crate::View;
use crate::camera::Camera;
use crate::format::trim_number;
use crate::text::advance_width;

/// The legend's text size over the labels' (6 pt over 8 pt).
pub const LEGEND_SCALE: f32 = 0.75;
/// Width of an entry's sample, legend ems.
pub(super) const SAMPLE_EMS: f32 = 2.0;

/// A mark a legend entry can stand for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mark {
    /// The centre-of-mass path (the trace).
    Path,
    /// The body triads.
    BodyAxes,
    /// The drone's rotors (and the factor it is drawn at).
    Rotors,
    /// A controller's reference path.
    Reference,
    /// The desired attitude's ghost triad.
    Desired,
    /// A rotor held at its speed limit.
    Saturated,
    /// A failed rotor.
    Failed,
    /// A cable, coloured by tension.
    Cable,
    /// The scale bar of an orthographic front, side or top view.
    ScaleBar,
    /// The grid (its spacing), in the iso view.
    Grid,
    /// The angular velocity's axis, dashed, through the centre of mass.
    SpinAxis,
    /// The rotors' thrust arrows (`--thrust-arrows`).
    Thrust,
    /// The ring round a load whose cable just came taut.
    CameTaut,
    /// The wind's arrow at the drone: it writes its speed at its tail,
    /// so it has no entry, only words in the caption.
    Wind,
    /// The poses' shadows and drop lines on the ground (or the grid's
    /// plane): read as a shadow at once, and in nearly every iso
    /// picture, so no entry, only words in the caption.
    Shadow,
}

impl Mark {
    /// The marks in the order a figure's legend takes them: the still
    /// reads as a path first, a frame as a drone; the thrust arrows
    /// (asked for) and the spin axis (a dashed line that could be read
    /// as a reference path) come straight after the drone.
    /// The marks with no entry ([`Mark::Wind`], [`Mark::Shadow`]) are
    /// not in it.
    pub fn order(figure: Figure) -> [Mark; 13] {
        use Mark::*;
        match figure {
            Figure::Still => [
                Path, BodyAxes, Rotors, Thrust, SpinAxis, Reference, Saturated, Failed, Cable,
                CameTaut, ScaleBar, Grid, Desired,
            ],
            Figure::Frame => [
                BodyAxes, Rotors, Thrust, SpinAxis, Reference, Saturated, Failed, Cable, CameTaut,
                ScaleBar, Path, Grid, Desired,
            ],
        }
    }

    /// The marks the caption names in words after the legend's: drawn,
    /// but with no entry of their own.
    pub const CAPTION_ONLY: [Mark; 2] = [Mark::Wind, Mark::Shadow];
}

/// One entry: the mark and its words.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// What its sample draws.
    pub mark: Mark,
    /// What it says.
    pub text: String,
}

/// Every mark `content` draws on `stage` that a legend can name, in no
/// particular order.
pub fn marks_drawn(stage: &Stage, content: &SceneContent) -> Vec<Mark> {
    let poses = &content.poses;
    let mut marks = Vec::new();
    if content.trace.len() >= 2 {
        marks.push(Mark::Path);
    }
    if !poses.is_empty() {
        marks.extend([Mark::BodyAxes, Mark::Rotors]);
    }
    if !content.reference.is_empty() || content.references.iter().any(|r| !r.is_empty()) {
        marks.push(Mark::Reference);
    }
    if poses.iter().any(|p| p.desired_rotation.is_some()) {
        marks.push(Mark::Desired);
    }
    if poses.iter().any(|p| p.saturated.iter().any(|&s| s)) {
        marks.push(Mark::Saturated);
    }
    if poses.iter().any(|p| p.efficiency.iter().any(|&e| e <= 0.0)) {
        marks.push(Mark::Failed);
    }
    if !content.cables.is_empty() && stage.tension_max.is_some() {
        marks.push(Mark::Cable);
    }
    if content
        .cables
        .iter()
        .take(super::MAX_CABLES)
        .any(|c| c.taut && c.just_taut)
    {
        marks.push(Mark::CameTaut);
    }
    marks.extend(super::physics::physics_marks(stage, content));
    let finite = |p: &&super::PoseMark| p.position.iter().all(|v| (*v as f32).is_finite());
    if stage.shadow_plane().is_some() && poses.iter().take(super::MAX_POSES).any(|p| finite(&p)) {
        marks.push(Mark::Shadow);
    }
    marks.push(if stage.view == View::Iso {
        Mark::Grid
    } else {
        Mark::ScaleBar
    });
    marks
}

impl Stage {
    /// Legend text size, pixels per em (6 pt).
    pub fn legend_font_size(&self) -> f32 {
        self.font_size() * LEGEND_SCALE
    }

    /// The words of `mark`'s entry; `camera` gives the scale bar's length.
    pub fn entry_text(&self, mark: Mark, camera: Option<&Camera>) -> String {
        match mark {
            Mark::Path => "CoM path".into(),
            Mark::BodyAxes => "body axes b1 b2 b3".into(),
            Mark::Rotors if self.drone_scale > 1.0 + 1e-9 => {
                format!("rotors CW, CCW, x{:.1}", self.drone_scale)
            }
            Mark::Rotors => "rotors CW, CCW, true size".into(),
            Mark::Reference => "reference path".into(),
            Mark::Desired => "desired attitude Rd".into(),
            Mark::Saturated => "rotor at limit".into(),
            Mark::Failed => "failed rotor".into(),
            Mark::Cable => format!(
                "tension 0 to {} N",
                trim_number(self.tension_max.unwrap_or(0.0))
            ),
            Mark::ScaleBar => match camera {
                Some(c) => format!("{} m", trim_number(self.scale_bar(c).0)),
                None => "1000.05 m".into(),
            },
            Mark::Grid => format!("grid {} m", trim_number(self.grid.spacing)),
            Mark::SpinAxis => "spin axis".into(),
            Mark::Thrust => "rotor thrust, hover 1/2 axis".into(),
            Mark::CameTaut => "cable came taut".into(),
            Mark::Wind => "wind at the drone, its speed at the tail".into(),
            Mark::Shadow if self.ground.is_some() => "shadow and drop line on the ground".into(),
            Mark::Shadow => "shadow and drop line on the grid's plane".into(),
        }
    }

    /// The scale bar: its length, m (1, 2 or 5 times a power of ten), and
    /// pixels (between 0.4 and 1 sample widths).
    pub fn scale_bar(&self, camera: &Camera) -> (f64, f64) {
        let room = f64::from(SAMPLE_EMS * self.legend_font_size());
        let mpp = camera.metres_per_pixel();
        let most = room * mpp;
        let nice = super::stage::round_up_nice(0.5 * most);
        let length = if nice <= most { nice } else { 0.5 * nice };
        (length, length / mpp.max(1e-300))
    }

    /// The entries of the legend of `content`: the marks it draws, in the
    /// figure's order, at most [`Figure::legend_entries`].
    pub fn legend_entries(&self, content: &SceneContent, camera: &Camera) -> Vec<LegendEntry> {
        self.legend_marks_of(content)
            .into_iter()
            .map(|mark| LegendEntry {
                mark,
                text: self.entry_text(mark, Some(camera)),
            })
            .collect()
    }

    /// The marks the legend of `content` names, in order.
    pub fn legend_marks_of(&self, content: &SceneContent) -> Vec<Mark> {
        let drawn = marks_drawn(self, content);
        Mark::order(self.figure)
            .into_iter()
            .filter(|m| drawn.contains(m))
            .take(self.figure.legend_entries())
            .collect()
    }

    /// Marks the run's pictures may draw (its legend's room is made for
    /// them): every mark the stage's settings allow.
    fn legend_candidates(&self) -> Vec<Mark> {
        if let Some(marks) = &self.legend_marks {
            return marks.clone();
        }
        let mut marks = vec![Mark::BodyAxes, Mark::Rotors];
        if self.figure == Figure::Still || self.camera == crate::CameraMode::Fit {
            marks.push(Mark::Path);
        }
        if self.closed_loop {
            marks.extend([Mark::Reference, Mark::Saturated, Mark::Desired]);
        }
        if !self.environment_legend.is_empty() {
            marks.push(Mark::Failed);
        }
        if self.tension_max.is_some() {
            marks.extend([Mark::Cable, Mark::CameTaut]);
        }
        if self.thrust_arrows {
            marks.push(Mark::Thrust);
        }
        if !self.closed_loop {
            marks.push(Mark::SpinAxis);
        }
        marks.push(if self.view == View::Iso {
            Mark::Grid
        } else {
            Mark::ScaleBar
        });
        marks.push(Mark::Path);
        marks
    }

    /// Size of the legend panel, pixels (width, height): the widest entry
    /// any of the run's pictures may draw, and as many rows as it may
    /// draw.
    pub fn legend_room(&self) -> (f64, f64) {
        let em = self.legend_font_size();
        let candidates = self.legend_candidates();
        let mut unique: Vec<Mark> = Vec::new();
        for m in candidates {
            if !unique.contains(&m) {
                unique.push(m);
            }
        }
        let rows = unique.len().min(self.figure.legend_entries());
        let widest = unique
            .iter()
            .map(|&m| {
                let sample = self.sample_width(m);
                sample + advance_width(&self.entry_text(m, None), em)
            })
            .fold(0.0f32, f32::max);
        let pad = 0.4 * em;
        (
            f64::from(widest + 3.0 * pad),
            f64::from(rows as f32 * row_height(em) + 2.0 * pad),
        )
    }

    /// Width of `mark`'s sample and the gap after it, pixels.
    pub(super) fn sample_width(&self, mark: Mark) -> f32 {
        let em = self.legend_font_size();
        match mark {
            // The tension scale is its own width (in the labels' ems).
            Mark::Cable => (super::world::SCALE_EMS + 0.5) * self.font_size(),
            _ => (SAMPLE_EMS + 0.5) * em,
        }
    }

    /// The caption: the scenario's `description`, then every mark the
    /// picture draws in words (the legend shows the first few), one line.
    pub fn caption(&self, description: &str, content: &SceneContent) -> String {
        let camera = self.camera_for(content);
        let drawn = marks_drawn(self, content);
        let key: Vec<String> = Mark::order(self.figure)
            .into_iter()
            .chain(Mark::CAPTION_ONLY)
            .filter(|m| drawn.contains(m))
            .map(|m| self.entry_text(m, Some(&camera)))
            .chain(self.legend_lines.iter().flatten().cloned())
            .chain(self.environment_legend.iter().cloned())
            .collect();
        let mut caption = description.trim().to_string();
        if !caption.is_empty() && !caption.ends_with('.') {
            caption.push('.');
        }
        if !key.is_empty() {
            if !caption.is_empty() {
                caption.push(' ');
            }
            caption.push_str("Key: ");
            caption.push_str(&key.join("; "));
            caption.push('.');
        }
        caption
    }
}

/// Distance between a legend's rows, pixels, for text `em` pixels.
pub(super) fn row_height(em: f32) -> f32 {
    (1.12 * em).round()
}

/// Where a drawn legend panel lies, pixels, and its entries' marks: what
/// a test reads back from [`super::SceneGeometry::legend`].
#[derive(Debug, Clone, PartialEq)]
pub struct LegendBox {
    /// The panel, pixels (x0, y0, x1, y1).
    pub rect: [f64; 4],
    /// Its entries, top to bottom.
    pub entries: Vec<LegendEntry>,
}
