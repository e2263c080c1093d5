//! Logs on stderr: the LLM client's retries show by default, `-v`/`RUST_LOG` show more, and the
//! API key never appears, at any level.

#[path = "../../vilain-core/tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::Output;
use std::sync::atomic::{AtomicUsize, Ordering};
use support::mock_llm::{MockLlm, MockReply};

const KEY: &str = "sk-log-SECRET-4242";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Answers cooking problem 1's initial state and goal, after a first `429 Retry-After: 0`.
fn flaky_cooking_llm() -> MockLlm {
    let truth = std::fs::read_to_string(root().join("data/prodg/cooking/problems/problem1.pddl")).unwrap();
    let src = pddl::SourceFile::new("p", truth);
    let p = pddl::parse_problem(&src).ok().unwrap();
    let (init, goal) = (pddl::print::init_section(&p.init), pddl::print::goal_section(p.goal.as_ref().unwrap()));
    let seen = AtomicUsize::new(0);
    MockLlm::handler(move |r| {
        if seen.fetch_add(1, Ordering::SeqCst) == 0 {
            return MockReply::too_many(Some(0));
        }
        let last = r.last_user_message().unwrap_or_default();
        MockReply::ok(if last.contains("Write the initial state") { init.clone() } else { goal.clone() })
    })
}

fn interpret(mock: &MockLlm, flags: &[&str], rust_log: Option<&str>) -> Output {
    let url = mock.base_url();
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_vilain"));
    c.current_dir(root()).arg("interpret").args(flags);
    c.args(["--domain", "data/prodg/cooking/domain.pddl", "--knowledge", "knowledge/cooking.toml"]);
    c.args(["--detections", "data/prodg/cooking/annotated_bboxes/problem1.json", "--exclude-example", "problem1"]);
    c.args(["--instruction", "Slice the cucumber and place the sliced cucumbers in a bowl."]);
    c.args(["--llm-url", &url, "--model", "mock", "--json"]);
    for k in ["OPENAI_BASE_URL", "OPENAI_MODEL", "VILAIN_LLM_CACHE", "RUST_LOG"] {
        c.env_remove(k);
    }
    c.env("OPENAI_API_KEY", KEY).env("VILAIN_LLM_CACHE_MODE", "off");
    if let Some(filter) = rust_log {
        c.env("RUST_LOG", filter);
    }
    let o = c.output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    o
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const RETRY: &str = "LLM request failed; waiting, then retrying";
const REQUEST: &str = "LLM request model=mock";

#[test]
fn a_retry_shows_on_stderr_by_default() {
    let o = interpret(&flaky_cooking_llm(), &[], None);
    let err = stderr(&o);
    assert!(err.contains(" WARN ") && err.contains(RETRY) && err.contains("429"), "{err}");
    assert!(!err.contains(REQUEST), "debug events stay hidden by default: {err}");
}

#[test]
fn verbose_flags_show_more() {
    let o = interpret(&flaky_cooking_llm(), &["-vv"], None);
    let err = stderr(&o);
    assert!(err.contains(RETRY) && err.contains(REQUEST), "{err}");
    // -vv is vilain's own events only; the HTTP stack speaks from -vvv.
    assert!(!err.contains("hyper"), "{err}");
}

#[test]
fn rust_log_chooses_the_level() {
    let err = stderr(&interpret(&flaky_cooking_llm(), &[], Some("off")));
    assert!(!err.contains(RETRY), "RUST_LOG=off: {err}");
    let err = stderr(&interpret(&flaky_cooking_llm(), &[], Some("vilain_core=debug")));
    assert!(err.contains(REQUEST), "RUST_LOG=vilain_core=debug: {err}");
}

#[test]
fn an_invalid_rust_log_is_named_and_ignored() {
    let err = stderr(&interpret(&flaky_cooking_llm(), &[], Some("vilain_core=loud")));
    assert!(err.contains("warning: RUST_LOG=`vilain_core=loud` ignored"), "{err}");
    assert!(err.contains(RETRY), "the default level applies: {err}");
}

#[test]
fn the_key_is_never_logged() {
    let mock = flaky_cooking_llm();
    let o = interpret(&mock, &["-vvvv"], None);
    let err = stderr(&o);
    assert!(err.contains("LLM request body"), "trace events are on: {err}");
    assert!(!err.contains(KEY) && !err.contains("Bearer"), "the key reached stderr");
    assert!(!String::from_utf8_lossy(&o.stdout).contains(KEY), "the key reached stdout");
    assert_eq!(mock.requests()[0].header("authorization"), Some(format!("Bearer {KEY}").as_str()));
}
