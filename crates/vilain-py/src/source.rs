//! PDDL inputs as Python passes them: `str` is PDDL text, an `os.PathLike` is a file, and a
//! parsed `vilain.Domain` / `vilain.Problem` is its source. Anything else is a `TypeError` that
//! names the parameter. Files are read after the GIL is released.

use crate::errors::{Fail, Kind};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyString;
use serde_json::json;
use std::path::PathBuf;

pub enum Input {
    Text(String),
    Path(PathBuf),
    Source(pddl::SourceFile),
}

/// `str` → text, `os.PathLike` → path; `None` for anything else (the caller tries its own types,
/// then calls [`type_error`]).
pub fn text_or_path(obj: &Bound<'_, PyAny>) -> PyResult<Option<Input>> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Some(Input::Text(s.to_cow()?.into_owned())));
    }
    if obj.hasattr("__fspath__")? {
        let p: PathBuf = obj.extract()?;
        return Ok(Some(Input::Path(p)));
    }
    Ok(None)
}

pub fn type_error(param: &str, expected: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    let got = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    PyTypeError::new_err(format!("{param}: expected {expected}, got {got}"))
}

/// The input as a source file; `text_name` names text given inline (it shows in diagnostics).
pub fn load(input: Input, what: &str, text_name: &str) -> Result<pddl::SourceFile, Fail> {
    match input {
        Input::Text(s) => Ok(pddl::SourceFile::new(text_name, s)),
        Input::Source(f) => Ok(f),
        Input::Path(p) => {
            let bytes = std::fs::read(&p).map_err(|e| Fail::file(&p, what, &e))?;
            pddl::source_from_bytes(&p.display().to_string(), &bytes).map_err(|d| {
                let mut f = Fail::diagnostics(Kind::Parse, std::slice::from_ref(&d));
                f.data["path"] = json!(p.display().to_string());
                f
            })
        }
    }
}
