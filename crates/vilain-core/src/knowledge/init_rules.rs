//! The knowledge file's `[init]` section: the rules of the geometric initial-state estimator,
//! as data. What they mean, and the engine that applies them over the scene's boxes, is
//! [`crate::estimate::geometric_init`]; the relations `when` may name are
//! [`crate::estimate::spatial`]'s.
//!
//! ```toml
//! [init.tolerance]              # optional, fractions of box sizes (Tolerances)
//! touch = 0.35
//!
//! [[init.rule]]                 # one atom per binding of `vars` that satisfies `when`
//! vars = { a = "disk", b = "disk" }      # variable = class (`disk|peg` for either)
//! when = "on(a, b)"             # relations joined by `and`, each maybe `not`; `_` = some box
//! emit = "(on ?a ?b)"
//!
//! [[init.rule]]                 # a closed-world default: unless an atom emitted by an
//! vars = { a = "block" }        # earlier rule matches (`_` = anything)
//! unless = ["(on _ ?a)"]
//! emit = "(clear ?a)"
//!
//! [[init.rule]]
//! vars = { a = "object", b = "location" }
//! when = "in(a, b)"
//! one = "b"                     # for each a keep one b: the smallest box (the most specific place)
//! emit = "(at ?a ?b)"
//!
//! [[init.state]]                # what boxes cannot show: from the caption or the instruction
//! class = "vegetable"
//! words = ["sliced", "chopped"] # a caption with one of these, or the instruction calling the
//! emit = "(is-sliced ?a)"       # object so while not asking to make it so ("already sliced")
//! default = "(is-whole ?a)"     # otherwise
//! ```
//!
//! A rule with no `when` holds for every binding: all-pairs static facts such as hanoi's
//! `(smaller ?peg ?disk)`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitRules {
    #[serde(default)]
    pub tolerance: Tolerances,
    #[serde(default, rename = "rule")]
    pub rules: Vec<InitRule>,
    #[serde(default, rename = "state")]
    pub states: Vec<StateRule>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitRule {
    pub vars: BTreeMap<String, String>,
    #[serde(default)]
    pub when: Option<String>,
    #[serde(default)]
    pub unless: Vec<String>,
    #[serde(default)]
    pub one: Option<String>,
    pub emit: String,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StateRule {
    pub class: String,
    pub words: Vec<String>,
    pub emit: String,
    #[serde(default)]
    pub default: Option<String>,
}

/// How far each relation may bend, as fractions of box sizes. `[init.tolerance]` in a knowledge
/// file; every key optional.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerances {
    /// `on`: the gap (or overlap) between a's bottom and b's top, as a fraction of the lower of
    /// the two heights. Annotators draw boxes that overlap or gap by a few pixels.
    pub touch: f64,
    /// `on`, `left_of`, `right_of`, `lowest`: horizontal overlap, as a fraction of the narrower
    /// width, above which two boxes count as one above the other rather than side by side.
    pub overlap: f64,
    /// `in`: how far outside b a's base point may lie, as a fraction of b's width and height.
    pub margin: f64,
    /// `held`: the part of a's area inside the gripper's box.
    pub held: f64,
    /// `overlaps`: the intersection as a fraction of the smaller box's area.
    pub overlaps: f64,
    /// `wider`, `narrower`: widths closer than this fraction of the larger are not ordered (and
    /// the estimator says so rather than guess).
    pub same_width: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances { touch: 0.35, overlap: 0.5, margin: 0.05, held: 0.3, overlaps: 0.1, same_width: 0.02 }
    }
}
