//! Heavy work (checks, tree builds, renders) without the GIL, stoppable
//! by Ctrl-C, and never a panic into Python.
//!
//! In: a closure that does the work and may call [`Cancel::check`] from
//! its progress callbacks (every row on the CPU, every tile on the GPU,
//! every level of a tree build). Out: its result, `KeyboardInterrupt`
//! when a signal handler raised it meanwhile, or [`InternalError`] for a
//! panic, worded as the commands' exit code 3.
//!
//! What holds: the work runs on a thread of its own while the calling
//! thread, the GIL released, waits for it and every [`SIGNAL_POLL`] runs
//! Python's signal handlers (only the main thread has any). Once one
//! raises, the flag is set: a CPU render that holds it ([`Cancel::flag`],
//! `Engine::set_stop`) casts no further row, and the next
//! [`Cancel::check`] unwinds the work, with a payload of its own and
//! without the panic hook, so nothing is printed. The engine's progress
//! callbacks run between rows, tiles and tree levels, so the unwind leaves
//! nothing half made. A progress callback comes after its row: the flag,
//! not the unwind, is what stops rayon's rows that have not started.

use std::any::Any;
use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

use crate::InternalError;

/// How often a waiting call runs Python's signal handlers.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Whether the work should stop; see the module doc.
#[derive(Default)]
pub struct Cancel(Arc<AtomicBool>);

/// The payload a cancelled work unwinds with.
struct Interrupted;

impl Cancel {
    /// The flag, set when a signal handler raised.
    pub fn flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.0)
    }

    /// Unwinds the work when a signal handler raised: call it only where
    /// stopping leaves everything whole (between rows, tiles, levels).
    pub fn check(&self) {
        if self.0.load(Ordering::Relaxed) {
            panic::resume_unwind(Box::new(Interrupted));
        }
    }
}

/// Runs `work` without the GIL; see the module doc.
pub fn run<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Cancel) -> PyResult<T> + Send,
) -> PyResult<T> {
    let cancel = Cancel::default();
    py.detach(|| {
        std::thread::scope(|scope| {
            let (done, outcome) = mpsc::channel();
            let cancel = &cancel;
            std::thread::Builder::new()
                .name("imp4".into())
                .spawn_scoped(scope, move || {
                    let result = panic::catch_unwind(AssertUnwindSafe(|| work(cancel)));
                    // The caller waits for this: it cannot have gone.
                    let _ = done.send(result);
                })
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
            let mut interrupt: Option<PyErr> = None;
            loop {
                match outcome.recv_timeout(SIGNAL_POLL) {
                    Ok(result) => return finish(result, interrupt),
                    Err(RecvTimeoutError::Timeout) if interrupt.is_none() => {
                        if let Err(raised) = Python::attach(|py| py.check_signals()) {
                            cancel.0.store(true, Ordering::Relaxed);
                            interrupt = Some(raised);
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                    Err(RecvTimeoutError::Disconnected) => {
                        return Err(internal("the worker thread ended without a result"))
                    }
                }
            }
        })
    })
}

/// The work's result: the signal handler's exception if one raised (the
/// work may have finished first), else what the work returned, or its
/// panic as an internal error.
fn finish<T>(
    result: Result<PyResult<T>, Box<dyn Any + Send>>,
    interrupt: Option<PyErr>,
) -> PyResult<T> {
    if let Some(raised) = interrupt {
        return Err(raised);
    }
    match result {
        Ok(result) => result,
        Err(panic) => Err(internal(&panic_message(panic.as_ref()))),
    }
}

/// A panic's message, as its payload has it.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(text) = payload.downcast_ref::<&str>() {
        text.to_string()
    } else if let Some(text) = payload.downcast_ref::<String>() {
        text.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// An [`InternalError`] with the line of exit code 3.
pub fn internal(message: &str) -> PyErr {
    InternalError::new_err(imp4::cli::internal_error(message))
}
