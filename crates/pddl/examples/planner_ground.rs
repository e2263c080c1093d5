//! Grounds every benchmark task and prints sizes and times (development aid).
#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use std::time::Instant;

fn main() {
    let root = std::env::args().nth(1).unwrap_or_else(|| "../shared/benchmarks".into());
    let filter = std::env::args().nth(2).unwrap_or_default();
    for (dom, p) in common::benchmark_pairs(Path::new(&root)) {
        if p.display().to_string().contains(&filter) {
            run(&dom, &p);
        }
    }
}

fn run(dom: &Path, prob: &Path) {
    let t = Instant::now();
    let df = pddl::source_from_bytes("d", &std::fs::read(dom).unwrap()).unwrap();
    let pf = pddl::source_from_bytes("p", &std::fs::read(prob).unwrap()).unwrap();
    let d = pddl::parse_domain(&df).value.unwrap();
    let p = pddl::parse_problem(&pf).value.unwrap();
    let n = match pddl::normalize::normalize(&d, &p) {
        Ok(n) => n,
        Err(e) => {
            println!("{}: ERROR {e}", prob.display());
            return;
        }
    };
    match pddl::ground::ground(&n) {
        Ok(g) => println!(
            "{}: atoms {} inst {} facts {} ops {} explore {:.1}ms inst {:.1}ms total {:.1}ms",
            prob.display(),
            g.stats.reachable_atoms,
            g.stats.action_instances,
            g.stats.facts,
            g.stats.operators,
            g.stats.explore_ms,
            g.stats.instantiate_ms,
            t.elapsed().as_secs_f64() * 1e3
        ),
        Err(e) => println!("{}: ERROR {e}", prob.display()),
    }
}
