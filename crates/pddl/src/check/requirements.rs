//! Which requirement flags are in force, and the diagnostic for a feature used without its flag.

use crate::ast::{Requirement, RequirementKind as R};
use crate::diagnostic::{Code, Diagnostic};
use crate::source::{SourceFile, Span};
use std::collections::HashSet;

#[derive(Debug)]
pub(crate) struct Requirements {
    enabled: HashSet<R>,
    /// Report each missing flag once per file: the first use is the one to fix.
    reported: HashSet<R>,
}

impl Requirements {
    pub(crate) fn new<'r>(declared: impl Iterator<Item = &'r Requirement>) -> Self {
        let mut enabled = HashSet::new();
        for r in declared {
            enabled.insert(r.kind);
            match r.kind {
                R::Adl => enabled.extend([
                    R::Strips,
                    R::Typing,
                    R::NegativePreconditions,
                    R::DisjunctivePreconditions,
                    R::Equality,
                    R::QuantifiedPreconditions,
                    R::ExistentialPreconditions,
                    R::UniversalPreconditions,
                    R::ConditionalEffects,
                ]),
                R::QuantifiedPreconditions => enabled.extend([R::ExistentialPreconditions, R::UniversalPreconditions]),
                _ => {}
            }
        }
        Requirements { enabled, reported: HashSet::new() }
    }

    pub(crate) fn forget_reported(&mut self) {
        self.reported.clear();
    }

    pub(crate) fn has(&self, kind: R) -> bool {
        self.enabled.contains(&kind)
    }

    pub(crate) fn require(&mut self, kind: R, feature: &str, file: &SourceFile, span: Span, out: &mut Vec<Diagnostic>) {
        if self.has(kind) || !self.reported.insert(kind) {
            return;
        }
        let flag =
            crate::ast::RequirementKind::SUPPORTED.iter().find(|(_, k)| *k == kind).map_or(":strips", |(f, _)| *f);
        out.push(
            Diagnostic::new(
                Code::UndeclaredRequirement,
                file,
                span,
                format!("{feature} needs the requirement `{flag}`"),
            )
            .with_symbol(flag)
            .with_help(format!("add `{flag}` to the domain's `(:requirements ...)`")),
        );
    }

    pub(crate) fn require_typing(&mut self, file: &SourceFile, span: Span, out: &mut Vec<Diagnostic>) {
        self.require(R::Typing, "a typed declaration (`- type`)", file, span, out);
    }
}
