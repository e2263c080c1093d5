//! The tokio runtime the bindings run on, and the bridge from its tasks to asyncio.
//!
//! [`awaitable`] hands Python an `asyncio.Future` of the running loop for a Rust future: the
//! future runs as a tokio task (no thread per call, no GIL while it runs); its output is turned
//! into Python objects on a blocking thread and given to the loop with `call_soon_threadsafe`;
//! when the asyncio future is done first (cancelled: `wait_for`, `Task.cancel`), the task is
//! aborted, its LLM requests and retries with it; a panic in it is pyo3's `PanicException`, as
//! a panic in a call is.
//!
//! Why not pyo3-async-runtimes' `future_into_py`: the end of the program. It completes the
//! asyncio future from a tokio thread that may still be inside Python when the program ends, and
//! Python (3.11) ends a thread that takes the GIL during finalization by unwinding it through the
//! Rust frames: a segfault or an abort at exit. It has no shutdown that orders the two
//! (PyO3/pyo3-async-runtimes#40), and a sleep in an `atexit` hook cannot order them either, only
//! narrow the window. Here every entry into Python from a runtime thread holds the read side of
//! [`PYTHON`], and the package's `atexit` hook ([`_settle`], run before finalization begins)
//! takes the write side and closes it: it waits for the threads inside Python to leave, and none
//! enters after it.

use crate::panics::panic_message;
use pyo3::exceptions::PyRuntimeError;
use pyo3::panic::PanicException;
use pyo3::prelude::*;
use std::future::Future;
use std::sync::{OnceLock, PoisonError, RwLock};
use tokio::runtime::Runtime;
use tokio::task::{AbortHandle, JoinError};

/// Whether the runtime's threads may still enter Python: `false` once the program is ending.
static PYTHON: RwLock<bool> = RwLock::new(true);

/// The one multi-threaded runtime of the process, built on first use.
pub fn get() -> PyResult<&'static Runtime> {
    static RUNTIME: OnceLock<Result<Runtime, String>> = OnceLock::new();
    let built = RUNTIME.get_or_init(|| {
        tokio::runtime::Builder::new_multi_thread()
            .enable_all()
            .thread_name("vilain-tokio")
            .build()
            .map_err(|e| e.to_string())
    });
    built.as_ref().map_err(|e| PyRuntimeError::new_err(format!("cannot start the tokio runtime: {e}")))
}

/// `fut` as an `asyncio.Future` of the running event loop (a `RuntimeError` without one, as
/// `asyncio.get_running_loop()` gives); `to_py` turns its output into the future's result, or
/// into the exception it raises.
pub fn awaitable<'py, F, C>(py: Python<'py>, fut: F, to_py: C) -> PyResult<Bound<'py, PyAny>>
where
    F: Future + Send + 'static,
    F::Output: Send + 'static,
    C: FnOnce(Python<'_>, F::Output) -> PyResult<Py<PyAny>> + Send + 'static,
{
    if !*PYTHON.read().unwrap_or_else(PoisonError::into_inner) {
        // Its result could never be delivered: an await on it would wait for ever.
        return Err(PyRuntimeError::new_err("the program is ending: no new async call can start"));
    }
    let event_loop = py.import("asyncio")?.call_method0("get_running_loop")?;
    let future = event_loop.call_method0("create_future")?;
    let rt = get()?;
    let task = rt.spawn(fut);
    future.call_method1("add_done_callback", (Abort(task.abort_handle()),))?;
    let (event_loop, handed) = (event_loop.unbind(), future.clone().unbind());
    rt.spawn(async move {
        let outcome = task.await;
        // Converting takes the GIL: a blocking thread waits for it, not one of the workers.
        tokio::task::spawn_blocking(move || {
            let open = PYTHON.read().unwrap_or_else(PoisonError::into_inner);
            if *open {
                Python::attach(|py| complete(event_loop.bind(py), handed.bind(py), outcome, to_py));
            } else {
                // Python is finalizing or about to: its objects are not to be touched, they go
                // with the process.
                std::mem::forget((event_loop, handed, outcome));
            }
        });
    });
    Ok(future)
}

/// Hands the task's outcome to the loop that owns `future`.
fn complete<T, C>(event_loop: &Bound<'_, PyAny>, future: &Bound<'_, PyAny>, outcome: Result<T, JoinError>, to_py: C)
where
    C: FnOnce(Python<'_>, T) -> PyResult<Py<PyAny>>,
{
    let py = event_loop.py();
    let result = match outcome {
        Ok(value) => to_py(py, value),
        // Aborted because the asyncio future was done (cancelled) first.
        Err(e) if e.is_cancelled() => return,
        Err(e) => Err(PanicException::new_err(panic_message(e.into_panic()))),
    };
    let (ok, value) = match result {
        Ok(value) => (true, value),
        Err(e) => (false, e.into_value(py).into_any()),
    };
    if let Err(e) = event_loop.call_method1("call_soon_threadsafe", (Resolve, future, ok, value)) {
        // A closed loop has nobody left to await the future; anything else is worth a word.
        let closed = event_loop.call_method0("is_closed").and_then(|c| c.is_truthy()).unwrap_or(false);
        if !closed {
            e.write_unraisable(py, Some(future));
        }
    }
}

/// Run on the event loop: sets the future's result or exception, unless it is done already (it
/// was cancelled after the task finished, before this call came round).
#[pyclass(frozen)]
struct Resolve;

#[pymethods]
impl Resolve {
    fn __call__(&self, future: &Bound<'_, PyAny>, ok: bool, value: &Bound<'_, PyAny>) -> PyResult<()> {
        if !future.call_method0("done")?.is_truthy()? {
            future.call_method1(if ok { "set_result" } else { "set_exception" }, (value,))?;
        }
        Ok(())
    }
}

/// The asyncio future's done callback: once it is done, nobody waits for the task any more, so
/// a task still running (the future was cancelled) is aborted; a finished one is left as it is.
#[pyclass(frozen)]
struct Abort(AbortHandle);

#[pymethods]
impl Abort {
    fn __call__(&self, _future: &Bound<'_, PyAny>) {
        self.0.abort();
    }
}

/// `atexit` hook of the `vilain` package: closes [`PYTHON`], after the runtime's threads now
/// inside Python have left it (the GIL is given up while waiting, so that they can). A task still
/// running goes on without Python and its result is dropped: the program is ending.
#[pyfunction]
pub fn _settle(py: Python<'_>) {
    py.detach(|| *PYTHON.write().unwrap_or_else(PoisonError::into_inner) = false);
}
