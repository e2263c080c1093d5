//! A topic said first: "Cucumber and tomato, slice them and put them in the bowl", "The carrot,
//! slice it ...", "Carrot first: slice it ...". Names alone at the start of a sentence, then a
//! comma and a clause whose verb comes first and that speaks of them by "it" or "them", are
//! what that clause is about, as before a colon ("Carrot: slice it ...", which the grammar
//! reads): the comma is read as that colon. "first" after such names before the colon only
//! says which is done first, and is dropped.

use super::words::sentence_end as ends;
use super::words::{per_clause, Kind, Tok};

fn name(t: &Tok) -> bool {
    matches!(t.kind, Kind::Det { all: false } | Kind::Noun { .. } | Kind::Size(_) | Kind::Conj | Kind::Punct(','))
}

fn first(t: &Tok) -> bool {
    t.text == "first" && matches!(t.kind, Kind::Ordinal(_) | Kind::Then)
}

fn topic(s: &[Tok]) -> Option<Vec<Tok>> {
    let k = s.iter().position(|t| !name(t) && !first(t))?;
    let (names, verb, colon) = match s[k].kind {
        Kind::Punct(':') => (&s[..k], k + 1, true),
        _ if k > 0 && s[k - 1].kind == Kind::Punct(',') => (&s[..k - 1], k, false),
        _ => return None,
    };
    // "first" only right before the comma or colon.
    let firsts = names.iter().filter(|t| first(t)).count();
    let first_last = names.last().is_some_and(first);
    if !names.iter().any(|t| matches!(t.kind, Kind::Noun { .. })) || firsts > usize::from(first_last) {
        return None;
    }
    if colon && !first_last {
        return None;
    }
    let acts = s.get(verb).is_some_and(|t| matches!(t.kind, Kind::Action(_) | Kind::Place));
    let refers = s[verb..].iter().any(|t| t.kind == Kind::Pronoun && matches!(t.text.as_str(), "it" | "them"));
    if !acts || !refers {
        return None;
    }
    let mut out: Vec<Tok> = names[..names.len() - usize::from(first_last)].to_vec();
    out.push(Tok { text: ":".into(), col: s[verb - 1].col, kind: Kind::Punct(':') });
    out.extend(s[verb..].iter().cloned());
    Some(out)
}

/// The tokens with each such topic set off by a colon.
pub(super) fn topics(toks: Vec<Tok>) -> Vec<Tok> {
    per_clause(toks, ends, |s| topic(s).unwrap_or_else(|| s.to_vec()))
}
