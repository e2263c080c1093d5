//! `vilain check DOMAIN [PROBLEM]`: parse and check PDDL, print located diagnostics.

use super::{count, exit, read_source, ColorChoice};
use pddl::{CheckOptions, Mode, Severity};
use std::path::PathBuf;
use std::process::ExitCode;

/// Check a PDDL domain and, optionally, a problem against it.
///
/// Diagnostics go to stderr, rustc-style, followed by a summary line; with --json, stdout gets
/// one JSON object and nothing else: {"ok": bool, "diagnostics": [{"severity", "code",
/// "category", "message", "file", "line", "column", "end_line", "end_column", "symbol"?, "help"?,
/// "notes"?}]}.
#[derive(clap::Args)]
#[command(after_help = super::EXIT_CODES)]
pub struct Args {
    /// The domain file.
    domain: PathBuf,
    /// A problem file to check against the domain.
    problem: Option<PathBuf>,
    /// Print the diagnostics as JSON on stdout (and nothing on stderr).
    #[arg(long)]
    json: bool,
    /// Accept what VAL accepts (VAL's verdict, e.g. to reproduce published R_syntax figures).
    #[arg(long, conflicts_with = "strict")]
    val_compat: bool,
    /// Make errors of what planners tolerate: undeclared requirements, a type under two
    /// parents, a name run into a variable (`(aircraft?a)`), sections out of order.
    #[arg(long)]
    strict: bool,
    /// When to colour the rendered diagnostics.
    #[arg(long, value_enum, default_value_t, value_name = "WHEN")]
    color: ColorChoice,
}

pub fn run(args: Args) -> ExitCode {
    let domain = match read_source(&args.domain, "domain") {
        Ok(d) => d,
        Err(code) => return code,
    };
    let problem = match args.problem.as_deref().map(|p| read_source(p, "problem")).transpose() {
        Ok(p) => p,
        Err(code) => return code,
    };
    let mode = if args.val_compat { Mode::ValCompat } else { Mode::Strict };
    let opts = CheckOptions { mode, strict: args.strict };

    let diagnostics = pddl::check_read(&domain, problem.as_ref(), opts);
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();

    if args.json {
        outln!("{}", serde_json::to_string(&pddl::CheckJson::new(&diagnostics)).expect("diagnostics serialize"));
    } else {
        let color = args.color.enabled();
        for d in &diagnostics {
            err!("{}", d.render(color));
        }
        let warnings = diagnostics.iter().filter(|d| d.severity == Severity::Warning).count();
        let checked = match &args.problem {
            Some(p) => format!("{} + {}", args.domain.display(), p.display()),
            None => args.domain.display().to_string(),
        };
        errln!("checked {checked}: {}, {}", count(errors, "error"), count(warnings, "warning"));
    }
    ExitCode::from(if errors == 0 { exit::OK } else { exit::INPUT_ERRORS })
}
