//! Times heuristic evaluations on the initial state of one task (development aid).
//! cargo run --release -p pddl --example planner_heval -- DOMAIN PROBLEM [N]
use pddl::heuristic::{CostMode, Heuristic, HeuristicKind};
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let read = |p: &str| pddl::source_from_bytes(p, &std::fs::read(p).unwrap()).unwrap();
    let d = pddl::parse_domain(&read(&a[1])).value.unwrap();
    let p = pddl::parse_problem(&read(&a[2])).value.unwrap();
    let n: usize = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    let g = pddl::ground::ground(&norm).unwrap();
    if std::env::var("WALK").is_ok() {
        walk(&g.task);
        return;
    }
    if let Ok(f) = std::env::var("ADDERS") {
        dump_adders(&g.task, &f);
        return;
    }
    let s0 = g.task.init_state();
    for kind in [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Max] {
        let mut h = Heuristic::new(&g.task, kind, CostMode::Unit);
        let t = Instant::now();
        let mut v = 0;
        for _ in 0..n {
            v = h.eval(&g.task, &s0, None);
        }
        let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
        println!("{kind:?}: h = {v}, {us:.1} us/eval, relaxed (ops, pre entries, facts) = {:?}", h.relaxed_size());
    }
}

/// Random walk: every state of hanoi-like reversible tasks must have finite h.
#[allow(dead_code)]
pub fn walk(task: &pddl::task::Task) {
    let succ = pddl::search::succ::SuccessorGenerator::new(task);
    let mut h = Heuristic::new(task, HeuristicKind::Ff, CostMode::Unit);
    let mut hm = Heuristic::new(task, HeuristicKind::Max, CostMode::Unit);
    let mut s = task.init_state();
    let mut n = s.clone();
    let mut ops = Vec::new();
    let mut seed = 12345u64;
    for step in 0..2000 {
        let v = h.eval(task, &s, None);
        let m = hm.eval(task, &s, None);
        if v >= pddl::heuristic::INF || m >= pddl::heuristic::INF {
            let facts: Vec<&str> = (0..task.fact_names.len())
                .filter(|&f| pddl::task::bit(&s, f as u32))
                .map(|f| task.fact_names[f].as_str())
                .collect();
            println!("step {step}: ff {v} max {m} in {facts:?}");
            return;
        }
        succ.applicable(task, &s, &mut ops);
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let o = ops[(seed >> 33) as usize % ops.len()];
        task.apply(o, &s, &mut n);
        std::mem::swap(&mut s, &mut n);
    }
    println!("walk: no dead ends");
}

#[allow(dead_code)]
pub fn dump_adders(task: &pddl::task::Task, fact: &str) {
    for (i, o) in task.ops.iter().enumerate() {
        if o.add.iter().any(|&f| task.fact_names[f as usize] == fact) {
            let pre: Vec<&str> = o.pre.pos.iter().map(|&f| task.fact_names[f as usize].as_str()).collect();
            println!("op {i} {} pre {pre:?} neg {:?} formula {:?}", task.op_name(i as u32), o.pre.neg, o.pre.formula);
        }
    }
}
