//! A* with admissible heuristics (h_max, blind) finds optimal plans: known lengths on small
//! tasks, and the two heuristics agree; every search configuration yields valid plans.
mod common;
mod planner_common;

use common::*;
use pddl::heuristic::HeuristicKind;
use pddl::planner::{PlannerConfig, SearchKind};
use planner_common::*;

fn astar(h: HeuristicKind) -> PlannerConfig {
    PlannerConfig { search: SearchKind::Astar, heuristic: h, ..PlannerConfig::default() }
}

fn optimal_len(domain: &str, inst: &str) -> Option<usize> {
    let root = shared("benchmarks")?;
    let (d, p) = load_pair(&root.join(domain).join("domain.pddl"), &root.join(domain).join(format!("{inst}.pddl")));
    let what = format!("{domain}/{inst}");
    let (a, _) = solve_checked(&d, &p, &astar(HeuristicKind::Max), &what);
    let (b, _) = solve_checked(&d, &p, &astar(HeuristicKind::Blind), &what);
    assert_eq!(a.cost, b.cost, "{what}: h_max and blind disagree");
    Some(a.steps.len())
}

#[test]
fn known_optimal_lengths() {
    let cases = [
        ("hanoi", "p03", 7),
        ("hanoi", "p04", 15),
        ("blocks", "p01", 6),
        ("blocks", "p02", 10),
        ("gripper", "p01", 11),
        ("logistics", "p01", 20),
        ("miconic", "p01", 4),
    ];
    for (d, i, want) in cases {
        if let Some(n) = optimal_len(d, i) {
            assert_eq!(n, want, "{d}/{i}");
        }
    }
}

const ROADS: &str = "(define (domain roads) (:requirements :typing :action-costs)
  (:types place) (:predicates (at ?p - place) (road ?a ?b - place))
  (:functions (total-cost) - number (len ?a ?b - place) - number)
  (:action drive :parameters (?a ?b - place) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (len ?a ?b)))))";

const TRIP: &str = "(define (problem trip) (:domain roads) (:objects a b c d - place)
  (:init (at a) (road a d) (road a b) (road b c) (road c d)
    (= (len a d) 10) (= (len a b) 1) (= (len b c) 1) (= (len c d) 1) (= (total-cost) 0))
  (:goal (at d)) (:metric minimize (total-cost)))";

#[test]
fn action_costs_are_minimized() {
    // The direct road is one step but costs 10; three short roads cost 3.
    let (d, p) = parse_texts(ROADS, TRIP);
    let (opt, _) = solve_checked(&d, &p, &astar(HeuristicKind::Max), "roads");
    assert!(!opt.unit_cost);
    assert_eq!((opt.cost, opt.steps.len()), (3, 3));
    assert!(opt.to_string().ends_with("; cost = 3 (general cost)\n"), "{opt}");
    let (blind, _) = solve_checked(&d, &p, &astar(HeuristicKind::Blind), "roads");
    assert_eq!(blind.cost, 3);
    // The default's shortening pass keeps only cheaper plans: it ends at the optimum here.
    let (default, _) = solve_checked(&d, &p, &PlannerConfig::default(), "roads");
    assert_eq!(default.cost, 3);
    // Without a metric, costs are ignored: the one-step plan is optimal.
    let (d, p) = parse_texts(ROADS, &TRIP.replace("(:metric minimize (total-cost))", ""));
    let (unit, _) = solve_checked(&d, &p, &astar(HeuristicKind::Max), "roads, no metric");
    assert_eq!((unit.cost, unit.steps.len(), unit.unit_cost), (1, 1, true));
}

#[test]
fn every_configuration_gives_valid_plans() {
    let Some(root) = shared("benchmarks") else { return };
    let (d, p) = load_pair(&root.join("blocks/domain.pddl"), &root.join("blocks/p03.pddl"));
    for search in [SearchKind::Gbfs, SearchKind::LazyGbfs, SearchKind::Astar, SearchKind::Wastar] {
        for h in
            [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Max, HeuristicKind::GoalCount, HeuristicKind::Blind]
        {
            for improve in [false, true] {
                let cfg =
                    PlannerConfig { search, heuristic: h, improve, optimal_prepass: None, ..PlannerConfig::default() };
                solve_checked(&d, &p, &cfg, &format!("blocks/p03 {search:?} {h:?}"));
            }
        }
    }
}

#[test]
fn limits_stop_the_search() {
    use pddl::planner::{plan, Limit, Outcome};
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;
    let Some(root) = shared("benchmarks") else { return };
    let (d, p) = load_pair(&root.join("blocks/domain.pddl"), &root.join("blocks/p10.pddl"));
    let cfg = PlannerConfig {
        search: SearchKind::Astar,
        heuristic: HeuristicKind::Blind,
        max_states: Some(1000),
        ..PlannerConfig::default()
    };
    let r = plan(&d, &p, &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::States }), "{:?}", r.outcome);
    // A memory limit, for each search kind (the lazy search's open list is counted too).
    for search in [SearchKind::Astar, SearchKind::Gbfs, SearchKind::LazyGbfs] {
        let cfg = PlannerConfig {
            search,
            heuristic: HeuristicKind::Blind,
            optimal_prepass: None,
            max_memory: Some(64 << 10),
            ..PlannerConfig::default()
        };
        let r = plan(&d, &p, &cfg).unwrap();
        assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::Memory }), "{search:?}: {:?}", r.outcome);
    }
    let cancel = Arc::new(AtomicBool::new(true));
    let cfg = PlannerConfig {
        search: SearchKind::Astar,
        heuristic: HeuristicKind::Blind,
        cancel: Some(cancel),
        ..PlannerConfig::default()
    };
    let r = plan(&d, &p, &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::Cancelled }), "{:?}", r.outcome);
}

#[test]
fn time_limit_is_kept() {
    use pddl::planner::{plan, Outcome};
    use std::time::{Duration, Instant};
    let Some(root) = shared("benchmarks") else { return };
    let (d, p) = load_pair(&root.join("visitall/domain.pddl"), &root.join("visitall/p16.pddl"));
    let cfg = PlannerConfig { time_limit: Some(Duration::from_millis(300)), ..PlannerConfig::default() };
    let t = Instant::now();
    let r = plan(&d, &p, &cfg).unwrap();
    // Debug builds are slow; the limit must still hold within a generous margin.
    assert!(t.elapsed() < Duration::from_millis(1500), "{:?}", t.elapsed());
    if let Outcome::Solved(pl) = &r.outcome {
        check_plan(&d, &p, pl).unwrap();
    }
}
