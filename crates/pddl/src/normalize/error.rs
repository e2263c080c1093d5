//! Why a domain/problem pair cannot be compiled into a ground planning task: names the checker
//! would have rejected, features the planner does not support, costs out of its range, a task
//! too large to ground. Input errors all (the checker reports most of them with locations);
//! the planner never panics on them.

use serde::Serialize;

#[derive(Clone, Debug, PartialEq, thiserror::Error, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum CompileError {
    #[error("undefined predicate `{name}` in {context}")]
    UndefinedPredicate { name: String, context: String },
    #[error("`{name}` takes {expected} argument(s) but {found} are given in {context}")]
    Arity { name: String, expected: usize, found: usize, context: String },
    #[error("object `{name}` in {context} is not declared in :objects or :constants")]
    UndefinedObject { name: String, context: String },
    #[error("undefined type `{name}` in {context}")]
    UndefinedType { name: String, context: String },
    #[error("variable ?{name} in {context} is not a parameter or a quantified variable")]
    UnboundVariable { name: String, context: String },
    #[error("undefined function `{name}` in {context}")]
    UndefinedFunction { name: String, context: String },
    #[error("no value for ({name}) in :init, needed by {context}")]
    MissingFunctionValue { name: String, context: String },
    /// A cost outside `check::costs` (negative, fractional, too large), or an action whose
    /// cost terms add up beyond the maximum.
    #[error("cost {value} in {context} is not supported: {rule}")]
    UnsupportedCost { value: String, context: String, rule: String },
    #[error("unsupported: {0}")]
    Unsupported(String),
    #[error("the task is too large to ground: {0}")]
    TooLarge(String),
}

/// The planner facade's name for [`CompileError`] (`planner::plan` returns it).
pub type PlannerError = CompileError;
