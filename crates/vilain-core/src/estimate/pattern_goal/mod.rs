//! The goal estimator without an LLM: a small English grammar over the domain's own words. The
//! knowledge file's `[goal]` section gives the words ([`crate::knowledge::goal_words`], where the
//! schema is); the grammar (clauses, lists, "both", pronouns, ordinals, "from bottom to top",
//! chains, constraint clauses) is the same for every domain.
//!
//! Clauses split at "then", "after", a second verb, ";" and "."; "the carrot in the bowl and the
//! tomato on the board" is two placements; "from the first peg" names a source and is no goal;
//! a heading before ":" only contributes an order ("from bottom to top").
//!
//! Objects are named by the words of their detector phrase, their PDDL name, their classes and
//! the synonyms: "the pink one", "pink", "the rightmost peg", "peg 3", "all disks", "the tower".
//! A word the grammar does not know is an error, never skipped: a goal is either read whole or
//! not at all, and the error says which word and points to the LLM options.

mod phrases;
mod reader;
mod words;

use super::geometric_init::Evidence;
use super::vocabulary::Thing;
pub use crate::knowledge::goal_words::{ActionWords, GoalGrammar, RelationWords, StackOrder, StackTop, SurfaceWords};
use phrases::{elements, err, El, Resolver};
use reader::Reader;
use serde::Serialize;
use words::{Kind, Tok, Vocab};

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
    if let Some(top) = &g.stack_top {
        reader.stack_tops(top)?;
    }
    reader.out.warnings = std::mem::take(&mut reader.r.warnings);
    Ok(reader.out)
}
