//! "the tomato, carrot and cucumber should all be sliced and in the bowl": a quantifier floated
//! after its subject, between the modal or auxiliary and the verb, says only that the subject
//! is meant whole, as "all three" after a list does. Read as a noun phrase of its own it named
//! every object of the scene (the knife and the board too) and was refused as ambiguous; it is
//! passed over where the subject named before it has a noun. Before a noun ("all the
//! vegetables") it stays a quantifier.

use super::words::{Kind, Tok};

/// Modals and auxiliaries a floated quantifier follows.
const AUX: &[&str] =
    &["should", "must", "will", "would", "shall", "can", "could", "may", "might", "are", "were", "have", "had"];

/// Verbs of being and ending up it comes before.
const BE: &[&str] = &["be", "been", "end", "ending", "get", "go", "stay", "sit", "wind"];

/// The tokens with each floated "all" passed over ("both" there is read already: "are both
/// uncovered").
pub(super) fn pass_floated(mut toks: Vec<Tok>) -> Vec<Tok> {
    for i in 1..toks.len().saturating_sub(1) {
        if toks[i].text != "all" || !matches!(toks[i].kind, Kind::Det { .. }) {
            continue;
        }
        let after_aux = AUX.contains(&toks[i - 1].text.as_str());
        let next = &toks[i + 1];
        let before_be = BE.contains(&next.text.as_str()) || matches!(next.kind, Kind::Adjective(_) | Kind::Already);
        // Its subject: a noun before the auxiliary, in the same sentence.
        let subject = toks[..i - 1]
            .iter()
            .rev()
            .take_while(|t| !matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ':') | Kind::Then))
            .any(|t| matches!(t.kind, Kind::Noun { .. }));
        if after_aux && before_be && subject {
            toks[i].kind = Kind::Filler;
        }
    }
    toks
}
