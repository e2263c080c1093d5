//! Rust panics on their way to Python.
//!
//! A panic in a call (`#[pyfunction]`, `py.detach`) becomes pyo3's `PanicException` by pyo3;
//! one in an async task is a `PanicException` too, made by [`crate::runtime`] from the task's
//! [`panic_message`]. `_panic_for_tests` panics on purpose, at each of these places, for the
//! tests.

use pyo3::prelude::*;
use std::any::Any;

/// The message a panic was raised with (`panic!` gives a `&str` or a `String`).
pub fn panic_message(payload: Box<dyn Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a Rust panic".into())
}

/// Panics, on purpose, where the bindings run Rust code: `"held"` with the GIL held,
/// `"detached"` inside `py.detach` (where the real work runs), `"async"` in a task on the tokio
/// runtime, through [`crate::runtime::awaitable`] as `interpret_async` runs. Nothing in the
/// package calls it.
#[pyfunction]
pub fn _panic_for_tests<'py>(py: Python<'py>, place: &str) -> PyResult<Bound<'py, PyAny>> {
    match place {
        "held" => panic!("a panic with the GIL held"),
        "detached" => {
            py.detach(|| -> PyResult<()> { panic!("a panic without the GIL") }).map(|()| py.None().into_bound(py))
        }
        "async" => crate::runtime::awaitable(py, panic_on_the_runtime(), |py, ()| Ok(py.None())),
        _ => Err(pyo3::exceptions::PyValueError::new_err("place: held, detached or async")),
    }
}

async fn panic_on_the_runtime() {
    panic!("a panic on the tokio runtime")
}
