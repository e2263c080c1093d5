//! The fixed phrases of English the grammar reads as one word ("from the bottom up", "at the
//! bottom", "along with", "the peg on the far right"), and the words whose kind only the rest
//! of the sentence decides ("with", "once").

use super::words::{End, Kind, Order, Ordinal, Tok, Vocab, BIG, COLLECTIVE, ON, SMALL};

/// Fixed phrases, longest first: orders, the ends of a tower, conjunctions, fillers, and
/// places after a noun ("the peg on the right end").
pub(super) fn fixed(v: &Vocab, here: &dyn Fn(usize) -> Option<String>, after_noun: bool) -> Option<(usize, Kind)> {
    let words: Vec<String> = (0..7).map_while(here).collect();
    let w: Vec<&str> = words.iter().map(String::as_str).collect();
    let at = |p: &[&str]| w.len() >= p.len() && w[..p.len()] == *p;
    let not_of = |n: usize| w.get(n).is_none_or(|x| *x != "of");
    let ends_np = |n: usize| w.get(n).is_none_or(|x| !v.starts_np(x));
    use Order::{BottomToTop as Up, TopToBottom as Down};
    let orders: &[(&[&str], Order)] = &[
        (&["from", "the", "bottom", "to", "the", "top"], Up),
        (&["from", "the", "top", "to", "the", "bottom"], Down),
        (&["starting", "with"], Up),
        (&["beginning", "with"], Up),
        (&["starting", "from", "the", "bottom"], Up),
        (&["starting", "from", "the", "top"], Down),
        (&["starting", "at", "the", "bottom"], Up),
        (&["starting", "at", "the", "top"], Down),
        // "listed from the base upward", "from the bottom upwards": the base is the bottom,
        // and "upward" says "up".
        (&["from", "the", "base", "upward"], Up),
        (&["from", "the", "base", "upwards"], Up),
        (&["from", "the", "base", "up"], Up),
        (&["from", "the", "bottom", "upward"], Up),
        (&["from", "the", "bottom", "upwards"], Up),
        (&["from", "the", "top", "downward"], Down),
        (&["from", "the", "top", "downwards"], Down),
        (&["from", "the", "base", "to", "the", "top"], Up),
        (&["from", "base", "to", "top"], Up),
        (&["base", "to", "top"], Up),
        (&["top", "to", "base"], Down),
        (&["from", "the", "bottom", "up"], Up),
        (&["from", "the", "top", "down"], Down),
        (&["from", "bottom", "to", "top"], Up),
        (&["from", "top", "to", "bottom"], Down),
        (&["from", "bottom", "up"], Up),
        (&["from", "top", "down"], Down),
        (&["bottom", "to", "top"], Up),
        (&["top", "to", "bottom"], Down),
        (&["bottom", "up"], Up),
        (&["top", "down"], Down),
        (&["bottom-up"], Up),
        (&["top-down"], Down),
        // "..., going upward, the red, yellow and green blocks".
        (&["going", "upward"], Up),
        (&["going", "upwards"], Up),
        (&["going", "downward"], Down),
        (&["going", "downwards"], Down),
    ];
    for (p, o) in orders {
        if at(p) {
            return Some((p.len(), Kind::Order(*o)));
        }
    }
    // "green, orange, blue, red, yellow going up": after a list's last name and at the end of
    // its clause, "going up" is the list's order (elsewhere "going" may be the verb "go").
    let closes = w.get(2).is_none_or(|x| matches!(*x, "." | "," | ";" | "!" | "?"));
    if after_noun && closes && matches!(w.first(), Some(&("going" | "working" | "counting"))) {
        match w.get(1) {
            Some(&"up") => return Some((2, Kind::Order(Up))),
            Some(&"down") => return Some((2, Kind::Order(Down))),
            _ => {}
        }
    }
    // "peg3 from top: blue, green, ...": "from top" without its article, before the list.
    if w.get(2).is_none_or(|x| matches!(*x, ":" | "," | ";" | ".")) {
        if at(&["from", "top"]) {
            return Some((2, Kind::Order(Down)));
        }
        if at(&["from", "bottom"]) || at(&["from", "base"]) {
            return Some((2, Kind::Order(Up)));
        }
    }
    // "Hey robot, ...", "OK there, ...": a greeting and its addressee before a comma, who is told
    // the goal and is no part of it.
    if w.first().is_some_and(|x| matches!(*x, "hey" | "hi" | "hello" | "ok" | "okay")) {
        let named = usize::from(w.get(1).is_some_and(|x| matches!(*x, "robot" | "there" | "arm")));
        if w.get(1 + named) == Some(&",") {
            return Some((2 + named, Kind::Filler));
        }
    }
    if let Some(n) = existential(&w).filter(|_| !after_noun) {
        return Some((n, Kind::Filler));
    }
    // "a six-block tower", "the two-disk stack": a count of the stack's objects before it, which
    // its list or its scene tells, says no more than "the tower" does.
    let kind = |x: &str| v.kinds.contains(x) || v.kinds.contains(&v.canonical(x));
    if w.len() >= 3 && super::words::number(w[0]).is_some_and(|n| n >= 2) && kind(w[1]) && COLLECTIVE.contains(&w[2]) {
        return Some((2, Kind::Filler));
    }
    // "starting from green", "going up from red", "working down from purple": the list runs
    // from that member (`order_from.rs` moves a member named so in a heading into its list).
    let member = |n: usize| {
        w.get(n).is_some_and(|x| v.is_colour(x))
            || (w.get(n) == Some(&"the") && w.get(n + 1).is_some_and(|x| v.is_colour(x)))
    };
    if w.first().is_some_and(|x| matches!(*x, "starting" | "beginning" | "going" | "working" | "building" | "counting"))
    {
        let (n, o) = match w.get(1) {
            Some(&"up") => (2, Up),
            Some(&"down") => (2, Down),
            _ if matches!(w[0], "starting" | "beginning") => (1, Up),
            _ => (0, Up),
        };
        if n > 0 && w.get(n) == Some(&"from") && member(n + 1) {
            return Some((n + 1, Kind::Order(o)));
        }
    }
    // "pink, green, yellow from the bottom": the list's order, when no place follows.
    for (p, o) in [(&["from", "the", "bottom"][..], Up), (&["from", "the", "top"], Down)] {
        if at(p) && not_of(p.len()) {
            return Some((p.len(), Kind::Order(o)));
        }
    }
    let ends: &[(&[&str], End)] = &[
        (&["at", "the", "very", "bottom"], End::Bottom),
        (&["at", "the", "very", "top"], End::Top),
        (&["on", "the", "very", "top"], End::Top),
        (&["as", "the", "foundation"], End::Bottom),
        (&["at", "the", "bottom"], End::Bottom),
        (&["on", "the", "bottom"], End::Bottom),
        (&["as", "the", "bottom"], End::Bottom),
        (&["at", "the", "base"], End::Bottom),
        (&["as", "the", "base"], End::Bottom),
        (&["as", "a", "base"], End::Bottom),
        (&["as", "its", "base"], End::Bottom),
        (&["as", "their", "base"], End::Bottom),
        // "pink is the base": the bottom, said as what it is.
        (&["is", "the", "base"], End::Bottom),
        (&["is", "at", "the", "base"], End::Bottom),
        (&["on", "the", "base"], End::Bottom),
        (&["at", "the", "top"], End::Top),
        (&["on", "the", "top"], End::Top),
        (&["as", "the", "top"], End::Top),
        (&["at", "bottom"], End::Bottom),
        (&["at", "top"], End::Top),
        (&["on", "top"], End::Top),
        // "the orange one goes down first, and the green one on top of it": laid first, lowest.
        (&["down", "first"], End::Bottom),
    ];
    for (p, e) in ends {
        if at(p) && not_of(p.len()) {
            return Some((p.len(), Kind::End(*e)));
        }
    }
    // "arrange them so they go ...": "so" before a clause is "so that".
    if w.first() == Some(&"so")
        && w.get(1).is_some_and(|x| matches!(*x, "they" | "it" | "the" | "every" | "each" | "all" | "there"))
    {
        return Some((1, Kind::Constraint));
    }
    if let Some(n) = same_order(&w) {
        return Some((n, Kind::Constraint));
    }
    // "so that it looks the same as it does now": the order kept, said by how it looks.
    if let Some(n) = looks_as_now(&w).or_else(|| as_it_is(v, &w)).or_else(|| same_as_now(&w)) {
        return Some((n, Kind::Constraint));
    }
    // "orange below, green above": an end of the tower after its object, at a clause's end.
    if after_noun && w.get(1).is_none_or(|x| matches!(*x, "," | ";" | "." | ":" | "and" | "!" | "?")) {
        if matches!(w.first(), Some(&("below" | "beneath" | "underneath" | "lowest" | "bottommost"))) {
            return Some((1, Kind::End(End::Bottom)));
        }
        if matches!(w.first(), Some(&("above" | "highest" | "topmost" | "uppermost"))) {
            return Some((1, Kind::End(End::Top)));
        }
    }
    // "do the same with the tomato", "the same for the carrot", "repeat that with ...".
    for lead in [
        &["do", "the", "same"][..],
        &["do", "likewise"],
        &["do", "that", "again"],
        &["repeat", "that"],
        &["repeat", "this"],
        &["repeat", "it"],
        &["the", "same"],
        &["same"],
    ] {
        if at(lead) && w.get(lead.len()).is_some_and(|x| matches!(*x, "with" | "for" | "to")) {
            return Some((lead.len() + 1, Kind::Same));
        }
    }
    let others: &[(&[&str], Kind)] = &[
        (&["in", "the", "same", "way"], Kind::Filler),
        (&["as", "well", "as"], Kind::Conj),
        (&["along", "with"], Kind::With),
        // "instead of the left one", "off of the first peg": where things are now.
        (&["instead", "of"], Kind::From),
        (&["off", "of"], Kind::From),
        (&["together", "with"], Kind::With),
        (&["after", "that"], Kind::Then),
        (&["and", "then"], Kind::Then),
        (&["so", "that"], Kind::Constraint),
        (&["under", "the", "rule"], Kind::Constraint),
        (&["under", "the", "rules"], Kind::Constraint),
        (&["such", "that"], Kind::Constraint),
        (&["making", "sure"], Kind::Constraint),
        (&["make", "sure"], Kind::Constraint),
        (&["as", "well"], Kind::Filler),
        // "..., that's all I need", "That's it.": the request closed, nothing more asked.
        (&["that", "is", "all"], Kind::Filler),
        (&["that", "is", "it"], Kind::Filler),
        // Politeness: "..., thank you", "if you can", "of course".
        (&["thank", "you"], Kind::Filler),
        (&["of", "course"], Kind::Filler),
        (&["if", "possible"], Kind::Filler),
        (&["if", "you", "can"], Kind::Filler),
        (&["if", "you", "could"], Kind::Filler),
        (&["if", "you", "would"], Kind::Filler),
        (&["if", "you", "dont", "mind"], Kind::Filler),
        // "would you mind slicing ...": asked politely.
        (&["would", "you", "mind"], Kind::Filler),
        (&["do", "you", "mind"], Kind::Filler),
        (&["could", "you", "please"], Kind::Filler),
        (&["at", "the", "end"], Kind::Filler),
        (&["one", "by", "one"], Kind::Filler),
        // "a tower of blocks in which pink is over red".
        (&["in", "which"], Kind::Then),
        (&["at", "all", "times"], Kind::Filler),
        (&["at", "any", "time"], Kind::Filler),
        (&["at", "every", "step"], Kind::Filler),
        (&["the", "goal", "is"], Kind::Filler),
        // "what I need is ...", "what I'd like is ...": the goal, said after.
        (&["what", "i", "need", "is"], Kind::Filler),
        (&["what", "i", "want", "is"], Kind::Filler),
        (&["what", "id", "like", "is"], Kind::Filler),
        (&["what", "i", "would", "like", "is"], Kind::Filler),
        (&["for", "its", "part"], Kind::Filler),
        (&["for", "their", "part"], Kind::Filler),
        // "the robot should slice ...": who does it, not what.
        (&["the", "robot", "should"], Kind::Filler),
        (&["the", "robot", "must"], Kind::Filler),
        (&["the", "robot", "will"], Kind::Filler),
        (&["the", "robot", "needs", "to"], Kind::Filler),
        (&["the", "robot", "has", "to"], Kind::Filler),
        (&["the", "task", "is"], Kind::Filler),
        (&["the", "aim", "is"], Kind::Filler),
        (&["the", "objective", "is"], Kind::Filler),
        (&["in", "the", "end"], Kind::Filler),
        (&["by", "the", "end"], Kind::Filler),
        (&["in", "that", "order"], Kind::Filler),
        (&["in", "this", "order"], Kind::Filler),
        (&["at", "a", "time"], Kind::Filler),
        // "..., and then finish by setting red on blue": the last step, said by its verb.
        (&["finish", "by"], Kind::Filler),
        (&["finish", "off", "by"], Kind::Filler),
        (&["end", "by"], Kind::Filler),
        (&["in", "turn"], Kind::Filler),
    ];
    for (p, k) in others {
        if at(p) {
            return Some((p.len(), k.clone()));
        }
    }
    // "move the slices over to the bowl", "carry the stack over from the first peg": "over" as a
    // particle before the words that say where from or to, which say it all (unless the domain
    // has the two words as one relation, as hanoi's "over to").
    let phrase = |p: &[&str]| v.phrases.iter().any(|(k, _)| k.len() == p.len() && k.iter().zip(p).all(|(a, b)| a == b));
    if w.first() == Some(&"over")
        && w.get(1).is_some_and(|x| matches!(*x, "to" | "into" | "onto" | "from"))
        && !phrase(&w[..2])
    {
        return Some((1, Kind::Filler));
    }
    if w.first() == Some(&"off") && w.get(1).is_some_and(|x| v.starts_np(x)) {
        return Some((1, Kind::From));
    }
    // "all in one tower", "into a single stack": what the list makes, said again.
    for lead in
        [&["in", "one"][..], &["into", "one"], &["in", "a", "single"], &["into", "a", "single"], &["all", "in", "one"]]
    {
        if at(lead) && w.get(lead.len()).is_some_and(|x| matches!(*x, "tower" | "stack" | "pile" | "column")) {
            return Some((lead.len() + 1, Kind::Filler));
        }
    }
    // "one disk at a time", "one at a time": how, not what.
    for n in [1, 2] {
        if w.first() == Some(&"one") && w.len() >= n + 3 && w[n..n + 3] == ["at", "a", "time"] {
            return Some((n + 3, Kind::Filler));
        }
    }
    if !after_noun {
        // "the right end peg", "the left-end rod": a place among its kind, before the noun.
        for (side, o) in [("right", Ordinal::Last), ("left", Ordinal::Nth(1))] {
            if at(&[side, "end"]) && w.get(2).is_some_and(|x| v.starts_np(x)) {
                return Some((2, Kind::Ordinal(o)));
            }
        }
    }
    if after_noun {
        // "the peg on the far right", "the rod at the left end": a place among its kind.
        for (side, o) in [("right", Ordinal::Last), ("left", Ordinal::Nth(1))] {
            let sides: [&[&str]; 12] = [
                &["on", "the", "far", side, "end"],
                &["at", "the", "far", side, "end"],
                &["on", "the", side, "hand", "side"],
                &["on", "the", side, "end"],
                &["at", "the", side, "end"],
                &["on", "the", side, "side"],
                &["on", "the", "far", side],
                &["at", "the", "far", side],
                &["to", "the", "far", side],
                &["furthest", "to", "the", side],
                &["farthest", "to", "the", side],
                &["on", "the", side],
            ];
            for p in sides {
                if at(p) && ends_np(p.len()) {
                    return Some((p.len(), Kind::Ordinal(o)));
                }
            }
            for p in [["furthest", side], ["farthest", side]] {
                if at(&p) && ends_np(2) {
                    return Some((2, Kind::Ordinal(o)));
                }
            }
        }
        for p in [&["in", "the", "middle"][..], &["in", "the", "center"], &["in", "the", "centre"]] {
            if at(p) && ends_np(p.len()) {
                return Some((p.len(), Kind::Ordinal(Ordinal::Middle)));
            }
        }
    }
    None
}

/// "looks the same as it does now", "looks exactly as it does now", "look just like they do
/// now": the words' count, read as "in the same order as now".
fn looks_as_now(w: &[&str]) -> Option<usize> {
    if !w.first().is_some_and(|x| matches!(*x, "looks" | "look")) {
        return None;
    }
    let mut i = 1;
    while w.get(i).is_some_and(|x| matches!(*x, "the" | "same" | "exactly" | "just")) {
        i += 1;
    }
    if !w.get(i).is_some_and(|x| matches!(*x, "as" | "like")) {
        return None;
    }
    i += 1;
    if !w.get(i).is_some_and(|x| matches!(*x, "it" | "they"))
        || !w.get(i + 1).is_some_and(|x| matches!(*x, "does" | "do" | "is" | "are"))
    {
        return None;
    }
    i += 2;
    w.get(i).is_some_and(|x| matches!(*x, "now" | "currently" | "today")).then_some(i + 1)
}

/// "stacked the same as now", "same as now", "the same as it is now": the order kept, said
/// by its likeness to now; only with the word that says now ("the same as the red one" is not
/// read so). The words' count.
fn same_as_now(w: &[&str]) -> Option<usize> {
    let mut i = usize::from(w.first() == Some(&"the"));
    if w.get(i) != Some(&"same") || w.get(i + 1) != Some(&"as") {
        return None;
    }
    i += 2;
    while w.get(i).is_some_and(|x| matches!(*x, "it" | "they" | "is" | "are" | "theyre" | "do" | "does")) {
        i += 1;
    }
    w.get(i).is_some_and(|x| matches!(*x, "now" | "currently" | "before" | "today")).then_some(i + 1)
}

/// "rebuild it exactly as it is on peg one", "just as they stand now": the order kept, said by
/// how it is now or on the peg where it is (not checked: the order kept is the scene's, wherever
/// it stands); the words' count.
fn as_it_is(v: &Vocab, w: &[&str]) -> Option<usize> {
    let lead = w.len() >= 4
        && matches!(w[0], "exactly" | "just")
        && w[1] == "as"
        && matches!(w[2], "it" | "they")
        && matches!(w[3], "is" | "are" | "stands" | "stand" | "sits" | "sit");
    if !lead {
        return None;
    }
    let kind = |x: &str| v.kinds.contains(x) || v.kinds.contains(&v.canonical(x));
    let rest = &w[4..];
    let n = match rest {
        ["now" | "currently" | "today", ..] => 1,
        ["right", "now", ..] => 2,
        ["on" | "at", "the", o, k, ..] if super::words::ordinal(o).is_some() && kind(k) => 4,
        ["on" | "at", k, x, ..]
            if kind(k) && (super::words::number(x).is_some() || super::words::letter(x).is_some()) =>
        {
            3
        }
        _ => 0,
    };
    Some(4 + n)
}

/// Words that name an order kept: "in the same order (as now)", "keeping its order", "in their
/// current order". Read as a rule: the goal's stacks must be stacked so now.
fn same_order(w: &[&str]) -> Option<usize> {
    let noun = |x: Option<&&str>| x.is_some_and(|x| matches!(*x, "order" | "sequence" | "arrangement"));
    let keep = |x: &str| {
        matches!(
            x,
            "keeping" | "keep" | "preserving" | "preserve" | "maintaining" | "maintain" | "retaining" | "retain"
        )
    };
    let owner = |x: &str| matches!(x, "its" | "their" | "the");
    let change = |x: &str| {
        matches!(x, "changing" | "altering" | "disturbing" | "upsetting" | "scrambling" | "breaking" | "reversing")
    };
    let now = |x: &str| matches!(x, "current" | "present" | "original" | "existing" | "initial" | "starting");
    let mut i = 0;
    if w.first().is_some_and(|x| matches!(*x, "in" | "with")) {
        i += 1;
    }
    let core = if w.get(i) == Some(&"the") && w.get(i + 1) == Some(&"same") && noun(w.get(i + 2)) {
        i + 3
    } else if w.get(i) == Some(&"same") && noun(w.get(i + 1)) {
        i + 2
    } else if i > 0 && w.get(i).is_some_and(|x| owner(x)) && w.get(i + 1).is_some_and(|x| now(x)) && noun(w.get(i + 2))
    {
        i + 3
    } else if i == 0 && w.first().is_some_and(|x| keep(x)) && w.get(1).is_some_and(|x| owner(x)) && noun(w.get(2)) {
        3
    } else if i == 0
        && w.first().is_some_and(|x| keep(x))
        && w.get(1).is_some_and(|x| owner(x))
        && w.get(2).is_some_and(|x| now(x) || *x == "same")
        && noun(w.get(3))
    {
        4
    } else if i > 0 && w.get(i) == Some(&"the") && noun(w.get(i + 1)) {
        // "in the order it is in now": only with its "now".
        i + 2
    } else if i == 0
        && w.first() == Some(&"without")
        && w.get(1).is_some_and(|x| change(x))
        && w.get(2).is_some_and(|x| owner(x))
        && noun(w.get(3))
    {
        // "without changing the order": a change denied is the order kept.
        4
    } else {
        return None;
    };
    let told_now = core == i + 2 && w.get(i) == Some(&"the");
    // "... as it is now", "... it has now", "... as at the start".
    let mut n = core;
    let mut now_said = false;
    loop {
        let rest = &w[n.min(w.len())..];
        if rest.len() >= 3
            && rest[0] == "at"
            && rest[1] == "the"
            && matches!(rest[2], "moment" | "start" | "beginning" | "outset")
        {
            n += 3;
            now_said = true;
        } else if rest.len() >= 2 && rest[0] == "right" && rest[1] == "now" {
            n += 2;
            now_said = true;
        } else if rest.len() >= 2 && rest[0] == "in" && matches!(rest[1], "now" | "currently" | "presently") {
            // "in the order it is in now", "in the same order they're in now".
            n += 1;
        } else if rest.len() >= 3
            && rest[0] == "of"
            && matches!(rest[1], "the" | "its" | "their")
            && matches!(rest[2], "disks" | "discs" | "rings" | "blocks" | "cubes" | "stack" | "tower" | "pile")
        {
            // "without changing the order of the disks": the objects whose order it is.
            n += 3;
        } else if rest.first().is_some_and(|x| {
            matches!(
                *x,
                "as" | "it"
                    | "they"
                    // "they're", "it's", their apostrophes dropped by the lexer.
                    | "theyre"
                    | "its"
                    | "is"
                    | "are"
                    | "was"
                    | "were"
                    | "has"
                    | "have"
                    | "had"
                    | "now"
                    | "currently"
                    | "before"
                    | "presently"
                    | "originally"
                    | "initially"
                    | "already"
                    | "stand"
                    | "stands"
                    | "sit"
                    | "sits"
            )
        }) {
            now_said |= matches!(rest[0], "now" | "currently" | "presently" | "before" | "originally" | "initially");
            n += 1;
        } else {
            break;
        }
    }
    (!told_now || now_said).then_some(n)
}

/// What only the rest of the sentence decides: "with" is a size rule when a size follows it
/// ("with larger disks below") and otherwise adds objects ("with the tomato"); "once" before a
/// participle only introduces it ("the cucumber, once sliced,").
pub(super) fn settle(toks: &mut [Tok]) {
    let ends = |t: &Tok| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'));
    for i in 0..toks.len() {
        // "keep the red and the yellow block clear": a state kept, no rule.
        if matches!(toks[i].text.as_str(), "keep" | "keeping") && toks[i].kind == Kind::Constraint {
            let said = toks[i + 1..].iter().take_while(|t| !ends(t)).any(|t| matches!(t.kind, Kind::Adjective(_)));
            if said {
                toks[i].kind = Kind::Place;
            }
        }
        if toks[i].text == "with" && toks[i].kind == Kind::Constraint {
            // Up to the next comma or rule word: "end with pink on the peg, obeying the rule
            // that a disk may only rest on a larger one" is no rule after "with".
            let part = |t: &&Tok| !ends(t) && t.kind != Kind::Punct(',') && t.kind != Kind::Constraint;
            let sized = toks[i + 1..].iter().take_while(part).any(|t| {
                !matches!(t.kind, Kind::Size(_)) && (BIG.contains(&t.text.as_str()) || SMALL.contains(&t.text.as_str()))
            });
            if !sized {
                toks[i].kind = Kind::With;
            }
        }
        if toks[i].kind == Kind::Then
            && matches!(toks[i].text.as_str(), "once" | "when" | "after")
            && toks.get(i + 1).is_some_and(|t| matches!(t.kind, Kind::Adjective(_)))
        {
            toks[i].kind = Kind::Filler;
        }
    }
}

/// "leave nothing on top of the yellow block or the red block", "no block above red": the
/// objects with the action's adjective "clear" after them ("the yellow block and red block
/// clear"), when the domain has one. Under "nothing", "or" joins as "and"; the later phrases
/// lose their determiners so that the adjective is said of them all. "clear on top" is "clear".
pub(super) fn nothing_on(v: &Vocab, toks: Vec<Tok>) -> Vec<Tok> {
    let Some(clear) = v.adjective("clear") else { return toks };
    let ends = |t: &Tok| matches!(t.kind, Kind::Punct(_) | Kind::Then | Kind::Constraint | Kind::With);
    let mut out: Vec<Tok> = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        // "nothing", "no block", "no other block".
        let mut j = i + 1;
        let lead = if t.text == "nothing" {
            true
        } else if t.text == "no" {
            while toks.get(j).is_some_and(|t| matches!(t.text.as_str(), "other" | "more")) {
                j += 1;
            }
            let kind =
                toks.get(j).is_some_and(|t| matches!(&t.kind, Kind::Noun { word, .. } if v.kinds.contains(word)));
            if kind {
                j += 1;
            }
            kind
        } else {
            false
        };
        if !lead {
            out.push(t.clone());
            i += 1;
            continue;
        }
        // "nothing else is stacked on", "nothing should sit on".
        while toks.get(j).is_some_and(|t| {
            matches!(t.kind, Kind::Filler | Kind::Place)
                || matches!(t.text.as_str(), "else" | "left" | "may" | "can" | "could" | "shall" | "might" | "ever")
        }) {
            j += 1;
        }
        let on = toks.get(j).is_some_and(|t| {
            matches!(t.kind, Kind::Relation(_))
                && (ON.contains(&t.text.as_str()) || matches!(t.text.as_str(), "above" | "over"))
        });
        if !on {
            out.push(t.clone());
            i += 1;
            continue;
        }
        j += 1;
        let start = j;
        // "nothing on yellow or on red": the place word again after the conjunction.
        let again = |j: usize| {
            j > start
                && (toks[j - 1].kind == Kind::Conj || toks[j - 1].text == "or")
                && matches!(toks[j].kind, Kind::Relation(_))
                && ON.contains(&toks[j].text.as_str())
        };
        while j < toks.len()
            && !ends(&toks[j])
            && (again(j) || !matches!(toks[j].kind, Kind::Relation(_) | Kind::End(_)))
        {
            // "..., and put ...": a conjunction before a verb ends the objects.
            if toks[j].kind == Kind::Conj
                && toks.get(j + 1).is_some_and(|n| matches!(n.kind, Kind::Place | Kind::Action(_)))
            {
                break;
            }
            j += 1;
        }
        let scope = &toks[start..j];
        if !scope.iter().any(|t| matches!(t.kind, Kind::Noun { .. } | Kind::Pronoun)) {
            out.push(t.clone());
            i += 1;
            continue;
        }
        let scope_len = |scope: &[Tok]| {
            let mut first = true;
            scope
                .iter()
                .filter(|s| {
                    if matches!(s.kind, Kind::Conj) || s.text == "or" {
                        first = false;
                    }
                    first || !matches!(s.kind, Kind::Det { .. } | Kind::Relation(_))
                })
                .count()
        };
        let mut first = true;
        for s in scope {
            let mut s = s.clone();
            if s.text == "or" {
                s.kind = Kind::Conj;
            }
            if matches!(s.kind, Kind::Conj) {
                first = false;
            }
            if !first && matches!(s.kind, Kind::Det { .. } | Kind::Relation(_)) {
                continue;
            }
            out.push(s);
        }
        let col = t.col;
        // Set off from any list before it: "red on purple and nothing on the red".
        out.insert(out.len() - scope_len(scope), Tok { text: "with".into(), col, kind: Kind::With });
        out.push(Tok { text: "clear".into(), col, kind: Kind::Adjective(clear) });
        i = j;
    }
    // "left clear on top": the adjective says the top.
    let mut k = 0;
    while k + 1 < out.len() {
        if matches!(out[k].kind, Kind::Adjective(a) if a == clear) && out[k + 1].kind == Kind::End(End::Top) {
            out.remove(k + 1);
        }
        k += 1;
    }
    out
}

/// "there should be a tower ...", "there needs to be a sliced carrot in the bowl": an
/// existential "there" and its modal verb of being only say that the phrase after it is to be,
/// which the phrase alone says ("at the end, a tower reading ..."). Never after a noun, nor
/// without a verb of being next ("put it there": a place), nor in the present ("there is a
/// tomato on the board" may tell the scene as it is).
fn existential(w: &[&str]) -> Option<usize> {
    if w.first() != Some(&"there") {
        return None;
    }
    let modal = |x: &str| matches!(x, "should" | "must" | "will" | "would" | "could" | "can" | "shall");
    match w.get(1..).unwrap_or_default() {
        [m, "be", ..] if modal(m) => Some(3),
        [m, "only", "be", ..] if modal(m) => Some(4),
        ["needs" | "need" | "has" | "have" | "ought", "to", "be", ..] => Some(4),
        _ => None,
    }
}
