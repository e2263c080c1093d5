//! An order kept, said between commas inside the clause it is about ("Move the whole tower,
//! keeping its order, onto the orange block"): read as if said at the clause's end ("Move the
//! whole tower onto the orange block, keeping its order"), where the rules are read. Only the
//! one-token phrase of an order kept (`idioms::same_order`), and only where the clause goes on
//! with a relation after it: a size rule between commas is left where it is.

use super::words::sentence_end as ends;
use super::words::{Kind, Tok};

fn kept_order(t: &Tok) -> bool {
    t.kind == Kind::Constraint && ["order", "sequence", "arrangement"].iter().any(|w| t.text.contains(w))
}

/// The tokens with each such aside moved to the end of its sentence.
pub(super) fn move_asides(mut toks: Vec<Tok>) -> Vec<Tok> {
    let mut i = 0;
    while i + 3 < toks.len() {
        let aside = toks[i].kind == Kind::Punct(',')
            && kept_order(&toks[i + 1])
            && toks[i + 2].kind == Kind::Punct(',')
            && matches!(toks[i + 3].kind, Kind::Relation(_));
        if !aside {
            i += 1;
            continue;
        }
        let moved: Vec<Tok> = toks.drain(i..i + 2).collect();
        // The comma after the aside goes with it; the clause reads on from its relation.
        toks.remove(i);
        let end = toks[i..].iter().position(ends).map_or(toks.len(), |p| i + p);
        toks.splice(end..end, moved);
        i = end + 2;
    }
    toks
}
