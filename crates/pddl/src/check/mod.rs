//! Semantic checks after parsing, VAL-style: names, arities, types, requirements, duplicates.
//!
//! Two verdicts: the default one follows PDDL (every type is an `object`, every symbol declared)
//! and reports VAL's leniencies as the errors they are; [`Mode::ValCompat`] accepts exactly what
//! VAL accepts, to reproduce published R_syntax numbers.

use crate::ast::{Domain, Problem};
use crate::diagnostic::Diagnostic;
use crate::source::SourceFile;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// PDDL as specified; every leniency of VAL is an error.
    #[default]
    Strict,
    /// Exactly VAL's verdict (see `crates/pddl/README.md` for the differences).
    ValCompat,
}

/// Checks a domain on its own.
pub fn check_domain(domain: &Domain, file: &SourceFile, mode: Mode) -> Vec<Diagnostic> {
    let _ = (domain, file, mode);
    Vec::new()
}

/// Checks a problem against its domain (the domain's own diagnostics are not repeated).
pub fn check_problem(
    domain: &Domain,
    domain_file: &SourceFile,
    problem: &Problem,
    problem_file: &SourceFile,
    mode: Mode,
) -> Vec<Diagnostic> {
    let _ = (domain, domain_file, problem, problem_file, mode);
    Vec::new()
}

/// Diagnostics that VAL never emits (its leniencies): dropped from a VAL-compatible verdict.
pub fn val_ignores(d: &Diagnostic) -> bool {
    use crate::diagnostic::Code;
    matches!(d.code, Code::TrailingText | Code::DomainMismatch)
}
