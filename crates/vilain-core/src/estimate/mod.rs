//! The estimators of ViLaIn, one module each: [`objects`] (rules, no LLM), [`init`] and [`goal`]
//! (few-shot LLM prompts), and [`whole`] (ViLaIn-whole: the problem in one prompt). The offline
//! ones, with no LLM: [`spatial`] relations between boxes and the [`vocabulary`] of classes feed
//! [`geometric_init`] (rules from the knowledge file) and [`pattern_goal`] (an instruction grammar
//! over the domain's words).
//!
//! An LLM estimator builds its prompt ([`crate::prompt`]), asks through the trace's recorder
//! and reads its part out of the answer, keeping what the reader said ([`Part::diagnostics`]):
//! a missing section is an error the model is told about, several candidate blocks or a cut-off
//! answer are warnings kept in the trace.

pub mod geometric_init;
pub mod goal;
pub mod init;
pub mod objects;
pub mod pattern_goal;
pub mod spatial;
pub mod vocabulary;
pub mod whole;

use crate::trace::TraceDiagnostic;

/// A piece of P read out of an answer, and what reading it found.
#[derive(Clone, Debug)]
pub struct Part {
    pub text: String,
    pub diagnostics: Vec<TraceDiagnostic>,
}

/// `(:name ...)` out of an answer; an empty `(:name)` and the error when there is none.
pub(crate) fn read_section(answer: &str, name: &str) -> Part {
    match pddl::extract::extract_section(answer, name) {
        Ok(e) => Part { text: e.text, diagnostics: e.warnings.iter().map(TraceDiagnostic::from_pddl).collect() },
        Err(d) => {
            let mut d = TraceDiagnostic::from_pddl(&d);
            d.message = format!("the {name} answer: {}", d.message);
            Part { text: format!("(:{name})"), diagnostics: vec![d] }
        }
    }
}

/// The `(define (problem ...))` out of an answer; `None` and the error when there is none.
pub(crate) fn read_problem(answer: &str) -> (Option<String>, Vec<TraceDiagnostic>) {
    match pddl::extract::extract_definition(answer, pddl::extract::Want::Problem) {
        Ok(e) => (Some(e.text), e.warnings.iter().map(TraceDiagnostic::from_pddl).collect()),
        Err(d) => (None, vec![TraceDiagnostic::from_pddl(&d)]),
    }
}

/// The offline estimators alone, without assembling or judging: objects, the things the
/// vocabulary sees, the grammar's goal (first: what the instruction says about the objects'
/// state feeds the init) and the geometric init. For tools and tests that look at one stage;
/// [`crate::Interpreter`] runs them as sources.
pub fn offline(
    domain: &pddl::Domain,
    knowledge: &crate::Knowledge,
    scene: &crate::Scene,
    instruction: &str,
) -> Result<Offline, OfflineError> {
    let rules = knowledge.init.as_ref().ok_or(OfflineError::NoInitRules)?;
    let objects = objects::estimate(scene, knowledge);
    let things = vocabulary::things(&objects, scene, knowledge, Some(domain));
    let goal = pattern_goal::estimate(knowledge.goal.as_ref(), &things, instruction)?;
    let init = geometric_init::estimate(rules, &knowledge.facts, &things, &goal.evidence)?;
    Ok(Offline { objects, things, init, goal })
}

/// What [`offline`] estimates.
#[derive(Clone, Debug)]
pub struct Offline {
    pub objects: objects::Objects,
    pub things: Vec<vocabulary::Thing>,
    pub init: geometric_init::GeometricInit,
    pub goal: pattern_goal::PatternGoal,
}

/// Why [`offline`] estimated nothing.
#[derive(Debug, thiserror::Error)]
pub enum OfflineError {
    #[error("the knowledge file has no [init] rules")]
    NoInitRules,
    #[error(transparent)]
    Rules(#[from] geometric_init::RuleError),
    #[error(transparent)]
    Goal(#[from] pattern_goal::GoalError),
}
