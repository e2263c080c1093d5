//! Locations of the data the integration tests read.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repo root")
}

/// The ProDG copy shipped in the repository.
pub fn prodg() -> PathBuf {
    repo_root().join("data/prodg")
}

/// `../shared/<name>` beside the checkout, or `None` (the test skips, saying why). Under CI
/// (the `CI` variable set) the data must be there: a missing copy fails the test instead of
/// letting it pass without having run.
pub fn shared(name: &str) -> Option<PathBuf> {
    let p = repo_root().join("../shared").join(name);
    if p.is_dir() {
        return Some(p);
    }
    let why = format!("{} not found (the shared data sits beside the checkout)", p.display());
    assert!(std::env::var_os("CI").is_none(), "CI is set and {why}");
    eprintln!("skipping: {why}");
    None
}

/// (domain file, problem file) for every instance of the benchmark corpus.
pub fn benchmark_pairs(root: &Path) -> Vec<(PathBuf, PathBuf)> {
    let mut out = Vec::new();
    let mut domains: Vec<_> = std::fs::read_dir(root).unwrap().flatten().filter(|e| e.path().is_dir()).collect();
    domains.sort_by_key(|e| e.path());
    for d in domains {
        let mut files: Vec<PathBuf> = std::fs::read_dir(d.path())
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                let n = p.file_name().unwrap().to_string_lossy();
                n.starts_with('p') && n.ends_with(".pddl") && !n.contains("domain")
            })
            .collect();
        files.sort();
        for p in files {
            let stem = p.file_stem().unwrap().to_string_lossy().to_string();
            let own = d.path().join(format!("{stem}-domain.pddl"));
            let dom = if own.exists() { own } else { d.path().join("domain.pddl") };
            out.push((dom, p));
        }
    }
    out
}

/// (domain file, problem file) for the 30 ProDG problems.
pub fn prodg_pairs(root: &Path) -> Vec<(PathBuf, PathBuf)> {
    let mut out = Vec::new();
    for dom in ["blocksworld", "cooking", "hanoi"] {
        for k in 1..=10 {
            out.push((root.join(dom).join("domain.pddl"), root.join(dom).join(format!("problems/problem{k}.pddl"))));
        }
    }
    out
}

pub fn load(path: &Path) -> pddl::SourceFile {
    let bytes = std::fs::read(path).unwrap();
    pddl::source_from_bytes(&path.display().to_string(), &bytes).unwrap()
}

/// A ProDG blocksworld problem grown to `blocks` blocks with four init atoms per block: the shape
/// of a large real problem, valid against the shipped domain.
pub fn large_problem(blocks: usize) -> String {
    let mut s = String::with_capacity(blocks * 200);
    s.push_str("(define (problem blocksworld-large)\n    (:domain blocksworld)\n    (:objects\n");
    for i in 0..blocks {
        writeln!(s, "        wooden_block_{i:08} - block").unwrap();
    }
    s.push_str("        robot - robot\n    )\n    (:init\n        (handempty robot)\n");
    for i in 0..blocks {
        let next = (i + 1) % blocks;
        writeln!(s, "        (ontable wooden_block_{i:08})\n        (clear wooden_block_{i:08})").unwrap();
        writeln!(s, "        (on wooden_block_{i:08} wooden_block_{next:08})\n        (holding wooden_block_{i:08})")
            .unwrap();
    }
    s.push_str(
        "    )\n    (:goal (and (on wooden_block_00000001 wooden_block_00000000) (clear wooden_block_00000001)))\n)\n",
    );
    s
}
