//! "On the third peg, stack orange, then pink, blue and purple last": where disks stack widest
//! first, "then" between the members of one verb's list (and "first" after its first member)
//! only says the order they go on in, bottom up, which the stack's sizes must agree with; read
//! as the list with that order ("stack orange, pink, blue and purple from the bottom up"). Only where everything after the verb is
//! that list, and at most its place after it; elsewhere "then" still starts a clause.

use super::words::sentence_end as ends;
use super::words::{np_word, per_clause, Kind, Order, Tok};
use super::{GoalGrammar, StackOrder};

fn read(s: &[Tok]) -> Option<Vec<Tok>> {
    let v = s.iter().position(|t| t.kind == Kind::Place && matches!(t.text.as_str(), "stack" | "pile"))?;
    let rest = &s[v + 1..];
    let place = rest.iter().position(|t| matches!(t.kind, Kind::Relation(_))).unwrap_or(rest.len());
    let (list, tail) = rest.split_at(place);
    let first = |t: &Tok| t.text == "first" && matches!(t.kind, Kind::Then | Kind::Ordinal(_));
    let fits = |t: &Tok| np_word(t) || matches!(t.kind, Kind::Conj | Kind::Then | Kind::Punct(',')) || first(t);
    let thens = list.iter().filter(|t| t.kind == Kind::Then).count();
    let members = list.iter().filter(|t| matches!(t.kind, Kind::Noun { .. })).count();
    let placed = tail.is_empty() || tail[1..].iter().all(np_word);
    if thens == 0 || members < 2 || !list.iter().all(fits) || !placed || list.first().is_some_and(|t| !np_word(t)) {
        return None;
    }
    let mut out = s[..=v].to_vec();
    out.extend(list.iter().filter(|t| t.kind != Kind::Then && !first(t)).cloned());
    // The order said, for the sizes to check ("green first, then blue, then pink" is refused).
    let col = list.last().map_or(s[v].col, |t| t.col);
    out.push(Tok { text: "from the bottom up".into(), col, kind: Kind::Order(Order::BottomToTop) });
    out.extend(tail.iter().cloned());
    Some(out)
}

/// The tokens with each such list read without its "then".
pub(super) fn drop_list_thens(g: &GoalGrammar, toks: Vec<Tok>) -> Vec<Tok> {
    if !g.relations.iter().any(|r| r.stack == Some(StackOrder::WidestFirst)) {
        return toks;
    }
    per_clause(toks, ends, |s| read(s).unwrap_or_else(|| s.to_vec()))
}
