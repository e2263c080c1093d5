//! The wheel's `vilain` command: the Rust CLI itself (`vilain_cli::run_code`), not a copy.

use pyo3::prelude::*;
use std::ffi::OsString;
use std::io::Write;

/// Runs the `vilain` program on `argv` (the program name first) with the GIL released and
/// returns its exit status. Python's own `sys.stdout` should be flushed before: both write to
/// the same file descriptors.
#[pyfunction]
pub fn run_cli(py: Python<'_>, #[pyo3(from_py_with = crate::args::argv)] argv: Vec<OsString>) -> u8 {
    py.detach(move || {
        let code = vilain_cli::run_code(argv);
        // Rust's stdout is line-buffered and the host process, not Rust, exits.
        let _ = std::io::stdout().flush();
        let _ = std::io::stderr().flush();
        code
    })
}
