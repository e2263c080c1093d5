//! Raw bytes → `source_from_bytes` → `parse`: no panic, and every diagnostic located in its text.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../src/located.rs"]
mod located;

fuzz_target!(|data: &[u8]| {
    match pddl::source_from_bytes("fuzz.pddl", data) {
        Ok(f) => {
            let parsed = pddl::parse(&f);
            assert!(parsed.value.is_some() || parsed.has_errors(), "no tree and no error");
            located::check(&parsed.diagnostics);
        }
        Err(d) => located::check(&[d]),
    }
});
