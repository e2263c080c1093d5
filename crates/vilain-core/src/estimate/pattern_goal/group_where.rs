//! "Both vegetables on the counter, the cucumber and the carrot, need to be sliced": where a
//! group is now, said before its members are named between commas (or dashes), only picks
//! out the group the names say again; it is no goal and is dropped, and the group is read with
//! its apposed members as "both vegetables, the cucumber and the carrot, ..." is. Without the
//! names after it, or after a verb that places, the place stays where it is (read, or
//! refused, as before).

use super::locative::STATIC;
use super::words::{Kind, Tok};

/// Whether `toks[i]` ends a phrase that names a group: a plural noun, a collective, or a noun
/// after "every"/"each"/"all".
fn group_at(toks: &[Tok], i: usize) -> bool {
    match toks[i].kind {
        Kind::Noun { plural: true, .. } | Kind::Collective => true,
        Kind::Noun { .. } => i > 0 && toks[i - 1].kind == Kind::Det { all: true },
        _ => false,
    }
}

/// Where the place after a group at `i` ends, when names between commas follow it.
fn apposed_after(toks: &[Tok], i: usize) -> Option<usize> {
    let rel = toks.get(i + 1)?;
    if !matches!(rel.kind, Kind::Relation(_)) || !STATIC.contains(&rel.text.as_str()) {
        return None;
    }
    let mut k = i + 2;
    while toks.get(k).is_some_and(|t| t.kind == Kind::Det { all: false }) {
        k += 1;
    }
    if !matches!(toks.get(k)?.kind, Kind::Noun { plural: false, .. }) || toks.get(k + 1)?.kind != Kind::Punct(',') {
        return None;
    }
    let names = &toks[k + 2..];
    let close = names.iter().position(|t| t.kind == Kind::Punct(','))?;
    let names = &names[..close];
    let only_names = names.iter().all(|t| {
        matches!(t.kind, Kind::Noun { plural: false, .. } | Kind::Det { all: false } | Kind::Conj | Kind::Size(_))
    });
    (only_names && names.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))).then_some(k)
}

/// The tokens with each such place dropped.
pub(super) fn drop_where(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        out.push(toks[i].clone());
        // After a verb that places ("put the vegetables in the bowl, the cucumber and ..."),
        // the place is where they go, and stays.
        let placed = toks[..i]
            .iter()
            .rev()
            .take_while(|t| !matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?') | Kind::Then))
            .any(|t| t.kind == Kind::Place);
        match (group_at(&toks, i) && !placed).then(|| apposed_after(&toks, i)).flatten() {
            Some(end) => i = end + 1,
            None => i += 1,
        }
    }
    out
}
