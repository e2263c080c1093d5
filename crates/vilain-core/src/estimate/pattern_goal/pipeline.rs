//! Arrow pipelines in a note: `carrot + tomato -> sliced -> bowl` takes the objects through each
//! stage after them, a state ("sliced") or a place ("bowl", a noun of `[goal.place_verbs]`, or
//! "in the bowl"); `bowl <- sliced cucumber, sliced carrot` puts the objects on the right into
//! the place on the left. They are read as the sentences they stand for: "carrot, tomato:
//! sliced, in the bowl" and "sliced cucumber, sliced carrot in the bowl". An arrow in any other
//! sentence stays what the lexer made it (":" after a heading, as `notation.rs` says); a
//! backward arrow elsewhere stays unread, and is refused.

use super::words::sentence_end as ends;
use super::words::{per_clause, Kind, Tok, Vocab};
use crate::estimate::vocabulary::Thing;

/// Whether `t`, a ":" of the lexer, was written as a forward arrow.
fn arrow(text: &[char], t: &Tok) -> bool {
    t.kind == Kind::Punct(':') && t.col >= 1 && matches!(text.get(t.col - 1), Some('>' | '\u{2192}'))
}

/// A list of objects: names, articles, states before them, "and" and commas.
fn objects(toks: &[Tok]) -> bool {
    toks.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
        && toks.iter().all(|t| {
            matches!(
                t.kind,
                Kind::Noun { .. } | Kind::Det { all: false } | Kind::Adjective(_) | Kind::Conj | Kind::Punct(',')
            )
        })
}

/// A place as a stage: its relation, an article and its noun.
fn place(v: &Vocab, things: &[Thing], toks: &[Tok]) -> Option<Vec<Tok>> {
    let (rel, rest) = match toks.first().map(|t| &t.kind) {
        Some(Kind::Relation(_)) => (Some(toks[0].clone()), &toks[1..]),
        _ => (None, toks),
    };
    let rest: Vec<&Tok> = rest.iter().filter(|t| t.kind != Kind::Det { all: false }).collect();
    let [noun] = rest.as_slice() else { return None };
    let Kind::Noun { word, plural: false } = &noun.kind else { return None };
    let (ri, w) = super::place_verbs::relation(v, things, &noun.text, word)?;
    let rel = rel.unwrap_or(Tok { text: w, col: noun.col, kind: Kind::Relation(vec![ri]) });
    Some(vec![rel, Tok { text: "the".into(), col: noun.col, kind: Kind::Det { all: false } }, (*noun).clone()])
}

/// One sentence read as a pipeline, if it is one.
fn read(v: &Vocab, things: &[Thing], text: &[char], s: &[Tok]) -> Option<Vec<Tok>> {
    if let Some(b) = s.iter().position(|t| t.text == "<-") {
        let (to, from) = (&s[..b], &s[b + 1..]);
        if s.iter().filter(|t| t.text == "<-").count() != 1 || !objects(from) {
            return None;
        }
        let mut out = from.to_vec();
        out.extend(place(v, things, to)?);
        return Some(out);
    }
    let cuts: Vec<usize> = (0..s.len()).filter(|&k| arrow(text, &s[k])).collect();
    if cuts.is_empty() || s.iter().any(|t| t.kind == Kind::Punct(':') && !arrow(text, t)) {
        return None;
    }
    let first = &s[..cuts[0]];
    if !objects(first) {
        return None;
    }
    let mut out = first.to_vec();
    out.push(s[cuts[0]].clone());
    for (n, &c) in cuts.iter().enumerate() {
        let stage = &s[c + 1..cuts.get(n + 1).copied().unwrap_or(s.len())];
        if n > 0 {
            out.push(Tok { text: ",".into(), col: s[c].col, kind: Kind::Punct(',') });
        }
        match stage {
            [t] if matches!(t.kind, Kind::Adjective(_)) => out.push(t.clone()),
            _ => out.extend(place(v, things, stage)?),
        }
    }
    Some(out)
}

/// The tokens with each pipeline sentence read as the sentence it stands for.
pub(super) fn read_arrows(v: &Vocab, things: &[Thing], instruction: &str, toks: Vec<Tok>) -> Vec<Tok> {
    let text: Vec<char> = instruction.chars().collect();
    per_clause(toks, ends, |s| read(v, things, &text, s).unwrap_or_else(|| s.to_vec()))
}
