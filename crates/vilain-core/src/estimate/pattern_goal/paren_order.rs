//! An order said in parentheses in a sentence with a heading before ":" ("Target tower (top to
//! bottom): A, B, C", "right peg: A, B, C (bottom up)") is the heading's order, as "Target
//! tower, top to bottom: A, B, C" says it: moved to just before the ":" it goes with (the next
//! one after it, or the last one before it when it follows the list). Without it the
//! parenthesis was read as a tower told aside, which a list names none of, and the sentence
//! was refused. Only a parenthesis of an order alone, and only where the heading says no order
//! of its own; with no heading, one at the sentence's end is the list's order ("pink / red /
//! yellow / green (top to bottom)"); anything else stays for `parentheses` in `mod.rs`.

use super::words::sentence_end as ends;
use super::words::{End, Kind, Tok};

/// The tokens with each such parenthesis moved into its heading.
pub(super) fn move_orders(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out = Vec::with_capacity(toks.len());
    let mut start = 0;
    while start < toks.len() {
        let end = toks[start..].iter().position(ends).map_or(toks.len(), |p| start + p + 1);
        out.extend(sentence(&toks[start..end]));
        start = end;
    }
    out
}

fn sentence(s: &[Tok]) -> Vec<Tok> {
    let Some(open) = s.iter().position(|t| t.kind == Kind::Punct('(')) else { return s.to_vec() };
    let Some(close) = s[open..].iter().position(|t| t.kind == Kind::Punct(')')).map(|p| open + p) else {
        return s.to_vec();
    };
    let inner = &s[open + 1..close];
    let order_only = inner.iter().any(|t| matches!(t.kind, Kind::Order(_)))
        && inner.iter().all(|t| matches!(t.kind, Kind::Order(_) | Kind::Filler | Kind::Punct(',')));
    let colon = |t: &Tok| t.kind == Kind::Punct(':');
    let target = s[close..].iter().position(colon).map(|p| close + p).or_else(|| s[..open].iter().rposition(colon));
    // "pink/red/yellow/green (top to bottom)": with no heading, an order alone in parentheses
    // at the sentence's end is the list's, as ", top to bottom" after it is.
    let last = s[close + 1..].iter().all(ends);
    let other = s.iter().enumerate().any(|(k, t)| matches!(t.kind, Kind::Order(_)) && !(open..=close).contains(&k));
    if target.is_none() && order_only && last && !other && open > 0 {
        let mut out: Vec<Tok> = s[..open].to_vec();
        if out.last().is_some_and(|t| t.kind != Kind::Punct(',')) {
            out.push(Tok { text: ",".into(), col: s[open].col, kind: Kind::Punct(',') });
        }
        out.extend(inner.iter().filter(|t| t.kind != Kind::Punct(',')).cloned());
        out.extend(s[close + 1..].iter().cloned());
        return out;
    }
    let Some(c) = target.filter(|_| order_only) else { return s.to_vec() };
    // The heading of that ":": from the ":" before it, if any.
    let head_from = s[..c].iter().rposition(colon).map_or(0, |p| p + 1);
    let said = s[head_from..c].iter().enumerate().any(|(k, t)| {
        let k = head_from + k;
        matches!(t.kind, Kind::Order(_)) && !(open..=close).contains(&k)
    });
    if said {
        return s.to_vec();
    }
    let comma = Tok { text: ",".into(), col: s[open].col, kind: Kind::Punct(',') };
    let mut moved = vec![comma];
    moved.extend(inner.iter().filter(|t| t.kind != Kind::Punct(',')).cloned());
    let mut out = Vec::with_capacity(s.len());
    for (k, t) in s.iter().enumerate() {
        if k == c {
            out.extend(moved.iter().cloned());
        }
        if !(open..=close).contains(&k) {
            out.push(t.clone());
        }
    }
    // A comma left before the ":" or at the sentence's end by the parenthesis taken out.
    out.dedup_by(|b, a| a.kind == Kind::Punct(',') && b.kind == Kind::Punct(','));
    out
}

/// "orange (bottom), pink, blue, purple (top)": a parenthesis right after a name that holds only
/// an end of the tower ("bottom", "top", "base", "at the bottom") says that end of it, as
/// "orange at the bottom" does; read in place as the end. Without it "bottom" alone was an
/// unknown word (or, with "at the", a tower told aside that names no object).
pub(super) fn ends_in_place(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        let after_name = out.last().is_some_and(|p| matches!(p.kind, Kind::Noun { .. }));
        let closes = toks.get(i + 2).is_some_and(|c| c.kind == Kind::Punct(')'));
        let end = toks.get(i + 1).and_then(|w| match (&w.kind, w.text.as_str()) {
            (Kind::End(e), _) => Some(*e),
            (_, "bottom" | "base" | "lowest" | "bottommost") => Some(End::Bottom),
            (_, "top" | "highest" | "topmost") => Some(End::Top),
            _ => None,
        });
        match end.filter(|_| t.kind == Kind::Punct('(') && after_name && closes) {
            Some(e) => {
                let w = &toks[i + 1];
                out.push(Tok { text: w.text.clone(), col: w.col, kind: Kind::End(e) });
                i += 3;
            }
            None => {
                out.push(t.clone());
                i += 1;
            }
        }
    }
    out
}
