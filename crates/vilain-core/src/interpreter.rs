//! The interpreter: scene + instruction → PDDL problem P = (O, I, G) that plans, with
//! corrective re-prompting. What a robot stack embeds:
//!
//! ```no_run
//! # async fn demo(llm: std::sync::Arc<dyn vilain_core::llm::ChatModel>) -> Result<(), vilain_core::InterpretError> {
//! use vilain_core::{Interpreter, InterpretOptions, Knowledge, Scene};
//! let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string("domain.pddl").unwrap());
//! let knowledge = Knowledge::load("knowledge/cooking.toml".as_ref())?;
//! let interpreter = Interpreter::new(domain, knowledge, llm, InterpretOptions::default())?;
//! let scene = Scene::load("boxes.json".as_ref())?;
//! let out = interpreter.interpret(&scene, "Slice the carrot and put it in the bowl").await?;
//! println!("{}", out.problem);
//! # Ok(()) }
//! ```

//!
//! [`Interpreter::interpret`] reads top to bottom like the paper's figure: check the scene, name
//! the objects ([`estimate::objects`]), draw the examples, estimate I and G ([`estimate::init`],
//! [`estimate::goal`]; or the whole problem, [`estimate::whole`]), assemble P, then judge and
//! repair it ([`refine`]) until it plans or the rounds run out. The trace types are in
//! [`crate::trace`].
//!
//! When the knowledge file has geometric `[init]` rules and the scene has boxes, the geometric
//! initial state ([`crate::init_check`]) checks the model's: [`InterpretOptions::init_from`]
//! says which decides, and disagreements are located warnings in the repair prompt that call
//! for a round by themselves (a planner never rejects a reversed stack).

use crate::estimate::{self, objects, Part};
use crate::examples::{self, Example};
use crate::init_check::{self, InitCheck};
use crate::knowledge::Knowledge;
use crate::llm::{ChatModel, LlmError};
use crate::offline::{Disagreement, InitPolicy, Provenance};
use crate::prompt::{DomainContext, Target};
use crate::refine::{self, Judge};
use crate::scene::Scene;
use crate::trace::{ms, Recorder, Trace};
use pddl::planner::{Plan, PlannerConfig};
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};

pub use crate::trace::{Attempt, Stage, Step, TraceDiagnostic, Verdict};

/// Few-shot examples per prompt when neither the options nor the knowledge file say.
pub const DEFAULT_K: usize = 3;

#[derive(Clone, Debug)]
pub struct InterpretOptions {
    /// Few-shot examples per prompt; `None`: the knowledge file's `[examples] k`, else
    /// [`DEFAULT_K`].
    pub k: Option<usize>,
    /// Seeds the draw of examples.
    pub seed: u64,
    /// Corrective re-prompting rounds after the first attempt.
    pub cr_rounds: usize,
    /// Ask "what part causes this error?" before each rewrite.
    pub cot: bool,
    /// ViLaIn-whole: one prompt for the whole problem instead of the I and G estimators.
    pub whole: bool,
    pub planner: PlannerConfig,
    /// Example ids never drawn (the target itself, in an evaluation).
    pub exclude_examples: Vec<String>,
    /// At most this many diagnostics go back to the LLM in one repair (and as many
    /// disagreements with the boxes).
    pub max_diagnostics: usize,
    /// Who decides the initial state when the knowledge file has geometric `[init]` rules and
    /// the scene has boxes; without either, the LLM alone.
    pub init_from: InitPolicy,
}

impl Default for InterpretOptions {
    fn default() -> Self {
        InterpretOptions {
            k: None,
            seed: 0,
            cr_rounds: 2,
            cot: true,
            whole: false,
            planner: pddl::pipeline::default_config(Some(Duration::from_secs(10))),
            exclude_examples: Vec::new(),
            max_diagnostics: 10,
            init_from: InitPolicy::Llm,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum InterpretError {
    /// The domain does not read or check: its diagnostics, located in the file as given.
    #[error("the domain has errors:\n{}", .diagnostics.iter().map(|d| d.short()).collect::<Vec<_>>().join("\n"))]
    Domain { diagnostics: Vec<pddl::Diagnostic> },
    #[error(transparent)]
    Knowledge(#[from] crate::knowledge::KnowledgeError),
    #[error(transparent)]
    Examples(#[from] crate::examples::ExamplesError),
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error("knowledge file is for domain `{knowledge}`, the domain is `{domain}`")]
    DomainMismatch { knowledge: String, domain: String },
    #[error("LLM: {0}")]
    Llm(#[from] LlmError),
    /// The LLM failed in a corrective re-prompting round: what the earlier rounds made (their
    /// problem, plan, verdict and trace, tokens already spent) is kept in `partial`.
    #[error("LLM, in CR round {round}: {error} (the problem of round {} is kept)", round - 1)]
    LlmDuringRepair { round: usize, error: LlmError, partial: Box<Interpretation> },
}

#[derive(Clone, Debug, Serialize)]
pub struct Interpretation {
    /// The final P.
    pub problem: String,
    pub verdict: Verdict,
    pub plan: Option<Plan>,
    /// The last attempt's feedback (diagnostics or the unsolvability explanation); empty when
    /// solved. The same text is `trace.attempts.last().feedback`.
    pub feedback: String,
    /// Where the final P's initial state disagrees with the boxes (`trace.attempts.last()`'s):
    /// warnings left when the rounds ran out.
    pub disagreements: Vec<Disagreement>,
    pub trace: Trace,
}

pub struct Interpreter {
    /// The domain's text under [`refine::DOMAIN_FILE`]: what diagnostics sent to the model name.
    domain_file: pddl::SourceFile,
    domain: pddl::Domain,
    knowledge: Knowledge,
    pool: Vec<Example>,
    llm: Arc<dyn ChatModel>,
    options: InterpretOptions,
}

impl Interpreter {
    /// Checks the domain, the knowledge file against it and the example pool, all before any
    /// LLM call: a configuration error is the user's to fix, not the model's.
    pub fn new(
        domain_file: pddl::SourceFile,
        knowledge: Knowledge,
        llm: Arc<dyn ChatModel>,
        mut options: InterpretOptions,
    ) -> Result<Self, InterpretError> {
        let report = pddl::check_sources(&domain_file, None, pddl::Mode::Strict);
        let errors: Vec<pddl::Diagnostic> = report.diagnostics.into_iter().filter(|d| d.is_error()).collect();
        let domain = match (report.domain, errors.is_empty()) {
            (Some(d), true) => d,
            _ => return Err(InterpretError::Domain { diagnostics: errors }),
        };
        if !domain.name.is(&knowledge.domain) {
            return Err(InterpretError::DomainMismatch {
                knowledge: knowledge.domain.clone(),
                domain: domain.name.text.clone(),
            });
        }
        knowledge.check_against(&domain)?;
        init_check::check_rules(&knowledge)?;
        let domain_file = pddl::SourceFile::new(refine::DOMAIN_FILE, domain_file.text());
        let pool = match knowledge.examples_dir() {
            Some(dir) => examples::load(&dir, &knowledge)?,
            None => Vec::new(),
        };
        examples::check(&pool, &domain, &domain_file)?;
        options.k = Some(options.k.or(knowledge.examples.as_ref().map(|e| e.k)).unwrap_or(DEFAULT_K));
        Ok(Interpreter { domain_file, domain, knowledge, pool, llm, options })
    }

    pub fn examples(&self) -> &[Example] {
        &self.pool
    }

    pub fn domain(&self) -> &pddl::Domain {
        &self.domain
    }

    /// The same domain, knowledge and example pool (read and checked once) with other options,
    /// e.g. another seed and excluded example per generation of an evaluation.
    pub fn with_options(&self, mut options: InterpretOptions) -> Interpreter {
        options.k = Some(options.k.or(self.knowledge.examples.as_ref().map(|e| e.k)).unwrap_or(DEFAULT_K));
        Interpreter {
            domain_file: self.domain_file.clone(),
            domain: self.domain.clone(),
            knowledge: self.knowledge.clone(),
            pool: self.pool.clone(),
            llm: self.llm.clone(),
            options,
        }
    }

    /// The options in force: `k` is always set here (the knowledge file's fallback applied).
    pub fn options(&self) -> &InterpretOptions {
        &self.options
    }

    pub async fn interpret(&self, scene: &Scene, instruction: &str) -> Result<Interpretation, InterpretError> {
        let t0 = Instant::now();
        scene.validate("scene")?;
        let named = objects::estimate(scene, &self.knowledge);
        let examples = self.draw_examples(scene, instruction);
        let ctx = DomainContext {
            domain: &self.domain,
            characteristics: &self.knowledge.characteristics,
            facts: &self.knowledge.facts,
        };
        let target = Target { scene, named: &named, instruction };
        let ids = examples.iter().map(|e| e.id.clone()).collect();
        let mut rec = Recorder::new(self.llm.as_ref(), Trace::new(self.llm.model_name(), ids, named.clone()));
        let check = InitCheck::new(&self.knowledge, &self.domain, scene, &named, instruction, self.options.init_from);
        let whole = self.options.whole;

        // P = (O, I, G): O by rules, I and G by the LLM (or all of P at once); under
        // `geometry` the LLM is not asked for I.
        let objects_pddl = named.to_pddl();
        let geometric_init = check.as_ref().filter(|c| c.policy == InitPolicy::Geometry).map(|c| c.geometric.to_pddl());
        let Part { text: problem, diagnostics: read } = if whole {
            estimate::whole::estimate(&mut rec, &ctx, &examples, target).await?
        } else {
            let init = match &geometric_init {
                Some(text) => Part { text: text.clone(), diagnostics: Vec::new() },
                None => estimate::init::estimate(&mut rec, &ctx, &examples, target, &objects_pddl).await?,
            };
            let goal = estimate::goal::estimate(&mut rec, &ctx, &examples, target, &objects_pddl, &init.text).await?;
            Part {
                text: assemble(&self.domain.name.text, &objects_pddl, &init.text, &goal.text),
                diagnostics: init.diagnostics.into_iter().chain(goal.diagnostics).collect(),
            }
        };
        rec.trace.provenance = provenance(check.as_ref(), whole);
        if let Some(c) = &check {
            rec.trace.warnings.extend(c.warnings.iter().cloned());
        }
        // The policy applied to each P the model writes, and its init cross-checked.
        let apply = |p: String| match &check {
            Some(c) => c.apply(&p),
            None => (p, Vec::new()),
        };

        // Corrective re-prompting: judge P, and while it does not plan (or its init disagrees
        // with the boxes), show the model why.
        let judge = Judge {
            domain: &self.domain,
            domain_file: &self.domain_file,
            planner: &self.options.planner,
            max_diagnostics: self.options.max_diagnostics,
        };
        let (mut problem, disagreements) = apply(problem);
        let (mut attempt, mut plan) = judge.judge(0, &problem, read, disagreements);
        for round in 1..=self.options.cr_rounds {
            if !attempt.needs_repair() {
                break;
            }
            rec.trace.attempts.push(attempt.clone());
            let repaired = refine::repair(&mut rec, &ctx, &examples, target, &attempt, round, self.options.cot).await;
            let (rewritten, read) = match repaired {
                Ok(r) => r,
                Err(error) => {
                    // The last judged attempt is already in the trace: keep it as the result.
                    let mut trace = rec.trace;
                    trace.attempts.pop();
                    let partial = finish(problem, attempt, plan, trace, t0);
                    return Err(InterpretError::LlmDuringRepair { round, error, partial: Box::new(partial) });
                }
            };
            let disagreements;
            (problem, disagreements) = apply(rewritten);
            (attempt, plan) = judge.judge(round, &problem, read, disagreements);
        }
        Ok(finish(problem, attempt, plan, rec.trace, t0))
    }

    /// `k` examples by the seed; never the excluded ones, and never the target itself, named or
    /// not (an example with the same instruction and the same boxes is the target).
    fn draw_examples(&self, scene: &Scene, instruction: &str) -> Vec<&Example> {
        let same_boxes = |e: &Example| {
            e.scene.detections.len() == scene.detections.len()
                && e.scene.detections.iter().zip(&scene.detections).all(|(a, b)| a.bbox == b.bbox)
        };
        let exclude: Vec<&str> = self
            .options
            .exclude_examples
            .iter()
            .map(String::as_str)
            .chain(
                self.pool
                    .iter()
                    .filter(|e| e.instruction.trim() == instruction.trim() && same_boxes(e))
                    .map(|e| e.id.as_str()),
            )
            .collect();
        let k = self.options.k.unwrap_or(DEFAULT_K).max(1);
        examples::draw(&self.pool, k, self.options.seed, &exclude)
    }
}

/// Which estimator made each part of P.
fn provenance(check: Option<&InitCheck<'_>>, whole: bool) -> Vec<Provenance> {
    let llm = |part: &str| Provenance {
        part: part.into(),
        estimator: if whole { "llm (whole problem)".into() } else { "llm".into() },
        details: Vec::new(),
    };
    vec![
        Provenance { part: "objects".into(), estimator: "knowledge rules".into(), details: Vec::new() },
        check.map_or_else(|| llm("init"), |c| c.provenance(whole)),
        llm("goal"),
    ]
}

/// P from its three parts.
pub fn assemble(domain: &str, objects: &str, init: &str, goal: &str) -> String {
    assemble_named(&format!("{domain}-problem"), domain, objects, init, goal)
}

/// P named `name`, its parts indented as the examples are.
pub(crate) fn assemble_named(name: &str, domain: &str, objects: &str, init: &str, goal: &str) -> String {
    let indent = |s: &str| s.trim().lines().map(|l| format!("  {l}")).collect::<Vec<_>>().join("\n");
    format!(
        "(define (problem {name})\n  (:domain {domain})\n{}\n{}\n{}\n)\n",
        indent(objects),
        indent(init),
        indent(goal)
    )
}

/// The interpretation whose last judged attempt is `attempt`.
fn finish(problem: String, attempt: Attempt, plan: Option<Plan>, mut trace: Trace, t0: Instant) -> Interpretation {
    let (verdict, feedback) = (attempt.verdict, attempt.feedback.clone());
    let disagreements = attempt.disagreements.clone();
    trace.attempts.push(attempt);
    trace.total_ms = ms(t0);
    Interpretation { problem, verdict, plan, feedback, disagreements, trace }
}
