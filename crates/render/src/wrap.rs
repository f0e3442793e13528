//! Text fitted to a width: cut to a bounded length, broken into lines at
//! spaces, at most a given number of lines, with `…` wherever something
//! was left out. Bounded whatever it is given: at most [`MAX_TEXT_CHARS`]
//! characters are read.

use super::text::GlyphAtlas;

/// Characters of a text read; the rest is left out.
pub const MAX_TEXT_CHARS: usize = 2000;
/// Marks text that was cut.
pub const ELLIPSIS: char = '…';

/// At most [`MAX_TEXT_CHARS`] characters of `text`, with `…` where cut.
pub fn bounded(text: &str) -> String {
    match text.char_indices().nth(MAX_TEXT_CHARS) {
        Some((end, _)) => format!("{}{ELLIPSIS}", &text[..end]),
        None => text.to_string(),
    }
}

/// `text` cut to fit `room` pixels, ending in `…` where cut.
pub fn fit(text: &str, atlas: &GlyphAtlas, room: f32) -> String {
    if atlas.measure_within(text, room + 1.0) <= room {
        return text.to_string();
    }
    let mut cut = String::new();
    for c in text.chars() {
        cut.push(c);
        cut.push(ELLIPSIS);
        let wide = atlas.measure(&cut) > room;
        cut.pop();
        if wide {
            cut.pop();
            break;
        }
    }
    cut.push(ELLIPSIS);
    cut
}

/// Break `text` at spaces into at most `max_lines` lines no wider than
/// `room` pixels: a word wider than the room is cut, and where lines are
/// left over the last one kept ends in `…`.
pub fn wrap(text: &str, atlas: &GlyphAtlas, room: f32, max_lines: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let word = fit(word, atlas, room);
        let candidate = if line.is_empty() {
            word.clone()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && atlas.measure_within(&candidate, room + 1.0) > room {
            lines.push(std::mem::replace(&mut line, word));
        } else {
            line = candidate;
        }
        if lines.len() == max_lines {
            // Something is left: the line under way, or more words.
            let last = lines.pop().unwrap_or_default();
            lines.push(fit(&format!("{last}{ELLIPSIS}"), atlas, room));
            return lines;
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
    fn long_text_wraps_within_the_room() {
        let atlas = GlyphAtlas::new(20.0).unwrap();
        let lines = wrap(&"word ".repeat(40), &atlas, 300.0, 100);
        assert!(lines.len() > 3);
        assert!(lines.iter().all(|l| atlas.measure(l) <= 300.0));
    }

    #[test]
    fn a_huge_description_keeps_a_few_lines_ending_in_an_ellipsis() {
        // Symptom: a 10 MB description made wgpu panic (a 34 GB buffer).
        // Cause: every word became a line and every character a quad.
        let mut atlas = GlyphAtlas::new(20.0).unwrap();
        atlas.ensure("…").unwrap();
        for text in ["word ".repeat(2_000_000), "x".repeat(10_000_000)] {
            let text = bounded(&text);
            assert!(text.chars().count() <= MAX_TEXT_CHARS + 1);
            let lines = wrap(&text, &atlas, 300.0, 4);
            assert!(
                !lines.is_empty() && lines.len() <= 4,
                "{} lines",
                lines.len()
            );
            assert!(lines.iter().all(|l| atlas.measure(l) <= 300.0));
            assert!(lines.last().unwrap().ends_with(ELLIPSIS));
        }
    }
}
