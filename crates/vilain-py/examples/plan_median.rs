//! The Rust side of `bench/python_overhead.py`: `pddl::planner::plan_sources` (what
//! `vilain.plan` calls) on in-memory sources, the median of N calls per problem, in µs.
//!
//! `cargo run --release -p vilain-py --example plan_median -- REPS DOMAIN PROBLEM [DOMAIN PROBLEM ...]`
//! prints one JSON object `{"PROBLEM": median_us, ...}`.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((reps, pairs)) = args.split_first() else {
        eprintln!("usage: plan_median REPS DOMAIN PROBLEM [DOMAIN PROBLEM ...]");
        std::process::exit(2);
    };
    let reps: usize = reps.parse().unwrap_or(20).max(1);
    let read = |p: &str| match std::fs::read_to_string(p) {
        Ok(t) => pddl::SourceFile::new(p, t),
        Err(e) => {
            eprintln!("cannot read {p}: {e}");
            std::process::exit(2);
        }
    };
    let config = pddl::planner::PlannerConfig::default();
    let mut out = serde_json::Map::new();
    for pair in pairs.chunks(2) {
        let [d, p] = pair else { break };
        let (d, p) = (read(d), read(p));
        let mut times: Vec<f64> = (0..reps)
            .map(|_| {
                let t = Instant::now();
                let r = pddl::planner::plan_sources(&d, &p, &config);
                let us = t.elapsed().as_secs_f64() * 1e6;
                std::hint::black_box(r.is_ok());
                us
            })
            .collect();
        times.sort_by(f64::total_cmp);
        out.insert(p.name().to_string(), serde_json::json!(times[times.len() / 2]));
    }
    println!("{}", serde_json::Value::Object(out));
}
