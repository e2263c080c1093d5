//! "Cut up every vegetable on the counter and move the slices into the bowl. That's the tomato,
//! the carrot and the cucumber.": a sentence that only says which objects a group just named
//! was ("that's", "those are", "these are", "they are" and a list of names) says nothing more
//! of the goal. It is dropped when its names are exactly the objects just named, two or more;
//! naming others it is refused, never read as a goal of its own (before, it was refused as
//! saying "neither what to do nor where").

use super::phrases::{elements, err, El};
use super::reader::Reader;
use super::words::{Kind, Tok};
use super::{GoalError, GoalErrorKind};

/// The list such a sentence names, after its "that is".
fn list(sentence: &[Tok]) -> Option<&[Tok]> {
    let [first, be, rest @ ..] = sentence else { return None };
    let opens = matches!(
        (first.text.as_str(), be.text.as_str()),
        ("that", "is") | ("those" | "these" | "they", "are") | ("thats", _)
    );
    let names = rest.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
        && rest.iter().all(|t| {
            matches!(
                t.kind,
                Kind::Noun { .. }
                    | Kind::Det { all: false }
                    | Kind::Conj
                    | Kind::Punct(',')
                    | Kind::Size(_)
                    | Kind::Filler
            )
        });
    (opens && names).then_some(rest)
}

/// Whether `sentence` only names again the objects just named: Ok(true) to drop it.
pub(super) fn names_again(reader: &mut Reader, sentence: &[Tok]) -> Result<bool, GoalError> {
    let Some(rest) = list(sentence) else { return Ok(false) };
    let last = reader.r.last.clone();
    let mentioned = reader.r.mentioned.clone();
    let fail = || {
        err(
            GoalErrorKind::Incomplete,
            Some(sentence[0].col),
            Some(&sentence[0].text),
            "a sentence that names objects after a group names others than those just named".into(),
        )
    };
    if last.len() < 2 {
        return Err(fail());
    }
    let mut class: Vec<String> = last.iter().flat_map(|&i| reader.r.things[i].classes.iter().cloned()).collect();
    class.dedup();
    let class = class.join("|");
    let mut named: Vec<usize> = Vec::new();
    for e in elements(rest)? {
        if let El::Np(np) = e {
            for objs in reader.r.resolve(&np, &class)? {
                named.extend(objs);
            }
        }
    }
    reader.r.last = last.clone();
    reader.r.mentioned = mentioned;
    let (mut a, mut b) = (named, last);
    a.sort_unstable();
    a.dedup();
    b.sort_unstable();
    if a != b {
        return Err(fail());
    }
    Ok(true)
}
