//! Each difference between the default verdict and VAL's (crates/pddl/README.md), shown on a
//! minimal input, one test per rule of `src/check/val.rs`; then the deviations planners
//! tolerate (issue 9 item 16), each a warning by default, an error under `--strict`, and what
//! VAL does under `--val-compat`.

use pddl::planner::{plan_sources, Outcome, PlannerConfig};
use pddl::{check_sources, check_sources_with, CheckOptions, Code, Mode, Severity, SourceFile};

const UNTYPED: &str = "(define (domain hanoi) (:requirements :strips)
  (:predicates (on ?x ?y) (clear ?x))
  (:action move :parameters (?d ?from ?to)
    :precondition (and (on ?d ?from) (clear ?to))
    :effect (and (on ?d ?to) (not (on ?d ?from)))))";

const TYPED: &str = "(define (domain cooking) (:requirements :typing)
  (:types vegetable - object location robot)
  (:constants counter - location)
  (:predicates (at ?o - object ?l - location) (free ?r - robot)))";

fn files(domain: &str, problem: Option<&str>) -> (SourceFile, Option<SourceFile>) {
    (SourceFile::new("domain.pddl", domain), problem.map(|p| SourceFile::new("problem.pddl", p)))
}

/// The default verdict's error codes, and VAL's verdict.
fn both(domain: &str, problem: &str) -> (Vec<Code>, pddl::Report) {
    let (d, p) = files(domain, Some(problem));
    let strict = check_sources(&d, p.as_ref(), Mode::Strict);
    let codes = strict.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.code).collect();
    (codes, check_sources(&d, p.as_ref(), Mode::ValCompat))
}

fn val_codes(r: &pddl::Report) -> Vec<Code> {
    r.diagnostics.iter().map(|d| d.code).collect()
}

// ---- VAL accepts, the default verdict rejects ----

#[test]
fn undeclared_objects_in_an_untyped_domain() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects peg1 d1) (:init (on d1 peg1) (clear peg2)) (:goal (on d1 peg3)))",
    );
    assert_eq!(strict, vec![Code::UndefinedObject, Code::UndefinedObject]);
    assert!(val.ok(), "{:?}", val.diagnostics);
}

/// `isTyped` is the `(:types ...)` section, not `:typing`: with the flag but no section, VAL
/// checks no predicate and no arity in the problem.
#[test]
fn no_atom_checks_in_a_domain_without_types_even_with_typing() {
    let domain = UNTYPED.replace(":strips", ":strips :typing");
    let (strict, val) = both(
        &domain,
        "(define (problem p) (:domain hanoi) (:objects a b) (:init (on a b) (ontop a b) (clear a b)) (:goal (clear a)))",
    );
    assert_eq!(strict, vec![Code::UndefinedPredicate, Code::WrongArity]);
    assert!(val.ok(), "{:?}", val.diagnostics);
}

#[test]
fn domain_name_mismatch() {
    let (strict, val) =
        both(UNTYPED, "(define (problem p) (:domain towers) (:objects a b) (:init (on a b)) (:goal (clear a)))");
    assert_eq!(strict, vec![Code::DomainMismatch]);
    assert!(val.ok());
}

#[test]
fn text_after_the_closing_parenthesis() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects a b) (:init (on a b)) (:goal (clear a)))) I hope this helps!",
    );
    assert_eq!(strict, vec![Code::TrailingText]);
    assert!(val.ok());
}

/// VAL's type checker returns before it notices that the problem did not parse.
#[test]
fn a_stray_word_in_a_problem_of_an_untyped_domain() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects a b) (:init (on a b)) (:goal (clear a)) <|endofchunk|>\n)",
    );
    assert_eq!(strict, vec![Code::StrayWord]);
    assert!(val.ok());
}

#[test]
fn duplicate_objects_and_an_object_repeating_a_constant() {
    let (strict, val) = both(
        TYPED,
        "(define (problem p) (:domain cooking) (:objects bowl bowl counter - location tomato - vegetable) (:init (at tomato bowl)) (:goal (at tomato counter)))",
    );
    assert_eq!(strict, vec![Code::DuplicateObject, Code::ObjectRepeatsConstant]);
    assert!(val.ok(), "{:?}", val.diagnostics);
}

#[test]
fn duplicate_action_parameters() {
    let d = SourceFile::new(
        "domain.pddl",
        "(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x ?x) :precondition (p ?x) :effect (not (p ?x))))",
    );
    let strict = check_sources(&d, None, Mode::Strict);
    assert_eq!(strict.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>(), vec![Code::DuplicateParameter]);
    assert!(check_sources(&d, None, Mode::ValCompat).ok());
}

/// VAL prints its parse warnings only when it fails for another reason.
#[test]
fn a_duplicate_init_fact_is_no_rejection() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects a b) (:init (on a b) (on a b)) (:goal (clear a)))",
    );
    assert!(strict.is_empty(), "a duplicate fact is only a warning");
    assert!(val.ok(), "{:?}", val.diagnostics);
}

// ---- VAL rejects, the default verdict accepts ----

#[test]
fn a_parentless_type_is_no_object_for_val() {
    let (strict, val) = both(
        TYPED,
        "(define (problem p) (:domain cooking) (:objects a_bot - robot) (:init (at a_bot counter) (free a_bot)) (:goal (free a_bot)))",
    );
    assert!(strict.is_empty(), "{strict:?}");
    assert_eq!(val_codes(&val), vec![Code::TypeMismatch]);
}

/// A typed domain: `typecheckProblem` throws `ParseFailure` for the problem that did not parse.
#[test]
fn a_stray_word_in_a_problem_of_a_typed_domain() {
    let (strict, val) = both(
        TYPED,
        "(define (problem p) (:domain cooking) (:objects tomato - vegetable) (:init (at tomato counter)) (:goal (at tomato counter)) <|endofchunk|>)",
    );
    assert_eq!(strict, vec![Code::StrayWord]);
    assert_eq!(val_codes(&val), vec![Code::StrayWord]);
}

/// A domain that does not parse is "Problem in domain definition!", typed or not.
#[test]
fn a_stray_word_in_a_domain() {
    let (d, _) = files(&UNTYPED.replace("(:predicates", "oops (:predicates"), None);
    assert_eq!(val_codes(&check_sources(&d, None, Mode::ValCompat)), vec![Code::StrayWord]);
}

/// The grammar reads declarations, then actions only (`c_structure_defs` ends `c_preamble`).
#[test]
fn an_action_before_the_predicates() {
    let (d, _) = files(
        "(define (domain d) (:action a :parameters () :precondition (p) :effect (q)) (:predicates (p) (q)))",
        None,
    );
    let default = check_sources(&d, None, Mode::Strict);
    assert!(default.ok(), "planners read any order: {:?}", default.diagnostics);
    assert_eq!(default.diagnostics[0].code, Code::SectionOrder);
    assert_eq!(val_codes(&check_sources(&d, None, Mode::ValCompat)), vec![Code::SectionOrder]);
}

#[test]
fn requirements_after_other_sections() {
    let (d, _) = files("(define (domain d) (:predicates (p) (q)) (:requirements :strips) (:action a :parameters () :precondition (p) :effect (q)))", None);
    assert!(check_sources(&d, None, Mode::Strict).ok());
    assert_eq!(val_codes(&check_sources(&d, None, Mode::ValCompat)), vec![Code::SectionOrder]);
}

/// VAL's lexer makes `and`, `not`, `either` keyword tokens: no object can have those names.
#[test]
fn objects_named_with_reserved_words() {
    let (strict, val) = both(
        TYPED,
        "(define (problem p) (:domain cooking) (:objects and not either - vegetable) (:init (at and counter)) (:goal (at not counter)))",
    );
    assert!(strict.is_empty(), "{strict:?}");
    assert_eq!(val_codes(&val), vec![Code::ReservedWord; 3]);
}

// ---- what planners tolerate: warning by default, error under --strict, VAL's verdict ----

/// Checks one shape three ways and plans it; returns nothing, asserts everything.
fn tolerated(domain: &str, problem: &str, code: Code, help: &str) {
    let (d, p) = files(domain, Some(problem));
    let default = check_sources(&d, p.as_ref(), Mode::Strict);
    let hits: Vec<_> = default.diagnostics.iter().filter(|x| x.code == code).collect();
    assert!(!hits.is_empty(), "no {code}: {:?}", default.diagnostics);
    assert!(default.ok(), "{:?}", default.diagnostics);
    assert!(hits.iter().all(|h| h.severity == Severity::Warning));
    assert!(hits[0].help.as_deref().is_some_and(|h| h.contains(help)), "help {:?}", hits[0].help);

    let strict = check_sources_with(&d, p.as_ref(), CheckOptions { mode: Mode::Strict, strict: true });
    assert!(!strict.ok());
    assert!(strict.diagnostics.iter().any(|x| x.code == code && x.is_error()));

    let val = check_sources(&d, p.as_ref(), Mode::ValCompat);
    assert!(val.ok(), "VAL accepts it: {:?}", val.diagnostics);

    let solved = plan_sources(&d, p.as_ref().unwrap(), &PlannerConfig::default()).expect("plans by default");
    assert!(matches!(solved.outcome, Outcome::Solved(_)));
}

/// floortile: `(:functions (total-cost))` and `increase` without `:action-costs`.
#[test]
fn total_cost_without_action_costs() {
    tolerated(
        "(define (domain floor) (:requirements :typing) (:types tile)
           (:predicates (painted ?t - tile)) (:functions (total-cost) - number)
           (:action paint :parameters (?t - tile) :precondition (and)
             :effect (and (painted ?t) (increase (total-cost) 2))))",
        "(define (problem p) (:domain floor) (:objects t1 - tile) (:init (= (total-cost) 0))
           (:goal (painted t1)) (:metric minimize (total-cost)))",
        Code::UndeclaredRequirement,
        ":action-costs",
    );
}

/// openstacks-sat14, tidybot: a negated precondition without `:negative-preconditions`.
#[test]
fn negation_without_negative_preconditions() {
    tolerated(
        "(define (domain d) (:requirements :strips) (:predicates (p) (q))
           (:action a :parameters () :precondition (not (p)) :effect (q)))",
        "(define (problem x) (:domain d) (:init) (:goal (q)))",
        Code::UndeclaredRequirement,
        ":negative-preconditions",
    );
}

/// settlers, snake: `=` without `:equality`.
#[test]
fn equality_without_equality() {
    tolerated(
        "(define (domain d) (:requirements :strips) (:predicates (at ?x) (moved))
           (:action a :parameters (?x ?y) :precondition (and (at ?x) (not (= ?x ?y)))
             :effect (and (at ?y) (moved))))",
        "(define (problem x) (:domain d) (:objects l1 l2) (:init (at l1)) (:goal (moved)))",
        Code::UndeclaredRequirement,
        ":equality",
    );
}

/// optical-telegraphs, philosophers: `forall` without `:universal-preconditions`.
#[test]
fn forall_without_universal_preconditions() {
    tolerated(
        "(define (domain d) (:requirements :strips) (:predicates (ready ?x) (done))
           (:action a :parameters () :precondition (forall (?x) (ready ?x)) :effect (done)))",
        "(define (problem x) (:domain d) (:objects o1 o2) (:init (ready o1) (ready o2)) (:goal (done)))",
        Code::UndeclaredRequirement,
        ":universal-preconditions",
    );
}

/// storage: `area` under `object` and under `surface`.
#[test]
fn a_type_under_two_parents() {
    tolerated(
        "(define (domain storage) (:requirements :typing)
           (:types surface - object area - object area - surface)
           (:predicates (clear ?s - surface) (used ?a - area))
           (:action use :parameters (?a - area) :precondition (clear ?a) :effect (used ?a)))",
        "(define (problem x) (:domain storage) (:objects a1 - area) (:init (clear a1)) (:goal (used a1)))",
        Code::MultipleParents,
        "declare `area` once",
    );
}

/// zenotravel: `(aircraft?a)`.
#[test]
fn a_name_run_into_a_variable() {
    tolerated(
        "(define (domain zeno) (:requirements :strips) (:predicates (aircraft ?x) (flying ?x))
           (:action fly :parameters (?a) :precondition (aircraft?a) :effect (flying ?a)))",
        "(define (problem x) (:domain zeno) (:objects plane) (:init (aircraft plane)) (:goal (flying plane)))",
        Code::MissingSpace,
        "write `aircraft ?a`",
    );
}

#[test]
fn costs_the_planner_cannot_represent() {
    let dom = "(define (domain c) (:requirements :strips :action-costs)
  (:predicates (done)) (:functions (total-cost) (price))
  (:action go :parameters () :precondition (and) :effect (and (done) (increase (total-cost) (price)))))";
    for (value, code) in [("2.4", Code::FractionalCost), ("99999999999999999999999", Code::CostOutOfRange)] {
        let prob = format!(
            "(define (problem p) (:domain c) (:init (= (price) {value})) (:goal (done)) (:metric minimize (total-cost)))"
        );
        let (strict, val) = both(dom, &prob);
        assert_eq!(strict, vec![code], "{value}");
        assert!(val.ok(), "{value}: {:?}", val.diagnostics);
    }
}
