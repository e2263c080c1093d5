//! "orange on the third peg (the right one)": a parenthesis right after a place named by its
//! position among its kind, holding only another position of that kind ("the right one", "the
//! last peg"), names the same place again when both pick the same one of the scene's things of
//! that kind, and is dropped then. When they pick different ones the parenthesis is left as
//! it is, where the grammar refuses it (before this, any such parenthesis was read as a
//! sentence of its own and refused).

use super::words::{Kind, Ordinal, Tok, Vocab};
use crate::estimate::vocabulary::Thing;

/// Which of `n` things of a kind, counted from the left from 1, an ordinal picks.
fn index(o: Ordinal, n: usize) -> Option<usize> {
    match o {
        Ordinal::Nth(k) if k >= 1 && k <= n => Some(k),
        Ordinal::FromRight(k) if k >= 1 && k <= n => Some(n + 1 - k),
        Ordinal::Last if n > 0 => Some(n),
        Ordinal::Middle if n % 2 == 1 => Some(n / 2 + 1),
        _ => None,
    }
}

/// The position and kind a noun phrase of `toks` names: one ordinal and one noun of a kind,
/// with nothing but an article besides (and "one" for the noun, given `kind`).
fn position(v: &Vocab, toks: &[Tok], kind: Option<&str>) -> Option<(Ordinal, String)> {
    let mut ord = None;
    let mut noun = None;
    for t in toks {
        match &t.kind {
            Kind::Ordinal(o) if ord.is_none() => ord = Some(*o),
            Kind::Noun { word, plural: false } if v.kinds.contains(word) && noun.is_none() => noun = Some(word.clone()),
            Kind::Det { all: false } => {}
            Kind::Filler if t.text == "one" && kind.is_some() => noun = kind.map(str::to_string),
            _ => return None,
        }
    }
    Some((ord?, noun?))
}

/// The tokens with each such parenthesis dropped.
pub(super) fn drop_restated(v: &Vocab, things: &[Thing], toks: Vec<Tok>) -> Vec<Tok> {
    let np = |t: &Tok| matches!(t.kind, Kind::Ordinal(_) | Kind::Noun { .. } | Kind::Det { all: false });
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let close = (i + 1..toks.len().min(i + 6)).find(|&k| toks[k].kind == Kind::Punct(')'));
        let (true, Some(close)) = (toks[i].kind == Kind::Punct('('), close) else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        let start = out.iter().rposition(|t| !np(t)).map_or(0, |k| k + 1);
        let before = position(v, &out[start..], None);
        let again = before.as_ref().and_then(|(_, kind)| position(v, &toks[i + 1..close], Some(kind)));
        let same = match (&before, &again) {
            (Some((a, ka)), Some((b, kb))) if ka == kb => {
                let n = things.iter().filter(|t| t.is(ka)).count();
                index(*a, n).is_some() && index(*a, n) == index(*b, n)
            }
            _ => false,
        };
        if same {
            i = close + 1;
        } else {
            out.push(toks[i].clone());
            i += 1;
        }
    }
    out
}
