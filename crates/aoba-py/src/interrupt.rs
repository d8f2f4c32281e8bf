//! Long Rust work that Ctrl-C can stop: run with the GIL released on a worker
//! thread while the calling thread looks for a signal every [`SIGNAL_POLL`],
//! sets the work's stop flag on one and raises it (`KeyboardInterrupt`) once
//! the work has stopped.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError};
use std::time::Duration;

/// How often the calling thread looks for a signal (Ctrl-C) while work goes on.
pub(crate) const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Run `job` on a worker thread with the GIL released. Meanwhile this thread
/// looks for a signal every [`SIGNAL_POLL`]; on one (Ctrl-C) it sets `stop`
/// (which `job` is to watch), waits for `job` to return, and gives back the
/// signal's exception instead of `job`'s value.
pub(crate) fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    job: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let (tx, mut rx) = channel();
    let mut signal: Option<PyErr> = None;
    let out = std::thread::scope(|scope| {
        scope.spawn(move || {
            let _ = tx.send(job());
        });
        loop {
            let (back, got) = py.detach(move || {
                let got = rx.recv_timeout(SIGNAL_POLL);
                (rx, got)
            });
            rx = back;
            match got {
                Ok(out) => return Ok(out),
                Err(RecvTimeoutError::Timeout) => {
                    if signal.is_none() {
                        if let Err(e) = py.check_signals() {
                            stop.store(true, Ordering::Relaxed);
                            signal = Some(e);
                        }
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(pyo3::exceptions::PyRuntimeError::new_err(
                        "the worker thread stopped early",
                    ))
                }
            }
        }
    });
    match signal {
        Some(e) => Err(e),
        None => out,
    }
}
