//! Raw bytes as an IPC plan file for ProDG's cooking problem 1 → `parse_plan` → `validate_in`:
//! no panic, every diagnostic located (a rejected plan's failure included), and a plan called
//! valid has no failure.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

#[path = "../src/located.rs"]
mod located;

fn task() -> &'static (pddl::Domain, pddl::Problem) {
    static TASK: OnceLock<(pddl::Domain, pddl::Problem)> = OnceLock::new();
    TASK.get_or_init(|| {
        let read = |name: &str, text: &str| pddl::source_from_bytes(name, text.as_bytes()).unwrap();
        let d = read("domain.pddl", include_str!("../../../../data/prodg/cooking/domain.pddl"));
        let p = read("problem.pddl", include_str!("../../../../data/prodg/cooking/problems/problem1.pddl"));
        (pddl::parse_domain(&d).value.unwrap(), pddl::parse_problem(&p).value.unwrap())
    })
}

fuzz_target!(|data: &[u8]| {
    let (domain, problem) = task();
    let file = match pddl::source_from_bytes("plan", data) {
        Ok(f) => f,
        Err(d) => return located::check(&[d]),
    };
    match pddl::validate::parse_plan(&file) {
        Err(diags) => {
            assert!(!diags.is_empty(), "plan rejected without a diagnostic");
            located::check(&diags);
        }
        Ok(steps) => {
            let v = pddl::validate::validate_in(domain, problem, &file, &steps);
            assert_eq!(v.valid, v.failure.is_none(), "{v:?}");
            if let Some(f) = &v.failure {
                assert!(!f.message.trim().is_empty());
                located::check(std::slice::from_ref(&f.diagnostic));
            }
        }
    }
});
