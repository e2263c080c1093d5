//! The grammar's words: the English function words every domain shares, the token kinds, the
//! lexer, and the vocabulary built from the knowledge file and the scene's objects.

use super::GoalGrammar;
use crate::estimate::vocabulary::Thing;
use std::collections::{BTreeMap, BTreeSet};

/// Verbs that only move things, and the verbs of being somewhere ("the carrot goes in the
/// bowl", "yellow sits on red"): the relation after them says where. Read in any inflection.
pub(super) const PLACE_VERBS: &[&str] = &[
    "put",
    "place",
    "move",
    "transfer",
    "set",
    "drop",
    "bring",
    "stack",
    "pile",
    "build",
    "create",
    "make",
    "arrange",
    "get",
    "lay",
    "position",
    "carry",
    "shift",
    "relocate",
    "load",
    "stick",
    "form",
    "assemble",
    "leave",
    "go",
    "end",
    "sit",
    "rest",
    "stand",
    "stay",
    "lie",
    "belong",
    "land",
    "finish",
    "take",
    "grab",
    "pick",
    "use",
    "prepare",
    "unstack",
    "dismantle",
    "disassemble",
];
/// Verbs that only pick things up: without a place they name the objects for what follows
/// ("take the tomato, cut it, ..."), and say no goal.
/// "unstack everything and rebuild it as ...", "dismantle the tower": taking a stack apart
/// only takes up its objects (as "take the stack apart" does), for what is then built of them.
pub(super) const PICK_VERBS: &[&str] =
    &["take", "grab", "pick", "get", "fetch", "use", "unstack", "dismantle", "disassemble", "pull", "break"];
/// Before a participle, an action verb's adjective is the verb: "once you have sliced it".
pub(super) const AUX: &[&str] =
    &["have", "has", "had", "been", "being", "be", "is", "are", "was", "were", "got", "gotten", "gets", "get"];
pub(super) const FILLERS: &[&str] = &[
    "please",
    "i",
    "we",
    "want",
    "wants",
    "like",
    "need",
    "needs",
    "should",
    "must",
    "let",
    "lets",
    "of",
    "up",
    "too",
    "also",
    "so",
    "that",
    "is",
    "are",
    "be",
    "one",
    "ones",
    "only",
    "just",
    "them",
    "it",
    "can",
    "you",
    "could",
    "would",
    "will",
    "kindly",
    "to",
    "into",
    "me",
    "for",
    "us",
    "each",
    "other",
    "new",
    "respectively",
    "order",
    "following",
    "in",
    "have",
    "has",
    "had",
    "been",
    "being",
    "was",
    "were",
    "got",
    "gotten",
    "then",
    // "I'm", "I am": the lexer spells out the contraction.
    "am",
    // "I'd like", with the apostrophe dropped by the lexer.
    "id",
    "which",
    "final",
    "finished",
    "resulting",
    "separately",
    "as",
    "far",
    // "build the tower again", "the tower should read green, yellow, ...".
    "again",
    "read",
    "reads",
    // "pink directly on the peg", "red directly on top of blue": what "on" says already.
    "directly",
    // "a tower reading, top to bottom, ...": what it reads is the list.
    "reading",
    // "pink, purple, blue, red, listed bottom to top": the order after it is the list's.
    "listed",
    "anew",
    "now",
    "simply",
    "carefully",
    // Manner and reason, which say nothing of the goal: "finely dice", "since it is cut".
    "finely",
    "thinly",
    "roughly",
    "neatly",
    "gently",
    "quickly",
    "given",
    "still",
    "complete",
    "together",
    "ever",
    "single",
    "thin",
    "thick",
    "separate",
    "namely",
    "consisting",
    // "the goal is to have ...".
    "goal",
    "objective",
    "aim",
    "task",
    // "pre-sliced", "sliced earlier": already, said otherwise.
    "pre",
    "earlier",
    "previously",
    "beforehand",
    "done",
    // "when you're done", with the apostrophe dropped by the lexer.
    "youre",
    "youve",
    // "put the tower back together", "move the disks back onto ...": the place says where.
    "back",
    // "... should end up on the right peg instead".
    "instead",
    "thanks",
    // "with nothing on the yellow block either".
    "either",
    // "..., and likewise the yellow onto the orange".
    "likewise",
    "similarly",
    "okay",
    "ok",
    "alright",
    "hey",
    "hi",
    // "the tall tower": how it looks, not which; "the full stack": all of it, as "the stack" is.
    "tall",
    "full",
];
pub(super) const DETERMINERS: &[&str] =
    &["the", "a", "an", "both", "all", "every", "each", "whole", "entire", "any", "this", "that"];
pub(super) const QUANT_ALL: &[&str] = &["all", "every", "each", "whole", "entire", "both"];
pub(super) const PRONOUNS: &[&str] = &["it", "them", "they", "those", "these", "both"];
pub(super) const CONJ: &[&str] = &["and", "&", "plus"];
pub(super) const THEN: &[&str] = &[
    "until",
    "then",
    "next",
    "afterwards",
    "after",
    "before",
    "finally",
    "first",
    "lastly",
    "later",
    "once",
    "when",
    "since",
    "because",
];
pub(super) const CONSTRAINT: &[&str] =
    &["while", "keeping", "keep", "ensuring", "ensure", "making", "such", "obeying", "with", "never", "without"];
/// Words a size rule may use besides the size, place and grammar words ("obeying the rule that
/// a disk may never sit on a smaller one"); any other word in it is refused.
pub(super) const RULE_WORDS: &[&str] = &[
    "rule",
    "rules",
    "always",
    "ever",
    "may",
    "allowed",
    "at",
    "time",
    "sure",
    "that",
    "so",
    "no",
    "not",
    "nothing",
    "never",
    "without",
    "go",
    "goes",
    "sit",
    "sits",
    "rest",
    "rests",
    "stay",
    "stays",
    "lie",
    "lies",
    "end",
    "ends",
    "remain",
    "remains",
    "lowest",
    "highest",
    "putting",
    "placing",
    "stacking",
    "respect",
    "respecting",
    "obey",
    "follow",
    "following",
    "order",
    "size",
    "sizes",
    "usual",
    "standard",
    "ordered",
    "sorted",
    "may",
    "can",
    "could",
    "cant",
    "cannot",
    "mustnt",
    "shouldnt",
    "dont",
    "doesnt",
    "isnt",
    "wont",
    "only",
    "point",
    "times",
    "step",
    "throughout",
    "than",
    "remember",
    "remembering",
    "kept",
    "keeps",
    "maintain",
    "maintaining",
    "preserve",
    "preserving",
    "observe",
    "observing",
    "honoring",
    "honouring",
    "apply",
    "applies",
    "way",
    "condition",
    "constraint",
    "placed",
    "stacked",
    "moved",
    "put",
    "sitting",
    "resting",
    "lying",
    "normal",
    "classic",
    "regular",
    "hanoi",
    "game",
    "puzzle",
    "of",
    "by",
    "according",
    "their",
    "letting",
    "let",
    "lets",
    "allow",
    "allowing",
    // "a disk may only go on a bigger disk or an empty peg", "... or on the peg itself".
    "or",
    "either",
    "itself",
    "empty",
    "bare",
    // "do not put a wide disk on a narrow one", "nothing big on anything small".
    "do",
    "does",
    "anything",
    // "without breaking the size rule": the rule kept, said by its breach denied.
    "breaking",
    "break",
    "violating",
    "violate",
    "setting",
    "set",
];
/// What turns a rule around: "never a bigger disk on a smaller one".
pub(super) const NEGATION: &[&str] = &[
    "never", "no", "not", "nothing", "without", "cant", "cannot", "mustnt", "shouldnt", "dont", "doesnt", "isnt",
    "wont", "nowhere",
];
/// "rearrange things so that ...": all of the objects, as "everything".
pub(super) const COLLECTIVE: &[&str] = &["tower", "towers", "stack", "stacks", "pile", "piles", "everything", "things"];
/// Words that speak of more than one stack ("two stacks", "one ..., the other ...").
pub(super) const SEVERAL: &[&str] = &["towers", "stacks", "piles", "other", "another"];
pub(super) const BIG: &[&str] = &["large", "larger", "largest", "big", "bigger", "biggest", "wide", "wider", "widest"];
pub(super) const SMALL: &[&str] =
    &["small", "smaller", "smallest", "little", "narrow", "narrower", "narrowest", "tiny"];
pub(super) const DOWN: &[&str] =
    &["below", "under", "underneath", "beneath", "bottom", "lower", "down", "base", "lowest", "bottommost"];
pub(super) const UP: &[&str] = &["above", "top", "over", "upper", "up", "highest", "topmost", "uppermost"];
/// Words that put one thing on another ("on a smaller one"): the object after them is below.
pub(super) const ON: &[&str] = &["on", "onto", "atop", "upon", "on top of", "on to"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ordinal {
    Nth(usize),
    /// "the first peg from the right".
    FromRight(usize),
    Last,
    Middle,
    Widest,
    Narrowest,
}

/// A word of a noun phrase naming one object ("the", "small", "green", "third", "one"): what
/// the chain and "in between" readings take as a tower's member.
pub(super) fn np_word(t: &Tok) -> bool {
    matches!(
        t.kind,
        Kind::Det { all: false }
            | Kind::Size(_)
            | Kind::Noun { plural: false, .. }
            | Kind::Ordinal(_)
            | Kind::Number(_)
    ) || (t.kind == Kind::Filler && t.text == "one")
}

pub(super) fn ordinal(w: &str) -> Option<Ordinal> {
    Some(match w {
        "first" | "1st" | "leftmost" | "left" | "left-hand" | "left-most" => Ordinal::Nth(1),
        "second" | "2nd" => Ordinal::Nth(2),
        "third" | "3rd" => Ordinal::Nth(3),
        "fourth" | "4th" => Ordinal::Nth(4),
        "fifth" | "5th" => Ordinal::Nth(5),
        "last" | "rightmost" | "right" | "right-hand" | "right-most" => Ordinal::Last,
        "middle" | "center" | "centre" | "central" => Ordinal::Middle,
        "largest" | "biggest" | "widest" => Ordinal::Widest,
        "smallest" | "narrowest" => Ordinal::Narrowest,
        _ => return None,
    })
}

/// "peg a" .. "peg e": a letter after a noun, counted from the left.
pub(super) fn letter(w: &str) -> Option<usize> {
    match w {
        "a" => Some(1),
        "b" => Some(2),
        "c" => Some(3),
        "d" => Some(4),
        "e" => Some(5),
        _ => None,
    }
}

pub(super) fn number(w: &str) -> Option<usize> {
    match w {
        "one" => Some(1),
        "two" => Some(2),
        "three" => Some(3),
        "four" => Some(4),
        "five" => Some(5),
        "six" => Some(6),
        "seven" => Some(7),
        "eight" => Some(8),
        "nine" => Some(9),
        "ten" => Some(10),
        _ => w.parse().ok().filter(|n| *n > 0 && *n < 100),
    }
}

/// A size that picks an object among those its other words name, by width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Size {
    /// "big", "larger": the wider of two.
    Big,
    /// "small", "smaller": the narrower of two.
    Small,
    /// "medium", "middle-sized": the middle one of three.
    Medium,
}

/// A size word that may pick an object: "larger", "small", "medium".
pub(super) fn size(w: &str) -> Option<Size> {
    if BIG.contains(&w) {
        Some(Size::Big)
    } else if SMALL.contains(&w) {
        Some(Size::Small)
    } else if matches!(w, "medium" | "mid-sized" | "middle-sized" | "medium-sized" | "midsize" | "midsized") {
        Some(Size::Medium)
    } else {
        None
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Order {
    BottomToTop,
    TopToBottom,
}

/// An end of a tower named after an object: "green at the bottom", "pink on top".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum End {
    Bottom,
    Top,
}

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Kind {
    Punct(char),
    Conj,
    Then,
    Constraint,
    Action(usize),
    Place,
    Adjective(usize),
    Already,
    Relation(Vec<usize>),
    Order(Order),
    Det {
        all: bool,
    },
    Pronoun,
    Ordinal(Ordinal),
    Number(usize),
    /// A count before its noun or alone ("all three vegetables", "all three"): how many the
    /// phrase names.
    Count(usize),
    Noun {
        word: String,
        plural: bool,
    },
    Collective,
    /// "from the first peg": the phrase after it names where things are now, not a goal.
    From,
    /// "along with", "together with", "with" (no size after it): more of the same objects.
    With,
    End(End),
    /// What an action makes, "slices": the sliced object.
    Result(usize),
    /// A size before a colour ("the larger pink disk", "small orange"): which of the objects of
    /// that colour, by width.
    Size(Size),
    Filler,
    /// "do the same with the tomato": what the sentence before did, to other objects.
    Same,
    Unknown,
}

#[derive(Clone, Debug)]
pub(super) struct Tok {
    pub(super) text: String,
    pub(super) col: usize,
    pub(super) kind: Kind,
}

/// Lowercase words and punctuation with their 1-based columns, counted in characters (what an
/// editor shows), not bytes.
pub(super) fn lex(text: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut start = 0;
    // After "<", the shaft of a backward arrow.
    let mut back = false;
    for (i, c) in text.chars().enumerate() {
        if back && c == '-' {
            continue;
        }
        back = false;
        // "top->bottom": the arrow's shaft read into the word before it comes off it.
        if c == '>' && cur.ends_with('-') && !cur.chars().all(|c| c == '-') {
            let word = cur.trim_end_matches('-').to_string();
            contracted(&mut out, word, start + 1);
            cur = "-".to_string();
        }
        if c == '<' || c == '\u{2190}' {
            // `bowl <- sliced cucumber, ...`: a backward arrow, kept as a word of its own for
            // `pipeline.rs` (unread elsewhere, so refused where it is not understood).
            if !cur.is_empty() {
                contracted(&mut out, std::mem::take(&mut cur), start + 1);
            }
            out.push(("<-".to_string(), i + 1));
            back = true;
        } else if c.is_alphanumeric() || c == '_' || c == '-' || c == '\'' || c == '\u{2019}' {
            if cur.is_empty() {
                start = i;
            }
            cur.extend(c.to_lowercase());
        } else if let Some(p) = super::notation::sign(c, &cur) {
            // `a / b`, `x -> y`: the punctuation the sign stands for; an arrow's shaft goes.
            if !cur.is_empty() && !cur.chars().all(|c| c == '-') {
                contracted(&mut out, std::mem::take(&mut cur), start + 1);
            }
            cur.clear();
            // "(top->bottom)": an arrow from one end of a tower to the other is "to".
            let next: String = text
                .chars()
                .skip(i + 1)
                .skip_while(|c| !c.is_alphanumeric())
                .take_while(|c| c.is_alphanumeric())
                .collect();
            let end = |w: &str| matches!(w.to_lowercase().as_str(), "top" | "bottom" | "base");
            if p == ':' && c != '=' && out.last().is_some_and(|(w, _): &(String, usize)| end(w)) && end(&next) {
                out.push(("to".to_string(), i + 1));
                continue;
            }
            out.push((p.to_string(), i + 1));
        } else {
            if !cur.is_empty() {
                contracted(&mut out, std::mem::take(&mut cur), start + 1);
            }
            if ",.;:!?&()".contains(c) {
                out.push((c.to_string(), i + 1));
            }
        }
    }
    if !cur.is_empty() {
        contracted(&mut out, cur, start + 1);
    }
    out
}

/// A numbered list of steps ("1. Pick up the tomato. 2. Cut it ...", "Steps: 1) slice the carrot
/// 2) slice the tomato ...", "1. slice carrot 2. carrot into bowl", "two stacks: (1) ... (2)
/// ..."): its markers, counting up from 1 outside parentheses, are sentence breaks; after a
/// heading's ":" they part its lists as ";" does, so the heading's order and count carry over
/// them. A marker "N." inside a sentence counts only once "1." has opened the list, and not
/// right before the marker itself ("move it to peg 2. 2. ...") nor after a word that names
/// several objects (`counted`: "peg 3." is that peg, where "slice carrot 2. ..." has one
/// carrot). A number that does not count on from the marker before it ("peg 3.") is left as it
/// is.
fn numbered_steps(words: Vec<(String, usize)>, counted: impl Fn(&str) -> bool) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::with_capacity(words.len());
    let mut next = 1;
    let mut depth = 0usize;
    let mut i = 0;
    let number = |k: usize| words.get(k).and_then(|(w, _)| w.parse::<usize>().ok());
    while i < words.len() {
        let (w, col) = &words[i];
        let starts = out.last().is_none_or(|(p, _)| matches!(p.as_str(), "." | ":" | ";" | "!" | "?"));
        // After a heading's ":" in this sentence, a break is ";".
        let headed =
            out.iter().rev().take_while(|(p, _)| !matches!(p.as_str(), "." | "!" | "?")).any(|(p, _)| p == ":");
        let brk = if headed { ";" } else { "." };
        // "(1) ... (2) ...": a number in parentheses of its own that counts on.
        let bracketed = w == "(" && number(i + 1) == Some(next) && words.get(i + 2).is_some_and(|(p, _)| p == ")");
        if bracketed && depth == 0 {
            if !starts {
                out.push((brk.to_string(), *col));
            }
            next += 1;
            i += 3;
            continue;
        }
        match w.as_str() {
            "(" => depth += 1,
            ")" => depth = depth.saturating_sub(1),
            _ => {}
        }
        let mark = words.get(i + 1).map(|(p, _)| p.as_str());
        let counts = w.parse::<usize>().ok() == Some(next) && depth == 0;
        let inside = next >= 2 && number(i + 2) != Some(next) && out.last().is_some_and(|(p, _)| !counted(p.as_str()));
        if counts && (mark == Some(")") || (mark == Some(".") && (starts || inside))) {
            if !starts {
                out.push((brk.to_string(), *col));
            }
            next += 1;
            i += 2;
            continue;
        }
        out.push((w.clone(), *col));
        i += 1;
    }
    out
}

/// A word with its apostrophes: a pronoun's "'s", "'re", "'ve", "'m" and "'ll" are the verb they
/// stand for ("once it's sliced" is "once it is sliced", where "its" would be the possessive;
/// "once you've sliced them" is "once you have sliced them"), read as two words; any other apostrophe is dropped ("I'd" → "id", "you're" → "youre", whose idioms know
/// them so).
fn contracted(out: &mut Vec<(String, usize)>, word: String, col: usize) {
    let word = word.replace('\u{2019}', "'");
    let split = word.split_once('\'').and_then(|(base, tail)| match (base, tail) {
        ("it" | "that" | "there" | "here" | "what", "s") => Some((base, "is")),
        ("they" | "we", "re") => Some((base, "are")),
        // "once you've sliced them", "I'm done", "you'll need": the verb, spelled out.
        ("i" | "you" | "we" | "they", "ve") => Some((base, "have")),
        ("i", "m") => Some((base, "am")),
        ("i" | "you" | "we" | "they" | "it", "ll") => Some((base, "will")),
        _ => None,
    });
    match split {
        Some((base, verb)) => {
            let at = col + base.chars().count() + 1;
            out.push((base.to_string(), col));
            out.push((verb.to_string(), at));
        }
        // "tomato's done": a noun's "'s", possessive or "is", is told apart by the word after it
        // (`Vocab::noun_is`); kept whole for it.
        None if word.ends_with("'s") && word.matches('\'').count() == 1 => out.push((word, col)),
        None => out.push((word.replace('\'', ""), col)),
    }
}

/// Singular forms to try for a word the vocabulary lacks: tomatoes → tomato, berries → berry.
pub(super) fn singulars(w: &str) -> Vec<String> {
    let mut v = Vec::new();
    if let Some(s) = w.strip_suffix("ies") {
        v.push(format!("{s}y"));
    }
    if let Some(s) = w.strip_suffix("es") {
        v.push(s.to_string());
    }
    if let Some(s) = w.strip_suffix('s') {
        if !s.ends_with('s') {
            v.push(s.to_string());
        }
    }
    v
}

/// The bare forms a verb may come from: goes → go, placed → place, dropped → drop.
pub(super) fn verb_forms(w: &str) -> Vec<String> {
    let mut v = stems(w);
    // Irregular participles of the verbs that place: "I want the tower rebuilt on the third
    // rod", "a tower built on orange".
    let irregular = match w {
        "built" => Some("build"),
        "rebuilt" => Some("rebuild"),
        "laid" => Some("lay"),
        "brought" => Some("bring"),
        _ => None,
    };
    v.extend(irregular.map(str::to_string));
    for suffix in ["s", "es", "d", "ed"] {
        if let Some(s) = w.strip_suffix(suffix) {
            v.push(s.to_string());
        }
    }
    if let Some(s) = w.strip_suffix("ed") {
        let mut last = s.char_indices().rev();
        if let (Some((at, a)), Some((_, b))) = (last.next(), last.next()) {
            if a == b {
                v.push(s[..at].to_string());
            }
        }
    }
    v
}

/// Verb stems for a gerund: slicing → slice, slic; cutting → cut.
pub(super) fn stems(w: &str) -> Vec<String> {
    let Some(s) = w.strip_suffix("ing") else { return Vec::new() };
    let mut v = vec![s.to_string(), format!("{s}e")];
    // A doubled last letter (cutt → cut); by characters, so a word in any script is safe.
    let mut last = s.char_indices().rev();
    if let (Some((at, a)), Some((_, b))) = (last.next(), last.next()) {
        if a == b {
            v.push(s[..at].to_string());
        }
    }
    v
}

pub(super) struct Vocab<'a> {
    pub(super) g: &'a GoalGrammar,
    /// synonym → canonical word
    pub(super) canon: BTreeMap<String, String>,
    /// per thing, the words that name it
    pub(super) bags: Vec<BTreeSet<String>>,
    /// multi-word relation phrases, longest first: (words, relation indices)
    pub(super) phrases: Vec<(Vec<String>, Vec<usize>)>,
    /// The words of the things' classes and names of kind ("disk", "peg"), and their synonyms.
    pub(super) kinds: BTreeSet<String>,
}

impl<'a> Vocab<'a> {
    pub(super) fn new(g: &'a GoalGrammar, things: &[Thing]) -> Vocab<'a> {
        let mut canon = BTreeMap::new();
        for (word, syns) in &g.synonyms {
            for s in syns {
                canon.insert(s.to_ascii_lowercase(), word.to_ascii_lowercase());
            }
        }
        let split = |s: &str| -> Vec<String> {
            s.to_ascii_lowercase()
                .split(|c: char| !c.is_ascii_alphabetic())
                .filter(|w| !w.is_empty())
                .map(str::to_string)
                .collect()
        };
        let bags = things
            .iter()
            .map(|t| {
                let mut bag: BTreeSet<String> = BTreeSet::new();
                bag.insert(t.name.to_ascii_lowercase());
                bag.extend(split(&t.name));
                if let Some(p) = &t.phrase {
                    bag.extend(split(p));
                }
                for c in &t.classes {
                    bag.extend(split(c));
                }
                // "the red tomato": the knowledge's words for how the object looks.
                for (what, words) in &g.looks {
                    if what.eq_ignore_ascii_case(&t.name) || t.classes.iter().any(|c| what.eq_ignore_ascii_case(c)) {
                        bag.extend(words.iter().flat_map(|w| split(w)));
                    }
                }
                // `a_bot` must not make "a" a noun.
                bag.retain(|w| w.len() > 1 && !DETERMINERS.contains(&w.as_str()) && !FILLERS.contains(&w.as_str()));
                bag
            })
            .collect();
        let mut phrases: BTreeMap<Vec<String>, Vec<usize>> = BTreeMap::new();
        for (i, r) in g.relations.iter().enumerate() {
            for w in &r.words {
                phrases.entry(split(w)).or_default().push(i);
            }
        }
        let mut phrases: Vec<(Vec<String>, Vec<usize>)> = phrases.into_iter().filter(|(k, _)| !k.is_empty()).collect();
        phrases.sort_by_key(|(k, _)| std::cmp::Reverse(k.len()));
        // A class of one word ("disk"); "orange disk", a detector phrase among the classes, is not.
        let mut kinds: BTreeSet<String> = things
            .iter()
            .flat_map(|t| t.classes.iter().filter(|c| split(c).len() == 1).flat_map(|c| split(c)))
            .collect();
        kinds.extend(things.iter().filter_map(|t| t.ty.as_deref()).flat_map(split));
        Vocab { g, canon, bags, phrases, kinds }
    }

    pub(super) fn canonical(&self, w: &str) -> String {
        self.canon.get(w).cloned().unwrap_or_else(|| w.to_string())
    }

    pub(super) fn is_noun(&self, w: &str) -> bool {
        self.bags.iter().any(|b| b.contains(w)) || self.surface(w).is_some()
    }

    /// A word that names some objects and is no class's name: a colour ("pink" of "pink disk").
    pub(super) fn is_colour(&self, w: &str) -> bool {
        let c = self.canonical(w);
        self.bags.iter().any(|b| b.contains(&c)) && !self.kinds.contains(&c) && self.surface(&c).is_none()
    }

    pub(super) fn surface(&self, w: &str) -> Option<usize> {
        self.g.surfaces.iter().position(|s| s.words.iter().any(|x| x.eq_ignore_ascii_case(w)))
    }

    pub(super) fn action(&self, w: &str) -> Option<usize> {
        let hit = |w: &str| self.g.actions.iter().position(|a| a.words.iter().any(|x| x.eq_ignore_ascii_case(w)));
        hit(w).or_else(|| stems(w).iter().find_map(|s| hit(s)))
    }

    pub(super) fn adjective(&self, w: &str) -> Option<usize> {
        self.g.actions.iter().position(|a| a.adjectives.iter().any(|x| x.eq_ignore_ascii_case(w)))
    }

    /// The action whose results a word names: "slices", "pieces".
    pub(super) fn result(&self, w: &str) -> Option<usize> {
        let hit = |w: &str| self.g.actions.iter().position(|a| a.results.iter().any(|x| x.eq_ignore_ascii_case(w)));
        hit(w).or_else(|| singulars(w).iter().find_map(|s| hit(s)))
    }

    /// A verb that only moves things, in any inflection ("goes", "placed", "dropped"), or a
    /// synonym of one; never a collective noun ("stacks").
    pub(super) fn is_place(&self, c: &str) -> bool {
        if PLACE_VERBS.contains(&c) {
            return true;
        }
        !COLLECTIVE.contains(&c) && verb_forms(c).iter().any(|f| PLACE_VERBS.contains(&self.canonical(f).as_str()))
    }

    /// "done" after "is" or "are" after an object: the domain's one action that makes things
    /// ("slices"), if it has only one; `None` where the action it ends is not known.
    fn done_is(&self, out: &[Tok]) -> Option<usize> {
        let [.., subject, be] = out else { return None };
        // "when the cucumber is done, ...": a time to come, not a state now.
        let clause = out.iter().rev().take_while(|t| !matches!(t.kind, Kind::Punct(_)));
        let to_come = clause.clone().any(|t| t.kind == Kind::Then);
        let said = matches!(be.text.as_str(), "is" | "are")
            && matches!(subject.kind, Kind::Noun { .. } | Kind::Pronoun | Kind::Result(_))
            && !to_come;
        let makers: Vec<usize> = (0..self.g.actions.len()).filter(|&a| !self.g.actions[a].results.is_empty()).collect();
        match makers[..] {
            [a] if said => Some(a),
            _ => None,
        }
    }

    /// "do" before an object stands for the action said last, by its verb or its adjective
    /// ("slice the carrot, then do the tomato", "the carrot's already chopped; just do the
    /// tomato"), where that action makes things ("slices") and nothing was placed since (in
    /// "put the tomato in the bowl and do the carrot" it may mean the placing: not read).
    fn do_again(&self, out: &[Tok]) -> Option<usize> {
        let last = out
            .iter()
            .rev()
            .find(|t| matches!(t.kind, Kind::Action(_) | Kind::Adjective(_) | Kind::Place | Kind::Relation(_)))?;
        match last.kind {
            Kind::Action(a) | Kind::Adjective(a) if !self.g.actions[a].results.is_empty() => Some(a),
            _ => None,
        }
    }

    /// "tomato's done", "the carrot's already sliced": a noun's "'s" before a state is "is"
    /// (two words); before anything else it is dropped, as any other apostrophe.
    fn noun_is(&self, words: Vec<(String, usize)>) -> Vec<(String, usize)> {
        let mut out = Vec::with_capacity(words.len());
        for k in 0..words.len() {
            let (w, col) = &words[k];
            let Some(base) = w.strip_suffix("'s") else {
                out.push((w.clone(), *col));
                continue;
            };
            let next = words.get(k + 1).map(|(n, _)| n.as_str());
            let state = next.is_some_and(|n| matches!(n, "done" | "already" | "been") || self.adjective(n).is_some());
            if state && self.is_noun(&self.canonical(base)) {
                out.push((base.to_string(), *col));
                out.push(("is".to_string(), col + base.chars().count() + 1));
            } else {
                out.push((w.replace('\'', ""), *col));
            }
        }
        out
    }

    pub(super) fn tokens(&self, text: &str) -> Vec<Tok> {
        // "peg 2." may be a peg's number at a sentence's end, where "carrot 2." is a step's.
        let counted = |w: &str| {
            let c = self.canonical(w);
            self.bags.iter().filter(|b| b.contains(&c)).count() >= 2
        };
        let words = self.split_hyphens(self.noun_is(numbered_steps(lex(text), counted)));
        let mut out: Vec<Tok> = Vec::new();
        // The nouns after the last size that named a colour ("the larger orange disk"), for "the
        // smaller one" after it.
        let mut size_nouns: Vec<Tok> = Vec::new();
        let mut i = 0;
        while i < words.len() {
            if words[i].0 == "one"
                && matches!(out.last().map(|t| &t.kind), Some(Kind::Size(_)))
                && !size_nouns.is_empty()
            {
                for n in &size_nouns {
                    out.push(Tok { text: n.text.clone(), col: words[i].1, kind: n.kind.clone() });
                }
                i += 1;
                continue;
            }
            let here = |n: usize| words.get(i + n).map(|(w, _)| w.as_str());
            let (w, col) = (&words[i].0, words[i].1);
            // "the big orange one below": "one" stands for the noun.
            let after_noun = out.last().is_some_and(|t| {
                matches!(t.kind, Kind::Noun { .. })
                    || (matches!(t.text.as_str(), "one" | "ones") && t.kind == Kind::Filler)
            });
            let owned = |n: usize| words.get(i + n).map(|(w, _)| w.clone());
            if let Some((n, kind)) = super::idioms::fixed(self, &owned, after_noun) {
                out.push(Tok {
                    text: words[i..i + n].iter().map(|(w, _)| w.as_str()).collect::<Vec<_>>().join(" "),
                    col,
                    kind,
                });
                i += n;
                continue;
            }
            if let Some((len, rels)) = self.phrases.iter().find(|(p, _)| {
                p.len() > 1 && p.iter().enumerate().all(|(k, pw)| here(k).is_some_and(|w| self.canonical(w) == *pw))
            }) {
                out.push(Tok {
                    text: words[i..i + len.len()].iter().map(|(w, _)| w.as_str()).collect::<Vec<_>>().join(" "),
                    col,
                    kind: Kind::Relation(rels.clone()),
                });
                i += len.len();
                continue;
            }
            let c = self.canonical(w);
            // "a tower out of the four blocks": "out of" after a stack's noun says what it is made
            // of, as its "of" does ("a tower of the four blocks").
            if w == "out" && here(1) == Some("of") && out.last().is_some_and(|t| COLLECTIVE.contains(&t.text.as_str()))
            {
                i += 1;
                continue;
            }
            // "peg number three": the number belongs to the noun.
            if c == "number" && after_noun && here(1).and_then(number).is_some() {
                i += 1;
                continue;
            }
            let prev_is_np = out.last().is_some_and(|t| {
                matches!(t.kind, Kind::Det { .. } | Kind::Adjective(_) | Kind::Ordinal(_) | Kind::Already)
            });
            // Before a participle the words of being ("has already been") say a state when they
            // hold "already", and ask for the action otherwise ("must be sliced").
            let aux_run: Vec<&Tok> =
                out.iter().rev().take_while(|t| t.kind == Kind::Already || AUX.contains(&t.text.as_str())).collect();
            let after_aux = aux_run.iter().any(|t| AUX.contains(&t.text.as_str()));
            let said_already = aux_run.iter().any(|t| t.kind == Kind::Already);
            // On the word itself: "chopping" may be a synonym of "board" too ("chopping board").
            let gerund_on_object = w.ends_with("ing")
                && !prev_is_np
                && self.action(w).is_some()
                && (here(1).is_some_and(|n| PRONOUNS.contains(&n) || DETERMINERS.contains(&n))
                    // "the cucumber still needs cutting": what is needed.
                    || out.last().is_some_and(|t| matches!(t.text.as_str(), "need" | "needs" | "want" | "wants")));
            let kind = if w.len() == 1 && ",.;:!?()".contains(w.as_str()) {
                Kind::Punct(w.chars().next().expect("one char"))
            } else if w.chars().all(|c| c == '-') {
                // "Carrot and tomato - sliced, into the bowl": a dash between words is a pause.
                Kind::Punct(',')
            } else if c == "from" {
                Kind::From
            } else if matches!(w.as_str(), "serving" | "mixing" | "salad")
                && here(1).is_some_and(|n| self.is_noun(&self.canonical(n)))
            {
                // "the serving bowl", "the salad bowl": a kind of bowl, not a verb.
                Kind::Filler
            } else if w == "empty"
                && here(1).is_some_and(|n| self.kinds.contains(&self.canonical(n)))
                && matches!(here(2), Some("on" | "at" | "to" | "furthest" | "farthest"))
                && (3..6).map_while(here).any(|n| matches!(n, "right" | "left" | "right-hand" | "left-hand"))
            {
                // "the empty peg on the right": which peg its side says; how it looks now is no
                // goal.
                Kind::Filler
            } else if c == "to"
                && here(1).is_some_and(|n| {
                    n == "be"
                        || n == "have"
                        || (!self.is_noun(n) && (self.action(n).is_some() || PLACE_VERBS.contains(&n)))
                        // "I want the bowl to hold ...": a place named first.
                        || self.phrases.iter().any(|(p, r)| {
                            p.len() == 1 && p[0] == n && r.iter().all(|&i| self.g.relations[i].reverse)
                        })
                })
            {
                // "needs to be sliced", "you only need to slice the tomato": no place.
                Kind::Filler
            } else if w == "&" || CONJ.contains(&c.as_str()) {
                Kind::Conj
            } else if c == "but" {
                // "..., but slice it first" joins clauses; "all but the tomato" excepts, and is
                // not read.
                let next = (1..4).map_while(here).find(|w| !matches!(*w, "only" | "just" | "first" | "then" | "also"));
                let verb = next.is_some_and(|w| {
                    let w = self.canonical(w);
                    !self.is_noun(&w) && (self.action(&w).is_some() || self.is_place(&w))
                });
                if verb {
                    Kind::Conj
                } else {
                    Kind::Unknown
                }
            } else if let Some(a) = self.done_is(&out).filter(|_| c == "done") {
                // "the tomato is done": already in the state of the one action that makes
                // things ("sliced"), said as "already sliced".
                out.push(Tok { text: "already".into(), col, kind: Kind::Already });
                Kind::Adjective(a)
            } else if let Some(a) = self.do_again(&out).filter(|_| {
                c == "do" && here(1).is_some_and(|n| self.starts_np(n) && !matches!(n, "same" | "it" | "that" | "this"))
            }) {
                // "Carrot's already chopped. Just do the tomato": the action said last, of the
                // object after it.
                Kind::Action(a)
            } else if c == "already" {
                Kind::Already
            } else if let Some(a) = self.adjective(&c).filter(|_| {
                // "keep the yellow block clear.": after its noun, at a clause's end, an adjective.
                after_noun
                    && here(1).is_none_or(|n| {
                        n.len() == 1 && ",.;:!?".contains(n) || CONJ.contains(&n) || matches!(n, "on" | "at" | "or")
                    })
                    && !after_aux
            }) {
                Kind::Adjective(a)
            } else if let Some(a) = self.adjective(&c).filter(|_| after_aux && !said_already) {
                Kind::Action(a)
            } else if let Some(a) = self.adjective(&c).filter(|_| {
                prev_is_np
                    || said_already
                    || self.action(&c).is_none()
                    || out.last().is_some_and(|t| matches!(t.text.as_str(), "once" | "when" | "if"))
            }) {
                Kind::Adjective(a)
            } else if let Some(a) = self
                .result(&c)
                // "every slice": a result named in the singular, after its determiner.
                .or_else(|| self.result(&format!("{c}s")).filter(|_| prev_is_np))
                .filter(|_| !self.is_noun(&c))
            {
                // "into slices" only repeats the action; with no action before it in the sentence
                // ("get the cucumber into the bowl in slices") it asks for one: not read.
                let acted = out
                    .iter()
                    .rev()
                    .take_while(|t| !matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')))
                    .any(|t| matches!(t.kind, Kind::Action(_)));
                // "into thin slices": over the words that only say how.
                let into = out.iter().rposition(|t| t.kind != Kind::Filler || matches!(t.text.as_str(), "in" | "into"));
                let into = into.filter(|&k| matches!(out[k].text.as_str(), "in" | "into"));
                // "each cut into slices": the action's adjective just before.
                let said =
                    into.and_then(|k| k.checked_sub(1)).is_some_and(|j| matches!(out[j].kind, Kind::Adjective(_)));
                if into.is_some() && !prev_is_np && !acted && !said {
                    Kind::Unknown
                } else if let Some(k) = into.filter(|_| !prev_is_np) {
                    out[k].kind = Kind::Filler;
                    Kind::Filler
                } else {
                    Kind::Result(a)
                }
            } else if let Some(rels) =
                self.phrases.iter().find(|(p, _)| p.len() == 1 && p[0] == c).map(|(_, r)| r.clone())
            {
                Kind::Relation(rels)
            } else if let Some(a) = self.action(w).filter(|_| gerund_on_object) {
                // "after cutting them", though "cutting" also names the cutting board.
                Kind::Action(a)
            } else if (prev_is_np || !self.is_place(&c)) && self.is_noun(&c) {
                // "discs", "veggies": a synonym's plural is listed as a synonym too.
                let plural = *w != c && singulars(w).iter().any(|s| self.canonical(s) == c);
                Kind::Noun { word: c, plural }
            } else if let Some(a) = self.action(&c).filter(|_| !prev_is_np) {
                Kind::Action(a)
            } else if COLLECTIVE.contains(&c.as_str())
                && (prev_is_np
                    || out.iter().rev().find(|t| t.kind != Kind::Filler).is_some_and(|t| {
                        // "a single stack": an adjective the grammar passes over.
                        matches!(t.kind, Kind::Det { .. } | Kind::Adjective(_) | Kind::Ordinal(_))
                    }))
            {
                Kind::Collective
            } else if self.is_place(&c) {
                Kind::Place
            } else if c == "both"
                && (here(1).is_some_and(|n| DETERMINERS.contains(&n))
                    || (here(1).is_some_and(|n| PRONOUNS.contains(&n)) && here(2) == Some("and")))
            {
                // "both the carrot and the cucumber": the list says how many.
                Kind::Filler
            } else if matches!(c.as_str(), "where") && out.last().is_some_and(|t| COLLECTIVE.contains(&t.text.as_str()))
            {
                // "a stack where pink is on red": what the stack is, said next.
                Kind::Then
            } else if matches!(c.as_str(), "one" | "ones")
                && out.last().is_some_and(|t| matches!(t.kind, Kind::Det { all: true }))
            {
                // "each one", "every one of them": the objects just named.
                Kind::Pronoun
            } else if c == "both"
                && out
                    .iter()
                    .rev()
                    .find(|t| t.kind != Kind::Filler)
                    .is_some_and(|t| matches!(t.kind, Kind::Noun { .. }))
                && here(1).is_none_or(|n| !self.starts_np(n))
                // After a list: "the bowl should have both in it" names no list.
                && out
                    .iter()
                    .rev()
                    .take_while(|t| !matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')))
                    .any(|t| t.kind == Kind::Conj)
            {
                // "the carrot and the tomato both need slicing": floated, the list says it.
                Kind::Filler
            } else if (c == "both" && here(1).is_some_and(|n| !self.starts_np(n)))
                || (c == "which" && out.last().is_some_and(|t| t.kind == Kind::Punct(',')) && {
                    // "..., which sits on the yellow block": the object named just before.
                    let next =
                        (1..4).map_while(here).find(|w| !matches!(*w, "in" | "turn" | "then" | "also" | "itself"));
                    next.is_some_and(|w| self.is_place(&self.canonical(w)))
                })
            {
                Kind::Pronoun
            } else if c == "a" && after_noun && here(1).is_none_or(|n| !self.starts_np(n)) {
                // "from peg A to peg C": a letter, not an article.
                Kind::Number(1)
            } else if DETERMINERS.contains(&c.as_str()) {
                Kind::Det { all: QUANT_ALL.contains(&c.as_str()) }
            } else if PRONOUNS.contains(&c.as_str()) {
                Kind::Pronoun
            } else if c == "same" && here(1).is_some_and(|n| COLLECTIVE.contains(&n)) {
                // "rebuild the same tower on ...": the tower there is.
                Kind::Filler
            } else if c == "apart" && {
                let takes =
                    |t: &Tok| matches!(t.text.as_str(), "take" | "taking" | "pull" | "pulling" | "break" | "breaking");
                // "take pink and purple apart": a list of names between the verb and "apart".
                let listed = out
                    .iter()
                    .rev()
                    .find(|t| {
                        !(matches!(t.kind, Kind::Det { .. } | Kind::Noun { .. } | Kind::Size(_) | Kind::Conj)
                            || t.kind == Kind::Punct(','))
                    })
                    .is_some_and(takes);
                listed
                    || out
                        .iter()
                        .rev()
                        .take_while(|t| !matches!(t.kind, Kind::Punct(_) | Kind::Conj | Kind::Then))
                        .any(takes)
            } {
                // "take the stack apart": its objects taken, as "take the stack" names them;
                // "pull"/"break" before it are that verb too.
                if let Some(v) =
                    out.iter_mut().rev().take_while(|t| !matches!(t.kind, Kind::Punct(_) | Kind::Then)).find(|t| {
                        t.kind == Kind::Unknown && matches!(t.text.as_str(), "pull" | "pulling" | "break" | "breaking")
                    })
                {
                    v.kind = Kind::Place;
                }
                Kind::Filler
            } else if c == "final" && here(1).is_some_and(|n| self.is_noun(&self.canonical(n))) {
                // "the final peg", though "the final tower" is a heading.
                Kind::Ordinal(Ordinal::Last)
            } else if c == "first"
                && here(1).is_some_and(|n| {
                    self.action(n).is_some()
                        || self.is_place(&self.canonical(n))
                        // "First the cucumber: ...": an ordinal never comes before its article.
                        || matches!(n, "the" | "a" | "an")
                })
                && out.last().is_none_or(|t| matches!(t.kind, Kind::Punct(_) | Kind::Conj | Kind::Then))
            {
                // "First cut up the cucumber, then ...": the first step, before a verb.
                Kind::Then
            } else if let Some(o) = ordinal(&c)
                .filter(|_| !(c == "first" && here(1).is_none_or(|n| !self.starts_np(n) && !COLLECTIVE.contains(&n))))
            {
                Kind::Ordinal(o)
            } else if THEN.contains(&c.as_str()) {
                Kind::Then
            } else if let Some(s) = size(&c).filter(|_| {
                here(1).is_some_and(|n| self.is_colour(n))
                    || (here(1) == Some("one")
                        && !size_nouns.is_empty()
                        && out.last().is_some_and(|t| t.kind == Kind::Det { all: false }))
                    // "then the smaller disk on top of it": one object, not a rule.
                    || (here(1).is_some_and(|n| self.kinds.contains(&self.canonical(n)))
                        && out.last().is_some_and(|t| t.text == "the")
                        // "the larger disc underneath", "the largest at the bottom": a rule.
                        && !here(2).is_some_and(|n| {
                            DOWN.contains(&n) || UP.contains(&n) || n == "at"
                        })
                        && !(here(2) == Some("on") && here(3) == Some("top") && here(4) != Some("of")))
            }) {
                // "the larger pink disk", "small orange": a size among the objects of a colour;
                // before a kind alone ("a larger disk") it stays a rule's word.
                Kind::Size(s)
            } else if CONSTRAINT.contains(&c.as_str()) || BIG.contains(&c.as_str()) || SMALL.contains(&c.as_str()) {
                Kind::Constraint
            } else if let Some(s) = singulars(&c).into_iter().map(|s| self.canonical(&s)).find(|s| self.is_noun(s)) {
                Kind::Noun { word: s, plural: true }
            } else if let Some(n) = number(&c).filter(|_| {
                // "peg one", but "the orange one" is the orange disk, not number 1.
                after_noun
                    && (c != "one"
                        || out
                            .last()
                            .is_some_and(|t| matches!(&t.kind, Kind::Noun { word, .. } if self.kinds.contains(word))))
            }) {
                Kind::Number(n)
            } else if let Some(n) = letter(&c).filter(|_| after_noun && here(1).is_none_or(|n| !self.starts_np(n))) {
                // "peg C": pegs lettered from the left.
                Kind::Number(n)
            } else if number(&c).is_some()
                && out.last().is_some_and(|t| t.text == "of")
                && out.len() >= 2
                && COLLECTIVE.contains(&out[out.len() - 2].text.as_str())
                && here(1).is_none_or(|n| !self.starts_np(n))
            {
                // "two towers of three": the towers' size, which their lists say.
                Kind::Filler
            } else if let Some(n) = number(&c).filter(|&n| {
                // "two towers" counts lists, not objects: a heading, as before.
                n >= 2 && !FILLERS.contains(&c.as_str()) && here(1).is_none_or(|w| !COLLECTIVE.contains(&w))
            }) {
                Kind::Count(n)
            } else if FILLERS.contains(&c.as_str()) || COLLECTIVE.contains(&c.as_str()) || number(&c).is_some() {
                // A count before a noun ("two stacks") says nothing the list does not.
                Kind::Filler
            } else {
                Kind::Unknown
            };
            out.push(Tok { text: w.clone(), col, kind });
            if let Some(k) = out.iter().rposition(|t| !matches!(t.kind, Kind::Noun { .. })) {
                if matches!(out[k].kind, Kind::Size(_)) && k + 1 < out.len() {
                    size_nouns = out[k + 1..].to_vec();
                }
            }
            i += 1;
        }
        super::idioms::settle(&mut out);
        self.drop_instruments(out)
    }

    /// "slice it with the knife": after an action's objects, "with" and a phrase that names only
    /// objects the action cannot change (no thing of its class) say what to do it with, which
    /// is no goal; the phrase is dropped. "cut the carrot with the tomato" is more objects;
    /// "put it in the bowl with the knife" is no action's (a place verb stops the search).
    fn drop_instruments(&self, toks: Vec<Tok>) -> Vec<Tok> {
        let mut out: Vec<Tok> = Vec::with_capacity(toks.len());
        let mut i = 0;
        while i < toks.len() {
            if toks[i].kind != Kind::With || toks[i].text != "with" {
                out.push(toks[i].clone());
                i += 1;
                continue;
            }
            // The action whose objects "with" follows, in the same clause; a place where the
            // action is done may come between ("cut it on the board with the knife").
            let action = out
                .iter()
                .rev()
                .take_while(|t| {
                    matches!(
                        t.kind,
                        Kind::Action(_)
                            | Kind::Det { .. }
                            | Kind::Noun { .. }
                            | Kind::Pronoun
                            | Kind::Filler
                            | Kind::Conj
                    ) || (matches!(t.kind, Kind::Relation(_)) && super::locative::STATIC.contains(&t.text.as_str()))
                })
                .find_map(|t| match t.kind {
                    Kind::Action(a) => Some(a),
                    _ => None,
                });
            let mut j = i + 1;
            while toks.get(j).is_some_and(|t| matches!(t.kind, Kind::Det { .. })) {
                j += 1;
            }
            let start = j;
            while toks.get(j).is_some_and(|t| matches!(t.kind, Kind::Noun { .. })) {
                j += 1;
            }
            let ends = toks.get(j).is_none_or(|t| matches!(t.kind, Kind::Punct(_) | Kind::Conj | Kind::Then));
            let class: Vec<String> = action
                .map(|a| self.g.actions[a].class.split('|').map(|c| c.trim().to_ascii_lowercase()).collect())
                .unwrap_or_default();
            let tool = |w: &str| {
                let named: Vec<&BTreeSet<String>> = self.bags.iter().filter(|b| b.contains(w)).collect();
                !named.is_empty() && named.iter().all(|b| class.iter().all(|c| !b.contains(c)))
            };
            let instrument = action.is_some()
                && j > start
                && ends
                && toks[start..j].iter().all(|t| matches!(&t.kind, Kind::Noun { word, .. } if tool(word)));
            if instrument {
                i = j;
                continue;
            }
            out.push(toks[i].clone());
            i += 1;
        }
        out
    }

    /// "already-sliced", "the tomato-slices": a hyphenated word the grammar does not know is
    /// read as its parts ("bottom-up", "right-hand" are words of their own).
    fn split_hyphens(&self, words: Vec<(String, usize)>) -> Vec<(String, usize)> {
        let mut out = Vec::new();
        for (w, col) in words {
            let known = |w: &str| {
                let c = self.canonical(w);
                ordinal(&c).is_some()
                    || matches!(c.as_str(), "bottom-up" | "top-down")
                    || self.is_noun(&c)
                    || self.action(&c).is_some()
                    || self.adjective(&c).is_some()
            };
            if !w.contains('-') || known(&w) || w.split('-').any(str::is_empty) {
                out.push((w, col));
                continue;
            }
            let mut at = col;
            for part in w.split('-') {
                out.push((part.to_string(), at));
                at += part.chars().count() + 1;
            }
        }
        out
    }

    /// Whether a word can begin a noun phrase (for "both" and "first").
    pub(super) fn starts_np(&self, w: &str) -> bool {
        let c = self.canonical(w);
        DETERMINERS.contains(&c.as_str())
            || self.is_noun(&c)
            || self.adjective(&c).is_some()
            || ordinal(&c).is_some()
            || c == "already"
            || singulars(&c).iter().any(|s| self.is_noun(&self.canonical(s)))
    }
}

/// Whether the token ends a sentence or a clause set off by a semicolon: where the rewrites
/// that read one clause at a time stop.
pub(super) fn sentence_end(t: &Tok) -> bool {
    matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'))
}

/// The tokens with each clause (the tokens between two that `ends` holds for) replaced by what
/// `rewrite` makes of it, the ending tokens kept: the shape every clause-level rewrite shares,
/// each with the punctuation that ends its own clauses.
pub(super) fn per_clause(
    toks: Vec<Tok>,
    ends: impl Fn(&Tok) -> bool,
    mut rewrite: impl FnMut(&[Tok]) -> Vec<Tok>,
) -> Vec<Tok> {
    let mut out = Vec::with_capacity(toks.len());
    let mut start = 0;
    while start < toks.len() {
        let end = toks[start..].iter().position(&ends).map_or(toks.len(), |p| start + p);
        out.extend(rewrite(&toks[start..end]));
        if end < toks.len() {
            out.push(toks[end].clone());
        }
        start = end + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stems_of_words_in_any_script() {
        assert_eq!(stems("cutting"), ["cutt", "cutte", "cut"]);
        assert_eq!(stems("丸ing"), ["丸", "丸e"]);
        assert_eq!(stems("丸丸ing"), ["丸丸", "丸丸e", "丸"]);
        assert!(stems("ing").contains(&String::new()));
    }

    #[test]
    fn columns_count_characters() {
        let words = lex("é slice, the carrot");
        assert_eq!(words[0], ("é".to_string(), 1));
        assert_eq!(words[1], ("slice".to_string(), 3));
        assert_eq!(words[2], (",".to_string(), 8));
        assert_eq!(words[3], ("the".to_string(), 10));
    }
}
