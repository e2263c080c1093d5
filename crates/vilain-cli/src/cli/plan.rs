//! `vilain plan DOMAIN PROBLEM`: check, then plan with the embedded planner.
//!
//! The plan goes to stdout in IPC format (`(pick a_bot carrot counter)` lines, then
//! `; cost = N (unit cost)`), followed by statistics as `;` comments; with --plan-file the plan
//! (without statistics) is also written there. Unsolvable problems print the explanation.

use super::{exit, read_source, ColorChoice};
use pddl::heuristic::HeuristicKind;
use pddl::planner::{plan, Outcome, PlanResult, PlannerConfig, SearchKind};
use pddl::{Diagnostic, DiagnosticJson, Mode};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Search {
    /// Eager greedy best-first search.
    Gbfs,
    /// Lazy greedy best-first search (the default).
    LazyGbfs,
    /// A* (optimal with an admissible heuristic: max or blind).
    Astar,
    /// Weighted A* (see --weight).
    Wastar,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Heuristic {
    Ff,
    Add,
    Max,
    Goalcount,
    Blind,
}

/// Find a plan for a PDDL problem, or prove that none exists and say why.
///
/// Default: a short uniform-cost pass (optimal on small tasks), then lazy greedy best-first
/// search with FF and helpful actions, then plan shortening.
#[derive(clap::Args)]
#[command(after_help = super::EXIT_CODES)]
pub struct Args {
    /// The domain file.
    domain: PathBuf,
    /// The problem file.
    problem: PathBuf,
    /// Search algorithm.
    #[arg(long, value_enum, default_value = "lazy-gbfs")]
    search: Search,
    /// Heuristic (default: ff; max for astar).
    #[arg(long, value_enum)]
    heuristic: Option<Heuristic>,
    /// Weight of h for wastar.
    #[arg(long, default_value_t = 2)]
    weight: u32,
    /// Give up after this many seconds.
    #[arg(long, value_name = "S")]
    time_limit: Option<f64>,
    /// Give up after storing this many states.
    #[arg(long, value_name = "N")]
    max_states: Option<usize>,
    /// Give up when the search holds this many MiB (default: half the process's address-space
    /// limit, `ulimit -v`, when one is set; none otherwise).
    #[arg(long, value_name = "MIB")]
    max_memory: Option<u64>,
    /// Greedy searches: no helpful actions as preferred operators.
    #[arg(long)]
    no_preferred: bool,
    /// Greedy searches: no short optimal pre-pass before the search.
    #[arg(long)]
    no_prepass: bool,
    /// Greedy searches: keep the plan as found, without shortening it.
    #[arg(long)]
    no_improve: bool,
    /// Also write the plan (IPC format) to this file.
    #[arg(long, value_name = "F")]
    plan_file: Option<PathBuf>,
    /// Print one JSON object on stdout: {"status": "solved"|"unsolvable"|"limit-reached"|
    /// "input-errors", ...} with the plan or explanation and the statistics.
    #[arg(long)]
    json: bool,
    /// When to colour the rendered diagnostics.
    #[arg(long, value_enum, default_value_t, value_name = "WHEN")]
    color: ColorChoice,
}

#[derive(Serialize)]
struct InputErrors {
    status: &'static str,
    diagnostics: Vec<DiagnosticJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    message: Option<String>,
}

#[derive(Serialize)]
struct JsonOut<'a> {
    #[serde(flatten)]
    result: &'a PlanResult,
    parse_check_ms: f64,
}

pub fn run(args: Args) -> ExitCode {
    let t0 = Instant::now();
    let domain = match read_source(&args.domain, "domain") {
        Ok(d) => d,
        Err(code) => return code,
    };
    let problem = match read_source(&args.problem, "problem") {
        Ok(p) => p,
        Err(code) => return code,
    };
    let (report, diagnostics) = match (domain, problem) {
        (Ok(d), Ok(p)) => {
            let r = pddl::check_sources(&d, Some(&p), Mode::Strict);
            let diags = r.diagnostics.clone();
            (Some(r), diags)
        }
        (d, p) => (None, d.err().into_iter().chain(p.err()).collect()),
    };
    let errors: Vec<&Diagnostic> = diagnostics.iter().filter(|d| d.is_error()).collect();
    let (dom, prob) = match report {
        Some(pddl::Report { domain: Some(d), problem: Some(p), .. }) if errors.is_empty() => (d, p),
        _ => return input_errors(&args, &diagnostics, None),
    };
    let parse_check_ms = t0.elapsed().as_secs_f64() * 1e3;

    let heuristic = match args.heuristic {
        Some(h) => match h {
            Heuristic::Ff => HeuristicKind::Ff,
            Heuristic::Add => HeuristicKind::Add,
            Heuristic::Max => HeuristicKind::Max,
            Heuristic::Goalcount => HeuristicKind::GoalCount,
            Heuristic::Blind => HeuristicKind::Blind,
        },
        None if args.search == Search::Astar => HeuristicKind::Max,
        None => HeuristicKind::Ff,
    };
    let config = PlannerConfig {
        search: match args.search {
            Search::Gbfs => SearchKind::Gbfs,
            Search::LazyGbfs => SearchKind::LazyGbfs,
            Search::Astar => SearchKind::Astar,
            Search::Wastar => SearchKind::Wastar,
        },
        heuristic,
        weight: args.weight,
        time_limit: args.time_limit.filter(|s| s.is_finite() && *s >= 0.0).map(Duration::from_secs_f64),
        max_states: args.max_states,
        max_memory: args.max_memory.map(|m| (m as usize).saturating_mul(1 << 20)).or_else(address_space_half),
        ..PlannerConfig::default()
    };
    let config = PlannerConfig {
        preferred: config.preferred && !args.no_preferred,
        improve: config.improve && !args.no_improve,
        optimal_prepass: config.optimal_prepass.filter(|_| !args.no_prepass),
        ..config
    };
    let mut result = match plan(&dom, &prob, &config) {
        Ok(r) => r,
        Err(e) => return input_errors(&args, &diagnostics, Some(e.to_string())),
    };
    // The front end ran here, not in `plan`: count it, so that the statistics add up.
    result.stats.parse_ms = parse_check_ms;
    result.stats.total_ms += parse_check_ms;
    if let (Outcome::Solved(p), Some(f)) = (&result.outcome, &args.plan_file) {
        if let Err(e) = std::fs::write(f, p.to_string()) {
            errln!("error: cannot write plan file `{}`: {e}", f.display());
            return ExitCode::from(exit::USAGE);
        }
    }
    let code = match &result.outcome {
        Outcome::Solved(_) => exit::OK,
        Outcome::Unsolvable(_) => exit::UNSOLVABLE,
        Outcome::LimitReached { .. } => exit::LIMIT,
    };
    if args.json {
        let out = JsonOut { result: &result, parse_check_ms };
        outln!("{}", serde_json::to_string(&out).expect("results serialize"));
        return ExitCode::from(code);
    }
    match &result.outcome {
        Outcome::Solved(p) => out!("{p}"),
        Outcome::Unsolvable(e) => outln!("; {}", e.to_string().replace('\n', "\n;")),
        Outcome::LimitReached { limit } => outln!("; no plan: {} limit reached", format!("{limit:?}").to_lowercase()),
    }
    let s = &result.stats;
    outln!(
        "; time: parse+check {parse_check_ms:.1} ms, normalize {:.1} ms, ground {:.1} ms, optimal pre-pass {:.1} ms, search {:.1} ms, improve {:.1} ms, total {:.1} ms",
        s.normalize_ms, s.ground_ms, s.prepass_ms, s.search.search_ms, s.improve_ms, s.total_ms
    );
    outln!(
        "; task: {} facts, {} operators; search: {} expanded, {} generated, {} evaluated, {} states ({:.0} expansions/s)",
        s.facts, s.operators, s.search.expanded, s.search.generated, s.search.evaluated, s.search.states, s.expansions_per_s
    );
    if let (Outcome::Solved(p), Some(raw)) = (&result.outcome, s.raw_plan_length) {
        if raw != p.steps.len() {
            outln!("; plan shortened from {raw} to {} steps", p.steps.len());
        }
    }
    ExitCode::from(code)
}

fn input_errors(args: &Args, diagnostics: &[Diagnostic], message: Option<String>) -> ExitCode {
    if args.json {
        let out = InputErrors {
            status: "input-errors",
            diagnostics: diagnostics.iter().map(Diagnostic::to_json).collect(),
            message,
        };
        outln!("{}", serde_json::to_string(&out).expect("diagnostics serialize"));
    } else {
        let color = args.color.enabled();
        for d in diagnostics.iter().filter(|d| d.is_error()) {
            err!("{}", d.render(color));
        }
        if let Some(m) = message {
            errln!("error: {m}");
        }
    }
    ExitCode::from(exit::INPUT_ERRORS)
}

/// Half the soft address-space limit (Linux, from /proc/self/limits), so that the search stops
/// with "memory limit reached" instead of an allocation failure aborting the process; the
/// other half is the margin for vectors that double and for everything else.
fn address_space_half() -> Option<usize> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    let soft: usize = line.split_whitespace().nth(3)?.parse().ok()?;
    Some(soft / 2)
}
