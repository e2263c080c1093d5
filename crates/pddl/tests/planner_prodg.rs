//! Every ProDG problem is solved, the plan checks step by step, and plans are short: on these
//! small state spaces the default planner (its optimal pre-pass, or the shortening pass) must
//! reach the optimal length that Fast Downward's optimal A* recorded (`tests/data/optimal_plans.tsv`).
mod common;
mod planner_common;

use common::*;
use pddl::planner::PlannerConfig;
use planner_common::*;
use std::collections::HashMap;

#[test]
fn prodg_all_solved_valid_and_optimal() {
    let cfg = PlannerConfig::default();
    let optimal: HashMap<String, usize> = references().into_iter().map(|r| (r.task, r.length)).collect();
    let mut report = Vec::new();
    for (d, p) in prodg_pairs(&prodg()) {
        let (dom, prob) = load_pair(&d, &p);
        let what = p.strip_prefix(prodg()).unwrap().display().to_string();
        let (plan, r) = solve_checked(&dom, &prob, &cfg, &what);
        let task = format!("prodg/{}", what.replace("/problems/", "/").trim_end_matches(".pddl"));
        let best = optimal[&task];
        report.push(format!("{what}: {} steps (optimal {best}), {:.1} ms", plan.steps.len(), r.stats.total_ms));
        assert_eq!(plan.steps.len(), best, "{what}: the default plan is not of the optimal length");
    }
    eprintln!("{}", report.join("\n"));
}

/// A fixed configuration gives the same plan and the same search counters on every run, also
/// while another thread keeps a core busy: the pre-pass and the shortening pass have budgets of
/// work (states, generated successors), not of time.
#[test]
fn same_configuration_same_result_under_load() {
    use pddl::planner::Budget;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let stop = Arc::new(AtomicBool::new(false));
    let busy = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut x = 0u64;
            while !stop.load(Ordering::Relaxed) {
                x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
            }
        })
    };
    // The default, and a pre-pass budget too small for the big hanoi problems, so that the
    // greedy search and the shortening pass run too.
    let small =
        PlannerConfig { optimal_prepass: Some(Budget { states: 500, generated: 1500 }), ..PlannerConfig::default() };
    for cfg in [PlannerConfig::default(), small] {
        for (d, p) in prodg_pairs(&prodg()) {
            let (dom, prob) = load_pair(&d, &p);
            let what = p.strip_prefix(prodg()).unwrap().display().to_string();
            let (first, r1) = solve_checked(&dom, &prob, &cfg, &what);
            for _ in 0..2 {
                let (again, r2) = solve_checked(&dom, &prob, &cfg, &what);
                assert_eq!(first, again, "{what}: a different plan");
                let counters = |r: &pddl::planner::PlanResult| {
                    let s = &r.stats.search;
                    (s.expanded, s.generated, s.evaluated, s.states, r.stats.raw_plan_length)
                };
                assert_eq!(counters(&r1), counters(&r2), "{what}: different search counters");
            }
        }
    }
    stop.store(true, Ordering::Relaxed);
    busy.join().unwrap();
}
