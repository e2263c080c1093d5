//! VAL's verdict, rule by rule, as read in VAL's sources (KCL-Planning/VAL: the grammar
//! `libraries/VAL/src/Parser/pddl+.y`, the lexer `pddl+.l`, the type checker
//! `libraries/VAL/src/typecheck.cpp` and `applications/Validate/src/main.cpp`).
//!
//! How `Validate` decides: it parses the domain and stops if no domain came out; it type-checks
//! the domain, parses the problem, type-checks the problem, and prints its list of parse errors
//! and warnings only when an exception escapes. So VAL rejects a file for a syntax error that
//! loses the definition, or for a type-checker failure, and never for a parse warning. Every
//! rule below is one of those facts; `crates/pddl/README.md` lists them with their tests.

use crate::ast::Domain;
use crate::diagnostic::{Code, Diagnostic, Severity};

/// Where a diagnostic came from: VAL treats a problem's syntax errors unlike a domain's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Origin {
    DomainParse,
    DomainCheck,
    ProblemParse,
    ProblemCheck,
}

/// Does VAL reject the input for this diagnostic? `domain` is the parsed domain, if any.
pub(crate) fn rejects(d: &Diagnostic, origin: Origin, domain: Option<&Domain>) -> bool {
    // The type checker's `isTyped` is whether the domain has a `(:types ...)` section, whatever
    // `:requirements` says; every `typecheck*` function returns `true` at once when it is false.
    let typed = domain.is_some_and(|d| !d.types.is_empty());
    if !typed && untyped_domain_skips(d, origin) {
        return false;
    }
    !never_reported(d)
}

/// Rule: in a domain without `(:types ...)`, `typecheckProblem` returns before it looks at the
/// problem, and even before it would throw `ParseFailure` for a problem that did not parse; so
/// the problem's syntax errors and every atom check (predicate, arity, object, type) go unseen.
fn untyped_domain_skips(d: &Diagnostic, origin: Origin) -> bool {
    origin == Origin::ProblemParse
        || matches!(
            d.code,
            Code::UndefinedPredicate
                | Code::WrongArity
                | Code::TypeMismatch
                | Code::UndefinedObject
                | Code::UndefinedConstant
        )
}

/// What VAL never reports, typed domain or not.
fn never_reported(d: &Diagnostic) -> bool {
    // Rule: parse warnings are printed only when an exception escapes, and VAL's warnings are
    // all of ours: an undeclared requirement (`requires()`), a duplicate `:init` fact, a
    // `(not ...)` in `:init`, a repeated flag. The lexer reads `(aircraft?a)` as
    // `aircraft ? a`, so a missing space is no mistake to it either.
    if d.severity == Severity::Warning && !matches!(d.code, Code::SectionOrder | Code::ReservedWord) {
        return true;
    }
    matches!(
        d.code,
        // Rule: the grammar reads `(:domain NAME)` and never compares it with the domain's name.
        Code::DomainMismatch
        // Rule: the parser stops at the `)` that closes the definition; what follows is unread.
        | Code::TrailingText
        // Rule: symbol tables are written with `symbol_put` / `new_symbol_put`, which accept a
        // name twice: duplicate objects, constants, an object repeating a constant, duplicate
        // action parameters, an object given two types ("c - t1 and c - t2 is legal").
        | Code::DuplicateObject
        | Code::DuplicateConstant
        | Code::ObjectRepeatsConstant
        | Code::DuplicateParameter
        | Code::ConflictingTypes
        // Rule: `c_new_primitive_type` uses `symbol_ref` "to support multiple declarations of
        // a type symbol - this is required for multiple inheritance".
        | Code::DuplicateType
        | Code::MultipleParents
        // Rule: VAL reads costs as doubles; a fractional or huge cost is a limit of vilain's
        // integer-cost planner (as of Fast Downward's), not an error in PDDL.
        | Code::FractionalCost
        | Code::CostOutOfRange
    )
}
