//! The goal estimator without an LLM: a small English grammar over the domain's own words. The
//! knowledge file's `[goal]` section gives the words; the grammar (clauses, lists, "both",
//! pronouns, ordinals, "from bottom to top", chains, constraint clauses) is the same for every
//! domain.
//!
//! ```toml
//! [goal.synonyms]              # word = other words for it, e.g. a head noun or a colour
//! block = ["cube", "brick"]
//!
//! [[goal.action]]              # a verb that changes its objects: "slice the carrot"
//! words = ["slice", "cut"]     # also read as gerunds ("after slicing it")
//! adjectives = ["sliced"]      # "put the sliced carrot in the bowl": it must be sliced too
//! class = "vegetable"
//! emit = "(is-sliced ?x)"
//!
//! [[goal.relation]]            # "X in Y", "X over Y over Z"
//! words = ["in", "into", "on top of"]
//! x = "vegetable"              # classes of the two sides (`a|b` for either)
//! y = "location"
//! emit = "(at ?x ?y)"
//! chain = false                # true: "A over B over C" = A over B, B over C
//! stack = "widest-first"       # several x onto one y: a tower, the widest at the bottom
//!
//! [[goal.surface]]             # a place that is no object: "on the table"
//! words = ["table", "floor"]
//! class = "block"
//! emit = "(ontable ?x)"
//! ```
//!
//! Clauses split at "then", "after", a second verb, ";" and "."; "the carrot in the bowl and the
//! tomato on the board" is two placements; "from the first peg" names a source and is no goal;
//! a heading before ":" only contributes an order ("from bottom to top").
//!
//! Objects are named by the words of their detector phrase, their PDDL name, their classes and
//! the synonyms: "the pink one", "pink", "the rightmost peg", "peg 3", "all disks", "the tower".
//! A word the grammar does not know is an error, never skipped: a goal is either read whole or
//! not at all, and the error says which word and points to the LLM options.

use super::geometric_init::{Described, Evidence};
use super::vocabulary::Thing;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GoalGrammar {
    #[serde(default)]
    pub synonyms: BTreeMap<String, Vec<String>>,
    #[serde(default, rename = "action")]
    pub actions: Vec<ActionWords>,
    #[serde(default, rename = "relation")]
    pub relations: Vec<RelationWords>,
    #[serde(default, rename = "surface")]
    pub surfaces: Vec<SurfaceWords>,
}

/// A place that is no object: "on the table" → `(ontable ?x)`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceWords {
    pub words: Vec<String>,
    pub class: String,
    pub emit: String,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActionWords {
    pub words: Vec<String>,
    #[serde(default)]
    pub adjectives: Vec<String>,
    pub class: String,
    pub emit: String,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RelationWords {
    pub words: Vec<String>,
    pub x: String,
    pub y: String,
    pub emit: String,
    #[serde(default)]
    pub chain: bool,
    #[serde(default)]
    pub stack: Option<StackOrder>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StackOrder {
    /// The widest box at the bottom (towers of hanoi).
    WidestFirst,
}

/// Closed set of reasons the grammar gives up; `code` is stable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalErrorKind {
    /// The knowledge file has no `[goal]` section.
    NoGrammar,
    UnknownWord,
    /// A phrase names no object of the class its place needs.
    NoObject,
    /// A singular phrase fits several objects.
    Ambiguous,
    /// A relation without one of its sides, a verb without objects, a pronoun with nothing before.
    Incomplete,
    /// What the instruction says contradicts the stack order or itself.
    Contradiction,
    /// Nothing in the instruction reads as a goal.
    NoGoal,
}

impl GoalErrorKind {
    pub fn code(self) -> &'static str {
        match self {
            GoalErrorKind::NoGrammar => "goal-no-grammar",
            GoalErrorKind::UnknownWord => "goal-unknown-word",
            GoalErrorKind::NoObject => "goal-no-object",
            GoalErrorKind::Ambiguous => "goal-ambiguous",
            GoalErrorKind::Incomplete => "goal-incomplete",
            GoalErrorKind::Contradiction => "goal-contradiction",
            GoalErrorKind::NoGoal => "goal-no-goal",
        }
    }
}

/// Where the LLM estimators are switched on; every goal error ends with it.
pub const LLM_HINT: &str = "no pattern reads this instruction; configure an LLM for it: \
`--llm-url URL --model M`, or OPENAI_BASE_URL, OPENAI_API_KEY and OPENAI_MODEL";

#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[error("goal [{}]{}: {message}; {LLM_HINT}", kind.code(), at.map(|c| format!(" at column {c}")).unwrap_or_default())]
pub struct GoalError {
    pub kind: GoalErrorKind,
    /// 1-based column in the instruction.
    pub at: Option<usize>,
    /// The word or phrase concerned.
    pub symbol: Option<String>,
    pub message: String,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PatternGoal {
    /// `(on a b)`, lowercase, in the order read, no repeats.
    pub atoms: Vec<String>,
    /// One line per clause read: which construction, e.g. "chain `over`: pink_block, red_block".
    pub patterns: Vec<String>,
    /// What the instruction says about the objects' present state, for the initial state.
    pub evidence: Evidence,
    pub warnings: Vec<String>,
}

impl PatternGoal {
    pub fn to_pddl(&self) -> String {
        let mut s = String::from("(:goal (and");
        for a in &self.atoms {
            s.push_str("\n    ");
            s.push_str(a);
        }
        s.push_str("\n))");
        s
    }
}

// ---- words -------------------------------------------------------------------------------

const PLACE_VERBS: &[&str] = &[
    "put", "place", "move", "transfer", "set", "drop", "bring", "stack", "pile", "build", "create", "make", "arrange",
    "get", "lay", "position", "carry", "shift", "relocate", "load", "stick", "form", "assemble", "leave",
];
/// Before a participle, an action verb's adjective is the verb: "once you have sliced it".
const AUX: &[&str] = &["have", "has", "had", "been", "being", "is", "are", "was", "were", "got", "gotten"];
const FILLERS: &[&str] = &[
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
const DETERMINERS: &[&str] =
    &["the", "a", "an", "both", "all", "every", "each", "whole", "entire", "any", "this", "that"];
const QUANT_ALL: &[&str] = &["all", "every", "each", "whole", "entire", "both"];
const PRONOUNS: &[&str] = &["it", "them", "they", "those", "these", "both"];
const CONJ: &[&str] = &["and", "&", "plus"];
const THEN: &[&str] =
    &["then", "next", "afterwards", "after", "before", "finally", "first", "lastly", "later", "once", "when"];
const CONSTRAINT: &[&str] = &["while", "keeping", "keep", "ensuring", "ensure", "making", "such", "obeying", "with"];
const COLLECTIVE: &[&str] = &["tower", "towers", "stack", "stacks", "pile", "piles", "everything"];
const BIG: &[&str] = &["large", "larger", "largest", "big", "bigger", "biggest", "wide", "wider", "widest"];
const SMALL: &[&str] = &["small", "smaller", "smallest", "little", "narrow", "narrower", "narrowest", "tiny"];
const DOWN: &[&str] = &["below", "under", "underneath", "beneath", "bottom", "lower", "down", "base"];
const UP: &[&str] = &["above", "top", "over", "upper", "up"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ordinal {
    Nth(usize),
    Last,
    Middle,
    Widest,
    Narrowest,
}

fn ordinal(w: &str) -> Option<Ordinal> {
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

fn number(w: &str) -> Option<usize> {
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
enum Order {
    BottomToTop,
    TopToBottom,
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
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
struct Tok {
    text: String,
    col: usize,
    kind: Kind,
}

/// Lowercase words and punctuation with their 1-based columns.
fn lex(text: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut start = 0;
    for (i, c) in text.char_indices() {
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
fn singulars(w: &str) -> Vec<String> {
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
fn stems(w: &str) -> Vec<String> {
    let Some(s) = w.strip_suffix("ing") else { return Vec::new() };
    let mut v = vec![s.to_string(), format!("{s}e")];
    let b = s.as_bytes();
    if b.len() >= 2 && b[b.len() - 1] == b[b.len() - 2] {
        v.push(s[..s.len() - 1].to_string());
    }
    v
}

struct Vocab<'a> {
    g: &'a GoalGrammar,
    /// synonym → canonical word
    canon: BTreeMap<String, String>,
    /// per thing, the words that name it
    bags: Vec<BTreeSet<String>>,
    /// multi-word relation phrases, longest first: (words, relation indices)
    phrases: Vec<(Vec<String>, Vec<usize>)>,
}

impl<'a> Vocab<'a> {
    fn new(g: &'a GoalGrammar, things: &[Thing]) -> Vocab<'a> {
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

    fn canonical(&self, w: &str) -> String {
        self.canon.get(w).cloned().unwrap_or_else(|| w.to_string())
    }

    fn is_noun(&self, w: &str) -> bool {
        self.bags.iter().any(|b| b.contains(w)) || self.surface(w).is_some()
    }

    fn surface(&self, w: &str) -> Option<usize> {
        self.g.surfaces.iter().position(|s| s.words.iter().any(|x| x.eq_ignore_ascii_case(w)))
    }

    fn action(&self, w: &str) -> Option<usize> {
        let hit = |w: &str| self.g.actions.iter().position(|a| a.words.iter().any(|x| x.eq_ignore_ascii_case(w)));
        hit(w).or_else(|| stems(w).iter().find_map(|s| hit(s)))
    }

    fn adjective(&self, w: &str) -> Option<usize> {
        self.g.actions.iter().position(|a| a.adjectives.iter().any(|x| x.eq_ignore_ascii_case(w)))
    }

    fn tokens(&self, text: &str) -> Vec<Tok> {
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
    fn starts_np(&self, w: &str) -> bool {
        let c = self.canonical(w);
        DETERMINERS.contains(&c.as_str())
            || self.is_noun(&c)
            || self.adjective(&c).is_some()
            || ordinal(&c).is_some()
            || c == "already"
            || singulars(&c).iter().any(|s| self.is_noun(&self.canonical(s)))
    }
}

// ---- phrases -----------------------------------------------------------------------------

#[derive(Clone, Debug, Default)]
struct Np {
    col: usize,
    text: String,
    all: bool,
    /// Has its own determiner (so an earlier adjective does not reach it).
    det: bool,
    adjectives: Vec<(usize, String, bool)>,
    ordinal: Option<Ordinal>,
    number: Option<usize>,
    nouns: Vec<String>,
    plural: bool,
    collective: bool,
    pronoun: bool,
}

#[derive(Clone, Debug)]
enum El {
    Np(Np),
    Rel(Vec<usize>, String, usize),
    Conj,
    Order(Order),
}

fn err(kind: GoalErrorKind, at: Option<usize>, symbol: Option<&str>, message: String) -> GoalError {
    GoalError { kind, at, symbol: symbol.map(str::to_string), message }
}

/// Groups a clause's tokens into noun phrases, relations and conjunctions.
fn elements(toks: &[Tok]) -> Result<Vec<El>, GoalError> {
    let mut out = Vec::new();
    let mut np: Option<Np> = None;
    let mut already = false;
    // Inside "from ...": the phrase is read (unknown words still fail) and then dropped.
    let mut source = false;
    let flush = |np: &mut Option<Np>, out: &mut Vec<El>, source: &mut bool| {
        if let Some(n) = np.take() {
            if !std::mem::take(source) {
                out.push(El::Np(n));
            }
        }
    };
    for t in toks {
        fn starts(np: &mut Option<Np>, col: usize) -> &mut Np {
            np.get_or_insert_with(|| Np { col, ..Np::default() })
        }
        match &t.kind {
            Kind::Det { all } => {
                // A determiner after a noun begins the next phrase ("the red the blue" is two).
                if np.as_ref().is_some_and(|n| !n.nouns.is_empty() || n.pronoun) {
                    flush(&mut np, &mut out, &mut source);
                }
                let n = starts(&mut np, t.col);
                n.all |= *all;
                n.det = true;
            }
            Kind::Already => already = true,
            Kind::Adjective(a) => {
                if np.as_ref().is_some_and(|n| !n.nouns.is_empty()) {
                    flush(&mut np, &mut out, &mut source);
                }
                starts(&mut np, t.col).adjectives.push((*a, t.text.clone(), already));
                already = false;
            }
            Kind::Ordinal(o) => starts(&mut np, t.col).ordinal = Some(*o),
            Kind::Number(k) => starts(&mut np, t.col).number = Some(*k),
            Kind::Noun { word, plural } => {
                let n = starts(&mut np, t.col);
                n.nouns.push(word.clone());
                n.plural |= *plural;
            }
            Kind::Collective => starts(&mut np, t.col).collective = true,
            Kind::Pronoun => {
                let n = starts(&mut np, t.col);
                n.pronoun = true;
            }
            Kind::Relation(r) => {
                flush(&mut np, &mut out, &mut source);
                out.push(El::Rel(r.clone(), t.text.clone(), t.col));
            }
            Kind::Conj | Kind::Punct(',') => {
                flush(&mut np, &mut out, &mut source);
                if !matches!(out.last(), Some(El::Conj) | None) {
                    out.push(El::Conj);
                }
            }
            Kind::Order(o) => {
                flush(&mut np, &mut out, &mut source);
                out.push(El::Order(*o));
            }
            Kind::From => {
                flush(&mut np, &mut out, &mut source);
                source = true;
            }
            Kind::Filler | Kind::Place | Kind::Action(_) | Kind::Then | Kind::Punct(_) | Kind::Constraint => {}
            Kind::Unknown => {
                return Err(err(
                    GoalErrorKind::UnknownWord,
                    Some(t.col),
                    Some(&t.text),
                    format!("the word `{}` names nothing in the scene and is not one of the grammar's words", t.text),
                ))
            }
        }
        if let Some(n) = np.as_mut() {
            if !n.text.is_empty() {
                n.text.push(' ');
            }
            n.text.push_str(&t.text);
        }
    }
    flush(&mut np, &mut out, &mut source);
    while matches!(out.last(), Some(El::Conj)) {
        out.pop();
    }
    Ok(out)
}

// ---- resolving phrases to objects --------------------------------------------------------

struct Resolver<'a> {
    things: &'a [Thing],
    bags: &'a [BTreeSet<String>],
    /// The objects of the last clause, for "it" and "them".
    last: Vec<usize>,
    warnings: Vec<String>,
}

impl Resolver<'_> {
    fn width(&self, i: usize) -> f64 {
        self.things[i].rect().map_or(0.0, |r| r.width())
    }

    fn cx(&self, i: usize) -> f64 {
        self.things[i].rect().map_or(f64::INFINITY, |r| r.cx())
    }

    fn candidates(&self, nouns: &[String], class: &str) -> Vec<usize> {
        (0..self.things.len())
            .filter(|&i| self.things[i].is(class) && nouns.iter().all(|w| self.bags[i].contains(w)))
            .collect()
    }

    /// The objects a phrase names, among those of `class`. Several phrases come back when the
    /// words are two objects run together ("blue purple", a missing "over").
    fn resolve(&mut self, np: &Np, class: &str) -> Result<Vec<Vec<usize>>, GoalError> {
        let e = |kind, m: String| err(kind, Some(np.col), Some(&np.text), m);
        if np.pronoun {
            if self.last.is_empty() {
                return Err(e(GoalErrorKind::Incomplete, format!("`{}` refers to nothing before it", np.text)));
            }
            return Ok(vec![self.last.clone()]);
        }
        let mut c = self.candidates(&np.nouns, class);
        if c.is_empty() && np.nouns.len() > 1 {
            let parts: Vec<Vec<usize>> =
                np.nouns.iter().map(|w| self.candidates(std::slice::from_ref(w), class)).collect();
            if parts.iter().all(|p| p.len() == 1) {
                let names: Vec<&str> = parts.iter().map(|p| self.things[p[0]].name.as_str()).collect();
                self.warnings.push(format!(
                    "`{}` at column {} names {} objects with nothing between them; read as a list: {}",
                    np.text,
                    np.col,
                    parts.len(),
                    names.join(", ")
                ));
                return Ok(parts);
            }
        }
        if c.is_empty() {
            return Err(e(GoalErrorKind::NoObject, format!("`{}` names no {class} in the scene", np.text)));
        }
        if let Some(k) = np.number {
            let named: Vec<usize> =
                c.iter().copied().filter(|&i| self.things[i].name.ends_with(&k.to_string())).collect();
            c = if named.len() == 1 {
                named
            } else {
                c.sort_by(|a, b| self.cx(*a).total_cmp(&self.cx(*b)));
                c.get(k - 1).map(|&i| vec![i]).unwrap_or_default()
            };
            if c.is_empty() {
                return Err(e(GoalErrorKind::NoObject, format!("there is no number {k} among `{}`", np.text)));
            }
        }
        if let Some(o) = np.ordinal {
            let by_x = |r: &Self, mut v: Vec<usize>| {
                v.sort_by(|a, b| r.cx(*a).total_cmp(&r.cx(*b)));
                v
            };
            let pick = match o {
                Ordinal::Nth(k) => by_x(self, c.clone()).get(k - 1).copied(),
                Ordinal::Last => by_x(self, c.clone()).last().copied(),
                Ordinal::Middle if c.len() % 2 == 1 => Some(by_x(self, c.clone())[c.len() / 2]),
                Ordinal::Middle => None,
                Ordinal::Widest => c.iter().copied().max_by(|a, b| self.width(*a).total_cmp(&self.width(*b))),
                Ordinal::Narrowest => c.iter().copied().min_by(|a, b| self.width(*a).total_cmp(&self.width(*b))),
            };
            c = match pick {
                Some(i) => vec![i],
                None => {
                    return Err(e(
                        GoalErrorKind::Ambiguous,
                        format!("`{}` does not pick one of {} objects", np.text, c.len()),
                    ))
                }
            };
        }
        if c.len() > 1 && !(np.plural || np.all || np.collective) {
            let names: Vec<&str> = c.iter().map(|&i| self.things[i].name.as_str()).collect();
            return Err(e(GoalErrorKind::Ambiguous, format!("`{}` could be any of {}", np.text, names.join(", "))));
        }
        Ok(vec![c])
    }
}

// ---- clauses -----------------------------------------------------------------------------

struct Reader<'a> {
    g: &'a GoalGrammar,
    r: Resolver<'a>,
    out: PatternGoal,
}

fn fill(template: &str, x: &str, y: Option<&str>) -> String {
    let t = template.to_ascii_lowercase().replace("?x", &x.to_ascii_lowercase());
    match y {
        Some(y) => t.replace("?y", &y.to_ascii_lowercase()),
        None => t,
    }
}

impl Reader<'_> {
    fn push(&mut self, atom: String) {
        if !self.out.atoms.contains(&atom) {
            self.out.atoms.push(atom);
        }
    }

    fn name(&self, i: usize) -> String {
        self.r.things[i].name.to_ascii_lowercase()
    }

    /// Adjectives of a list: each phrase's own, and an earlier one's for a phrase without a
    /// determiner ("the sliced cucumbers and tomatoes").
    fn adjectives(&mut self, list: &[(Np, Vec<usize>)]) {
        let mut carried: Vec<(usize, String, bool)> = Vec::new();
        for (np, objs) in list {
            if !np.adjectives.is_empty() {
                carried = np.adjectives.clone();
            } else if np.det {
                carried.clear();
            }
            for (a, word, already) in carried.clone() {
                let action = &self.g.actions[a];
                for &i in objs {
                    if !self.r.things[i].is(&action.class) {
                        continue;
                    }
                    let atom = fill(&action.emit, &self.name(i), None);
                    self.push(atom);
                    self.out.evidence.described.push(Described { object: self.name(i), word: word.clone(), already });
                }
            }
        }
    }

    fn action(&mut self, a: usize, els: &[El], verb: &Tok) -> Result<(), GoalError> {
        let action = &self.g.actions[a];
        let mut list = Vec::new();
        // Only called without relations; an order word means nothing to an action.
        for el in els {
            if let El::Np(np) = el {
                for objs in self.r.resolve(np, &action.class)? {
                    list.push((np.clone(), objs));
                }
            }
        }
        if list.is_empty() {
            return Err(err(
                GoalErrorKind::Incomplete,
                Some(verb.col),
                Some(&verb.text),
                format!("`{}` names no object", verb.text),
            ));
        }
        let objs: Vec<usize> = list.iter().flat_map(|(_, o)| o.clone()).collect();
        for &i in &objs {
            let atom = fill(&action.emit, &self.name(i), None);
            self.out.evidence.asked.insert(atom.clone());
            self.push(atom);
        }
        self.adjectives(&list);
        let names: Vec<String> = objs.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("action `{}` on {}", verb.text, names.join(", ")));
        self.r.last = objs;
        Ok(())
    }

    /// Relations: "X and Y in Z", chains "A over B over C, D over E", stacks "all disks to P".
    fn relation(&mut self, els: &[El], order: Option<Order>) -> Result<(), GoalError> {
        let (rels, text, col) = els
            .iter()
            .find_map(|e| match e {
                El::Rel(r, t, c) => Some((r.clone(), t.clone(), *c)),
                _ => None,
            })
            .expect("called with a relation");
        let rel_count = els.iter().filter(|e| matches!(e, El::Rel(..))).count();
        if rel_count > 1 && rels.iter().all(|&ri| !self.g.relations[ri].chain) {
            // "the carrot in the bowl and the tomato on the board": one placement per group;
            // a group without a relation word joins the next ("the carrot and the tomato in ...").
            let mut pending: Vec<El> = Vec::new();
            for group in els.split(|e| matches!(e, El::Conj)) {
                if !pending.is_empty() {
                    pending.push(El::Conj);
                }
                pending.extend(group.iter().cloned());
                match group.iter().filter(|e| matches!(e, El::Rel(..))).count() {
                    0 => {}
                    // Each group is read with one relation word, so this never recurses again.
                    1 => self.relation(&std::mem::take(&mut pending), order)?,
                    _ => {
                        return Err(err(
                            GoalErrorKind::Incomplete,
                            Some(col),
                            Some(&text),
                            format!("`{text}` does not chain"),
                        ))
                    }
                }
            }
            if !pending.is_empty() {
                return Err(err(
                    GoalErrorKind::Incomplete,
                    Some(col),
                    Some(&text),
                    "objects after the last place have no place".into(),
                ));
            }
            return Ok(());
        }
        // "put the green block on the table": a surface ends a placement, never a chain.
        let ends_on_surface =
            els.iter().rev().find_map(|e| if let El::Np(n) = e { Some(n) } else { None }).is_some_and(|n| {
                n.nouns
                    .last()
                    .is_some_and(|w| self.g.surfaces.iter().any(|s| s.words.iter().any(|x| x.eq_ignore_ascii_case(w))))
            });
        let mut first = None;
        for &ri in &rels {
            let saved = (self.out.clone(), self.r.last.clone(), self.r.warnings.len());
            let res = if self.g.relations[ri].chain && !ends_on_surface {
                self.chain(ri, els)
            } else {
                self.place(ri, els, &text, col)
            };
            match res {
                Ok(()) => {
                    if order.is_some() {
                        self.r
                            .warnings
                            .push("an order (\"from bottom to top\") beside explicit relations is ignored".into());
                    }
                    return Ok(());
                }
                Err(e) => {
                    (self.out, self.r.last) = (saved.0, saved.1);
                    self.r.warnings.truncate(saved.2);
                    first.get_or_insert(e);
                }
            }
        }
        Err(first.expect("a relation word has at least one relation"))
    }

    fn place(&mut self, ri: usize, els: &[El], text: &str, col: usize) -> Result<(), GoalError> {
        let rel = &self.g.relations[ri];
        let at = els.iter().position(|e| matches!(e, El::Rel(..))).expect("has a relation");
        let incomplete = |m: String| err(GoalErrorKind::Incomplete, Some(col), Some(text), m);
        if els[at + 1..].iter().any(|e| matches!(e, El::Rel(..))) {
            return Err(incomplete(format!("`{text}` does not chain")));
        }
        let mut left = Vec::new();
        for el in &els[..at] {
            if let El::Np(np) = el {
                for objs in self.r.resolve(np, &rel.x)? {
                    left.push((np.clone(), objs));
                }
            }
        }
        let right: Vec<&Np> =
            els[at + 1..].iter().filter_map(|e| if let El::Np(n) = e { Some(n) } else { None }).collect();
        if left.is_empty() || right.len() != 1 {
            return Err(incomplete(format!("`{text}` needs one or more objects before it and one place after it")));
        }
        let surface = right[0]
            .nouns
            .last()
            .and_then(|w| self.g.surfaces.iter().find(|s| s.words.iter().any(|x| x.eq_ignore_ascii_case(w))));
        if let Some(surface) = surface {
            let xs: Vec<usize> =
                left.iter().flat_map(|(_, o)| o.clone()).filter(|&x| self.r.things[x].is(&surface.class)).collect();
            if xs.is_empty() {
                return Err(incomplete(format!("nothing before `{text}` can go on `{}`", right[0].text)));
            }
            for &x in &xs {
                let atom = fill(&surface.emit, &self.name(x), None);
                self.push(atom);
            }
            let names: Vec<String> = xs.iter().map(|&i| self.name(i)).collect();
            self.out.patterns.push(format!("surface `{}`: {}", right[0].text, names.join(", ")));
            self.adjectives(&left);
            self.r.last = xs;
            return Ok(());
        }
        let target = self.r.resolve(right[0], &rel.y)?;
        let [target] = target.as_slice() else { return Err(incomplete(format!("one place after `{text}`"))) };
        let [y] = target.as_slice() else {
            return Err(err(
                GoalErrorKind::Ambiguous,
                Some(right[0].col),
                Some(&right[0].text),
                format!("`{}` is more than one place", right[0].text),
            ));
        };
        let xs: Vec<usize> = left.iter().flat_map(|(_, o)| o.clone()).filter(|x| x != y).collect();
        let emit = rel.emit.clone();
        let yname = self.name(*y);
        match rel.stack {
            Some(StackOrder::WidestFirst) if xs.len() > 1 => {
                let mut tower = xs.clone();
                tower.sort_by(|a, b| self.r.width(*b).total_cmp(&self.r.width(*a)));
                let mut below = yname.clone();
                for &x in &tower {
                    let atom = fill(&emit, &self.name(x), Some(&below));
                    self.push(atom);
                    below = self.name(x);
                }
                let names: Vec<String> = tower.iter().map(|&i| self.name(i)).collect();
                self.out.patterns.push(format!("stack `{text}` on {yname}, widest first: {}", names.join(", ")));
            }
            _ => {
                for &x in &xs {
                    let atom = fill(&emit, &self.name(x), Some(&yname));
                    self.push(atom);
                }
                let names: Vec<String> = xs.iter().map(|&i| self.name(i)).collect();
                self.out.patterns.push(format!("relation `{text}`: {} → {yname}", names.join(", ")));
            }
        }
        self.adjectives(&left);
        self.r.last = xs;
        Ok(())
    }

    fn chain(&mut self, ri: usize, els: &[El]) -> Result<(), GoalError> {
        let rel = self.g.relations[ri].clone();
        // Segments between conjunctions; each is Np (Rel Np)+.
        let mut all = Vec::new();
        for seg in els.split(|e| matches!(e, El::Conj)) {
            let mut items: Vec<usize> = Vec::new();
            let mut reversed_at: Vec<bool> = Vec::new();
            let mut expect_np = true;
            let mut seg_words = Vec::new();
            for el in seg {
                match el {
                    El::Np(np) => {
                        let parts = self.r.resolve(np, &format!("{}|{}", rel.x, rel.y))?;
                        for (k, objs) in parts.iter().enumerate() {
                            let [o] = objs.as_slice() else {
                                return Err(err(
                                    GoalErrorKind::Ambiguous,
                                    Some(np.col),
                                    Some(&np.text),
                                    format!("`{}` in a chain must be one object", np.text),
                                ));
                            };
                            if !expect_np && k == 0 {
                                self.r.warnings.push(format!(
                                    "no relation word before `{}` at column {}; read as `{}`",
                                    np.text,
                                    np.col,
                                    rel.words.first().map(String::as_str).unwrap_or("the chain's relation")
                                ));
                            }
                            if !expect_np || k > 0 {
                                reversed_at.push(false);
                            }
                            items.push(*o);
                        }
                        seg_words.push(np.text.clone());
                        expect_np = false;
                    }
                    El::Rel(rs, text, col) => {
                        if expect_np {
                            return Err(err(
                                GoalErrorKind::Incomplete,
                                Some(*col),
                                Some(text),
                                format!("`{text}` has no object before it"),
                            ));
                        }
                        // The segment's own relation word decides each link's direction.
                        let this = rs.iter().map(|&i| &self.g.relations[i]).find(|r| r.chain).ok_or_else(|| {
                            err(GoalErrorKind::Incomplete, Some(*col), Some(text), format!("`{text}` does not chain"))
                        })?;
                        reversed_at.push(this.emit.replace(' ', "") != rel.emit.replace(' ', ""));
                        expect_np = true;
                    }
                    _ => {}
                }
            }
            if items.len() < 2 || expect_np {
                return Err(err(
                    GoalErrorKind::Incomplete,
                    None,
                    Some(&seg_words.join(" ")),
                    format!("`{}` is not a chain of objects joined by relation words", seg_words.join(" ")),
                ));
            }
            for (k, pair) in items.windows(2).enumerate() {
                let (a, b) =
                    if reversed_at.get(k).copied().unwrap_or(false) { (pair[1], pair[0]) } else { (pair[0], pair[1]) };
                let atom = fill(&rel.emit, &self.name(a), Some(&self.name(b)));
                self.push(atom);
            }
            let names: Vec<String> = items.iter().map(|&i| self.name(i)).collect();
            self.out.patterns.push(format!("chain: {}", names.join(" / ")));
            all.extend(items);
        }
        self.r.last = all;
        Ok(())
    }

    /// "from bottom to top: green, yellow, red" with no relation word: the first chain relation.
    fn ordered(&mut self, els: &[El], order: Order) -> Result<(), GoalError> {
        let Some(ri) = self.g.relations.iter().position(|r| r.chain) else {
            return Err(err(
                GoalErrorKind::Incomplete,
                None,
                None,
                "an order without relation words, and no chain relation in [goal]".into(),
            ));
        };
        let rel = self.g.relations[ri].clone();
        let mut items = Vec::new();
        for el in els {
            if let El::Np(np) = el {
                for objs in self.r.resolve(np, &format!("{}|{}", rel.x, rel.y))? {
                    items.extend(objs);
                }
            }
        }
        if items.len() < 2 {
            return Err(err(GoalErrorKind::Incomplete, None, None, "an order needs at least two objects".into()));
        }
        if order == Order::BottomToTop {
            items.reverse();
        }
        for pair in items.windows(2) {
            let atom = fill(&rel.emit, &self.name(pair[0]), Some(&self.name(pair[1])));
            self.push(atom);
        }
        let names: Vec<String> = items.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("ordered list, top first: {}", names.join(" / ")));
        self.r.last = items;
        Ok(())
    }

    /// "while keeping larger disks below": checked against the stack order, never a goal.
    fn constraint(&mut self, toks: &[Tok]) -> Result<(), GoalError> {
        let has = |set: &[&str]| toks.iter().any(|t| set.contains(&t.text.as_str()));
        let text: Vec<&str> = toks.iter().map(|t| t.text.as_str()).collect();
        let text = text.join(" ");
        let stacks = self.g.relations.iter().any(|r| r.stack == Some(StackOrder::WidestFirst));
        let (big, small, down, up) = (has(BIG), has(SMALL), has(DOWN), has(UP));
        if stacks && ((big && down) || (small && up)) {
            self.out.patterns.push(format!("constraint `{text}`: agrees with widest-first stacking"));
            return Ok(());
        }
        if stacks && ((big && up) || (small && down)) {
            return Err(err(
                GoalErrorKind::Contradiction,
                toks.first().map(|t| t.col),
                Some(&text),
                format!("`{text}` contradicts the domain's stacking order (widest at the bottom)"),
            ));
        }
        Err(err(
            GoalErrorKind::Incomplete,
            toks.first().map(|t| t.col),
            Some(&text),
            format!("`{text}` reads as a condition, and only size orders (\"larger disks below\") are understood"),
        ))
    }
}

/// Splits a sentence into clauses: at "then"/"after", at a conjunction or comma before a verb,
/// at a second verb, at a constraint word (to the end of the sentence).
fn clauses(toks: &[Tok]) -> (Vec<Vec<Tok>>, Vec<Tok>) {
    let mut out: Vec<Vec<Tok>> = vec![Vec::new()];
    let mut constraint = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        if !constraint.is_empty() || t.kind == Kind::Constraint {
            constraint.push(t.clone());
            continue;
        }
        let cur = out.last_mut().expect("non-empty");
        let has_content =
            cur.iter().any(|t| !matches!(t.kind, Kind::Then | Kind::Conj | Kind::Punct(_) | Kind::Filler));
        let verb = matches!(t.kind, Kind::Action(_) | Kind::Place);
        let next_verb = toks.get(i + 1).is_some_and(|n| matches!(n.kind, Kind::Action(_) | Kind::Place))
            || (toks.get(i + 1).is_some_and(|n| n.kind == Kind::Conj)
                && toks.get(i + 2).is_some_and(|n| matches!(n.kind, Kind::Action(_) | Kind::Place)));
        let only_order =
            cur.iter().all(|t| matches!(t.kind, Kind::Order(_) | Kind::Punct(_) | Kind::Filler | Kind::Then));
        if (t.kind == Kind::Then || verb) && has_content && !only_order {
            out.push(vec![t.clone()]);
        } else if (t.kind == Kind::Conj || t.kind == Kind::Punct(',')) && next_verb && has_content && !only_order {
            out.push(Vec::new());
        } else {
            cur.push(t.clone());
        }
    }
    (out.into_iter().filter(|c| !c.is_empty()).collect(), constraint)
}

/// Reads a goal from the instruction, over the scene's things.
pub fn estimate(grammar: Option<&GoalGrammar>, things: &[Thing], instruction: &str) -> Result<PatternGoal, GoalError> {
    let Some(g) = grammar else {
        return Err(err(GoalErrorKind::NoGrammar, None, None, "the knowledge file has no [goal] section".into()));
    };
    let vocab = Vocab::new(g, things);
    let toks = vocab.tokens(instruction);
    let mut reader = Reader {
        g,
        r: Resolver { things, bags: &vocab.bags, last: Vec::new(), warnings: Vec::new() },
        out: PatternGoal::default(),
    };
    for sentence in toks.split(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'))) {
        // A header before ':' ("Create two stacks of blocks:") only contributes an order.
        let (header, body) = match sentence.iter().position(|t| t.kind == Kind::Punct(':')) {
            Some(c) => (&sentence[..c], &sentence[c + 1..]),
            None => (&sentence[..0], sentence),
        };
        let mut order = header.iter().find_map(|t| if let Kind::Order(o) = t.kind { Some(o) } else { None });
        for t in header.iter().filter(|t| t.kind == Kind::Unknown) {
            reader.r.warnings.push(format!("word `{}` at column {} in a heading is ignored", t.text, t.col));
        }
        let (cls, constraint) = clauses(body);
        for clause in cls {
            let els = elements(&clause)?;
            if let Some(o) = els.iter().find_map(|e| if let El::Order(o) = e { Some(*o) } else { None }) {
                order = Some(o);
            }
            let has_np = els.iter().any(|e| matches!(e, El::Np(_)));
            let has_rel = els.iter().any(|e| matches!(e, El::Rel(..)));
            let verb = clause.iter().find(|t| matches!(t.kind, Kind::Action(_)));
            if !has_np && !has_rel {
                continue;
            }
            match (verb, has_rel, order) {
                (Some(v), false, _) => {
                    let Kind::Action(a) = v.kind else { unreachable!("matched an action") };
                    reader.action(a, &els, v)?
                }
                (Some(v), true, o) => {
                    // "chop the carrot into the bowl": the action on what is placed, and the place.
                    let Kind::Action(a) = v.kind else { unreachable!("matched an action") };
                    let at = els.iter().position(|e| matches!(e, El::Rel(..))).expect("has a relation");
                    reader.action(a, &els[..at], v)?;
                    reader.relation(&els, o)?
                }
                (None, true, o) => reader.relation(&els, o)?,
                (None, false, Some(o)) => reader.ordered(&els, o)?,
                (None, false, None) => {
                    let first = clause.first().expect("non-empty clause");
                    let text: Vec<&str> = clause.iter().map(|t| t.text.as_str()).collect();
                    return Err(err(
                        GoalErrorKind::Incomplete,
                        Some(first.col),
                        Some(&text.join(" ")),
                        format!("`{}` says neither what to do nor where", text.join(" ")),
                    ));
                }
            }
        }
        if !constraint.is_empty() {
            reader.constraint(&constraint)?;
        }
    }
    if reader.out.atoms.is_empty() {
        return Err(err(GoalErrorKind::NoGoal, None, None, format!("no goal in `{}`", instruction.trim())));
    }
    reader.out.warnings = std::mem::take(&mut reader.r.warnings);
    Ok(reader.out)
}
