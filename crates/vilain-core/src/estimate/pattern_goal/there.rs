//! "Purple is already on red, leave it there and stack ...", "the purple block is already
//! sitting on the red one, so keep it there": "leave"/"keep" with "it there" after a clause that
//! says where a thing already is keeps it where that clause puts it, which is in the goal: read
//! as "keep purple on red" (`keep.rs` reads that as a verb that places, for towers). Only with
//! that clause just before, in the same sentence or the one before, and one object and one
//! place in it; "leave it there" after anything else stays unread.

use super::words::{np_word, Kind, Tok};

/// The object, relation and place of the clause "X is already on Y" that ends at `end`.
fn already_said(toks: &[Tok], end: usize) -> Option<(Vec<Tok>, Tok, Vec<Tok>)> {
    let a = toks[..end].iter().rposition(|t| t.kind == Kind::Already)?;
    let filler = |t: &Tok| t.kind == Kind::Filler;
    // The object: the phrase before "is already".
    let mut x1 = a;
    while x1 > 0 && filler(&toks[x1 - 1]) {
        x1 -= 1;
    }
    let mut x0 = x1;
    while x0 > 0 && np_word(&toks[x0 - 1]) {
        x0 -= 1;
    }
    // The relation and the place after it ("on red", "sitting on the red one").
    let mut r = a + 1;
    while r < end && (filler(&toks[r]) || toks[r].kind == Kind::Place) {
        r += 1;
    }
    if r >= end || !matches!(toks[r].kind, Kind::Relation(_)) {
        return None;
    }
    let mut y1 = r + 1;
    while y1 < end && np_word(&toks[y1]) {
        y1 += 1;
    }
    // Nothing but a comma, "so", "and" or the sentence's end between it and "leave it there".
    let gap_ok = toks[y1..end].iter().all(|t| {
        matches!(t.kind, Kind::Punct(_) | Kind::Conj | Kind::Then | Kind::Filler)
            || (t.kind == Kind::Constraint && t.text == "so")
    });
    let sentences = toks[y1..end].iter().filter(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'))).count();
    let noun = |s: &[Tok]| s.iter().filter(|t| matches!(t.kind, Kind::Noun { .. })).count() >= 1;
    let (x, y) = (&toks[x0..x1], &toks[r + 1..y1]);
    (gap_ok && sentences <= 1 && noun(x) && noun(y)).then(|| (x.to_vec(), toks[r].clone(), y.to_vec()))
}

/// The tokens with each such "leave it there" read as "keep X on Y".
pub(super) fn kept_there(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let w = |k: usize| toks.get(i + k).map(|t| t.text.as_str());
        let asks = matches!(w(0), Some("leave" | "keep")) && w(1) == Some("it") && w(2) == Some("there");
        let said = if asks { already_said(&toks, i) } else { None };
        let Some((x, rel, y)) = said else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        let col = toks[i].col;
        out.push(Tok { text: "keep".into(), col, kind: Kind::Constraint });
        out.extend(x.into_iter().map(|t| Tok { col: toks[i + 1].col, ..t }));
        out.push(Tok { col: toks[i + 2].col, ..rel });
        out.extend(y.into_iter().map(|t| Tok { col: toks[i + 2].col, ..t }));
        i += 3;
    }
    out
}
