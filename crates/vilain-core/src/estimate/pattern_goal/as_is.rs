//! "leaving purple on red as it is", "the purple should stay where it is, on red", "leave yellow
//! on pink and pink on green as they are now": after a verb of keeping, "as it is" and "where
//! it is" say that the thing kept is there now, which the goal does not depend on (what stays
//! is in the goal either way, where the relation builds towers): the words go. Only after such
//! a verb in the same clause; elsewhere ("put it where it is") they stay, and are refused.

use super::words::{Kind, Tok};

/// Not "keep": "keeping it as it is" is an order kept (`idioms::same_order`), a rule.
const KEEP: &[&str] =
    &["leave", "leaves", "leaving", "left", "stay", "stays", "staying", "remain", "remains", "remaining"];

fn clause_end(t: &Tok) -> bool {
    matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?') | Kind::Then)
}

/// How many tokens from `i` say "as it is (now)", "where they are", when they do.
fn said_at(toks: &[Tok], i: usize) -> Option<usize> {
    if !matches!(toks[i].text.as_str(), "as" | "where") {
        return None;
    }
    // Words with the token each comes from ("it is" may be one token).
    let mut words: Vec<(&str, usize)> = Vec::new();
    for (k, t) in toks.iter().enumerate().skip(i + 1).take(5) {
        words.extend(t.text.split(' ').map(|w| (w, k)));
    }
    let w: Vec<&str> = words.iter().map(|(w, _)| *w).collect();
    let be = |x: &str| matches!(x, "is" | "are" | "sits" | "sit" | "stands" | "stand");
    let mut n = match w.as_slice() {
        [p, b, ..] if matches!(*p, "it" | "they") && be(b) => 2,
        _ => return None,
    };
    match w.get(n..).unwrap_or_default() {
        ["now" | "currently", ..] => n += 1,
        ["right", "now", ..] => n += 2,
        _ => {}
    }
    // It must end at a token's end.
    let last = words[n - 1].1;
    (words.get(n).is_none_or(|(_, k)| *k != last)).then_some(last + 1 - i)
}

/// The tokens without such words.
pub(super) fn drop_as_is(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        // "keep" only where it was read as a verb that places (`keep.rs`).
        let keeps = |t: &Tok| KEEP.contains(&t.text.as_str()) || (t.kind == Kind::Place && t.text.starts_with("keep"));
        let kept = out.iter().rev().take_while(|t| !clause_end(t)).any(keeps);
        match said_at(&toks, i).filter(|_| kept) {
            Some(n) => {
                i += n;
                // "stay where it is, on red": the comma after it went with it.
                if out.last().is_some_and(keeps) && toks.get(i).is_some_and(|t| t.kind == Kind::Punct(',')) {
                    i += 1;
                }
            }
            None => {
                out.push(toks[i].clone());
                i += 1;
            }
        }
    }
    out
}
