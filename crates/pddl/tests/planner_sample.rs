//! One small instance of every benchmark domain (all 21, ADL and action costs included) is
//! solved by the default configuration, and the plan checks step by step. The whole corpus
//! runs in release with `cargo run --release -p pddl --example planner_corpus`.
mod common;
mod planner_common;

use common::*;
use pddl::planner::PlannerConfig;
use planner_common::*;

#[test]
fn one_instance_per_domain() {
    let Some(root) = shared("benchmarks") else { return };
    let pairs = benchmark_pairs(&root);
    let mut domains: Vec<String> = Vec::new();
    let cfg = PlannerConfig::default();
    for (d, p) in &pairs {
        let dom = p.parent().unwrap().file_name().unwrap().to_string_lossy().to_string();
        if domains.contains(&dom) || !p.ends_with("p02.pddl") {
            continue;
        }
        domains.push(dom.clone());
        let (dd, pp) = load_pair(d, p);
        let (plan, r) = solve_checked(&dd, &pp, &cfg, &format!("{dom}/p02"));
        eprintln!("{dom}/p02: {} steps, cost {}, {:.1} ms", plan.steps.len(), plan.cost, r.stats.total_ms);
    }
    assert_eq!(domains.len(), 21);
}

/// The default leaves out the improving search after a greedy plan when the optimal pre-pass
/// already ran out of a larger budget (it could find nothing): the plans are those of the same
/// configuration without the pre-pass, whose improving search runs in full. On the p02
/// to p04 of the STRIPS domains that outgrow the pre-pass.
#[test]
fn leaving_out_the_improving_search_after_the_prepass_keeps_every_plan() {
    let Some(root) = shared("benchmarks") else { return };
    let with = PlannerConfig::default();
    let without = PlannerConfig { optimal_prepass: None, ..PlannerConfig::default() };
    let mut compared = 0;
    for dom in ["blocks", "depots", "ferry", "gripper", "logistics", "miconic"] {
        for n in ["p02", "p03", "p04"] {
            let (d, p) = load_pair(&root.join(dom).join("domain.pddl"), &root.join(dom).join(format!("{n}.pddl")));
            let what = format!("{dom}/{n}");
            let (a, ra) = solve_checked(&d, &p, &with, &what);
            if ra.stats.prepass_ms == 0.0 {
                continue; // the pre-pass decided it: its plan is optimal, not comparable
            }
            let (b, _) = solve_checked(&d, &p, &without, &what);
            assert_eq!(a, b, "{what}: the plans differ");
            compared += 1;
        }
    }
    assert!(compared >= 6, "only {compared} tasks outgrew the pre-pass");
}

/// The least the whole-corpus run must solve at 10 s per task: the default solved 308 at the
/// commit that runs LAMA within a budget before the width stages (`bench/compare.py`, quiet
/// machine, load 0.7-1.1), less 3 for noise, the spread of coverage seen between runs at load
/// 1-3 (306-308). Under heavy load (6-10 on 2 cores) runs have solved 303: run it quiet.
const MIN_SOLVED_AT_10S: usize = 305;

/// The whole corpus with a 10 s limit per task, every plan checked, at least
/// [`MIN_SOLVED_AT_10S`] solved, none claimed unsolvable: run in release,
/// `cargo test --release -p pddl --test planner_sample -- --ignored --nocapture`.
#[test]
#[ignore]
fn whole_corpus_plans_are_valid() {
    use pddl::planner::{plan, Outcome};
    let Some(root) = shared("benchmarks") else { return };
    let cfg = PlannerConfig { time_limit: Some(std::time::Duration::from_secs(10)), ..PlannerConfig::default() };
    let (mut solved, mut total) = (0, 0);
    for (d, p) in benchmark_pairs(&root) {
        let (dd, pp) = load_pair(&d, &p);
        total += 1;
        let what = p.strip_prefix(&root).unwrap().display().to_string();
        match plan(&dd, &pp, &cfg).unwrap_or_else(|e| panic!("{what}: {e}")).outcome {
            Outcome::Solved(pl) => {
                check_plan(&dd, &pp, &pl).unwrap_or_else(|e| panic!("{what}: invalid plan: {e}"));
                solved += 1;
            }
            Outcome::Unsolvable(e) => panic!("{what}: claimed unsolvable: {e}"),
            Outcome::LimitReached { .. } => eprintln!("{what}: limit reached"),
        }
    }
    eprintln!("solved {solved}/{total}, every plan valid");
    assert_eq!(total, 310);
    // A regression floor 4-5 below what bench/compare.py measures for the default (308 at 10 s,
    // load 1.4-1.7: bench/results/portfolio-prune-default-fd-corpus-10s_cfff897.md; 307 with
    // RHW landmarks in its lama stage, 306 without, both in one run at load 1.0-1.9:
    // bench/results/default-rhw-ab-10s_cd8417a.md): a few tasks finish at 2-10 s (blocks-typed
    // p13, hanoi p12, satellite p16), so a loaded machine may lose them.
    assert!(solved >= MIN_SOLVED_AT_10S, "solved {solved}/{total}, fewer than {MIN_SOLVED_AT_10S}");
}
