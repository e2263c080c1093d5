//! The offline chain: image boxes → objects (knowledge rules) → initial state (geometry) → goal
//! (instruction grammar) → planner → validator, with no LLM and no model weights. What
//! `vilain interpret` runs when no LLM is configured. With an LLM, [`cross_check`] compares
//! the model's initial state with the geometric one and returns located disagreements in the
//! scene's terms, for the corrective re-prompt; [`InitPolicy`] says which side decides.
//!
//! ```no_run
//! # fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! use vilain_core::{offline, Knowledge, Scene};
//! let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string("data/prodg/hanoi/domain.pddl")?);
//! let knowledge = Knowledge::load("knowledge/hanoi.toml".as_ref())?;
//! let scene = Scene::load("data/prodg/hanoi/annotated_bboxes/problem1.json".as_ref())?;
//! let out = offline::interpret(&domain, &knowledge, &scene, "Move all disks to the rightmost peg", &Default::default())?;
//! println!("{}\n{}", out.problem, out.plan.map(|p| p.to_string()).unwrap_or_default());
//! # Ok(()) }
//! ```

use crate::estimate::geometric_init::{self, GeometricInit, InitRules, RuleError};
use crate::estimate::objects::{self, Objects};
use crate::estimate::pattern_goal::{self, GoalError, PatternGoal};
use crate::estimate::vocabulary::{self, Thing};
use crate::knowledge::Knowledge;
use crate::scene::Scene;
use crate::trace::ms;
use crate::Verdict;
use pddl::planner::{Outcome, Plan, PlannerConfig};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct OfflineOptions {
    pub planner: PlannerConfig,
}

impl Default for OfflineOptions {
    fn default() -> Self {
        OfflineOptions { planner: pddl::pipeline::default_config(Some(Duration::from_secs(10))) }
    }
}

/// Which estimator produced a part of the problem, as shown to the user and in the trace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `objects`, `init` or `goal`.
    pub part: String,
    /// `knowledge rules`, `geometry`, `pattern: <the constructions read>`.
    pub estimator: String,
    /// Per atom or clause, which rule or pattern made it.
    pub details: Vec<String>,
}

impl std::fmt::Display for Provenance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.part, self.estimator)
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Validated {
    pub valid: bool,
    /// The validator's message when invalid.
    pub message: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Timings {
    /// Objects, initial state, goal and assembly: the chain before planning.
    pub estimate_ms: f64,
    pub check_ms: f64,
    pub plan_ms: f64,
    pub validate_ms: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct OfflineInterpretation {
    pub problem: String,
    pub objects: Objects,
    pub init: GeometricInit,
    pub goal: PatternGoal,
    pub provenance: Vec<Provenance>,
    pub verdict: Verdict,
    pub plan: Option<Plan>,
    /// The planner's explanation or limit when no plan was found.
    pub feedback: String,
    /// The independent validator's verdict on the plan.
    pub validation: Option<Validated>,
    /// Everything the estimators could not decide, in one list.
    pub warnings: Vec<String>,
    pub timings: Timings,
}

#[derive(Debug, thiserror::Error)]
pub enum OfflineError {
    #[error("domain: {0}")]
    Domain(String),
    #[error("knowledge file is for domain `{knowledge}`, the domain is `{domain}`")]
    DomainMismatch { knowledge: String, domain: String },
    #[error(
        "the knowledge file has no [init] rules: the offline chain cannot estimate an initial state; {}",
        pattern_goal::LLM_HINT
    )]
    NoInitRules,
    #[error(transparent)]
    Rules(#[from] RuleError),
    #[error(transparent)]
    Goal(#[from] GoalError),
    /// The assembled problem does not check: the knowledge rules emit something the domain
    /// does not declare.
    #[error("the offline problem does not check against the domain (fix the knowledge rules):\n{0}")]
    Problem(String),
    #[error("planner: {0}")]
    Planner(String),
}

impl OfflineError {
    /// Stable codes, for the CLI's JSON and the trace.
    pub fn code(&self) -> &'static str {
        match self {
            OfflineError::Domain(_) => "offline-domain",
            OfflineError::DomainMismatch { .. } => "offline-domain-mismatch",
            OfflineError::NoInitRules => "offline-no-init-rules",
            OfflineError::Rules(_) => "offline-bad-rule",
            OfflineError::Goal(e) => e.kind.code(),
            OfflineError::Problem(_) => "offline-problem-invalid",
            OfflineError::Planner(_) => "offline-planner",
        }
    }
}

/// P from its three parts, named `<domain>-offline` (the LLM's is `<domain>-problem`).
pub fn assemble(domain: &str, objects: &str, init: &str, goal: &str) -> String {
    crate::interpreter::assemble_named(&format!("{domain}-offline"), domain, objects, init, goal)
}

/// The domain, parsed without errors and the one the knowledge file is for.
pub(crate) fn domain_for(domain_file: &pddl::SourceFile, knowledge: &Knowledge) -> Result<pddl::Domain, OfflineError> {
    let parsed = pddl::parse_domain(domain_file);
    let errors: Vec<String> = parsed.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.short()).collect();
    let domain = match parsed.value {
        Some(d) if errors.is_empty() => d,
        _ => return Err(OfflineError::Domain(errors.join("\n"))),
    };
    if !domain.name.is(&knowledge.domain) {
        return Err(OfflineError::DomainMismatch { knowledge: knowledge.domain.clone(), domain: domain.name.text });
    }
    Ok(domain)
}

/// The estimators without planning: objects, things, goal, init.
pub fn estimate(
    domain: &pddl::Domain,
    knowledge: &Knowledge,
    scene: &Scene,
    instruction: &str,
) -> Result<(Objects, Vec<Thing>, GeometricInit, PatternGoal), OfflineError> {
    let rules = knowledge.init.as_ref().ok_or(OfflineError::NoInitRules)?;
    let objs = objects::estimate(scene, knowledge);
    let things = vocabulary::things(&objs, scene, knowledge, Some(domain));
    // The goal first: what the instruction says about the objects' state feeds the init.
    let goal = pattern_goal::estimate(knowledge.goal.as_ref(), &things, instruction)?;
    let init = geometric_init::estimate(rules, &knowledge.facts, &things, &goal.evidence)?;
    Ok((objs, things, init, goal))
}

pub fn interpret(
    domain_file: &pddl::SourceFile,
    knowledge: &Knowledge,
    scene: &Scene,
    instruction: &str,
    options: &OfflineOptions,
) -> Result<OfflineInterpretation, OfflineError> {
    let t0 = Instant::now();
    let domain = domain_for(domain_file, knowledge)?;
    let (objs, _things, init, goal) = estimate(&domain, knowledge, scene, instruction)?;
    let problem = assemble(&domain.name.text, &objs.to_pddl(), &init.to_pddl(), &goal.to_pddl());
    let estimate_ms = ms(t0);

    let t = Instant::now();
    let file = pddl::SourceFile::new("problem.pddl", problem.clone());
    let report = pddl::check_sources(domain_file, Some(&file), pddl::Mode::Strict);
    let check_ms = ms(t);
    let p = match (report.ok(), report.problem) {
        (true, Some(p)) => p,
        _ => {
            let shown: Vec<String> =
                report.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.render(false)).collect();
            return Err(OfflineError::Problem(shown.join("\n")));
        }
    };

    let t = Instant::now();
    let result =
        pddl::planner::plan(&domain, &p, &options.planner).map_err(|e| OfflineError::Planner(e.to_string()))?;
    let plan_ms = ms(t);
    let (verdict, plan, feedback) = match result.outcome {
        Outcome::Solved(plan) => (Verdict::Solved, Some(plan), String::new()),
        Outcome::Unsolvable(why) => (Verdict::Unsolvable, None, why.to_string()),
        Outcome::LimitReached { limit } => {
            (Verdict::LimitReached, None, format!("the planner found no plan before a limit was reached ({limit:?})"))
        }
    };

    // The validator reads the plan as text, as it would a plan file: independent of the planner.
    let t = Instant::now();
    let validation = plan.as_ref().map(|plan| {
        let text = plan.to_string();
        let pf = pddl::SourceFile::new("plan", text);
        match pddl::validate::parse_plan(&pf) {
            Ok(steps) => {
                let v = pddl::validate::validate_in(&domain, &p, &pf, &steps);
                Validated { valid: v.valid, message: v.failure.map(|f| f.message).unwrap_or_default() }
            }
            Err(d) => Validated { valid: false, message: d.iter().map(|d| d.short()).collect::<Vec<_>>().join("; ") },
        }
    });
    let validate_ms = ms(t);

    let provenance = vec![
        Provenance { part: "objects".into(), estimator: "knowledge rules".into(), details: Vec::new() },
        Provenance {
            part: "init".into(),
            estimator: "geometry".into(),
            details: init.atoms.iter().map(|a| format!("{} <- {}", a.atom, a.source)).collect(),
        },
        Provenance {
            part: "goal".into(),
            estimator: format!("pattern: {}", goal.patterns.join("; ")),
            details: goal.patterns.clone(),
        },
    ];
    let warnings = objs.warnings.iter().chain(&init.warnings).chain(&goal.warnings).cloned().collect();
    Ok(OfflineInterpretation {
        problem,
        objects: objs,
        init,
        goal,
        provenance,
        verdict,
        plan,
        feedback,
        validation,
        warnings,
        timings: Timings { estimate_ms, check_ms, plan_ms, validate_ms },
    })
}

// ---- cross-checking another initial state ------------------------------------------------

/// Which initial state the problem uses when an LLM also wrote one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitPolicy {
    /// The geometric one; the LLM's is only cross-checked.
    Geometry,
    /// The LLM's; disagreements go into the corrective re-prompt as warnings.
    #[default]
    Llm,
    /// Atoms both give, plus atoms whose predicate the geometric rules never emit (the LLM
    /// alone speaks to them).
    Agreement,
    /// The LLM's, not cross-checked: the paper's ViLaIn, which `vilain eval` runs by default so
    /// that its numbers compare with the paper's.
    LlmOnly,
}

impl InitPolicy {
    pub const ALL: [InitPolicy; 4] =
        [InitPolicy::Geometry, InitPolicy::Llm, InitPolicy::Agreement, InitPolicy::LlmOnly];

    /// The stable name: `geometry`, `llm`, `agreement`, `llm-only` (the CLI's `--init-from` and
    /// the bindings').
    pub fn name(self) -> &'static str {
        match self {
            InitPolicy::Geometry => "geometry",
            InitPolicy::Llm => "llm",
            InitPolicy::Agreement => "agreement",
            InitPolicy::LlmOnly => "llm-only",
        }
    }

    pub fn from_name(name: &str) -> Option<InitPolicy> {
        InitPolicy::ALL.into_iter().find(|p| p.name() == name)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    /// The other init states it; the boxes do not show it.
    OnlyOther,
    /// The boxes show it; the other init leaves it out.
    OnlyGeometry,
}

/// One located disagreement, ready for the CR prompt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Disagreement {
    pub atom: String,
    pub side: Side,
    /// 1-based line and column of the atom in the other init's text (`OnlyOther`).
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// In the scene's terms: "you wrote (on red_block blue_block) but red_block's box is beside
    /// blue_block's, not above it".
    pub message: String,
}

/// The facts of an `(:init ...)` text (or a bare list of atoms) with their byte offsets: the
/// innermost lists that are not under `(not ...)` or `(= ...)`, so a negated atom is never read
/// as stated and a numeric fluent never as a fact; `;` comments are skipped.
fn atoms_with_offsets(text: &str) -> Vec<(String, usize)> {
    struct Open {
        at: usize,
        words: Vec<String>,
        has_list: bool,
    }
    let mut out = Vec::new();
    let mut open: Vec<Open> = Vec::new();
    let mut word = String::new();
    let mut in_comment = false;
    let flush = |word: &mut String, open: &mut Vec<Open>| {
        if !word.is_empty() {
            let w = std::mem::take(word);
            if let Some(top) = open.last_mut() {
                top.words.push(w.to_ascii_lowercase());
            }
        }
    };
    for (i, c) in text.char_indices() {
        if in_comment {
            in_comment = c != '\n';
            continue;
        }
        match c {
            ';' => {
                flush(&mut word, &mut open);
                in_comment = true;
            }
            '(' => {
                flush(&mut word, &mut open);
                if let Some(top) = open.last_mut() {
                    top.has_list = true;
                }
                open.push(Open { at: i, words: Vec::new(), has_list: false });
            }
            ')' => {
                flush(&mut word, &mut open);
                let Some(list) = open.pop() else { continue };
                let negated = open.iter().any(|o| o.words.first().is_some_and(|h| h == "not" || h == "="));
                let fact = list
                    .words
                    .first()
                    .is_some_and(|h| !h.starts_with(':') && !matches!(h.as_str(), "=" | "not" | "and"));
                if fact && !list.has_list && !negated {
                    out.push((format!("({})", list.words.join(" ")), list.at));
                }
            }
            c if c.is_whitespace() => flush(&mut word, &mut open),
            c => word.push(c),
        }
    }
    out
}

/// 1-based line and column of a byte offset, the column counted in characters.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |n| n + 1);
    (line, before[line_start..].chars().count() + 1)
}

fn args(atom: &str) -> Vec<&str> {
    atom.trim_matches(|c| c == '(' || c == ')').split_whitespace().skip(1).collect()
}

fn predicate(atom: &str) -> &str {
    atom.trim_matches(|c| c == '(' || c == ')').split_whitespace().next().unwrap_or("")
}

/// Disagreements between the geometric init and another one (an LLM's `(:init ...)` text),
/// on the predicates the geometric rules emit, explained by the rules' relations in the
/// scene's terms; the other's atoms in text order, then the missing ones in geometric order.
pub fn cross_check(
    rules: &InitRules,
    geometric: &GeometricInit,
    other_init: &str,
    things: &[Thing],
) -> Vec<Disagreement> {
    let covered: BTreeSet<&str> = geometric.atoms.iter().map(|a| predicate(&a.atom)).collect();
    let other = atoms_with_offsets(other_init);
    let other_set: BTreeSet<&str> = other.iter().map(|(a, _)| a.as_str()).collect();
    let mut out = Vec::new();
    for (atom, offset) in &other {
        if geometric.contains(atom) || !covered.contains(predicate(atom)) {
            continue;
        }
        let (line, column) = line_col(other_init, *offset);
        let why = rules.why_not(things, atom, geometric).unwrap_or_else(|| {
            let instead: Vec<&str> = geometric
                .atoms
                .iter()
                .filter(|g| predicate(&g.atom) == predicate(atom) && args(&g.atom).first() == args(atom).first())
                .map(|g| g.atom.as_str())
                .collect();
            if instead.is_empty() {
                "the boxes do not show it".to_string()
            } else {
                format!("the boxes give {} instead", instead.join(" "))
            }
        });
        out.push(Disagreement {
            atom: atom.clone(),
            side: Side::OnlyOther,
            line: Some(line),
            column: Some(column),
            message: format!("you wrote {atom} but {why}"),
        });
    }
    for g in geometric.atoms.iter().filter(|g| !other_set.contains(g.atom.as_str())) {
        out.push(Disagreement {
            atom: g.atom.clone(),
            side: Side::OnlyGeometry,
            line: None,
            column: None,
            message: format!("you left out {} but {}", g.atom, rules.why(things, g)),
        });
    }
    out
}

/// The disagreements as the warnings block of a corrective re-prompt, one per line, located.
pub fn render_disagreements(found: &[Disagreement]) -> String {
    found
        .iter()
        .map(|d| match (d.line, d.column) {
            (Some(l), Some(c)) => format!("warning: init line {l}, column {c}: {}", d.message),
            _ => format!("warning: init: {}", d.message),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The initial state under a policy: atoms, one per line, as `(:init ...)`.
pub fn decide_init(policy: InitPolicy, geometric: &GeometricInit, other_init: &str) -> String {
    let other: Vec<String> = atoms_with_offsets(other_init).into_iter().map(|(a, _)| a).collect();
    let covered: BTreeSet<&str> = geometric.atoms.iter().map(|a| predicate(&a.atom)).collect();
    let atoms: Vec<String> = match policy {
        InitPolicy::Geometry => geometric.atoms.iter().map(|a| a.atom.clone()).collect(),
        InitPolicy::Llm | InitPolicy::LlmOnly => other,
        InitPolicy::Agreement => {
            let mut v: Vec<String> =
                geometric.atoms.iter().filter(|g| other.contains(&g.atom)).map(|g| g.atom.clone()).collect();
            for a in other.iter().filter(|a| !covered.contains(predicate(a))) {
                if !v.contains(a) {
                    v.push(a.clone());
                }
            }
            v
        }
    };
    let mut s = String::from("(:init");
    for a in atoms {
        s.push_str("\n    ");
        s.push_str(&a);
    }
    s.push_str("\n)");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negated_atoms_and_fluents_are_not_facts() {
        let init = "(:init\n  (on a b) (not (on b a)) ; (on c d)\n  (= (total-cost) 0) (clear a))";
        let atoms: Vec<String> = atoms_with_offsets(init).into_iter().map(|(a, _)| a).collect();
        assert_eq!(atoms, ["(on a b)", "(clear a)"]);
    }

    #[test]
    fn columns_count_characters() {
        let init = "(:init\n  ;é\n é (On A B))";
        let (atom, at) = atoms_with_offsets(init).remove(0);
        assert_eq!(atom, "(on a b)");
        assert_eq!(line_col(init, at), (3, 4));
    }
}
