//! Planner benchmarks: end to end (normalize + ground + search + shortening) on ProDG problems
//! and corpus tasks, grounding alone, and one FF evaluation.
//!
//! cargo bench -p pddl --bench planner

use criterion::{criterion_group, criterion_main, Criterion};
use pddl::heuristic::{CostMode, Heuristic, HeuristicKind};
use pddl::planner::{plan, Outcome, PlannerConfig};
use pddl::{Domain, Problem};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(dom: &Path, prob: &Path) -> Option<(Domain, Problem)> {
    let read = |p: &Path| pddl::source_from_bytes(&p.display().to_string(), &std::fs::read(p).ok()?).ok();
    let d = pddl::parse_domain(&read(dom)?).value?;
    let p = pddl::parse_problem(&read(prob)?).value?;
    Some((d, p))
}

fn tasks() -> Vec<(String, Domain, Problem)> {
    let mut out = Vec::new();
    let prodg = root().join("data/prodg");
    for (dom, k) in [("blocksworld", 9), ("cooking", 7), ("hanoi", 7), ("hanoi", 8)] {
        let d = prodg.join(dom);
        if let Some((a, b)) = load(&d.join("domain.pddl"), &d.join(format!("problems/problem{k}.pddl"))) {
            out.push((format!("prodg/{dom}/problem{k}"), a, b));
        }
    }
    let bench = root().join("../shared/benchmarks");
    for (dom, inst) in [("logistics", "p10"), ("elevators", "p05"), ("miconic-fulladl", "p08"), ("depots", "p04")] {
        let d = bench.join(dom);
        if let Some((a, b)) = load(&d.join("domain.pddl"), &d.join(format!("{inst}.pddl"))) {
            out.push((format!("{dom}/{inst}"), a, b));
        }
    }
    out
}

fn end_to_end(c: &mut Criterion) {
    let cfg = PlannerConfig::default();
    let mut g = c.benchmark_group("plan");
    g.sample_size(10);
    for (name, d, p) in tasks() {
        g.bench_function(&name, |b| {
            b.iter(|| {
                let r = plan(black_box(&d), black_box(&p), &cfg).unwrap();
                assert!(matches!(r.outcome, Outcome::Solved(_)));
            })
        });
    }
    g.finish();
}

fn grounding(c: &mut Criterion) {
    let mut g = c.benchmark_group("ground");
    for (name, d, p) in tasks() {
        g.bench_function(&name, |b| {
            b.iter(|| {
                let n = pddl::normalize::normalize(black_box(&d), black_box(&p)).unwrap();
                pddl::ground::ground(&n).unwrap().task.ops.len()
            })
        });
    }
    g.finish();
}

fn ff_eval(c: &mut Criterion) {
    let mut g = c.benchmark_group("ff-init");
    for (name, d, p) in tasks() {
        let n = pddl::normalize::normalize(&d, &p).unwrap();
        let task = pddl::ground::ground(&n).unwrap().task;
        let mut h = Heuristic::new(&task, HeuristicKind::Ff, CostMode::Unit);
        let s0 = task.init_state();
        g.bench_function(&name, |b| b.iter(|| h.eval(&task, black_box(&s0), None)));
    }
    g.finish();
}

criterion_group!(benches, end_to_end, grounding, ff_eval);
criterion_main!(benches);
