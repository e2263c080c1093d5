//! "Keep the tops of yellow and red clear", "leave the top of the red block free": the top of a
//! block that is to be clear is the block said to be clear, read as "keep yellow and red clear".
//! Only where a word of clearness follows in the same sentence, and "the top(s) of" does not
//! follow a relation word or "at" ("put red at the top of yellow" stays unread).

use super::words::sentence_end as ends;
use super::words::{Kind, Tok};

const CLEAR: &[&str] = &["clear", "uncovered", "free", "bare", "exposed", "unobstructed"];

const TOWERS: &[&str] = &["tower", "towers", "stack", "stacks", "pile", "piles", "column", "columns"];

/// The tokens with each such "the top(s) of" dropped.
pub(super) fn tops_as_blocks(toks: Vec<Tok>) -> Vec<Tok> {
    let mut drop = vec![false; toks.len()];
    for i in 1..toks.len().saturating_sub(1) {
        if !matches!(toks[i].text.as_str(), "top" | "tops") || toks[i + 1].text != "of" || toks[i - 1].text != "the" {
            continue;
        }
        let before = i.checked_sub(2).map(|k| &toks[k]);
        let opens = before.is_none_or(|t| {
            matches!(t.kind, Kind::Punct(_) | Kind::Conj)
                || t.text
                    .split(' ')
                    .next_back()
                    .is_some_and(|w| matches!(w, "keep" | "leave" | "make" | "have" | "with" | "and" | "that" | "sure"))
        });
        let rest: Vec<&Tok> = toks[i + 2..].iter().take_while(|t| !ends(t)).collect();
        let Some(c) = rest.iter().position(|t| CLEAR.contains(&t.text.as_str())) else { continue };
        // "the tops of both towers" is read where towers are (`idioms.rs`).
        let towers = rest[..c].iter().any(|t| TOWERS.contains(&t.text.as_str()));
        if opens && !towers {
            drop[i - 1] = true;
            drop[i] = true;
            drop[i + 1] = true;
        }
    }
    toks.into_iter().zip(drop).filter(|(_, d)| !d).map(|(t, _)| t).collect()
}
