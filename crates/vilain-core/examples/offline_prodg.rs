//! The offline chain (no LLM) on ProDG's 30 problems with the annotated boxes: per domain,
//! R_syntax, R_plan (plan found and validated), exact matches of O, I, G and all three against
//! the ground truth, goals that hold the whole ground-truth goal (a superset: what R_part and
//! R_all count; blocksworld 3's ground truth adds its towers' tops `clear`, which its instruction
//! does not say), and
//! the chain's time per problem without process start-up (the domain and knowledge file read
//! and checked once, as a robot stack holds one interpreter).
//!
//!     cargo run --release -p vilain-core --example offline_prodg [-- REPEATS]
//!
//! Times are the median over REPEATS (default 20) runs of each problem, in-process.

use std::collections::BTreeSet;
use std::path::Path;
use std::time::Instant;
use vilain_core::{InterpretOptions, Interpreter, Knowledge, Scene, Verdict};

fn parts(text: &str) -> Option<[BTreeSet<String>; 3]> {
    let src = pddl::SourceFile::new("p.pddl", text.to_string());
    let p = pddl::parse_problem(&src).value?;
    let objects =
        p.objects.iter().map(|o| format!("{} {:?}", o.name.key(), o.ty.as_ref().map(|t| t.names()[0].key()))).collect();
    let init = p
        .init
        .iter()
        .filter_map(|e| match e {
            pddl::ast::InitElement::Atom(a) => Some(pddl::print::atom_to_string(a).to_ascii_lowercase()),
            _ => None,
        })
        .collect();
    let mut goal = BTreeSet::new();
    let mut stack: Vec<pddl::ast::Condition> = p.goal.into_iter().collect();
    while let Some(c) = stack.pop() {
        match c {
            pddl::ast::Condition::And(v, _) => stack.extend(v),
            pddl::ast::Condition::Atom(a) => {
                goal.insert(pddl::print::atom_to_string(&a).to_ascii_lowercase());
            }
            other => {
                goal.insert(pddl::print::condition_to_line(&other));
            }
        }
    }
    Some([objects, init, goal])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

fn main() {
    let repeats: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(20);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    println!("| domain | R_syntax | R_plan | O exact | I exact | G exact | all exact | G ⊇ truth | all (G ⊇) | estimate ms (median, max) | chain ms (median, max) |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for name in ["cooking", "blocksworld", "hanoi"] {
        let dir = root.join("data/prodg").join(name);
        let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(dir.join("domain.pddl")).unwrap());
        let knowledge = Knowledge::load(&root.join(format!("knowledge/{name}.toml"))).unwrap();
        // No LLM: the interpreter's offline configuration, the domain checked once.
        let interpreter = Interpreter::new(domain, knowledge, None, InterpretOptions::default()).unwrap();
        let (mut syntax, mut planned, mut exact, mut all) = (0, 0, [0; 3], 0);
        let (mut holds, mut all_holds) = (0, 0);
        let (mut est, mut chain) = (Vec::new(), Vec::new());
        let mut failures = Vec::new();
        for n in 1..=10 {
            let scene = Scene::load(&dir.join(format!("annotated_bboxes/problem{n}.json"))).unwrap();
            let text = std::fs::read_to_string(dir.join(format!("instructions/problem{n}.txt"))).unwrap();
            let truth =
                parts(&std::fs::read_to_string(dir.join(format!("problems/problem{n}.pddl"))).unwrap()).unwrap();
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..repeats.max(1) {
                let t = Instant::now();
                let r = interpreter.interpret_blocking(&scene, &text);
                times.push(t.elapsed().as_secs_f64() * 1e3);
                last = Some(r);
            }
            match last.expect("ran at least once") {
                Err(e) => failures.push(format!("{name} {n}: [{}] {e}", e.code())),
                Ok(out) => {
                    syntax += 1;
                    est.push(out.timings.estimate_ms);
                    chain.push(median(times));
                    if out.verdict == Verdict::Solved && out.validation.as_ref().is_some_and(|v| v.valid) {
                        planned += 1;
                    }
                    let got = parts(&out.problem).expect("the chain's problem parses");
                    let same: Vec<bool> = (0..3).map(|i| got[i] == truth[i]).collect();
                    for i in 0..3 {
                        exact[i] += usize::from(same[i]);
                    }
                    all += usize::from(same.iter().all(|s| *s));
                    let superset = got[2].is_superset(&truth[2]);
                    holds += usize::from(superset);
                    all_holds += usize::from(same[0] && same[1] && superset);
                }
            }
        }
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        println!(
            "| {name} | {:.2} | {:.2} | {}/10 | {}/10 | {}/10 | {:.2} | {holds}/10 | {:.2} | {:.2}, {:.2} | {:.2}, {:.2} |",
            syntax as f64 / 10.0,
            planned as f64 / 10.0,
            exact[0],
            exact[1],
            exact[2],
            all as f64 / 10.0,
            all_holds as f64 / 10.0,
            median(est.clone()),
            max(&est),
            median(chain.clone()),
            max(&chain)
        );
        for f in failures {
            println!("  no problem: {f}");
        }
    }
}
