//! A tower told link by link in one sentence: "orange on the right peg, the larger pink on
//! orange, yellow on that, the smaller pink on yellow, and blue at the very top". Each link
//! puts its object on the one the link before put, so "that" or "it" in a link's place is
//! that object, and a last "X on top" ("at the top") puts X on it; objects alone between the links
//! and that top ("..., then purple, then the small orange, and the small blue on top") go one
//! on another the same way. Read as the links spelled out ("yellow on the larger pink", "blue on
//! the smaller pink"), which the grammar reads already. Only where every part is such a link,
//! each on the object the part before named, with one relation that stacks: two towers ("A on
//! B, C on D, and E on top") or a part of any other shape leave the sentence as it was
//! (refused: "`on` beside a tower's named ends ..."). A link may be kept ("keep purple on red,
//! add blue on purple, ..."), and parts that say what is so already come before the links and
//! stay as they are.

use super::words::sentence_end as ends;
use super::words::{np_word, per_clause, End, Kind, Tok};
use super::GoalGrammar;

enum Part {
    /// The object's phrase, the relation, and its place (`None`: "that").
    Link(Vec<Tok>, Tok, Option<Vec<Tok>>),
    /// "X on top", "X at the very top".
    Top(Vec<Tok>),
    /// An object alone.
    Bare(Vec<Tok>),
}

/// A phrase that names one object: words of a noun phrase, a noun among them.
fn np(toks: &[Tok]) -> bool {
    !toks.is_empty() && toks.iter().all(np_word) && toks.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
}

/// The part's leading verb and fillers ("I want", "put", "then"), and what follows them.
fn part(toks: &[Tok]) -> Option<(usize, Part)> {
    // "keep purple on red, ..." keeps a link in the tower (`keep.rs` reads it so).
    let leads = |t: &Tok| {
        matches!(t.kind, Kind::Filler | Kind::Place | Kind::Then) || (t.kind == Kind::Constraint && t.text == "keep")
    };
    let lead = toks.iter().position(|t| !leads(t))?;
    let rest = &toks[lead..];
    if let Some(r) = rest.iter().position(|t| matches!(t.kind, Kind::Relation(_))) {
        let (x, y) = (&rest[..r], &rest[r + 1..]);
        let that = matches!(y, [t] if (t.text == "that" && t.kind == (Kind::Det { all: false }))
            || (t.text == "it" && t.kind == Kind::Pronoun));
        return (np(x) && (that || np(y)))
            .then(|| (lead, Part::Link(x.to_vec(), rest[r].clone(), (!that).then(|| y.to_vec()))));
    }
    match rest {
        [x @ .., t] if t.kind == Kind::End(End::Top) && np(x) => Some((lead, Part::Top(x.to_vec()))),
        x if np(x) => Some((lead, Part::Bare(x.to_vec()))),
        _ => None,
    }
}

/// The words that name, without articles, "one" and the kind ("the purple block", "purple"):
/// what says two phrases name the same object.
fn key<'t>(g: &GoalGrammar, toks: &'t [Tok]) -> Vec<&'t str> {
    let kind = |w: &str| g.relations.iter().any(|r| r.x.split('|').chain(r.y.split('|')).any(|c| c.trim() == w));
    toks.iter()
        .filter(|t| match &t.kind {
            Kind::Det { .. } => false,
            Kind::Noun { word, .. } => !kind(word),
            _ => t.text != "one",
        })
        .map(|t| t.text.as_str())
        .collect()
}

/// One sentence with its links spelled out, if it is a tower told link by link.
fn spell(g: &GoalGrammar, s: &[Tok]) -> Option<Vec<Tok>> {
    // The parts, between commas and "and"; each separator run kept to write back.
    let sep = |t: &Tok| matches!(t.kind, Kind::Punct(',') | Kind::Conj);
    let mut parts: Vec<(&[Tok], &[Tok])> = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let e = s[i..].iter().position(sep).map_or(s.len(), |p| i + p);
        let f = s[e..].iter().position(|t| !sep(t)).map_or(s.len(), |p| e + p);
        parts.push((&s[i..e], &s[e..f]));
        i = f;
    }
    // What is said to be so already ("purple is already on red, so keep it there and ...") is
    // the scene, kept as it is before the links.
    let said = parts.iter().take_while(|(p, _)| p.iter().any(|t| t.kind == Kind::Already)).count();
    let (said, parts) = parts.split_at(said);
    let read: Vec<(usize, Part)> = parts.iter().map(|(p, _)| part(p)).collect::<Option<_>>()?;
    let stacks = |t: &Tok| match &t.kind {
        Kind::Relation(rs) => rs.iter().all(|&r| g.relations[r].stack.is_some() || g.relations[r].chain),
        _ => false,
    };
    let Some((_, Part::Link(_, rel, Some(_)))) = read.first() else { return None };
    if read.len() < 2 || !stacks(rel) {
        return None;
    }
    let top = matches!(read.last(), Some((_, Part::Top(_))));
    let mut out: Vec<Tok> = said.iter().flat_map(|(p, gap)| p.iter().chain(gap.iter()).cloned()).collect();
    let mut below: Vec<Tok> = Vec::new();
    let mut changed = false;
    for (n, ((lead, p), (raw, gap))) in read.iter().zip(parts).enumerate() {
        out.extend(raw[..*lead].iter().cloned());
        let (x, y) = match p {
            Part::Link(x, r, y) => {
                if r.text != rel.text {
                    return None;
                }
                match y {
                    Some(y) if n == 0 || key(g, y) == key(g, &below) => (x, y.clone()),
                    Some(_) => return None,
                    None => {
                        changed = true;
                        (x, below.iter().map(|t| Tok { col: raw[raw.len() - 1].col, ..t.clone() }).collect())
                    }
                }
            }
            // Objects alone only on the way to a top said last.
            Part::Bare(x) if top && n + 1 < read.len() => (x, below.clone()),
            Part::Top(x) if n + 1 == read.len() => (x, below.clone()),
            _ => return None,
        };
        if !matches!(p, Part::Link(..)) {
            changed = true;
        }
        out.extend(x.iter().cloned());
        out.push(rel.clone());
        out.extend(y);
        out.extend(gap.iter().cloned());
        below = x.clone();
    }
    changed.then_some(out)
}

/// The tokens with each tower told link by link spelled out.
pub(super) fn spell_links(g: &GoalGrammar, toks: Vec<Tok>) -> Vec<Tok> {
    per_clause(toks, ends, |s| spell(g, s).unwrap_or_else(|| s.to_vec()))
}
