//! Corrective re-prompting (CR): judge a problem (check it, plan it) into an [`Attempt`], render
//! what went wrong for the model, and ask for a rewrite, with an optional chain-of-thought
//! question first.
//!
//! The feedback is rendered from the attempt's data ([`feedback`]), never kept as free text
//! beside it, so the trace records exactly what the model was told. Diagnostics name files by
//! their bare names (`problem.pddl`, `domain.pddl`): a local path would leak to the LLM
//! provider and make a recorded prompt miss on a machine where the path differs.

use crate::ask::read_problem;
use crate::cross_check::{render_disagreements, Disagreement};
use crate::examples::Example;
use crate::llm::LlmError;
use crate::prompt::{self, DomainContext, Target};
use crate::trace::{
    codes, ms, Attempt, Explanation, Recorder, RepairReason, Severity, Stage, TraceDiagnostic, Verdict,
};
use pddl::planner::{Outcome, Plan, PlannerConfig};
use std::fmt::Write as _;
use std::time::Instant;

/// The name the problem under repair has in every diagnostic.
pub const PROBLEM_FILE: &str = "problem.pddl";
/// The name the domain has in every diagnostic sent to the model.
pub const DOMAIN_FILE: &str = "domain.pddl";

/// Runs blocking work (a search of up to the time limit) so that it does not stall the other
/// tasks of a multi-threaded runtime (other generations' LLM requests, their timeouts): there the
/// worker hands its tasks to another thread first. A current-thread runtime, or none, runs it
/// inline, as it has nothing else to hand over.
fn off_the_runtime<T>(work: impl FnOnce() -> T) -> T {
    match tokio::runtime::Handle::try_current() {
        Ok(h) if h.runtime_flavor() == tokio::runtime::RuntimeFlavor::MultiThread => tokio::task::block_in_place(work),
        _ => work(),
    }
}

/// The independent validator's verdict on a plan, as data.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Validated {
    pub valid: bool,
    /// The validator's message when invalid.
    pub message: String,
}

/// Validates `plan` on the problem text the way a plan file is validated: the plan is printed
/// and read back, then simulated by [`pddl::validate`], independently of the planner that
/// found it.
pub(crate) fn validate(domain: &pddl::Domain, problem: &str, plan: &Plan) -> Validated {
    let file = pddl::SourceFile::new(PROBLEM_FILE, problem);
    let Some(p) = pddl::parse_problem(&file).value else {
        return Validated { valid: false, message: "the problem does not read".into() };
    };
    let pf = pddl::SourceFile::new("plan", plan.to_string());
    match pddl::validate::parse_plan(&pf) {
        Ok(steps) => {
            let v = pddl::validate::validate_in(domain, &p, &pf, &steps);
            Validated { valid: v.valid, message: v.failure.map(|f| f.message).unwrap_or_default() }
        }
        Err(d) => Validated { valid: false, message: d.iter().map(|d| d.short()).collect::<Vec<_>>().join("; ") },
    }
}

/// What a problem is judged against.
pub(crate) struct Judge<'a> {
    pub domain: &'a pddl::Domain,
    /// Named [`DOMAIN_FILE`], whatever path it was read from.
    pub domain_file: &'a pddl::SourceFile,
    pub planner: &'a PlannerConfig,
    pub max_diagnostics: usize,
}

impl Judge<'_> {
    /// Checks P and plans it. `read` holds what reading the answers found; an error there (no
    /// PDDL in the answer) is the verdict without a check. `disagreements` (the geometric
    /// cross-check of P's initial state) join the feedback, and call for a repair of a P that
    /// plans.
    pub fn judge(
        &self,
        round: usize,
        problem: &str,
        read: Vec<TraceDiagnostic>,
        disagreements: Vec<Disagreement>,
    ) -> (Attempt, Option<Plan>) {
        let mut attempt = Attempt {
            round,
            problem: problem.to_string(),
            verdict: Verdict::InputErrors,
            diagnostics: read,
            explanation: None,
            limit: None,
            plan_length: None,
            disagreements,
            repair_reason: None,
            feedback: String::new(),
            check_ms: 0.0,
            plan_ms: 0.0,
        };
        let plan = off_the_runtime(|| self.check_and_plan(&mut attempt));
        if attempt.verdict == Verdict::Solved && !attempt.disagreements.is_empty() {
            attempt.repair_reason = Some(RepairReason::GeometryDisagrees);
        }
        attempt.feedback = feedback(&attempt, self.max_diagnostics);
        (attempt, plan)
    }

    fn check_and_plan(&self, a: &mut Attempt) -> Option<Plan> {
        if a.errors().next().is_some() {
            return None;
        }
        let t = Instant::now();
        let file = pddl::SourceFile::new(PROBLEM_FILE, a.problem.as_str());
        // The domain was parsed and checked once, in `Interpreter::new`: only the problem is read.
        let parsed = pddl::parse_problem(&file);
        let mut found = parsed.diagnostics;
        if let Some(p) = &parsed.value {
            found.extend(pddl::check::check_problem(self.domain, self.domain_file, p, &file, pddl::Mode::Strict));
        }
        a.diagnostics.extend(found.iter().map(TraceDiagnostic::from_pddl));
        a.check_ms = ms(t);
        let p = parsed.value.filter(|_| a.errors().next().is_none())?;
        let t = Instant::now();
        let result = pddl::planner::plan(self.domain, &p, self.planner);
        a.plan_ms = ms(t);
        match result {
            Err(e) => {
                a.diagnostics.push(TraceDiagnostic::note(
                    codes::PLANNER_ERROR,
                    Severity::Error,
                    PROBLEM_FILE,
                    e.to_string(),
                ));
                None
            }
            Ok(r) => match r.outcome {
                Outcome::Solved(plan) => {
                    a.verdict = Verdict::Solved;
                    a.plan_length = Some(plan.steps.len());
                    Some(plan)
                }
                Outcome::Unsolvable(why) => {
                    a.verdict = Verdict::Unsolvable;
                    a.explanation = Some(Explanation::from_pddl(&why));
                    None
                }
                Outcome::LimitReached { limit } => {
                    a.verdict = Verdict::LimitReached;
                    // pddl's own kebab-case name, so a limit added there needs no change here.
                    a.limit = serde_json::to_value(limit).ok().and_then(|v| v.as_str().map(str::to_string));
                    None
                }
            },
        }
    }
}

/// The heading of the disagreements in the feedback.
pub const GEOMETRY_HEADING: &str = "The boxes in the scene disagree with the initial state:";

/// What the model is told about an attempt: its errors (at most `max`, each with the line of P
/// it points at), the planner's explanation, or the limit hit; then where the initial state
/// disagrees with the boxes (at most `max`, located in the init). Empty when solved and agreed.
pub fn feedback(a: &Attempt, max: usize) -> String {
    let mut out = String::new();
    match a.verdict {
        Verdict::Solved => {}
        Verdict::InputErrors => {
            let errors: Vec<&TraceDiagnostic> = a.errors().collect();
            for d in errors.iter().take(max.max(1)) {
                render_diagnostic(&mut out, d, &a.problem);
            }
            let more = errors.len().saturating_sub(max.max(1));
            if more > 0 {
                let _ = writeln!(out, "... and {more} more errors");
            }
        }
        Verdict::Unsolvable => match &a.explanation {
            Some(e) => out.push_str(&e.to_string()),
            None => out.push_str("the planner found that no plan exists"),
        },
        Verdict::LimitReached => {
            let limit = a.limit.as_deref().unwrap_or("a");
            let _ = write!(out, "the planner found no plan before a limit was reached ({limit} limit)");
        }
    }
    if !a.disagreements.is_empty() {
        if !out.trim().is_empty() {
            out = format!("{}\n\n", out.trim_end());
        }
        let shown = &a.disagreements[..a.disagreements.len().min(max.max(1))];
        let _ = writeln!(out, "{GEOMETRY_HEADING}\n{}", render_disagreements(shown));
        let more = a.disagreements.len() - shown.len();
        if more > 0 {
            let _ = writeln!(out, "... and {more} more disagreements");
        }
    }
    out.trim_end().to_string()
}

/// `file:line:col: error[code]: message`, the source line of P with carets under the span, and
/// the help.
fn render_diagnostic(out: &mut String, d: &TraceDiagnostic, problem: &str) {
    let _ = writeln!(out, "{}", d.short());
    let line = (d.file == PROBLEM_FILE).then(|| problem.lines().nth(d.line.saturating_sub(1) as usize)).flatten();
    if let Some(text) = line {
        let number = d.line.to_string();
        let pad = " ".repeat(number.len());
        let start = d.column.saturating_sub(1) as usize;
        let width = text.chars().count();
        let end = if d.end_line == d.line { (d.end_column.saturating_sub(1) as usize).min(width) } else { width };
        let carets = end.saturating_sub(start).max(1);
        let _ = writeln!(out, "{number} | {}", text.trim_end());
        let _ = writeln!(out, "{pad} | {}{}", " ".repeat(start), "^".repeat(carets));
    }
    if let Some(help) = &d.help {
        let _ = writeln!(out, "help: {help}");
    }
}

/// One CR round: (optionally) "what causes this error?", then "rewrite it". Returns the new P
/// (the old one when the answer holds none) and what reading the answer found.
pub(crate) async fn repair(
    rec: &mut Recorder<'_>,
    ctx: &DomainContext<'_>,
    examples: &[&Example],
    target: Target<'_>,
    last: &Attempt,
    round: usize,
    cot: bool,
) -> Result<(String, Vec<TraceDiagnostic>), LlmError> {
    let shown =
        if last.problem.trim().is_empty() { "(no PDDL problem could be read from the answer)" } else { &last.problem };
    let mut conversation = prompt::repair(ctx, examples, target, shown, &last.feedback, cot);
    if cot {
        let analysis = rec.ask(Stage::Analysis, round, conversation.clone()).await?;
        conversation = prompt::rewrite(conversation, &analysis);
    }
    let answer = rec.ask(Stage::Rewrite, round, conversation).await?;
    let (text, read) = read_problem(&answer);
    Ok((text.unwrap_or_else(|| last.problem.clone()), read))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag(line: u32, column: u32, end_column: u32) -> TraceDiagnostic {
        TraceDiagnostic {
            code: "undefined-object".into(),
            severity: Severity::Error,
            message: "undefined object `tomato`".into(),
            file: PROBLEM_FILE.into(),
            line,
            column,
            end_line: line,
            end_column,
            symbol: Some("tomato".into()),
            help: Some("did you mean `potato`?".into()),
        }
    }

    fn attempt(diagnostics: Vec<TraceDiagnostic>) -> Attempt {
        Attempt {
            round: 0,
            problem: "(define (problem p)\n  (:goal (at tomato bowl)))\n".into(),
            verdict: Verdict::InputErrors,
            diagnostics,
            explanation: None,
            limit: None,
            plan_length: None,
            disagreements: Vec::new(),
            repair_reason: None,
            feedback: String::new(),
            check_ms: 0.0,
            plan_ms: 0.0,
        }
    }

    #[test]
    fn feedback_is_rendered_from_the_data_with_the_line_it_points_at() {
        let text = feedback(&attempt(vec![diag(2, 14, 20)]), 10);
        assert_eq!(
            text,
            "problem.pddl:2:14: error[undefined-object]: undefined object `tomato`\n\
             2 |   (:goal (at tomato bowl)))\n  |              ^^^^^^\nhelp: did you mean `potato`?"
        );
    }

    #[test]
    fn feedback_caps_the_count_and_skips_warnings() {
        let mut w = diag(2, 14, 20);
        w.severity = Severity::Warning;
        let text = feedback(&attempt(vec![w, diag(2, 14, 20), diag(2, 14, 20), diag(9, 1, 2)]), 2);
        assert_eq!(text.matches("error[undefined-object]").count(), 2, "{text}");
        assert!(text.ends_with("... and 1 more errors"), "{text}");
        assert!(!text.contains("warning"), "{text}");
    }

    #[test]
    fn blocking_work_does_not_stall_the_other_tasks_of_a_multi_threaded_runtime() {
        // One worker: without the hand-over, the ticker could not run until the work ends.
        let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(1).enable_all().build().unwrap();
        let ticks = rt.block_on(async {
            let ticker = tokio::spawn(async {
                let t0 = std::time::Instant::now();
                tokio::time::sleep(std::time::Duration::from_millis(20)).await;
                t0.elapsed()
            });
            tokio::task::yield_now().await;
            let work = tokio::spawn(async {
                off_the_runtime(|| std::thread::sleep(std::time::Duration::from_millis(600)));
            });
            let waited = ticker.await.unwrap();
            work.await.unwrap();
            waited
        });
        assert!(ticks < std::time::Duration::from_millis(450), "the ticker waited {ticks:?}");
        // And inline where there is no runtime or a current-thread one.
        assert_eq!(off_the_runtime(|| 7), 7);
        let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
        assert_eq!(rt.block_on(async { off_the_runtime(|| 8) }), 8);
    }
}
