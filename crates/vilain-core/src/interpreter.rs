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

use crate::estimate::objects::{self, Objects};
use crate::examples::{self, Example};
use crate::knowledge::Knowledge;
use crate::llm::{ChatMessage, ChatModel, ChatRequest, LlmError};
use crate::prompt::{self, DomainContext};
use crate::scene::Scene;
use pddl::planner::{Outcome, Plan, PlannerConfig};
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct InterpretOptions {
    /// Few-shot examples per prompt.
    pub k: usize,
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
    /// At most this many diagnostics go back to the LLM in one repair.
    pub max_diagnostics: usize,
}

impl Default for InterpretOptions {
    fn default() -> Self {
        InterpretOptions {
            k: 3,
            seed: 0,
            cr_rounds: 2,
            cot: true,
            whole: false,
            planner: PlannerConfig { time_limit: Some(Duration::from_secs(10)), ..PlannerConfig::default() },
            exclude_examples: Vec::new(),
            max_diagnostics: 10,
        }
    }
}

impl InterpretOptions {
    /// The defaults for a domain: `k` is the knowledge file's (`[examples] k`) when it sets one.
    pub fn for_knowledge(knowledge: &Knowledge) -> Self {
        let mut options = InterpretOptions::default();
        if let Some(examples) = &knowledge.examples {
            options.k = examples.k;
        }
        options
    }
}

#[derive(Debug, thiserror::Error)]
pub enum InterpretError {
    #[error("domain: {0}")]
    Domain(String),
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
}

/// Where P stands after a round.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// P checks and a plan was found.
    Solved,
    /// P does not read or check (diagnostics), or no PDDL was found in the answer.
    InputErrors,
    /// P checks but has no plan (the planner's explanation).
    Unsolvable,
    /// The planner ran out of time or memory.
    LimitReached,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stage {
    InitialState,
    Goal,
    Whole,
    /// Chain-of-thought: "what part causes this error?"
    Analysis,
    Rewrite,
}

/// One LLM call and what came of it.
#[derive(Clone, Debug, Serialize)]
pub struct Step {
    pub stage: Stage,
    /// 0 for the first attempt, then the CR round.
    pub round: usize,
    pub messages: Vec<ChatMessage>,
    pub answer: String,
    pub elapsed_ms: f64,
    pub prompt_tokens: u32,
    pub completion_tokens: u32,
    pub cached: bool,
}

/// A problem that was judged, and the judgement.
#[derive(Clone, Debug, Serialize)]
pub struct Attempt {
    pub round: usize,
    pub problem: String,
    pub verdict: Verdict,
    /// What the checker or planner said: the text sent back to the LLM in the next round.
    pub feedback: String,
    pub check_ms: f64,
    pub plan_ms: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Trace {
    pub model: String,
    pub examples: Vec<String>,
    pub objects: Objects,
    pub steps: Vec<Step>,
    pub attempts: Vec<Attempt>,
    pub total_ms: f64,
    pub prompt_tokens: u64,
    pub completion_tokens: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Interpretation {
    /// The final P.
    pub problem: String,
    pub verdict: Verdict,
    pub plan: Option<Plan>,
    /// The last feedback (diagnostics or the unsolvability explanation); empty when solved.
    pub feedback: String,
    pub trace: Trace,
}

pub struct Interpreter {
    domain_file: pddl::SourceFile,
    domain: pddl::Domain,
    knowledge: Knowledge,
    pool: Vec<Example>,
    llm: Arc<dyn ChatModel>,
    options: InterpretOptions,
}

impl Interpreter {
    /// Checks the domain, matches it with the knowledge file and loads the example pool.
    pub fn new(
        domain_file: pddl::SourceFile,
        knowledge: Knowledge,
        llm: Arc<dyn ChatModel>,
        options: InterpretOptions,
    ) -> Result<Self, InterpretError> {
        let report = pddl::check_sources(&domain_file, None, pddl::Mode::Strict);
        let errors: Vec<String> = report.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.short()).collect();
        let domain = match (report.domain, errors.is_empty()) {
            (Some(d), true) => d,
            _ => return Err(InterpretError::Domain(errors.join("\n"))),
        };
        if !domain.name.is(&knowledge.domain) {
            return Err(InterpretError::DomainMismatch {
                knowledge: knowledge.domain.clone(),
                domain: domain.name.text.clone(),
            });
        }
        let pool = match knowledge.examples_dir() {
            Some(dir) => examples::load(&dir, &knowledge)?,
            None => Vec::new(),
        };
        Ok(Interpreter { domain_file, domain, knowledge, pool, llm, options })
    }

    pub fn examples(&self) -> &[Example] {
        &self.pool
    }

    pub fn domain(&self) -> &pddl::Domain {
        &self.domain
    }

    pub async fn interpret(&self, scene: &Scene, instruction: &str) -> Result<Interpretation, InterpretError> {
        let t0 = Instant::now();
        let named = objects::estimate(scene, &self.knowledge);
        // The target itself is never its own example, named or not: an example with the same
        // instruction and the same boxes is the target.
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
        let examples = examples::draw(&self.pool, self.options.k.max(1), self.options.seed, &exclude);
        let ctx = DomainContext {
            domain: &self.domain,
            characteristics: &self.knowledge.characteristics,
            facts: &self.knowledge.facts,
        };
        let mut trace = Trace {
            model: self.llm.model_name().to_string(),
            examples: examples.iter().map(|e| e.id.clone()).collect(),
            objects: named.clone(),
            steps: Vec::new(),
            attempts: Vec::new(),
            total_ms: 0.0,
            prompt_tokens: 0,
            completion_tokens: 0,
        };

        let objects_pddl = named.to_pddl();
        let target = prompt::Target { scene, named: &named, instruction };
        let (mut problem, mut extract_error) = if self.options.whole {
            let answer = self.ask(&mut trace, Stage::Whole, 0, prompt::whole(&ctx, &examples, target)).await?;
            match pddl::extract::extract_definition(&answer, pddl::extract::Want::Problem) {
                Ok(e) => (e.text, None),
                Err(d) => (String::new(), Some(d.message)),
            }
        } else {
            let answer = self
                .ask(
                    &mut trace,
                    Stage::InitialState,
                    0,
                    prompt::initial_state(&ctx, &examples, &objects_pddl, scene, &named),
                )
                .await?;
            let (init, init_err) = section(&answer, "init");
            let init = self.with_facts(&init, &named);
            let answer = self
                .ask(&mut trace, Stage::Goal, 0, prompt::goal(&ctx, &examples, instruction, &objects_pddl, &init))
                .await?;
            let (goal, goal_err) = section(&answer, "goal");
            let err = [init_err, goal_err].into_iter().flatten().collect::<Vec<_>>();
            (assemble(&self.domain.name.text, &objects_pddl, &init, &goal), (!err.is_empty()).then(|| err.join("\n")))
        };

        let mut round = 0;
        let (mut verdict, mut feedback, mut plan) = self.judge(&mut trace, round, &problem, extract_error.take());
        while verdict != Verdict::Solved && round < self.options.cr_rounds {
            round += 1;
            let shown =
                if problem.trim().is_empty() { "(no PDDL problem could be read from the answer)" } else { &problem };
            let mut conversation = prompt::repair(&ctx, &examples, target, shown, &feedback, self.options.cot);
            if self.options.cot {
                let analysis = self.ask(&mut trace, Stage::Analysis, round, conversation.clone()).await?;
                conversation = prompt::rewrite(conversation, &analysis);
            }
            let answer = self.ask(&mut trace, Stage::Rewrite, round, conversation).await?;
            match pddl::extract::extract_definition(&answer, pddl::extract::Want::Problem) {
                Ok(e) => {
                    problem = e.text;
                    (verdict, feedback, plan) = self.judge(&mut trace, round, &problem, None);
                }
                Err(d) => {
                    // The old P stays; the model is told its answer held none.
                    (verdict, feedback, plan) = self.judge(&mut trace, round, &problem, Some(d.message));
                }
            }
        }
        trace.total_ms = ms(t0);
        let feedback = if verdict == Verdict::Solved { String::new() } else { feedback };
        Ok(Interpretation { problem, verdict, plan, feedback, trace })
    }

    async fn ask(
        &self,
        trace: &mut Trace,
        stage: Stage,
        round: usize,
        messages: Vec<ChatMessage>,
    ) -> Result<String, LlmError> {
        let t = Instant::now();
        let req = ChatRequest::new(messages);
        let reply = self.llm.complete(&req).await?;
        trace.prompt_tokens += u64::from(reply.prompt_tokens);
        trace.completion_tokens += u64::from(reply.completion_tokens);
        trace.steps.push(Step {
            stage,
            round,
            messages: req.messages,
            answer: reply.content.clone(),
            elapsed_ms: ms(t),
            prompt_tokens: reply.prompt_tokens,
            completion_tokens: reply.completion_tokens,
            cached: reply.cached,
        });
        Ok(reply.content)
    }

    /// Checks P, plans it, and says what to tell the LLM if it failed.
    fn judge(
        &self,
        trace: &mut Trace,
        round: usize,
        problem: &str,
        extract_error: Option<String>,
    ) -> (Verdict, String, Option<Plan>) {
        let t = Instant::now();
        let mut attempt = |verdict, feedback: String, check_ms, plan_ms| {
            trace.attempts.push(Attempt {
                round,
                problem: problem.to_string(),
                verdict,
                feedback: feedback.clone(),
                check_ms,
                plan_ms,
            });
            feedback
        };
        if let Some(msg) = extract_error {
            return (Verdict::InputErrors, attempt(Verdict::InputErrors, msg, 0.0, 0.0), None);
        }
        let file = pddl::SourceFile::new("problem.pddl", problem);
        // The domain was parsed and checked once, in `new`: only the problem is read here.
        let parsed = pddl::parse_problem(&file);
        let mut diagnostics = parsed.diagnostics;
        if let Some(p) = &parsed.value {
            diagnostics.extend(pddl::check::check_problem(
                &self.domain,
                &self.domain_file,
                p,
                &file,
                pddl::Mode::Strict,
            ));
        }
        let check_ms = ms(t);
        let errors: Vec<&pddl::Diagnostic> = diagnostics.iter().filter(|d| d.is_error()).collect();
        let p = match &parsed.value {
            Some(p) if errors.is_empty() => p,
            _ => {
                let shown: Vec<String> = errors
                    .iter()
                    .take(self.options.max_diagnostics)
                    .map(|d| d.render(false).trim_end().to_string())
                    .collect();
                let mut text = shown.join("\n");
                let more = errors.len() - shown.len();
                if more > 0 {
                    text.push_str(&format!("\n... and {more} more errors"));
                }
                return (Verdict::InputErrors, attempt(Verdict::InputErrors, text, check_ms, 0.0), None);
            }
        };
        let t = Instant::now();
        let result = pddl::planner::plan(&self.domain, p, &self.options.planner);
        let plan_ms = ms(t);
        match result {
            Err(e) => (Verdict::InputErrors, attempt(Verdict::InputErrors, e.to_string(), check_ms, plan_ms), None),
            Ok(r) => match r.outcome {
                Outcome::Solved(plan) => {
                    attempt(Verdict::Solved, String::new(), check_ms, plan_ms);
                    (Verdict::Solved, String::new(), Some(plan))
                }
                Outcome::Unsolvable(why) => {
                    (Verdict::Unsolvable, attempt(Verdict::Unsolvable, why.to_string(), check_ms, plan_ms), None)
                }
                Outcome::LimitReached { limit } => {
                    let text = format!("the planner found no plan before a limit was reached ({limit:?})");
                    (Verdict::LimitReached, attempt(Verdict::LimitReached, text, check_ms, plan_ms), None)
                }
            },
        }
    }

    /// The knowledge file's always-true facts, added where the LLM left them out and their
    /// objects exist.
    fn with_facts(&self, init: &str, named: &Objects) -> String {
        let norm = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ").to_ascii_lowercase();
        let have = norm(init);
        let missing: Vec<&String> = self
            .knowledge
            .facts
            .iter()
            .filter(|f| !have.contains(&norm(f)))
            .filter(|f| {
                f.trim_matches(|c| c == '(' || c == ')')
                    .split_whitespace()
                    .skip(1)
                    .all(|arg| named.objects.iter().any(|o| o.name.eq_ignore_ascii_case(arg)))
            })
            .collect();
        if missing.is_empty() {
            return init.to_string();
        }
        let body = init.trim_end().strip_suffix(')').unwrap_or(init);
        let mut out = body.to_string();
        for f in missing {
            out.push_str("\n    ");
            out.push_str(f.trim());
        }
        out.push(')');
        out
    }
}

/// A section out of an answer, or an empty one and the reason.
fn section(answer: &str, name: &str) -> (String, Option<String>) {
    match pddl::extract::extract_section(answer, name) {
        Ok(e) => (e.text, None),
        Err(d) => (format!("(:{name})"), Some(format!("the {name} answer: {}", d.message))),
    }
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

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}
