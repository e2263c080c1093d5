//! Bad option values are usage errors (exit 2) that name the option, for `plan` and `interpret`,
//! and they are found before any work: a time limit that is not positive finite seconds, a plan
//! file that cannot be written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn vilain(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vilain")).args(args).current_dir(root()).output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vilain-cli-args-{}", std::process::id())).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const D: &str = "data/prodg/cooking/domain.pddl";
const P: &str = "data/prodg/cooking/problems/problem1.pddl";
const HANOI_D: &str = "data/prodg/hanoi/domain.pddl";
const HANOI_P: &str = "data/prodg/hanoi/problems/problem8.pddl";

fn assert_usage_error(o: &Output, option: &str, what: &str) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{what}: {stderr}");
    assert!(stderr.contains(option), "{what}: {stderr}");
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    assert_eq!(String::from_utf8_lossy(&o.stdout), "", "{what}: nothing planned");
}

const BAD_SECONDS: [&str; 9] = ["-1", "0", "nan", "inf", "-inf", "1e19", "1e300", "soon", ""];

#[test]
fn plan_rejects_a_time_limit_that_is_no_limit() {
    for bad in BAD_SECONDS {
        let o = vilain(&["plan", D, P, &format!("--time-limit={bad}")]);
        assert_usage_error(&o, "--time-limit", &format!("plan --time-limit={bad:?}"));
    }
    let o = vilain(&["plan", D, P, "--time-limit", "2.5"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn interpret_rejects_a_time_limit_that_is_no_limit() {
    for bad in BAD_SECONDS {
        let o = vilain(&[
            "interpret",
            "--domain",
            D,
            "--knowledge",
            "knowledge/cooking.toml",
            "--detections",
            "data/prodg/cooking/annotated_bboxes/problem1.json",
            "--instruction",
            "slice the cucumber",
            "--llm-url",
            "http://127.0.0.1:9/v1",
            &format!("--time-limit={bad}"),
        ]);
        assert_usage_error(&o, "--time-limit", &format!("interpret --time-limit={bad:?}"));
    }
}

#[test]
fn an_unwritable_plan_file_is_found_before_the_search() {
    // A directory cannot be written as a file. The search would stop at its state limit (exit
    // 12) having written nothing: only a check before the search says exit 2.
    let dir = scratch("a-directory");
    let o = vilain(&[
        "plan",
        HANOI_D,
        HANOI_P,
        "--search",
        "astar",
        "--heuristic",
        "blind",
        "--max-states",
        "100",
        "--plan-file",
        dir.to_str().unwrap(),
    ]);
    assert_usage_error(&o, "cannot write plan file", "plan --plan-file DIR");
    assert!(String::from_utf8_lossy(&o.stderr).contains(dir.to_str().unwrap()));
}

#[test]
fn a_plan_file_holds_this_runs_plan_or_nothing() {
    let plan_file = scratch("stale").join("plan");
    std::fs::write(&plan_file, "(a stale plan from an earlier run)\n").unwrap();
    let text = std::fs::read_to_string(root().join(P)).unwrap().replace("(carry b_bot knife)", "");
    let unsolvable = scratch("stale").join("unsolvable.pddl");
    std::fs::write(&unsolvable, text).unwrap();
    let o = vilain(&["plan", D, unsolvable.to_str().unwrap(), "--plan-file", plan_file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(11), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!plan_file.exists(), "a stale plan is left beside an unsolvable problem");
    // What is not a regular file is not removed (`/dev/null`, a link): here a link stays a link
    // (a test must not risk the machine's `/dev/null`).
    #[cfg(unix)]
    {
        let link = scratch("stale").join("link");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(scratch("stale").join("target"), &link).unwrap();
        let o = vilain(&["plan", D, unsolvable.to_str().unwrap(), "--plan-file", link.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(11), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    }
    let o = vilain(&["plan", D, P, "--plan-file", plan_file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let written = std::fs::read_to_string(&plan_file).unwrap();
    // The file holds the plan printed on stdout, without the statistics.
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.starts_with(&written), "{written}\n---\n{stdout}");
    assert!(written.ends_with("; cost = 5 (unit cost)\n"), "{written}");
}

#[test]
fn zero_examples_are_refused_not_read_as_one() {
    let o = vilain(&[
        "interpret",
        "--domain",
        "data/prodg/cooking/domain.pddl",
        "--knowledge",
        "knowledge/cooking.toml",
        "--detections",
        "data/prodg/cooking/annotated_bboxes/problem1.json",
        "--instruction",
        "Slice the cucumber.",
        "--k",
        "0",
    ]);
    assert_usage_error(&o, "--k", "interpret --k 0");
    let o = vilain(&["eval", "--data", "data/prodg", "--domain", "cooking", "--out", "x", "--examples", "0"]);
    assert_usage_error(&o, "--examples", "eval --examples 0");
}
