//! The edits the scenario fuzz target makes to scenario files, and the
//! pieces of TOML it builds arbitrary text from.

use proptest::prelude::*;
use quadframe::scenario::limits::{FIELDS, OTHER_FIELDS};

/// Numbers, and things that are not, that a hostile file might hold.
pub const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "5e-324",
    "1e-320",
    "0",
    "-0.0",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1e6",
    "1e6001",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "1e-9",
    "86400",
    "86400.0000001",
    "10000",
    "10001",
    "1e4",
    "1.0000001e4",
    "2.5",
    "\"x\"",
    "[]",
    "[1,2,3,4,5]",
    "{}",
    "true",
    "1979-05-27",
    "0x10",
    "1_000",
    "+1",
    "1e-12",
    "3e-5",
];

/// Pieces of TOML to build arbitrary text from, besides the keys ([`keys`]).
pub const PIECES: &[&str] = &[
    "[vehicle]\n",
    "[initial]\n",
    "[rotors]\n",
    "[[rotors.schedule]]\n",
    "[[initial]]\n",
    " = ",
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    ".",
    "\"",
    "'''",
    "\"\"\"",
    "\n",
    " ",
    "#",
    "\\",
    "\"rkmk4\"",
    "\"lgvi\"",
    "\"../x\"",
    "\"\\n\"",
    "\"\\u0000\"",
    "ω",
    "1",
    "0.5",
    "-3",
    "1e308",
    "nan",
    "inf",
    "1e-320",
    "[1,2,3]",
    "[0,0,0,0]",
    "[[1,0,0],[0,1,0],[0,0,1]]",
];

/// The headers of the `[controller]` and `[reference]` tables, and
/// values only they take.
pub const CONTROL_TOKENS: &[&str] = &[
    "\"geometric\"",
    "\"continuous\"",
    "\"setpoint\"",
    "\"circle\"",
    "\"figure-eight\"",
    "\"tangent\"",
    "[controller]\n",
    "[reference]\n",
    "[[reference.waypoint]]\n",
];

/// The headers of the world's tables (`[[vehicle]]`, `[[load]]`,
/// `[[cable]]`), and values only they take.
pub const WORLD_TOKENS: &[&str] = &[
    "[[vehicle]]\n",
    "[vehicle.initial]\n",
    "[vehicle.rotors]\n",
    "[vehicle.controller]\n",
    "[vehicle.reference]\n",
    "[[vehicle.reference.waypoint]]\n",
    "[[load]]\n",
    "[[cable]]\n",
    "[[vehicle]]\nname = \"a\"\n",
    "[[vehicle]]\nname = \"b\"\n",
    "[[load]]\nname = \"p\"\nmass = 0.01\n",
    "[[cable]]\nvehicle = \"a\"\nload = \"p\"\nlength = 0.5\n",
    "\"a\"",
    "\"b\"",
    "\"p\"",
    "\"a-p\"",
    "true",
    "false",
    "0.5",
    "0.01",
];

/// The headers of the environment's tables, and values only they take.
pub const ENVIRONMENT_TOKENS: &[&str] = &[
    "[ground]\nheight = 0.5\n",
    "[ground_effect]\n",
    "[drag]\n",
    "[wind]\n",
    "[[wind.point]]\n",
    "[wind.turbulence]\n",
    "[[rotor_failure]]\n",
    "[vehicle.drag]\n",
    "[[vehicle.rotor_failure]]\n",
    "\"gym\"",
    "\"cheeseman-bennett\"",
    "[1,0.5,1,0]",
    "true",
];

/// The keys of the scenario format: every part of every field's dotted
/// name, as the format declares them.
pub fn keys() -> Vec<&'static str> {
    let names = FIELDS.iter().map(|f| f.name).chain(OTHER_FIELDS);
    let mut keys: Vec<&str> = names.flat_map(|n| n.split('.')).collect();
    keys.sort_unstable();
    keys.dedup();
    keys
}

/// The keys and [`PIECES`]: what arbitrary text is built from.
pub fn tokens() -> Vec<&'static str> {
    keys().into_iter().chain(PIECES.iter().copied()).collect()
}

/// One edit of a scenario file.
#[derive(Debug, Clone)]
pub enum Mutation {
    /// Replace the nth number-like token with an extreme.
    Number(usize, &'static str),
    DropLine(usize),
    DuplicateLine(usize),
    /// Add an entry before the nth `]`.
    Lengthen(usize),
    /// Remove the entry before the nth `]`.
    Shorten(usize),
    /// Make the nth string this many characters long.
    HugeString(usize, usize),
    /// Insert a line of tokens.
    Insert(usize, String),
}

pub fn mutation() -> impl Strategy<Value = Mutation> {
    let n = 0usize..64;
    prop_oneof![
        4 => (n.clone(), prop::sample::select(EXTREMES)).prop_map(|(i, v)| Mutation::Number(i, v)),
        1 => n.clone().prop_map(Mutation::DropLine),
        1 => n.clone().prop_map(Mutation::DuplicateLine),
        1 => n.clone().prop_map(Mutation::Lengthen),
        1 => n.clone().prop_map(Mutation::Shorten),
        1 => (n.clone(), prop_oneof![0usize..2000, Just(70), Just(1001), Just(200_000)])
            .prop_map(|(i, len)| Mutation::HugeString(i, len)),
        1 => (n, prop::collection::vec(prop::sample::select(tokens()), 0..8))
            .prop_map(|(i, t)| Mutation::Insert(i, t.concat())),
    ]
}

/// Byte ranges of number-like tokens in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_') {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b"._+-".contains(&b[i])) {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

fn nth_of<T: Copy>(items: &[T], n: usize) -> Option<T> {
    (!items.is_empty()).then(|| items[n % items.len()])
}

pub fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let closing: Vec<usize> = text.match_indices(']').map(|(i, _)| i).collect();
    let quotes: Vec<usize> = text.match_indices('"').map(|(i, _)| i).collect();
    let len = lines.len().max(1);
    let line = |n: usize| n % len;
    match m {
        Mutation::Number(n, v) => match nth_of(&numbers(text), *n) {
            Some((a, b)) => format!("{}{v}{}", &text[..a], &text[b..]),
            None => text.to_string(),
        },
        Mutation::DropLine(n) if !lines.is_empty() => {
            lines.remove(line(*n));
            lines.join("\n")
        }
        Mutation::DuplicateLine(n) if !lines.is_empty() => {
            let i = line(*n);
            lines.insert(i, lines[i].clone());
            lines.join("\n")
        }
        Mutation::Lengthen(n) => match nth_of(&closing, *n) {
            Some(i) => format!("{}, 0{}", &text[..i], &text[i..]),
            None => text.to_string(),
        },
        Mutation::Shorten(n) => match nth_of(&closing, *n) {
            Some(i) => match text[..i].rfind([',', '[']) {
                Some(j) => format!("{}{}", &text[..j], &text[i..]),
                None => text.to_string(),
            },
            None => text.to_string(),
        },
        Mutation::HugeString(n, len) => match nth_of(&quotes, *n) {
            Some(i) => format!("{}{}{}", &text[..=i], "a".repeat(*len), &text[i + 1..]),
            None => text.to_string(),
        },
        Mutation::Insert(n, t) => {
            let i = line(*n).min(lines.len());
            lines.insert(i, t.clone());
            lines.join("\n")
        }
        _ => text.to_string(),
    }
}
