//! Unsolvable problems are reported as such, with reasons that name the right atoms, and
//! input errors are typed errors, never panics.
mod planner_common;

use pddl::explain::ExplanationKind;
use pddl::planner::{plan, Outcome, PlannerConfig, PlannerError};
use planner_common::parse_texts;

const COOKING: &str = include_str!("../../../data/prodg/cooking/domain.pddl");

fn cooking_problem(init: &str, goal: &str) -> String {
    format!(
        "(define (problem t) (:domain cooking)
           (:objects tomato - vegetable counter bowl cutting_board - location a_bot - robot knife - tool)
           (:init {init}) (:goal (and {goal})))"
    )
}

const BASE_INIT: &str = "(available tomato) (is-whole tomato) (at tomato counter) (available knife)
    (at knife counter) (free a_bot) (is-workspace cutting_board)";

fn explain(dom: &str, prob: &str) -> (ExplanationKind, String) {
    let (d, p) = parse_texts(dom, prob);
    let r = plan(&d, &p, &PlannerConfig::default()).expect("compiles");
    match r.outcome {
        Outcome::Unsolvable(e) => (e.kind.clone(), e.to_string()),
        o => panic!("expected unsolvable, got {o:?}"),
    }
}

#[test]
fn solvable_baseline() {
    let (d, p) = parse_texts(COOKING, &cooking_problem(&format!("{BASE_INIT} (can-cut knife)"), "(is-sliced tomato)"));
    let r = plan(&d, &p, &PlannerConfig::default()).unwrap();
    assert!(matches!(r.outcome, Outcome::Solved(_)), "{:?}", r.outcome);
}

#[test]
fn missing_static_fact() {
    // Nothing can cut: (can-cut knife) is missing and no action adds can-cut.
    let (kind, text) = explain(COOKING, &cooking_problem(BASE_INIT, "(is-sliced tomato)"));
    eprintln!("{text}");
    assert_eq!(kind, ExplanationKind::GoalUnreachable);
    assert!(text.contains("(is-sliced tomato) is never reachable: only `slice` adds it"), "{text}");
    assert!(text.contains("(can-cut ?tool), which no object has in :init and no action adds"), "{text}");
}

#[test]
fn goal_atom_of_wrong_type() {
    // Only vegetables can be sliced; the knife is a tool.
    let (_, text) = explain(COOKING, &cooking_problem(&format!("{BASE_INIT} (can-cut knife)"), "(is-sliced knife)"));
    eprintln!("{text}");
    assert!(text.contains("(is-sliced knife) is never reachable: no action adds it"), "{text}");
    assert!(text.contains("?veg"), "{text}");
}

#[test]
fn static_goal_false() {
    let (_, text) = explain(COOKING, &cooking_problem(BASE_INIT, "(is-workspace bowl)"));
    eprintln!("{text}");
    assert!(text.contains("(is-workspace bowl) is false and static"), "{text}");
}

#[test]
fn negative_goal_nothing_deletes() {
    let (_, text) = explain(
        COOKING,
        &cooking_problem(&format!("{BASE_INIT} (can-cut knife)"), "(not (is-workspace cutting_board))"),
    );
    eprintln!("{text}");
    assert!(text.contains("(not (is-workspace cutting_board)) is never reachable: (is-workspace cutting_board) holds in :init and no action deletes it"), "{text}");
}

#[test]
fn hand_nothing_can_free() {
    // The arm is neither free nor carrying anything: nothing can be picked or placed.
    let init = "(available tomato) (is-whole tomato) (at tomato counter) (can-cut knife) (is-workspace cutting_board)";
    let (_, text) = explain(COOKING, &cooking_problem(init, "(at tomato bowl)"));
    eprintln!("{text}");
    assert!(text.contains("(at tomato bowl) is never reachable: only `place` adds it"), "{text}");
    assert!(text.contains("needs (free a_bot)"), "{text}");
}

#[test]
fn exhausted_search() {
    // One token, two uses: reachable when deletes are ignored, impossible for real.
    let dom = "(define (domain tok) (:predicates (token) (p) (q))
        (:action a :parameters () :precondition (token) :effect (and (not (token)) (p)))
        (:action b :parameters () :precondition (token) :effect (and (not (token)) (q))))";
    let prob = "(define (problem t) (:domain tok) (:init (token)) (:goal (and (p) (q))))";
    let (kind, text) = explain(dom, prob);
    assert_eq!(kind, ExplanationKind::Exhausted { states: 3 }, "{text}");
    assert!(text.contains("proved unsolvable: all 3 reachable states explored"), "{text}");
}

#[test]
fn undefined_names_are_errors() {
    let (d, p) = parse_texts(COOKING, &cooking_problem(BASE_INIT, "(at tomato plate)"));
    match plan(&d, &p, &PlannerConfig::default()) {
        Err(PlannerError::UndefinedObject { name, .. }) => assert_eq!(name, "plate"),
        r => panic!("expected an undefined object error, got {r:?}"),
    }
    let (d, p) = parse_texts(COOKING, &cooking_problem(BASE_INIT, "(on tomato bowl)"));
    assert!(matches!(plan(&d, &p, &PlannerConfig::default()), Err(PlannerError::UndefinedPredicate { .. })));
    let (d, p) = parse_texts(COOKING, &cooking_problem(BASE_INIT, "(at tomato)"));
    assert!(matches!(plan(&d, &p, &PlannerConfig::default()), Err(PlannerError::Arity { .. })));
}

#[test]
fn plan_from_sources() {
    use pddl::planner::{plan_sources, SourcesError};
    use pddl::SourceFile;
    let d = SourceFile::new("domain.pddl", COOKING);
    let p =
        SourceFile::new("problem.pddl", cooking_problem(&format!("{BASE_INIT} (can-cut knife)"), "(is-sliced tomato)"));
    let r = plan_sources(&d, &p, &PlannerConfig::default()).unwrap();
    assert!(matches!(r.outcome, Outcome::Solved(_)));
    assert!(r.stats.parse_ms > 0.0 && r.stats.total_ms >= r.stats.parse_ms);
    let bad = SourceFile::new("problem.pddl", cooking_problem(BASE_INIT, "(at tomato plate)"));
    assert!(
        matches!(plan_sources(&d, &bad, &PlannerConfig::default()), Err(SourcesError::Diagnostics(ds)) if !ds.is_empty())
    );
}
