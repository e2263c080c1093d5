//! Every ProDG problem is solved, the plan checks step by step, and plans are short: on these
//! small state spaces the default planner's shortening pass must reach the optimal length
//! (computed here by A* with h_max), which is never longer than LAMA-first's.
mod common;
mod planner_common;

use common::*;
use pddl::heuristic::HeuristicKind;
use pddl::planner::{PlannerConfig, SearchKind};
use planner_common::*;

#[test]
fn prodg_all_solved_valid_and_short() {
    let cfg = PlannerConfig::default();
    let opt = PlannerConfig { search: SearchKind::Astar, heuristic: HeuristicKind::Max, ..PlannerConfig::default() };
    let mut report = Vec::new();
    for (d, p) in prodg_pairs(&prodg()) {
        let (dom, prob) = load_pair(&d, &p);
        let what = p.strip_prefix(prodg()).unwrap().display().to_string();
        let (plan, r) = solve_checked(&dom, &prob, &cfg, &what);
        let (best, _) = solve_checked(&dom, &prob, &opt, &what);
        report.push(format!(
            "{what}: {} steps (optimal {}), {:.1} ms",
            plan.steps.len(),
            best.steps.len(),
            r.stats.total_ms
        ));
        assert!(
            plan.steps.len() <= best.steps.len(),
            "{what}: {} steps, optimal {}",
            plan.steps.len(),
            best.steps.len()
        );
    }
    eprintln!("{}", report.join("\n"));
}
