//! The knowledge file's `[goal]` section: the domain's words for the instruction grammar, as
//! data. The grammar that reads an instruction with them, the same for every domain, is
//! [`crate::estimate::pattern_goal`].
//!
//! ```toml
//! [goal.synonyms]              # word = other words for it, e.g. a head noun or a colour
//! block = ["cube", "brick"]
//!
//! [goal.looks]                 # object = words for how it looks, e.g. its colour:
//! tomato = ["red"]             # "the red tomato" is the tomato ("the red one" too)
//!
//! [goal.place_verbs]           # a place used as a verb = the relation word it stands for:
//! bowl = "in"                  # "bowl it" is "put it in the bowl"
//!
//! [[goal.action]]              # a verb that changes its objects: "slice the carrot"
//! words = ["slice", "cut"]     # also read as gerunds ("after slicing it")
//! adjectives = ["sliced"]      # "put the sliced carrot in the bowl": it must be sliced too
//! results = ["slices"]         # what it makes: "the carrot slices" = the sliced carrot,
//!                              # "the slices" = what was just sliced, "into slices" says nothing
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
//! reverse = false              # true: the place is named first, "the bowl contains X"
//!
//! [[goal.surface]]             # a place that is no object: "on the table"
//! words = ["table", "floor"]
//! class = "block"
//! emit = "(ontable ?x)"
//!
//! [goal.stack_top]             # optional: what "a stack: X over Y" says of its top X
//! stacked = "(on ?x ?y)"       # a goal atom that puts ?x on ?y
//! emit = "(clear ?x)"          # for each ?x of those that is no such atom's ?y
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GoalGrammar {
    #[serde(default)]
    pub synonyms: BTreeMap<String, Vec<String>>,
    /// An object's name or class → words for how it looks (its colour): they name it as its
    /// detector phrase's words do.
    #[serde(default)]
    pub looks: BTreeMap<String, Vec<String>>,
    /// A place's name used as a verb → the relation word it stands for: "bowl it" is "put it in
    /// the bowl". English makes such verbs of some nouns only, so they are listed.
    #[serde(default)]
    pub place_verbs: BTreeMap<String, String>,
    #[serde(default, rename = "action")]
    pub actions: Vec<ActionWords>,
    #[serde(default, rename = "relation")]
    pub relations: Vec<RelationWords>,
    #[serde(default, rename = "surface")]
    pub surfaces: Vec<SurfaceWords>,
    /// What the top of each described stack gets; none by default.
    #[serde(default)]
    pub stack_top: Option<StackTop>,
}

/// The top of a described stack: every `?x` of a goal atom shaped like `stacked` that is the
/// `?y` of none gets `emit` ("yellow over green over pink": yellow is the top, and clear).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StackTop {
    pub stacked: String,
    pub emit: String,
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
    /// Nouns for what the action makes ("slices", "pieces").
    #[serde(default)]
    pub results: Vec<String>,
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
    /// The words name the place before the objects: "the bowl should contain the carrot".
    #[serde(default)]
    pub reverse: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StackOrder {
    /// The widest box at the bottom (towers of hanoi).
    WidestFirst,
}
