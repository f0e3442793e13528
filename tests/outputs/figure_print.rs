//! The figures as printed: the shared palette (x is axis 1's
//! vermillion), fonts and lines in points for `--print-width`, PNGs
//! rasterised from the SVG with one line width at any slope, every
//! integration step plotted (the `land` touchdown's force peak is there),
//! and the sweep's heat map labelled with units beside a colour bar as
//! tall as the map. Each made by the real binary in a temporary folder,
//! or through the library API the binary uses.

use crate::common;

use common::{assert_success as ok, attribute, run_in};
use std::path::Path;

use quadframe::output::plots::{SeriesSetup, TimeSeries};
use quadframe::palette;
use quadframe::print::PrintWidth;
use quadframe::scenario::Scenario;
use quadframe::sim::Simulation;

/// Every `<name ...>` tag of an SVG: its text from the space after the
/// name up to `>`.
fn tags<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name}");
    svg.split(open.as_str())
        .skip(1)
        .filter(|rest| rest.starts_with(' '))
        .map(|rest| &rest[..rest.find('>').unwrap_or(rest.len())])
        .collect()
}

/// The text of every `<text>` element, trimmed.
fn texts(svg: &str) -> Vec<&str> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|rest| {
            let after = &rest[rest.find('>')? + 1..];
            Some(after[..after.find('<')?].trim())
        })
        .collect()
}

/// A data line of an SVG: its stroke colour, width and points (px).
type Line = ([u8; 3], f64, Vec<(f64, f64)>);

/// The data lines of an SVG: each non-black `<polyline>`.
fn lines(svg: &str) -> Vec<Line> {
    tags(svg, "polyline")
        .into_iter()
        .filter_map(|tag| {
            let hex = attribute(tag, "stroke")?.trim_start_matches('#');
            let c = |i: usize| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap();
            let colour = [c(0), c(1), c(2)];
            let width = attribute(tag, "stroke-width")?.parse().ok()?;
            let points = attribute(tag, "points")?
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            (colour != [0, 0, 0]).then_some((colour, width, points))
        })
        .collect()
}

/// The SVG's width, user units (px).
fn svg_width(svg: &str) -> f64 {
    attribute(tags(svg, "svg")[0], "width")
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn the_first_line_of_the_position_figure_is_axis_1s_vermillion_and_sizes_are_in_points() {
    for (width, print) in [("8.5cm", PrintWidth::COLUMN), ("17.8cm", PrintWidth::PAGE)] {
        let dir = tempfile::tempdir().unwrap();
        let args = ["-s", "spin", "--duration", "0.5", "--plots", "figs"];
        ok(&run_in(
            dir.path(),
            &[&args[..], &["--print-width", width]].concat(),
        ));
        let svg = std::fs::read_to_string(dir.path().join("figs/position.svg")).unwrap();
        let lines = lines(&svg);
        assert_eq!(lines.len(), 3, "x, y, z");
        let series: Vec<[u8; 3]> = lines.iter().map(|l| l.0).collect();
        assert_eq!(series, palette::SERIES[..3], "x y z are axes 1 2 3");
        assert_eq!(series[0], palette::AXIS[0]);

        // Points of the printed width: the SVG is `width` px across.
        let pt = svg_width(&svg) / print.points();
        let mut sizes: Vec<f64> = tags(&svg, "text")
            .iter()
            .map(|t| attribute(t, "font-size").unwrap().parse::<f64>().unwrap() / pt)
            .collect();
        sizes.sort_by(f64::total_cmp);
        sizes.dedup_by(|a, b| (*a - *b).abs() < 0.01);
        // Legend and notes 6 pt, ticks 7 pt, labels and title 8 pt.
        assert_eq!(sizes.len(), 3, "{width}: {sizes:?}");
        for (got, want) in sizes.iter().zip([6.0, 7.0, 8.0]) {
            assert!((got - want).abs() < 0.01, "{width}: {sizes:?}");
        }
        // Data lines 1 pt, to the nearest pixel; lines that coincide (x
        // and y of a spin in place) wider by 1.25 pt each the earlier
        // they come, the last always 1 pt.
        for (k, (_, stroke, _)) in lines.iter().rev().enumerate() {
            let wider = ((*stroke / pt - 1.0) / 1.25).round();
            assert!(wider <= k as f64, "{width}: {stroke} px, 1 pt = {pt} px");
            let meant = pt * (1.0 + 1.25 * wider);
            assert!(
                (stroke - meant).abs() <= 0.5,
                "{width}: {stroke} px, 1 pt = {pt} px"
            );
        }
        assert!((lines[2].1 - pt).abs() <= 0.5, "{width}: z is 1 pt");
    }
}

/// Coverage of vermillion at a pixel: 0 on white or any grey, 1 where the
/// pixel is the colour itself (`R - B` is 0 on neutrals, 213 on it).
fn vermillion(image: &image::RgbImage, x: u32, y: u32) -> f64 {
    let p = image.get_pixel(x, y).0;
    (f64::from(p[0]) - f64::from(p[2])).max(0.0) / 213.0
}

#[test]
fn a_line_is_as_wide_on_a_steep_stretch_as_on_a_flat_one_in_the_png() {
    // x jumps from 0 to 1 between two samples at t = 1 s: flat, nearly
    // vertical, flat. y and z are left out (not finite), so the one line
    // drawn is x's.
    let hover = Scenario::built_in("hover").unwrap().unwrap();
    let mut spec = hover.spec();
    spec.duration = 2.0;
    let mut plots = TimeSeries::new(SeriesSetup::of("hover", &spec));
    for sample in Simulation::new(&spec) {
        let mut sample = sample.unwrap();
        sample.state.position =
            nalgebra::Vector3::new(if sample.t < 1.0 { 0.0 } else { 1.0 }, f64::NAN, f64::NAN);
        plots.push(&sample);
    }
    let dir = tempfile::tempdir().unwrap();
    let size = "1200x800".parse().unwrap();
    plots.write(dir.path(), size).unwrap();
    let image = image::open(dir.path().join("position.png"))
        .unwrap()
        .to_rgb8();
    let (w, h) = image.dimensions();
    // Below the title and the legend (the swatch is vermillion too).
    let top = h / 6;
    let column = |x: u32| -> (f64, f64) {
        let (mut sum, mut moment) = (0.0, 0.0);
        for y in top..h {
            let c = vermillion(&image, x, y);
            sum += c;
            moment += c * f64::from(y);
        }
        (sum, if sum > 0.0 { moment / sum } else { 0.0 })
    };
    let drawn: Vec<u32> = (0..w).filter(|&x| column(x).0 > 0.5).collect();
    let (first, last) = (drawn[0], *drawn.last().unwrap());
    let steep_x = (first..=last)
        .max_by(|&a, &b| column(a).0.total_cmp(&column(b).0))
        .unwrap();
    let at = |f: f64| first + (f64::from(last - first) * f) as u32;
    let (flat_low, y_low) = column(at(0.25));
    let (flat_high, y_high) = column(at(0.75));
    // Across the steep stretch, halfway up, along a row.
    let y_mid = ((y_low + y_high) / 2.0) as u32;
    let steep: f64 = (steep_x.saturating_sub(30)..(steep_x + 30).min(w))
        .map(|x| vermillion(&image, x, y_mid))
        .sum();
    let pt = size.px_per_point();
    for flat in [flat_low, flat_high] {
        assert!((flat - pt).abs() < 1.0, "flat {flat} px, 1 pt = {pt} px");
        assert!(
            (steep - flat).abs() < 1.0,
            "steep {steep} px, flat {flat} px"
        );
    }
}

/// `(pixel, value)` of the numeric tick labels of an SVG anchored `anchor`
/// (`end`: the y axes', `middle`: the time axis').
fn ticks(svg: &str, anchor: &str) -> Vec<(f64, f64, f64)> {
    svg.split("<text")
        .skip(1)
        .filter_map(|rest| {
            let (tag, after) = rest.split_once('>')?;
            let text = &after[..after.find('<')?];
            if attribute(tag, "text-anchor")? != anchor {
                return None;
            }
            let x = attribute(tag, "x")?.parse().ok()?;
            let y = attribute(tag, "y")?.parse().ok()?;
            Some((x, y, text.trim().parse().ok()?))
        })
        .collect()
}

/// The straight line through `(pixel, value)` pairs, least squares.
fn fit(points: &[(f64, f64)]) -> impl Fn(f64) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x / n, b + y / n));
    let sxy: f64 = points.iter().map(|&(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = points.iter().map(|&(x, _)| (x - mx).powi(2)).sum();
    let slope = sxy / sxx;
    move |x| my + slope * (x - mx)
}

#[test]
fn the_land_touchdowns_force_peak_between_two_samples_is_in_its_figure() {
    // Sampled at 60 Hz the touchdown falls between two samples; every
    // integration step (1020 Hz) shows its peak.
    let dir = tempfile::tempdir().unwrap();
    ok(&run_in(dir.path(), &["-s", "land", "--plots", "figs"]));
    let svg = std::fs::read_to_string(dir.path().join("figs/height.svg")).unwrap();
    let lines = lines(&svg);
    // h (the first series), then the contact force (the second).
    let force = &lines
        .iter()
        .find(|l| l.0 == palette::SERIES[1])
        .expect("the contact force's line")
        .2;
    let top = force.iter().copied().fold(
        (0.0, f64::INFINITY),
        |best, p| {
            if p.1 < best.1 { p } else { best }
        },
    );
    let bottom = force.iter().map(|p| p.1).fold(0.0, f64::max);
    // The force panel's y ticks: those beside its line's span.
    let y_ticks: Vec<(f64, f64)> = ticks(&svg, "end")
        .into_iter()
        .filter(|&(_, y, _)| y > top.1 - 20.0 && y < bottom + 20.0)
        .map(|(_, y, v)| (y, v))
        .collect();
    assert!(y_ticks.len() >= 2, "{y_ticks:?}");
    let x_ticks: Vec<(f64, f64)> = ticks(&svg, "middle")
        .into_iter()
        .filter(|&(_, y, _)| y > bottom)
        .map(|(x, _, v)| (x, v))
        .collect();
    assert!(x_ticks.len() >= 3, "{x_ticks:?}");
    let (newtons, seconds) = (fit(&y_ticks), fit(&x_ticks));
    let (peak, at) = (newtons(top.1), seconds(top.0));
    // The truth: the same run sampled at its step rate, 1020 Hz (every
    // step a CSV row), peaks at 27.1 N at 0.3206 s (at 1 kHz steps, a
    // slightly different run, 24.4 N at 0.321 s; at 60 Hz samples 0.87 N
    // at 0.47 s).
    ok(&run_in(
        dir.path(),
        &["-s", "land", "--fps", "1020", "--csv", "steps.csv"],
    ));
    let csv = std::fs::read_to_string(dir.path().join("steps.csv")).unwrap();
    let mut rows = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    let column = |name| header.iter().position(|h| *h == name).unwrap();
    let (t, down) = (column("t"), column("contact_d"));
    let (true_at, true_peak) = rows
        .map(|r| {
            let v: Vec<f64> = r.split(',').map(|c| c.parse().unwrap()).collect();
            (v[t], -v[down])
        })
        .fold((0.0, 0.0), |best, p| if p.1 > best.1 { p } else { best });
    assert!(true_peak > 20.0, "{true_peak} N at {true_at} s");
    // Read off the figure to a pixel: 0.4 N and 2 ms.
    assert!(
        (peak - true_peak).abs() < 1.0,
        "figure {peak} N, steps {true_peak} N"
    );
    assert!(
        (at - true_at).abs() < 0.003,
        "figure {at} s, steps {true_at} s"
    );
}

#[test]
fn the_heat_maps_labels_carry_units_and_its_colour_bar_is_as_tall_as_the_map() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("rates.toml"),
        r#"
name = "rates"
scenario = "tumble"
[set]
duration = 0.2
"initial.angular_velocity" = [0.0, 0.0, 0.0]
[[grid]]
field = "initial.angular_velocity[0]"
start = 0.0
stop = 0.3
count = 4
[[grid]]
field = "initial.angular_velocity[2]"
start = 0.0
stop = 2.0
count = 3
"#,
    )
    .unwrap();
    let out = run_in(
        dir.path(),
        &["sweep", "rates.toml", "--plots", "--out", "sweep"],
    );
    ok(&out);
    let svg = std::fs::read_to_string(dir.path().join("sweep/sweep-max_tilt_deg.svg")).unwrap();
    for label in [
        "initial.angular_velocity[0] (rad/s)",
        "initial.angular_velocity[2] (rad/s)",
        "max_tilt_deg (deg)",
    ] {
        assert!(texts(&svg).contains(&label), "{label} missing");
    }
    // Round ticks: the levels 0, 0.1, 0.2, 0.3 as written, not 0.30000000000000004.
    let texts = texts(&svg);
    assert!(
        texts.contains(&"0.1") && texts.contains(&"0.3"),
        "{texts:?}"
    );
    assert!(!svg.contains("0000000"), "a tick is not round");
    // The cells (4 x 3) and the colour bar's bands: the bar's top and
    // bottom are the map's.
    let rects: Vec<(f64, f64, f64)> = tags(&svg, "rect")
        .iter()
        .filter(|t| attribute(t, "fill").is_some_and(|f| f != "none" && f != "#FFFFFF"))
        .map(|t| {
            let n = |a| attribute(t, a).unwrap().parse::<f64>().unwrap();
            (n("x"), n("y"), n("y") + n("height"))
        })
        .collect();
    let right_of_map = rects.iter().map(|r| r.0).fold(0.0, f64::max);
    let (cells, bar): (Vec<_>, Vec<_>) = rects.iter().partition(|r| r.0 < right_of_map);
    assert!(cells.len() >= 12, "{cells:?}");
    assert!(bar.len() >= 50, "{bar:?}");
    let span = |v: &[&(f64, f64, f64)]| {
        let top = v.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
        let bottom = v.iter().map(|r| r.2).fold(0.0, f64::max);
        (top, bottom)
    };
    let (map, colour_bar) = (span(&cells), span(&bar));
    assert!(
        (map.0 - colour_bar.0).abs() <= 1.0,
        "{map:?} {colour_bar:?}"
    );
    assert!(
        (map.1 - colour_bar.1).abs() <= 1.0,
        "{map:?} {colour_bar:?}"
    );
    assert!(image::open(dir.path().join("sweep/sweep-max_tilt_deg.png")).is_ok());
}

#[test]
fn figures_are_refused_a_print_width_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_in(
        dir.path(),
        &["-s", "land", "--plots", "figs", "--print-width", "0.5cm"],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("1cm to 120cm"), "{stderr}");
    assert!(!Path::new(&dir.path().join("figs")).exists());
}

#[test]
fn a_run_told_every_step_is_the_same_run_bit_for_bit() {
    // The ground, a closed loop, turbulence, a world of four vehicles, and
    // one of a rig (its first vehicle in cables: samples only).
    for name in ["land", "hold", "gust", "formation", "pair"] {
        let scenario = Scenario::built_in(name).unwrap().unwrap();
        let mut world = scenario.world.clone();
        world.timing.duration = world.timing.duration.min(0.5);
        let plain: Vec<_> = quadframe::sim::WorldSimulation::new(&world)
            .map(Result::unwrap)
            .collect();
        let mut observed = quadframe::sim::WorldSimulation::new(&world);
        let rig = name == "pair";
        assert_eq!(observed.observes_first_steps(), !rig, "{name}");
        let mut steps = Vec::new();
        let mut samples = Vec::new();
        while let Some(sample) = observed.next_observed(&mut |s| steps.push(s.t)) {
            samples.push(sample.unwrap());
        }
        assert_eq!(samples, plain, "{name}: the same samples");
        // Every step between two samples, in order, none at a sample.
        let per = if rig {
            1
        } else {
            world.run(0).steps_per_sample()
        };
        assert_eq!(
            steps.len() as u64,
            (plain.len() as u64 - 1) * (per - 1),
            "{name}"
        );
        assert!(steps.windows(2).all(|w| w[0] < w[1]), "{name}");
        assert!(
            steps.iter().all(|t| plain.iter().all(|s| s.t != *t)),
            "{name}"
        );
    }
}
