//! PDDL inputs as Python passes them: `str` is PDDL text, an `os.PathLike` is a file, and a
//! parsed `vilain.Domain` / `vilain.Problem` is its source. Anything else is a `TypeError` that
//! names the parameter. Files are read after the GIL is released.

use crate::errors::{Fail, Kind};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString};
use serde_json::json;
use std::path::PathBuf;

pub enum Input {
    Text(String),
    /// A `str` that is not UTF-8 (lone surrogates), as the bytes `surrogatepass` gives.
    NotUtf8(Vec<u8>),
    Path(PathBuf),
    Source(pddl::SourceFile),
}

/// `str` → text, `os.PathLike` → path; `None` for anything else (the caller tries its own types,
/// then calls [`type_error`]).
pub fn text_or_path(obj: &Bound<'_, PyAny>) -> PyResult<Option<Input>> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Some(match s.to_cow() {
            Ok(t) => Input::Text(t.into_owned()),
            // Its bytes get the located `invalid-utf8` diagnostic a file with them gets.
            Err(_) => {
                let b = s.call_method1("encode", ("utf-8", "surrogatepass"))?;
                Input::NotUtf8(b.cast::<PyBytes>()?.as_bytes().to_vec())
            }
        }));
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
        Input::NotUtf8(b) => pddl::source_from_bytes(text_name, &b).map_err(|d| Fail::diagnostics(Kind::Parse, &[d])),
        Input::Source(f) => Ok(f),
        Input::Path(p) => {
            let bytes = pddl::input::read_bytes(&p).map_err(|e| Fail::file(&p, what, &e))?;
            pddl::source_from_bytes(&p.display().to_string(), &bytes).map_err(|d| {
                let mut f = Fail::diagnostics(Kind::Parse, std::slice::from_ref(&d));
                f.data["path"] = json!(p.display().to_string());
                f
            })
        }
    }
}
