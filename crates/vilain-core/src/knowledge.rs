//! Domain knowledge D_K, one TOML file per domain: what the detector looks for, how boxes become
//! PDDL objects, facts that always hold, free-text hints for the prompts, and where the few-shot
//! examples live. A new domain is a new PDDL file and a new knowledge file, never new code.
//!
//! Schema (every key but `domain` optional; unknown keys are errors, so typos do not pass):
//!
//! ```toml
//! domain = "hanoi"                  # must equal the domain's `(define (domain NAME))`
//! characteristics = "free text shown to the LLM in every prompt"
//! facts = ["(is-workspace cutting_board)"]   # ground atoms added to every initial state
//!
//! [detector]
//! queries = ["wooden stick", "green disk"]  # default: the phrases of the [[object]] rules
//! box_threshold = 0.35
//! text_threshold = 0.25
//!
//! [[object]]                        # one rule per detector phrase
//! phrase = "wooden stick"
//! name = "peg"                      # base name ...
//! numbering = "always"              # peg1, peg2, ...: "always" | "repeated" (default) | "never"
//! order = "left-to-right"           # how repeats are numbered: "left-to-right" (default),
//!                                   # "right-to-left", "top-to-bottom", "bottom-to-top",
//!                                   # "narrowest-first", "widest-first"
//! type = "peg"                      # PDDL type; leave out in an untyped domain
//!
//! [[object]]
//! phrase = "black robotic gripper"
//! names = ["a_bot", "b_bot"]        # repeats take these names, in `order`
//! type = "robot"
//!
//! [[fixed_object]]                  # objects in every problem whatever the camera sees
//! name = "robot"
//! type = "robot"
//!
//! [examples]
//! dir = "../data/prodg/hanoi"       # relative to this file; ProDG layout: problems/,
//!                                   # instructions/, annotated_bboxes/
//! k = 3                             # few-shot examples per prompt
//! ```

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Knowledge {
    pub domain: String,
    #[serde(default)]
    pub characteristics: String,
    #[serde(default)]
    pub facts: Vec<String>,
    #[serde(default)]
    pub detector: Detector,
    #[serde(default, rename = "object")]
    pub objects: Vec<ObjectRule>,
    #[serde(default, rename = "fixed_object")]
    pub fixed_objects: Vec<FixedObject>,
    #[serde(default)]
    pub examples: Option<Examples>,
    /// `[classes]`: named groups of objects for the offline estimators' rules, e.g.
    /// `disk = ["green disk", "blue disk"]` (members are detector phrases, PDDL types or other
    /// classes). See [`crate::estimate::vocabulary`].
    #[serde(default)]
    pub classes: std::collections::BTreeMap<String, Vec<String>>,
    /// `[init]`: the geometric initial-state rules ([`crate::estimate::geometric_init`]).
    #[serde(default)]
    pub init: Option<crate::estimate::geometric_init::InitRules>,
    /// `[goal]`: the instruction grammar's domain words ([`crate::estimate::pattern_goal`]).
    #[serde(default)]
    pub goal: Option<crate::estimate::pattern_goal::GoalGrammar>,
    /// The folder the file was read from; relative paths resolve against it.
    #[serde(skip)]
    pub base_dir: PathBuf,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Detector {
    #[serde(default)]
    pub queries: Vec<String>,
    #[serde(default = "default_box_threshold")]
    pub box_threshold: f64,
    #[serde(default = "default_text_threshold")]
    pub text_threshold: f64,
}

impl Default for Detector {
    fn default() -> Self {
        Detector {
            queries: Vec::new(),
            box_threshold: default_box_threshold(),
            text_threshold: default_text_threshold(),
        }
    }
}

fn default_box_threshold() -> f64 {
    0.35
}

fn default_text_threshold() -> f64 {
    0.25
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectRule {
    pub phrase: String,
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub names: Vec<String>,
    #[serde(default)]
    pub numbering: Numbering,
    #[serde(default)]
    pub order: Order,
    #[serde(default, rename = "type")]
    pub ty: Option<String>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Numbering {
    /// `peg1 peg2 ...`, even for a single one.
    Always,
    /// `knife` alone, `knife1 knife2` when there are several.
    #[default]
    Repeated,
    /// Exactly one is expected; more are an error of the scene.
    Never,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Order {
    #[default]
    LeftToRight,
    RightToLeft,
    TopToBottom,
    BottomToTop,
    NarrowestFirst,
    WidestFirst,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FixedObject {
    pub name: String,
    #[serde(default, rename = "type")]
    pub ty: Option<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Examples {
    pub dir: PathBuf,
    #[serde(default = "default_k")]
    pub k: usize,
}

fn default_k() -> usize {
    3
}

#[derive(Debug, thiserror::Error)]
pub enum KnowledgeError {
    #[error("cannot read knowledge file `{path}`: {source}")]
    Io { path: String, source: std::io::Error },
    /// toml's message carries the line, column and a snippet.
    #[error("knowledge file `{path}`: {message}")]
    Syntax { path: String, message: String },
    #[error("knowledge file `{path}`: {message}")]
    Invalid { path: String, message: String },
}

impl Knowledge {
    pub fn load(path: &Path) -> Result<Knowledge, KnowledgeError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| KnowledgeError::Io { path: path.display().to_string(), source })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Knowledge::from_toml(&text, &path.display().to_string(), base)
    }

    pub fn from_toml(text: &str, path: &str, base_dir: PathBuf) -> Result<Knowledge, KnowledgeError> {
        let mut k: Knowledge =
            toml::from_str(text).map_err(|e| KnowledgeError::Syntax { path: path.into(), message: e.to_string() })?;
        k.base_dir = base_dir;
        k.validate().map_err(|message| KnowledgeError::Invalid { path: path.into(), message })?;
        Ok(k)
    }

    fn validate(&self) -> Result<(), String> {
        for (i, r) in self.objects.iter().enumerate() {
            match (&r.name, r.names.is_empty()) {
                (Some(_), false) => {
                    return Err(format!("[[object]] `{}`: give `name` or `names`, not both", r.phrase));
                }
                (None, true) => return Err(format!("[[object]] `{}`: needs `name` or `names`", r.phrase)),
                _ => {}
            }
            if self.objects[..i].iter().any(|o| o.phrase.eq_ignore_ascii_case(&r.phrase)) {
                return Err(format!("[[object]] phrase `{}` appears twice", r.phrase));
            }
            for n in r.name.iter().chain(&r.names) {
                if !is_pddl_name(n) {
                    return Err(format!("[[object]] `{}`: `{n}` is not a PDDL name", r.phrase));
                }
            }
        }
        for f in &self.fixed_objects {
            if !is_pddl_name(&f.name) {
                return Err(format!("[[fixed_object]] `{}` is not a PDDL name", f.name));
            }
        }
        if self.examples.as_ref().is_some_and(|e| e.k == 0) {
            return Err("[examples] k must be at least 1".into());
        }
        Ok(())
    }

    /// The detector's text queries: explicit, or one per object rule.
    pub fn queries(&self) -> Vec<String> {
        if self.detector.queries.is_empty() {
            self.objects.iter().map(|o| o.phrase.clone()).collect()
        } else {
            self.detector.queries.clone()
        }
    }

    pub fn rule_for(&self, phrase: &str) -> Option<&ObjectRule> {
        self.objects.iter().find(|o| o.phrase.eq_ignore_ascii_case(phrase.trim()))
    }

    pub fn examples_dir(&self) -> Option<PathBuf> {
        self.examples.as_ref().map(|e| self.base_dir.join(&e.dir))
    }
}

fn is_pddl_name(s: &str) -> bool {
    let mut c = s.chars();
    c.next().is_some_and(|c| c.is_ascii_alphabetic()) && c.all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_and_bad_rules_are_named() {
        let e =
            Knowledge::from_toml("domain = \"d\"\n[[object]]\nphrase = \"x\"\nnmae = \"y\"\n", "k.toml", ".".into())
                .unwrap_err()
                .to_string();
        assert!(e.contains("nmae") && e.contains("line 4"), "{e}");
        let e = Knowledge::from_toml("domain = \"d\"\n[[object]]\nphrase = \"x\"\n", "k.toml", ".".into())
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs `name` or `names`"), "{e}");
    }
}
