//! # pddl — vilain's PDDL front end
//!
//! Reads PDDL domains and problems (as LLMs write them: badly), checks them the way VAL does but
//! with located, named diagnostics, and prints them back canonically.
//!
//! Pipeline, one module each: [`source`] (text, spans, the one offset → line:column map) →
//! [`sexpr`] (nom lexer, iterative s-expression reader, depth-capped) → [`parse`](mod@parse) (grammar,
//! with recovery) → [`ast`] → [`check`] (semantics) → [`diagnostic`] (codes, rendering, JSON).
//! [`print`](mod@print) writes canonical PDDL; [`extract`] pulls a problem out of an LLM's chat answer.
//!
//! May depend on: nom, ariadne, serde, thiserror, strsim. Never: async runtimes, HTTP, Python,
//! anything about images, LLMs or robots — those live in `vilain-core`.
//! Nothing here may panic on any input: every rejection is a [`Diagnostic`].

// Diagnostics are the error type and they are large; they sit on the cold path, and boxing them
// would burden every builder call for no measurable gain.
#![allow(clippy::result_large_err)]

pub mod ast;
pub mod check;
pub mod diagnostic;
pub mod extract;
pub mod parse;
pub mod print;
mod render;
pub mod report;
pub mod sexpr;
pub mod source;

pub use ast::{Definition, Domain, Problem};
pub use diagnostic::{Code, Diagnostic, DiagnosticJson, Severity};
pub use parse::{parse, parse_domain, parse_problem, source_from_bytes, Parsed};
pub use source::{LineCol, SourceFile, Span};
pub use check::Mode;
pub use report::{check_sources, Report};
pub mod validate;
pub mod normalize;
pub mod ground;
pub mod task;
pub mod search;
pub mod heuristic;
pub mod explain;
pub mod planner;
