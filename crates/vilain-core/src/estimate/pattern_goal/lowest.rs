//! "so that the pink one is lowest, the blue ring sits on the pink, ...", "green is lowest,
//! then yellow": "is lowest" ("is highest", "is topmost") after a name, at the end of its
//! clause, is the end of the tower that name is at, as "green lowest" and "green at the bottom"
//! are; the verb of being goes. Before this "lowest" was only an end straight after its noun.

use super::words::{End, Kind, Tok};

fn end_word(w: &str) -> Option<End> {
    match w {
        "lowest" | "bottommost" | "undermost" => Some(End::Bottom),
        "highest" | "topmost" | "uppermost" => Some(End::Top),
        _ => None,
    }
}

/// The tokens with each such "is lowest" read as a tower's end.
pub(super) fn is_lowest(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let named = out.last().is_some_and(|t| {
            matches!(t.kind, Kind::Noun { .. }) || (t.kind == Kind::Filler && matches!(t.text.as_str(), "one" | "ones"))
        });
        let be = matches!(toks[i].text.as_str(), "is" | "are" | "be" | "sits" | "goes");
        let end = toks.get(i + 1).and_then(|t| end_word(&t.text));
        let clause_ends = toks.get(i + 2).is_none_or(|t| matches!(t.kind, Kind::Punct(_) | Kind::Conj | Kind::Then));
        match end.filter(|_| named && be && clause_ends) {
            Some(e) => {
                let t = &toks[i + 1];
                out.push(Tok { text: t.text.clone(), col: t.col, kind: Kind::End(e) });
                i += 2;
            }
            None => {
                out.push(toks[i].clone());
                i += 1;
            }
        }
    }
    out
}
