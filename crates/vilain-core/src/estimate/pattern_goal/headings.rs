//! Headings before ":" where nothing chains (hanoi, cooking), which would otherwise only give an
//! order: a place in the heading is the list's ("On the rightmost peg, from the bottom: A, B,
//! C"; "the right peg should end up with: A, B"), and a heading that places things is a
//! sentence of its own before an order, a tower or a rule ("Move the tower to the last peg,
//! keeping its order: A at the bottom, then B"; "... following the rule: never a larger disk on
//! a smaller one"), its order carried over to the list.

use super::words::sentence_end as ends;
use super::words::{per_clause, Kind, Tok, Vocab};
use super::GoalGrammar;
use crate::estimate::vocabulary::Thing;

fn verb(t: &Tok) -> bool {
    matches!(t.kind, Kind::Place | Kind::Action(_))
}

/// The tokens with each such heading rewritten.
pub(super) fn split_headings(g: &GoalGrammar, v: &Vocab, things: &[Thing], toks: Vec<Tok>) -> Vec<Tok> {
    per_clause(toks, ends, |sentence| rewrite(g, v, things, sentence))
}

fn rewrite(g: &GoalGrammar, v: &Vocab, things: &[Thing], sentence: &[Tok]) -> Vec<Tok> {
    let Some(c) = sentence.iter().position(|t| t.kind == Kind::Punct(':')) else { return sentence.to_vec() };
    // "final: right peg = A / B / C": a heading of state words alone before another heading
    // says only that what follows is the goal, which the next heading says as well.
    let stated = c > 0
        && sentence[..c]
            .iter()
            .all(|t| STATE_WORDS.contains(&t.text.as_str()) || matches!(t.text.as_str(), "goal" | "target"));
    if stated && sentence[c + 1..].iter().any(|t| t.kind == Kind::Punct(':')) {
        return rewrite(g, v, things, &sentence[c + 1..]);
    }
    if let Some(m) = super::chain_place::chain_on_heading(g, v, things, &sentence[..c], &sentence[c + 1..]) {
        return m;
    }
    if let Some(placed) = place_heading(g, v, things, &sentence[..c]) {
        let mut m = placed;
        m.extend(sentence[c..].iter().cloned());
        return rewrite_placed(g, &m);
    }
    rewrite_placed(g, sentence)
}

/// A class of places ("peg"), or a name whose objects are all places ("peg3", "Goal: peg3 =
/// orange (bottom) + green (top)").
pub(super) fn place_only(g: &GoalGrammar, v: &Vocab, things: &[Thing], w: &str) -> bool {
    let class = g.relations.iter().any(|r| r.y.split('|').any(|y| y == w))
        && g.relations.iter().all(|r| r.x.split('|').all(|x| x != w));
    let named: Vec<&Thing> = things.iter().zip(&v.bags).filter(|(_, b)| b.contains(w)).map(|(t, _)| t).collect();
    let places = !named.is_empty()
        && named
            .iter()
            .all(|t| g.relations.iter().any(|r| !r.reverse && t.is(&r.y)) && g.relations.iter().all(|r| !t.is(&r.x)));
    class || places
}

/// What a heading before an order says before its place, the state it describes: "final state
/// on the right peg, top to bottom:".
pub(super) const STATE_WORDS: &[&str] = &[
    "final",
    "finished",
    "resulting",
    "end",
    "state",
    "arrangement",
    "configuration",
    "layout",
    "setup",
    "result",
    // "Target on peg 3 (top to bottom): ...", "Goal: peg3 = ...".
    "target",
    "goal",
];

/// A heading that is a place and an order and nothing else ("Right peg, bottom up: A, B, C",
/// "Final right peg, top to bottom: ...", "Final state on the right peg, top to bottom: ...")
/// says where the list stands, as "on the right peg, bottom up:" does: its place gets the
/// relation it leaves out, and the words of the state it describes go. Only a place of a class
/// that nothing else is put on (a peg, not a disk): "Pink disk, bottom up:" stays a heading.
fn place_heading(g: &GoalGrammar, v: &Vocab, things: &[Thing], header: &[Tok]) -> Option<Vec<Tok>> {
    // Without an order, only a heading that is the place alone ("right peg: A, B, C"): kept as
    // a topic, the list or chain after it was read with the place left out, a goal short of
    // its bottom disk's place.
    let bare = header
        .iter()
        .all(|t| matches!(t.kind, Kind::Det { all: false } | Kind::Ordinal(_) | Kind::Number(_) | Kind::Noun { .. }));
    if !bare && !header.iter().any(|t| matches!(t.kind, Kind::Order(_))) {
        return None;
    }
    let mut skip = header
        .iter()
        .take_while(|t| matches!(t.kind, Kind::Filler | Kind::Unknown) && STATE_WORDS.contains(&t.text.as_str()))
        .count();
    // "final layout of the right peg".
    if skip > 0 && header.get(skip).is_some_and(|t| t.text == "of") {
        skip += 1;
    }
    let rest = &header[skip..];
    let first = rest.first()?;
    if matches!(first.kind, Kind::Relation(_)) {
        return (skip > 0).then(|| rest.to_vec());
    }
    if rest.iter().any(|t| verb(t) || matches!(t.kind, Kind::Relation(_) | Kind::Pronoun | Kind::Unknown)) {
        return None;
    }
    // The place: the words before the first comma or order.
    let np_len = rest.iter().position(|t| matches!(t.kind, Kind::Punct(',') | Kind::Order(_))).unwrap_or(rest.len());
    let np = &rest[..np_len];
    // A class of places ("peg"), or a name whose objects are all places ("peg3", "Goal: peg3 =
    // orange (bottom) + green (top)").
    let place_only = |w: &str| place_only(g, v, things, w);
    let nouns: Vec<&str> = np
        .iter()
        .filter_map(|t| match &t.kind {
            Kind::Noun { word, plural: false } => Some(word.as_str()),
            _ => None,
        })
        .collect();
    let [noun] = nouns.as_slice() else { return None };
    let np_ok = np
        .iter()
        .all(|t| matches!(t.kind, Kind::Det { all: false } | Kind::Ordinal(_) | Kind::Number(_) | Kind::Noun { .. }));
    let rels: Vec<usize> = (0..g.relations.len())
        .filter(|&i| !g.relations[i].reverse && g.relations[i].words.iter().any(|w| w == "on"))
        .collect();
    if !np_ok || !place_only(noun) || rels.is_empty() {
        return None;
    }
    let mut m = vec![Tok { text: "on".into(), col: first.col, kind: Kind::Relation(rels) }];
    m.extend(rest.iter().cloned());
    Some(m)
}

fn rewrite_placed(g: &GoalGrammar, sentence: &[Tok]) -> Vec<Tok> {
    let Some(c) = sentence.iter().position(|t| t.kind == Kind::Punct(':')) else { return sentence.to_vec() };
    let (header, body) = (&sentence[..c], &sentence[c + 1..]);
    // "..., and remember: small disks on top of big ones only": a rule after the goal, its own
    // sentence.
    let last = header.iter().rev().find(|t| !matches!(t.kind, Kind::Punct(',')));
    if last.is_some_and(|t| matches!(t.text.as_str(), "remember" | "note" | "mind")) && !body.is_empty() {
        let cut = header.iter().rposition(|t| matches!(t.kind, Kind::Conj | Kind::Punct(','))).unwrap_or(0);
        let mut m: Vec<Tok> = header[..cut].to_vec();
        if !m.is_empty() {
            m.push(Tok { text: ";".into(), col: sentence[c].col, kind: Kind::Punct(';') });
        }
        m.extend(header[cut..].iter().filter(|t| !matches!(t.kind, Kind::Conj | Kind::Punct(','))).cloned());
        m.extend(body.iter().cloned());
        return m;
    }
    let rels: Vec<&Tok> = header.iter().filter(|t| matches!(t.kind, Kind::Relation(_))).collect();
    let [rel] = rels.as_slice() else { return sentence.to_vec() };
    let named = header.iter().any(|t| matches!(t.kind, Kind::Noun { .. }));
    if !named || body.is_empty() {
        return sentence.to_vec();
    }
    let Kind::Relation(rs) = &rel.kind else { unreachable!("a relation") };
    let reverse = rs.iter().any(|&i| g.relations[i].reverse);
    // A list alone after a heading that is only a place ("On the last peg, from the bottom:"),
    // or that places a group the list names ("Stack them on the last peg, bottom to top:", "the
    // peg should end up with these:"): the list is the heading's objects.
    let rel_at = header.iter().position(|t| matches!(t.kind, Kind::Relation(_))).expect("one relation");
    // Only a pronoun: "the disks: A, B" may list some of them, and is read as two sentences.
    let group = |t: &Tok| t.kind == Kind::Pronoun;
    let allowed = |t: &Tok| {
        group(t)
            || matches!(
                t.kind,
                Kind::Order(_)
                    | Kind::Punct(',')
                    | Kind::Det { .. }
                    | Kind::Ordinal(_)
                    | Kind::Number(_)
                    | Kind::Noun { plural: false, .. }
                    | Kind::Filler
                    | Kind::Relation(_)
                    | Kind::Place
            )
    };
    let groups_placed =
        header.iter().enumerate().filter(|(_, t)| group(t)).all(|(k, _)| if reverse { k > rel_at } else { k < rel_at });
    // "On the right rod: orange at the bottom, ..., purple on top": a tower told by its ends
    // after a heading that is only its place stands there, as "..., purple on top, on the right
    // rod" says; not after a heading that names a group (which of them is at which end is the
    // body's to say, and a group heading may name others).
    let bare_place = !header.iter().any(group);
    let bare_list = !body.iter().any(|t| {
        verb(t)
            || matches!(t.kind, Kind::Relation(_) | Kind::Constraint | Kind::Punct(':'))
            || (matches!(t.kind, Kind::End(_)) && !bare_place)
    });
    let told_by_ends = body.iter().any(|t| matches!(t.kind, Kind::End(_)));
    if header.iter().all(allowed) && groups_placed && bare_list {
        let mut m: Vec<Tok> = Vec::new();
        if reverse {
            m.extend(header.iter().filter(|t| !group(t)).cloned());
            m.extend(body.iter().cloned());
        } else {
            m.extend(header[..rel_at].iter().filter(|t| !group(t) && !matches!(t.kind, Kind::Order(_))).cloned());
            m.extend(body.iter().cloned());
            if told_by_ends {
                m.push(Tok { text: ",".into(), col: sentence[c].col, kind: Kind::Punct(',') });
            }
            m.extend(header[rel_at..].iter().cloned());
            // The heading's order, wherever it was said.
            m.extend(header[..rel_at].iter().filter(|t| matches!(t.kind, Kind::Order(_))).cloned());
        }
        return m;
    }
    // Where things stack by size, a heading that places things before an order, a tower or a
    // rule: a sentence of its own, its order given to what follows.
    let stacks = g.relations.iter().any(|r| r.stack.is_some());
    let told = body.iter().any(|t| matches!(t.kind, Kind::End(_) | Kind::Order(_) | Kind::Constraint))
        || header.iter().any(|t| matches!(t.kind, Kind::Order(_)))
        || body.first().is_some_and(|t| t.text == "never" || t.text == "no")
        // "Rebuild the tower on the third peg: orange on the peg, pink on orange, ...": the body
        // places the same disks, which must agree with the heading.
        || (body.iter().any(|t| matches!(t.kind, Kind::Relation(_)))
            && body.iter().find(|t| !matches!(t.kind, Kind::Filler | Kind::Det { .. })).is_some_and(|t| matches!(t.kind, Kind::Noun { .. })));
    if !stacks || !told || !header.iter().any(verb) {
        return sentence.to_vec();
    }
    let colon = &sentence[c];
    let mut m: Vec<Tok> = header.iter().filter(|t| !matches!(t.kind, Kind::Order(_))).cloned().collect();
    m.push(Tok { text: ";".into(), col: colon.col, kind: Kind::Punct(';') });
    let orders: Vec<Tok> = header.iter().filter(|t| matches!(t.kind, Kind::Order(_))).cloned().collect();
    if !orders.is_empty() {
        m.extend(orders);
        m.push(colon.clone());
    }
    m.extend(body.iter().cloned());
    m
}
