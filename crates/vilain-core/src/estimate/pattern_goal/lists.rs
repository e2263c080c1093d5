//! Several towers told in one sentence, each after a label ("one stack is A, B, C and the other
//! is D, E"; "a tower of A over B and another of C over D"; "the first ... ; and the second
//! with ..."): the labels are dropped and each tower becomes a sentence of its own, with the
//! sentence's order ("from bottom to top") when it has none.

use super::words::{Kind, Tok};

/// Words that name a tower among several.
const LABELS: &[&str] = &["other", "another", "second", "first", "one"];
/// What may follow a label before the tower itself: "the other stack is", "another of", "one
/// that goes", "another which reads".
const AFTER_LABEL: &[&str] = &[
    "is", "of", "with", "should", "be", "has", "will", "one", "stack", "tower", "pile", "that", "which", "goes",
    "reads",
];

/// The label that starts at `i` (after a conjunction or comma, or at a sentence's start): its
/// length, or none. A label is never followed by a noun ("the other blocks" names blocks).
fn label(toks: &[Tok], i: usize) -> Option<usize> {
    let mut j = i;
    // "...; in the second, red goes over purple".
    while toks.get(j).is_some_and(|t| t.kind == Kind::Conj || t.kind == Kind::Punct(',') || t.text == "in") {
        j += 1;
    }
    if toks.get(j).is_some_and(|t| matches!(t.kind, Kind::Det { all: false })) {
        j += 1;
    }
    if !toks.get(j).is_some_and(|t| LABELS.contains(&t.text.as_str())) {
        return None;
    }
    j += 1;
    // "another from the bottom up: ...", "the second, top to bottom: ...".
    let mut followed = toks.get(j).is_some_and(|t| matches!(t.kind, Kind::Order(_) | Kind::Punct(':' | ',')));
    while let Some(t) = toks.get(j).filter(|_| !followed) {
        let lead = AFTER_LABEL.contains(&t.text.as_str()) || t.kind == Kind::Collective;
        if !lead {
            break;
        }
        followed = true;
        j += 1;
    }
    // "one stack is", "the second with", "another of": the label needs its lead words, so that
    // "the other" alone, or "the first block", stays what it says.
    let next_noun = toks.get(j).is_some_and(|t| matches!(t.kind, Kind::Noun { plural: true, .. }));
    (followed && !next_noun).then_some(j - i)
}

/// The tokens with each tower's label dropped and a sentence end before each later tower.
pub(super) fn split_towers(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::new();
    let mut order: Option<Tok> = None;
    let mut i = 0;
    let mut sentence_start = true;
    while i < toks.len() {
        let t = &toks[i];
        if matches!(t.kind, Kind::Punct('.' | '!' | '?')) {
            order = None;
        }
        if let Kind::Order(_) = t.kind {
            order.get_or_insert_with(|| t.clone());
        }
        let joint = matches!(t.kind, Kind::Conj | Kind::Punct(','));
        if sentence_start || joint {
            if let Some(n) = label(&toks, i) {
                let rest = &toks[i + n..];
                let piece_end = rest.iter().position(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')));
                let piece = &rest[..piece_end.unwrap_or(rest.len())];
                let told = piece.iter().any(|t| matches!(t.kind, Kind::Order(_) | Kind::Relation(_) | Kind::End(_)));
                if !sentence_start {
                    // "Make two towers, one with ...": what came before names no block, a heading.
                    let since = out
                        .iter()
                        .rposition(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ':')))
                        .map_or(0, |p| p + 1);
                    let heading = !out[since..].iter().any(|t| {
                        matches!(t.kind, Kind::Relation(_) | Kind::End(_) | Kind::Noun { .. } | Kind::Order(_))
                    });
                    let end = if heading { ':' } else { ';' };
                    out.push(Tok { text: end.to_string(), col: t.col, kind: Kind::Punct(end) });
                    if let (false, Some(o)) = (told, &order) {
                        out.push(o.clone());
                        out.push(Tok { text: ":".into(), col: t.col, kind: Kind::Punct(':') });
                    }
                }
                i += n;
                sentence_start = false;
                continue;
            }
        }
        sentence_start = matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ':'));
        out.push(t.clone());
        i += 1;
    }
    out
}
