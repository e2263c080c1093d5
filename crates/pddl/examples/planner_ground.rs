//! Grounds every benchmark task and prints sizes and times (development aid).
use std::path::Path;
use std::time::Instant;

fn main() {
    let root = std::env::args().nth(1).unwrap_or_else(|| "../shared/benchmarks".into());
    let filter = std::env::args().nth(2).unwrap_or_default();
    let mut dirs: Vec<_> =
        std::fs::read_dir(&root).unwrap().flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect();
    dirs.sort();
    for d in dirs {
        let mut probs: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                let n = p.file_name().unwrap().to_string_lossy().to_string();
                n.starts_with('p') && !n.contains("domain") && n.ends_with(".pddl")
            })
            .collect();
        probs.sort();
        for p in probs {
            if !p.display().to_string().contains(&filter) {
                continue;
            }
            let stem = p.file_stem().unwrap().to_string_lossy().to_string();
            let own = d.join(format!("{stem}-domain.pddl"));
            let dom = if own.exists() { own } else { d.join("domain.pddl") };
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
