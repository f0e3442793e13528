//! `--still FILE.svg` and `--still FILE.pdf` through the real binary: the
//! SVG parses (usvg, as any reader would), its marks lie where the PNG
//! still's camera projects them, its text is text, its printed size is
//! `--print-width`; the PDF opens (lopdf) with a page of that size and
//! the font embedded; neither needs a GPU; a still of 64 poses stays small.

use crate::common;

use common::stderr;

use std::path::Path;
use std::process::Output;

use clap::Parser;
use nalgebra::Vector3;
use quadframe::cli::Args;
use quadframe::scenario::Scenario;
use quadframe::still::Still;
use resvg::{tiny_skia, usvg};

/// Run the binary in a fresh temporary folder with `WGPU_BACKEND=noop`,
/// which hides every adapter: a vector still must not need one.
fn quadframe_without_gpu(args: &[&str]) -> Output {
    let cwd = tempfile::tempdir().unwrap();
    common::bin()
        .args(args)
        .current_dir(cwd.path())
        .env("WGPU_BACKEND", "noop")
        .output()
        .expect("run quadframe")
}

/// Lay the still of `args` out again through the library, as the binary
/// did, so that the test projects with the very stage and camera it used.
fn layout(args: &[&str], path: &Path) -> Still {
    let parsed = Args::try_parse_from(std::iter::once("quadframe").chain(args.iter().copied()))
        .expect("flags parse");
    let scenario = Scenario::load(parsed.source.scenario.as_deref().unwrap()).unwrap();
    let options = quadframe::cli::still_options(&parsed, path);
    quadframe::still::layout(&scenario, &options).unwrap()
}

/// Write the still of `flags` to `dir/name` with no GPU; return its flags.
fn write(dir: &Path, name: &str, flags: &[&str]) -> Vec<String> {
    let path = dir.join(name);
    let mut args: Vec<String> = flags.iter().map(|s| s.to_string()).collect();
    args.extend(["--still".into(), path.to_str().unwrap().into(), "-q".into()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = quadframe_without_gpu(&refs);
    assert!(out.status.success(), "{}", stderr(&out));
    args
}

/// Every path's points in the SVG's pixel grid (its viewBox), with the
/// sRGB colour it is stroked or filled in, and every text's characters.
struct Parsed {
    strokes: Vec<([u8; 3], Vec<[f64; 2]>)>,
    fills: Vec<([u8; 3], Vec<[f64; 2]>)>,
    texts: Vec<String>,
    size_px: (f32, f32),
}

fn parse(svg: &str, view_width: u32) -> Parsed {
    let tree = usvg::Tree::from_str(svg, &quadframe::output::vector::svg_options())
        .expect("the SVG parses");
    let size = tree.size();
    let scale = f64::from(view_width) / f64::from(size.width());
    let mut parsed = Parsed {
        strokes: Vec::new(),
        fills: Vec::new(),
        texts: Vec::new(),
        size_px: (size.width(), size.height()),
    };
    walk(tree.root(), scale, &mut parsed);
    parsed
}

fn walk(group: &usvg::Group, scale: f64, out: &mut Parsed) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => walk(g, scale, out),
            usvg::Node::Path(p) => {
                let t = p.abs_transform();
                let points: Vec<[f64; 2]> = p
                    .data()
                    .points()
                    .iter()
                    .map(|q| {
                        let mut q = *q;
                        t.map_point(&mut q);
                        [f64::from(q.x) * scale, f64::from(q.y) * scale]
                    })
                    .collect();
                let colour = |paint: &usvg::Paint| match paint {
                    usvg::Paint::Color(c) => [c.red, c.green, c.blue],
                    _ => [0, 0, 0],
                };
                if let Some(s) = p.stroke() {
                    out.strokes.push((colour(s.paint()), points.clone()));
                }
                if let Some(f) = p.fill() {
                    out.fills.push((colour(f.paint()), points));
                }
            }
            usvg::Node::Text(t) => {
                out.texts
                    .push(t.chunks().iter().map(|c| c.text()).collect::<String>());
            }
            usvg::Node::Image(_) => {}
        }
    }
}

fn near(points: &[[f64; 2]], at: (f64, f64), within: f64) -> bool {
    points
        .iter()
        .any(|p| (p[0] - at.0).hypot(p[1] - at.1) <= within)
}

const TUMBLE: [&str; 4] = ["-s", "tumble", "--still-size", "1200x800"];

#[test]
fn the_svg_still_draws_each_pose_where_the_png_camera_projects_it() {
    let dir = tempfile::tempdir().unwrap();
    let args = write(dir.path(), "figure.svg", &TUMBLE);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let path = dir.path().join("figure.svg");
    let svg = std::fs::read_to_string(&path).unwrap();
    let still = layout(&refs, &path);
    let (stage, content) = (&still.stage, &still.content);
    let parsed = parse(&svg, stage.width);
    let camera = stage.camera_for(content);
    assert!(content.poses.len() >= 5);
    for (i, pose) in content.poses.iter().enumerate() {
        let (x, y, _) = camera.project(pose.position);
        for axis in 0..3 {
            // The shaft starts at the centre of mass, in the axis colour.
            let colour = stage.palette.body[axis];
            let shaft = parsed
                .strokes
                .iter()
                .any(|(c, points)| *c == colour && near(points, (x, y), 1.0));
            assert!(
                shaft,
                "pose {i} axis {axis}: no shaft from ({x:.1}, {y:.1})"
            );
            // The cone's tip at the end of the axis.
            let dir: Vector3<f64> = pose.rotation.column(axis).into_owned();
            let tip = pose.position + dir * stage.body_axis_length;
            let (tx, ty, _) = camera.project(tip);
            let head = parsed.fills.iter().any(|(_, p)| near(p, (tx, ty), 1.0));
            assert!(head, "pose {i} axis {axis}: no head at ({tx:.1}, {ty:.1})");
        }
    }
}

#[test]
fn the_svg_still_keeps_its_text_as_text_and_its_printed_width() {
    let dir = tempfile::tempdir().unwrap();
    let mut flags = TUMBLE.to_vec();
    flags.extend(["--print-width", "17.8cm"]);
    let args = write(dir.path(), "figure.svg", &flags);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let path = dir.path().join("figure.svg");
    let svg = std::fs::read_to_string(&path).unwrap();
    let still = layout(&refs, &path);
    assert!(svg.contains(r#"width="178mm""#), "{}", &svg[..300]);
    assert!(svg.contains(r#"viewBox="0 0 1200 800""#));
    let parsed = parse(&svg, 1200);
    // 178 mm at usvg's 96 dpi, and the height in the still's proportion.
    let (w, h) = parsed.size_px;
    assert!((f64::from(w) - 178.0 / 25.4 * 96.0).abs() < 0.1, "{w}");
    assert!(
        (f64::from(h) / f64::from(w) - 800.0 / 1200.0).abs() < 1e-3,
        "{h}"
    );
    let title = &still.content.overlay[0];
    assert!(!title.is_empty());
    assert!(
        parsed.texts.iter().any(|t| t == title),
        "title {title:?} not among {:?}",
        parsed.texts
    );
    assert!(svg.contains(r#"font-family="DejaVu Sans""#));
    for time in still
        .content
        .poses
        .iter()
        .filter_map(|p| p.label.as_deref())
    {
        // Each time written beside its pose is text too (where it found room).
        if parsed.texts.iter().any(|t| t == time) {
            return;
        }
    }
    panic!("no pose's time is a text element");
}

#[test]
fn the_pdf_still_opens_with_a_page_of_the_printed_size_and_the_font_embedded() {
    let dir = tempfile::tempdir().unwrap();
    for (width, points) in [(None, 85.0 / 25.4 * 72.0), (Some("3.35in"), 3.35 * 72.0)] {
        let mut flags = TUMBLE.to_vec();
        if let Some(w) = width {
            flags.extend(["--print-width", w]);
        }
        write(dir.path(), "figure.pdf", &flags);
        let document = lopdf::Document::load(dir.path().join("figure.pdf")).expect("the PDF opens");
        let pages = document.get_pages();
        assert_eq!(pages.len(), 1);
        let page = *pages.values().next().unwrap();
        let media = document
            .get_dictionary(page)
            .unwrap()
            .get(b"MediaBox")
            .unwrap()
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_float().unwrap())
            .collect::<Vec<_>>();
        assert_eq!(media.len(), 4);
        let (w, h) = (media[2] - media[0], media[3] - media[1]);
        assert!((f64::from(w) - points).abs() < 0.05, "{width:?}: {media:?}");
        assert!(
            (f64::from(h / w) - 800.0 / 1200.0).abs() < 1e-3,
            "{media:?}"
        );
        let fonts = document.get_page_fonts(page).unwrap();
        let names: Vec<String> = fonts
            .values()
            .filter_map(|f| f.get(b"BaseFont").ok())
            .filter_map(|n| n.as_name().ok())
            .map(|n| String::from_utf8_lossy(n).into_owned())
            .collect();
        assert!(
            names.iter().any(|n| n.contains("DejaVuSans")),
            "fonts: {names:?}"
        );
        // The page's text is text: the title's characters, in order.
        let text: String = document
            .extract_text(&[1])
            .unwrap_or_default()
            .split_whitespace()
            .collect();
        assert!(text.contains("tumble:8posesover1s"), "page text: {text:?}");
    }
}

#[test]
fn a_vector_still_of_64_poses_stays_small() {
    // Measured: 64 poses of `tumble` at the default 2400x1600 write an
    // SVG of 1.9 MB and a PDF of 1.6 MB (8 poses: 0.26 and 0.21 MB; the
    // PNG is 0.59 MB). The bounds leave twice the room; a shape written
    // per pixel, or lines cut without end, would break them.
    let dir = tempfile::tempdir().unwrap();
    for (name, limit) in [("many.svg", 4 << 20), ("many.pdf", 3 << 20)] {
        write(dir.path(), name, &["-s", "tumble", "--still-count", "64"]);
        let bytes = std::fs::metadata(dir.path().join(name)).unwrap().len();
        assert!(bytes < limit, "{name}: {bytes} bytes");
    }
}

/// Mean difference (the three channels summed, 0 to 765) and the share
/// of pixels whose channels differ by more than 48 on average, over rows
/// `rows` of two images of one size.
fn difference(
    a: &image::RgbImage,
    b: &tiny_skia::Pixmap,
    rows: std::ops::Range<u32>,
) -> (f64, f64) {
    let (mut sum, mut far, mut n) = (0.0, 0usize, 0usize);
    for y in rows {
        for x in 0..a.width() {
            let p = a.get_pixel(x, y);
            let q = b.pixel(x, y).unwrap().demultiply();
            let d = u32::from(p[0].abs_diff(q.red()))
                + u32::from(p[1].abs_diff(q.green()))
                + u32::from(p[2].abs_diff(q.blue()));
            sum += f64::from(d);
            far += usize::from(d > 3 * 48);
            n += 1;
        }
    }
    (sum / n as f64, far as f64 / n as f64)
}

#[test]
fn the_svg_rasterised_matches_the_png_still() {
    // The PNG needs an adapter; the SVG is rasterised by resvg.
    common::require_adapter();
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("figure.png");
    let mut args: Vec<&str> = TUMBLE.to_vec();
    args.extend(["--still", png.to_str().unwrap(), "-q"]);
    let out = common::run_in(dir.path(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    write(dir.path(), "figure.svg", &TUMBLE);
    let svg = std::fs::read_to_string(dir.path().join("figure.svg")).unwrap();
    let tree = usvg::Tree::from_str(&svg, &quadframe::output::vector::svg_options()).unwrap();
    let reference = image::open(&png).unwrap().to_rgb8();
    let (w, h) = reference.dimensions();
    let mut pixmap = tiny_skia::Pixmap::new(w, h).unwrap();
    let scale = w as f32 / tree.size().width();
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    if let Ok(keep) = std::env::var("QUADFRAME_KEEP_VECTOR") {
        // QUADFRAME_KEEP_VECTOR=DIR keeps both pictures there to look at.
        let keep = Path::new(&keep);
        pixmap
            .save_png(keep.join("vector-still-resvg.png"))
            .unwrap();
        std::fs::copy(&png, keep.join("vector-still-gpu.png")).unwrap();
    }
    // Measured on lavapipe, tumble at 1200x800: the whole picture differs
    // by 5.2 on average and 1.3 % of its pixels by more than 48 a channel,
    // nearly all at the edges of glyphs (fontdue's coverage blended in
    // linear light against resvg's outlines blended in sRGB; the pens are
    // the same) and at the PNG's trace beads; the scene's band between
    // the title and the legend (rows 15 to 78 %) by 1.7 and 0.24 %. The
    // bounds leave about 1.5x room for another rasteriser's edges; a
    // mark out of place by a pixel or more, a wrong colour or a wrong
    // depth order breaks them.
    let (mean, far) = difference(&reference, &pixmap, 0..h);
    let band = (h * 15 / 100)..(h * 78 / 100);
    let (band_mean, band_far) = difference(&reference, &pixmap, band);
    eprintln!(
        "svg vs png: mean {mean:.2}, {:.2} % beyond 48; scene band: mean {band_mean:.2}, {:.2} %",
        100.0 * far,
        100.0 * band_far
    );
    assert!(mean < 8.0 && far < 0.02, "whole: {mean:.2}, {far:.4}");
    assert!(
        band_mean < 2.6 && band_far < 0.004,
        "band: {band_mean:.2}, {band_far:.4}"
    );
}
