//! # vilain-core — the interpreter
//!
//! Turns a robot instruction and a camera image into a checked PDDL problem: scenes, knowledge
//! files, estimators, prompts, the async LLM client, corrective re-prompting (feeding the
//! [`pddl`] checker's diagnostics back to the model), metrics and the ProDG evaluation. The
//! `vilain` program is `crates/vilain-cli`, which only parses arguments and prints.
//!
//! May depend on: `pddl`, tokio, reqwest, serde. Never on clap (the CLI's) or on Python: the
//! bindings (`vilain-py`) depend on this crate, not the other way round.
//!
//! Modules: [`scene`] (detections) and [`knowledge`] (D_K files) are the inputs, both checked
//! before any LLM call; [`estimate`] holds one module per estimator (objects, init, goal,
//! whole); [`examples`] the few-shot pool; [`prompt`] the texts; [`refine`] corrective
//! re-prompting (judge, feedback, repair); [`trace`] the record of a run, as serde data;
//! [`interpreter`] the short orchestration of them all, with `init_check` (the geometric
//! cross-check of the LLM's initial state, by [`offline::InitPolicy`]); [`llm`] the client; [`output`] the `--out` folder and the
//! `--json` shape of a result; [`eval`] the ProDG scores, runs and reports; [`offline`] the
//! chain with no LLM (geometric initial state, instruction grammar, planner, validator) and the
//! cross-check of an LLM's initial state. No domain-specific
//! code anywhere: a domain is a PDDL file and a knowledge file.

pub mod cross_check;
pub mod estimate;
pub mod eval;
pub mod examples;
pub(crate) mod init_check;
pub mod interpreter;
pub mod knowledge;
pub mod llm;
pub mod output;
pub mod perception;
pub mod prompt;
pub mod refine;
pub mod scene;
pub mod sources;
pub mod trace;

pub use interpreter::{InterpretError, InterpretOptions, Interpretation, Interpreter};
pub use knowledge::Knowledge;
pub use scene::Scene;
pub use sources::{GoalFrom, GoalSource, InitFrom, InitSource};
pub use trace::{Attempt, Trace, TraceDiagnostic, Verdict};
