//! Which field of a TOML file (a scenario, a sweep) a position belongs
//! to, so that a type or length error from the TOML reader names its
//! field as range errors do; and that error's message, bounded.

use std::ops::Range;

use toml::de::{DeTable, DeValue};

use super::error::Num;

/// Deepest table nesting searched; the format has three levels.
const MAX_DEPTH: usize = 8;

/// Longest message of the TOML parser passed on, characters (an unknown
/// key is quoted in it, and a key can be megabytes long).
const MAX_MESSAGE_CHARS: usize = 400;

/// What the TOML error `e` says of `text`, in the file's words: the
/// field it is about, where one is found, and the parser's message, its
/// long numbers compact, Rust's type names spelt out, and cut to
/// [`MAX_MESSAGE_CHARS`].
pub fn toml_problem(text: &str, e: &toml::de::Error) -> (Option<String>, String) {
    let message = e.message().trim_end();
    let message = message
        .replace("expected i64", "expected a whole number")
        .replace("expected f64", "expected a number");
    let message = capped(&compact_numbers(&message));
    // A missing field is the table's: name the table, none at the top.
    let tables_only = message.starts_with("missing field");
    let field = e.span().and_then(|s| field_at(text, &s, tables_only));
    (field.map(|f| capped(&f)), message)
}

/// The dotted key (`rotors.schedule.rpm`) whose key or value holds the
/// start of `span` in `text`, if the text parses. With `tables_only`
/// (for an error about a table, such as a missing field) only a table's
/// key is named, and none for the top level.
pub fn field_at(text: &str, span: &Range<usize>, tables_only: bool) -> Option<String> {
    let table = DeTable::parse(text).ok()?;
    search(table.get_ref(), span.start, "", 0, tables_only)
}

fn search(
    table: &DeTable<'_>,
    at: usize,
    prefix: &str,
    depth: usize,
    tables_only: bool,
) -> Option<String> {
    if depth > MAX_DEPTH {
        return None;
    }
    let holds = |r: Range<usize>| r.start <= at && at < r.end.max(r.start + 1);
    for (key, value) in table {
        let name = if prefix.is_empty() {
            key.get_ref().to_string()
        } else {
            format!("{prefix}.{}", key.get_ref())
        };
        let inner = match value.get_ref() {
            DeValue::Table(t) => search(t, at, &name, depth + 1, tables_only),
            DeValue::Array(items) => items.iter().find_map(|item| match item.get_ref() {
                DeValue::Table(t) => search(t, at, &name, depth + 1, tables_only)
                    .or_else(|| holds(item.span()).then(|| name.clone())),
                _ => None,
            }),
            _ => None,
        };
        if inner.is_some() {
            return inner;
        }
        let is_table = matches!(value.get_ref(), DeValue::Table(_));
        if (is_table || !tables_only) && (holds(key.span()) || holds(value.span())) {
            return Some(name);
        }
    }
    None
}

/// `message` with every long number it quotes in backticks (serde writes
/// 1e308 as `100000...0`, 309 digits) written as [`Num`] writes it.
fn compact_numbers(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    for (i, piece) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        match piece.parse::<f64>() {
            // Odd pieces are the quoted ones.
            Ok(v) if i % 2 == 1 && piece.len() > 12 => out.push_str(&Num(v).to_string()),
            _ => out.push_str(piece),
        }
    }
    out
}

/// `message` cut to [`MAX_MESSAGE_CHARS`] characters.
pub fn capped(message: &str) -> String {
    let mut chars = message.chars();
    let head: String = chars.by_ref().take(MAX_MESSAGE_CHARS).collect();
    match chars.count() {
        0 => head,
        more => format!("{head}... ({more} more characters)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
