//! "Right now the purple block is on the pink one, so ...", "At the moment the stack reads
//! ...": a sentence that opens by saying it speaks of the present tells the scene as it is, not
//! the goal; "now" and "right" were fillers, and such a sentence was read as a goal (a wrong
//! one, found with a probe on blind6's "switch those two"). Its opening words are marked unread,
//! so that the instruction is refused there. "Now put the red block ..." (a next step) is read
//! as before.

use super::words::{Kind, Tok};

/// The tokens with each such opening marked unread.
pub(super) fn mark_present(mut toks: Vec<Tok>) -> Vec<Tok> {
    for i in 0..toks.len() {
        let opens = i == 0 || matches!(toks[i - 1].kind, Kind::Punct('.' | ';' | '!' | '?' | ':'));
        let w = |k: usize| toks.get(i + k).map(|t| t.text.as_str());
        let present = matches!((w(0), w(1)), (Some("right"), Some("now")))
            || matches!(
                (w(0), w(1), w(2)),
                (Some("at"), Some("the"), Some("moment")) | (Some("at"), Some("present"), _)
            )
            || matches!((w(0), w(1), w(2)), (Some("as"), Some("of"), Some("now")));
        if opens && present {
            toks[i].kind = Kind::Unknown;
        }
    }
    toks
}
