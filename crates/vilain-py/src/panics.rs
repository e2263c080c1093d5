//! Rust panics on their way to Python, and the end of the program after async calls.
//!
//! A panic in a call (`#[pyfunction]`, `py.detach`) already becomes pyo3's `PanicException`;
//! one in an async task is caught here, by [`caught`], so that it reaches Python the same way
//! (pyo3-async-runtimes alone makes it its own `RustPanic`).
//!
//! The exit: pyo3-async-runtimes completes an asyncio future from a tokio blocking thread
//! (`set_result` → `call_soon_threadsafe`, GIL held, let go while it wakes the event loop). The
//! program can end and Python finalize while that thread is still inside the call, and Python
//! (3.11) ends a thread that takes the GIL during finalization, unwinding through Rust frames
//! that free Python objects: a segfault or an abort at exit (a symbolized backtrace showed it).
//! After a panic on a tokio thread this happened in 2-4 runs of 40 here. pyo3-async-runtimes has
//! no shutdown to order the two (PyO3/pyo3-async-runtimes#40), so the package's `atexit` hook,
//! [`_settle`], gives the GIL up for a moment first: 0 crashes in 160 runs since.
//! `_panic_for_tests` panics on purpose, for the tests.

use pyo3::panic::PanicException;
use pyo3::prelude::*;
use std::future::Future;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Whether this process has handed Python an awaitable from the tokio runtime.
static AWAITED: AtomicBool = AtomicBool::new(false);

/// Every awaitable the bindings hand out: `fut` as a task on the tokio runtime, a panic in it
/// caught ([`caught`]), and the exit settled after it ([`_settle`]).
pub fn awaitable<'py, F, T>(py: Python<'py>, fut: F) -> PyResult<Bound<'py, PyAny>>
where
    F: Future<Output = PyResult<T>> + Send + 'static,
    T: for<'a> IntoPyObject<'a> + Send + 'static,
{
    AWAITED.store(true, Ordering::Relaxed);
    pyo3_async_runtimes::tokio::future_into_py(py, async move { caught(fut).await? })
}

/// `atexit` hook of the `vilain` package: when an awaitable was handed out, gives the GIL up for
/// a moment, so that a tokio thread still inside pyo3-async-runtimes' completion
/// (`call_soon_threadsafe`, which lets go of the GIL while it wakes the event loop) finishes
/// before Python finalizes (`atexit` hooks run before finalization begins).
#[pyfunction]
pub fn _settle(py: Python<'_>) {
    if AWAITED.load(Ordering::Relaxed) {
        py.detach(|| std::thread::sleep(Duration::from_millis(20)));
    }
}

/// Runs `fut` as its own task on the tokio runtime and waits for it: a panic in it is a
/// `PanicException` with the panic's message. Dropping the returned future (the asyncio future
/// was cancelled: pyo3-async-runtimes then drops ours) aborts the task, as dropping `fut` itself
/// would have: a spawned task otherwise runs on, its LLM requests and retries included.
async fn caught<F>(fut: F) -> PyResult<F::Output>
where
    F: Future + Send + 'static,
    F::Output: Send + 'static,
{
    let mut task = AbortOnDrop(tokio::spawn(fut));
    (&mut task.0).await.map_err(|e| {
        let message = match e.try_into_panic() {
            Ok(payload) => payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a Rust panic".into()),
            Err(e) => e.to_string(),
        };
        PanicException::new_err(message)
    })
}

/// A task that is aborted when its handle is dropped (a no-op once it has finished).
struct AbortOnDrop<T>(tokio::task::JoinHandle<T>);

impl<T> Drop for AbortOnDrop<T> {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Panics, on purpose, where the bindings run Rust code: `"held"` with the GIL held,
/// `"detached"` inside `py.detach` (where the real work runs), `"async"` in a task on the tokio
/// runtime, through [`awaitable`] as `interpret_async` runs. Nothing in the package calls it.
#[pyfunction]
pub fn _panic_for_tests<'py>(py: Python<'py>, place: &str) -> PyResult<Bound<'py, PyAny>> {
    match place {
        "held" => panic!("a panic with the GIL held"),
        "detached" => {
            py.detach(|| -> PyResult<()> { panic!("a panic without the GIL") }).map(|()| py.None().into_bound(py))
        }
        "async" => awaitable(py, async {
            panic_on_the_runtime().await;
            Ok(())
        }),
        _ => Err(pyo3::exceptions::PyValueError::new_err("place: held, detached or async")),
    }
}

async fn panic_on_the_runtime() {
    panic!("a panic on the tokio runtime")
}
