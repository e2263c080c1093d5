//! "Nothing else matters.", "The red block doesn't matter.", "the rest is irrelevant": a
//! sentence that says only that something is free says nothing of the goal, and is dropped
//! (before, its words were unknown and the instruction was refused). Only a whole sentence of
//! that shape, its subject "nothing else", "the rest" or names of objects.

use super::words::{Kind, Tok};

fn ends(t: &Tok) -> bool {
    matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'))
}

fn free(s: &[Tok]) -> bool {
    let words: Vec<&str> = s.iter().flat_map(|t| t.text.split(' ')).collect();
    let np = |toks: &[Tok]| {
        !toks.is_empty()
            && toks.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
            && toks.iter().all(|t| {
                matches!(t.kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Size(_) | Kind::Conj | Kind::Punct(','))
                    || (t.kind == Kind::Filler && matches!(t.text.as_str(), "one" | "ones"))
            })
    };
    let said_free = |w: &[&str]| {
        matches!(
            w,
            ["doesnt" | "dont", "matter"]
                | ["does" | "do", "not", "matter"]
                | ["is" | "are", "irrelevant" | "unimportant"]
                | ["is" | "are", "not", "important"]
                | ["can", "go", "anywhere"]
        )
    };
    match words.as_slice() {
        ["nothing" | "anything" | "everything", "else", "matters" | "counts"] => true,
        ["nothing" | "anything" | "everything", "else", rest @ ..] | ["the", "rest", rest @ ..] => said_free(rest),
        _ => {
            // Names of objects, then what says they are free.
            let verb = s
                .iter()
                .position(|t| matches!(t.text.as_str(), "doesnt" | "dont" | "does" | "do" | "is" | "are" | "can"));
            verb.is_some_and(|v| {
                np(&s[..v]) && said_free(&s[v..].iter().flat_map(|t| t.text.split(' ')).collect::<Vec<_>>())
            })
        }
    }
}

/// The tokens without such sentences.
pub(super) fn drop_free(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut start = 0;
    while start < toks.len() {
        let end = toks[start..].iter().position(ends).map_or(toks.len(), |p| start + p);
        let s = &toks[start..end];
        if !free(s) {
            out.extend(s.iter().cloned());
            if end < toks.len() {
                out.push(toks[end].clone());
            }
        }
        start = end + 1;
    }
    out
}
