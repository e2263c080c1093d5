//! "Only the top disk can be moved.", "move one disk at a time": a sentence that only says how
//! the objects may be moved (one at a time, only from the top) says nothing of where they end,
//! and is dropped, as a size rule is checked and a sentence that frees something is dropped.
//! Only a sentence made of the words of such a rule and the kind's names, with "at a time" or
//! "the top ... moved" in it (or such a part before ", and" in a sentence); any other word
//! keeps it, for the grammar to read or refuse.

use super::words::sentence_end as ends;
use super::words::{Kind, Tok, Vocab};

const WORDS: &[&str] = &[
    "only",
    "the",
    "a",
    "one",
    "top",
    "topmost",
    "uppermost",
    "can",
    "may",
    "could",
    "be",
    "is",
    "moved",
    "lifted",
    "taken",
    "picked",
    "up",
    "move",
    "moves",
    "at",
    "time",
    "you",
    "ever",
    "each",
    "per",
    "turn",
    "step",
    "single",
    "and",
    ",",
];

fn rule(v: &Vocab, s: &[Tok]) -> bool {
    let words: Vec<&str> = s.iter().flat_map(|t| t.text.split(' ')).collect();
    let known = s.iter().all(|t| {
        t.text.split(' ').all(|w| WORDS.contains(&w))
            || matches!(&t.kind, Kind::Noun { word, .. } if v.kinds.contains(word))
            || t.kind == Kind::Filler
    });
    let at_a_time = words.windows(3).any(|w| w == ["at", "a", "time"]);
    let from_top = words.contains(&"top") && words.iter().any(|w| matches!(*w, "moved" | "lifted" | "taken"));
    !s.is_empty() && known && (at_a_time || from_top)
}

/// The tokens without such sentences.
pub(super) fn drop_move_rules(v: &Vocab, toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut start = 0;
    while start < toks.len() {
        let end = toks[start..].iter().position(ends).map_or(toks.len(), |p| start + p);
        let s = &toks[start..end];
        // "Only the top disk can be moved, and a disk can't go onto a smaller one": a rule
        // before ", and" goes, and the rest of the sentence stays.
        let lead = s
            .iter()
            .position(|t| t.kind == Kind::Conj)
            .filter(|&k| k > 0 && s[k - 1].kind == Kind::Punct(',') && rule(v, &s[..k - 1]));
        if let Some(k) = lead {
            out.extend(s[k + 1..].iter().cloned());
            if end < toks.len() {
                out.push(toks[end].clone());
            }
        } else if !rule(v, s) {
            out.extend(s.iter().cloned());
            if end < toks.len() {
                out.push(toks[end].clone());
            }
        }
        start = end + 1;
    }
    out
}
