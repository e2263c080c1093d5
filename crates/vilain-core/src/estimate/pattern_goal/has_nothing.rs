//! "Final state: ..., and both the yellow and the red block have nothing on them", "the red
//! block should have nothing on it": what has nothing on it is clear, said as "nothing on the
//! yellow and the red block", which the grammar reads (`idioms::nothing_on`). Only where the
//! sentence speaks of the goal (after a heading of state words, a modal before "have", or a
//! purpose: "make sure ..."); "the red block has nothing on it" alone may tell the scene, and
//! stays unread.

use super::headings::STATE_WORDS;
use super::words::sentence_end as ends;
use super::words::{Kind, Tok};

fn np(t: &Tok) -> bool {
    matches!(t.kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Size(_) | Kind::Ordinal(_) | Kind::Conj)
        || t.text == "both"
}

/// The tokens with each such clause said as "nothing on ...".
pub(super) fn has_nothing(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut start = 0;
    let mut i = 0;
    while i < toks.len() {
        if ends(&toks[i]) {
            start = out.len() + 1;
        }
        let word = |k: usize| toks.get(k).map(|t| t.text.as_str());
        let has = matches!(word(i), Some("has" | "have"));
        let modal = out.last().is_some_and(|t| matches!(t.text.as_str(), "should" | "must" | "will" | "shall"));
        // "nothing on it", "nothing on them", "nothing on top of it".
        let related = toks.get(i + 2).is_some_and(|t| matches!(t.kind, Kind::Relation(_)));
        let tail = match (word(i + 1), word(i + 2), word(i + 3)) {
            (Some("nothing"), Some("on" | "on top of" | "above"), Some("it" | "them")) if related => Some(4),
            _ => None,
        };
        let Some(n) = tail.filter(|_| has) else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        // The names before it (after the modal), back to a comma or the sentence's start.
        let mut end = out.len();
        if modal {
            end -= 1;
        }
        let mut from = end;
        while from > start && np(&out[from - 1]) {
            from -= 1;
        }
        while from < end && out[from].kind == Kind::Conj {
            from += 1;
        }
        let names = &out[from..end];
        let named = names.iter().any(|t| matches!(t.kind, Kind::Noun { .. }));
        let before = &out[start.min(from)..from];
        let headed = before.iter().position(|t| t.kind == Kind::Punct(':')).is_some_and(|c| {
            c > 0 && before[..c].iter().all(|t| STATE_WORDS.contains(&t.text.as_str()) || t.text == "the")
        });
        let purpose =
            before.iter().any(|t| matches!(t.text.as_str(), "make sure" | "making sure" | "ensure" | "so that"));
        if !named || !(modal || headed || purpose) {
            out.push(toks[i].clone());
            i += 1;
            continue;
        }
        let names: Vec<Tok> = names.to_vec();
        out.truncate(from);
        let nothing = toks[i + 1].clone();
        let on = toks[i + 2].clone();
        out.push(nothing);
        out.push(on);
        out.extend(names);
        i += n;
    }
    out
}
