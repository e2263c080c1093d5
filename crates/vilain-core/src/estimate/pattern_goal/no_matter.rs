//! "Nothing else matters.", "The red block doesn't matter.", "the rest is irrelevant": a
//! sentence that says only that something is free says nothing of the goal, and is dropped
//! (before, its words were unknown and the instruction was refused). Only a whole sentence of
//! that shape, its subject "nothing else", "the rest" or names of objects. "I don't care about
//! the rest", "we do not care where the other blocks go" says the same with the speaker as the
//! subject: after "care" only what names the objects left free.

use super::words::sentence_end as ends;
use super::words::{Kind, Tok};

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
    if let Some(c) = s.iter().position(|t| t.text == "care") {
        let before: Vec<&str> = s[..c].iter().flat_map(|t| t.text.split(' ')).collect();
        let lead = matches!(before.as_slice(), [.., "dont"] | [.., "do", "not"] if before.len() <= 3);
        let subject = before.len() < 2 || matches!(before[0], "i" | "we") || before == ["do", "not"];
        return lead && subject && cares_not_about(&s[c + 1..]);
    }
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

/// After "care": what is left free, and nothing that places ("about the rest", "where the
/// other blocks go", "about yellow"); it must name the objects or "the rest", "the others",
/// "anything else".
fn cares_not_about(after: &[Tok]) -> bool {
    const FREE: &[&str] = &[
        "about",
        "where",
        "what",
        "happens",
        "to",
        "the",
        "rest",
        "others",
        "other",
        "anything",
        "everything",
        "else",
        "go",
        "goes",
        "end",
        "ends",
        "up",
    ];
    let fits = |t: &Tok| {
        matches!(t.kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Size(_) | Kind::Conj | Kind::Punct(','))
            || t.text.split(' ').all(|w| FREE.contains(&w))
    };
    let names = |t: &Tok| {
        matches!(t.kind, Kind::Noun { .. }) || t.text.split(' ').any(|w| matches!(w, "rest" | "others" | "else"))
    };
    after.first().is_some_and(|t| matches!(t.text.as_str(), "about" | "where" | "what"))
        && after.iter().all(fits)
        && after.iter().any(names)
}

/// "Hanoi time!", "Could you solve this Hanoi for me?", "Tower of Hanoi.": a sentence that only
/// names the task says nothing of its goal either.
fn names_task(s: &[Tok]) -> bool {
    const TASK: &[&str] = &[
        "hanoi", "puzzle", "tower", "towers", "of", "the", "this", "a", "solve", "do", "play", "time", "could", "can",
        "would", "you", "please", "for", "me", "us", "lets", "let", "game",
    ];
    let words: Vec<&str> = s.iter().flat_map(|t| t.text.split(' ')).collect();
    words.iter().any(|w| matches!(*w, "hanoi" | "puzzle")) && words.iter().all(|w| TASK.contains(w))
}

/// "Solve this Tower of Hanoi puzzle by moving the stack to the right peg", "Solve the Hanoi
/// puzzle so the entire tower ends up on peg 3": a lead that only names the task, joined by "by"
/// or "so (that)" to what is to be done, says nothing more than what follows it; where the
/// sentence has such a lead, the index of the first token after its joining word, else 0.
fn task_lead(s: &[Tok]) -> usize {
    let joins = |t: &Tok| matches!(t.text.as_str(), "by" | "so" | "so that" | "such that");
    let Some(j) = s.iter().position(joins) else { return 0 };
    let skip = if s.get(j + 1).is_some_and(|t| t.text == "that") { j + 2 } else { j + 1 };
    if j > 0 && names_task(&s[..j]) && skip < s.len() {
        skip
    } else {
        0
    }
}

/// The tokens without such sentences.
pub(super) fn drop_free(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut start = 0;
    while start < toks.len() {
        let end = toks[start..].iter().position(ends).map_or(toks.len(), |p| start + p);
        let s = &toks[start..end];
        if !free(s) && !names_task(s) {
            out.extend(s[task_lead(s)..].iter().cloned());
            if end < toks.len() {
                out.push(toks[end].clone());
            }
        }
        start = end + 1;
    }
    out
}
