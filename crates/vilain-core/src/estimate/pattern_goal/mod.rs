//! The goal estimator without an LLM: a small English grammar over the domain's own words. The
//! knowledge file's `[goal]` section gives the words ([`crate::knowledge::goal_words`], where the
//! schema is); the grammar is the same for every domain:
//!
//! - clauses split at "then", "after", ";", "." and at a verb after a clause that has one; a
//!   verb's subject may come first ("the carrot goes in the bowl", "yellow sits on red");
//! - lists, "both", pronouns, ordinals ("the peg on the far right", "the last one"), chains
//!   ("A on B, B on C"), ordered lists ("from the bottom up: A, B, C") and towers told by their
//!   ends ("A at the bottom, then B, with C on top": `tower.rs`);
//! - what is said of an object after it, asked for ("the carrot, once sliced", "I want it
//!   cut") or already true ("the tomato is already cut"), and "with"/"along with" after a place;
//! - places named first (`reverse` relations: "the bowl should contain ..."), an omitted object
//!   ("slice the carrot and put in the bowl": the last clause's), and size rules checked against
//!   the stacking order (`rules.rs`);
//! - a clause of objects alone after "then" repeats the last clause's action or place ("cut the
//!   carrot, then the cucumber"; never a chain's or a stack's place, which may mean "on it"); a
//!   relative "which" after a comma is the object named last; pick-up verbs ("take the tomato,
//!   cut it") and headings ("rebuild the stack so that ...") name objects and no goal; a count
//!   without a noun ("all three") is the objects just named; a place after an action that moves
//!   nothing ("slice every vegetable on the counter") is where they are (`locative.rs`);
//! - an order kept said between commas inside its clause ("move the tower, keeping its order,
//!   onto the orange block") is read at the clause's end (`asides.rs`);
//! - where blocks chain, several towers told in one sentence after labels ("one stack is ...
//!   and the other is ...", "a tower of ... and another of ...": `lists.rs`); a goal that puts
//!   an object in two places, or two things on one, is refused as a contradiction.
//!
//! "from the first peg" names a source and is no goal; a heading before ":" only contributes an
//! order. Objects are named by the words of their detector phrase, their PDDL name, their
//! classes and the synonyms. A word the grammar does not know is an error, never skipped: a goal
//! is either read whole or not at all, and the error says which word and points to the LLM
//! options.

mod apposed;
mod as_is;
mod asides;
mod between;
mod both_after;
mod chain_place;
mod chains;
mod cycles;
mod dish;
mod first_last;
mod floated;
mod group_where;
mod has;
mod has_nothing;
mod heading_ends;
mod headings;
mod idioms;
mod inversion;
mod keep;
mod links;
mod lists;
mod locative;
mod lowest;
mod move_rules;
mod no_matter;
mod not_yet;
mod notation;
mod order_from;
mod paren_order;
mod pegs;
mod phrases;
mod pipeline;
mod place_verbs;
mod present;
mod reader;
mod relative;
mod restated;
mod reverse;
mod rule_aside;
mod rules;
mod swap;
mod then_list;
mod there;
mod topic;
mod tops;
mod tower;
mod two_lists;
mod words;

use super::geometric_init::Evidence;
use super::vocabulary::Thing;
pub use crate::knowledge::goal_words::{ActionWords, GoalGrammar, RelationWords, StackOrder, StackTop, SurfaceWords};
use phrases::{elements, err, El, Resolver};
use reader::Reader;
use serde::Serialize;
use words::{Kind, Tok, Vocab, BIG, DOWN, ON, PICK_VERBS, SEVERAL, SMALL, UP};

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
    /// A `[goal]` rule of the knowledge file does not read (`stack_top`).
    BadRule,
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
            GoalErrorKind::BadRule => "goal-bad-rule",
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

/// Where a sentence's rule begins: at a constraint word ("while", "never", "with" before a
/// size), or, where the domain stacks by size, at a size word that a place word follows
/// ("largest at the bottom"), with the words that lead up to it ("the", ",").
fn split_rule<'t>(g: &GoalGrammar, toks: &'t [Tok], stacks: bool) -> (&'t [Tok], &'t [Tok]) {
    let positional = |t: &Tok| {
        matches!(t.kind, Kind::End(_))
            || (t.text != "up" && (DOWN.contains(&t.text.as_str()) || UP.contains(&t.text.as_str())))
    };
    // A superlative before a name ("biggest orange at the base, then ...") picks that object out,
    // as a size before a colour does: neither says a rule. Before the kind ("largest disk
    // lowest") it is the rule's.
    let class = |w: &str| g.relations.iter().any(|r| r.x.split('|').chain(r.y.split('|')).any(|c| c.trim() == w));
    let named_at = |i: usize| {
        matches!(toks[i].kind, Kind::Size(_))
            || (matches!(toks[i].kind, Kind::Ordinal(_))
                && toks.get(i + 1).is_some_and(|n| matches!(&n.kind, Kind::Noun { word, .. } if !class(word))))
    };
    let sized_at =
        |i: usize| !named_at(i) && (BIG.contains(&toks[i].text.as_str()) || SMALL.contains(&toks[i].text.as_str()));
    let sized = |t: &Tok| {
        !matches!(t.kind, Kind::Size(_)) && (BIG.contains(&t.text.as_str()) || SMALL.contains(&t.text.as_str()))
    };
    let word = toks.iter().position(|t| t.kind == Kind::Constraint);
    let size = (0..toks.len()).position(|i| stacks && sized_at(i) && toks[i + 1..].iter().any(positional));
    // "and no disk may ever sit on a smaller one": a negated subject before a size.
    let negated =
        toks.iter().enumerate().position(|(i, t)| stacks && t.text == "no" && toks[i + 1..].iter().any(sized));
    // "following the usual rules", "in order of size": a rule named, not told.
    let named = toks.iter().position(|t| {
        stacks
            && (matches!(t.text.as_str(), "following" | "obeying" | "respecting" | "observing")
                || (matches!(t.text.as_str(), "size" | "sizes" | "rule" | "rules") && t.kind == Kind::Unknown)
                || matches!(
                    t.text.as_str(),
                    "maintaining" | "preserving" | "honoring" | "honouring" | "remembering" | "remember"
                ))
    });
    // "you may only place a smaller disk on a larger one": a size on each side of a place word.
    let on = |t: &Tok| positional(t) || ON.contains(&t.text.as_str());
    let both_sized = (0..toks.len()).position(|i| {
        stacks
            && sized_at(i)
            && toks[i + 1..].iter().position(on).is_some_and(|p| (i + 1 + p + 1..toks.len()).any(sized_at))
    });
    // "Don't ever set the large disk on the small one": a negation before a verb that places,
    // with a size after it ("the small one" is a size read as its noun).
    let any_size = |t: &Tok| sized(t) || matches!(t.kind, Kind::Size(_));
    let negated_verb = toks.iter().enumerate().position(|(i, t)| {
        stacks
            && t.kind == Kind::Unknown
            && words::NEGATION.contains(&t.text.as_str())
            && toks[i + 1..]
                .iter()
                .find(|n| !matches!(n.text.as_str(), "ever" | "you"))
                .is_some_and(|n| n.kind == Kind::Place)
            && toks[i + 1..].iter().filter(|n| any_size(n)).count() >= 2
    });
    let Some(mut at) =
        word.into_iter().chain(size).chain(negated).chain(named).chain(both_sized).chain(negated_verb).min()
    else {
        return (toks, &toks[..0]);
    };
    // Back over the words that lead into the rule ("and remember that", "under the rule that").
    while at > 0
        && (matches!(toks[at - 1].kind, Kind::Det { .. } | Kind::Conj | Kind::Punct(','))
            || matches!(
                toks[at - 1].text.as_str(),
                "always" | "but" | "in" | "of" | "order" | "by" | "according" | "to" | "with"
            )
            || matches!(toks[at - 1].kind, Kind::Filler | Kind::Collective)
            // "you may only place ...", "and don't ever put ...": a verb after a modal or a
            // negation is the rule's.
            || (toks[at - 1].kind == Kind::Place
                && at >= 2
                && (matches!(toks[at - 2].text.as_str(), "may" | "can" | "must" | "should" | "only" | "ever")
                    || words::NEGATION.contains(&toks[at - 2].text.as_str())))
            || (toks[at - 1].kind == Kind::Unknown && words::RULE_WORDS.contains(&toks[at - 1].text.as_str())))
    {
        at -= 1;
    }
    // "a disk may only ever rest on a larger one", "no disk can sit on a smaller disk": a
    // sentence that names only the kind that stacks, with modal and place words, is all rule.
    let kind =
        |w: &str| g.relations.iter().filter(|r| r.stack.is_some()).any(|r| r.x.split('|').any(|x| x.trim() == w));
    let rule_like = |t: &Tok| match &t.kind {
        Kind::Det { .. }
        | Kind::Filler
        | Kind::Conj
        | Kind::Punct(',')
        | Kind::Constraint
        | Kind::Place
        | Kind::End(_) => true,
        Kind::Noun { word, .. } => kind(word),
        Kind::Relation(_) => ON.contains(&t.text.as_str()),
        Kind::Unknown => words::RULE_WORDS.contains(&t.text.as_str()),
        _ => false,
    };
    if stacks && at > 0 && toks[..at].iter().all(rule_like) {
        at = 0;
    }
    toks.split_at(at)
}

/// Where the subject of the verb to come begins, `c` being the last "and" or comma before it:
/// further back where that "and" joins noun phrases into one subject, as "that" says ("make
/// sure the tomato gets sliced, and that the tomato and the sliced carrot end up in the bowl"),
/// a floated "both" after one noun phrase ("..., the tomato and the carrot both go in the
/// bowl"), ", and" before the phrases, or a noun the verb before was already given. Cut at the
/// last "and" alone, the subject lost its first member, which stayed the verb before's object.
fn subject_start(cur: &[Tok], c: usize) -> usize {
    let bound = |t: &Tok| matches!(t.kind, Kind::Conj | Kind::Punct(','));
    let np = |t: &Tok| {
        matches!(
            t.kind,
            Kind::Det { .. }
                | Kind::Adjective(_)
                | Kind::Already
                | Kind::Noun { .. }
                | Kind::Pronoun
                | Kind::Filler
                | Kind::Size(_)
                | Kind::Ordinal(_)
        )
    };
    let names = |m: &[Tok]| m.iter().any(|t| matches!(t.kind, Kind::Noun { .. } | Kind::Pronoun));
    // "that the ...", "that it": the clause's start, not a demonstrative ("that tomato").
    let that = |m: &[Tok]| {
        m.first().is_some_and(|t| t.text == "that" && t.kind == Kind::Det { all: false })
            && m.get(1).is_some_and(|t| matches!(t.kind, Kind::Det { .. } | Kind::Pronoun))
    };
    if cur[c].kind != Kind::Conj {
        return c;
    }
    let last = &cur[c + 1..];
    let both = last.iter().any(|t| t.text == "both" && t.kind == Kind::Filler) && !last.iter().any(bound);
    let mut at = c;
    let mut members = 0;
    while let Some(p) = cur[..at].iter().rposition(bound) {
        let member = &cur[p + 1..at];
        if member.is_empty() || !member.iter().all(np) || !names(member) {
            break;
        }
        members += 1;
        if that(member) {
            return p;
        }
        // ", and the tomato and the carrot go ...": the comma ends the verb's own list; so does a
        // noun already named in it ("slice the tomato and the tomato and the carrot go ...").
        let comma_and = cur[p].kind == Kind::Conj && p > 0 && cur[p - 1].kind == Kind::Punct(',');
        let named_before = member.iter().any(|m| {
            matches!(m.kind, Kind::Noun { .. }) && cur[..p].iter().any(|t| t.kind == m.kind && t.text == m.text)
        });
        if (both && members == 1) || comma_and || named_before {
            return p;
        }
        at = p;
    }
    c
}

/// Splits a sentence into clauses: at "then"/"after", at a conjunction or comma before a verb,
/// at a verb after a clause that has one (its subject, after the last comma or "and", goes
/// with it: "..., and the red cube goes on the purple cube").
fn clauses(toks: &[Tok]) -> Vec<Vec<Tok>> {
    let mut out: Vec<Vec<Tok>> = vec![Vec::new()];
    let is_verb = |t: &Tok| matches!(t.kind, Kind::Action(_) | Kind::Place | Kind::Same);
    for (i, t) in toks.iter().enumerate() {
        let cur = out.last_mut().expect("non-empty");
        let has_content =
            cur.iter().any(|t| !matches!(t.kind, Kind::Then | Kind::Conj | Kind::Punct(_) | Kind::Filler));
        let predicate = cur.iter().any(|t| is_verb(t) || matches!(t.kind, Kind::Relation(_)));
        let next_verb = toks.get(i + 1).is_some_and(is_verb)
            || (toks.get(i + 1).is_some_and(|n| n.kind == Kind::Conj) && toks.get(i + 2).is_some_and(is_verb));
        let only_order =
            cur.iter().all(|t| matches!(t.kind, Kind::Order(_) | Kind::Punct(_) | Kind::Filler | Kind::Then));
        // "should end up stacked on ...": verbs in a row are one predicate.
        let after_verb = cur.iter().rev().find(|t| t.kind != Kind::Filler).is_some_and(|t| t.kind == Kind::Place);
        if t.kind == Kind::Place && after_verb {
            cur.push(t.clone());
        } else if t.kind == Kind::Then && has_content && !only_order {
            out.push(vec![t.clone()]);
        } else if is_verb(t) && has_content && !only_order && predicate {
            let cut = cur
                .iter()
                .rposition(|t| matches!(t.kind, Kind::Conj | Kind::Punct(',')))
                .map(|c| subject_start(cur, c));
            let mut next = match cut {
                Some(c) if !cur[c + 1..].iter().any(|t| is_verb(t) || matches!(t.kind, Kind::Relation(_))) => {
                    cur.split_off(c + 1)
                }
                _ => Vec::new(),
            };
            next.push(t.clone());
            out.push(next);
        } else if (t.kind == Kind::Conj || t.kind == Kind::Punct(',')) && next_verb && has_content && !only_order {
            out.push(Vec::new());
        } else {
            cur.push(t.clone());
        }
    }
    out.into_iter().filter(|c| !c.is_empty()).collect()
}

/// The ordered lists (and towers) read since a heading that speaks of several stacks.
#[derive(Default)]
struct Lists {
    heading: Option<Tok>,
    read: usize,
}

impl Lists {
    /// A heading of several stacks followed by one list: where it splits is not said.
    fn check(&self) -> Result<(), GoalError> {
        match &self.heading {
            Some(t) if self.read == 1 => Err(several_lists(t)),
            _ => Ok(()),
        }
    }
}

fn several_lists(t: &Tok) -> GoalError {
    err(
        GoalErrorKind::Ambiguous,
        Some(t.col),
        Some(&t.text),
        format!(
            "`{}` speaks of more than one stack, and an order reads one list: say each stack with \
             relation words (\"pink on yellow on green\") or end each list with \";\"",
            t.text
        ),
    )
}

/// Parentheses: a list of names right after a phrase that names a group ("all three vegetables
/// (cucumber, carrot, tomato)", "every vegetable here (...)", "every one of them (...)") is its
/// members, read in its place; "(A is the left one)" says again how pegs are lettered (from the
/// left); a tower told in them ("the three disks (pink at the bottom, then blue, then green)")
/// is a sentence of its own after the sentence; anything else is read where it stands. Unmatched parentheses are refused where they stand.
fn parentheses(toks: Vec<Tok>) -> Vec<Tok> {
    let open = |t: &Tok| t.kind == Kind::Punct('(');
    let close = |t: &Tok| t.kind == Kind::Punct(')');
    let ends = |t: &Tok| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'));
    let mut out: Vec<Tok> = Vec::new();
    let mut after: Vec<Tok> = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let t = &toks[i];
        if ends(t) && !after.is_empty() {
            out.push(Tok { text: ";".into(), col: t.col, kind: Kind::Punct(';') });
            out.append(&mut after);
        }
        if close(t) {
            let mut bad = t.clone();
            bad.kind = Kind::Unknown;
            out.push(bad);
            i += 1;
            continue;
        }
        if !open(t) {
            out.push(t.clone());
            i += 1;
            continue;
        }
        let Some(end) = (i + 1..toks.len()).find(|&k| close(&toks[k]) || open(&toks[k]) || ends(&toks[k])) else {
            let mut bad = t.clone();
            bad.kind = Kind::Unknown;
            out.push(bad);
            i += 1;
            continue;
        };
        if !close(&toks[end]) {
            let mut bad = t.clone();
            bad.kind = Kind::Unknown;
            out.push(bad);
            i += 1;
            continue;
        }
        let inner = &toks[i + 1..end];
        let names = !inner.is_empty()
            && inner.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
            && inner
                .iter()
                .all(|t| matches!(t.kind, Kind::Noun { .. } | Kind::Det { .. } | Kind::Conj | Kind::Punct(',')));
        let w: Vec<&str> = inner.iter().map(|t| t.text.as_str()).collect();
        let lettered_left = matches!(w.as_slice(), ["a", "is", "the", "left" | "leftmost" | "first", ..])
            && w[4..].iter().all(|x| matches!(*x, "one" | "peg" | "rod" | "pole"));
        if names {
            // The group before it: from its determiner, count or quantifier on ("every one of
            // them" too). In "every vegetable here (...)", "here" is the scene the names are of.
            let here = out.last().is_some_and(|t| t.kind == Kind::Unknown && t.text == "here");
            let start = out[..out.len() - usize::from(here)]
                .iter()
                .rposition(|t| {
                    !matches!(
                        t.kind,
                        Kind::Noun { .. }
                            | Kind::Det { .. }
                            | Kind::Count(_)
                            | Kind::Collective
                            | Kind::Filler
                            | Kind::Pronoun
                    )
                })
                .map_or(0, |k| k + 1);
            let group = &out[start..out.len() - usize::from(here)];
            // "them (cucumber, carrot)", "every one of them (...)": the names say who they are.
            let they =
                group.last().is_some_and(|t| t.kind == Kind::Pronoun && matches!(t.text.as_str(), "them" | "they"));
            let every = group
                .windows(2)
                .any(|w| w[0].kind == Kind::Det { all: true } && matches!(w[1].kind, Kind::Noun { .. }));
            let is_group = they
                || every
                || group.iter().any(|t| matches!(t.kind, Kind::Noun { plural: true, .. } | Kind::Collective))
                    && group.iter().any(|t| {
                        matches!(t.kind, Kind::Det { all: true } | Kind::Count(_))
                            || matches!(t.kind, Kind::Noun { plural: true, .. })
                    });
            // "all three vegetables (tomato, carrot)": the count must be the list's.
            let count = group.iter().find_map(|t| if let Kind::Count(n) = t.kind { Some(n) } else { None });
            let members = inner.iter().filter(|t| matches!(t.kind, Kind::Noun { .. })).count();
            if is_group && count.is_none_or(|n| n == members) {
                out.truncate(start);
                out.extend(inner.iter().cloned());
                i = end + 1;
                continue;
            }
        } else if lettered_left {
            i = end + 1;
            continue;
        } else if inner.iter().any(|t| matches!(t.kind, Kind::End(_) | Kind::Order(_))) {
            // A tower told aside: read after the sentence, whose goal it must agree with.
            after.extend(inner.iter().cloned());
            i = end + 1;
            continue;
        } else if !inner.is_empty() {
            // "(the cucumber is already sliced)": read where it stands.
            out.extend(inner.iter().cloned());
            i = end + 1;
            continue;
        }
        let mut bad = t.clone();
        bad.kind = Kind::Unknown;
        out.push(bad);
        i += 1;
    }
    if !after.is_empty() {
        let col = after[0].col;
        out.push(Tok { text: ";".into(), col, kind: Kind::Punct(';') });
        out.append(&mut after);
    }
    out
}

/// "On the right peg, put the pink disk, then ...": a place said first, before a comma and a
/// verb whose clause names no place, is that clause's place (moved to its end).
fn fronted_place(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::new();
    let mut i = 0;
    let starts = |out: &[Tok]| {
        out.iter()
            .rev()
            .find(|t| t.kind != Kind::Filler)
            .is_none_or(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')))
    };
    while i < toks.len() {
        let fronted = matches!(toks[i].kind, Kind::Relation(_)) && starts(&out);
        let np_end = (i + 1..toks.len()).find(|&k| {
            !matches!(
                toks[k].kind,
                Kind::Det { .. } | Kind::Ordinal(_) | Kind::Number(_) | Kind::Noun { .. } | Kind::Filler
            )
        });
        let (true, Some(comma)) = (fronted, np_end) else {
            out.push(toks[i].clone());
            i += 1;
            continue;
        };
        let named = toks[i + 1..comma].iter().any(|t| matches!(t.kind, Kind::Noun { .. }));
        let verb = toks.get(comma + 1).is_some_and(|t| t.kind == Kind::Place);
        // The verb's clause, over the commas of its list ("stack pink, blue and green").
        let listed = |k: usize| {
            toks[k].kind == Kind::Punct(',')
                && toks.get(k + 1).is_some_and(|t| {
                    matches!(t.kind, Kind::Det { all: false } | Kind::Noun { .. } | Kind::Size(_) | Kind::Conj)
                })
        };
        let clause_end = (comma + 1..toks.len())
            .find(|&k| matches!(toks[k].kind, Kind::Punct(_) | Kind::Then) && !listed(k))
            .unwrap_or(toks.len());
        let placed = toks[comma + 1..clause_end].iter().any(|t| matches!(t.kind, Kind::Relation(_) | Kind::End(_)));
        if !(toks[comma].kind == Kind::Punct(',') && named && verb && !placed) {
            out.push(toks[i].clone());
            i += 1;
            continue;
        }
        out.extend(toks[comma + 1..clause_end].iter().cloned());
        out.extend(toks[i..comma].iter().cloned());
        i = clause_end;
    }
    out
}

/// "keep the tops of both stacks clear", "leave the top of each tower free": taken out of the
/// tokens; the state is said of the top of every tower the goal builds, and "both" ("the two")
/// says how many there are. `None`: not said.
fn tops_said(g: &GoalGrammar, toks: &mut Vec<Tok>) -> Option<(Option<usize>, usize, usize)> {
    let clear = g.actions.iter().position(|a| a.adjectives.iter().any(|w| w.eq_ignore_ascii_case("clear")))?;
    let at = toks.iter().position(|t| matches!(t.text.as_str(), "top" | "tops"))?;
    let w = |k: usize| toks.get(k).map(|t| t.text.as_str());
    let mut k = at + 1;
    if w(k) != Some("of") {
        return None;
    }
    k += 1;
    let mut count = None;
    while let Some(x) = w(k) {
        match x {
            "both" | "two" => count = Some(2),
            "the" | "each" | "every" | "all" | "our" => {}
            "three" => count = Some(3),
            _ => break,
        }
        k += 1;
    }
    if !w(k).is_some_and(|x| matches!(x, "stack" | "stacks" | "tower" | "towers" | "pile" | "piles")) {
        return None;
    }
    k += 1;
    while toks.get(k).is_some_and(|t| t.kind == Kind::Filler || t.kind == Kind::Place) {
        k += 1;
    }
    // "clear" after "stacks" may have been read as the verb; its place here says the state.
    let said = |t: &Tok| t.kind == Kind::Adjective(clear) || g.actions[clear].adjectives.contains(&t.text);
    if !toks.get(k).is_some_and(said) {
        return None;
    }
    let mut from = at;
    while from > 0 && matches!(toks[from - 1].kind, Kind::Det { .. }) {
        from -= 1;
    }
    if from > 0
        && matches!(toks[from - 1].text.as_str(), "keep" | "keeping" | "leave" | "leaving" | "make" | "with" | "and")
    {
        from -= 1;
    }
    let col = toks[at].col;
    toks.drain(from..=k);
    Some((count, col, clear))
}

/// "Flip the stack over so that pink ends up at the bottom, then put red on blue": the reversal,
/// its purpose and what follows, each a sentence of its own (split at ";").
fn split_reversal(toks: Vec<Tok>) -> Vec<Tok> {
    let mut out: Vec<Tok> = Vec::new();
    let mut i = 0;
    let semi = |col: usize| Tok { text: ";".into(), col, kind: Kind::Punct(';') };
    let ends = |t: &Tok| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'));
    while i < toks.len() {
        let start = i;
        let end = toks[i..].iter().position(ends).map_or(toks.len(), |p| i + p);
        let sentence = &toks[start..end];
        // Where the reversal ends: at its purpose, or at "then" or "and" before a verb ("turn
        // the stack upside down and add the red block on top").
        // "add" puts too ("... and add the red block on top of the blue one").
        let then_verb = |k: usize| {
            matches!(sentence[k].kind, Kind::Then | Kind::Conj)
                && sentence[k + 1..]
                    .iter()
                    .find(|t| t.kind != Kind::Filler)
                    .is_some_and(|t| matches!(t.kind, Kind::Place | Kind::Action(_)) || t.text == "add")
        };
        let purpose = (0..sentence.len()).find(|&k| PURPOSE.contains(&sentence[k].text.as_str()) || then_verb(k));
        match purpose.filter(|&p| reverse::asks(&sentence[..p]).is_some()) {
            Some(p) => {
                out.extend(sentence[..p].iter().filter(|t| t.kind != Kind::Punct(',')).cloned());
                out.push(semi(sentence[p].col));
                // "..., then put the red block on the blue one": a goal after the purpose.
                let rest = &sentence[p..];
                let next = (1..rest.len()).find(|&k| {
                    rest[k].kind == Kind::Then
                        && !PURPOSE.contains(&rest[k].text.as_str())
                        && rest[k + 1..]
                            .iter()
                            .find(|t| t.kind != Kind::Filler)
                            .is_some_and(|t| matches!(t.kind, Kind::Place | Kind::Action(_)))
                });
                match next {
                    Some(k) => {
                        let mut head: Vec<Tok> = rest[..k].to_vec();
                        while head.last().is_some_and(|t| matches!(t.kind, Kind::Punct(',') | Kind::Conj)) {
                            head.pop();
                        }
                        out.extend(head);
                        out.push(semi(rest[k].col));
                        out.extend(rest[k..].iter().cloned());
                    }
                    None => out.extend(rest.iter().cloned()),
                }
            }
            None => out.extend(sentence.iter().cloned()),
        }
        if end < toks.len() {
            out.push(toks[end].clone());
        }
        i = end + 1;
    }
    out
}

/// Words that begin a purpose clause ("so that pink is on red").
const PURPOSE: &[&str] = &["so", "so that", "such that", "make sure", "making sure", "ensure", "ensuring", "until"];

/// What a clause that names only objects repeats of the clause before it.
enum Frame {
    None,
    Action(usize, Tok),
    /// A placement's relation and place: only where that relation neither chains nor stacks,
    /// since "stack orange on green, then yellow" may mean yellow on orange.
    Place(Vec<El>),
}

impl Frame {
    fn of(g: &GoalGrammar, verb: Option<&Tok>, els: &[El]) -> Frame {
        let rels: Vec<&El> = els.iter().filter(|e| matches!(e, El::Rel(..))).collect();
        match (verb, rels.as_slice()) {
            (Some(v), []) => match v.kind {
                Kind::Action(a) => Frame::Action(a, v.clone()),
                _ => Frame::None,
            },
            (None, [El::Rel(rs, ..)])
                if rs
                    .iter()
                    .all(|&i| !g.relations[i].chain && g.relations[i].stack.is_none() && !g.relations[i].reverse) =>
            {
                let at = els.iter().position(|e| matches!(e, El::Rel(..))).expect("has a relation");
                let tail = els[at..].to_vec();
                if matches!(tail.as_slice(), [El::Rel(..), El::Np(_)]) {
                    Frame::Place(tail)
                } else {
                    Frame::None
                }
            }
            _ => Frame::None,
        }
    }
}

/// Reads a goal from the instruction, over the scene's things.
pub fn estimate(grammar: Option<&GoalGrammar>, things: &[Thing], instruction: &str) -> Result<PatternGoal, GoalError> {
    let Some(g) = grammar else {
        return Err(err(GoalErrorKind::NoGrammar, None, None, "the knowledge file has no [goal] section".into()));
    };
    let vocab = Vocab::new(g, things);
    let toks = pipeline::read_arrows(&vocab, things, instruction, vocab.tokens(instruction));
    let toks = links::spell_links(
        g,
        dish::drop_dish(group_where::drop_where(topic::topics(there::kept_there(tops::tops_as_blocks(
            both_after::both_after(toks),
        ))))),
    );
    let toks = then_list::drop_list_thens(g, toks);
    let toks = not_yet::drop_not_yet(relative::said_now(floated::pass_floated(toks)));
    let toks = has::has_as_holds(g, &vocab, things, toks);
    let toks = place_verbs::rewrite(&vocab, things, rule_aside::rules_out(&vocab, toks));
    let mut toks = pegs::rewrite(&vocab, things, idioms::nothing_on(&vocab, has_nothing::has_nothing(toks)));
    toks = as_is::drop_as_is(keep::keep_placed(g, &vocab, apposed::drop_restated(&vocab, things, toks)));
    toks = between::in_between(swap::swaps(present::mark_present(lowest::is_lowest(toks))));
    toks = heading_ends::ends_with_list(move_rules::drop_move_rules(&vocab, no_matter::drop_free(toks)));
    toks = order_from::move_first_members(asides::move_asides(first_last::bottom_first(
        g,
        paren_order::ends_in_place(paren_order::move_orders(toks)),
    )));
    if g.relations.iter().any(|r| r.chain) {
        toks = lists::split_towers(toks);
    } else {
        toks = headings::split_headings(g, &vocab, things, chains::split_chains(g, chains::place_after_link(g, toks)));
    }
    let stacks = g.relations.iter().any(|r| r.stack == Some(StackOrder::WidestFirst));
    // "stack the blocks so that pink is on red": where nothing stacks by size, the purpose
    // clause is no rule but the goal itself; where disks stack, it is the goal when a place word
    // comes before any size ("move the disks so that they are all on the last peg, ...").
    for i in 0..toks.len() {
        if toks[i].kind != Kind::Constraint || !PURPOSE.contains(&toks[i].text.as_str()) {
            continue;
        }
        // Up to the next comma: a place and no size ("so that each disk sits on a bigger one"
        // stays a rule).
        let part: Vec<&Tok> = toks[i + 1..].iter().take_while(|t| !matches!(t.kind, Kind::Punct(_))).collect();
        let sized = |t: &&Tok| {
            !matches!(t.kind, Kind::Size(_)) && (BIG.contains(&t.text.as_str()) || SMALL.contains(&t.text.as_str()))
        };
        // "so that the pink one is at the bottom, ...": a tower's end said first places too.
        let placed_first =
            part.iter().any(|t| matches!(t.kind, Kind::Relation(_) | Kind::End(_))) && !part.iter().any(sized);
        // "so it reads, top to bottom: ...", "so it goes pink, blue, green from the bottom up":
        // an order told in the purpose, and no size word in the rest of its sentence, is the
        // tower the goal asks for; a heading split off after its lead-in ("so it reads, ; top to
        // bottom: ...") is its order.
        let said = |t: &&Tok| !matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'));
        let mut rest: Vec<&Tok> = toks[i + 1..].iter().take_while(said).collect();
        let lead_in = rest.len();
        let empty =
            rest.iter().all(|t| matches!(t.kind, Kind::Pronoun | Kind::Filler | Kind::Place | Kind::Punct(',')))
                && toks.get(i + 1 + lead_in).is_some_and(|t| t.kind == Kind::Punct(';'));
        if empty {
            rest = toks[i + 2 + lead_in..].iter().take_while(said).collect();
        }
        let ordered = rest.iter().any(|t| matches!(t.kind, Kind::Order(_))) && !rest.iter().any(sized);
        if empty && ordered {
            // Only its lead-in ("so it reads,"): nothing to read.
            for t in &mut toks[i..=i + lead_in] {
                t.kind = Kind::Filler;
            }
            continue;
        }
        if !stacks || placed_first || ordered {
            toks[i].kind = Kind::Then;
        }
    }
    let mut reader = Reader {
        g,
        r: Resolver {
            things,
            bags: &vocab.bags,
            last: Vec::new(),
            mentioned: Vec::new(),
            acted: Vec::new(),
            warnings: Vec::new(),
        },
        out: PatternGoal::default(),
        clause: 0,
        placed: Vec::new(),
        checks: Vec::new(),
        same_order: None,
        sentence: 0,
        ops: Vec::new(),
        reversed: None,
        checking: false,
        check_failed: None,
        moved_stack: false,
        said_now: false,
    };
    let mut lists = Lists::default();
    let mut locatives = Vec::new();
    // The last clause's verb and place, for a clause that leaves them out ("cut the carrot,
    // then the cucumber"; "put the carrot in the bowl, then the tomato").
    let mut frame = Frame::None;
    // The relation and place of the last plain placement, for "add it".
    let mut last_place: Option<Vec<El>> = None;
    toks = inversion::turn_round(fronted_place(parentheses(toks)));
    let tops = tops_said(g, &mut toks);
    let toks = split_reversal(toks);
    let sentences: Vec<&[Tok]> = toks.split(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?'))).collect();
    let mut reversed_at: Option<usize> = None;
    let last_sentence = sentences.iter().rposition(|s| !s.is_empty()).unwrap_or(0);
    // What ends each sentence: a heading's order carries over ";" ("two stacks, bottom up: A,
    // then B; C, then D"), never over ".".
    let enders: Vec<char> = toks
        .iter()
        .filter_map(|t| if let Kind::Punct(c @ ('.' | ';' | '!' | '?')) = t.kind { Some(c) } else { None })
        .collect();
    let mut carried: Option<words::Order> = None;
    let several = |toks: &[Tok]| toks.iter().find(|t| SEVERAL.contains(&t.text.to_ascii_lowercase().as_str())).cloned();
    for (si, sentence) in sentences.iter().copied().enumerate() {
        reader.sentence = si;
        if si > 0 && restated::names_again(&mut reader, sentence)? {
            continue;
        }
        // "reverse the stack", and what the purpose after it says, checked against it.
        if let Some(v) = reverse::asks(sentence) {
            reader.reverse_stack(v, &reverse::members(sentence))?;
            reversed_at = Some(si);
            continue;
        }
        let purpose_first = sentence.first().is_some_and(|t| PURPOSE.contains(&t.text.as_str()));
        let checking = reversed_at == Some(si.wrapping_sub(1)) && purpose_first;
        if !checking {
            reader.end_check()?;
        }
        reader.checking = checking;
        // A header before ':' ("Create two stacks of blocks:") only contributes an order.
        let (header, body) = match sentence.iter().position(|t| t.kind == Kind::Punct(':')) {
            Some(c) => (&sentence[..c], &sentence[c + 1..]),
            None => (&sentence[..0], sentence),
        };
        let mut order = header.iter().find_map(|t| if let Kind::Order(o) = t.kind { Some(o) } else { None });
        if header.is_empty() && !body.iter().any(|t| matches!(t.kind, Kind::Order(_))) {
            order = order.or(carried);
        }
        carried = match (enders.get(si), several(header)) {
            (Some(';'), Some(_)) => order,
            (Some(';'), None) if header.is_empty() => carried,
            _ => None,
        };
        for t in header.iter().filter(|t| t.kind == Kind::Unknown) {
            reader.r.warnings.push(format!("word `{}` at column {} in a heading is ignored", t.text, t.col));
        }
        // "Tomato: sliced, in the bowl", "carrot: slice it", "First the cucumber: ...": a
        // heading that only names objects (after a word of which step it is) is what the body
        // speaks of.
        let step = header.iter().take_while(|t| t.kind == Kind::Then).count();
        let topic = !header.is_empty()
            && header.iter().any(|t| matches!(t.kind, Kind::Noun { .. }))
            && header[step..].iter().all(|t| {
                matches!(t.kind, Kind::Noun { .. } | Kind::Det { .. } | Kind::Conj | Kind::Punct(',') | Kind::Filler)
            });
        if topic {
            reader.introduce(&elements(&header[step..])?)?;
        } else if let Some(k) =
            (0..header.len().saturating_sub(1)).find(|&k| match (&header[k].kind, &header[k + 1].kind) {
                (Kind::Count(n), Kind::Noun { word, plural: true }) => {
                    vocab.kinds.contains(word) && reader.r.candidates(std::slice::from_ref(word), word).len() == *n
                }
                _ => false,
            })
        {
            // "Tower of Hanoi with ten disks: finish with all of them on ...": a count of a kind
            // in a heading that is all of that kind in the scene names them for a pronoun after
            // it; another count ("two stacks of three blocks") is each stack's, and names none.
            reader.introduce(&elements(&header[k..k + 2])?)?;
        }
        // A heading is read for its order only: one that says where things go ("another of red
        // over purple, with both tops uncovered: ...") would be dropped, and is refused.
        // A heading that only says again what the body says of the objects it names ("Lift the
        // whole stack onto the orange block, keeping its order: ..., red on orange") is kept.
        let noun_in =
            |w: &str, toks: &[Tok]| toks.iter().any(|t| matches!(&t.kind, Kind::Noun { word, .. } if word == w));
        let restated = header.iter().any(|t| matches!(&t.kind, Kind::Noun { word, .. } if !vocab.kinds.contains(word)))
            && header.iter().all(|t| match &t.kind {
                Kind::Noun { word, .. } => vocab.kinds.contains(word) || noun_in(word, body),
                Kind::Adjective(_) | Kind::End(_) | Kind::Ordinal(_) | Kind::Number(_) => false,
                Kind::Unknown => !words::NEGATION.contains(&t.text.as_str()),
                _ => true,
            });
        let placing = header.iter().find(|t| matches!(t.kind, Kind::Relation(_) | Kind::End(_) | Kind::Adjective(_)));
        if let Some(t) = placing.filter(|_| !restated) {
            return Err(err(
                GoalErrorKind::Incomplete,
                Some(t.col),
                Some(&t.text),
                format!(
                    "`{}` in the heading before \":\" says what the goal is, and a heading is read only for its order",
                    t.text
                ),
            ));
        }
        let (body, constraint) = split_rule(g, body, stacks);
        // An order or a tower's ends read one list. "one ..., the other ..." in the same
        // sentence are several lists that no relation word splits; a heading "two stacks:" needs
        // as many lists after it ("two stacks: A, B; C, D").
        if let Some(t) = several(header) {
            lists.check()?;
            lists = Lists { heading: Some(t), read: 0 };
        }
        let in_body = several(body);
        let one_list = |lists: &mut Lists| -> Result<(), GoalError> {
            if let Some(t) = &in_body {
                return Err(several_lists(t));
            }
            lists.read += 1;
            Ok(())
        };
        if body.iter().any(|t| matches!(t.kind, Kind::End(_))) {
            one_list(&mut lists)?;
            // "green at the bottom, then yellow, with pink on top": one tower, its ends named.
            reader.tower(&elements(body)?, order, tower::adjacent(sentence))?;
            if !constraint.is_empty() {
                reader.constraint(constraint)?;
            }
            continue;
        }
        // "bottom up: green, then yellow, and finally pink", "a stack starting with green, then
        // orange": in a list told in order, with no verb of its own that acts or relation, "then"
        // only joins its members.
        let listed: Vec<Tok>;
        let mut body = body;
        let ordered = order.is_some() || body.iter().any(|t| matches!(t.kind, Kind::Order(_)));
        if ordered && !body.iter().any(|t| matches!(t.kind, Kind::Relation(_) | Kind::Action(_) | Kind::End(_))) {
            listed = body
                .iter()
                .map(|t| {
                    let mut t = t.clone();
                    let joins =
                        matches!(t.text.as_str(), "then" | "next" | "finally" | "lastly" | "and then" | "after that");
                    if t.kind == Kind::Then && joins {
                        t.kind = Kind::Conj;
                    }
                    t
                })
                .collect();
            body = &listed;
        }
        let cls = clauses(body);
        for (ci, clause) in cls.iter().enumerate() {
            let clause = clause.clone();
            reader.clause += 1;
            reader.said_now = clause.iter().any(|t| t.kind == Kind::Already)
                && !clause.iter().any(|t| matches!(t.kind, Kind::Action(_) | Kind::Place));
            let purpose_next = cls
                .get(ci + 1)
                .and_then(|c| c.first())
                .is_some_and(|t| t.kind == Kind::Then && PURPOSE.contains(&t.text.as_str()));
            // "put it in there as well": the place of the last placement.
            let there = (1..clause.len()).find(|&k| {
                clause[k].text == "there"
                    && clause[k].kind == Kind::Unknown
                    && matches!(clause[k - 1].kind, Kind::Relation(_))
                    && clause[k + 1..].iter().all(|t| matches!(t.kind, Kind::Filler | Kind::Punct(_)))
            });
            let els = match (there, last_place.as_ref()) {
                (Some(k), Some(tail)) => {
                    let mut c = clause.clone();
                    c.remove(k);
                    let mut els = elements(&c)?;
                    let at = els.iter().rposition(|e| matches!(e, El::Rel(..))).expect("the word before `there`");
                    els.insert(at + 1, tail[1].clone());
                    els
                }
                _ => elements(&clause)?,
            };
            // "the disks on the left peg go onto the right peg": the objects and where they are
            // now, their verb and place in the next clause.
            let is_static = |e: &El| matches!(e, El::Rel(_, w, _) if locative::STATIC.contains(&w.as_str()));
            let verb_next = cls.get(ci + 1).is_some_and(|c| {
                c.iter()
                    .find(|t| !matches!(t.kind, Kind::Filler | Kind::Conj | Kind::Punct(_)))
                    .is_some_and(|t| t.kind == Kind::Place)
            });
            let verbless = !clause.iter().any(|t| matches!(t.kind, Kind::Action(_) | Kind::Place | Kind::Same));
            // "take the tower on the left and move it ...": what is picked up, and where it is.
            let picks = clause.iter().any(|t| {
                t.kind == Kind::Place
                    && std::iter::once(t.text.clone())
                        .chain(words::verb_forms(&t.text))
                        .any(|w| matches!(w.as_str(), "take" | "grab" | "pick" | "fetch"))
            });
            let picked = picks
                && !clause.iter().any(|t| matches!(t.kind, Kind::Action(_)))
                && clause.iter().filter(|t| t.kind == Kind::Place).count() == 1
                && cls.get(ci + 1).is_some_and(|c| c.iter().any(|t| matches!(t.kind, Kind::Place | Kind::Action(_))));
            // "the disks on the left peg should all end up ...": a quantifier floated after them.
            let floated = |q: &El| matches!(q, El::Np(q) if q.all && q.nouns.is_empty() && !q.pronoun && !q.collective);
            let described = match els.as_slice() {
                [El::Np(s), rel, El::Np(p)] => Some((s, rel, p)),
                [El::Np(s), rel, El::Np(p), q] if floated(q) => Some((s, rel, p)),
                _ => None,
            };
            if let Some((s, rel, p)) = described {
                // The subject begins the clause ("I want all the disks on the peg, stacked"
                // says where they go), and its verb follows with no comma or "and" between.
                let subject_first = clause.iter().take_while(|t| t.col < s.col).all(|t| {
                    matches!(t.kind, Kind::Then | Kind::Conj | Kind::Punct(_))
                        || matches!(t.text.as_str(), "please" | "now" | "so" | "okay" | "ok")
                });
                let next_col = cls.get(ci + 1).and_then(|c| c.first()).map_or(0, |t| t.col);
                let last_col = clause.last().map_or(0, |t| t.col);
                let joined = !body
                    .iter()
                    .any(|t| t.col > last_col && t.col < next_col && matches!(t.kind, Kind::Punct(_) | Kind::Conj));
                let moved = (verbless && verb_next && subject_first && joined && (s.is_group() || s.all)) || picked;
                if moved && is_static(rel) && !s.pronoun {
                    reader.where_now(s, rel, p, None)?;
                    frame = Frame::None;
                    continue;
                }
            }
            // "move everything on the middle peg to the last one".
            let mut els = els;
            let rel_at: Vec<usize> = (0..els.len()).filter(|&k| matches!(els[k], El::Rel(..))).collect();
            if let ([a, b], true) = (rel_at.as_slice(), clause.iter().any(|t| t.kind == Kind::Place)) {
                let (a, b) = (*a, *b);
                let shape = a >= 1 && b == a + 2 && els.len() == b + 2;
                if let (true, Some(El::Np(s)), Some(El::Np(p)), Some(El::Np(to))) =
                    (shape, els.get(a - 1), els.get(a + 1), els.get(b + 1))
                {
                    if is_static(&els[a]) && (s.is_group() || s.all) && !s.pronoun {
                        let (s, rel, p, to) = (s.clone(), els[a].clone(), p.clone(), to.clone());
                        reader.where_now(&s, &rel, &p, Some(&to))?;
                        let pronoun =
                            phrases::Np { pronoun: true, col: s.col, text: s.text.clone(), ..Default::default() };
                        els.splice(a - 1..=a + 1, [El::Np(pronoun)]);
                    }
                }
            }
            // "move the entire tower onto the orange block": where blocks chain, the scene's stack.
            let chain_on = |e: &El| matches!(e, El::Rel(rs, w, _) if words::ON.contains(&w.as_str()) && rs.iter().any(|&i| g.relations[i].chain));
            if let (Some(v), [El::Np(s), rel, El::Np(p)]) =
                (clause.iter().find(|t| t.kind == Kind::Place), els.as_slice())
            {
                let whole = s.collective && s.nouns.is_empty() && !s.pronoun && s.det;
                // "put the stack on the table" is no stack moved onto a block.
                let surface = p
                    .nouns
                    .last()
                    .is_some_and(|w| g.surfaces.iter().any(|f| f.words.iter().any(|x| x.eq_ignore_ascii_case(w))));
                let whole = whole && !surface;
                if whole && chain_on(rel) && g.relations.iter().any(|r| r.chain) {
                    reader.move_stack(p, v)?;
                    frame = Frame::None;
                    continue;
                }
            }
            if let Some(t) = clause.iter().find(|t| t.kind == Kind::Same) {
                // Said in this sentence after what it repeats, or at the start of the next.
                let here =
                    cls[..ci].iter().flatten().any(|t| !matches!(t.kind, Kind::Punct(_) | Kind::Filler | Kind::Conj))
                        || clause
                            .iter()
                            .take_while(|c| c.kind != Kind::Same)
                            .any(|c| matches!(c.kind, Kind::Noun { .. } | Kind::Action(_) | Kind::Relation(_)));
                reader.same(&els, here, t.col)?;
                frame = Frame::None;
                continue;
            }
            if let Some(o) = els.iter().find_map(|e| if let El::Order(o) = e { Some(*o) } else { None }) {
                order = Some(o);
            }
            let has_np = els.iter().any(|e| matches!(e, El::Np(_)));
            let has_rel = els.iter().any(|e| matches!(e, El::Rel(..)));
            let verb = clause.iter().find(|t| matches!(t.kind, Kind::Action(_)));
            if !has_np && !has_rel {
                // "get the carrot cut into pieces": an action whose object was named before.
                if let Some(v) = verb.filter(|_| !reader.r.last.is_empty()) {
                    let Kind::Action(a) = v.kind else { unreachable!("matched an action") };
                    let last = El::Np(phrases::Np { pronoun: true, ..Default::default() });
                    reader.action(a, &[last], v)?;
                    frame = Frame::Action(a, v.clone());
                }
                continue;
            }
            let place_verb = clause.iter().find(|t| t.kind == Kind::Place);
            // "leaving the knife on the counter", "green stays on the table": where a thing is
            // now, or where it must end up; not guessed.
            let keeps = |t: &&Tok| {
                t.kind == Kind::Place
                    && std::iter::once(t.text.clone())
                        .chain(words::verb_forms(&t.text))
                        .any(|w| matches!(w.as_str(), "leave" | "stay" | "remain"))
            };
            // "with yellow and red left clear": a state kept, said by its adjective.
            let keeps_state = |t: &&Tok| {
                let at = clause.iter().position(|c| std::ptr::eq(c, *t)).unwrap_or(0);
                clause[at + 1..]
                    .iter()
                    .find(|c| c.kind != Kind::Filler)
                    .is_some_and(|c| matches!(c.kind, Kind::Adjective(_)))
            };
            // "leave purple on red", "yellow stays on pink": where the relation builds towers
            // (it chains or stacks), a tower told is the whole of what ends up, and what stays in
            // it is in the goal whether or not it is so now; read as "put". Elsewhere ("leave the
            // knife on the counter") it is refused.
            let towers = els
                .iter()
                .filter_map(|e| if let El::Rel(rs, ..) = e { Some(rs) } else { None })
                .all(|rs| rs.iter().all(|&i| g.relations[i].chain || g.relations[i].stack.is_some()));
            // "Make carrot slices and leave them in the bowl": "leave" with only a pronoun for
            // what was just made or cut (an action verb or its result, "slices", in the clause
            // before, in this sentence)
            // puts it there, since it was not there to stay.
            let made = ci > 0
                && cls[ci - 1].iter().any(|t| matches!(t.kind, Kind::Action(_) | Kind::Result(_)))
                && !cls[ci - 1].iter().any(|t| matches!(t.kind, Kind::Punct('.' | ';' | '!' | '?')))
                && els
                    .iter()
                    .take_while(|e| !matches!(e, El::Rel(..)))
                    .all(|e| matches!(e, El::Np(n) if n.pronoun && n.nouns.is_empty()) || matches!(e, El::Conj))
                && clause.iter().any(|t| t.kind == Kind::Place && matches!(t.text.as_str(), "leave" | "leaves"));
            if let Some(t) = clause.iter().find(|t| keeps(t) && !keeps_state(t)).filter(|_| has_rel && !towers && !made)
            {
                return Err(err(
                    GoalErrorKind::Ambiguous,
                    Some(t.col),
                    Some(&t.text),
                    format!("`{}` may say where a thing already is or where it should end up: say \"put\"", t.text),
                ));
            }
            let only_nps = els.iter().all(|e| matches!(e, El::Np(n) if n.post.is_empty()) || matches!(e, El::Conj));
            if verb.is_none() && !has_rel && order.is_none() && only_nps {
                if let Some(p) = place_verb {
                    let picks = std::iter::once(p.text.clone()).chain(words::verb_forms(&p.text));
                    let nps = els.iter().filter_map(|e| if let El::Np(n) = e { Some(n) } else { None });
                    let picks: Vec<String> = picks.collect();
                    // "put the tomato in the bowl, then slice the cucumber and add it": "add"
                    // puts it where the last placement put things.
                    let adds = picks.iter().any(|w| w == "add");
                    if let (true, Some(tail)) = (adds, last_place.as_ref()) {
                        let mut with_place = els.clone();
                        with_place.extend(tail.iter().cloned());
                        reader.relation(&with_place, None)?;
                        frame = Frame::None;
                        continue;
                    }
                    // "make carrot slices": the action, said by what it makes.
                    let makes = picks.iter().any(|w| matches!(w.as_str(), "make" | "prepare" | "produce" | "create"));
                    let made = |n: &phrases::Np| {
                        !n.pronoun
                            && !n.nouns.is_empty()
                            && n.adjectives.iter().any(|(a, w, already)| {
                                !already
                                    && g.actions[*a].results.iter().any(|r| {
                                        r.eq_ignore_ascii_case(w)
                                            || words::singulars(w).iter().any(|s| r.eq_ignore_ascii_case(s))
                                    })
                            })
                    };
                    if makes && nps.clone().all(made) {
                        reader.state(&els)?;
                        frame = Frame::None;
                        continue;
                    }
                    if picks.iter().any(|w| PICK_VERBS.contains(&w.as_str())) {
                        // "take the tomato, cut it, ...": names the objects, no goal. A tool
                        // used ("slice the cucumber using the knife and put it ...") is no
                        // antecedent: "it" stays the cucumber.
                        let before = reader.r.last.clone();
                        reader.introduce(&els)?;
                        if picks.iter().any(|w| w == "use") {
                            reader.r.last = before;
                        }
                        continue;
                    }
                    let names_stack = clause.iter().any(|t| words::COLLECTIVE.contains(&t.text.as_str()));
                    let names_stacks =
                        clause.iter().any(|t| matches!(t.text.as_str(), "towers" | "stacks" | "piles" | "columns"));
                    let heading = |n: &phrases::Np| {
                        // "Create two towers of blocks. In the first, ...": a sentence of its own.
                        (n.is_group() && !n.pronoun && names_stack && (cls.len() > 1 || si < last_sentence))
                            || (purpose_next && n.is_group() && !n.pronoun)
                            // "rebuild it as two towers. Tower one: ...": the stacks the sentences
                            // after it list.
                            || (n.pronoun && !n.both && names_stacks && si < last_sentence)
                            // "arrange them so they go ...": what the purpose then names.
                            || (purpose_next && n.pronoun && !n.both && reader.r.last.is_empty())
                    };
                    if nps.clone().all(heading) {
                        // "rebuild the stack", "stack the blocks so that ...": a heading, which
                        // names the objects for a pronoun after it ("until they are all on ...").
                        if purpose_next && !nps.clone().any(|n| n.pronoun) {
                            reader.introduce(&els)?;
                        }
                        continue;
                    }
                }
                // "then the cucumber": the last clause's verb or place again.
                let new_objects = els.iter().all(|e| !matches!(e, El::Np(n) if n.pronoun));
                if place_verb.is_none() && new_objects && clause.first().is_some_and(|t| t.kind == Kind::Then) {
                    // "cut the carrot, then the tomato, and put them ...": one group with the
                    // clause before, for what follows.
                    let before = reader.r.last.clone();
                    let done = match &frame {
                        Frame::Action(a, v) => {
                            reader.action(*a, &els, v)?;
                            true
                        }
                        Frame::Place(tail) => {
                            let mut with_place = els.clone();
                            with_place.extend(tail.iter().cloned());
                            reader.relation(&with_place, None)?;
                            true
                        }
                        Frame::None => false,
                    };
                    if done {
                        let added = std::mem::replace(&mut reader.r.last, before);
                        for i in added {
                            if !reader.r.last.contains(&i) {
                                reader.r.last.push(i);
                            }
                        }
                        continue;
                    }
                }
            }
            frame = Frame::of(g, verb, &els);
            if let Frame::Place(tail) = &frame {
                last_place = Some(tail.clone());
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
                    // The verb before its objects: "slice every vegetable on the counter"; after
                    // them the place is said of them ("the carrot should be sliced and in the bowl").
                    let verb_first = els
                        .iter()
                        .find_map(|e| if let El::Np(n) = e { Some(n.col) } else { None })
                        .is_some_and(|c| v.col < c);
                    match &els[at] {
                        // "slice every vegetable on the counter": where they are, not where they go.
                        El::Rel(_, word, _) if verb_first && locative::STATIC.contains(&word.as_str()) => {
                            reader.locative(&els[at..], &mut locatives)?
                        }
                        _ => reader.relation(&els, o)?,
                    }
                }
                (None, true, o) => reader.relation(&els, o)?,
                (None, false, Some(o)) => {
                    one_list(&mut lists)?;
                    two_lists::one_list(&clause)?;
                    reader.ordered(&els, o)?
                }
                (None, false, None) if els.iter().any(|e| matches!(e, El::Np(n) if !n.post.is_empty())) => {
                    reader.state(&els)?
                }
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
            reader.constraint(constraint)?;
        }
    }
    lists.check()?;
    reader.end_check()?;
    if let Some((count, col, clear)) = tops {
        reader.tops_clear(count, col, clear)?;
    }
    reader.settle_locatives(&locatives)?;
    reader.widest_first_holds()?;
    reader.one_place_each()?;
    reader.check_orders()?;
    reader.states_said()?;
    reader.clear_tops_free()?;
    if reader.out.atoms.is_empty() {
        return Err(err(GoalErrorKind::NoGoal, None, None, format!("no goal in `{}`", instruction.trim())));
    }
    if let Some(top) = &g.stack_top {
        reader.stack_tops(top)?;
    }
    reader.out.warnings = std::mem::take(&mut reader.r.warnings);
    Ok(reader.out)
}
