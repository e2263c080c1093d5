//! `vilain check`, run as a real process: exit statuses, JSON on stdout, messages on stderr.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn prodg(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/prodg").join(rel)
}

fn cooking_domain() -> PathBuf {
    prodg("cooking/domain.pddl")
}

fn cooking_problem1() -> String {
    std::fs::read_to_string(prodg("cooking/problems/problem1.pddl")).unwrap()
}

/// Writes `bytes` to a fresh file under cargo's per-crate scratch directory.
fn temp_file(name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_check");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn vilain(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vilain")).args(args).env("NO_COLOR", "1").output().unwrap()
}

fn check(domain: &Path, problem: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["check", domain.to_str().unwrap(), problem.to_str().unwrap()];
    args.extend_from_slice(extra);
    vilain(&args)
}

fn code(out: &Output) -> i32 {
    out.status.code().expect("exited normally")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The `--json` output: exactly one JSON object with exactly the keys `ok` and `diagnostics`.
fn json(out: &Output) -> Value {
    let text = std::str::from_utf8(&out.stdout).expect("stdout is UTF-8");
    let v: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("stdout is not one JSON value ({e}): {text}"));
    let obj = v.as_object().expect("a JSON object");
    let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["diagnostics", "ok"], "{text}");
    assert!(v["ok"].is_boolean());
    for d in v["diagnostics"].as_array().expect("diagnostics is an array") {
        for k in ["severity", "code", "message", "file"] {
            assert!(d[k].is_string(), "`{k}` missing in {d}");
        }
        for k in ["line", "column", "end_line", "end_column"] {
            assert!(d[k].as_u64().is_some_and(|n| n >= 1), "`{k}` missing in {d}");
        }
    }
    v
}

/// The diagnostics with the given code.
fn with_code<'a>(v: &'a Value, code: &str) -> Vec<&'a Value> {
    v["diagnostics"].as_array().unwrap().iter().filter(|d| d["code"] == code).collect()
}

#[test]
fn clean_prodg_problems_pass() {
    for dom in ["blocksworld", "cooking", "hanoi"] {
        for k in 1..=10 {
            let (d, p) = (prodg(&format!("{dom}/domain.pddl")), prodg(&format!("{dom}/problems/problem{k}.pddl")));
            let out = check(&d, &p, &["--json"]);
            let v = json(&out);
            assert_eq!((code(&out), &v["ok"]), (0, &Value::Bool(true)), "{dom} problem {k}: {v}");
            assert!(v["diagnostics"].as_array().unwrap().iter().all(|d| d["severity"] == "warning"), "{v}");
        }
    }
}

#[test]
fn human_output_goes_to_stderr_with_a_summary() {
    let out = vilain(&[
        "check",
        cooking_domain().to_str().unwrap(),
        prodg("cooking/problems/problem1.pddl").to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0);
    assert!(out.stdout.is_empty(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    let err = stderr(&out);
    let last = err.lines().last().unwrap();
    assert!(last.starts_with("checked ") && last.contains("problem1.pddl: 0 errors, "), "{err}");
}

#[test]
fn domain_alone_is_checked() {
    let out = vilain(&["check", cooking_domain().to_str().unwrap(), "--json"]);
    assert_eq!(code(&out), 0);
    assert_eq!(json(&out)["ok"], true);
}

#[test]
fn missing_paren_is_located() {
    let text = cooking_problem1();
    let broken = text.trim_end().strip_suffix(')').unwrap();
    let p = temp_file("unclosed.pddl", broken);
    let out = check(&cooking_domain(), &p, &["--json"]);
    assert_eq!(code(&out), 1);
    let v = json(&out);
    assert_eq!(v["ok"], false);
    let d = with_code(&v, "unclosed-paren");
    assert_eq!(d.len(), 1, "{v}");
    assert_eq!(d[0]["severity"], "error");
    assert!(d[0]["file"].as_str().unwrap().ends_with("unclosed.pddl"));
    assert_eq!((d[0]["line"].as_u64(), d[0]["column"].as_u64()), (Some(1), Some(1)));

    let out = check(&cooking_domain(), &p, &[]);
    assert_eq!(code(&out), 1);
    let err = stderr(&out);
    assert!(err.contains("unclosed-paren") && err.contains("unclosed.pddl:1:1"), "{err}");
    assert!(err.lines().last().unwrap().ends_with(": 1 error, 0 warnings"), "{err}");
}

#[test]
fn trailing_prose_is_an_error_except_for_val() {
    let text = cooking_problem1();
    let prose_line = text.trim_end().lines().count() as u64 + 2;
    let p = temp_file("trailing.pddl", format!("{}\n\nThis puts the cucumber in the bowl.\n", text.trim_end()));
    let out = check(&cooking_domain(), &p, &["--json"]);
    assert_eq!(code(&out), 1);
    let v = json(&out);
    let d = with_code(&v, "trailing-text");
    assert_eq!(d.len(), 1, "{v}");
    assert_eq!((d[0]["line"].as_u64(), d[0]["column"].as_u64()), (Some(prose_line), Some(1)));

    // VAL ignores text after the definition.
    let out = check(&cooking_domain(), &p, &["--json", "--val-compat"]);
    assert_eq!(code(&out), 0);
    assert!(with_code(&json(&out), "trailing-text").is_empty());
}

#[test]
fn undeclared_object_is_located() {
    let text = cooking_problem1();
    let broken = text.replace("(at cucumber counter)", "(at tomato counter)");
    assert_ne!(broken, text);
    let p = temp_file("undeclared.pddl", &broken);
    let out = check(&cooking_domain(), &p, &["--json"]);
    assert_eq!(code(&out), 1);
    let v = json(&out);
    assert_eq!(v["ok"], false);
    let d = with_code(&v, "undefined-object");
    assert_eq!(d.len(), 1, "{v}");
    let offset = broken.find("tomato").unwrap();
    let line = broken[..offset].matches('\n').count() as u64 + 1;
    let column = (offset - broken[..offset].rfind('\n').map_or(0, |i| i + 1)) as u64 + 1;
    assert_eq!((d[0]["line"].as_u64(), d[0]["column"].as_u64()), (Some(line), Some(column)), "{v}");
    assert_eq!(d[0]["end_column"].as_u64(), Some(column + "tomato".len() as u64));
}

#[test]
fn non_utf8_file_is_a_diagnostic() {
    let p = temp_file("latin1.pddl", b"(define (problem x) (:domain cooking)\n  (:objects caf\xe9 - vegetable))\n");
    let out = check(&cooking_domain(), &p, &["--json"]);
    assert_eq!(code(&out), 1);
    let v = json(&out);
    let d = with_code(&v, "invalid-utf8");
    assert_eq!(d.len(), 1, "{v}");
    assert_eq!((d[0]["line"].as_u64(), d[0]["column"].as_u64()), (Some(2), Some(16)));

    let out = check(&cooking_domain(), &p, &[]);
    assert_eq!(code(&out), 1);
    assert!(stderr(&out).contains("invalid-utf8"));
}

#[test]
fn unreadable_file_is_a_usage_error() {
    let missing = Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-such-problem.pddl");
    for extra in [&[][..], &["--json"]] {
        let out = check(&cooking_domain(), &missing, extra);
        assert_eq!(code(&out), 2);
        assert!(out.stdout.is_empty());
        let err = stderr(&out);
        assert!(err.contains("no-such-problem.pddl") && err.contains("os error"), "{err}");
    }
}

#[test]
fn bad_arguments_are_usage_errors() {
    let d = cooking_domain();
    let d = d.to_str().unwrap();
    for args in [&["check", d, "--bogus"][..], &["check"], &[], &["frobnicate"], &["check", d, "--color", "sometimes"]]
    {
        let out = vilain(args);
        assert_eq!(code(&out), 2, "vilain {args:?}");
        assert!(out.stdout.is_empty(), "vilain {args:?}");
    }
}

#[test]
fn help_documents_exit_statuses() {
    for args in [&["--help"][..], &["check", "--help"]] {
        let out = vilain(args);
        assert_eq!(code(&out), 0);
        let help = String::from_utf8_lossy(&out.stdout);
        for status in ["0 ", "1 ", "2 ", "11 ", "12 "] {
            assert!(help.lines().any(|l| l.trim_start().starts_with(status)), "no exit status {status}in {help}");
        }
    }
}

/// `--strict` makes errors of what planners tolerate; each JSON diagnostic names its category.
#[test]
fn strict_makes_tolerated_deviations_errors() {
    let domain = temp_file(
        "neg.pddl",
        "(define (domain d) (:requirements :strips) (:predicates (p) (q))
           (:action a :parameters () :precondition (not (p)) :effect (q)))",
    );
    let problem = temp_file("neg-p.pddl", "(define (problem x) (:domain d) (:init) (:goal (q)))");
    let default = check(&domain, &problem, &["--json"]);
    assert_eq!(code(&default), 0);
    let v = json(&default);
    let hits = with_code(&v, "undeclared-requirement");
    assert_eq!(hits[0]["severity"], "warning");
    assert_eq!(hits[0]["category"], "semantic");
    let strict = check(&domain, &problem, &["--json", "--strict"]);
    assert_ne!(code(&strict), 0);
    assert_eq!(with_code(&json(&strict), "undeclared-requirement")[0]["severity"], "error");
}
