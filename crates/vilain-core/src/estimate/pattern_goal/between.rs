//! "green at the bottom and yellow at the top, with orange, blue and red in between, going up":
//! a tower told by its two ends and the members "in between" them is the list from one end to
//! the other, read as "green at the bottom, then orange, then blue, then red, and yellow at the
//! top" (the form `tower.rs` reads). Several members in between need their order said ("going
//! up", "from the bottom", "top to bottom"); one needs none. Anything else in the tower's words
//! leaves the sentence as it is, where "between" is refused.

use super::words::{np_word, per_clause, End, Kind, Order, Tok};

fn ends(t: &Tok) -> bool {
    matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?' | ':'))
}

/// The noun phrase before `at` ("green", "green ends up"): its start and end, past a verb of
/// being placed and fillers between it and `at`.
fn np_before(s: &[Tok], at: usize) -> Option<(usize, usize)> {
    let end = s[..at].iter().rposition(|t| !matches!(t.kind, Kind::Place | Kind::Filler) || np_word(t))? + 1;
    let start = s[..end].iter().rposition(|t| !np_word(t)).map_or(0, |k| k + 1);
    (start < end && s[start..end].iter().any(|t| matches!(t.kind, Kind::Noun { .. }))).then_some((start, end))
}

/// The tower rewritten, for the sentence part `s` (no sentence end in it), when it is one.
fn rewrite(s: &[Tok]) -> Option<Vec<Tok>> {
    let b = s.iter().position(|t| t.text == "between")?;
    let lead = b.checked_sub(1).filter(|&k| s[k].text == "in")?;
    // The members: names, commas and "and" back from "in between".
    let mut m0 =
        (0..lead).rev().find(|&k| !(np_word(&s[k]) || matches!(s[k].kind, Kind::Conj | Kind::Punct(','))))? + 1;
    while m0 < lead && matches!(s[m0].kind, Kind::Conj | Kind::Punct(',')) {
        m0 += 1;
    }
    let mut members: Vec<&[Tok]> = Vec::new();
    let mut k = m0;
    while k < lead {
        let e = (k..lead).find(|&j| !np_word(&s[j])).unwrap_or(lead);
        if e == k || !s[k..e].iter().any(|t| matches!(t.kind, Kind::Noun { .. })) {
            return None;
        }
        members.push(&s[k..e]);
        k = (e..lead).find(|&j| !matches!(s[j].kind, Kind::Conj | Kind::Punct(','))).unwrap_or(lead);
    }
    // The order said after it: "in that order", ",", "going up", "from the bottom".
    let mut order = None;
    let mut j = b + 1;
    while j < s.len() {
        match (&s[j].kind, s[j].text.as_str()) {
            (Kind::Order(o), _) => order = Some(*o),
            (_, "going" | "working" | "reading") => match s.get(j + 1).map(|t| t.text.as_str()) {
                Some("up" | "upward" | "upwards") => {
                    order = Some(Order::BottomToTop);
                    j += 1;
                }
                Some("down" | "downward" | "downwards") => {
                    order = Some(Order::TopToBottom);
                    j += 1;
                }
                _ => return None,
            },
            (Kind::Punct(','), _) | (Kind::Filler, "in that order" | "in this order") => {}
            _ => break,
        }
        j += 1;
    }
    if j < s.len() || members.is_empty() || (members.len() > 1 && order.is_none()) {
        return None;
    }
    if order == Some(Order::TopToBottom) {
        members.reverse();
    }
    // The two ends, each after its name, before the members.
    let end_at = |e: End| s[..m0].iter().position(|t| t.kind == Kind::End(e));
    let (bot, top) = (end_at(End::Bottom)?, end_at(End::Top)?);
    let ((nb, eb), (nt, et)) = (np_before(s, bot)?, np_before(s, top)?);
    let start = nb.min(nt);
    // Between the ends, only what joins them: "and", commas, "with", "ends up", fillers.
    let tower = [nb..bot + 1, nt..top + 1];
    let joins = (start..m0).all(|k| {
        tower.iter().any(|r| r.contains(&k))
            || matches!(s[k].kind, Kind::Conj | Kind::Punct(',') | Kind::With | Kind::Place | Kind::Filler)
            || s[k].text == "with"
    });
    if !joins {
        return None;
    }
    let comma = |col| Tok { text: ",".into(), col, kind: Kind::Punct(',') };
    let then = |col| Tok { text: "then".into(), col, kind: Kind::Then };
    let mut out: Vec<Tok> = s[..start].to_vec();
    out.extend(s[nb..eb].iter().cloned());
    out.push(s[bot].clone());
    for m in &members {
        out.push(comma(m[0].col));
        out.push(then(m[0].col));
        out.extend(m.iter().cloned());
    }
    out.push(comma(s[nt].col));
    out.push(Tok { text: "and".into(), col: s[nt].col, kind: Kind::Conj });
    out.extend(s[nt..et].iter().cloned());
    out.push(s[top].clone());
    Some(out)
}

/// The tokens with each such tower told end to end.
pub(super) fn in_between(toks: Vec<Tok>) -> Vec<Tok> {
    per_clause(toks, ends, |part| rewrite(part).unwrap_or_else(|| part.to_vec()))
}
