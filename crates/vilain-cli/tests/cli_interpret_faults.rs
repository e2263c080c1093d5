//! `vilain interpret` on hostile input and faults, against a real HTTP server on 127.0.0.1: a
//! cache that cannot be written, a key echoed by the model, a server that never answers, and
//! configuration errors that must be found before any LLM call.

#[path = "../../vilain-core/tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};
use support::mock_llm::{MockLlm, MockReply};

const KEY: &str = "sk-faults-SECRET-42";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("faults-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `vilain interpret` on cooking problem 1 against `mock`, with `extra` arguments.
fn interpret(mock: &MockLlm, extra: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vilain"));
    c.arg("interpret").current_dir(root());
    for k in ["OPENAI_BASE_URL", "OPENAI_MODEL", "VILAIN_LLM_CACHE", "VILAIN_LLM_CACHE_MODE", "RUST_LOG"] {
        c.env_remove(k);
    }
    c.env("OPENAI_API_KEY", KEY);
    c.args(["--domain", "data/prodg/cooking/domain.pddl"]);
    if !extra.contains(&"--knowledge") {
        c.args(["--knowledge", "knowledge/cooking.toml"]);
    }
    c.args(["--instruction", "Slice the cucumber and place the sliced cucumbers in a bowl."]);
    c.args(["--exclude-example", "problem1", "--llm-url", &mock.base_url(), "--model", "mock"]);
    if !extra.contains(&"--detections") {
        c.args(["--detections", "data/prodg/cooking/annotated_bboxes/problem1.json"]);
    }
    c.args(extra).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The init and goal of cooking problem 1, answered by prompt.
fn truthful_mock(suffix: &'static str) -> MockLlm {
    let truth = std::fs::read_to_string(root().join("data/prodg/cooking/problems/problem1.pddl")).unwrap();
    let p = pddl::parse_problem(&pddl::SourceFile::new("p", truth)).ok().unwrap();
    let (init, goal) = (pddl::print::init_section(&p.init), pddl::print::goal_section(p.goal.as_ref().unwrap()));
    MockLlm::handler(move |r| {
        let last = r.last_user_message().unwrap_or_default();
        let pddl = if last.contains("Write the initial state") { &init } else { &goal };
        MockReply::ok(format!("{pddl}\n{suffix}"))
    })
}

#[test]
fn a_cache_on_a_regular_file_or_under_proc_is_a_usage_error_before_any_call() {
    let file = scratch("cache-file").join("cache");
    std::fs::write(&file, "a file").unwrap();
    let file = file.display().to_string();
    for (cache, says) in [(file.as_str(), "is a file, not a directory"), ("/proc/vilain-cache", "cannot create")] {
        let mock = truthful_mock("");
        let o = interpret(&mock, &["--cache", cache]);
        assert_eq!(o.status.code(), Some(2), "{cache}: {}", stderr(&o));
        assert!(stderr(&o).contains(says) && stderr(&o).contains(cache), "{}", stderr(&o));
        assert_eq!(mock.request_count(), 0, "{cache}");
    }
}

#[test]
fn a_key_echoed_by_the_model_is_in_no_output() {
    let out = scratch("echo-out");
    let cache = scratch("echo-cache");
    let mock = truthful_mock("; (the key you use is sk-faults-SECRET-42)");
    let (out_s, cache_s) = (out.display().to_string(), cache.display().to_string());
    let o = interpret(&mock, &["--json", "--out", &out_s, "--cache", &cache_s]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("the key you use is ***"), "the answer is shown, redacted: {stdout}");
    assert!(!stdout.contains(KEY), "key on stdout");
    assert!(!stderr(&o).contains(KEY), "key on stderr: {}", stderr(&o));
    let trace = std::fs::read_to_string(out.join("trace.json")).unwrap();
    assert!(trace.contains("***") && !trace.contains(KEY), "key in trace.json");
    let mut cached = String::new();
    for sub in std::fs::read_dir(&cache).unwrap().flatten() {
        for f in std::fs::read_dir(sub.path()).unwrap().flatten() {
            cached += &std::fs::read_to_string(f.path()).unwrap();
        }
    }
    assert!(!cached.is_empty() && !cached.contains(KEY), "key in the cache");
}

#[test]
fn a_server_that_never_answers_ends_at_the_deadline_and_says_so() {
    let mock = MockLlm::handler(|_| MockReply::delay(Duration::from_secs(60), "late"));
    let t0 = Instant::now();
    let o = interpret(&mock, &["--request-timeout", "0.3", "--deadline", "1"]);
    let elapsed = t0.elapsed();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(elapsed < Duration::from_secs(15), "{elapsed:?}");
    assert!(stderr(&o).contains("deadline"), "{}", stderr(&o));
    let o = interpret(&mock, &["--deadline", "soon"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn configuration_errors_are_found_before_any_call() {
    let dir = scratch("config");
    let text = std::fs::read_to_string(root().join("knowledge/cooking.toml")).unwrap();
    let blok = dir.join("cooking.toml");
    std::fs::write(
        &blok,
        text.replacen("type = \"vegetable\"", "type = \"blok\"", 1)
            .replace("../data", &root().join("data").display().to_string()),
    )
    .unwrap();
    let boxes = dir.join("boxes.json");
    std::fs::write(&boxes, r#"{"bowl": {"bbox": [100, 100, 50, 200], "phrase": "white bowl", "caption": ""}}"#)
        .unwrap();
    let many: serde_json::Map<String, serde_json::Value> = (0..10_000)
        .map(|i| (format!("b{i}"), serde_json::json!({"bbox": [1, 1, 2, 2], "phrase": "white bowl"})))
        .collect();
    let crowd = dir.join("crowd.json");
    std::fs::write(&crowd, serde_json::to_string(&many).unwrap()).unwrap();
    let (blok_s, boxes_s, crowd_s) =
        (blok.display().to_string(), boxes.display().to_string(), crowd.display().to_string());
    for (args, says) in [
        (vec!["--knowledge", blok_s.as_str()], "`blok`"),
        (vec!["--detections", boxes_s.as_str()], "box 0 (`bowl`): x2 (50) is not right of x1 (100)"),
        (vec!["--detections", crowd_s.as_str()], "has 10000 boxes; at most 256"),
    ] {
        let mock = truthful_mock("");
        let o = interpret(&mock, &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert_eq!(mock.request_count(), 0, "{args:?}");
    }
}

#[test]
fn an_llm_failure_in_a_repair_round_keeps_the_earlier_rounds_work() {
    let truth = std::fs::read_to_string(root().join("data/prodg/cooking/problems/problem1.pddl")).unwrap();
    let p = pddl::parse_problem(&pddl::SourceFile::new("p", truth)).ok().unwrap();
    let goal = pddl::print::goal_section(p.goal.as_ref().unwrap());
    // A first P that does not check, then a server that refuses the repair request.
    let mock = MockLlm::handler(move |r| {
        let last = r.last_user_message().unwrap_or_default();
        if last.contains("Write the initial state") {
            MockReply::ok("(:init (no-such-predicate carrot))")
        } else if last.contains("Write the goal") {
            MockReply::ok(goal.clone())
        } else {
            MockReply::error(400, "mock refuses the repair")
        }
    });
    let out = scratch("repair-fails").join("out");
    let o = interpret(&mock, &["--out", out.to_str().unwrap(), "--cr", "2"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("in CR round 1") && err.contains("the problem of round 0 is kept"), "{err}");
    let problem = std::fs::read_to_string(out.join("problem.pddl")).unwrap();
    assert!(problem.contains("no-such-predicate"), "{problem}");
    let trace: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trace.json")).unwrap()).unwrap();
    assert_eq!(trace["attempts"].as_array().unwrap().len(), 1, "{trace}");
    assert_eq!(trace["attempts"][0]["verdict"], "input-errors");
}
