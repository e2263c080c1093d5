//! Every subcommand against an output that cannot be written (`>/dev/full`, `2>/dev/full`):
//! the write error is reported and the exit status is 4, never a panic (exit 101).

#[path = "../../vilain-core/tests/support/mod.rs"]
mod support;

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use support::mock_llm::{MockLlm, MockReply};

const D: &str = "data/prodg/cooking/domain.pddl";
const P: &str = "data/prodg/cooking/problems/problem1.pddl";
const BOXES: &str = "data/prodg/cooking/annotated_bboxes/problem1.json";
const OUTPUT_STATUS: i32 = 4;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn full() -> File {
    File::options().write(true).open("/dev/full").expect("/dev/full (Linux)")
}

#[derive(Clone, Copy, Debug)]
enum Full {
    Stdout,
    Stderr,
}

fn vilain(args: &[&str], which: Full) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vilain"));
    c.args(args).current_dir(root()).env("NO_COLOR", "1");
    for k in
        ["OPENAI_BASE_URL", "OPENAI_API_KEY", "OPENAI_MODEL", "VILAIN_LLM_CACHE", "VILAIN_LLM_CACHE_MODE", "RUST_LOG"]
    {
        c.env_remove(k);
    }
    match which {
        Full::Stdout => c.stdout(full()).stderr(Stdio::piped()),
        Full::Stderr => c.stdout(Stdio::piped()).stderr(full()),
    };
    c.output().unwrap()
}

/// A plan that validates on cooking problem 1.
fn good_plan() -> String {
    let path = std::env::temp_dir().join(format!("vilain-cli-output-{}.plan", std::process::id()));
    std::fs::write(
        &path,
        "(pick a_bot cucumber counter)\n(place a_bot cucumber cutting_board)\n\
         (slice b_bot cucumber knife cutting_board)\n(pick a_bot cucumber cutting_board)\n\
         (place a_bot cucumber bowl)\n",
    )
    .unwrap();
    path.display().to_string()
}

/// A mock LLM that answers cooking problem 1's true initial state and goal.
fn cooking_llm() -> MockLlm {
    let truth = std::fs::read_to_string(root().join(P)).unwrap();
    let src = pddl::SourceFile::new("p", truth);
    let p = pddl::parse_problem(&src).ok().unwrap();
    let (init, goal) = (pddl::print::init_section(&p.init), pddl::print::goal_section(p.goal.as_ref().unwrap()));
    MockLlm::handler(move |r| {
        let last = r.last_user_message().unwrap_or_default();
        MockReply::ok(if last.contains("Write the initial state") { init.clone() } else { goal.clone() })
    })
}

fn interpret_args(url: &str, extra: &[&'static str]) -> Vec<String> {
    let mut args: Vec<String> = ["interpret", "--domain", D, "--knowledge", "knowledge/cooking.toml"]
        .into_iter()
        .chain(["--detections", BOXES, "--exclude-example", "problem1", "--model", "mock"])
        .chain(["--instruction", "Slice the cucumber and place the sliced cucumbers in a bowl."])
        .map(String::from)
        .collect();
    args.extend(["--llm-url".to_string(), url.to_string()]);
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn assert_reported(o: &Output, what: &str) {
    assert_eq!(o.status.code(), Some(OUTPUT_STATUS), "{what}: {}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{what}: {err}");
}

#[test]
fn a_full_stdout_is_reported_for_every_subcommand() {
    let plan = good_plan();
    let mock = cooking_llm();
    let interpret = interpret_args(&mock.base_url(), &["--json"]);
    let cases: Vec<Vec<String>> = vec![
        ["check", D, P, "--json"].map(String::from).to_vec(),
        ["plan", D, P].map(String::from).to_vec(),
        ["plan", D, P, "--json"].map(String::from).to_vec(),
        vec!["validate".into(), D.into(), P.into(), plan.clone(), "--json".into()],
        ["--help"].map(String::from).to_vec(),
        ["check", "--help"].map(String::from).to_vec(),
        interpret,
    ];
    for args in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = vilain(&args, Full::Stdout);
        assert_reported(&o, &format!("vilain {args:?} >/dev/full"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("error: cannot write to stdout: No space left on device"), "vilain {args:?}: {err}");
    }
}

#[test]
fn a_full_stderr_gives_a_non_zero_status_for_every_subcommand() {
    let plan = good_plan();
    let mock = cooking_llm();
    let interpret = interpret_args(&mock.base_url(), &[]);
    let cases: Vec<Vec<String>> = vec![
        ["check", D, P].map(String::from).to_vec(),
        // Input errors go to stderr before any plan is searched.
        ["plan", D, D].map(String::from).to_vec(),
        vec!["validate".into(), D.into(), P.into(), plan],
        ["check", D, "--bogus"].map(String::from).to_vec(),
        interpret,
    ];
    for args in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = vilain(&args, Full::Stderr);
        assert_reported(&o, &format!("vilain {args:?} 2>/dev/full"));
    }
}

#[test]
fn json_on_stdout_needs_no_stderr() {
    // Nothing goes to stderr with --json: a full stderr does not change the verdict.
    let o = vilain(&["check", D, P, "--json"], Full::Stderr);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["ok"], true);
}
