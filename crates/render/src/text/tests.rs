//! Unit tests of the text module: the atlas and the layout.

use super::*;

#[test]
fn atlas_holds_every_glyph_and_text_lays_out_left_to_right() {
    let atlas = GlyphAtlas::new(14.0).unwrap();
    assert!(atlas.line_height > 14.0 && atlas.ascent > 7.0);
    let mut quads = Vec::new();
    atlas.layout("t = 1.234 s", 10.0, 20.0, [1.0; 4], &mut quads);
    // Eight visible glyphs (spaces make none), six vertices each.
    assert_eq!(quads.len(), 8 * 6);
    assert!(quads[6].position[0] > quads[0].position[0]);
    assert!(atlas.measure("abc") > atlas.measure("ab"));
    assert!(atlas.pixels.iter().any(|&p| p > 200));
}

#[test]
fn greek_and_degree_signs_get_their_own_glyphs_not_question_marks() {
    // Symptom: a description with ω or ° printed ? in the still. Cause:
    // the atlas held printable ASCII only.
    let mut atlas = GlyphAtlas::new(20.0).unwrap();
    let question = atlas.glyph('?');
    assert!(atlas.ensure("ω = 2 rad/s, 30°, é").unwrap());
    for c in ['ω', '°', 'é'] {
        let g = atlas.glyph(c);
        assert_ne!(g.rect, question.rect, "{c}");
        let [x, y, w, h] = g.rect;
        let inked = (y..y + h)
            .any(|r| (x..x + w).any(|col| atlas.pixels[(r * atlas.width + col) as usize] > 128));
        assert!(inked, "{c} has no coverage");
    }
    // Seen once, not rasterised again; a control character stays `?`.
    assert!(!atlas.ensure("ω°é").unwrap());
    atlas.ensure("\u{7}").unwrap();
    assert_eq!(atlas.glyph('\u{7}').rect, question.rect);
}

#[test]
fn kerning_pairs_move_the_pen() {
    let atlas = GlyphAtlas::new(40.0).unwrap();
    let apart = atlas.measure("A") + atlas.measure("V");
    assert!(atlas.measure("AV") < apart - 0.5, "AV is not kerned");
}

#[test]
fn text_layout_is_bounded_whatever_it_is_given() {
    let atlas = GlyphAtlas::new(14.0).unwrap();
    let huge = "W".repeat(10_000_000);
    let mut quads = Vec::new();
    atlas.layout_clipped(&huge, 0.0, 20.0, 1280.0, [1.0; 4], &mut quads);
    assert!(
        quads.len() < 6 * 200,
        "{} vertices for one line",
        quads.len()
    );
    let mut quads = Vec::new();
    atlas.layout(&huge, 0.0, 20.0, [1.0; 4], &mut quads);
    assert_eq!(quads.len(), MAX_TEXT_VERTICES);
    assert!(atlas.measure_within(&huge, 500.0) < 600.0);
}
