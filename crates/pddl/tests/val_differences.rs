//! Each documented difference between the default verdict and VAL's (crates/pddl/README.md),
//! shown on a minimal input: the strict checker names the mistake, the VAL-compatible verdict
//! does what VAL does.

use pddl::{check_sources, Code, Mode, SourceFile};

const UNTYPED: &str = "(define (domain hanoi) (:requirements :strips)
  (:predicates (on ?x ?y) (clear ?x))
  (:action move :parameters (?d ?from ?to)
    :precondition (and (on ?d ?from) (clear ?to))
    :effect (and (on ?d ?to) (not (on ?d ?from)))))";

const TYPED: &str = "(define (domain cooking) (:requirements :typing)
  (:types vegetable - object location robot)
  (:predicates (at ?o - object ?l - location) (free ?r - robot)))";

fn both(domain: &str, problem: &str) -> (Vec<Code>, pddl::Report) {
    let d = SourceFile::new("domain.pddl", domain);
    let p = SourceFile::new("problem.pddl", problem);
    let strict = check_sources(&d, Some(&p), Mode::Strict);
    let codes = strict.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.code).collect();
    (codes, check_sources(&d, Some(&p), Mode::ValCompat))
}

#[test]
fn undeclared_objects_in_an_untyped_domain() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects peg1 d1) (:init (on d1 peg1) (clear peg2)) (:goal (on d1 peg3)))",
    );
    assert_eq!(strict, vec![Code::UndefinedObject, Code::UndefinedObject]);
    assert!(val.ok(), "{:?}", val.diagnostics);
}

#[test]
fn undeclared_objects_in_a_typed_domain_are_rejected_by_both() {
    let (strict, val) = both(
        TYPED,
        "(define (problem p) (:domain cooking) (:objects tomato - vegetable bowl - location) (:init (at cucumber bowl)) (:goal (at tomato bowl)))",
    );
    assert_eq!(strict, vec![Code::UndefinedObject]);
    assert!(!val.ok());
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

#[test]
fn a_stray_word_between_sections() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects a b) (:init (on a b)) (:goal (clear a)) <|endofchunk|>\n)",
    );
    assert_eq!(strict, vec![Code::StrayWord]);
    assert!(val.ok());
}

#[test]
fn a_parentless_type_is_no_object_for_val() {
    let (strict, val) = both(
        TYPED,
        "(define (problem p) (:domain cooking) (:objects a_bot - robot counter - location) (:init (at a_bot counter) (free a_bot)) (:goal (free a_bot)))",
    );
    assert!(strict.is_empty(), "{strict:?}");
    assert_eq!(val.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>(), vec![Code::TypeMismatch]);
}

#[test]
fn any_output_is_a_rejection_for_val() {
    let (strict, val) = both(
        UNTYPED,
        "(define (problem p) (:domain hanoi) (:objects a b) (:init (on a b) (on a b)) (:goal (clear a)))",
    );
    assert!(strict.is_empty(), "a duplicate fact is only a warning");
    assert!(!val.ok());
    assert_eq!(val.diagnostics[0].code, Code::DuplicateInitFact);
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
