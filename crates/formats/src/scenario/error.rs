//! Errors of reading a scenario, each naming where the bad input was.

use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

use super::limits::{MAX_CONTROL_RATE, MAX_FPS, MAX_STEPS, ROTATION_TOLERANCE};

/// Where a bad value came from: a place in a scenario file, or a flag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// A scenario file (or built-in scenario text), with the 1-based line
    /// and column of the offending value when known.
    File {
        /// The file as the user named it, or the built-in's name.
        path: String,
        /// 1-based line and column.
        position: Option<(usize, usize)>,
    },
    /// A command-line flag that overrides a scenario field.
    Flag(&'static str),
}

impl Origin {
    /// Byte `span.start` of `text`, the text of the file `path`, as its
    /// 1-based line and column; the file alone without a span.
    pub fn in_text(path: &str, text: &str, span: Option<Range<usize>>) -> Origin {
        Origin::at(path, span.map(|s| super::text::line_column(text, s.start)))
    }

    /// The file `path` at a 1-based line and column, where known.
    pub fn at(path: &str, position: Option<(usize, usize)>) -> Origin {
        Origin::File {
            path: path.to_string(),
            position,
        }
    }
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File {
                path,
                position: Some((line, column)),
            } => write!(f, "{path}:{line}:{column}"),
            Origin::File {
                path,
                position: None,
            } => write!(f, "{path}"),
            Origin::Flag(flag) => write!(f, "{flag}"),
        }
    }
}

/// A scenario that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Neither a built-in name nor a file.
    #[error(
        "unknown scenario `{name}`: give a path to a .toml file or one of the built-in scenarios: {}",
        .valid.join(", ")
    )]
    Unknown {
        /// What the user gave.
        name: String,
        /// The built-in names.
        valid: Vec<&'static str>,
    },
    /// The file could not be read.
    #[error("cannot read scenario file {}", .path.display())]
    Read {
        /// The path given.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is larger than any scenario.
    #[error(
        "scenario file {} is more than the {} MiB accepted",
        .path.display(), .max >> 20
    )]
    TooBig {
        /// The path given.
        path: PathBuf,
        /// The most accepted.
        max: u64,
    },
    /// A value out of range, in a file or a flag.
    #[error("{origin}: `{field}` {problem}")]
    Field {
        /// Where.
        origin: Origin,
        /// The field, dotted (`initial.position`).
        field: String,
        /// What is wrong and what was expected (boxed: errors travel far).
        problem: Box<LimitError>,
    },
    /// A syntax error, an unknown field, a wrong type, or fields that
    /// contradict each other.
    #[error("{origin}: {message}")]
    Invalid {
        /// Where.
        origin: Origin,
        /// What is wrong and what was expected.
        message: String,
    },
}

impl ScenarioError {
    /// The value of command-line flag (or keyword argument) `flag` is
    /// refused: `message` says why and what was expected.
    pub fn flag(flag: &'static str, message: impl Into<String>) -> Self {
        ScenarioError::Invalid {
            origin: Origin::Flag(flag),
            message: message.into(),
        }
    }
}

/// A number as messages print it: plain near 1, in exponent form far from
/// it (1e308 rather than 309 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-4..1e6).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// A number and its unit, if it has one ("1e308 m", "1.5").
struct WithUnit<'u>(f64, &'u str);

impl fmt::Display for WithUnit<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            "" => write!(f, "{}", Num(self.0)),
            unit => write!(f, "{} {unit}", Num(self.0)),
        }
    }
}

/// Why a value is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// Infinite or NaN.
    #[error("must be a finite number, got {}", Num(*.0))]
    NotFinite(f64),
    /// Zero or negative where only positive values make sense.
    #[error("must be greater than zero, got {}", Num(*.0))]
    NotPositive(f64),
    /// Negative where zero and more are accepted.
    #[error("must not be negative, got {}", Num(*.0))]
    Negative(f64),
    /// Below the bound.
    #[error("is {}, less than the {} accepted ({why})", WithUnit(*.value, unit), WithUnit(*.min, unit))]
    TooSmall {
        /// The value.
        value: f64,
        /// The least accepted.
        min: f64,
        /// Its unit.
        unit: &'static str,
        /// Why.
        why: &'static str,
    },
    /// Above the bound.
    #[error("is {}, more than the {} accepted ({why})", WithUnit(*.value, unit), WithUnit(*.max, unit))]
    TooLarge {
        /// The value.
        value: f64,
        /// The most accepted.
        max: f64,
        /// Its unit.
        unit: &'static str,
        /// Why.
        why: &'static str,
    },
    /// One entry of an array is refused.
    #[error("{label}{entry} {problem}")]
    Entry {
        /// What an entry is called, with its separator ("entry ", "J").
        label: &'static str,
        /// 1-based index.
        entry: usize,
        /// Why.
        problem: Box<LimitError>,
    },
    /// An output rate out of range.
    #[error("must be a whole number of samples per second from 1 to {MAX_FPS}, got {0}")]
    Fps(i64),
    /// A controller rate out of range.
    #[error(
        "must be a whole number of updates per second from 1 to {MAX_CONTROL_RATE}, or \"continuous\", got {0}"
    )]
    ControlRate(i64),
    /// Principal moments no rigid body has.
    #[error(
        "violates the triangle inequality: J{axis} = {} kg m^2 exceeds the sum of the other two, {} kg m^2; no rigid body has such moments",
        Num(*.value), Num(*.others)
    )]
    Triangle {
        /// 1-based axis.
        axis: usize,
        /// Its moment.
        value: f64,
        /// The sum of the other two.
        others: f64,
    },
    /// A rotation matrix that is not orthonormal.
    #[error(
        "is not orthonormal: max |R^T R - I| is {defect:.3e}, more than the {ROTATION_TOLERANCE:e} accepted"
    )]
    NotOrthonormal {
        /// `max |R^T R - I|`.
        defect: f64,
    },
    /// An orthonormal matrix with determinant -1.
    #[error("has determinant {det:.6}, not +1: it is a reflection, not a rotation")]
    Reflection {
        /// The determinant.
        det: f64,
    },
    /// The polar decomposition failed.
    #[error("could not be decomposed into a rotation")]
    NotDecomposed,
    /// Too much text.
    #[error("is {chars} characters long, more than the {max} accepted ({why})")]
    TooLong {
        /// Its length, characters.
        chars: usize,
        /// The most accepted.
        max: usize,
        /// Why.
        why: &'static str,
    },
    /// A character a field does not accept.
    #[error("has {found:?} at character {at}; {expected}")]
    BadCharacter {
        /// The character.
        found: char,
        /// 1-based position, characters.
        at: usize,
        /// What the field accepts.
        expected: &'static str,
    },
    /// An empty name.
    #[error("is empty; {expected}")]
    Empty {
        /// What the field accepts.
        expected: &'static str,
    },
    /// Too many entries in a list.
    #[error("has {count} entries, more than the {max} accepted")]
    TooMany {
        /// Entries given.
        count: usize,
        /// The most accepted.
        max: usize,
    },
    /// A step that does not advance the clock.
    #[error(
        "makes an integration step of {} s, too small to advance the clock at t = {} s (t + step == t); give a larger dt",
        Num(*.step), Num(*.duration)
    )]
    StepTooSmall {
        /// The step used, s.
        step: f64,
        /// The run's span, s.
        duration: f64,
    },
    /// A run of more steps than anyone waits for.
    #[error(
        "makes a run of {} integration steps ({} s in steps of {} s), more than the {} accepted; give a larger dt or a shorter duration, or pass --allow-long-run if you mean it",
        Num(*.steps), Num(*.duration), Num(*.step), Num(MAX_STEPS)
    )]
    TooManySteps {
        /// Steps the run would take.
        steps: f64,
        /// Its span, s.
        duration: f64,
        /// The step used, s.
        step: f64,
    },
    /// A world of more body-steps than anyone waits for.
    #[error(
        "makes a run of {} body-steps ({} bodies, {} s in steps of {} s), more than the {} accepted; give a larger dt, a shorter duration or fewer bodies, or pass --allow-long-run if you mean it",
        Num(*.body_steps), .bodies, Num(*.duration), Num(*.step), Num(MAX_STEPS)
    )]
    TooManyBodySteps {
        /// Steps times bodies.
        body_steps: f64,
        /// Vehicles and loads.
        bodies: usize,
        /// The run's span, s.
        duration: f64,
        /// The first vehicle's step, s.
        step: f64,
    },
}
