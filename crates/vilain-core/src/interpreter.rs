//! The interpreter: scene + instruction → PDDL problem P = (O, I, G), judged (checked, planned,
//! the plan validated), with corrective re-prompting wherever an LLM made a part. One
//! orchestration for every configuration: the offline chain (geometry + grammar, no LLM), the
//! paper's ViLaIn (`llm-only` + `llm`), and everything between ([`crate::sources`]). What a
//! robot stack embeds:
//!
//! ```no_run
//! # fn demo() -> Result<(), Box<dyn std::error::Error>> {
//! use vilain_core::{Interpreter, InterpretOptions, Knowledge, Scene};
//! let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string("data/prodg/hanoi/domain.pddl")?);
//! let knowledge = Knowledge::load("knowledge/hanoi.toml".as_ref())?;
//! // No LLM: the offline configuration (geometric initial state, instruction grammar).
//! let interpreter = Interpreter::new(domain, knowledge, None, InterpretOptions::default())?;
//! let scene = Scene::load("data/prodg/hanoi/annotated_bboxes/problem1.json".as_ref())?;
//! let out = interpreter.interpret_blocking(&scene, "Move all disks to the rightmost peg")?;
//! println!("{}\n{:?}", out.problem, out.validation);
//! # Ok(()) }
//! ```
//!
//! [`Interpreter::interpret`] reads top to bottom like the paper's figure: check the scene, name
//! the objects ([`objects`]), read the instruction with the grammar, make I and G from
//! their sources (or the whole problem, [`ask::whole`]), assemble P, then judge and repair
//! it ([`refine`]) until it plans or the rounds run out. Estimators return values; this module
//! records them in the [`Trace`].

use crate::ask::{self, Part};
use crate::cross_check::Disagreement;
use crate::estimate::pattern_goal::{self, GoalError, PatternGoal};
use crate::estimate::{objects, vocabulary};
use crate::examples::{self, Example};
use crate::init_check::{self, InitCheck};
use crate::knowledge::Knowledge;
use crate::llm::{ChatModel, LlmError};
use crate::prompt::{DomainContext, Target};
use crate::refine::{self, Judge, Validated};
use crate::scene::Scene;
use crate::sources::{self, GoalFrom, GoalSource, InitFrom, InitSource};
use crate::trace::{ms, Provenance, Recorder, Trace};
use pddl::planner::{Plan, PlannerConfig};
use serde::Serialize;
use std::future::Future as _;
use std::sync::Arc;
use std::time::{Duration, Instant};

pub use crate::trace::{Attempt, Stage, Step, TraceDiagnostic, Verdict};

/// Few-shot examples per prompt when neither the options nor the knowledge file say.
pub const DEFAULT_K: usize = 3;
/// Corrective re-prompting rounds after the first attempt.
pub const DEFAULT_CR_ROUNDS: usize = 2;
/// The planner's time limit per attempt, in seconds.
pub const DEFAULT_TIME_LIMIT_S: f64 = 10.0;
/// Diagnostics (and disagreements) per repair prompt.
pub const DEFAULT_MAX_DIAGNOSTICS: usize = 10;
/// The model name a trace records when no LLM is configured.
pub const NO_LLM: &str = "offline";

#[derive(Clone, Debug)]
pub struct InterpretOptions {
    /// Few-shot examples per prompt; `None`: the knowledge file's `[examples] k`, else
    /// [`DEFAULT_K`].
    pub k: Option<usize>,
    /// Seeds the draw of examples.
    pub seed: u64,
    /// Corrective re-prompting rounds after the first attempt (only where an LLM made a part).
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
    /// Where the initial state comes from; `None`: [`sources::default_init`].
    pub init_from: Option<InitFrom>,
    /// Where the goal comes from; `None`: [`sources::default_goal`].
    pub goal_from: Option<GoalFrom>,
    /// Answers asked for each LLM part (or the whole problem), one chosen by
    /// [`crate::samples`]; 1 is the paper's single answer.
    pub samples: usize,
    /// The sampling temperature; `None`: 0 for one sample, [`SAMPLE_TEMPERATURE`] for several.
    pub temperature: Option<f32>,
}

/// The most samples a call asks for: OpenAI's own bound on `n`.
pub const MAX_SAMPLES: usize = 128;

/// The temperature of k > 1 samples unless one is given: 1, the Chat Completions API's own
/// default, so the samples are the model's distribution rather than near-copies (not tuned).
pub const SAMPLE_TEMPERATURE: f32 = 1.0;

impl Default for InterpretOptions {
    fn default() -> Self {
        InterpretOptions {
            k: None,
            seed: 0,
            cr_rounds: DEFAULT_CR_ROUNDS,
            cot: true,
            whole: false,
            planner: pddl::pipeline::default_config(Some(Duration::from_secs_f64(DEFAULT_TIME_LIMIT_S))),
            exclude_examples: Vec::new(),
            max_diagnostics: DEFAULT_MAX_DIAGNOSTICS,
            init_from: None,
            goal_from: None,
            samples: 1,
            temperature: None,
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
    /// A configuration that cannot run: a source that needs an LLM when none is configured,
    /// `whole` without one, `geometry` alone without `[init]` rules.
    #[error("{0}")]
    Config(String),
    /// No source of the initial state could make it (each one's reason).
    #[error("no initial state: {}", .reasons.join("; "))]
    NoInit { reasons: Vec<String> },
    /// The grammar refused the instruction, and no other goal source was given.
    #[error(transparent)]
    Goal(#[from] GoalError),
    #[error("LLM: {0}")]
    Llm(#[from] LlmError),
    /// The LLM failed in a corrective re-prompting round: what the earlier rounds made (their
    /// problem, plan, verdict and trace, tokens already spent) is kept in `partial`.
    #[error("LLM, in CR round {round}: {error} (the problem of round {} is kept)", round - 1)]
    LlmDuringRepair { round: usize, error: LlmError, partial: Box<Interpretation> },
}

impl InterpretError {
    /// A stable code per kind, for the CLI's JSON, the bindings' exceptions and eval records.
    pub fn code(&self) -> &'static str {
        match self {
            InterpretError::Domain { .. } => "domain",
            InterpretError::Knowledge(_) => "knowledge",
            InterpretError::Examples(_) => "examples",
            InterpretError::Scene(_) => "scene",
            InterpretError::DomainMismatch { .. } => "domain-mismatch",
            InterpretError::Config(_) => "config",
            InterpretError::NoInit { .. } => "no-init",
            InterpretError::Goal(e) => e.kind.code(),
            InterpretError::Llm(_) | InterpretError::LlmDuringRepair { .. } => "llm",
        }
    }

    /// Whether the same inputs would fail the same way again (no server in the way): an
    /// evaluation records such a failure instead of retrying it.
    pub fn is_deterministic(&self) -> bool {
        !matches!(self, InterpretError::Llm(_) | InterpretError::LlmDuringRepair { .. })
    }
}

/// Milliseconds spent in each phase of the final attempt.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Timings {
    /// Objects, initial state, goal and assembly (LLM calls included), before the first check.
    pub estimate_ms: f64,
    pub check_ms: f64,
    pub plan_ms: f64,
    pub validate_ms: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Interpretation {
    /// The final P.
    pub problem: String,
    pub verdict: Verdict,
    pub plan: Option<Plan>,
    /// The independent validator's verdict on `plan`.
    pub validation: Option<Validated>,
    /// The last attempt's feedback (diagnostics or the unsolvability explanation); empty when
    /// solved. The same text is `trace.attempts.last().feedback`.
    pub feedback: String,
    /// Where the final P's initial state disagrees with the boxes (`trace.attempts.last()`'s):
    /// warnings left when the rounds ran out.
    pub disagreements: Vec<Disagreement>,
    pub timings: Timings,
    /// Every LLM call and judged attempt, the objects (which box became which object), each
    /// part's provenance and the estimators' warnings.
    pub trace: Trace,
}

/// The sources in force, once the LLM's presence is known.
#[derive(Clone, Debug)]
struct Resolved {
    init: InitFrom,
    goal: GoalFrom,
}

pub struct Interpreter {
    /// The domain's text under [`refine::DOMAIN_FILE`]: what diagnostics sent to the model name.
    domain_file: pddl::SourceFile,
    domain: pddl::Domain,
    knowledge: Knowledge,
    pool: Vec<Example>,
    llm: Option<Arc<dyn ChatModel>>,
    options: InterpretOptions,
    sources: Resolved,
}

impl Interpreter {
    /// Checks the domain, the knowledge file against it, the example pool and the sources, all
    /// before any work: a configuration error is the user's to fix, not the model's. `llm`
    /// `None` is the offline configuration unless the options name LLM sources.
    pub fn new(
        domain_file: pddl::SourceFile,
        knowledge: Knowledge,
        llm: Option<Arc<dyn ChatModel>>,
        options: InterpretOptions,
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
        let pool = match (&llm, knowledge.examples_dir()) {
            (Some(_), Some(dir)) => examples::load(&dir, &knowledge)?,
            _ => Vec::new(),
        };
        examples::check(&pool, &domain, &domain_file)?;
        let mut me = Interpreter {
            domain_file,
            domain,
            knowledge,
            pool,
            llm,
            sources: Resolved { init: sources::default_init(false), goal: sources::default_goal(false) },
            options: InterpretOptions::default(),
        };
        me.set_options(options)?;
        Ok(me)
    }

    /// `options` with the knowledge file's `k` and the sources resolved, or why they cannot run.
    fn set_options(&mut self, mut options: InterpretOptions) -> Result<(), InterpretError> {
        options.k = Some(options.k.or(self.knowledge.examples.as_ref().map(|e| e.k)).unwrap_or(DEFAULT_K));
        let has_llm = self.llm.is_some();
        let init = options.init_from.clone().unwrap_or_else(|| sources::default_init(has_llm));
        let goal = options.goal_from.clone().unwrap_or_else(|| sources::default_goal(has_llm));
        let (init, goal) = if has_llm {
            (init, goal)
        } else {
            if options.whole {
                return Err(InterpretError::Config(
                    "whole: the LLM writes the whole problem, and no LLM is configured".into(),
                ));
            }
            let needs = |part: &str, list: &str, offline: &str| {
                InterpretError::Config(format!(
                    "{part}_from `{list}` needs an LLM, and none is configured: configure one, or take the {part} \
                     from `{offline}`"
                ))
            };
            (
                init.without_llm().ok_or_else(|| needs("init", &init.to_string(), "geometry"))?,
                goal.without_llm().ok_or_else(|| needs("goal", &goal.to_string(), "grammar"))?,
            )
        };
        if options.whole && options.goal_from.is_some() {
            return Err(InterpretError::Config("goal_from: with `whole` the LLM writes the goal".into()));
        }
        if init.as_slice() == [InitSource::Geometry] && self.knowledge.init.is_none() {
            return Err(InterpretError::Config(format!(
                "init_from `geometry`: the knowledge file has no [init] rules, so the boxes cannot give an initial \
                 state; {}",
                pattern_goal::LLM_HINT
            )));
        }
        self.sources = Resolved { init, goal };
        self.options = options;
        Ok(())
    }

    pub fn examples(&self) -> &[Example] {
        &self.pool
    }

    pub fn domain(&self) -> &pddl::Domain {
        &self.domain
    }

    pub fn knowledge(&self) -> &Knowledge {
        &self.knowledge
    }

    /// Whether an LLM is configured.
    pub fn has_llm(&self) -> bool {
        self.llm.is_some()
    }

    /// The answer formats `--constrain` sends for `scene` (its objects named by the knowledge
    /// rules, as [`Interpreter::interpret`] names them), whether or not an LLM is configured:
    /// what `vilain interpret --print-format` prints.
    pub fn answer_formats(&self, scene: &Scene) -> ask::AnswerFormats {
        ask::AnswerFormats::new(&self.domain, &objects::estimate(scene, &self.knowledge))
    }

    /// The sources in force: the options' or the defaults, without the LLM's when there is none.
    pub fn sources(&self) -> (&InitFrom, &GoalFrom) {
        (&self.sources.init, &self.sources.goal)
    }

    /// The same domain, knowledge and example pool (read and checked once) with other options,
    /// e.g. another seed and excluded example per generation of an evaluation.
    pub fn with_options(&self, options: InterpretOptions) -> Result<Interpreter, InterpretError> {
        let mut me = Interpreter {
            domain_file: self.domain_file.clone(),
            domain: self.domain.clone(),
            knowledge: self.knowledge.clone(),
            pool: self.pool.clone(),
            llm: self.llm.clone(),
            sources: self.sources.clone(),
            options: InterpretOptions::default(),
        };
        me.set_options(options)?;
        Ok(me)
    }

    /// The options in force: `k` is always set here (the knowledge file's fallback applied).
    pub fn options(&self) -> &InterpretOptions {
        &self.options
    }

    /// [`Interpreter::interpret`] from synchronous code. Without an LLM nothing waits, and the
    /// future is driven in place (also inside a runtime); with one, on a current-thread runtime
    /// made for the call (not inside another runtime: `.await` `interpret` there).
    pub fn interpret_blocking(&self, scene: &Scene, instruction: &str) -> Result<Interpretation, InterpretError> {
        self.interpret_blocking_with(scene, instruction, None)
    }

    /// [`Interpreter::interpret_with`] from synchronous code, as [`Interpreter::interpret_blocking`].
    pub fn interpret_blocking_with(
        &self,
        scene: &Scene,
        instruction: &str,
        cancel: Option<pddl::limits::Cancel>,
    ) -> Result<Interpretation, InterpretError> {
        let work = self.interpret_with(scene, instruction, cancel);
        if self.llm.is_none() {
            let mut work = std::pin::pin!(work);
            let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
            if let std::task::Poll::Ready(out) = work.as_mut().poll(&mut cx) {
                return out;
            }
            // Unreachable: no source awaits without an LLM. Finish it properly all the same.
            return block_on(work);
        }
        block_on(work)
    }

    pub async fn interpret(&self, scene: &Scene, instruction: &str) -> Result<Interpretation, InterpretError> {
        self.interpret_with(scene, instruction, None).await
    }

    /// As [`Interpreter::interpret`], with a caller's way to stop its planning (the Python
    /// bindings poll for Ctrl-C in it; an async caller also drops the future). A cancelled plan
    /// is judged as the planner's limit reached.
    pub async fn interpret_with(
        &self,
        scene: &Scene,
        instruction: &str,
        cancel: Option<pddl::limits::Cancel>,
    ) -> Result<Interpretation, InterpretError> {
        let t0 = Instant::now();
        let planner = match cancel {
            Some(c) => std::borrow::Cow::Owned(PlannerConfig { cancel: Some(c), ..self.options.planner.clone() }),
            None => std::borrow::Cow::Borrowed(&self.options.planner),
        };
        scene.validate("scene")?;
        let named = objects::estimate(scene, &self.knowledge);
        let things = vocabulary::things(&named, scene, &self.knowledge, Some(&self.domain));
        let examples = self.draw_examples(scene, instruction);
        let ctx = DomainContext {
            domain: &self.domain,
            characteristics: &self.knowledge.characteristics,
            facts: &self.knowledge.facts,
        };
        let target = Target { scene, named: &named, instruction };
        let ids = examples.iter().map(|e| e.id.clone()).collect();
        let model = self.llm.as_ref().map_or(NO_LLM, |l| l.model_name());
        let mut rec = Recorder::new(self.llm.as_deref(), Trace::new(model, ids, named.clone()));
        let whole = self.options.whole;
        rec.trace.warnings.extend(named.warnings.iter().cloned());

        // The grammar reads the instruction first: its goal, when it is a source, and what it
        // says about the objects' state, which the geometric rules take as evidence.
        let grammar = pattern_goal::estimate(self.knowledge.goal.as_ref(), &things, instruction);
        if let (Err(e), [GoalSource::Grammar]) = (&grammar, self.sources.goal.as_slice()) {
            if !whole {
                return Err(InterpretError::Goal(e.clone()));
            }
        }
        let read = grammar.as_ref().ok();

        // I: the first source that can make it.
        let mut reasons = Vec::new();
        let mut check: Option<InitCheck<'_>> = None;
        let mut init_by = None;
        for &source in self.sources.init.as_slice() {
            match source {
                InitSource::LlmOnly => {}
                _ => match InitCheck::new(&self.knowledge, &self.domain, &things, scene.detections.len(), read, source)
                {
                    Ok(c) => check = Some(c),
                    Err(why) if source == InitSource::Geometry => {
                        reasons.push(format!("geometry: {why}"));
                        continue;
                    }
                    // The LLM's init, unchecked: the cross-check has nothing to go on.
                    Err(why) => rec.trace.warnings.push(format!("init not cross-checked: {why}")),
                },
            }
            init_by = Some(source);
            break;
        }
        let Some(init_by) = init_by else { return Err(InterpretError::NoInit { reasons }) };
        for why in &reasons {
            rec.trace.warnings.push(format!("init_from falls back to `{}` ({why})", init_by.name()));
        }
        if let Some(c) = &check {
            rec.trace.warnings.extend(c.warnings.iter().cloned());
        }
        let geometric_init = check.as_ref().filter(|c| c.policy == InitSource::Geometry).map(|c| c.geometric.to_pddl());

        // G: the grammar's when it read the instruction and is listed first; else the LLM's.
        let goal_by = match (self.sources.goal.as_slice(), &grammar) {
            ([GoalSource::Grammar, ..], Ok(_)) => GoalSource::Grammar,
            _ if self.sources.goal.contains(GoalSource::Llm) => GoalSource::Llm,
            (_, Err(e)) => return Err(InterpretError::Goal(e.clone())),
            _ => GoalSource::Grammar,
        };
        let grammar_goal = read.filter(|_| goal_by == GoalSource::Grammar && !whole);
        if let (GoalSource::Llm, Err(e), true) = (goal_by, &grammar, self.sources.goal.contains(GoalSource::Grammar)) {
            rec.trace.warnings.push(format!("goal_from falls back to `llm` (grammar: {e})"));
        }

        // P = (O, I, G), as many times as there are samples.
        let objects_pddl = named.to_pddl();
        let n = self.options.samples.max(1);
        let samples = ask::Samples {
            n,
            temperature: self.options.temperature.unwrap_or(if n > 1 { SAMPLE_TEMPERATURE } else { 0.0 }),
        };
        let candidates: Vec<Part> = if whole {
            ask::whole::estimate(&mut rec, &ctx, &examples, target, samples).await?
        } else {
            let inits = match &geometric_init {
                Some(text) => vec![Part { text: text.clone(), diagnostics: Vec::new() }],
                None => ask::init::estimate(&mut rec, &ctx, &examples, target, &objects_pddl, samples).await?,
            };
            let goals = match grammar_goal {
                Some(g) => vec![Part { text: g.to_pddl(), diagnostics: Vec::new() }],
                // One init: its goals in one request. Several: each init's own goal.
                None if inits.len() == 1 => {
                    ask::goal::estimate(&mut rec, &ctx, &examples, target, &objects_pddl, &inits[0].text, samples)
                        .await?
                }
                None => {
                    let one = ask::Samples { n: 1, ..samples };
                    let mut goals = Vec::with_capacity(inits.len());
                    for init in &inits {
                        goals.extend(
                            ask::goal::estimate(&mut rec, &ctx, &examples, target, &objects_pddl, &init.text, one)
                                .await?,
                        );
                    }
                    goals
                }
            };
            (0..inits.len().max(goals.len()))
                .map(|i| {
                    let (init, goal) = (&inits[i.min(inits.len() - 1)], &goals[i.min(goals.len() - 1)]);
                    Part {
                        text: assemble(&self.domain.name.text, &objects_pddl, &init.text, &goal.text),
                        diagnostics: init.diagnostics.iter().chain(&goal.diagnostics).cloned().collect(),
                    }
                })
                .collect()
        };
        let llm_made = whole || geometric_init.is_none() || grammar_goal.is_none();
        rec.trace.provenance = provenance(check.as_ref(), grammar_goal, whole);
        let fixed = fixture_details(scene, &named);
        if !fixed.is_empty() {
            let names: Vec<&str> = fixed.iter().filter_map(|d| d.split(' ').nth(1)).collect();
            rec.trace.provenance[0].estimator =
                format!("knowledge rules; boxes from [[fixture]]: {}", names.join(", "));
            rec.trace.provenance[0].details = fixed;
        }
        if let Some(g) = grammar_goal {
            rec.trace.warnings.extend(g.warnings.iter().cloned());
        }
        let estimate_ms = ms(t0);

        // Each P the model writes keeps the parts its sources did not give the model: the
        // geometric init (under `geometry`) and the grammar's goal; its init is cross-checked.
        let keep = |p: String| -> (String, Vec<Disagreement>) {
            let p = match grammar_goal {
                Some(g) => replace_section(&p, "goal", &g.to_pddl()),
                None => p,
            };
            match &check {
                Some(c) => c.apply(&p),
                None => (p, Vec::new()),
            }
        };

        // Corrective re-prompting, where an LLM made a part: judge P, and while it does not plan
        // (or its init disagrees with the boxes), show the model why.
        let judge = Judge {
            domain: &self.domain,
            domain_file: &self.domain_file,
            planner: &planner,
            max_diagnostics: self.options.max_diagnostics,
        };
        // Every sample judged; with several, the chosen one goes on, and CR repairs it only
        // when none plans.
        let mut judged: Vec<_> = candidates
            .into_iter()
            .map(|Part { text, diagnostics }| {
                let (problem, disagreements) = keep(text);
                let (attempt, plan) = judge.judge(0, &problem, diagnostics, disagreements);
                (problem, attempt, plan)
            })
            .collect();
        let mut rounds = if llm_made { self.options.cr_rounds } else { 0 };
        if judged.len() > 1 {
            let scored: Vec<_> =
                judged.iter().map(|(p, attempt, _)| (attempt.clone(), crate::samples::atoms(p))).collect();
            let (best, records, why) = crate::samples::choose(&scored);
            if records[best].verdict == Verdict::Solved {
                rounds = 0;
            }
            rec.trace.samples = records;
            rec.trace.chosen = Some(why);
            judged.swap(0, best);
        }
        let (mut problem, mut attempt, mut plan) = judged.swap_remove(0);
        for round in 1..=rounds {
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
                    let partial = self.finish(problem, attempt, plan, trace, t0, estimate_ms);
                    return Err(InterpretError::LlmDuringRepair { round, error, partial: Box::new(partial) });
                }
            };
            let disagreements;
            (problem, disagreements) = keep(rewritten);
            (attempt, plan) = judge.judge(round, &problem, read, disagreements);
        }
        Ok(self.finish(problem, attempt, plan, rec.trace, t0, estimate_ms))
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

    /// The interpretation whose last judged attempt is `attempt`, its plan validated.
    fn finish(
        &self,
        problem: String,
        attempt: Attempt,
        plan: Option<Plan>,
        mut trace: Trace,
        t0: Instant,
        estimate_ms: f64,
    ) -> Interpretation {
        let t = Instant::now();
        let validation = plan.as_ref().map(|p| refine::validate(&self.domain, &problem, p));
        let timings = Timings { estimate_ms, check_ms: attempt.check_ms, plan_ms: attempt.plan_ms, validate_ms: ms(t) };
        let (verdict, feedback) = (attempt.verdict, attempt.feedback.clone());
        let disagreements = attempt.disagreements.clone();
        trace.attempts.push(attempt);
        trace.total_ms = ms(t0);
        Interpretation { problem, verdict, plan, validation, feedback, disagreements, timings, trace }
    }
}

/// A future run to completion on a current-thread runtime made for it.
fn block_on<F: std::future::Future>(work: F) -> F::Output {
    tokio::runtime::Builder::new_current_thread().enable_all().build().expect("a tokio runtime").block_on(work)
}

/// Which source made each part of P.
fn provenance(check: Option<&InitCheck<'_>>, grammar_goal: Option<&PatternGoal>, whole: bool) -> Vec<Provenance> {
    let llm = |part: &str| Provenance {
        part: part.into(),
        estimator: if whole { "llm (whole problem)".into() } else { "llm".into() },
        details: Vec::new(),
    };
    let init = check.map_or_else(|| llm("init"), |c| c.provenance(whole));
    let goal = match grammar_goal {
        Some(g) => Provenance {
            part: "goal".into(),
            estimator: format!("pattern: {}", g.patterns.join("; ")),
            details: g.patterns.clone(),
        },
        None => llm("goal"),
    };
    vec![Provenance { part: "objects".into(), estimator: "knowledge rules".into(), details: Vec::new() }, init, goal]
}

/// The objects whose box is a knowledge file's fixture, not a detection: `fixture: NAME [x1, y1,
/// x2, y2] (...)` each (pixels, rounded), saying how the box was obtained: the knowledge file's
/// calibrated box, in fractions of the camera's frame, scaled to the image; it is not located in
/// the image, so it holds only for the framing it was calibrated in (issue 20).
fn fixture_details(scene: &Scene, named: &objects::Objects) -> Vec<String> {
    named
        .objects
        .iter()
        .filter_map(|o| {
            let d = &scene.detections[o.detection?];
            (d.source.as_deref() == Some(crate::scene::FIXTURE)).then(|| {
                format!(
                    "fixture: {} {:?} (the knowledge file's calibrated box in the camera's frame, scaled to the image; not located in it)",
                    o.name,
                    d.bbox.map(|v| v.round() as i64)
                )
            })
        })
        .collect()
}

/// P from its three parts.
pub fn assemble(domain: &str, objects: &str, init: &str, goal: &str) -> String {
    let indent = |s: &str| s.trim().lines().map(|l| format!("  {l}")).collect::<Vec<_>>().join("\n");
    format!(
        "(define (problem {domain}-problem)\n  (:domain {domain})\n{}\n{}\n{}\n)\n",
        indent(objects),
        indent(init),
        indent(goal)
    )
}

/// `problem` with its `(:name ...)` section replaced by `text` (unchanged when it has none: the
/// checker then says what is wrong with it).
fn replace_section(problem: &str, name: &str, text: &str) -> String {
    match pddl::extract::extract_section(problem, name) {
        Ok(e) => format!("{}{text}{}", &problem[..e.start], &problem[e.start + e.text.len()..]),
        Err(_) => problem.to_string(),
    }
}
