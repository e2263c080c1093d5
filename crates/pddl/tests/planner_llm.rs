//! The planner on real LLM output: GPT-4's 300 ProDG problem descriptions (undeclared objects,
//! wrong predicates, missing facts). Never a panic; every plan checks; and no problem that Fast
//! Downward solved (VAL's plan_ok) is ever claimed unsolvable.
mod common;
mod planner_common;

use common::*;
use pddl::planner::{Outcome, PlannerConfig};
use pddl::{plan_sources, SourcesError};
use planner_common::*;
use std::time::Duration;

#[test]
fn gpt4_problems() {
    let Some(root) = shared("prodg-gpt4-plain") else { return };
    let verdicts = std::fs::read_to_string(root.join("val_verdicts.tsv")).unwrap();
    let cfg = PlannerConfig { time_limit: Some(Duration::from_secs(5)), ..PlannerConfig::default() };
    let (mut solved, mut unsolvable, mut rejected, mut limit) = (0, 0, 0, 0);
    for line in verdicts.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let (dom, k, plan_ok) = (f[0], f[1], f[3] == "1");
        let dpath = prodg().join(dom).join("domain.pddl");
        let ppath = root.join(dom).join(format!("problems/problem{k}.pddl"));
        let (d, p) = (load(&dpath), load(&ppath));
        let what = format!("{dom}/problem{k}");
        match plan_sources(&d, &p, &cfg) {
            Ok(r) => match r.outcome {
                Outcome::Solved(pl) => {
                    let (dd, pp) = load_pair(&dpath, &ppath);
                    check_plan(&dd, &pp, &pl).unwrap_or_else(|e| panic!("{what}: invalid plan: {e}\n{pl}"));
                    solved += 1;
                }
                Outcome::Unsolvable(e) => {
                    assert!(!plan_ok, "{what}: FD found a valid plan, but we claim: {e}");
                    assert!(!e.summary.is_empty());
                    unsolvable += 1;
                }
                Outcome::LimitReached { .. } => limit += 1,
            },
            Err(SourcesError::Diagnostics(ds)) => {
                assert!(!ds.is_empty(), "{what}");
                rejected += 1;
            }
            Err(SourcesError::Planner { .. }) => rejected += 1,
        }
    }
    eprintln!("solved {solved}, proved unsolvable {unsolvable}, rejected as input errors {rejected}, limit {limit}");
    assert_eq!(solved + unsolvable + rejected + limit, 300, "every recorded problem is judged");
    assert_eq!(limit, 0);
}
