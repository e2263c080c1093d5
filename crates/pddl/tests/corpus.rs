//! Every real file we know of reads and checks cleanly.
mod common;

use common::*;

fn assert_clean(dom: &std::path::Path, prob: &std::path::Path) {
    let d = load(dom);
    let p = load(prob);
    let report = pddl::check_sources(&d, Some(&p), pddl::Mode::Strict);
    let errs: Vec<String> = report.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.short()).collect();
    assert!(errs.is_empty(), "{}:\n{}", prob.display(), errs.join("\n"));
    assert!(report.domain.is_some() && report.problem.is_some());
}

#[test]
fn prodg_parses() {
    for (d, p) in prodg_pairs(&prodg()) {
        assert_clean(&d, &p);
    }
}

#[test]
fn benchmarks_parse() {
    let Some(root) = shared("benchmarks") else { return };
    let pairs = benchmark_pairs(&root);
    assert_eq!(pairs.len(), 310);
    for (d, p) in pairs {
        assert_clean(&d, &p);
    }
}
