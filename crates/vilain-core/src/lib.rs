//! # vilain-core — the interpreter
//!
//! Turns a robot instruction and a camera image into a checked PDDL problem: scenes, knowledge
//! files, estimators, prompts, the async LLM client, corrective re-prompting (feeding the
//! [`pddl`] checker's diagnostics back to the model), metrics and the ProDG evaluation; and the
//! `vilain` command-line program (`src/main.rs`, one file per subcommand under `src/cli/`).
//!
//! May depend on: `pddl`, tokio, reqwest, serde, clap. Never on Python: the bindings
//! (`vilain-py`) depend on this crate, not the other way round.
//!
//! Status: only the CLI's `check` subcommand exists so far; the interpreter modules follow.
