//! The three estimators of ViLaIn: objects (rules, no LLM), initial state and goal (few-shot
//! LLM prompts), and the whole-problem variant.

pub mod objects;
