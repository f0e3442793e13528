//! The vector still: a picture as SVG, from the very geometry
//! the GPU draws. The scene is built on the CPU ([`scene::build`]) with
//! the same stage, camera and glyph atlas as the PNG; every primitive is
//! projected to pixels with the camera's own matrices, the shaders' rules
//! repeated ([`project`]: line widths in pixels with round caps, the mesh
//! shading; [`paint`]: linear colour to sRGB, a translucent mark's
//! opacity set so that sRGB blending over the background gives the GPU's
//! linear blend),
//! sorted back to front (painter's
//! order), and written as paths with fill, stroke and opacity; text stays
//! text, `<text>` in DejaVu Sans at the pixel positions the atlas placed
//! its glyphs ([`svg`]). No GPU is needed at all.
//!
//! The `viewBox` is the picture's pixel grid; `width` and `height` are
//! the printed size (`--print-width`, and the height in proportion), so
//! that a paper gets lines that stay crisp at any zoom.
//!
//! What differs from the PNG, and why it is small: where two marks cross
//! in depth (an arrow through a rotor disc), the painter draws whole
//! pieces, not pixels; translucent marks over other marks (not the
//! background) blend in sRGB, not linear light; consecutive translucent
//! marks of one colour are one path, so where they overlap they do not
//! darken (the PNG's trace shows beads at its joins, the SVG's none);
//! and glyph shapes come from the SVG reader's text engine, not fontdue
//! (the same font, size and pen positions).

use super::RenderError;
use super::scene::{self, SceneContent, Stage};
use super::text::GlyphAtlas;
use crate::print::PrintWidth;

mod floor;
pub mod paint;
pub mod project;
mod svg;

pub use paint::Paint;
pub use project::Shape;

/// A picture as vector shapes, before it is written.
#[derive(Debug, Clone)]
pub struct VectorPicture {
    /// The 3D marks projected, in painter's order.
    pub shapes: Vec<Shape>,
    /// The SVG text.
    pub svg: String,
}

/// Draw `content` on `stage` as SVG printed `print_width` wide.
pub fn picture(
    stage: &Stage,
    content: &SceneContent,
    print_width: PrintWidth,
) -> Result<VectorPicture, RenderError> {
    let mut atlas = GlyphAtlas::new(stage.font_size())?;
    // The atlas the GPU would draw with: its measures place the text.
    for text in scene::scene_texts(stage, content) {
        atlas.ensure(text)?;
    }
    let geometry = scene::build(stage, content, &atlas);
    let camera = stage.camera_for(content);
    let shapes = project::shapes(&geometry, &camera, stage.palette.background);
    let mm = print_width.mm();
    let (w, h) = (stage.width.max(1), stage.height.max(1));
    let document = svg::Document {
        size: (w, h),
        printed_mm: (mm, mm * f64::from(h) / f64::from(w)),
        background: Paint {
            rgb: stage.palette.background,
            alpha: 1.0,
        },
        shapes: &shapes,
        geometry: &geometry,
        atlas: &atlas,
    };
    let svg = document.write();
    Ok(VectorPicture { shapes, svg })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{PoseMark, TracePoint, build};
    use crate::{Bounds, RenderOptions};
    use nalgebra::{Matrix3, Vector3};

    fn stage() -> Stage {
        let b = Bounds::point(Vector3::new(-1.0, -1.0, -1.0)).including([Vector3::repeat(1.0)]);
        Stage::new(
            b,
            &crate::sim::VehicleParams::default(),
            &RenderOptions::default(),
        )
    }

    fn content() -> SceneContent {
        let pose = PoseMark {
            label: Some("t = 0.50 s".into()),
            ..PoseMark::new(Vector3::new(1.0, 0.0, -1.0), Matrix3::identity(), 1.0)
        };
        SceneContent {
            trace: vec![
                TracePoint {
                    t: 0.0,
                    position: Vector3::zeros(),
                },
                TracePoint {
                    t: 0.5,
                    position: pose.position,
                },
            ],
            poses: vec![pose],
            time: 0.5,
            overlay: vec!["spin <&> ω".into()],
            ..Default::default()
        }
    }

    #[test]
    fn every_glyph_quad_belongs_to_a_text_run() {
        // The vector still writes text from the runs, not the quads: a line
        // laid out past `Builder::write` would vanish from the SVG.
        let s = stage();
        let mut atlas = GlyphAtlas::new(s.font_size()).unwrap();
        let c = content();
        for text in scene::scene_texts(&s, &c) {
            atlas.ensure(text).unwrap();
        }
        let g = build(&s, &c, &atlas);
        let glyphs = g
            .text
            .chunks_exact(3)
            .enumerate()
            .filter(|(_, t)| !t.iter().all(|v| atlas.is_solid(v)));
        let mut count = 0;
        for (i, _) in glyphs {
            count += 1;
            assert!(
                g.text_runs.iter().any(|r| r.vertices.contains(&(3 * i))),
                "glyph triangle {i} is in no run"
            );
        }
        assert!(count > 0);
        let texts: Vec<&str> = g.text_runs.iter().map(|r| r.text.as_str()).collect();
        for expected in ["spin <&> ω", "t = 0.50 s", "b1", "N"] {
            assert!(texts.contains(&expected), "{expected:?} not in {texts:?}");
        }
    }

    #[test]
    fn a_wild_scene_writes_a_bounded_svg_promptly() {
        // A pose at 1e308 m and one at NaN: nothing of them may print as a
        // number of 300 digits, or as NaN.
        let s = stage();
        let far = Vector3::new(1e308, 0.0, 0.0);
        let mut c = content();
        c.poses.push(PoseMark::new(far, Matrix3::identity(), 1.0));
        let nan = Vector3::repeat(f64::NAN);
        c.poses.push(PoseMark::new(nan, Matrix3::identity(), 0.5));
        c.trace.push(TracePoint {
            t: 0.6,
            position: far,
        });
        let started = std::time::Instant::now();
        let picture = picture(&s, &c, PrintWidth::COLUMN).unwrap();
        assert!(started.elapsed().as_secs_f64() < 2.0);
        for bad in ["NaN", "inf"] {
            let at = picture.svg.find(bad);
            let context = at.map(|i| &picture.svg[i.saturating_sub(200)..i + 3]);
            assert!(at.is_none(), "{bad} in the SVG: {context:?}");
        }
        let longest = picture
            .svg
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest < 12, "a number {longest} characters long");
        assert!(picture.svg.len() < 4 << 20, "{} bytes", picture.svg.len());
    }

    #[test]
    fn the_svg_keeps_text_as_escaped_text_and_its_printed_size() {
        let s = stage();
        let picture = picture(&s, &content(), PrintWidth::COLUMN).unwrap();
        let svg = &picture.svg;
        assert!(svg.contains(">spin &lt;&amp;&gt; ω</text>"), "{svg}");
        assert!(svg.contains(r#"width="85mm""#));
        let view_box = format!(r#"viewBox="0 0 {} {}""#, s.width, s.height);
        assert!(svg.contains(&view_box));
        assert!(!picture.shapes.is_empty());
    }
}
