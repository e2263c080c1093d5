//! The grammar's words: the English function words every domain shares, the token kinds, the
//! lexer, and the vocabulary built from the knowledge file and the scene's objects.

use super::GoalGrammar;
use crate::estimate::vocabulary::Thing;
use std::collections::{BTreeMap, BTreeSet};

pub(super) const PLACE_VERBS: &[&str] = &[
    "put", "place", "move", "transfer", "set", "drop", "bring", "stack", "pile", "build", "create", "make", "arrange",
    "get", "lay", "position", "carry", "shift", "relocate", "load", "stick", "form", "assemble", "leave",
];
/// Before a participle, an action verb's adjective is the verb: "once you have sliced it".
pub(super) const AUX: &[&str] = &["have", "has", "had", "been", "being", "is", "are", "was", "were", "got", "gotten"];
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
    "there",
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
];
pub(super) const DETERMINERS: &[&str] =
    &["the", "a", "an", "both", "all", "every", "each", "whole", "entire", "any", "this", "that"];
pub(super) const QUANT_ALL: &[&str] = &["all", "every", "each", "whole", "entire", "both"];
pub(super) const PRONOUNS: &[&str] = &["it", "them", "they", "those", "these", "both"];
pub(super) const CONJ: &[&str] = &["and", "&", "plus"];
pub(super) const THEN: &[&str] =
    &["then", "next", "afterwards", "after", "before", "finally", "first", "lastly", "later", "once", "when"];
pub(super) const CONSTRAINT: &[&str] =
    &["while", "keeping", "keep", "ensuring", "ensure", "making", "such", "obeying", "with"];
pub(super) const COLLECTIVE: &[&str] = &["tower", "towers", "stack", "stacks", "pile", "piles", "everything"];
pub(super) const BIG: &[&str] = &["large", "larger", "largest", "big", "bigger", "biggest", "wide", "wider", "widest"];
pub(super) const SMALL: &[&str] =
    &["small", "smaller", "smallest", "little", "narrow", "narrower", "narrowest", "tiny"];
pub(super) const DOWN: &[&str] = &["below", "under", "underneath", "beneath", "bottom", "lower", "down", "base"];
pub(super) const UP: &[&str] = &["above", "top", "over", "upper", "up"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ordinal {
    Nth(usize),
    Last,
    Middle,
    Widest,
    Narrowest,
}

pub(super) fn ordinal(w: &str) -> Option<Ordinal> {
    Some(match w {
        "first" | "leftmost" | "left" => Ordinal::Nth(1),
        "second" => Ordinal::Nth(2),
        "third" => Ordinal::Nth(3),
        "fourth" => Ordinal::Nth(4),
        "fifth" => Ordinal::Nth(5),
        "last" | "rightmost" | "right" => Ordinal::Last,
        "middle" | "center" | "centre" | "central" => Ordinal::Middle,
        "largest" | "biggest" | "widest" => Ordinal::Widest,
        "smallest" | "narrowest" => Ordinal::Narrowest,
        _ => return None,
    })
}

pub(super) fn number(w: &str) -> Option<usize> {
    match w {
        "one" => Some(1),
        "two" => Some(2),
        "three" => Some(3),
        "four" => Some(4),
        "five" => Some(5),
        _ => w.parse().ok().filter(|n| *n > 0 && *n < 100),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Order {
    BottomToTop,
    TopToBottom,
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
    Noun {
        word: String,
        plural: bool,
    },
    Collective,
    /// "from the first peg": the phrase after it names where things are now, not a goal.
    From,
    Filler,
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
    for (i, c) in text.chars().enumerate() {
        if c.is_alphanumeric() || c == '_' || c == '-' || c == '\'' {
            if cur.is_empty() {
                start = i;
            }
            if c != '\'' {
                cur.extend(c.to_lowercase());
            }
        } else {
            if !cur.is_empty() {
                out.push((std::mem::take(&mut cur), start + 1));
            }
            if ",.;:!?&".contains(c) {
                out.push((c.to_string(), i + 1));
            }
        }
    }
    if !cur.is_empty() {
        out.push((cur, start + 1));
    }
    out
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
        Vocab { g, canon, bags, phrases }
    }

    pub(super) fn canonical(&self, w: &str) -> String {
        self.canon.get(w).cloned().unwrap_or_else(|| w.to_string())
    }

    pub(super) fn is_noun(&self, w: &str) -> bool {
        self.bags.iter().any(|b| b.contains(w)) || self.surface(w).is_some()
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

    pub(super) fn tokens(&self, text: &str) -> Vec<Tok> {
        let words = lex(text);
        let mut out: Vec<Tok> = Vec::new();
        let mut i = 0;
        while i < words.len() {
            let here = |n: usize| words.get(i + n).map(|(w, _)| w.as_str());
            let (w, col) = (&words[i].0, words[i].1);
            // Phrases first, longest first.
            let fixed: Option<(usize, Kind)> = match (here(0), here(1), here(2), here(3)) {
                (Some("from"), Some("bottom"), Some("to"), Some("top")) => Some((4, Kind::Order(Order::BottomToTop))),
                (Some("from"), Some("top"), Some("to"), Some("bottom")) => Some((4, Kind::Order(Order::TopToBottom))),
                (Some("bottom"), Some("to"), Some("top"), _) => Some((3, Kind::Order(Order::BottomToTop))),
                (Some("top"), Some("to"), Some("bottom"), _) => Some((3, Kind::Order(Order::TopToBottom))),
                (Some("bottom-up"), ..) => Some((1, Kind::Order(Order::BottomToTop))),
                (Some("as"), Some("well"), Some("as"), _) => Some((3, Kind::Conj)),
                (Some("after"), Some("that"), ..) | (Some("and"), Some("then"), ..) => Some((2, Kind::Then)),
                (Some("so"), Some("that"), ..)
                | (Some("such"), Some("that"), ..)
                | (Some("making"), Some("sure"), ..) => Some((2, Kind::Constraint)),
                _ => None,
            };
            if let Some((n, kind)) = fixed {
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
            let prev_is_np = out.last().is_some_and(|t| {
                matches!(t.kind, Kind::Det { .. } | Kind::Adjective(_) | Kind::Ordinal(_) | Kind::Already)
            });
            let kind = if w.len() == 1 && ",.;:!?".contains(w.as_str()) {
                Kind::Punct(w.chars().next().expect("one char"))
            } else if c == "from" {
                Kind::From
            } else if w == "&" || CONJ.contains(&c.as_str()) {
                Kind::Conj
            } else if c == "already" {
                Kind::Already
            } else if let Some(a) =
                self.adjective(&c).filter(|_| out.last().is_some_and(|t| AUX.contains(&t.text.as_str())))
            {
                Kind::Action(a)
            } else if let Some(a) = self.adjective(&c).filter(|_| prev_is_np || self.action(&c).is_none()) {
                Kind::Adjective(a)
            } else if let Some(rels) =
                self.phrases.iter().find(|(p, _)| p.len() == 1 && p[0] == c).map(|(_, r)| r.clone())
            {
                Kind::Relation(rels)
            } else if (prev_is_np || !PLACE_VERBS.contains(&c.as_str())) && self.is_noun(&c) {
                Kind::Noun { word: c, plural: false }
            } else if let Some(a) = self.action(&c).filter(|_| !prev_is_np) {
                Kind::Action(a)
            } else if COLLECTIVE.contains(&c.as_str()) && prev_is_np {
                Kind::Collective
            } else if PLACE_VERBS.contains(&c.as_str()) {
                Kind::Place
            } else if c == "both" && here(1).is_some_and(|n| !self.starts_np(n)) {
                Kind::Pronoun
            } else if DETERMINERS.contains(&c.as_str()) {
                Kind::Det { all: QUANT_ALL.contains(&c.as_str()) }
            } else if PRONOUNS.contains(&c.as_str()) {
                Kind::Pronoun
            } else if let Some(o) =
                ordinal(&c).filter(|_| !(c == "first" && here(1).is_none_or(|n| !self.starts_np(n))))
            {
                Kind::Ordinal(o)
            } else if THEN.contains(&c.as_str()) {
                Kind::Then
            } else if CONSTRAINT.contains(&c.as_str()) || BIG.contains(&c.as_str()) || SMALL.contains(&c.as_str()) {
                Kind::Constraint
            } else if let Some(s) = singulars(&c).into_iter().map(|s| self.canonical(&s)).find(|s| self.is_noun(s)) {
                Kind::Noun { word: s, plural: true }
            } else if let Some(n) =
                number(&c).filter(|_| out.last().is_some_and(|t| matches!(t.kind, Kind::Noun { .. })))
            {
                Kind::Number(n)
            } else if FILLERS.contains(&c.as_str()) || COLLECTIVE.contains(&c.as_str()) || number(&c).is_some() {
                // A count before a noun ("two stacks") says nothing the list does not.
                Kind::Filler
            } else {
                Kind::Unknown
            };
            out.push(Tok { text: w.clone(), col, kind });
            i += 1;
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
