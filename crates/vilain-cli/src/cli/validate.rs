//! `vilain validate DOMAIN PROBLEM PLAN`: check an IPC plan file by simulating it, VAL-style.
//!
//! The domain and problem are checked first, as VAL does: a plan for a broken problem is not a
//! valid plan, whatever the simulation says. Then the plan is read and executed with
//! [`pddl::validate`], which names the first failing step and the atom that fails.

use super::{count, exit, read_source, ColorChoice};
use pddl::validate::{parse_plan, validate_in, Validation};
use pddl::{Diagnostic, DiagnosticJson, Mode};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Validate a plan against a domain and problem.
///
/// Exit 0 when the plan is valid, 1 when it is not (or the inputs have errors). Human output goes
/// to stderr; with --json, stdout gets one JSON object: {"valid", "cost", "steps_executed",
/// "failure": null | {"code", "step", "step_text", "message", "atoms", "diagnostic"},
/// "diagnostics": [input and plan-syntax diagnostics]}.
#[derive(clap::Args)]
#[command(after_help = super::EXIT_CODES)]
pub struct Args {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// The plan: one `(action arg ...)` per line, `;` comments (Fast Downward's format).
    plan: PathBuf,
    /// Print the verdict as JSON on stdout (and nothing on stderr).
    #[arg(long)]
    json: bool,
    /// Check the domain and problem as VAL does (e.g. a type without a parent is no `object`).
    #[arg(long)]
    val_compat: bool,
    /// When to colour the rendered diagnostics.
    #[arg(long, value_enum, default_value_t, value_name = "WHEN")]
    color: ColorChoice,
}

#[derive(Serialize)]
struct JsonOut {
    #[serde(flatten)]
    validation: Validation,
    diagnostics: Vec<DiagnosticJson>,
}

pub fn run(args: Args) -> ExitCode {
    let mut files = Vec::new();
    for (path, what) in [(&args.domain, "domain"), (&args.problem, "problem"), (&args.plan, "plan")] {
        match read_source(path, what) {
            Ok(f) => files.push(f),
            Err(code) => return code,
        }
    }
    let not_text: Vec<Diagnostic> = files.iter().filter_map(|f| f.as_ref().err().cloned()).collect();
    let files: Vec<pddl::SourceFile> = files.into_iter().filter_map(Result::ok).collect();
    let [domain_file, problem_file, plan_file] = match <[pddl::SourceFile; 3]>::try_from(files) {
        Ok(f) if not_text.is_empty() => f,
        _ => return finish(&args, None, not_text),
    };
    let mode = if args.val_compat { Mode::ValCompat } else { Mode::Strict };
    let report = pddl::check_sources(&domain_file, Some(&problem_file), mode);
    let mut diagnostics = report.diagnostics;
    let (Some(domain), Some(problem)) = (report.domain, report.problem) else {
        return finish(&args, None, diagnostics);
    };
    if diagnostics.iter().any(Diagnostic::is_error) {
        return finish(&args, None, diagnostics);
    }
    match parse_plan(&plan_file) {
        Ok(steps) => {
            let v = validate_in(&domain, &problem, &plan_file, &steps);
            finish(&args, Some(v), diagnostics)
        }
        Err(errors) => {
            diagnostics.extend(errors);
            finish(&args, None, diagnostics)
        }
    }
}

/// Prints the verdict; `None` means the plan could not be judged (diagnostics say why).
fn finish(args: &Args, v: Option<Validation>, diagnostics: Vec<Diagnostic>) -> ExitCode {
    let valid = v.as_ref().is_some_and(|v| v.valid);
    if args.json {
        let validation = v.unwrap_or(Validation { valid: false, cost: 0.0, steps_executed: 0, failure: None });
        let out = JsonOut { validation, diagnostics: diagnostics.iter().map(Diagnostic::to_json).collect() };
        outln!("{}", serde_json::to_string(&out).expect("verdict serializes"));
    } else {
        let color = args.color.enabled();
        for d in &diagnostics {
            err!("{}", d.render(color));
        }
        match &v {
            Some(v) if v.valid => {
                errln!("plan valid: {}, cost {}", count(v.steps_executed, "step"), v.cost);
            }
            Some(v) => {
                if let Some(f) = &v.failure {
                    err!("{}", f.diagnostic.render(color));
                    errln!("plan invalid: {}", f.message);
                }
            }
            None => {
                let errors = diagnostics.iter().filter(|d| d.is_error()).count();
                errln!("plan not validated: {}", count(errors, "error"));
            }
        }
    }
    ExitCode::from(if valid { exit::OK } else { exit::INPUT_ERRORS })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn prodg(rel: &str) -> String {
        format!("{}/../../data/prodg/{rel}", env!("CARGO_MANIFEST_DIR"))
    }

    fn run_with(plan: &str, extra: &[&str]) -> ExitCode {
        let path = std::env::temp_dir().join(format!("vilain-validate-{}-{}.plan", std::process::id(), plan.len()));
        std::fs::write(&path, plan).unwrap();
        let (d, p) = (prodg("cooking/domain.pddl"), prodg("cooking/problems/problem1.pddl"));
        let mut argv = vec!["t", d.as_str(), p.as_str(), path.to_str().unwrap(), "--json"];
        argv.extend_from_slice(extra);
        let code = run(Cli::parse_from(argv).args);
        let _ = std::fs::remove_file(&path);
        code
    }

    #[test]
    fn exit_status_follows_the_verdict() {
        let good = "(pick a_bot cucumber counter)\n(place a_bot cucumber cutting_board)\n\
                    (slice b_bot cucumber knife cutting_board)\n(pick a_bot cucumber cutting_board)\n\
                    (place a_bot cucumber bowl)\n";
        assert_eq!(run_with(good, &[]), ExitCode::from(exit::OK));
        assert_eq!(run_with("(pick a_bot cucumber counter)\n", &[]), ExitCode::from(exit::INPUT_ERRORS));
        assert_eq!(run_with("pick a_bot\n", &[]), ExitCode::from(exit::INPUT_ERRORS));
    }
}
