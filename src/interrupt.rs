//! Ctrl-C (SIGINT), SIGTERM and SIGHUP as a flag the run loop polls, so that
//! a stopped run finishes what it has written instead of dying mid-file.
//! The flag lives in the base layer ([`crate::stop`]), so that the readers
//! below the run can give up an open that blocks (a FIFO) once it is set.

use std::sync::atomic::{AtomicBool, Ordering};

/// Route the stop signals to the flag. Safe to call more than once: only
/// the first call installs the handler.
pub fn install() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // Where a handler cannot be installed the signals keep their
        // default action (the process ends), which is no worse than before.
        let _ = ctrlc::set_handler(|| crate::stop::flag().store(true, Ordering::SeqCst));
    });
}

/// The flag itself, for loops that poll it where a function call per
/// look would cost (the simulation's steps).
pub fn flag() -> &'static AtomicBool {
    crate::stop::flag()
}

/// True once a stop signal has arrived.
pub fn requested() -> bool {
    crate::stop::requested()
}

/// Exit code of a run stopped by a signal (128 + SIGINT).
pub const EXIT_CODE: u8 = 130;
