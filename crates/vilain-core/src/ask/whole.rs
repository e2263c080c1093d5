//! ViLaIn-whole: boxes and instruction → the whole `(define (problem ...))` in one prompt.

use super::{read_problem, Part};
use crate::examples::Example;
use crate::llm::LlmError;
use crate::prompt::{self, DomainContext, Target};
use crate::trace::{Recorder, Stage};

/// The problem, or an empty text and the reader's error when the answer holds none.
pub(crate) async fn estimate(
    rec: &mut Recorder<'_>,
    ctx: &DomainContext<'_>,
    examples: &[&Example],
    target: Target<'_>,
) -> Result<Part, LlmError> {
    let answer = rec.ask(Stage::Whole, 0, prompt::whole(ctx, examples, target)).await?;
    let (text, diagnostics) = read_problem(&answer);
    Ok(Part { text: text.unwrap_or_default(), diagnostics })
}
