//! Rust panics on their way to Python. A panic in a call (`#[pyfunction]`, `py.detach`) already
//! becomes pyo3's `PanicException`; one in an async task is caught here, by [`caught`], so that
//! it reaches Python the same way (pyo3-async-runtimes alone makes it a `RustPanic` with no
//! message). Known defect: after a panic on a tokio thread, the interpreter's exit can still
//! crash, in 2-4 runs of 40 here, with or without this catch (a `catch_unwind` inside the awaited
//! task instead made it 12 in 60; async calls that return or raise: 0 in 40). A symbolized
//! backtrace shows where: pyo3-async-runtimes completes the asyncio future from a tokio blocking
//! thread (`set_result` → `call_soon_threadsafe`, GIL held); the event loop resumes, the program
//! ends and Python finalizes while that thread is still inside the call, and a thread that takes
//! the GIL during finalization is ended by Python (`PyThread_exit_thread`, 3.11), unwinding
//! through Rust frames that free Python objects. pyo3-async-runtimes has no shutdown to order the
//! two (PyO3/pyo3-async-runtimes#40). `_panic_for_tests` panics on purpose, for the tests.

use pyo3::panic::PanicException;
use pyo3::prelude::*;
use std::future::Future;

/// Runs `fut` as its own task on the tokio runtime and waits for it: a panic in it is a
/// `PanicException` with the panic's message.
pub async fn caught<F>(fut: F) -> PyResult<F::Output>
where
    F: Future + Send + 'static,
    F::Output: Send + 'static,
{
    tokio::spawn(fut).await.map_err(|e| {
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

/// Panics, on purpose, where the bindings run Rust code: `"held"` with the GIL held,
/// `"detached"` inside `py.detach` (where the real work runs), `"async"` in a task on the tokio
/// runtime, through [`caught`] as `interpret_async` runs. Nothing in the package calls it.
#[pyfunction]
pub fn _panic_for_tests<'py>(py: Python<'py>, place: &str) -> PyResult<Bound<'py, PyAny>> {
    match place {
        "held" => panic!("a panic with the GIL held"),
        "detached" => {
            py.detach(|| -> PyResult<()> { panic!("a panic without the GIL") }).map(|()| py.None().into_bound(py))
        }
        "async" => pyo3_async_runtimes::tokio::future_into_py(py, async { caught(panic_on_the_runtime()).await }),
        _ => Err(pyo3::exceptions::PyValueError::new_err("place: held, detached or async")),
    }
}

async fn panic_on_the_runtime() {
    panic!("a panic on the tokio runtime")
}
