//! A place used as a verb (`[goal.place_verbs]`): "slice it, bowl it" is "slice it, put it in
//! the bowl", "then bowl them" is "then put them in the bowl", and "slice the tomato, bowl."
//! leaves the object out as "slice the tomato, put in the bowl" does. Only a listed noun, bare
//! at a clause's start and followed by its objects or the clause's end; a word that names
//! anything but places of its relation (a vegetable) is never a verb.

use super::words::{Kind, Tok, Vocab};
use crate::estimate::vocabulary::Thing;

/// The relation a place noun stands for as a verb, and its word, if it is listed as written
/// (`text`; not as a synonym: "dish it" is not read) and its noun (`w`) names places only.
pub(super) fn relation(v: &Vocab, things: &[Thing], text: &str, w: &str) -> Option<(usize, String)> {
    let word = v.g.place_verbs.get(text)?;
    let ri = v.g.relations.iter().position(|r| !r.reverse && r.words.iter().any(|x| x == word))?;
    let r = &v.g.relations[ri];
    let named: Vec<&Thing> = things.iter().zip(&v.bags).filter(|(_, b)| b.contains(w)).map(|(t, _)| t).collect();
    (!named.is_empty() && named.iter().all(|t| t.is(&r.y) && !t.is(&r.x))).then(|| (ri, word.clone()))
}

pub(super) fn rewrite(v: &Vocab, things: &[Thing], toks: Vec<Tok>) -> Vec<Tok> {
    let relation = |text: &str, w: &str| relation(v, things, text, w);
    let starts = |t: Option<&Tok>| {
        t.is_none_or(|t| matches!(t.kind, Kind::Punct(',' | '.' | ';' | '!' | '?') | Kind::Then | Kind::Conj))
    };
    let ends =
        |t: Option<&Tok>| t.is_none_or(|t| matches!(t.kind, Kind::Punct(',' | '.' | ';' | '!' | '?') | Kind::Then));
    // "bowl both": the lexer read "both" after a noun as floated ("the carrot and the tomato
    // both need slicing"); after the verb it is the pronoun.
    let both = |t: &Tok| t.text == "both" && t.kind == Kind::Filler;
    let object = |t: &Tok| {
        both(t)
            || matches!(
                t.kind,
                Kind::Pronoun | Kind::Det { .. } | Kind::Noun { .. } | Kind::Adjective(_) | Kind::Already
            )
    };
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len() + 3);
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        let next = toks.get(i + 1);
        let as_verb = starts(out.last())
            && (ends(next) || next.is_some_and(|n| both(n) || matches!(n.kind, Kind::Pronoun | Kind::Det { .. })));
        let rel = match &t.kind {
            Kind::Noun { word, plural: false } if as_verb => relation(&t.text, word),
            _ => None,
        };
        let Some((ri, word)) = rel else {
            out.push(t.clone());
            i += 1;
            continue;
        };
        let mut end = i + 1;
        while toks.get(end).is_some_and(object) {
            end += 1;
        }
        let at = |text: &str, kind: Kind| Tok { text: text.into(), col: t.col, kind };
        out.push(at("put", Kind::Place));
        out.extend(toks[i + 1..end].iter().map(|o| {
            let mut o = o.clone();
            if both(&o) {
                o.kind = Kind::Pronoun;
            }
            o
        }));
        out.push(at(&word, Kind::Relation(vec![ri])));
        out.push(at("the", Kind::Det { all: false }));
        out.push(t.clone());
        i = end;
    }
    out
}
