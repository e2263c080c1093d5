//! Places among their kind counted otherwise than from the left: "the first peg from the
//! right" (counted from the right; "from the left" says the default again), "two pegs to the
//! right" (counted from where the things moved stand now, which must be one place), and the
//! words that name a source ("off the left peg", "instead of the left one") or every object
//! ("everything").

use super::words::{Kind, Ordinal, Tok, Vocab};
use crate::estimate::vocabulary::Thing;

fn side(t: &Tok) -> Option<bool> {
    match (t.kind.clone(), t.text.as_str()) {
        (Kind::Ordinal(_), "right" | "right-hand") => Some(true),
        (Kind::Ordinal(_), "left" | "left-hand") => Some(false),
        _ => None,
    }
}

fn kind_noun(v: &Vocab, t: &Tok) -> bool {
    matches!(&t.kind, Kind::Noun { word, .. } if v.kinds.contains(word))
}

/// Marks a word the grammar will not read, so that the instruction is refused there.
fn unread(t: &mut Tok) {
    t.kind = Kind::Unknown;
}

pub(super) fn rewrite(v: &Vocab, things: &[Thing], toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        // "the pink block, for its part, goes ...": an aside, with its commas.
        if matches!(t.text.as_str(), "for its part" | "for their part") {
            if out.last().is_some_and(|o| o.kind == Kind::Punct(',')) {
                out.pop();
            }
            i += 1;
            if toks.get(i).is_some_and(|n| n.kind == Kind::Punct(',')) {
                i += 1;
            }
            continue;
        }
        // "everything": all the objects, as "all the things" would.
        // Only before anything is named: after it, "put everything in the bowl" is what was.
        let named = toks[..i].iter().any(|t| matches!(t.kind, Kind::Noun { .. } | Kind::Pronoun));
        if t.text == "everything" && t.kind == Kind::Filler && !named {
            out.push(Tok { text: t.text.clone(), col: t.col, kind: Kind::Collective });
            i += 1;
            continue;
        }
        // "the third peg from the right": [Ordinal] [kind noun] from the <side>.
        if t.kind == Kind::From
            && t.text == "from"
            && i >= 1
            && kind_noun(v, &toks[i - 1])
            && toks.get(i + 1).is_some_and(|d| d.text == "the")
            && toks.get(i + 2).and_then(side).is_some()
            && toks.get(i + 3).is_none_or(|x| !matches!(x.kind, Kind::Noun { .. }))
        {
            let right = toks.get(i + 2).and_then(side) == Some(true);
            let ord = out.iter().rposition(|o| matches!(o.kind, Kind::Ordinal(_) | Kind::Number(_)));
            let near = ord.is_some_and(|k| out[k + 1..].iter().all(|o| kind_noun(v, o) || o.kind == Kind::Filler));
            match ord.filter(|_| near).map(|k| (k, out[k].kind.clone())) {
                Some((_, Kind::Ordinal(Ordinal::Nth(_)))) if !right => {
                    i += 3;
                    continue;
                }
                Some((k, Kind::Ordinal(Ordinal::Nth(n)))) if right => {
                    out[k].kind = Kind::Ordinal(Ordinal::FromRight(n));
                    i += 3;
                    continue;
                }
                _ => {
                    let mut f = t.clone();
                    unread(&mut f);
                    out.push(f);
                    i += 1;
                    continue;
                }
            }
        }
        // "two pegs to the right": counted from where the things to move stand now.
        let n = match &t.kind {
            Kind::Count(n) | Kind::Number(n) => Some(*n),
            _ => super::words::number(&t.text).filter(|_| t.kind == Kind::Filler),
        };
        if let Some(n) = n {
            let mut j = i + 1;
            // Of the kind things are placed on, never the kind placed ("seven disks to the right peg").
            let place_kind = |x: &Tok| match &x.kind {
                Kind::Noun { word, plural } => {
                    kind_noun(v, x)
                        && (*plural || n == 1)
                        && !v.g.relations.iter().any(|r| r.x.split('|').any(|k| k.trim() == word))
                }
                _ => false,
            };
            let noun = toks.get(j).is_some_and(place_kind);
            if noun {
                j += 1;
                if toks.get(j).is_some_and(|x| x.text == "over" || x.text == "further" || x.text == "farther") {
                    j += 1;
                }
                let to = toks
                    .get(j)
                    .filter(|x| matches!(x.kind, Kind::Relation(_)) && matches!(x.text.as_str(), "to" | "over to"))
                    .cloned();
                if let (Some(to), true) = (to, toks.get(j + 1).is_some_and(|d| d.text == "the")) {
                    let bare = toks.get(j + 3).is_none_or(|x| !matches!(x.kind, Kind::Noun { .. }));
                    if let Some(right) = toks.get(j + 2).and_then(side).filter(|_| bare) {
                        let peg = toks[i + 1].clone();
                        match from_here(things, &peg, n, right) {
                            Some(k) => {
                                out.push(to);
                                out.push(Tok { text: "the".into(), col: t.col, kind: Kind::Det { all: false } });
                                out.push(Tok {
                                    text: t.text.clone(),
                                    col: t.col,
                                    kind: Kind::Ordinal(Ordinal::Nth(k)),
                                });
                                let Kind::Noun { word, .. } = &peg.kind else { unreachable!("a noun") };
                                out.push(Tok {
                                    text: peg.text.clone(),
                                    col: peg.col,
                                    kind: Kind::Noun { word: word.clone(), plural: false },
                                });
                            }
                            None => {
                                let mut f = t.clone();
                                unread(&mut f);
                                out.push(f);
                            }
                        }
                        i = j + 3;
                        continue;
                    }
                }
            }
        }
        out.push(t.clone());
        i += 1;
    }
    out
}

/// The place `n` of `peg`'s kind to the right (or left) of the one every other thing stands on
/// now, counted from the left, 1-based; `None` where they stand on several or it runs off.
fn from_here(things: &[Thing], peg: &Tok, n: usize, right: bool) -> Option<usize> {
    let Kind::Noun { word, .. } = &peg.kind else { return None };
    let mut places: Vec<(usize, f64)> =
        things.iter().enumerate().filter(|(_, t)| t.is(word)).filter_map(|(k, t)| Some((k, t.rect()?.cx()))).collect();
    places.sort_by(|a, b| a.1.total_cmp(&b.1));
    let placed: Vec<&Thing> = things.iter().filter(|t| !t.is(word) && t.rect().is_some()).collect();
    if places.len() < 2 || placed.is_empty() {
        return None;
    }
    // Each thing on the place nearest its centre, within half the gap between places.
    let gap = places.windows(2).map(|w| w[1].1 - w[0].1).fold(f64::INFINITY, f64::min);
    let mut at: Option<usize> = None;
    for t in placed {
        let cx = t.rect()?.cx();
        let (k, d) =
            places.iter().enumerate().map(|(k, p)| (k, (p.1 - cx).abs())).min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d > 0.25 * gap || at.is_some_and(|a| a != k) {
            return None;
        }
        at = Some(k);
    }
    let from = at?;
    let to = if right { from.checked_add(n)? } else { from.checked_sub(n)? };
    (to < places.len()).then_some(to + 1)
}
