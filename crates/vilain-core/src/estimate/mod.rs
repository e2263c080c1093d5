//! The estimators with no LLM, one module each: [`objects`] (detections → PDDL objects by the
//! knowledge file's rules), [`spatial`] relations between boxes and the [`vocabulary`] of classes,
//! which feed [`geometric_init`] (the initial state by the knowledge file's `[init]` rules) and
//! [`pattern_goal`] (the goal by an instruction grammar over the domain's `[goal]` words).
//!
//! They are pure functions of the scene, the knowledge file and the instruction: they return
//! values and record nothing, so they import neither the trace nor the prompts nor the LLM
//! client (the LLM estimators are [`crate::ask`]; `tests/module_layers.rs` keeps it so).

pub mod geometric_init;
pub mod objects;
pub mod pattern_goal;
pub mod spatial;
pub mod vocabulary;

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
