//! The scenario's text fields: a name that is one plain path segment, and
//! a one-line description, each of bounded length.

use super::error::LimitError;

/// Longest scenario name, characters (it names a folder).
pub const MAX_NAME_CHARS: usize = 64;
/// Longest description, characters (it is one line of a title).
pub const MAX_DESCRIPTION_CHARS: usize = 1000;

/// What a scenario name may be.
pub const NAME_RULE: &str = "a name is 1 to 64 ASCII letters, digits, `-`, `_` or `.`, not starting with `.` (it names the folder out/<name>/)";

/// Longest name of a vehicle or a load, characters (it labels a drone
/// in the frames and fills the CSV's `body` column).
pub const MAX_BODY_NAME_CHARS: usize = 32;
/// Longest name of a cable, characters: room for the default
/// `<vehicle>-<load>`.
pub const MAX_CABLE_NAME_CHARS: usize = 2 * MAX_BODY_NAME_CHARS + 1;

/// What the name of a vehicle, load or cable may be.
pub const BODY_NAME_RULE: &str = "a name is 1 to 32 ASCII letters, digits, `-`, `_` or `.` (65 for a cable), not starting with `.` (it labels the body and names it in the CSV)";

/// A scenario name: one plain path segment (see [`NAME_RULE`]).
pub fn name(text: &str) -> Result<(), LimitError> {
    plain(text, MAX_NAME_CHARS, NAME_RULE, "it names a folder")
}

/// The name of a vehicle or a load (see [`BODY_NAME_RULE`]).
pub fn body_name(text: &str) -> Result<(), LimitError> {
    plain(
        text,
        MAX_BODY_NAME_CHARS,
        BODY_NAME_RULE,
        "it labels the body in the frames",
    )
}

/// The name of a cable (see [`BODY_NAME_RULE`]).
pub fn cable_name(text: &str) -> Result<(), LimitError> {
    plain(
        text,
        MAX_CABLE_NAME_CHARS,
        BODY_NAME_RULE,
        "it names the cable in the CSV and the plots",
    )
}

/// 1 to `max` ASCII letters, digits, `-`, `_` or `.`, not starting with `.`.
fn plain(text: &str, max: usize, rule: &'static str, why: &'static str) -> Result<(), LimitError> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.');
    if text.is_empty() {
        return Err(LimitError::Empty { expected: rule });
    }
    if let Some((i, c)) = text
        .chars()
        .enumerate()
        .find(|&(i, c)| !allowed(c) || (i == 0 && c == '.'))
    {
        return Err(LimitError::BadCharacter {
            found: c,
            at: i + 1,
            expected: rule,
        });
    }
    let chars = text.chars().count();
    if chars > max {
        return Err(LimitError::TooLong { chars, max, why });
    }
    Ok(())
}

/// The name a file without one gets from its file stem: every character
/// [`name`] refuses becomes `_`, leading dots go, and it is cut to
/// [`MAX_NAME_CHARS`]; `scenario` if nothing is left.
pub fn name_from_stem(stem: &str) -> String {
    let cleaned: String = stem
        .trim_start_matches('.')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .take(MAX_NAME_CHARS)
        .collect();
    if cleaned.is_empty() {
        "scenario".to_string()
    } else {
        cleaned
    }
}

/// A description: one line of at most [`MAX_DESCRIPTION_CHARS`] characters.
pub fn description(text: &str) -> Result<(), LimitError> {
    let chars = text.chars().count();
    if chars > MAX_DESCRIPTION_CHARS {
        return Err(LimitError::TooLong {
            chars,
            max: MAX_DESCRIPTION_CHARS,
            why: "it is one line of a title",
        });
    }
    match text.chars().enumerate().find(|(_, c)| c.is_control()) {
        Some((i, c)) => Err(LimitError::BadCharacter {
            found: c,
            at: i + 1,
            expected: "a description is one line, without control characters",
        }),
        None => Ok(()),
    }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// `text` quoted for a message, cut to 32 characters (a value echoed from
/// hostile input must not make the message as large as the input).
pub fn quote(text: &str) -> String {
    super::values::quote(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_is_one_plain_path_segment() {
        for good in ["spin", "my-case_2", "a.b", &"x".repeat(64)] {
            assert_eq!(name(good), Ok(()), "{good}");
        }
        for bad in [
            "",
            ".",
            "..",
            "../x",
            "/x",
            "a/b",
            "a\\b",
            "a b",
            "a\n",
            "ω",
            &"x".repeat(65),
        ] {
            assert!(name(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn a_body_name_is_short_and_plain() {
        assert_eq!(body_name("cf-1"), Ok(()));
        assert_eq!(body_name(&"b".repeat(32)), Ok(()));
        assert!(body_name(&"b".repeat(33)).is_err());
        assert!(body_name("a,b").is_err(), "a comma would split the CSV");
        assert!(body_name("").is_err());
        assert_eq!(
            cable_name(&format!("{}-{}", "v".repeat(32), "l".repeat(32))),
            Ok(())
        );
    }

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbb = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        assert_eq!(line_column(text, 11), (2, 6));
    }

    #[test]
    fn a_file_stem_becomes_a_valid_name() {
        for (stem, expected) in [
            ("my case", "my_case"),
            ("..hidden", "hidden"),
            ("", "scenario"),
            ("...", "scenario"),
            ("a\nb/c", "a_b_c"),
        ] {
            assert_eq!(name_from_stem(stem), expected);
            assert_eq!(name(&name_from_stem(stem)), Ok(()));
        }
        assert_eq!(name_from_stem(&"y".repeat(100)).len(), MAX_NAME_CHARS);
    }
}
