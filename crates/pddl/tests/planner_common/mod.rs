//! Shared by the planner tests: every plan is checked by the crate's validator
//! ([`pddl::validate::validate_plan`], a simulation on the lifted actions that shares no code
//! with the planner's normalization, grounding or search), and loading helpers.
#![allow(dead_code)]

use pddl::ast::{Domain, Problem};
use pddl::planner::{plan, Outcome, Plan, PlanResult, PlannerConfig};
use std::path::Path;

/// The validator's verdict on a planner's plan; with action costs, the validator's independent
/// sum of the costs must be the planner's.
pub fn check_plan(d: &Domain, p: &Problem, plan: &Plan) -> Result<(), String> {
    let v = pddl::validate::validate_plan(d, p, plan);
    if let Some(f) = v.failure {
        return Err(f.message);
    }
    if !plan.unit_cost && v.cost != plan.cost as f64 {
        return Err(format!("the planner says cost {}, the validator {}", plan.cost, v.cost));
    }
    Ok(())
}

/// One row of `tests/data/optimal_plans.tsv`: Fast Downward's optimal A*, run outside the
/// tests (`bench/optimal_reference.py`).
pub struct Reference {
    pub task: String,
    pub length: usize,
    pub cost: u64,
}

pub fn references() -> Vec<Reference> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/optimal_plans.tsv");
    let text = std::fs::read_to_string(&path).unwrap();
    let rows = text.lines().filter(|l| !l.starts_with('#')).skip(1);
    rows.map(|l| {
        let f: Vec<&str> = l.split('\t').collect();
        assert_eq!(f.len(), 4, "{}: {l}", path.display());
        Reference { task: f[0].into(), length: f[1].parse().unwrap(), cost: f[2].parse().unwrap() }
    })
    .collect()
}

pub fn load_pair(dom: &Path, prob: &Path) -> (Domain, Problem) {
    let read = |p: &Path| pddl::source_from_bytes(&p.display().to_string(), &std::fs::read(p).unwrap()).unwrap();
    let d = pddl::parse_domain(&read(dom)).value.expect("domain parses");
    let p = pddl::parse_problem(&read(prob)).value.expect("problem parses");
    (d, p)
}

pub fn parse_texts(dom: &str, prob: &str) -> (Domain, Problem) {
    let d = pddl::parse_domain(&pddl::SourceFile::new("domain.pddl", dom)).value.expect("domain parses");
    let p = pddl::parse_problem(&pddl::SourceFile::new("problem.pddl", prob)).value.expect("problem parses");
    (d, p)
}

/// Plans and checks; returns the plan.
pub fn solve_checked(d: &Domain, p: &Problem, cfg: &PlannerConfig, what: &str) -> (Plan, PlanResult) {
    let r = plan(d, p, cfg).unwrap_or_else(|e| panic!("{what}: planner error {e}"));
    match &r.outcome {
        Outcome::Solved(pl) => {
            if let Err(e) = check_plan(d, p, pl) {
                panic!("{what}: invalid plan: {e}\n{pl}");
            }
            (pl.clone(), r)
        }
        o => panic!("{what}: not solved: {o:?}"),
    }
}

/// A ProDG blocksworld problem with `n` blocks on the table and the goal a tower of the first
/// `tower` (b0 on b1 on ...): big tasks for the limits, of a size the tests choose.
pub fn blocks_on_table(n: usize, tower: usize) -> String {
    let mut s = String::from("(define (problem big) (:domain blocksworld) (:objects robot - robot");
    for i in 0..n {
        s.push_str(&format!(" b{i}"));
    }
    s.push_str(" - block) (:init (handempty robot)");
    for i in 0..n {
        s.push_str(&format!(" (ontable b{i}) (clear b{i})"));
    }
    s.push_str(") (:goal (and");
    for i in 0..tower.saturating_sub(1) {
        s.push_str(&format!(" (on b{i} b{})", i + 1));
    }
    s.push_str(")))");
    s
}

/// A grounded plan checked step by step: applies `ops` from the initial state: the goal holds at the end.
pub fn reaches_goal(task: &pddl::task::Task, ops: &[pddl::task::OpId]) -> bool {
    let mut s = task.init_state();
    let mut next = s.clone();
    for &o in ops {
        if !task.applicable(o, &s) {
            return false;
        }
        task.apply(o, &s, &mut next);
        std::mem::swap(&mut s, &mut next);
    }
    task.is_goal(&s)
}
