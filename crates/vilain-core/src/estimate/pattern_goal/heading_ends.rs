//! A heading that says a tower's ends before the list or chain that tells it: "Build a single
//! tower with red at the bottom and orange at the top: red, purple, blue, yellow, orange",
//! "Reverse the stack so that green ends up at the bottom and yellow on top: yellow on red on
//! blue on orange on green". Before a plain list the ends go after it, where a tower told by
//! its ends and its list is read ("..., with red at the bottom and orange at the top"); before
//! a chain they are checked against it (its first name the top, its last the bottom) and go when
//! they agree. Where they disagree, or the ends name something else, the heading stays and is
//! refused as before ("says what the goal is").

use super::words::sentence_end as ends;
use super::words::{per_clause, End, Kind, Tok};

/// Where the ends begin in the heading ("with", "so that", "so"), and what each end names.
fn said_ends(header: &[Tok]) -> Option<(usize, Vec<(End, String)>)> {
    let at = header.iter().position(|t| matches!(t.text.as_str(), "with" | "so that" | "so" | "such that"))?;
    let part = &header[at + 1..];
    let mut said = Vec::new();
    let mut name: Option<String> = None;
    for t in part {
        match &t.kind {
            Kind::Noun { word, .. } => name = Some(word.clone()),
            Kind::End(e) => said.push((*e, name.take()?)),
            Kind::Det { all: false } | Kind::Conj | Kind::Punct(',') | Kind::Filler | Kind::Place => {}
            Kind::Relation(_) if matches!(t.text.as_str(), "at" | "on") => {}
            Kind::Unknown if matches!(t.text.as_str(), "ends" | "end" | "up") => {}
            _ => return None,
        }
    }
    (!said.is_empty() && name.is_none()).then_some((at, said))
}

fn rewrite(s: &[Tok]) -> Option<Vec<Tok>> {
    let c = s.iter().position(|t| t.kind == Kind::Punct(':'))?;
    let (header, body) = (&s[..c], &s[c + 1..]);
    let (at, said) = said_ends(header)?;
    let names: Vec<&String> =
        body.iter().filter_map(|t| if let Kind::Noun { word, .. } = &t.kind { Some(word) } else { None }).collect();
    let (first, last) = (names.first()?, names.last()?);
    let rels = body.iter().filter(|t| matches!(t.kind, Kind::Relation(_))).count();
    if rels == 0 {
        // A plain list: the ends after it.
        if header[at].text != "with" || body.iter().any(|t| matches!(t.kind, Kind::End(_) | Kind::Order(_))) {
            return None;
        }
        let mut out: Vec<Tok> = header[..at].to_vec();
        out.push(s[c].clone());
        out.extend(body.iter().cloned());
        out.push(Tok { text: ",".into(), col: header[at].col, kind: Kind::Punct(',') });
        out.extend(header[at..].iter().cloned());
        return Some(out);
    }
    // A chain "A on B on C": every link "on", one name each side.
    let chain = body.iter().all(|t| {
        matches!(&t.kind, Kind::Noun { .. } | Kind::Det { all: false } | Kind::Punct(','))
            || matches!(&t.kind, Kind::Relation(_) if matches!(t.text.as_str(), "on" | "on top of" | "onto"))
    }) && rels + 1 == names.len();
    let agree = said.iter().all(|(e, n)| match e {
        End::Top => n == *first,
        End::Bottom => n == *last,
    });
    if !chain || !agree {
        return None;
    }
    let mut out: Vec<Tok> = header[..at].to_vec();
    out.push(s[c].clone());
    out.extend(body.iter().cloned());
    Some(out)
}

/// The tokens with each such heading's ends read with its list.
pub(super) fn ends_with_list(toks: Vec<Tok>) -> Vec<Tok> {
    per_clause(toks, ends, |s| rewrite(s).unwrap_or_else(|| s.to_vec()))
}
