//! "Chop the carrot and cucumber, both into the bowl": after a clause with a verb, a comma,
//! "both" and a relation word place what the clause named, as "..., then both into the bowl"
//! does; read so (a "then" after the comma). Only right after a comma and right before the
//! relation word, in a sentence that begins with its verb.

use super::words::{Kind, Tok};

/// The tokens with "then" after each such comma.
pub(super) fn both_after(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len() + 1);
    for (i, t) in toks.iter().enumerate() {
        out.push(t.clone());
        let here = t.kind == Kind::Punct(',')
            && toks.get(i + 1).is_some_and(|b| b.text == "both")
            && toks.get(i + 2).is_some_and(|r| matches!(r.kind, Kind::Relation(_)));
        // The sentence begins with its verb (after fillers: "please cut up ..."), so the comma
        // ends what it was done to ("End state: sliced cucumber and sliced carrot, both in ..."
        // has no such verb).
        let start = toks[..i].iter().rposition(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ':')));
        let verb = toks[start.map_or(0, |s| s + 1)..i]
            .iter()
            .find(|t| t.kind != Kind::Filler)
            .is_some_and(|t| matches!(t.kind, Kind::Action(_) | Kind::Place));
        if here && verb {
            out.push(Tok { text: "then".into(), col: toks[i + 1].col, kind: Kind::Then });
        }
    }
    out
}
