//! One call from source text to verdict: parse, check, collect.

use crate::ast::{Domain, Problem};
use crate::check::{self, val::Origin, CheckOptions, Mode};
use crate::diagnostic::{has_errors, Diagnostic, DiagnosticJson, Severity};
use crate::parse::{parse_domain, parse_problem, Parsed};
use crate::source::SourceFile;
use serde::Serialize;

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

    /// The shape of `vilain check --json` (see [`CheckJson`]).
    pub fn to_json(&self) -> CheckJson {
        CheckJson::new(&self.diagnostics)
    }
}

/// Parses and checks a domain and, if given, a problem against it (planner-tolerated
/// deviations as warnings; see [`check_sources_with`] for `--strict`).
pub fn check_sources(domain: &SourceFile, problem: Option<&SourceFile>, mode: Mode) -> Report {
    check_sources_with(domain, problem, mode.into())
}

/// [`check_sources`] with every option.
pub fn check_sources_with(domain: &SourceFile, problem: Option<&SourceFile>, opts: CheckOptions) -> Report {
    let mode = opts.mode;
    let pd = parse_domain(domain);
    let mut tagged: Vec<(Origin, Diagnostic)> = tag(Origin::DomainParse, pd.diagnostics).collect();
    let pp = problem.map(|pf| (pf, parse_problem(pf)));
    let (domain_checks, problem_checks) = match (&pd.value, &pp) {
        (Some(d), Some((pf, Parsed { value: Some(p), .. }))) => check::check_domain_and_problem(d, domain, p, pf, mode),
        (Some(d), _) => (check::check_domain(d, domain, mode), Vec::new()),
        (None, _) => (Vec::new(), Vec::new()),
    };
    tagged.extend(tag(Origin::DomainCheck, domain_checks));
    let mut prob = None;
    if let Some((_, pp)) = pp {
        tagged.extend(tag(Origin::ProblemParse, pp.diagnostics));
        tagged.extend(tag(Origin::ProblemCheck, problem_checks));
        prob = pp.value;
    }
    let diagnostics = match mode {
        // What VAL rejects for, as errors: under this mode `ok()` is VAL's verdict.
        Mode::ValCompat => tagged
            .into_iter()
            .filter(|(origin, d)| check::val::rejects(d, *origin, pd.value.as_ref()))
            .map(|(_, mut d)| {
                d.severity = Severity::Error;
                d
            })
            .collect(),
        Mode::Strict => tagged
            .into_iter()
            .map(|(_, mut d)| {
                if opts.strict && d.code.is_tolerated() {
                    d.severity = Severity::Error;
                }
                d
            })
            .collect(),
    };
    Report { domain: pd.value, problem: prob, diagnostics }
}

/// [`check_sources`] on files as [`crate::source_from_bytes`] read them: a file that is not
/// text (invalid UTF-8, too large) cannot be checked, and its diagnostic is the verdict, one for
/// each such file.
pub fn check_read(
    domain: &Result<SourceFile, Diagnostic>,
    problem: Option<&Result<SourceFile, Diagnostic>>,
    opts: CheckOptions,
) -> Vec<Diagnostic> {
    match (domain, problem) {
        (Ok(d), None) => check_sources_with(d, None, opts).diagnostics,
        (Ok(d), Some(Ok(p))) => check_sources_with(d, Some(p), opts).diagnostics,
        (d, p) => d.as_ref().err().into_iter().chain(p.and_then(|p| p.as_ref().err())).cloned().collect(),
    }
}

/// The JSON object of `vilain check --json` and of the bindings' check result:
/// `{"ok": bool, "diagnostics": [DiagnosticJson...]}`, `ok` when no diagnostic is an error.
#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct CheckJson {
    pub ok: bool,
    pub diagnostics: Vec<DiagnosticJson>,
}

impl CheckJson {
    pub fn new(diagnostics: &[Diagnostic]) -> CheckJson {
        CheckJson { ok: !has_errors(diagnostics), diagnostics: diagnostics.iter().map(Diagnostic::to_json).collect() }
    }
}

fn tag(origin: Origin, diags: Vec<Diagnostic>) -> impl Iterator<Item = (Origin, Diagnostic)> {
    diags.into_iter().map(move |d| (origin, d))
}
