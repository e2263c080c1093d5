//! Failures on their way to Python: a closed set of kinds, each raised as the `vilain.errors`
//! exception of that kind with its structured data (diagnostics, explanation, path, ...).
//!
//! The exception classes are plain Python (`python/vilain/errors.py`), so that their fields are
//! typed and documented where Python users read them; the one bridge is
//! `vilain.errors._from_native(kind, message, data)`, called here with the kind's stable code.

use pyo3::prelude::*;
use serde::Serialize;
use serde_json::{json, Value};

/// What went wrong, by the exception it becomes. `as_str` is the stable code the Python side
/// dispatches on: add kinds, never rename one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// The text does not read as PDDL (or is not text): `ParseError`.
    Parse,
    /// It reads, but does not check: `CheckError`.
    Check,
    /// The planner proved there is no plan: `Unsolvable`.
    Unsolvable,
    /// A time, state or memory limit stopped the planner: `LimitReached`.
    Limit,
    /// The LLM could not be configured, reached, or kept failing: `LlmError`.
    Llm,
    /// A knowledge file (or the examples it names) is unreadable or wrong: `KnowledgeError`.
    Knowledge,
    /// A detections file or list is not a scene: `SceneError`.
    Scene,
    /// A path that cannot be read (missing, a directory, no permission): `FileError`.
    File,
    /// The options cannot run together (an LLM source without an LLM, ...): `ConfigError`, a
    /// `ValueError`.
    Config,
    /// The instruction and scene make no problem (the grammar refuses the instruction, no
    /// source gives an initial state): `InstructionError`.
    Instruction,
}

impl Kind {
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Parse => "parse",
            Kind::Check => "check",
            Kind::Unsolvable => "unsolvable",
            Kind::Limit => "limit",
            Kind::Llm => "llm",
            Kind::Knowledge => "knowledge",
            Kind::Scene => "scene",
            Kind::File => "file",
            Kind::Config => "config",
            Kind::Instruction => "instruction",
        }
    }
}

/// A failure computed without the GIL, raised once it is held again.
#[derive(Debug)]
pub struct Fail {
    pub kind: Kind,
    /// `str(e)`: the rendered, located message.
    pub message: String,
    /// The exception's fields, by name.
    pub data: Value,
}

impl Fail {
    pub fn new(kind: Kind, message: impl Into<String>, data: Value) -> Self {
        Fail { kind, message: message.into(), data }
    }

    /// A `ParseError` or `CheckError` from diagnostics: the message renders the errors.
    pub fn diagnostics(kind: Kind, diagnostics: &[pddl::Diagnostic]) -> Self {
        let errors: Vec<String> =
            diagnostics.iter().filter(|d| d.is_error()).map(|d| d.render(false).trim_end().to_string()).collect();
        let message = if errors.is_empty() { "the input has errors".to_string() } else { errors.join("\n") };
        Fail::new(kind, message, json!({ "diagnostics": diagnostics_json(diagnostics) }))
    }

    /// A `ParseError` when an error is of the input or syntax category, else a `CheckError`:
    /// the stage that rejected the input, as the core classifies its codes.
    pub fn rejected(diagnostics: &[pddl::Diagnostic]) -> Self {
        Fail::diagnostics(stage(diagnostics), diagnostics)
    }

    /// A path that could not be read.
    pub fn file(path: &std::path::Path, what: &str, e: &std::io::Error) -> Self {
        let path = path.display().to_string();
        Fail::new(
            Kind::File,
            format!("cannot read {what} file `{path}`: {e}"),
            json!({ "path": path, "errno": e.raw_os_error() }),
        )
    }

    pub fn into_py(self, py: Python<'_>) -> PyErr {
        let made = (|| -> PyResult<PyErr> {
            let data = pythonize::pythonize(py, &self.data)?;
            let exc = py.import("vilain.errors")?.getattr("_from_native")?.call1((
                self.kind.as_str(),
                self.message.as_str(),
                data,
            ))?;
            Ok(PyErr::from_value(exc))
        })();
        // Only a broken installation (vilain.errors missing) gets here; say what was meant.
        made.unwrap_or_else(|e| e)
    }
}

/// `Kind::Parse` if any error is of the input or syntax category, or a plan file's syntax (the
/// text does not read), else `Kind::Check`.
pub fn stage(diagnostics: &[pddl::Diagnostic]) -> Kind {
    let unread = diagnostics.iter().filter(|d| d.is_error()).any(|d| {
        matches!(d.code.category(), pddl::Category::Input | pddl::Category::Syntax) || d.code == pddl::Code::PlanSyntax
    });
    if unread {
        Kind::Parse
    } else {
        Kind::Check
    }
}

/// A diagnostic as the Python `vilain.Diagnostic` is built from: its JSON fields and the
/// rustc-style text (rendered here, where the source is at hand).
#[derive(Serialize)]
pub struct DiagnosticOut {
    #[serde(flatten)]
    pub json: pddl::DiagnosticJson,
    pub rendered: String,
}

pub fn diagnostic_out(d: &pddl::Diagnostic) -> DiagnosticOut {
    DiagnosticOut { json: d.to_json(), rendered: d.render(false) }
}

pub fn diagnostics_json(diagnostics: &[pddl::Diagnostic]) -> Value {
    serde_json::to_value(diagnostics.iter().map(diagnostic_out).collect::<Vec<_>>()).unwrap_or(Value::Null)
}

/// Results carry `Fail`; this raises it under the GIL.
pub trait IntoPyResult<T> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPyResult<T> for Result<T, Fail> {
    fn or_raise(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|f| f.into_py(py))
    }
}
