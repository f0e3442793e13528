//! Unit tests of `file.rs`.

use super::compact_numbers;
use crate::scenario::text::line_column;

#[test]
fn long_numbers_in_parser_messages_are_compact() {
    let long = format!(
        "invalid type: floating point `1{}.0`, expected a string",
        "0".repeat(308)
    );
    assert_eq!(
        compact_numbers(&long),
        "invalid type: floating point `1e308`, expected a string"
    );
    let short = "unknown field `fsp`, expected `fps`, 12345";
    assert_eq!(compact_numbers(short), short);
}

#[test]
fn line_column_counts_from_one() {
    let text = "a = 1\nbb = 2\n";
    assert_eq!(line_column(text, 0), (1, 1));
    assert_eq!(line_column(text, 6), (2, 1));
    assert_eq!(line_column(text, 11), (2, 6));
}
