//! "Swap the red and purple blocks so that red sits on purple", "switch those two so that pink
//! is on purple": a verb of exchanging with a purpose after it says, in the purpose, where the
//! objects end up; the verb and its objects say no more, and go (the purpose is read as the
//! clause). Without a purpose in its clause the verb is left unread, and refused: which way
//! round they go would be the scene's to say.

use super::words::{Kind, Tok};
use super::PURPOSE;

fn clause_end(t: &Tok) -> bool {
    matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?') | Kind::Then)
}

/// The tokens with each such verb and its objects taken out before its purpose.
pub(super) fn swaps(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut i = 0;
    while i < toks.len() {
        let verb = matches!(toks[i].text.as_str(), "swap" | "switch" | "exchange" | "interchange");
        // "so red sits on purple": "so" before a name is "so that" too.
        let purpose = |t: &Tok| {
            (t.kind == Kind::Constraint && PURPOSE.contains(&t.text.as_str())) || t.text == "so" || t.text == "so that"
        };
        let at = toks[i + 1..].iter().take_while(|t| !clause_end(t)).position(purpose).map(|p| i + 1 + p);
        // Only names, articles and a count between the verb and its purpose.
        let objects = at.is_some_and(|p| {
            toks[i + 1..p].iter().all(|t| {
                matches!(
                    t.kind,
                    Kind::Noun { .. }
                        | Kind::Det { .. }
                        | Kind::Conj
                        | Kind::Pronoun
                        | Kind::Count(_)
                        | Kind::Filler
                        | Kind::Punct(',')
                )
            })
        });
        match at.filter(|_| verb && objects) {
            Some(p) => {
                let t = &toks[p];
                out.push(Tok { text: t.text.clone(), col: t.col, kind: Kind::Then });
                i = p + 1;
            }
            None => {
                out.push(toks[i].clone());
                i += 1;
            }
        }
    }
    out
}
