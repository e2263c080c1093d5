//! The three estimators of ViLaIn: objects (rules, no LLM), initial state and goal (few-shot
//! LLM prompts), and the whole-problem variant. The offline ones, with no LLM: [`spatial`]
//! relations between boxes and the [`vocabulary`] of classes feed [`geometric_init`] (rules from
//! the knowledge file) and [`pattern_goal`] (an instruction grammar over the domain's words).

pub mod geometric_init;
pub mod objects;
pub mod pattern_goal;
pub mod spatial;
pub mod vocabulary;
