//! Which field of a scenario file a position belongs to, so that a type
//! or length error from the TOML reader names its field as range errors do.

use std::ops::Range;

use toml::de::{DeTable, DeValue};

/// Deepest table nesting searched; the format has three levels.
const MAX_DEPTH: usize = 8;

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
