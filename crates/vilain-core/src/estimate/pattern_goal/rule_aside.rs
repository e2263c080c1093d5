//! "peg 3, top to bottom: blue, pink, ... (the usual rule: smaller on larger)": a size rule said
//! in parentheses at a sentence's end is a sentence of its own after it, as "... . Smaller on
//! larger." is. Left inside, its ":" and its relation were read as the sentence's and the
//! heading was refused. Only a parenthesis that ends its sentence and holds a size word and a
//! relation word and names no object (only kinds, "disk", "one").

use super::words::{Kind, Tok, Vocab, BIG, SMALL};

fn ends(t: Option<&Tok>) -> bool {
    t.is_none_or(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')))
}

fn rule(v: &Vocab, inner: &[Tok]) -> bool {
    let sized = inner.iter().any(|t| BIG.contains(&t.text.as_str()) || SMALL.contains(&t.text.as_str()));
    let related = inner.iter().any(|t| matches!(t.kind, Kind::Relation(_)));
    let names = inner.iter().any(|t| matches!(&t.kind, Kind::Noun { word, .. } if !v.kinds.contains(word)));
    sized && related && !names
}

/// The tokens with each such parenthesis made a sentence after its own.
pub(super) fn rules_out(v: &Vocab, toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        if toks[i].kind == Kind::Punct('(') {
            let close =
                (i + 1..toks.len()).find(|&k| matches!(toks[k].kind, Kind::Punct('(' | ')' | '.' | ';' | '!' | '?')));
            if let Some(c) = close.filter(|&c| toks[c].kind == Kind::Punct(')') && ends(toks.get(c + 1))) {
                if rule(v, &toks[i + 1..c]) {
                    out.push(Tok { text: ".".into(), col: toks[i].col, kind: Kind::Punct('.') });
                    out.extend(toks[i + 1..c].iter().cloned());
                    i = c + 1;
                    continue;
                }
            }
        }
        out.push(toks[i].clone());
        i += 1;
    }
    out
}
