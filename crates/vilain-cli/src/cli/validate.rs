//! `vilain validate DOMAIN PROBLEM PLAN`: check an IPC plan file by simulating it, VAL-style.
//!
//! The domain and problem are checked first, as VAL does: a plan for a broken problem is not a
//! valid plan, whatever the simulation says. Then the plan is read and executed with
//! [`pddl::validate`], which names the first failing step and the atom that fails. All of it is
//! [`pddl::validate_sources`]; this file parses the arguments and prints the verdict.

use super::{count, exit, read_source, ColorChoice};
use pddl::{Diagnostic, Mode, SourcesValidation};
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
    let verdict = match <[pddl::SourceFile; 3]>::try_from(files) {
        Ok([domain, problem, plan]) if not_text.is_empty() => {
            let mode = if args.val_compat { Mode::ValCompat } else { Mode::Strict };
            pddl::validate_sources(&domain, &problem, &plan, mode)
        }
        _ => SourcesValidation::rejected(not_text),
    };
    if args.json {
        outln!("{}", serde_json::to_string(&verdict.to_json()).expect("verdict serializes"));
    } else {
        print_verdict(&verdict, args.color.enabled());
    }
    ExitCode::from(if verdict.valid() { exit::OK } else { exit::INPUT_ERRORS })
}

fn print_verdict(verdict: &SourcesValidation, color: bool) {
    for d in &verdict.diagnostics {
        err!("{}", d.render(color));
    }
    match &verdict.validation {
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
            let errors = verdict.diagnostics.iter().filter(|d| d.is_error()).count();
            errln!("plan not validated: {}", count(errors, "error"));
        }
    }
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
