//! `domain NUL problem` → `check_sources` in both modes: no panic, every diagnostic located, and
//! a definition rejected only with an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../src/located.rs"]
mod located;

fuzz_target!(|data: &[u8]| {
    // No NUL: the whole input is the domain and there is no problem.
    let (dom, prob) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let read = |name: &str, bytes: &[u8]| match pddl::source_from_bytes(name, bytes) {
        Ok(f) => Some(f),
        Err(d) => {
            located::check(&[d]);
            None
        }
    };
    let Some(d) = read("domain.pddl", dom) else { return };
    let p = match prob {
        Some(b) => match read("problem.pddl", b) {
            Some(p) => Some(p),
            None => return,
        },
        None => None,
    };
    let modes = [pddl::Mode::Strict, pddl::Mode::ValCompat];
    for opts in modes
        .into_iter()
        .map(pddl::CheckOptions::from)
        .chain([pddl::CheckOptions { strict: true, ..Default::default() }])
    {
        let r = pddl::check_sources_with(&d, p.as_ref(), opts);
        assert!(r.domain.is_some() || !r.ok(), "domain rejected without an error");
        // VAL says nothing about a problem that does not parse when the domain has no
        // `(:types ...)` (src/check/val.rs): only there may a lost problem pass.
        let val_blind = opts.mode == pddl::Mode::ValCompat && r.domain.as_ref().is_some_and(|d| d.types.is_empty());
        assert!(p.is_none() || r.problem.is_some() || !r.ok() || val_blind, "problem rejected without an error");
        located::check(&r.diagnostics);
    }
});
