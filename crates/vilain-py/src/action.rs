//! `vilain.Action`: one plan step, a native immutable record. It is made here, not as a Python
//! dataclass, because a plan reaches Python as one `Action` per distinct step and a tuple of
//! references to them, built in one pass with the GIL held, and a frozen dataclass's
//! construction runs Python code for each one (about 0.5 µs), a large share of what `vilain.plan`
//! adds to a small problem's planning time. It has what a dataclass would give (`name`, `args`,
//! `==`, `hash`, `repr`, pickling, `__match_args__`, weak references) and `copy.replace` (Python
//! 3.13); it is not a dataclass, so `dataclasses.replace` and `dataclasses.asdict` do not reach
//! into it.

use crate::source::type_error;
use pyo3::basic::CompareOp;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

/// One plan step: the action's name and its arguments (object names). `str(a)` is the step as
/// a plan file writes it, `(move d1 peg1 peg2)`.
#[pyclass(module = "vilain._vilain", name = "Action", frozen, weakref)]
pub struct Action {
    name: Py<PyString>,
    args: Py<PyTuple>,
}

impl Action {
    /// A step from the planner's strings.
    pub fn from_step<'py>(py: Python<'py>, name: &str, args: &[String]) -> PyResult<Bound<'py, Action>> {
        let action = Action { name: PyString::new(py, name).unbind(), args: PyTuple::new(py, args)?.unbind() };
        Bound::new(py, action)
    }
}

#[pymethods]
impl Action {
    /// `Action(name, args)`: `args` is any iterable of `str` (kept as a tuple).
    #[new]
    fn new(name: Bound<'_, PyAny>, args: Bound<'_, PyAny>) -> PyResult<Self> {
        let py = name.py();
        if !name.is_instance_of::<PyString>() {
            return Err(type_error("name", "str", &name));
        }
        // A str is an iterable of characters: `Action("move", "d1")` would be two arguments.
        if args.is_instance_of::<PyString>() {
            return Err(type_error("args", "an iterable of str", &args));
        }
        let items: Vec<Bound<'_, PyAny>> =
            args.try_iter().map_err(|_| type_error("args", "an iterable of str", &args))?.collect::<PyResult<_>>()?;
        if let Some((i, a)) = items.iter().enumerate().find(|(_, a)| !a.is_instance_of::<PyString>()) {
            return Err(type_error(&format!("args[{i}]"), "str", a));
        }
        let name = name.cast_into::<PyString>()?;
        Ok(Action { name: name.unbind(), args: PyTuple::new(py, items)?.unbind() })
    }

    #[getter]
    fn name(&self, py: Python<'_>) -> Py<PyString> {
        self.name.clone_ref(py)
    }

    #[getter]
    fn args(&self, py: Python<'_>) -> Py<PyTuple> {
        self.args.clone_ref(py)
    }

    #[classattr]
    fn __match_args__() -> (&'static str, &'static str) {
        ("name", "args")
    }

    /// Joined by Python itself, so that any `str` (lone surrogates included) prints as given.
    fn __str__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let words: Vec<Bound<'py, PyAny>> =
            std::iter::once(self.name.bind(py).as_any().clone()).chain(self.args.bind(py)).collect();
        let body = PyString::new(py, " ").call_method1("join", (words,))?;
        PyString::new(py, "(").add(body)?.add(")")
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("Action(name={}, args={})", self.name.bind(py).repr()?, self.args.bind(py).repr()?))
    }

    fn __richcmp__(&self, other: &Bound<'_, PyAny>, op: CompareOp) -> PyResult<Py<PyAny>> {
        let py = other.py();
        let Ok(other) = other.cast::<Action>() else {
            return Ok(py.NotImplemented());
        };
        let other = other.get();
        let same = || -> PyResult<bool> {
            Ok(self.name.bind(py).as_any().eq(other.name.bind(py))?
                && self.args.bind(py).as_any().eq(other.args.bind(py))?)
        };
        match op {
            CompareOp::Eq => Ok(same()?.into_pyobject(py)?.to_owned().into_any().unbind()),
            CompareOp::Ne => Ok((!same()?).into_pyobject(py)?.to_owned().into_any().unbind()),
            _ => Ok(py.NotImplemented()),
        }
    }

    fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
        (self.name.clone_ref(py), self.args.clone_ref(py)).into_pyobject(py)?.hash()
    }

    /// `copy.replace(action, name=..., args=...)` (Python 3.13): a new Action with those fields.
    #[pyo3(signature = (*, name = None, args = None))]
    fn __replace__(
        &self,
        py: Python<'_>,
        name: Option<Bound<'_, PyAny>>,
        args: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Action::new(
            name.unwrap_or_else(|| self.name.bind(py).clone().into_any()),
            args.unwrap_or_else(|| self.args.bind(py).clone().into_any()),
        )
    }

    /// Pickling and `copy`: rebuilt from `(name, args)`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        (slf.get_type(), (this.name.clone_ref(py), this.args.clone_ref(py))).into_pyobject(py)
    }
}
