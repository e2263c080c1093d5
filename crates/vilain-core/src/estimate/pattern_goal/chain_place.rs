//! "On the right peg: green on top of blue, blue on top of pink, and pink directly on the peg",
//! "At the end the right peg holds the tower: ...": a heading that only names a place (said
//! with "on", or as what holds the tower or them all) before a chain whose last link puts its
//! bottom on "the peg" says which peg that is: the chain is read with the heading's place in
//! that link ("... and pink directly on the right peg"), and the heading goes. Only where the
//! chain names no other place, and its last words are "the" and the heading's kind. Before a
//! bare name and links to "it" ("right peg: big orange, then small orange on it") the name is
//! the bottom, on the heading's place.

use super::headings::{place_only, STATE_WORDS};
use super::words::{Kind, Tok, Vocab};
use super::GoalGrammar;
use crate::estimate::vocabulary::Thing;

/// The place a heading names, if that is all it says: its tokens and its noun.
fn heading_place<'t>(g: &GoalGrammar, v: &Vocab, things: &[Thing], header: &'t [Tok]) -> Option<(&'t [Tok], String)> {
    let skip = header
        .iter()
        .take_while(|t| {
            STATE_WORDS.contains(&t.text.as_str())
                || (matches!(t.kind, Kind::Filler) && t.text != "holds")
                || matches!(t.text.as_str(), "at" | "in" | "the" | "end")
                    && !matches!(t.kind, Kind::Noun { .. } | Kind::Ordinal(_))
        })
        .count();
    let rest = &header[skip..];
    let is_np =
        |t: &Tok| matches!(t.kind, Kind::Det { all: false } | Kind::Ordinal(_) | Kind::Number(_) | Kind::Noun { .. });
    let (np, tail) = match rest.first().map(|t| &t.kind) {
        // "On the right peg:".
        Some(Kind::Relation(rs)) if rs.iter().all(|&i| !g.relations[i].reverse) && rest[0].text == "on" => {
            (&rest[1..], &rest[rest.len()..])
        }
        _ => {
            // "the right peg holds the tower", "the right peg holds them all".
            let n = rest.iter().take_while(|t| is_np(t)).count();
            (&rest[..n], &rest[n..])
        }
    };
    if np.is_empty() || !np.iter().all(is_np) {
        return None;
    }
    let holds = match tail {
        [] => true,
        [r, group @ ..] => {
            matches!(&r.kind, Kind::Relation(rs) if rs.iter().all(|&i| g.relations[i].reverse))
                && !group.is_empty()
                && group.iter().all(|t| {
                    matches!(t.kind, Kind::Collective | Kind::Pronoun | Kind::Det { .. })
                        || matches!(t.text.as_str(), "whole" | "entire" | "all" | "everything")
                })
        }
    };
    let nouns: Vec<&str> = np
        .iter()
        .filter_map(|t| if let Kind::Noun { word, plural: false } = &t.kind { Some(word.as_str()) } else { None })
        .collect();
    let [noun] = nouns.as_slice() else { return None };
    (holds && place_only(g, v, things, noun)).then(|| (np, noun.to_string()))
}

/// "right peg: big orange, then small orange on it": a place heading before a bare name and
/// links to "it" after it; the name is the bottom, on the heading's place ("big orange on the
/// right peg, then small orange on it"). Only where every later link is to "it" or "that".
fn first_on_heading(g: &GoalGrammar, np: &[Tok], body: &[Tok]) -> Option<Vec<Tok>> {
    let comma = body.iter().position(|t| t.kind == Kind::Punct(','))?;
    let first = &body[..comma];
    let bare = first.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
        && first.iter().all(|t| matches!(t.kind, Kind::Det { all: false } | Kind::Size(_) | Kind::Noun { .. }));
    let rest = &body[comma..];
    let rels: Vec<usize> = (0..rest.len()).filter(|&k| matches!(rest[k].kind, Kind::Relation(_))).collect();
    let to_it = !rels.is_empty()
        && rels.iter().all(|&k| {
            rest.get(k + 1).is_some_and(|t| t.kind == Kind::Pronoun && matches!(t.text.as_str(), "it" | "that"))
        });
    let on: Vec<usize> = (0..g.relations.len())
        .filter(|&i| !g.relations[i].reverse && g.relations[i].words.iter().any(|w| w == "on"))
        .collect();
    if !bare || !to_it || on.is_empty() {
        return None;
    }
    let mut out: Vec<Tok> = first.to_vec();
    out.push(Tok { text: "on".into(), col: body[comma].col, kind: Kind::Relation(on) });
    out.extend(np.iter().cloned());
    out.extend(rest.iter().cloned());
    Some(out)
}

/// The sentence read so, if the heading and its chain are such.
pub(super) fn chain_on_heading(
    g: &GoalGrammar,
    v: &Vocab,
    things: &[Thing],
    header: &[Tok],
    body: &[Tok],
) -> Option<Vec<Tok>> {
    let (np, noun) = heading_place(g, v, things, header)?;
    if let Some(m) = first_on_heading(g, np, body) {
        return Some(m);
    }
    // The chain's last words: a relation, "the" and the heading's kind ("on the peg").
    let mut end = body.len();
    while end > 0 && (matches!(body[end - 1].kind, Kind::Filler | Kind::Punct(_)) || body[end - 1].text == "itself") {
        end -= 1;
    }
    let [.., rel, the, kind] = &body[..end] else { return None };
    let last_is_kind = matches!(rel.kind, Kind::Relation(_))
        && the.text == "the"
        && matches!(&kind.kind, Kind::Noun { word, plural: false } if *word == noun)
        && v.kinds.contains(&noun);
    let other_place =
        body[..end - 2].iter().any(|t| matches!(&t.kind, Kind::Noun { word, .. } if place_only(g, v, things, word)));
    let chained = body[..end - 3].iter().any(|t| matches!(t.kind, Kind::Relation(_)));
    if !last_is_kind || other_place || !chained {
        return None;
    }
    let mut out: Vec<Tok> = body[..end - 2].to_vec();
    out.extend(np.iter().cloned());
    // "on the peg itself" is that peg.
    out.extend(body[end..].iter().filter(|t| t.text != "itself").cloned());
    Some(out)
}
