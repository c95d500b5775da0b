//! Ctrl-C in long calls, and the numpy C API loaded before any call can need it.
//!
//! Python runs its signal handlers (the SIGINT one raises `KeyboardInterrupt`) only on the main
//! thread and only while that thread holds the GIL, so an analysis that runs with the GIL
//! released would see Ctrl-C only after it ended. [`detach`] instead runs the work on a helper
//! thread under a [`Cancel`] token while the calling thread waits with the GIL released, waking
//! every [`POLL`] to run the handlers (`Python::check_signals`) with the GIL re-acquired. A
//! handler that raises cancels the token; the work stops at its next checkpoint (between sweep
//! points, flutter conditions, blocks of time steps: [`flexwing::cancel`]) and the handler's
//! exception is raised, with whatever the work had finished ([`run`]: the sweep's points).

use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use flexwing::cancel::Cancel;
use pyo3::prelude::*;

/// How often the waiting thread runs Python's signal handlers: the latency of Ctrl-C, on top of
/// the time the work takes to reach its next checkpoint.
const POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a helper thread with the GIL released and a [`Cancel`] token current there.
/// Ok: what it returned. Err: a signal handler raised (Ctrl-C's `KeyboardInterrupt`): its
/// exception and what `work` returned once it saw the cancelled token (a partial result, or
/// [`flexwing::Error::Interrupted`]). A panic of `work` is resumed on this thread.
pub fn run<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> Result<T, (PyErr, T)> {
    let token = Cancel::new();
    std::thread::scope(|s| {
        let (tx, mut rx) = mpsc::channel();
        let worker_token = token.clone();
        let handle = s.spawn(move || {
            // The receiver is gone only when this thread is unwinding already.
            let _ = tx.send(worker_token.scope(work));
        });
        let interrupted = loop {
            // The receiver travels into the GIL-free wait and back (it is not Sync).
            let (back, got) = py.detach(move || {
                let got = rx.recv_timeout(POLL);
                (rx, got)
            });
            rx = back;
            match got {
                Ok(v) => return Ok(v),
                Err(RecvTimeoutError::Disconnected) => break None,
                Err(RecvTimeoutError::Timeout) => {}
            }
            if let Err(e) = py.check_signals() {
                token.cancel();
                break Some(e);
            }
        };
        let value = match py.detach(move || rx.recv()) {
            Ok(v) => v,
            Err(_) => match handle.join() {
                Err(panic) => std::panic::resume_unwind(panic),
                Ok(()) => unreachable!("the worker sends its result before it ends"),
            },
        };
        match interrupted {
            None => Ok(value),
            Some(e) => Err((e, value)),
        }
    })
}

/// `py.detach(work)` that Ctrl-C stops: the library's error as its Python exception, or the
/// exception a signal handler raised.
pub fn detach<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, flexwing::Error> + Send,
) -> PyResult<T> {
    match run(py, work) {
        Ok(r) => r.map_err(crate::py_err),
        Err((e, _)) => Err(e),
    }
}

/// `SweepPlan.rows`: the CSV rows of `points` ([`flexwing::sweep::run_points`] of `row`, which
/// fails only when interrupted). On Ctrl-C the exception raised carries the rows of the points
/// that finished, whole, as its `_flexwing_rows` attribute (`flexwing.sweep` makes them a
/// DataFrame).
pub fn sweep_rows(
    py: Python<'_>,
    points: &[usize],
    jobs: usize,
    row: impl Fn(usize) -> Result<Vec<String>, flexwing::Error> + Sync,
) -> PyResult<Vec<Vec<String>>> {
    type Rows = Result<Vec<Vec<String>>, flexwing::Error>;
    let rows = |c: flexwing::sweep::Completed<Vec<String>>| -> Rows {
        c.done.into_iter().map(|(_, r)| r).collect()
    };
    let (e, done) = match run(py, || flexwing::sweep::run_points(points, jobs, &row)) {
        Ok(Ok(c)) if !c.interrupted => return rows(c).map_err(crate::py_err),
        Ok(Ok(c)) => (
            pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"),
            rows(c),
        ),
        Ok(Err(e)) => return Err(crate::py_err(e)),
        Err((e, c)) => (e, c.and_then(rows)),
    };
    if let Ok(done) = done {
        e.value(py).setattr("_flexwing_rows", done)?;
    }
    Err(e)
}

/// Loads numpy and its C API (the array API capsule) now, at import. Loaded lazily by the first
/// call that returns an array, the import runs Python code after the analysis, where a pending
/// Ctrl-C makes it fail, and the numpy crate panics on that failure.
pub fn load_numpy(py: Python<'_>) -> PyResult<()> {
    py.import("numpy")?;
    numpy::PyArray1::<f64>::zeros(py, 1, false);
    Ok(())
}
