//! "Keep the purple block on the red one and build up from there", "keep yellow on pink and
//! pink on green as they are": "keep" with named objects and a relation that builds towers
//! says what stays in the tower, which is in the goal (as "leave purple on red" is): read as a
//! verb that places. "keep" stays a rule word otherwise: "keeping its order", "keep smaller
//! disks above larger ones" (a size), "keep the knife on the board" (no tower).

use super::words::{Kind, Tok, Vocab, BIG, SMALL};
use super::GoalGrammar;

fn clause_end(t: &Tok) -> bool {
    matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ',') | Kind::Then)
}

/// The tokens with each such "keep" made a verb that places.
pub(super) fn keep_placed(g: &GoalGrammar, v: &Vocab, mut toks: Vec<Tok>) -> Vec<Tok> {
    let towers = |t: &Tok| match &t.kind {
        Kind::Relation(rs) => rs.iter().all(|&i| g.relations[i].chain || g.relations[i].stack.is_some()),
        _ => false,
    };
    let named = |t: &Tok| matches!(&t.kind, Kind::Noun { word, .. } if !v.kinds.contains(word));
    for i in 0..toks.len() {
        if !matches!(toks[i].text.as_str(), "keep" | "keeps" | "keeping") || toks[i].kind != Kind::Constraint {
            continue;
        }
        let end = toks[i + 1..].iter().position(clause_end).map_or(toks.len(), |p| i + 1 + p);
        let part = &toks[i + 1..end];
        let Some(r) = part.iter().position(|t| matches!(t.kind, Kind::Relation(_))) else { continue };
        let sized = part.iter().any(|t| {
            !matches!(t.kind, Kind::Size(_)) && (BIG.contains(&t.text.as_str()) || SMALL.contains(&t.text.as_str()))
        });
        let order = part.iter().any(|t| ["order", "sequence", "arrangement"].iter().any(|w| t.text.contains(w)));
        if towers(&part[r]) && part[..r].iter().any(named) && part[r + 1..].iter().any(named) && !sized && !order {
            toks[i].kind = Kind::Place;
        }
    }
    toks
}
