//! `vilain interpret --out DIR`: the folder is written as a set, never with a stale file, and a
//! destination that cannot take it is refused, by name, before any LLM call.

#[path = "../../vilain-core/tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::Output;
use support::mock_llm::{MockLlm, MockReply};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A mock that answers cooking problem 1's initial state (passed through `edit`) and goal.
fn cooking_llm(edit: fn(String) -> String) -> MockLlm {
    cooking_llm_then(edit, || {})
}

/// [`cooking_llm`], running `on_request` at each request (to change the world meanwhile).
fn cooking_llm_then(edit: fn(String) -> String, on_request: impl Fn() + Send + Sync + 'static) -> MockLlm {
    let truth = std::fs::read_to_string(root().join("data/prodg/cooking/problems/problem1.pddl")).unwrap();
    let src = pddl::SourceFile::new("p", truth);
    let p = pddl::parse_problem(&src).ok().unwrap();
    let init = edit(pddl::print::init_section(&p.init));
    let goal = pddl::print::goal_section(p.goal.as_ref().unwrap());
    MockLlm::handler(move |r| {
        on_request();
        let last = r.last_user_message().unwrap_or_default();
        MockReply::ok(if last.contains("Write the initial state") { init.clone() } else { goal.clone() })
    })
}

fn interpret(mock: &MockLlm, out: &Path) -> Output {
    interpret_with(mock, out, &[])
}

fn interpret_json(mock: &MockLlm, out: &Path) -> Output {
    interpret_with(mock, out, &["--json"])
}

fn interpret_with(mock: &MockLlm, out: &Path, extra: &[&str]) -> Output {
    let url = mock.base_url();
    let out = out.display().to_string();
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_vilain"));
    c.current_dir(root()).args(["interpret", "--domain", "data/prodg/cooking/domain.pddl"]);
    c.args(["--knowledge", "knowledge/cooking.toml", "--exclude-example", "problem1"]);
    c.args(["--detections", "data/prodg/cooking/annotated_bboxes/problem1.json"]);
    c.args(["--instruction", "Slice the cucumber and place the sliced cucumbers in a bowl."]);
    c.args(["--llm-url", &url, "--model", "mock", "--cr", "0", "--out", &out]).args(extra);
    for k in ["OPENAI_BASE_URL", "OPENAI_API_KEY", "OPENAI_MODEL", "VILAIN_LLM_CACHE", "VILAIN_LLM_CACHE_MODE"] {
        c.env_remove(k);
    }
    c.output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vilain-cli-out-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_second_run_that_ends_unsolvable_leaves_no_stale_plan() {
    let base = scratch("stale");
    let out = base.join("out");
    let o = interpret(&cooking_llm(|init| init), &out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(listing(&out), ["detections.json", "plan", "problem.pddl", "trace.json"]);

    // Without the knife in hand nothing can be sliced: the second problem is unsolvable.
    let o = interpret(&cooking_llm(|init| init.replace("(carry b_bot knife)", "")), &out);
    assert_eq!(o.status.code(), Some(11), "{}", stderr(&o));
    assert_eq!(listing(&out), ["detections.json", "problem.pddl", "trace.json"], "the first run's plan is gone");
    assert!(!std::fs::read_to_string(out.join("problem.pddl")).unwrap().contains("(carry b_bot knife)"));
    assert_eq!(listing(&base), ["out"], "no staging folder is left beside it");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_folder_where_a_file_goes_is_named_before_any_llm_call() {
    let base = scratch("dir-as-file");
    let out = base.join("out");
    std::fs::create_dir_all(out.join("plan")).unwrap();
    let mock = cooking_llm(|init| init);
    let o = interpret(&mock, &out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let plan = out.join("plan").display().to_string();
    assert!(stderr(&o).contains(&format!("error: --out: `{plan}` was not written by vilain")), "{}", stderr(&o));
    assert_eq!(mock.request_count(), 0, "no LLM call");
    assert_eq!(listing(&out), ["plan"], "nothing written");
    assert_eq!(listing(&base), ["out"]);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_folder_with_other_files_is_refused_and_kept() {
    let base = scratch("foreign");
    let out = base.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let mock = cooking_llm(|init| init);
    let o = interpret(&mock, &out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("notes.txt` was not written by vilain"), "{}", stderr(&o));
    assert_eq!(mock.request_count(), 0);
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_file_as_the_folder_is_a_usage_error() {
    let base = scratch("file");
    let out = base.join("out");
    std::fs::write(&out, "x").unwrap();
    let mock = cooking_llm(|init| init);
    let o = interpret(&mock, &out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("`{}` is not a folder", out.display())), "{}", stderr(&o));
    assert_eq!(mock.request_count(), 0);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_place_that_cannot_be_written_is_refused_before_any_llm_call() {
    // Not even root can make a folder in /proc.
    let mock = cooking_llm(|init| init);
    let o = interpret(&mock, Path::new("/proc/vilain-out"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("error: --out: cannot create a staging folder beside `/proc/vilain-out`"),
        "{}",
        stderr(&o)
    );
    assert_eq!(mock.request_count(), 0);
}

#[test]
fn a_folder_spoiled_during_the_run_keeps_the_result_and_exits_4() {
    let base = scratch("spoiled");
    let out = base.join("out");
    let spoil = out.clone();
    // While the LLM answers, someone puts a file of their own where the results go.
    let mock = cooking_llm_then(
        |init| init,
        move || {
            std::fs::create_dir_all(&spoil).unwrap();
            std::fs::write(spoil.join("notes.txt"), "mine").unwrap();
        },
    );
    let mut o = interpret_json(&mock, &out);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(stderr(&o).contains("notes.txt` was not written by vilain"), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&std::mem::take(&mut o.stdout)).unwrap();
    assert_eq!(json["verdict"], "solved", "the result is still printed");
    assert_eq!(listing(&out), ["notes.txt"], "their file is kept, nothing of ours mixed in");
    assert_eq!(listing(&base), ["out"], "the staging folder is removed");
    let _ = std::fs::remove_dir_all(&base);
}
