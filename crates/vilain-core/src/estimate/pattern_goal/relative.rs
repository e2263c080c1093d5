//! A relative clause after an object that says how or where it is now: "the sliced cucumber
//! that's on the cutting board", "the tomato that's already been cut on the board", "the carrot
//! slices that are sitting on the board right now". It tells the scene, not the goal: where the
//! object is now goes (as "the knife on the board" picks an object out), and a state it is in
//! now is said before the noun, "the already cut tomato", which the grammar reads as already
//! true. Only "that"/"which" and "is"/"are" right after the noun, then at most "already",
//! "been", a verb of lying somewhere, the state, a place of a static relation ("on", "in") and
//! "now"; and only where the clause ends there (at punctuation, "and", a relation or a verb).
//! Anything else in it is left as it was, where the grammar refuses it.

use super::locative::STATIC;
use super::words::{Kind, Tok};

const POSTURE: &[&str] = &["sitting", "lying", "resting", "waiting", "standing"];

fn np_word(t: &Tok) -> bool {
    matches!(t.kind, Kind::Det { all: false } | Kind::Noun { .. } | Kind::Ordinal(_) | Kind::Size(_))
}

/// The clause's end (exclusive) and its state, if `toks[at..]` (after the noun) is one.
fn clause(toks: &[Tok], at: usize) -> Option<(usize, Option<Tok>)> {
    let word = |k: usize| toks.get(k).map(|t| t.text.as_str());
    if !matches!(word(at), Some("that" | "which")) || !matches!(word(at + 1), Some("is" | "are")) {
        return None;
    }
    let mut k = at + 2;
    while let Some(w) = word(k) {
        match w {
            "already" | "been" | "currently" => {}
            w if POSTURE.contains(&w) => {}
            _ => break,
        }
        k += 1;
    }
    let mut state = None;
    if let Some(t) = toks.get(k).filter(|t| matches!(t.kind, Kind::Adjective(_))) {
        state = Some(t.clone());
        k += 1;
    }
    let placed = toks.get(k).is_some_and(|t| matches!(t.kind, Kind::Relation(_)) && STATIC.contains(&t.text.as_str()));
    if placed {
        let from = k + 1;
        k = from;
        while toks.get(k).is_some_and(np_word) {
            k += 1;
        }
        if k == from || !toks[from..k].iter().any(|t| matches!(t.kind, Kind::Noun { .. })) {
            return None;
        }
    }
    if state.is_none() && !placed {
        return None;
    }
    // "right now", "now", "at the moment", "already".
    loop {
        match (word(k), word(k + 1), word(k + 2)) {
            (Some("right"), Some("now"), _) => k += 2,
            (Some("now" | "already" | "currently"), ..) => k += 1,
            (Some("at"), Some("the"), Some("moment")) => k += 3,
            _ => break,
        }
    }
    let ends = toks.get(k).is_none_or(|t| {
        matches!(t.kind, Kind::Punct(_) | Kind::Conj | Kind::Then | Kind::Relation(_) | Kind::Place | Kind::Action(_))
    });
    ends.then_some((k, state))
}

/// The tokens with each such clause taken out, its state said before its noun.
pub(super) fn said_now(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let after_noun = out.last().is_some_and(|t| matches!(t.kind, Kind::Noun { .. } | Kind::Result(_)));
        let Some((end, state)) = clause(&toks, i).filter(|_| after_noun) else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        if let Some(s) = state {
            // Before the noun phrase's nouns, after its article.
            let mut at = out.len();
            while at > 0 && matches!(out[at - 1].kind, Kind::Noun { .. } | Kind::Result(_) | Kind::Adjective(_)) {
                at -= 1;
            }
            let already = Tok { text: "already".into(), col: s.col, kind: Kind::Already };
            out.splice(at..at, [already, s]);
        }
        i = end;
    }
    out
}
