//! "Goal: the right rod has orange (bottom), pink, blue, purple (top)", "the bowl should have
//! the carrot and the tomato in it": "has" after a place is what it holds, read as the relation
//! whose words say so ("holds", `reverse` in `[goal]`). Only where the sentence speaks of the
//! goal: after a heading of state words ("Goal:", "Final:") or a modal ("should have", "must
//! have", "needs to have", "will have"); elsewhere "the left peg has four disks" may tell the
//! scene as it is, and "has" stays a word the grammar passes over.

use super::headings::{place_only, STATE_WORDS};
use super::words::sentence_end as ends;
use super::words::{Kind, Tok, Vocab};
use super::GoalGrammar;
use crate::estimate::vocabulary::Thing;

/// The tokens with each such "has" read as "holds".
pub(super) fn has_as_holds(g: &GoalGrammar, v: &Vocab, things: &[Thing], mut toks: Vec<Tok>) -> Vec<Tok> {
    let Some(ri) = g.relations.iter().position(|r| r.reverse && r.words.iter().any(|w| w == "holds")) else {
        return toks;
    };
    let mut start = 0;
    for i in 0..toks.len() {
        if ends(&toks[i]) {
            start = i + 1;
            continue;
        }
        if !matches!(toks[i].text.as_str(), "has" | "have") {
            continue;
        }
        // The place before it, back to the sentence's start or its heading's ":".
        let mut k = i;
        let modal = k > start && matches!(toks[k - 1].text.as_str(), "should" | "must" | "will" | "to" | "shall");
        if modal {
            k -= 1;
            if k > start && matches!(toks[k - 1].text.as_str(), "needs" | "need" | "has" | "ought") {
                k -= 1;
            }
        }
        let np_end = k;
        while k > start
            && matches!(
                toks[k - 1].kind,
                Kind::Det { all: false } | Kind::Ordinal(_) | Kind::Number(_) | Kind::Noun { .. }
            )
        {
            k -= 1;
        }
        let nouns: Vec<&str> = toks[k..np_end]
            .iter()
            .filter_map(|t| if let Kind::Noun { word, .. } = &t.kind { Some(word.as_str()) } else { None })
            .collect();
        let [noun] = nouns.as_slice() else { continue };
        if !place_only(g, v, things, noun) {
            continue;
        }
        // What comes before the place: the sentence's start, or a heading of state words.
        let before = &toks[start..k];
        let headed = matches!(before.last(), Some(t) if t.kind == Kind::Punct(':'))
            && before[..before.len() - 1]
                .iter()
                .all(|t| STATE_WORDS.contains(&t.text.as_str()) || matches!(t.text.as_str(), "the" | "at" | "in"))
            && before.len() > 1;
        let opens = before.iter().all(|t| matches!(t.kind, Kind::Filler | Kind::Conj | Kind::Then));
        // What it holds: a phrase, which may begin with a state ("sliced cucumber", a
        // participle before its noun).
        let stated = |k: usize| {
            toks.get(k).is_some_and(|t| matches!(t.kind, Kind::Adjective(_) | Kind::Action(_)))
                && toks.get(k + 1).is_some_and(|t| matches!(t.kind, Kind::Noun { .. }))
        };
        let participle = stated(i + 1);
        let next_np = participle
            || toks.get(i + 1).is_some_and(|t| matches!(t.kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Size(_)));
        if next_np && (headed || (modal && opens)) {
            toks[i].kind = Kind::Relation(vec![ri]);
            toks[i].text = "holds".into();
            // After "have" the lexer took the participle for the verb ("have sliced"); after
            // "holds" it is the state of what is held.
            if let (true, Some(a)) = (participle, v.adjective(&toks[i + 1].text)) {
                toks[i + 1].kind = Kind::Adjective(a);
            }
        }
    }
    toks
}
