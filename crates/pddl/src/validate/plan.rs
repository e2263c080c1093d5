//! Reading IPC plan files: one `(action arg ...)` per step, `;` comments, any case.
//!
//! Planners decorate steps differently — Fast Downward writes bare steps and a `; cost = N`
//! comment, temporal planners `0.000: (a b) [1]` — so a `NUMBER:` before a step and a
//! `[NUMBER]` after it are read and ignored. The s-expression reader does the lexing, so a step
//! may span lines and every syntax problem in the file is reported at once.

use super::PlanStep;
use crate::ast::Name;
use crate::diagnostic::{Code, Diagnostic};
use crate::sexpr::{self, SExpr};
use crate::source::{SourceFile, Span};

fn is_timestamp(t: &str) -> bool {
    t.strip_suffix(':').is_some_and(is_number)
}

fn is_duration(t: &str) -> bool {
    t.strip_prefix('[').and_then(|t| t.strip_suffix(']')).is_some_and(is_number)
}

fn is_number(t: &str) -> bool {
    !t.is_empty() && t.parse::<f64>().is_ok_and(f64::is_finite)
}

/// The steps of a plan file, or every syntax error in it.
pub fn parse_plan(file: &SourceFile) -> Result<Vec<PlanStep>, Vec<Diagnostic>> {
    let (forms, mut errors) = sexpr::read(file, file.text());
    let mut steps = Vec::new();
    let mut after_step = false;
    for (i, form) in forms.iter().enumerate() {
        match form {
            SExpr::Atom(t, _) if is_timestamp(t) && matches!(forms.get(i + 1), Some(SExpr::List(..))) => {
                after_step = false;
            }
            SExpr::Atom(t, _) if after_step && is_duration(t) => after_step = false,
            SExpr::Atom(t, span) => {
                after_step = false;
                errors.push(
                    Diagnostic::new(
                        Code::PlanSyntax,
                        file,
                        *span,
                        format!("expected a plan step `(action arg ...)`, found `{t}`"),
                    )
                    .with_symbol(*t)
                    .with_help("a plan holds one `(action arg ...)` per line; comments start with `;`"),
                );
            }
            SExpr::List(items, span) => {
                after_step = true;
                match step(file, items, *span) {
                    Ok((action, args)) => steps.push(PlanStep { action, args, span: *span, file: file.clone() }),
                    Err(d) => errors.push(d),
                }
            }
        }
    }
    if errors.is_empty() {
        Ok(steps)
    } else {
        Err(errors)
    }
}

fn step(file: &SourceFile, items: &[SExpr<'_>], span: Span) -> Result<(Name, Vec<Name>), Diagnostic> {
    let mut names = Vec::with_capacity(items.len());
    for item in items {
        match item {
            SExpr::Atom(t, span) if !t.starts_with('?') => names.push(Name::new(*t, *span)),
            SExpr::Atom(t, span) => {
                return Err(Diagnostic::new(
                    Code::PlanSyntax,
                    file,
                    *span,
                    format!("a plan step names objects, found the variable `{t}`"),
                )
                .with_symbol(*t))
            }
            SExpr::List(_, span) => {
                return Err(Diagnostic::new(
                    Code::PlanSyntax,
                    file,
                    *span,
                    "a plan step holds only names, found a nested list",
                )
                .with_help("write each step as `(action arg ...)` with object names as arguments"))
            }
        }
    }
    if names.is_empty() {
        return Err(Diagnostic::new(Code::PlanSyntax, file, span, "empty plan step `()`"));
    }
    let action = names.remove(0);
    Ok((action, names))
}
