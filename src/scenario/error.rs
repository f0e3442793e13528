//! Errors of reading a scenario, each naming where the bad input was.

use std::fmt;
use std::path::PathBuf;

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
    /// A syntax error, an unknown field, or a value out of range.
    #[error("{origin}: {message}")]
    Invalid {
        /// Where.
        origin: Origin,
        /// What is wrong and what was expected.
        message: String,
    },
}
