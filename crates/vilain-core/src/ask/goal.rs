//! The goal estimator: instruction, objects and the estimated initial state → `(:goal ...)` by a
//! few-shot prompt.

use super::{read_section, Part};
use crate::examples::Example;
use crate::llm::LlmError;
use crate::prompt::{self, DomainContext, Target};
use crate::trace::{Recorder, Stage};

pub(crate) async fn estimate(
    rec: &mut Recorder<'_>,
    ctx: &DomainContext<'_>,
    examples: &[&Example],
    target: Target<'_>,
    objects_pddl: &str,
    init: &str,
) -> Result<Part, LlmError> {
    let messages = prompt::goal(ctx, examples, target.instruction, objects_pddl, init);
    let answer = rec.ask(Stage::Goal, 0, messages).await?;
    Ok(read_section(&answer, "goal"))
}
