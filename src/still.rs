//! The stroboscopic still: one large picture of a whole run for a report.
//! The centre-of-mass path, the body triad and a faint drone at evenly
//! spaced times along it, the time beside each pose that has room, the
//! inertial triad, the grid, a title and a legend. It is drawn by the
//! same scene code and renderer as the frames, from its own simulation
//! pass (millions of steps a second, so cheap next to the picture).
//!
//! A vehicle that stays near one point (hover, yaw, spin, flip) would
//! stack every pose on the same spot, so there the poses and the path are
//! moved apart along the image's horizontal in proportion to time, and
//! the legend says by how much: position is then read along the other
//! screen axis only, and the attitudes read side by side.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::cli::Args;
use crate::error::Error;
use crate::output::png::{Channels, Speed, write_png};
use crate::render::text::GlyphAtlas;
use crate::render::{
    Bounds, CameraMode, PoseMark, RenderError, RenderOptions, Renderer, SceneContent, Stage, Trace,
    TracePoint,
};
use crate::scenario::Scenario;
use crate::sim::Simulation;

/// Default number of poses drawn.
pub const DEFAULT_COUNT: usize = 8;
/// Most poses a still draws: beyond this the triads only blur together.
pub const MAX_COUNT: usize = 64;
/// Text size over the frames' text size at the same image height: 60 px
/// per em at 1600 rows, which prints at about 9 pt when the image is set
/// 6.5 in wide (a page column) and 6 pt at 3.5 in (a two-column paper).
pub const TEXT_SCALE: f32 = 1.5;
/// Opacity of the drone drawn at each pose; the triad stays opaque.
pub const DRONE_ALPHA: f32 = 0.3;
/// Points kept of the path, enough for a smooth curve at 2400 px.
const TRACE_CAPACITY: usize = 8192;

/// What a still needs beyond the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct StillOptions {
    /// The PNG to write.
    pub path: PathBuf,
    /// Size, view, background and backend; the camera is always fit.
    pub render: RenderOptions,
    /// Poses drawn, 1 to [`MAX_COUNT`]: at t = 0, the last sample and
    /// evenly between (one pose: t = 0 only).
    pub count: usize,
    /// Print what was written to stderr.
    pub verbose: bool,
}

impl StillOptions {
    /// Options from the command line.
    pub fn from_args(args: &Args, path: &Path) -> StillOptions {
        StillOptions {
            path: path.to_path_buf(),
            render: RenderOptions {
                width: args.still_size.width,
                height: args.still_size.height,
                view: args.view,
                camera: CameraMode::Fit,
                background: args.background,
                backend: args.backend,
                // One picture: afford 4x MSAA even on a CPU rasteriser.
                msaa: Some(args.msaa.unwrap_or(4)),
            },
            count: args.still_count,
            verbose: !args.quiet,
        }
    }
}

/// Parse `--still`'s path: it must end in `.png`.
pub fn parse_path(text: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(text);
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png || path.file_stem().is_none() {
        return Err(format!(
            "the still is written as PNG: give a file name ending in .png, not {text:?}"
        ));
    }
    Ok(path)
}

/// Parse `--still-count`: a whole number from 1 to [`MAX_COUNT`].
pub fn parse_count(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if (1..=MAX_COUNT).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of poses from 1 to {MAX_COUNT}, not {text:?}"
        )),
    }
}

/// How far the poses were moved apart, where the vehicle stays put.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// World direction they were moved along (the image's horizontal), unit.
    pub direction: Vector3<f64>,
    /// Displacement at t = 0, m: one pose spacing where the vehicle sits
    /// at the origin, so that the inertial triad stands clear of it.
    pub start: f64,
    /// Displacement per second of simulated time, m/s.
    pub rate: f64,
}

impl Spread {
    /// Where a point at `position` at time `t` is drawn, NED, m.
    pub fn apply(&self, position: Vector3<f64>, t: f64) -> Vector3<f64> {
        position + self.direction * (self.start + self.rate * t)
    }
}

/// The laid-out still: what the renderer is given, and what a test needs
/// to find the marks in the picture.
#[derive(Debug, Clone, PartialEq)]
pub struct Still {
    /// The stage, laid out for the still's size, text and triad length.
    pub stage: Stage,
    /// The poses, the whole path, the title.
    pub content: SceneContent,
    /// Simulated times of the poses, s (`content.poses` in the same order).
    pub times: Vec<f64>,
    /// Set where the poses were moved apart in time.
    pub spread: Option<Spread>,
}

/// Sample indices of `count` poses evenly spaced over `samples` samples.
fn pose_indices(samples: u64, count: usize) -> Vec<u64> {
    let last = samples.saturating_sub(1);
    let mut indices: Vec<u64> = if count <= 1 {
        vec![0]
    } else {
        (0..count)
            .map(|k| ((k as f64) * last as f64 / (count - 1) as f64).round() as u64)
            .collect()
    };
    indices.dedup();
    indices
}

/// Lay out the still of `scenario`: simulate the run once and place the
/// path, the poses, the labels, the title and the legend.
pub fn layout(scenario: &Scenario, options: &StillOptions) -> Result<Still, Error> {
    let spec = &scenario.spec;
    let indices = pose_indices(spec.sample_count(), options.count);
    let mut trace = Trace::new(TRACE_CAPACITY);
    let mut samples = Vec::with_capacity(indices.len());
    for sample in Simulation::new(spec) {
        let sample = sample?;
        trace.push(TracePoint {
            t: sample.t,
            position: sample.state.position,
        });
        if indices.binary_search(&sample.index).is_ok() {
            samples.push(sample);
        }
    }
    let mut path = trace.points();
    let mut bounds =
        Bounds::point(spec.initial.position).including(path.iter().map(|p| p.position));

    // Poses closer than about a drone apart stack on one spot: move them
    // apart along the image's horizontal, 2.6 triad lengths a pose.
    let arm = spec.params.arm_length.max(1e-6);
    let duration = samples.last().map_or(0.0, |s| s.t);
    let stays_put = bounds.size().max() < 2.0 * arm;
    let spread_axis_length = 4.0 * arm;
    let spread = (stays_put && samples.len() > 1 && duration > 0.0).then(|| {
        let (towards_eye, up) = options.render.view.axes();
        let spacing = 2.6 * spread_axis_length;
        let near_origin = spec.initial.position.norm() < spacing;
        Spread {
            direction: up.cross(&towards_eye).normalize(),
            start: if near_origin { spacing } else { 0.0 },
            rate: (samples.len() - 1) as f64 * spacing / duration,
        }
    });
    if let Some(spread) = spread {
        for p in &mut path {
            p.position = spread.apply(p.position, p.t);
        }
        bounds = Bounds::point(path[0].position).including(path.iter().map(|p| p.position));
    }
    let positions: Vec<Vector3<f64>> = samples
        .iter()
        .map(|s| match spread {
            Some(spread) => spread.apply(s.state.position, s.t),
            None => s.state.position,
        })
        .collect();

    let mut stage = Stage::new(bounds, &spec.params, &options.render);
    stage.text_scale = TEXT_SCALE;
    // Triads short enough that neighbours do not run into each other:
    // under half the typical gap between poses, but not lost in the figure.
    let axis_length = if spread.is_some() {
        spread_axis_length
    } else {
        let mut gaps: Vec<f64> = positions.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        gaps.sort_by(f64::total_cmp);
        let median = gaps.get(gaps.len() / 2).copied().unwrap_or(f64::INFINITY);
        (0.45 * median).max(0.08 * bounds.size().max())
    };
    let axis_length = axis_length.min(stage.body_axis_length);
    stage.set_body_axis_length(axis_length);
    if spread.is_some() {
        // A yardstick to the poses' scale, not to the row's length.
        stage.inertial_axis_length = 1.5 * axis_length;
    }
    // Frame the path itself, not its bounding box (a diagonal row's box
    // is mostly empty), with room for the triads round it.
    let reach = 1.15 * axis_length;
    let every = (path.len() / 64).max(1);
    let mut spheres: Vec<_> = path
        .iter()
        .step_by(every)
        .map(|p| (p.position, reach))
        .collect();
    spheres.extend(positions.iter().map(|&p| (p, reach)));
    spheres.push((Vector3::zeros(), 0.1 * stage.inertial_axis_length));
    for axis in 0..3 {
        spheres.push((
            stage.inertial_axis_tip(axis),
            0.3 * stage.inertial_axis_length,
        ));
    }
    stage.fit_spheres = spheres;

    let atlas = GlyphAtlas::new(stage.font_size())?;
    let room = stage.width as f32 - 2.0 * atlas.size;
    let step_between = if samples.len() > 1 {
        duration / (samples.len() - 1) as f64
    } else {
        0.0
    };
    let time_decimals = if step_between >= 1.0 { 1 } else { 2 };
    let mut title = wrap(
        &format!(
            "{}: {} over {} s, {}, step {} s",
            scenario.name,
            if samples.len() == 1 {
                "1 pose".to_string()
            } else {
                format!("{} poses", samples.len())
            },
            trim_number(duration),
            spec.integrator,
            trim_number(spec.step())
        ),
        &atlas,
        room,
    );
    if !scenario.description.is_empty() {
        title.extend(wrap(&scenario.description, &atlas, room));
    }
    let mut legend = vec![format!(
        "teal line: centre-of-mass path from t = 0 to {} s",
        trim_number(duration)
    )];
    if samples.len() > 1 {
        legend.push(format!(
            "a pose every {:.*} s: body axes b1 red, b2 green, b3 blue",
            time_decimals, step_between
        ));
    } else {
        legend.push("the pose at t = 0: body axes b1 red, b2 green, b3 blue".to_string());
    }
    legend.push(format!(
        "faint drone drawn x{:.1}: rotors orange CW, violet CCW from above",
        stage.drone_scale
    ));
    legend.push(format!(
        "thin N E D: inertial axes at the origin (NED); grid {} m",
        trim_number(stage.grid.spacing)
    ));
    if let Some(spread) = spread {
        let p = spec.initial.position;
        legend.push(format!(
            "position stays at ({}, {}, {}) m: poses drawn side by side, {} m right per s",
            trim_number(p.x),
            trim_number(p.y),
            trim_number(p.z),
            significant(spread.rate)
        ));
    }
    stage.legend_lines = Some(legend.iter().flat_map(|l| wrap(l, &atlas, room)).collect());
    stage.overlay_lines = title.len();

    let mut poses: Vec<PoseMark> = samples
        .iter()
        .zip(&positions)
        .map(|(s, &position)| PoseMark {
            position,
            rotation: s.state.rotation,
            alpha: DRONE_ALPHA,
            label: Some(format!("t = {:.*} s", time_decimals, s.t)),
        })
        .collect();
    // Label every k-th pose, k such that neighbouring labels fit beside
    // each other at the typical gap between poses on screen (side by side
    // for a row, one above the other for a column); always the last.
    let camera = stage.camera_for(&SceneContent::default());
    let widest = poses
        .iter()
        .filter_map(|p| p.label.as_deref())
        .map(|l| atlas.measure(l))
        .fold(0.0f32, f32::max);
    let (across, over) = (
        f64::from(widest + atlas.size),
        f64::from(atlas.ascent + atlas.size),
    );
    let mut ratios: Vec<f64> = poses
        .windows(2)
        .map(|w| {
            let (a, b) = (camera.project(w[0].position), camera.project(w[1].position));
            let (dx, dy) = ((a.0 - b.0).abs(), (a.1 - b.1).abs());
            let needed = if dx > dy { across } else { over };
            needed / dx.hypot(dy).max(1.0)
        })
        .collect();
    ratios.sort_by(f64::total_cmp);
    if let Some(&ratio) = ratios.get(ratios.len() / 2) {
        let k = (ratio.ceil() as usize).clamp(1, poses.len());
        let last = poses.len() - 1;
        for (i, pose) in poses.iter_mut().enumerate() {
            if i != last && (i % k != 0 || last - i < k) {
                pose.label = None;
            }
        }
    }
    let content = SceneContent {
        poses,
        // The picture's time is the path's start, so that no part of the
        // path is faded for its age: the whole run is equally the subject.
        time: path.first().map_or(0.0, |p| p.t),
        trace: path,
        overlay: title,
    };
    Ok(Still {
        stage,
        content,
        times: samples.iter().map(|s| s.t).collect(),
        spread,
    })
}

/// What a written still holds.
#[derive(Debug, Clone, PartialEq)]
pub struct StillReport {
    /// The file written.
    pub path: PathBuf,
    /// Poses drawn.
    pub poses: usize,
    /// Width and height, pixels.
    pub size: (u32, u32),
}

/// Lay out, render and write the still of `scenario`.
pub fn render_still(scenario: &Scenario, options: &StillOptions) -> Result<StillReport, Error> {
    let still = layout(scenario, options)?;
    let mut renderer = Renderer::new(&options.render)?;
    let mut frames: Vec<_> = renderer
        .render(&still.stage, &still.content)?
        .into_iter()
        .collect();
    frames.extend(renderer.finish()?);
    let frame = frames.pop().ok_or_else(|| RenderError::Readback {
        frame: 0,
        message: "no picture came back".to_string(),
    })?;
    // Every pixel is opaque: write RGB, a quarter smaller.
    let rgb: Vec<u8> = frame
        .rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    let path = &options.path;
    write_png(
        path,
        frame.width,
        frame.height,
        &rgb,
        Channels::Rgb,
        Speed::Best,
    )?;
    let report = StillReport {
        path: path.clone(),
        poses: still.content.poses.len(),
        size: (frame.width, frame.height),
    };
    if options.verbose {
        eprintln!(
            "still: wrote {} ({}x{}, {} poses{})",
            path.display(),
            frame.width,
            frame.height,
            report.poses,
            if still.spread.is_some() {
                ", moved apart in time"
            } else {
                ""
            }
        );
    }
    Ok(report)
}

/// A number without trailing zeros: 0.5, 2, 0.000833.
fn trim_number(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Three significant figures: 0.362, 2.1, 140.
fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return trim_number(v);
    }
    let decimals = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Break `text` at spaces into lines no wider than `room` pixels.
fn wrap(text: &str, atlas: &GlyphAtlas, room: f32) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && atlas.measure(&candidate) > room {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_times_are_evenly_spaced_and_include_both_ends() {
        assert_eq!(pose_indices(61, 4), vec![0, 20, 40, 60]);
        assert_eq!(pose_indices(61, 1), vec![0]);
        assert_eq!(pose_indices(3, 8), vec![0, 1, 2]);
    }

    #[test]
    fn flags_are_checked() {
        assert!(parse_path("a/b.png").is_ok());
        assert!(parse_path("b.PNG").is_ok());
        assert!(parse_path("b.jpg").is_err());
        assert!(parse_path("b").is_err());
        assert_eq!(parse_count("8"), Ok(8));
        assert!(parse_count("0").is_err());
        assert!(parse_count("65").is_err());
        assert!(parse_count("-1").is_err());
    }

    #[test]
    fn long_text_wraps_within_the_room() {
        let atlas = GlyphAtlas::new(20.0).unwrap();
        let lines = wrap(&"word ".repeat(40), &atlas, 300.0);
        assert!(lines.len() > 3);
        assert!(lines.iter().all(|l| atlas.measure(l) <= 300.0));
    }
}
