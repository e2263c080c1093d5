//! # pddl — vilain's PDDL front end, planner and plan validator
//!
//! Reads PDDL domains and problems (as LLMs write them: badly), checks them the way VAL does but
//! with located, named diagnostics, prints them back canonically, plans them in-process and
//! validates plans.
//!
//! Front end, one module each: [`source`] (text, spans, the one offset → line:column map) →
//! [`sexpr`] (nom lexer, iterative s-expression reader, depth-capped) → [`parse`](mod@parse)
//! (grammar, with recovery) → [`ast`] → [`check`] (semantics; [`report`] runs both) →
//! [`diagnostic`] (codes, categories, rendering, JSON). [`print`](mod@print) writes canonical PDDL;
//! [`extract`] pulls a definition out of an LLM's chat answer.
//!
//! Planner, as in Fast Downward and pyperplan: [`normalize`] (ADL → conjunctive schemas) →
//! [`ground`] (relaxed reachability with joins) → [`task`] (facts, operators, `:derived` axioms,
//! packed states) → [`search`] with [`heuristic`]s, composed by name in [`planner`]; [`limits`]
//! (time, work, memory, cancellation) bound grounding and search alike; [`explain`] says why a problem has
//! no plan. One h² mutex computation (`h2`) serves the search's dead-end pruning and [`equiv`]. [`validate`] simulates a plan on the lifted actions, independently of
//! all of the planner.
//!
//! [`equiv`] decides whether two problems describe the same task (objects, initial state, goals
//! satisfied by the same reachable states), by name or up to a renaming of objects.
//!
//! [`pipeline`] holds the source-level entry points and every default the `vilain` program
//! uses ([`plan_sources`], [`validate_sources`], [`PlanOptions`], the `--json` shapes), so that
//! the CLI and the Python bindings only parse arguments and print.
//!
//! May depend on: nom, ariadne, serde, thiserror, strsim. Never: async runtimes, HTTP, Python,
//! anything about images, LLMs or robots — those live in `vilain-core`.
//! Nothing here may panic on any input: every rejection is a [`Diagnostic`] or a typed error.

// Diagnostics are the error type and they are large; they sit on the cold path, and boxing them
// would burden every builder call for no measurable gain.
#![allow(clippy::result_large_err)]

pub mod ast;
pub mod check;
pub mod diagnostic;
pub mod equiv;
pub mod explain;
pub mod extract;
pub mod ground;
mod h2;
pub mod heuristic;
pub mod input;
pub mod limits;
pub mod normalize;
pub mod parse;
pub mod pipeline;
pub mod planner;
pub mod print;
mod render;
pub mod report;
pub mod search;
pub mod sexpr;
pub mod source;
pub mod task;
pub mod validate;

pub use ast::{Definition, Domain, Problem};
pub use check::{CheckOptions, Mode};
pub use diagnostic::{Category, Code, Diagnostic, DiagnosticJson, Severity};
pub use parse::{parse, parse_domain, parse_problem, source_from_bytes, Parsed};
pub use pipeline::{
    plan_sources, validate_sources, PlanJson, PlanOptions, SourcesError, SourcesValidation, ValidationJson,
};
pub use report::{check_read, check_sources, check_sources_with, CheckJson, Report};
pub use source::{LineCol, SourceFile, Span};
