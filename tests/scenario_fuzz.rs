//! A property test of the scenario parser and its validation: arbitrary
//! TOML-ish text, and the built-in scenario files mutated (numbers replaced
//! with extremes, arrays lengthened and shortened, lines dropped and
//! duplicated, strings made huge), each with arbitrary override flags.
//! No input panics, and each one either yields a scenario whose run is
//! within every documented bound, or a bounded `ScenarioError` message
//! naming the file or the flag.
//!
//! It runs PROPTEST_CASES inputs per target (256 by default, a few
//! seconds); QUADFRAME_FUZZ_SECONDS=600 runs each target for that long
//! instead and prints how many inputs ran.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use quadframe::scenario::limits::{self, Bound};
use quadframe::scenario::{BUILT_IN, Overrides, Scenario, text};
use quadframe::sim::{Integrator, Simulation};

/// Numbers, and things that are not, that a hostile file might hold.
const EXTREMES: &[&str] = &[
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

/// Pieces of TOML to build arbitrary text from.
const TOKENS: &[&str] = &[
    "name",
    "description",
    "duration",
    "dt",
    "fps",
    "integrator",
    "vehicle",
    "mass",
    "arm_length",
    "inertia",
    "thrust_coefficient",
    "moment_coefficient",
    "gravity",
    "initial",
    "position",
    "velocity",
    "rotation",
    "euler_deg",
    "angular_velocity",
    "rotors",
    "rpm",
    "schedule",
    "t",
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

/// Run `check` on inputs from `strategy`: PROPTEST_CASES of them, or for
/// QUADFRAME_FUZZ_SECONDS seconds. Returns how many ran.
fn fuzz<S: Strategy>(
    target: &str,
    strategy: S,
    check: impl Fn(S::Value) -> Result<(), TestCaseError>,
) -> u64 {
    let seconds: Option<u64> = std::env::var("QUADFRAME_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok());
    // Failures are reported, not saved into the checkout.
    let config = |cases| Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut ran = 0u64;
    match seconds {
        None => {
            let cases = Config::default().cases;
            let mut runner = TestRunner::new(config(cases));
            if let Err(e) = runner.run(&strategy, &check) {
                panic!("{target}: {e}");
            }
            ran += u64::from(cases);
        }
        Some(s) => {
            let end = Instant::now() + Duration::from_secs(s);
            while Instant::now() < end {
                // A fresh runner, with a fresh random seed, per batch.
                let mut runner = TestRunner::new(config(1000));
                if let Err(e) = runner.run(&strategy, &check) {
                    panic!("{target} after {ran} inputs: {e}");
                }
                ran += 1000;
            }
        }
    }
    eprintln!(
        "{target}: {ran} inputs, no finding ({} accepted so far in this process)",
        ACCEPTED.load(Ordering::Relaxed)
    );
    ran
}

fn overrides() -> impl Strategy<Value = Overrides> {
    // Mostly no flag, so that the file's own values are seen too.
    let float = prop_oneof![
        6 => Just(None),
        1 => any::<f64>().prop_map(Some),
        2 => prop::sample::select(vec![1e-320, 1e-9, 1e-4, 0.01, 1.0, 2.0, 86_400.0, 1e308])
            .prop_map(Some),
    ];
    let fps = prop_oneof![
        Just(None),
        any::<i64>().prop_map(Some),
        (0i64..20_000).prop_map(Some)
    ];
    let integrator = prop::sample::select(vec![
        None,
        Some(Integrator::Rkmk4),
        Some(Integrator::LieEuler),
        Some(Integrator::Lgvi),
    ]);
    (float.clone(), float, fps, integrator, any::<bool>()).prop_map(
        |(duration, dt, fps, integrator, allow_long_run)| Overrides {
            duration,
            dt,
            fps,
            integrator,
            allow_long_run,
        },
    )
}

/// One edit of a scenario file.
#[derive(Debug, Clone)]
enum Mutation {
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

fn mutation() -> impl Strategy<Value = Mutation> {
    let n = 0usize..64;
    prop_oneof![
        4 => (n.clone(), prop::sample::select(EXTREMES)).prop_map(|(i, v)| Mutation::Number(i, v)),
        1 => n.clone().prop_map(Mutation::DropLine),
        1 => n.clone().prop_map(Mutation::DuplicateLine),
        1 => n.clone().prop_map(Mutation::Lengthen),
        1 => n.clone().prop_map(Mutation::Shorten),
        1 => (n.clone(), prop_oneof![0usize..2000, Just(70), Just(1001), Just(200_000)])
            .prop_map(|(i, len)| Mutation::HugeString(i, len)),
        1 => (n, prop::collection::vec(prop::sample::select(TOKENS), 0..8))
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

fn apply(text: &str, m: &Mutation) -> String {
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

fn within(b: &Bound, v: f64, what: &str) -> Result<(), TestCaseError> {
    prop_assert!(
        b.contains(v),
        "{what} = {v:e} passed outside its bound {b:?}"
    );
    Ok(())
}

/// Inputs accepted, so far, by this test process (printed with the counts:
/// a property that only ever sees errors tests little).
static ACCEPTED: AtomicU64 = AtomicU64::new(0);

/// The property: `text` with `o` gives a runnable scenario or a clear error.
fn check(text: &str, o: &Overrides) -> Result<(), TestCaseError> {
    let s = match Scenario::parse_with("fuzz.toml", text, "fuzz", o) {
        Err(e) => {
            let m = e.to_string();
            prop_assert!(
                m.starts_with("fuzz.toml") || m.starts_with("--"),
                "error names neither file nor flag: {m}"
            );
            prop_assert!(
                m.chars().count() < 4000,
                "unbounded message: {} chars",
                m.len()
            );
            return Ok(());
        }
        Ok(s) => {
            ACCEPTED.fetch_add(1, Ordering::Relaxed);
            s
        }
    };
    prop_assert!(text::name(&s.name).is_ok(), "bad name {:?}", s.name);
    prop_assert!(text::description(&s.description).is_ok());
    let spec = &s.spec;
    within(&limits::DURATION, spec.duration, "duration")?;
    within(&limits::DT, spec.dt, "dt")?;
    prop_assert!(limits::fps(i64::from(spec.fps)).is_ok());
    let p = &spec.params;
    within(&limits::MASS, p.mass, "mass")?;
    within(&limits::ARM_LENGTH, p.arm_length, "arm_length")?;
    within(&limits::GRAVITY, p.gravity, "gravity")?;
    within(&limits::THRUST_COEFFICIENT, p.thrust_coefficient, "c_T")?;
    within(&limits::MOMENT_COEFFICIENT, p.moment_coefficient, "c_M")?;
    prop_assert!(
        limits::inertia(p.inertia).is_ok(),
        "inertia {:?}",
        p.inertia
    );
    let st = &spec.initial;
    for i in 0..3 {
        within(&limits::POSITION, st.position[i], "position")?;
        within(&limits::VELOCITY, st.velocity[i], "velocity")?;
        within(&limits::ANGULAR_VELOCITY, st.body_rate[i], "body rate")?;
    }
    let r = st.rotation;
    prop_assert!((r.transpose() * r - nalgebra::Matrix3::identity()).amax() < 1e-12);
    prop_assert!(r.determinant() > 0.0);
    for rpm in spec.rotors.all_speeds() {
        within(&limits::RPM, rpm, "rpm")?;
    }
    prop_assert!(limits::run_length(spec, o.allow_long_run).is_ok());
    prop_assert!(o.allow_long_run || limits::step_count(spec) <= limits::MAX_STEPS);
    // The first interval runs, when short enough to try (it may blow up:
    // that is a failed run, exit 1, not bad input).
    if spec.steps_per_sample() <= 20_000 {
        let mut sim = Simulation::new(spec);
        prop_assert!(sim.next().is_some_and(|first| first.is_ok()));
        let _ = sim.next();
    }
    Ok(())
}

#[test]
fn arbitrary_text_never_panics_and_is_runnable_or_refused() {
    let tokens =
        prop::collection::vec(prop::sample::select(TOKENS), 0..80).prop_map(|t| t.concat());
    let chars = prop::collection::vec(any::<char>(), 0..200).prop_map(String::from_iter);
    // Lines of `key = value` under random headers: well-formed TOML that
    // reaches the checks of each field.
    let headers = prop::sample::select(vec![
        "",
        "[vehicle]\n",
        "[initial]\n",
        "[rotors]\n",
        "[[rotors.schedule]]\n",
    ]);
    let keys = prop::sample::select(&TOKENS[..23]);
    let values = prop_oneof![prop::sample::select(EXTREMES), prop::sample::select(TOKENS)];
    let line = (headers, keys, values).prop_map(|(h, k, v)| format!("{h}{k} = {v}\n"));
    let lines = (any::<bool>(), prop::collection::vec(line, 0..12)).prop_map(|(d, l)| {
        let start = if d { "duration = 0.5\n" } else { "" };
        format!("{start}{}", l.concat())
    });
    let text = prop_oneof![3 => tokens, 1 => chars, 4 => lines];
    fuzz("arbitrary text", (text, overrides()), |(t, o)| {
        check(&t, &o)
    });
}

#[test]
fn mutated_built_in_scenarios_are_runnable_or_refused() {
    let files: Vec<&str> = BUILT_IN.iter().map(|(_, t)| *t).collect();
    let strategy = (
        prop::sample::select(files),
        prop::collection::vec(mutation(), 1..4),
        overrides(),
    );
    fuzz("mutated built-ins", strategy, |(file, ms, o)| {
        let text = ms.iter().fold(file.to_string(), |t, m| apply(&t, m));
        check(&text, &o)
    });
}

#[test]
fn the_mutations_do_change_the_files() {
    // The property above is only as good as its edits: each kind must bite.
    let spin = BUILT_IN.iter().find(|(n, _)| *n == "spin").unwrap().1;
    let original = Scenario::parse("spin.toml", spin, "spin").ok();
    assert!(original.is_some());
    for m in [
        Mutation::Number(3, "1e308"),
        Mutation::DropLine(6),
        Mutation::DuplicateLine(6),
        Mutation::Lengthen(0),
        Mutation::Shorten(0),
        Mutation::HugeString(0, 10),
        Mutation::Insert(0, "x = 1".into()),
    ] {
        let edited = apply(spin, &m);
        assert_ne!(edited, spin, "{m:?} changed nothing");
        let parsed = Scenario::parse("spin.toml", &edited, "spin").ok();
        assert_ne!(parsed, original, "{m:?} left the scenario the same");
    }
}
