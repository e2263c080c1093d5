//! Runs the planner on every benchmark task (or those whose path contains FILTER) with a
//! per-task time limit and prints one line per task plus coverage per domain.
//!
//! cargo run --release -p pddl --example planner_corpus -- [ROOT] [LIMIT_S] [FILTER] [SEARCH] [HEURISTIC]
#[path = "../tests/common/mod.rs"]
mod common;

use pddl::planner::{plan, Outcome, PlannerConfig};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let root = a.get(1).cloned().unwrap_or_else(|| "../shared/benchmarks".into());
    let limit: f64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let filter = a.get(3).cloned().unwrap_or_default();
    let mut cfg = PlannerConfig { time_limit: Some(Duration::from_secs_f64(limit)), ..PlannerConfig::default() };
    if let Some(s) = a.get(4).and_then(|s| pddl::search::SearchKind::parse(s)) {
        cfg.search = s;
    }
    if let Some(h) = a.get(5).and_then(|s| pddl::heuristic::HeuristicKind::parse(s)) {
        cfg.heuristic = h;
    }
    if std::env::var("NOPREF").is_ok() {
        cfg.preferred = false;
    }
    if std::env::var("NOPREPASS").is_ok() {
        cfg.optimal_prepass = None;
    }
    if std::env::var("NOIMPROVE").is_ok() {
        cfg.improve = false;
    }
    let mut per: BTreeMap<String, (usize, usize, f64)> = BTreeMap::new();
    let t_all = Instant::now();
    for (dom, prob) in pairs(Path::new(&root)) {
        if !prob.display().to_string().contains(&filter) {
            continue;
        }
        let mut dir = prob.parent().unwrap();
        if dir.ends_with("problems") {
            dir = dir.parent().unwrap();
        }
        let dname = dir.file_name().unwrap().to_string_lossy().to_string();
        let t = Instant::now();
        let df = pddl::source_from_bytes("d", &std::fs::read(&dom).unwrap()).unwrap();
        let pf = pddl::source_from_bytes("p", &std::fs::read(&prob).unwrap()).unwrap();
        let d = pddl::parse_domain(&df).value.unwrap();
        let p = pddl::parse_problem(&pf).value.unwrap();
        let parse_ms = t.elapsed().as_secs_f64() * 1e3;
        let r = plan(&d, &p, &cfg);
        let wall = t.elapsed().as_secs_f64();
        let e = per.entry(dname.clone()).or_default();
        e.1 += 1;
        let line = match r {
            Err(err) => format!("ERROR {err}"),
            Ok(r) => {
                let s = &r.stats;
                let what = match &r.outcome {
                    Outcome::Solved(pl) => {
                        e.0 += 1;
                        e.2 += wall;
                        format!(
                            "solved len {} cost {} (raw {})",
                            pl.steps.len(),
                            pl.cost,
                            s.raw_plan_length.unwrap_or(0)
                        )
                    }
                    Outcome::Unsolvable(x) => format!("UNSOLVABLE {}", x.summary),
                    Outcome::LimitReached { limit } => format!("LIMIT {limit:?}"),
                };
                format!(
                    "{what} | parse {parse_ms:.1} norm {:.1} ground {:.1} prepass {:.1} search {:.1} improve {:.1} ms | facts {} ops {} exp {} eval {} dead {} ({:.0} exp/s)",
                    s.normalize_ms, s.ground_ms, s.prepass_ms, s.search.search_ms, s.improve_ms, s.facts, s.operators, s.search.expanded, s.search.evaluated, s.search.dead_ends, s.expansions_per_s
                )
            }
        };
        println!("{dname}/{} {:.3}s {line}", prob.file_name().unwrap().to_string_lossy(), wall);
    }
    let (mut s, mut n) = (0, 0);
    println!("\ncoverage per domain (limit {limit}s):");
    for (d, (solved, total, t)) in &per {
        println!("  {d:20} {solved:3}/{total:<3} solved-time {t:.2}s");
        s += solved;
        n += total;
    }
    println!("  total                {s}/{n}  wall {:.1}s", t_all.elapsed().as_secs_f64());
}

/// The benchmark corpus layout, or ProDG's (a folder with `problems/` inside).
fn pairs(root: &Path) -> Vec<(PathBuf, PathBuf)> {
    if root.join("cooking/problems").is_dir() {
        common::prodg_pairs(root)
    } else {
        common::benchmark_pairs(root)
    }
}
