//! A list's first member named in the order of its heading: "a tower starting with green:
//! yellow, red, then pink", "a tower of five going up from red: purple, blue, ...". The heading
//! is read only for its order, so the member is moved to the front of the list after ":"; a
//! list told with relation words or ends names its members itself, and is left as it is.

use super::words::{Kind, Tok};

/// The order phrases that name where the list starts ("starting with", "going up from").
fn names_start(t: &Tok) -> bool {
    matches!(t.kind, Kind::Order(_)) && (t.text.ends_with(" from") || t.text.ends_with(" with"))
}

/// The tokens with each such member moved behind the ":" that follows it, a comma after it.
pub(super) fn move_first_members(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len() + 1);
    let mut i = 0;
    while i < toks.len() {
        out.push(toks[i].clone());
        if !names_start(&toks[i]) {
            i += 1;
            continue;
        }
        let np = i + 1;
        let colon = (np..toks.len())
            .find(|&k| !matches!(toks[k].kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Size(_) | Kind::Filler));
        let Some(c) = colon.filter(|&c| toks[c].kind == Kind::Punct(':')) else {
            i += 1;
            continue;
        };
        // A list told with relation words or ends ("starting from green: orange on green, ...")
        // names its members itself.
        let end = (c..toks.len()).find(|&k| matches!(toks[k].kind, Kind::Punct('.' | ';' | '!' | '?')));
        let told =
            toks[c..end.unwrap_or(toks.len())].iter().any(|t| matches!(t.kind, Kind::Relation(_) | Kind::End(_)));
        if told || !toks[np..c].iter().any(|t| matches!(t.kind, Kind::Noun { .. })) {
            i += 1;
            continue;
        }
        out.push(toks[c].clone());
        out.extend(toks[np..c].iter().cloned());
        out.push(Tok { text: ",".into(), col: toks[c].col, kind: Kind::Punct(',') });
        i = c + 1;
    }
    out
}
