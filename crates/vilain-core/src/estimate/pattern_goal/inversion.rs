//! A place said first with a verb of going or being after it: "once they're cut, into the bowl
//! they go", "Into the bowl go the cucumber and the tomato". Read in the usual order, "they go
//! into the bowl", "the cucumber and the tomato go into the bowl". Only at a clause's start and
//! only with an intransitive verb ("into the bowl put the carrot" is not turned round).

use super::words::{verb_forms, Kind, Tok};

/// The verbs that say where a thing goes or is, without an object.
const GOING: &[&str] = &["go", "belong", "sit", "rest", "stand", "lie", "land", "end"];

fn going(t: &Tok) -> bool {
    t.kind == Kind::Place
        && std::iter::once(t.text.clone()).chain(verb_forms(&t.text)).any(|w| GOING.contains(&w.as_str()))
}

fn subject(t: &Tok) -> bool {
    matches!(
        t.kind,
        Kind::Pronoun
            | Kind::Det { .. }
            | Kind::Noun { .. }
            | Kind::Adjective(_)
            | Kind::Already
            | Kind::Result(_)
            | Kind::Conj
            | Kind::Count(_)
            | Kind::Size(_)
    ) || (t.kind == Kind::Filler && matches!(t.text.as_str(), "it" | "them"))
}

fn place(t: &Tok) -> bool {
    matches!(t.kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Ordinal(_) | Kind::Number(_))
}

fn ends(t: Option<&Tok>) -> bool {
    t.is_none_or(|t| matches!(t.kind, Kind::Punct(_) | Kind::Then))
}

pub(super) fn turn_round(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let starts = out.last().is_none_or(|t| matches!(t.kind, Kind::Punct(_) | Kind::Then | Kind::Conj));
        if !(starts && matches!(toks[i].kind, Kind::Relation(_))) {
            out.push(toks[i].clone());
            i += 1;
            continue;
        }
        let mut p = i + 1;
        while toks.get(p).is_some_and(place) {
            p += 1;
        }
        let named = toks[i + 1..p].iter().any(|t| matches!(t.kind, Kind::Noun { .. }));
        // "into the bowl they go": the subject, then the verb, then the clause's end.
        let mut s = p;
        while toks.get(s).is_some_and(subject) {
            s += 1;
        }
        let before = s > p && toks.get(s).is_some_and(going) && ends(toks.get(s + 1));
        // "into the bowl go the cucumber and the tomato": the verb, then the subject.
        let mut e = p + 1;
        while toks.get(e).is_some_and(subject) {
            e += 1;
        }
        let after = toks.get(p).is_some_and(going) && e > p + 1 && ends(toks.get(e));
        let (subj, verb, end) = match (named, before, after) {
            (true, true, _) => (p..s, s, s + 1),
            (true, false, true) => (p + 1..e, p, e),
            _ => {
                out.push(toks[i].clone());
                i += 1;
                continue;
            }
        };
        out.extend(toks[subj].iter().cloned());
        out.push(toks[verb].clone());
        out.extend(toks[i..p].iter().cloned());
        i = end;
    }
    out
}
