//! The geometric initial state inside the LLM interpreter: computed once per interpretation
//! from the knowledge file's `[init]` rules over the boxes, then, for every P the model writes,
//! compared with the model's `(:init ...)` ([`crate::offline::cross_check`]) and applied by the
//! [`InitPolicy`]: the model's init kept (`llm`), replaced by the geometric one (`geometry`), or
//! by their agreement (`agreement`). The disagreements are located warnings for the corrective
//! re-prompt; see [`crate::refine::feedback`].
//!
//! Only when the knowledge file has `[init]` rules, the scene has boxes and the policy is not
//! `llm-only`; otherwise the model's init is used unchecked, as in the paper's ViLaIn.

use crate::estimate::geometric_init::{self, Evidence, GeometricInit, InitRules};
use crate::estimate::objects::Objects;
use crate::estimate::pattern_goal;
use crate::estimate::vocabulary::{self, Thing};
use crate::knowledge::{Knowledge, KnowledgeError};
use crate::offline::{cross_check, decide_init, Disagreement, InitPolicy, Provenance};
use crate::scene::Scene;

pub(crate) struct InitCheck<'k> {
    rules: &'k InitRules,
    things: Vec<Thing>,
    pub geometric: GeometricInit,
    pub policy: InitPolicy,
    /// What the geometry could not decide, and what was left out of the check.
    pub warnings: Vec<String>,
}

/// A knowledge file whose `[init]` rules do not read: the user's to fix, found before any call.
pub(crate) fn check_rules(knowledge: &Knowledge) -> Result<(), KnowledgeError> {
    match &knowledge.init {
        Some(rules) => {
            rules.check().map_err(|e| KnowledgeError::Invalid { path: knowledge.file.clone(), message: e.to_string() })
        }
        None => Ok(()),
    }
}

impl<'k> InitCheck<'k> {
    /// `None` when the knowledge file has no `[init]` rules or the scene has no boxes.
    pub fn new(
        knowledge: &'k Knowledge,
        domain: &pddl::Domain,
        scene: &Scene,
        named: &Objects,
        instruction: &str,
        policy: InitPolicy,
    ) -> Option<InitCheck<'k>> {
        let rules = knowledge.init.as_ref()?;
        if scene.detections.is_empty() || policy == InitPolicy::LlmOnly {
            return None;
        }
        let things = vocabulary::things(named, scene, knowledge, Some(domain));
        // What the instruction says about the objects' state ("the sliced tomato") comes from
        // the goal grammar. When it cannot read the instruction, state atoms are not checked:
        // a default ("whole") against the model's "sliced" would be a guess, not geometry.
        let (evidence, states_known) = match pattern_goal::estimate(knowledge.goal.as_ref(), &things, instruction) {
            Ok(goal) => (goal.evidence, true),
            Err(_) => (Evidence::default(), false),
        };
        // Compiled in `Interpreter::new` (check_rules): a failure here cannot happen, and would
        // only switch the check off.
        let mut geometric = geometric_init::estimate(rules, &knowledge.facts, &things, &evidence).ok()?;
        let mut warnings = std::mem::take(&mut geometric.warnings);
        if !states_known && geometric.atoms.iter().any(|a| a.source.starts_with("state:")) {
            geometric.atoms.retain(|a| !a.source.starts_with("state:"));
            warnings.push(
                "the instruction grammar does not read this instruction: object states (`[[init.state]]`) \
                 are not cross-checked"
                    .into(),
            );
        }
        Some(InitCheck { rules, things, geometric, policy, warnings })
    }

    /// P as judged under the policy, and where the model's init in `problem` disagrees with the
    /// geometric one (none under `geometry`: the model's init is not used).
    pub fn apply(&self, problem: &str) -> (String, Vec<Disagreement>) {
        let Some((start, llm_init)) = init_section(problem) else {
            // No `(:init ...)` to compare or replace: the checker says what is wrong with P.
            return (problem.to_string(), Vec::new());
        };
        let replace = |init: &str| format!("{}{init}{}", &problem[..start], &problem[start + llm_init.len()..]);
        match self.policy {
            InitPolicy::Geometry => (replace(&self.geometric.to_pddl()), Vec::new()),
            InitPolicy::Llm => (problem.to_string(), self.disagreements(&llm_init)),
            // Never built for this policy (`new` gives `None`); as without a check.
            InitPolicy::LlmOnly => (problem.to_string(), Vec::new()),
            InitPolicy::Agreement => (
                replace(&decide_init(InitPolicy::Agreement, &self.geometric, &llm_init)),
                self.disagreements(&llm_init),
            ),
        }
    }

    /// The disagreements with an `(:init ...)` text, located in it.
    pub fn disagreements(&self, llm_init: &str) -> Vec<Disagreement> {
        cross_check(self.rules, &self.geometric, llm_init, &self.things)
    }

    /// How the init part of P was made, for the trace.
    pub fn provenance(&self, whole: bool) -> Provenance {
        let estimator = match (self.policy, whole) {
            (InitPolicy::Geometry, false) => "geometry (the LLM was not asked for it)",
            (InitPolicy::Geometry, true) => "geometry (replacing the init of the LLM's whole problem)",
            (InitPolicy::Llm, _) => "llm, cross-checked by geometry",
            (InitPolicy::Agreement, _) => "agreement of llm and geometry",
            (InitPolicy::LlmOnly, _) => "llm",
        };
        Provenance {
            part: "init".into(),
            estimator: estimator.into(),
            details: self.geometric.atoms.iter().map(|a| format!("{} <- {}", a.atom, a.source)).collect(),
        }
    }
}

/// The `(:init ...)` of a problem text and its byte offset; `;` comments are skipped.
fn init_section(problem: &str) -> Option<(usize, String)> {
    let e = pddl::extract::extract_section(problem, "init").ok()?;
    Some((e.start, e.text))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_init_section_is_found_and_replaced_in_place() {
        let p = "(define (problem p) (:domain d)\n  (:objects a)\n  (:init (on a b)\n    (clear a))\n  (:goal (x)))";
        let (start, text) = init_section(p).unwrap();
        assert_eq!(text, "(:init (on a b)\n    (clear a))");
        assert_eq!(&p[start..start + text.len()], text);
    }
}
