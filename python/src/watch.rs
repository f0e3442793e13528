//! Long work with the GIL released: the work runs on a thread of its own
//! while the calling thread, every [`POLL`], takes the GIL back for a
//! moment to run Python's signal handlers (so Ctrl-C raises
//! `KeyboardInterrupt`, and sets the work's stop flag) and to call the
//! progress callback. Other Python threads run meanwhile.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the calling thread looks at signals and reports progress.
pub const POLL: Duration = Duration::from_millis(50);

/// What the work shares with the watching thread.
pub struct Watch {
    /// Set to stop the work (a signal, or the callback raised).
    pub stop: &'static AtomicBool,
    /// Units of work done (samples, frames), for the progress callback.
    pub done: AtomicU64,
}

/// Stop flags not in use. The simulation takes its flag as `&'static`; a
/// call borrows one from here and gives it back, so there are only ever
/// as many as calls have run at once.
static FREE_FLAGS: Mutex<Vec<&'static AtomicBool>> = Mutex::new(Vec::new());

fn take_flag() -> &'static AtomicBool {
    let reused = FREE_FLAGS.lock().ok().and_then(|mut free| free.pop());
    let flag = reused.unwrap_or_else(|| Box::leak(Box::new(AtomicBool::new(false))));
    flag.store(false, Ordering::SeqCst);
    flag
}

fn give_flag(flag: &'static AtomicBool) {
    if let Ok(mut free) = FREE_FLAGS.lock() {
        free.push(flag);
    }
}

/// Run `work` with the GIL released, `total` units long, calling
/// `progress(done, total)` (where given) about every [`POLL`] while the
/// count moves and once at the end. A signal whose handler raises (Ctrl-C:
/// `KeyboardInterrupt`) or a callback that raises stops the work and that
/// exception is raised, once the work has stopped.
pub fn run<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    total: u64,
    work: impl FnOnce(&Watch) -> T + Send,
) -> PyResult<T> {
    let watch = Watch {
        stop: take_flag(),
        done: AtomicU64::new(0),
    };
    let callback: Option<Py<PyAny>> = progress.map(|p| p.clone().unbind());
    let (result, raised) = py.detach(|| {
        let mut raised: Option<PyErr> = None;
        let mut reported = None;
        let mut look = |final_call: bool| {
            Python::attach(|py| {
                if raised.is_none()
                    && let Err(e) = py.check_signals()
                {
                    raised = Some(e);
                }
                let done = watch.done.load(Ordering::Relaxed);
                if let Some(callback) = &callback
                    && raised.is_none()
                    && (final_call || reported != Some(done))
                {
                    reported = Some(done);
                    if let Err(e) = callback.bind(py).call1((done, total)) {
                        raised = Some(e);
                    }
                }
                if raised.is_some() {
                    watch.stop.store(true, Ordering::SeqCst);
                }
            });
        };
        let result = std::thread::scope(|scope| {
            let (finished, wait) = channel::<()>();
            let worker = scope.spawn(|| {
                let result = work(&watch);
                drop(finished);
                result
            });
            while let Err(RecvTimeoutError::Timeout) = wait.recv_timeout(POLL) {
                look(false);
            }
            worker.join()
        });
        if result.is_ok() {
            look(true);
        }
        (result, raised)
    });
    give_flag(watch.stop);
    let result = result.unwrap_or_else(|panic| std::panic::resume_unwind(panic));
    match raised {
        Some(e) => Err(e),
        None => Ok(result),
    }
}
