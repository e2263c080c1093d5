//! One call from source text to verdict: parse, check, collect.

use crate::ast::{Domain, Problem};
use crate::check::{self, Mode};
use crate::diagnostic::{has_errors, Diagnostic};
use crate::parse::{parse_domain, parse_problem, Parsed};
use crate::source::SourceFile;

/// Everything known about a domain (and optionally a problem) after parsing and checking.
#[derive(Debug)]
pub struct Report {
    pub domain: Option<Domain>,
    pub problem: Option<Problem>,
    /// Parse diagnostics first, then the checker's; domain before problem.
    pub diagnostics: Vec<Diagnostic>,
}

impl Report {
    /// No errors. Under [`Mode::ValCompat`] every diagnostic is an error, so this is VAL's verdict.
    pub fn ok(&self) -> bool {
        !has_errors(&self.diagnostics)
    }
}

/// Parses and checks a domain and, if given, a problem against it.
pub fn check_sources(domain: &SourceFile, problem: Option<&SourceFile>, mode: Mode) -> Report {
    let pd = parse_domain(domain);
    let mut diagnostics = pd.diagnostics;
    let pp = problem.map(|pf| (pf, parse_problem(pf)));
    let (domain_checks, problem_checks) = match (&pd.value, &pp) {
        (Some(d), Some((pf, Parsed { value: Some(p), .. }))) => check::check_domain_and_problem(d, domain, p, pf, mode),
        (Some(d), _) => (check::check_domain(d, domain, mode), Vec::new()),
        (None, _) => (Vec::new(), Vec::new()),
    };
    diagnostics.extend(domain_checks);
    let mut prob = None;
    if let Some((_, pp)) = pp {
        diagnostics.extend(pp.diagnostics);
        diagnostics.extend(problem_checks);
        prob = pp.value;
    }
    if mode == Mode::ValCompat {
        diagnostics.retain(|d| !check::val_ignores(d));
        // R_syntax counts any output of VAL, warnings too, as a rejection.
        for d in &mut diagnostics {
            d.severity = crate::diagnostic::Severity::Error;
        }
    }
    Report { domain: pd.value, problem: prob, diagnostics }
}
