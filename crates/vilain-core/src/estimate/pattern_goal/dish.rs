//! "I want a bit of salad.", "I'm making a little salad, so chop the tomato ...", "I'm making a
//! salad - chop that cucumber ...": a sentence or a lead clause that only names the dish being
//! made says why, never what goes where, which the words after it say. It is dropped (with the
//! "so" after it); before, the dish was an unknown word. Only a subject "I"/"we", a verb of
//! wanting or making, an article or a small amount, and a dish's name. So is a phrase of purpose
//! that ends its clause, "for" and the dish ("chop up the cucumber and tomato for a salad?").

use super::words::{Kind, Tok};

const DISHES: &[&str] = &["salad", "soup", "stew", "snack", "lunch", "dinner", "meal", "side"];

/// The words of the clause, from `at`, if it is one: its length.
fn names_dish(toks: &[Tok], at: usize) -> Option<usize> {
    let word = |k: usize| toks.get(k).map(|t| t.text.as_str());
    let mut k = at;
    if !matches!(word(k), Some("i" | "we")) {
        return None;
    }
    k += 1;
    while matches!(word(k), Some("am" | "are" | "would" | "id" | "just" | "really")) {
        k += 1;
    }
    if !matches!(word(k), Some("want" | "need" | "like" | "making" | "preparing" | "doing" | "fixing")) {
        return None;
    }
    k += 1;
    while matches!(word(k), Some("a" | "an" | "some" | "bit" | "of" | "little" | "small" | "quick" | "simple" | "nice"))
    {
        k += 1;
    }
    if !word(k).is_some_and(|w| DISHES.contains(&w)) {
        return None;
    }
    Some(k + 1 - at)
}

/// "for a salad" from `at`, ending its clause (at a stop, a comma, "and", "then" or the end): its
/// length.
fn for_dish(toks: &[Tok], at: usize) -> Option<usize> {
    let word = |k: usize| toks.get(k).map(|t| t.text.as_str());
    if word(at) != Some("for") {
        return None;
    }
    let mut k = at + 1;
    while matches!(
        word(k),
        Some("a" | "an" | "the" | "my" | "our" | "some" | "little" | "small" | "quick" | "simple" | "nice")
    ) {
        k += 1;
    }
    // Or before "and"/"then" and the next verb ("cut the tomato for the soup and drop it ...").
    let ends = toks.get(k + 1).is_none_or(|t| {
        matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ',')) || matches!(t.text.as_str(), "and" | "then")
    });
    (word(k).is_some_and(|w| DISHES.contains(&w)) && ends).then_some(k + 1 - at)
}

/// The tokens without such clauses.
pub(super) fn drop_dish(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        if let Some(n) = for_dish(&toks, i) {
            i += n;
            // "For a salad, chop ...": at a sentence's start, with its comma.
            let lead = out.last().is_none_or(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')));
            if lead && toks.get(i).is_some_and(|t| t.kind == Kind::Punct(',')) {
                i += 1;
            }
            continue;
        }
        // At a sentence's start, after a greeting ("Hey robot, ...") or a comma.
        let starts = out.last().is_none_or(|t| matches!(t.kind, Kind::Punct(',')))
            || out
                .iter()
                .rev()
                .take_while(|t| !matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')))
                .all(|t| matches!(t.kind, Kind::Filler | Kind::Punct(',')));
        let Some(n) = names_dish(&toks, i).filter(|_| starts) else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        let mut k = i + n;
        // Its end: the sentence's, or a comma or dash and "so" before what to do.
        match toks.get(k).map(|t| &t.kind) {
            None | Some(Kind::Punct('.' | ';' | '!' | '?')) => {
                k += 1;
            }
            Some(Kind::Punct(',' | ':')) => {
                k += 1;
                if toks.get(k).is_some_and(|t| t.text == "so") {
                    k += 1;
                }
            }
            // "I'm making a salad - chop that cucumber ...": a dash.
            _ if toks.get(k).is_some_and(|t| matches!(t.text.as_str(), "-" | "--" | "\u{2013}" | "\u{2014}")) => {
                k += 1;
            }
            _ => {
                out.push(toks[i].clone());
                i += 1;
                continue;
            }
        }
        i = k;
    }
    out
}
