//! The ProDG evaluation: scoring problem descriptions from any system against the ground truth.
//!
//! The paper's metrics (Shirai et al., ICRA 2024, §V): R_syntax (the checker accepts the
//! problem), R_plan (a plan is found and the validator accepts it), R_part for objects, initial
//! state and goal (recall of the ground truth's parts, pooled over all problems) and R_all (share
//! of problems that contain every ground-truth part).
//!
//! Two ways to take a problem apart, chosen by [`Compat`]: [`parts`] reads the parsed problem
//! (vilain's default), [`paper`] reproduces the original evaluation script's string handling
//! quirk for quirk, so that published numbers can be reproduced. [`score`] walks a directory of
//! generated problems and computes both the metrics and one row per problem. [`run`] runs the
//! protocol (an LLM or the offline chain as generator) on [`boxes`] (annotated or a detector's).

pub mod boxes;
pub mod paper;
pub mod parts;
pub mod report;
pub mod run;
pub mod score;

pub use parts::Parts;

/// Generations per ground-truth problem, at most: the one rule `score --repeat` and
/// `eval --repeat` take. The paper's protocol uses 10; ten thousand bounds what a run lists and
/// writes (a typed 4294967295 once tried to allocate 9.6 TB).
pub const MAX_REPEAT: usize = 10_000;
pub use score::{score_dir, Metrics, ProblemRow, ScoreError, ScoreOptions, ScoreReport};

/// How problems are judged and taken apart.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Compat {
    /// vilain's own rules: strict checker, parts from the parsed problem (case-, whitespace- and
    /// order-insensitive; typed objects as name and type).
    #[default]
    Default,
    /// The paper's rules: VAL's verdict for R_syntax, the original script's string extraction
    /// for R_part and R_all.
    Paper,
}
