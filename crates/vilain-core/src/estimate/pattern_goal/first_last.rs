//! "Move all four discs to the right peg: orange first, then pink, then blue, and purple
//! last": a list of things placed, its first member said "first" (and its last, maybe, "last"),
//! is the order they go on, which is from the bottom up: read as "..., from the bottom up:
//! orange, pink, blue, purple". Only where the heading, or the sentence before when there is no
//! heading, places things with a verb that puts them (never "take", "leave": "take them off:
//! pink first" would be from the top), and only a list of names with nothing but commas,
//! "then" and "and" between them. "Biggest first, the orange one, then ..." names the first
//! member after its size; the stacking order checks it, as it checks every list.

use super::words::sentence_end as ends;
use super::words::{Kind, Order, Tok, PICK_VERBS};
use super::GoalGrammar;

fn np_word(t: &Tok) -> bool {
    matches!(t.kind, Kind::Det { all: false } | Kind::Size(_) | Kind::Noun { plural: false, .. } | Kind::Number(_))
        || (t.kind == Kind::Filler && t.text == "one")
}

/// A verb that puts things somewhere, in the order said.
fn puts(toks: &[Tok]) -> bool {
    let t = |t: &Tok| {
        t.kind == Kind::Place && !PICK_VERBS.contains(&t.text.as_str()) && !matches!(t.text.as_str(), "leave" | "stay")
    };
    toks.iter().any(t) && !toks.iter().any(|t| matches!(t.text.as_str(), "off" | "remove" | "unstack"))
}

/// The names of a "first ... last" list, each as its tokens, when `body` is one.
fn list(body: &[Tok]) -> Option<Vec<&[Tok]>> {
    let mut out: Vec<&[Tok]> = Vec::new();
    // "Biggest first, the orange one, then ...": the first member named after the size it has,
    // which the stacking order then checks.
    let sized = matches!(body, [b, f, c, ..]
        if matches!(b.text.as_str(), "biggest" | "largest" | "widest") && f.text == "first" && c.kind == Kind::Punct(','));
    let mut i = if sized { 3 } else { 0 };
    loop {
        let end = (i..body.len()).find(|&k| !np_word(&body[k])).unwrap_or(body.len());
        if !body[i..end].iter().any(|t| matches!(t.kind, Kind::Noun { .. })) {
            return None;
        }
        out.push(&body[i..end]);
        i = end;
        if out.len() == 1 && !sized {
            if body.get(i).is_none_or(|t| t.text != "first") {
                return None;
            }
            i += 1;
        }
        if body.get(i).is_some_and(|t| t.text == "last") {
            i += 1;
        }
        let sep = (i..body.len()).find(|&k| !matches!(body[k].kind, Kind::Punct(',') | Kind::Then | Kind::Conj));
        match sep {
            None => break,
            Some(k) if k == i => return None,
            Some(k) => i = k,
        }
    }
    (out.len() >= 2).then_some(out)
}

/// The tokens with each such list read as from the bottom up.
pub(super) fn bottom_first(g: &GoalGrammar, toks: Vec<Tok>) -> Vec<Tok> {
    // Only where things stack: the order things go into a bowl says nothing.
    if !g.relations.iter().any(|r| r.chain || r.stack.is_some()) {
        return toks;
    }
    let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
    let mut before: &[Tok] = &[];
    let mut start = 0;
    while start < toks.len() {
        let end = toks[start..].iter().position(ends).map_or(toks.len(), |p| start + p);
        let s = &toks[start..end];
        let colon = s.iter().position(|t| t.kind == Kind::Punct(':'));
        let (head, body) = match colon {
            Some(c) => (&s[..c], &s[c + 1..]),
            None => (&s[..0], s),
        };
        let placed = if colon.is_some() { puts(head) } else { puts(before) };
        let said = head.iter().any(|t| matches!(t.kind, Kind::Order(_)));
        match list(body).filter(|_| placed && !said) {
            Some(names) => {
                let col = body[0].col;
                out.extend(head.iter().cloned());
                out.push(Tok { text: "from the bottom up".into(), col, kind: Kind::Order(Order::BottomToTop) });
                out.push(Tok { text: ":".into(), col, kind: Kind::Punct(':') });
                for (k, n) in names.iter().enumerate() {
                    if k > 0 {
                        out.push(Tok { text: ",".into(), col: n[0].col, kind: Kind::Punct(',') });
                    }
                    out.extend(n.iter().cloned());
                }
            }
            None => out.extend(s.iter().cloned()),
        }
        if end < toks.len() {
            out.push(toks[end].clone());
        }
        before = s;
        start = end + 1;
    }
    out
}
