//! Which interpreter prompt a recorded request is, by the words each prompt ends with.

use super::mock_llm::RecordedRequest;

/// `init`, `goal`, `whole`, `analysis`, `rewrite` or `unknown`.
pub fn stage(r: &RecordedRequest) -> &'static str {
    let last = r.last_user_message().unwrap_or_default();
    if last.contains("Rewrite the PDDL problem") {
        "rewrite"
    } else if last.contains(vilain_core::prompt::COT_QUESTION) {
        "analysis"
    } else if last.contains("Write the initial state") {
        "init"
    } else if last.contains("Write the goal") {
        "goal"
    } else if last.contains("Write the PDDL problem") {
        "whole"
    } else {
        "unknown"
    }
}
