//! "The tomato is already sliced, the cucumber isn't yet.": a clause that only says an object is
//! not in a state now ("isn't", "is not", "aren't", with "yet" or the state after it) tells the
//! scene, never the goal, which the clauses around it say ("Cut the cucumber, ..."). It is
//! dropped (with the comma or "and" before it); before, "isnt" was an unknown word. Only a
//! clause of names, the negated "is" and at most "yet", "now", "already" and a state, ending
//! at punctuation or the instruction's end.

use super::words::{Kind, Tok};

fn ends(t: Option<&Tok>) -> bool {
    t.is_none_or(|t| matches!(t.kind, Kind::Punct(_)))
}

/// The clause's length from `at` if one starts there (the state may be read as its verb: "is
/// not cut yet").
fn clause(toks: &[Tok], at: usize) -> Option<usize> {
    let mut k = at;
    while toks.get(k).is_some_and(|t| matches!(t.kind, Kind::Det { all: false } | Kind::Noun { .. } | Kind::Conj)) {
        k += 1;
    }
    if k == at || !toks[at..k].iter().any(|t| matches!(t.kind, Kind::Noun { .. })) {
        return None;
    }
    let word = |k: usize| toks.get(k).map(|t| t.text.as_str());
    k += match (word(k), word(k + 1)) {
        (Some("isnt" | "arent"), _) => 1,
        (Some("is" | "are"), Some("not")) => 2,
        _ => return None,
    };
    while toks.get(k).is_some_and(|t| {
        matches!(t.text.as_str(), "yet" | "now" | "already") || matches!(t.kind, Kind::Adjective(_) | Kind::Action(_))
    }) {
        k += 1;
    }
    ends(toks.get(k)).then_some(k - at)
}

/// The tokens without such clauses.
pub(super) fn drop_not_yet(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let starts = out.last().is_none_or(|t| matches!(t.kind, Kind::Punct(_) | Kind::Conj));
        match clause(&toks, i).filter(|_| starts) {
            Some(n) => {
                if out.last().is_some_and(|t| matches!(t.kind, Kind::Punct(',') | Kind::Conj)) {
                    out.pop();
                }
                i += n;
            }
            None => {
                out.push(toks[i].clone());
                i += 1;
            }
        }
    }
    out
}
