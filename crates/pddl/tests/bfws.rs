//! Best-first width search (`--search bfws`, `search/bfws.rs`, `search/novelty.rs`): novelty
//! worked out by hand on a tiny task, every stage's plans checked step by step and the
//! planner's checked by the validator, determinism, and the caller's limits (a state bound
//! that holds, cancellation).
mod common;
mod planner_common;

use pddl::limits::{Cancel, Limit};
use pddl::planner::{plan, Outcome, PlannerConfig, SearchKind};
use pddl::search::bfws::{stage, Stage};
use pddl::search::novelty::{Novelty, BEYOND};
use pddl::search::{search, Limits, SearchOutcome, SearchParams};
use pddl::task::Task;
use planner_common::{load_pair, parse_texts, reaches_goal, solve_checked};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Three switches, each on or off; the goal all on.
const SWITCHES: &str = "(define (domain switches) (:requirements :strips :typing) (:types s)
  (:predicates (on ?x - s) (off ?x - s))
  (:action turn-on :parameters (?x - s) :precondition (off ?x) :effect (and (on ?x) (not (off ?x))))
  (:action turn-off :parameters (?x - s) :precondition (on ?x) :effect (and (off ?x) (not (on ?x)))))";
const THREE: &str = "(define (problem three) (:domain switches) (:objects a b c - s)
  (:init (off a) (off b) (off c)) (:goal (and (on a) (on b) (on c))))";

fn ground(dom: &str, prob: &str) -> Task {
    let (d, p) = parse_texts(dom, prob);
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    pddl::ground::ground(&norm).unwrap().task
}

fn state(task: &Task, facts: &[&str]) -> Vec<u64> {
    let mut s = vec![0u64; task.words()];
    for name in facts {
        let f = task.fact_names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no fact {name}"));
        s[f >> 6] |= 1 << (f & 63);
    }
    s
}

/// By hand, in one partition, in this order: the initial state and each one-switch state add
/// an atom never seen (novelty 1); each two-switch state adds a pair of `on` atoms never seen
/// together, its atoms all seen (novelty 2); all three on: each of its pairs came with a
/// two-switch state (novelty above 2, pruned by the first stage). Another partition starts
/// empty.
#[test]
fn novelty_by_hand_on_switches() {
    let task = ground(SWITCHES, THREE);
    let n = |v: &[&str]| state(&task, v);
    let mut nov = Novelty::new(task.fact_names.len(), 2);
    let seq: [(&[&str], u8); 8] = [
        (&["(off a)", "(off b)", "(off c)"], 1),
        (&["(on a)", "(off b)", "(off c)"], 1),
        (&["(off a)", "(on b)", "(off c)"], 1),
        (&["(off a)", "(off b)", "(on c)"], 1),
        (&["(on a)", "(on b)", "(off c)"], 2),
        (&["(on a)", "(off b)", "(on c)"], 2),
        (&["(off a)", "(on b)", "(on c)"], 2),
        (&["(on a)", "(on b)", "(on c)"], BEYOND),
    ];
    for (facts, w) in seq {
        assert_eq!(nov.eval(0, &n(facts), None), w, "{facts:?}");
    }
    assert_eq!(nov.eval(1, &n(&["(on a)", "(on b)", "(on c)"]), None), 1);
    // The shortcut through the parent (evaluated before in the same partition) agrees.
    let mut fast = Novelty::new(task.fact_names.len(), 2);
    let mut parent: Option<Vec<u64>> = None;
    for (facts, w) in seq {
        let s = n(facts);
        // Only consecutive states one switch apart are parent and child.
        let p = parent.as_ref().filter(|p| p.iter().zip(&s).map(|(a, b)| (a ^ b).count_ones()).sum::<u32>() == 2);
        assert_eq!(fast.eval(0, &s, p.map(|v| &v[..])), w, "{facts:?} from its parent");
        parent = Some(s);
    }
    // Width 1 tables say nothing about pairs.
    let mut w1 = Novelty::new(task.fact_names.len(), 1);
    for (facts, w) in seq {
        assert_eq!(w1.eval(0, &n(facts), None), if w == 1 { 1 } else { BEYOND }, "{facts:?}");
    }
}

fn sample() -> Vec<(std::path::PathBuf, std::path::PathBuf)> {
    let Some(root) = common::shared("benchmarks") else { return Vec::new() };
    common::benchmark_pairs(&root).into_iter().filter(|(_, p)| p.ends_with("p01.pddl")).collect()
}

/// Each stage alone, without a budget, finds a plan for the first task of every corpus domain,
/// and the plan reaches the goal step by step; the same plan twice.
#[test]
fn every_stage_plans_the_first_corpus_tasks() {
    for (dp, pp) in sample() {
        let (d, p) = load_pair(&dp, &pp);
        let norm = pddl::normalize::normalize(&d, &p).unwrap();
        let task = pddl::ground::ground(&norm).unwrap().task;
        for which in [Stage::Landmarks, Stage::LandmarksFf] {
            let what = format!("{which:?} {}", pp.display());
            let (out, _) = stage(&task, &Limits::default(), which, None);
            let Some(SearchOutcome::Plan(ops, cost)) = out else { panic!("{what}: {out:?}") };
            assert!(reaches_goal(&task, &ops), "{what}: the plan does not reach the goal");
            let (again, _) = stage(&task, &Limits::default(), which, None);
            assert_eq!(again, Some(SearchOutcome::Plan(ops, cost)), "{what}: not deterministic");
        }
        // The pruned stage may end undecided, never with a wrong plan.
        if let (Some(SearchOutcome::Plan(ops, _)), _) = stage(&task, &Limits::default(), Stage::Pruned, None) {
            assert!(reaches_goal(&task, &ops), "Pruned {}", pp.display());
        }
    }
}

/// `--search bfws` through the planner on the first task of every corpus domain and the
/// switches: every plan checked by the validator, the same plan twice.
#[test]
fn bfws_plans_are_valid_and_deterministic() {
    let cfg = PlannerConfig::for_search(SearchKind::Bfws);
    let (d, p) = parse_texts(SWITCHES, THREE);
    let (pl, _) = solve_checked(&d, &p, &cfg, "switches");
    assert_eq!(pl.steps.len(), 3);
    let no_prepass = PlannerConfig { optimal_prepass: None, ..cfg.clone() };
    for (dp, pp) in sample() {
        let what = pp.display().to_string();
        let (d, p) = load_pair(&dp, &pp);
        let (a, _) = solve_checked(&d, &p, &no_prepass, &what);
        let (b, _) = solve_checked(&d, &p, &no_prepass, &what);
        assert_eq!(a.to_string(), b.to_string(), "{what}: not deterministic");
    }
}

fn bfws_params() -> SearchParams {
    SearchParams {
        kind: SearchKind::Bfws,
        heuristic: pddl::heuristic::HeuristicKind::Ff,
        weight: 1,
        preferred: true,
        bound: None,
    }
}

/// A task far too big for the bound: 40 blocks on the table, the goal a tower of all.
fn big_task() -> Task {
    let dom = include_str!("../../../data/prodg/blocksworld/domain.pddl");
    ground(dom, &planner_common::blocks_on_table(40, 40))
}

/// `max_states` is a hard bound across the stages: each stops before an expansion once its
/// states reach it, so none holds more than the bound plus one expansion's successors.
#[test]
fn the_state_bound_holds() {
    let task = big_task();
    let branching = task.ops.len() as u64;
    for bound in [1usize, 50, 2000] {
        let limits = Limits { max_states: Some(bound), ..Limits::default() };
        let (out, st) = search(&task, &bfws_params(), &limits);
        assert_eq!(out, SearchOutcome::Limit(Limit::States), "bound {bound}");
        assert!(st.states <= bound as u64 + branching, "bound {bound}: {} states", st.states);
    }
}

/// A cancelled run stops at the first checkpoint, in every stage.
#[test]
fn cancellation_stops_every_stage() {
    let task = big_task();
    let limits = Limits { cancel: Some(Cancel::Flag(Arc::new(AtomicBool::new(true)))), ..Limits::default() };
    let (out, _) = search(&task, &bfws_params(), &limits);
    assert_eq!(out, SearchOutcome::Limit(Limit::Cancelled));
    for which in [Stage::Pruned, Stage::Landmarks, Stage::LandmarksFf] {
        let (out, st) = stage(&task, &limits, which, None);
        assert_eq!(out, Some(SearchOutcome::Limit(Limit::Cancelled)), "{which:?}");
        assert!(st.expanded <= 8, "{which:?}: {} expansions", st.expanded);
    }
}

/// Through the planner, `--search bfws` under a `max_states` too small for the task: the bound
/// is the caller's, so the planner says the limit, not unsolvable.
#[test]
fn the_planner_reports_the_state_limit() {
    let dom = include_str!("../../../data/prodg/blocksworld/domain.pddl");
    let mut prob = String::from("(define (problem big) (:domain blocksworld) (:objects robot - robot");
    for i in 0..30 {
        prob.push_str(&format!(" b{i}"));
    }
    prob.push_str(" - block) (:init (handempty robot)");
    for i in 0..30 {
        prob.push_str(&format!(" (ontable b{i}) (clear b{i})"));
    }
    prob.push_str(") (:goal (and");
    for i in 0..29 {
        prob.push_str(&format!(" (on b{i} b{})", i + 1));
    }
    prob.push_str(")))");
    let (d, p) = parse_texts(dom, &prob);
    let cfg =
        PlannerConfig { max_states: Some(100), optimal_prepass: None, ..PlannerConfig::for_search(SearchKind::Bfws) };
    let r = plan(&d, &p, &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::States }), "{:?}", r.outcome);
}

#[test]
fn bfws_is_named() {
    for n in ["bfws", "dual-bfws", "BFWS"] {
        assert_eq!(SearchKind::parse(n), Some(SearchKind::Bfws));
    }
    assert_eq!(SearchKind::Bfws.name(), "bfws");
    assert!(SearchKind::ALL.contains(&SearchKind::Bfws));
}

/// Release only (`cargo test --release -p pddl --test bfws -- --ignored`): blocks-typed p13,
/// which `--search lama` and the earlier default missed at 10 s, is solved by the default
/// portfolio (its landmarks + FF width stage) and by `--search bfws`, the plans checked by the
/// validator.
#[test]
#[ignore]
fn blocks_typed_p13() {
    let Some(root) = common::shared("benchmarks") else { return };
    let (d, p) = load_pair(&root.join("blocks-typed/domain.pddl"), &root.join("blocks-typed/p13.pddl"));
    for cfg in [PlannerConfig::default(), PlannerConfig::for_search(SearchKind::Bfws)] {
        let (pl, r) = solve_checked(&d, &p, &cfg, "blocks-typed p13");
        eprintln!("{}: {} steps, {:.0} ms", cfg.search.name(), pl.steps.len(), r.stats.total_ms);
    }
}
