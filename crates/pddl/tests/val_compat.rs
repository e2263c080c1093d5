//! The two verdicts on the 300 problems GPT-4 wrote for ProDG, against VAL's recorded verdict.
mod common;

use common::*;
use pddl::{check_sources, Code, Mode};
use std::path::Path;

struct Case {
    domain: String,
    k: u32,
    val_ok: bool,
}

fn cases(root: &Path) -> Vec<Case> {
    let tsv = std::fs::read_to_string(root.join("val_verdicts.tsv")).unwrap();
    tsv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Case { domain: f[0].to_string(), k: f[1].parse().unwrap(), val_ok: f[2] == "1" }
        })
        .collect()
}

fn run(root: &Path, c: &Case, mode: Mode) -> pddl::Report {
    let dom = load(&prodg().join(&c.domain).join("domain.pddl"));
    let prob = load(&root.join(&c.domain).join(format!("problems/problem{}.pddl", c.k)));
    check_sources(&dom, Some(&prob), mode)
}

#[test]
fn val_compat_matches_val_on_all_300() {
    let Some(root) = shared("prodg-gpt4-plain") else { return };
    let cases = cases(&root);
    assert_eq!(cases.len(), 300);
    let mut wrong = Vec::new();
    for c in &cases {
        let r = run(&root, c, Mode::ValCompat);
        // VAL's verdict counts any output at all, warnings too.
        let ours = r.diagnostics.is_empty();
        if ours != c.val_ok {
            let first = r.diagnostics.iter().map(|d| d.short()).collect::<Vec<_>>().join(" | ");
            wrong.push(format!("{} {}: VAL {} ours {} {}", c.domain, c.k, c.val_ok, ours, first));
        }
    }
    assert!(wrong.is_empty(), "{} disagreements:\n{}", wrong.len(), wrong.join("\n"));
}

/// The default verdict differs from VAL's only through the documented leniencies, and by exactly
/// the numbers in crates/pddl/README.md. How 80 comes about: hanoi is the one untyped ProDG
/// domain, and VAL checks no atom of an untyped domain's problem; 80 of GPT-4's hanoi problems
/// name objects they never declare (one of them, problem 35, also leaves `<|endofchunk|>` before
/// the last `)`, a syntax error VAL does not see there either). VAL accepts all 80; the default
/// verdict rejects them. No problem goes the other way: VAL rejects nothing that we accept.
#[test]
fn strict_differs_only_by_documented_leniencies() {
    let Some(root) = shared("prodg-gpt4-plain") else { return };
    let mut unexplained = Vec::new();
    let (mut lenient, mut stricter) = (0, 0);
    for c in &cases(&root) {
        let r = run(&root, c, Mode::Strict);
        // Every problem gets a verdict; every reject is located.
        for d in &r.diagnostics {
            assert!(d.span.start <= d.span.end && (d.span.end as usize) <= d.file.text().len());
        }
        let ours = r.ok();
        if ours == c.val_ok {
            continue;
        }
        if c.val_ok {
            lenient += 1;
        } else {
            stricter += 1;
        }
        // VAL accepts, we reject: only what the untyped hanoi domain lets through.
        let explained = c.val_ok
            && c.domain == "hanoi"
            && r.diagnostics
                .iter()
                .filter(|d| d.is_error())
                .all(|d| matches!(d.code, Code::UndefinedObject | Code::StrayWord));
        if !explained {
            let msgs = r.diagnostics.iter().map(|d| d.short()).collect::<Vec<_>>().join(" | ");
            unexplained.push(format!("{} {}: VAL {} strict {} {}", c.domain, c.k, c.val_ok, ours, msgs));
        }
    }
    eprintln!("strict vs VAL: {lenient} accepted by VAL only, {stricter} rejected by VAL only");
    assert!(unexplained.is_empty(), "{}", unexplained.join("\n"));
    assert_eq!((lenient, stricter), (80, 0), "the counts crates/pddl/README.md states");
}
