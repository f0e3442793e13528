//! Diagnostics on stderr that never panic: `eprintln!` panics when stderr
//! is a closed pipe or a full disk, and a progress line or a summary must
//! not end a run that is writing its files. A diagnostic that cannot be
//! written is dropped.

use std::io::Write;

/// Write `args` to stderr, ignoring any error.
pub fn write(args: std::fmt::Arguments<'_>) {
    let mut stderr = std::io::stderr().lock();
    let _ = stderr.write_fmt(args);
}

/// `eprintln!` that never panics (see [`crate::diag`]).
#[macro_export]
macro_rules! note {
    () => {
        $crate::diag::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::diag::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!` that never panics (see [`crate::diag`]).
#[macro_export]
macro_rules! note_inline {
    ($($arg:tt)*) => {
        $crate::diag::write(format_args!($($arg)*))
    };
}
