//! "green on blue on pink on the right peg", "purple on blue on pink on orange": where the
//! domain's relation stacks and does not chain (hanoi: a disk's place is one phrase), a run of three or
//! more objects joined by the same relation word, each but the last an object, is a chain said
//! once: read as "green on blue, blue on pink, pink on the right peg", the form the grammar
//! reads already. It was refused ("`on` does not chain"). Only with three objects or more
//! before the last phrase's place: "put green on the blue disk on the right peg" may name the
//! blue disk by where it is, and stays refused; two objects named bare ("stack green on orange
//! on peg 3") are labels, and chain.

use super::words::{np_word, Kind, Tok};
use super::GoalGrammar;

/// The end of the noun phrase from `i`, when it names something.
fn np(toks: &[Tok], i: usize) -> Option<usize> {
    let end = (i..toks.len()).find(|&k| !np_word(&toks[k])).unwrap_or(toks.len());
    toks[i..end].iter().any(|t| matches!(t.kind, Kind::Noun { .. })).then_some(end)
}

/// A plain relation word that stacks things of one kind (hanoi's disks), not "in" of cooking,
/// nor a chain or reversed relation.
fn stacking(g: &GoalGrammar, t: &Tok) -> bool {
    match &t.kind {
        Kind::Relation(rs) => {
            rs.iter().all(|&r| !g.relations[r].chain && !g.relations[r].reverse)
                && rs.iter().any(|&r| g.relations[r].stack.is_some())
        }
        _ => false,
    }
}

/// Whether the phrase names a place nothing else is put on (a peg): it ends a chain.
fn names_place(g: &GoalGrammar, s: &[Tok]) -> bool {
    let place_only = |w: &str| {
        g.relations.iter().any(|r| r.y.split('|').any(|y| y == w))
            && g.relations.iter().all(|r| r.x.split('|').all(|x| x != w))
    };
    s.iter().any(|t| matches!(&t.kind, Kind::Noun { word, .. } if place_only(word)))
}

/// The tokens with each such chain spelled out link by link.
pub(super) fn split_chains(g: &GoalGrammar, toks: Vec<Tok>) -> Vec<Tok> {
    let plain = |t: &Tok| stacking(g, t);
    let is_place = |s: &[Tok]| names_place(g, s);
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let starts = out.last().is_none_or(|t| !np_word(t));
        let Some(first_end) = np(&toks, i).filter(|_| starts) else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        // The phrases and the relation word between each two.
        let mut nps = vec![(i, first_end)];
        let mut rels: Vec<usize> = Vec::new();
        let mut k = first_end;
        while k < toks.len()
            && plain(&toks[k])
            && rels.first().is_none_or(|&r| toks[r].text == toks[k].text || toks[r].kind == toks[k].kind)
            && !is_place(&toks[nps.last().expect("one").0..nps.last().expect("one").1])
        {
            let Some(e) = np(&toks, k + 1) else { break };
            rels.push(k);
            nps.push((k + 1, e));
            k = e;
        }
        let objects = nps.iter().filter(|(a, b)| !is_place(&toks[*a..*b])).count();
        // "stack green on orange on peg 3": two objects named bare (no article), the last
        // phrase a place; a bare name is a label, not a disk picked out by where it is.
        let bare = |&(a, b): &(usize, usize)| !toks[a..b].iter().any(|t| matches!(t.kind, Kind::Det { .. }));
        let labelled =
            objects == 2 && nps.len() == 3 && nps[..2].iter().all(bare) && is_place(&toks[nps[2].0..nps[2].1]);
        if rels.len() < 2 || (objects < 3 && !labelled) {
            out.extend(toks[i..first_end].iter().cloned());
            i = first_end;
            continue;
        }
        for (n, &r) in rels.iter().enumerate() {
            if n > 0 {
                out.push(Tok { text: ",".into(), col: toks[r].col, kind: Kind::Punct(',') });
            }
            let (a, b) = nps[n];
            out.extend(toks[a..b].iter().cloned());
            out.push(toks[r].clone());
            let (a, b) = nps[n + 1];
            out.extend(toks[a..b].iter().cloned());
        }
        i = k;
    }
    out
}

/// "stack the small green disk on the bigger orange disk, on the rightmost pole": a place set off
/// by a comma after one link, at its clause's end, is where the link's lower object goes (the
/// pair stands there), read as "..., the bigger orange disk on the rightmost pole". It was read
/// as a second place for the upper object, a contradiction.
pub(super) fn place_after_link(g: &GoalGrammar, toks: Vec<Tok>) -> Vec<Tok> {
    let plain = |t: &Tok| stacking(g, t);
    let is_place = |s: &[Tok]| names_place(g, s);
    let ends = |t: Option<&Tok>| t.is_none_or(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')));
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        // The link before the comma: an object phrase, the relation, an object phrase.
        let comma = toks[i].kind == Kind::Punct(',');
        let y1 = out.len();
        let y0 = (0..y1).rev().find(|&k| !np_word(&out[k])).map_or(0, |k| k + 1);
        let linked = y0 > 0 && y0 < y1 && plain(&out[y0 - 1]) && !is_place(&out[y0..y1]);
        let x1 = y0.saturating_sub(1);
        let x0 = (0..x1).rev().find(|&k| !np_word(&out[k])).map_or(0, |k| k + 1);
        let linked = linked && x0 < x1 && out[x0..x1].iter().any(|t| matches!(t.kind, Kind::Noun { .. }));
        let rel = toks.get(i + 1).filter(|t| plain(t));
        let p1 = rel.map(|_| (i + 2..toks.len()).find(|&k| !np_word(&toks[k])).unwrap_or(toks.len()));
        match (comma && linked, rel, p1) {
            (true, Some(r), Some(p1)) if p1 > i + 2 && is_place(&toks[i + 2..p1]) && ends(toks.get(p1)) => {
                let lower: Vec<Tok> = out[y0..y1].iter().map(|t| Tok { col: toks[i].col, ..t.clone() }).collect();
                out.push(toks[i].clone());
                out.extend(lower);
                out.push(r.clone());
                out.extend(toks[i + 2..p1].iter().cloned());
                i = p1;
            }
            _ => {
                out.push(toks[i].clone());
                i += 1;
            }
        }
    }
    out
}
