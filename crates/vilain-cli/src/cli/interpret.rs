//! `vilain interpret`: instruction + scene → PDDL problem, plan and verdict, through an LLM.

use super::exit::{self, ExitStatus};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;
use vilain_core::interpreter::{InterpretOptions, Interpreter};
use vilain_core::knowledge::Knowledge;
use vilain_core::llm::{CacheMode, LlmClient, LlmConfig};
use vilain_core::output::OutputDir;
use vilain_core::scene::Scene;

#[derive(clap::Args)]
#[command(
    about = "Write a PDDL problem for an instruction and a scene with an LLM, repair it, and plan it",
    after_help = super::exit::after_table("LLM: any OpenAI-compatible Chat Completions server. The URL comes from --llm-url or \
OPENAI_BASE_URL, the key from OPENAI_API_KEY, the model from --model or OPENAI_MODEL.")
)]
pub struct Args {
    /// The PDDL domain.
    #[arg(long)]
    domain: PathBuf,
    /// The domain knowledge file (TOML), e.g. knowledge/cooking.toml.
    #[arg(long)]
    knowledge: PathBuf,
    /// Detected boxes (ProDG `annotated_bboxes` JSON, or vilain's `{"detections": [...]}`).
    #[arg(long, conflicts_with = "image", required_unless_present = "image")]
    detections: Option<PathBuf>,
    /// A camera image (needs a detector; see the message this gives).
    #[arg(long)]
    image: Option<PathBuf>,
    /// The instruction L, e.g. "Slice the carrot and put it in the bowl".
    #[arg(long)]
    instruction: String,
    /// Chat Completions base URL (overrides OPENAI_BASE_URL).
    #[arg(long)]
    llm_url: Option<String>,
    /// Model name (overrides OPENAI_MODEL).
    #[arg(long)]
    model: Option<String>,
    /// Seconds one LLM request may take before it is retried (default 120, or VILAIN_LLM_TIMEOUT).
    #[arg(long, value_name = "S", value_parser = seconds)]
    request_timeout: Option<Duration>,
    /// Seconds one LLM call may take, retries and waits included (or VILAIN_LLM_DEADLINE).
    #[arg(long, value_name = "S", value_parser = seconds)]
    deadline: Option<Duration>,
    /// Corrective re-prompting rounds.
    #[arg(long, default_value_t = InterpretOptions::default().cr_rounds)]
    cr: usize,
    /// No chain-of-thought question before a rewrite.
    #[arg(long)]
    no_cot: bool,
    /// ViLaIn-whole: one prompt writes the whole problem.
    #[arg(long)]
    whole: bool,
    /// Few-shot examples per prompt (default: the knowledge file's, else 3).
    #[arg(long)]
    k: Option<usize>,
    /// Seed for drawing the examples.
    #[arg(long, default_value_t = InterpretOptions::default().seed)]
    seed: u64,
    /// An example id never to draw (repeatable), e.g. the target's own `problem3`.
    #[arg(long = "exclude-example")]
    exclude_examples: Vec<String>,
    /// Planner time limit per attempt, in seconds.
    #[arg(long, default_value = "10", value_name = "S", value_parser = super::args::positive_seconds)]
    time_limit: Duration,
    /// Cache LLM responses in this folder (replayable, free to repeat).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// How the cache is used.
    #[arg(long, value_enum)]
    cache_mode: Option<CacheModeArg>,
    /// Write problem.pddl, plan and trace.json into this folder.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print one JSON object on stdout instead of the text report.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum CacheModeArg {
    Off,
    ReadWrite,
    Record,
    Replay,
}

pub fn run(args: Args) -> ExitCode {
    if let Some(image) = &args.image {
        errln!(
            "error: no detector is installed, so `--image {}` cannot be read. The detector and captioner \
             (Grounding DINO, BLIP-2) come with the Python package `vilain_models`; until then pass the \
             boxes with `--detections BOXES.json`.",
            image.display()
        );
        return ExitCode::from(exit::USAGE);
    }
    let mut builder = LlmConfig::builder_from_env().cli_overrides(args.llm_url.as_deref(), args.model.as_deref());
    if let Some(t) = args.request_timeout {
        builder = builder.request_timeout(t);
    }
    if let Some(t) = args.deadline {
        builder = builder.deadline(t);
    }
    if let Some(dir) = &args.cache {
        builder = builder.cache_dir(dir);
    }
    if let Some(mode) = args.cache_mode {
        builder = builder.cache_mode(match mode {
            CacheModeArg::Off => CacheMode::Off,
            CacheModeArg::ReadWrite => CacheMode::ReadWrite,
            CacheModeArg::Record => CacheMode::Record,
            CacheModeArg::Replay => CacheMode::Replay,
        });
    }
    let client = match builder.build().and_then(LlmClient::new) {
        Ok(c) => c,
        Err(e) => {
            errln!(
                "error: {e}\nConfigure an LLM with --llm-url URL --model NAME, or the environment: \
                 OPENAI_BASE_URL (any OpenAI-compatible server: OpenAI, vLLM, Ollama, llama.cpp), \
                 OPENAI_API_KEY, OPENAI_MODEL."
            );
            return ExitCode::from(exit::USAGE);
        }
    };
    let domain = match super::read_source(&args.domain, "domain") {
        Err(code) => return code,
        Ok(Err(d)) => {
            errln!("{}", d.render(false));
            return ExitCode::from(exit::USAGE);
        }
        Ok(Ok(src)) => src,
    };
    let knowledge = match Knowledge::load(&args.knowledge) {
        Ok(k) => k,
        Err(e) => {
            errln!("error: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    let detections = args.detections.as_ref().expect("clap: --detections or --image");
    let scene = match Scene::load(detections) {
        Ok(s) => s,
        Err(e) => {
            errln!("error: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    let mut options = InterpretOptions {
        // None: the library falls back to the knowledge file's k, then its default.
        k: args.k,
        cr_rounds: args.cr,
        cot: !args.no_cot,
        whole: args.whole,
        seed: args.seed,
        exclude_examples: args.exclude_examples.clone(),
        ..InterpretOptions::default()
    };
    options.planner.time_limit = Some(args.time_limit);
    let interpreter = match Interpreter::new(domain, knowledge, Arc::new(client), options) {
        Ok(i) => i,
        Err(e) => {
            errln!("error: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    // Checked before any LLM call: a destination that cannot take the results costs nothing.
    let out_dir = match args.out.as_deref().map(OutputDir::prepare).transpose() {
        Ok(d) => d,
        Err(e) => {
            errln!("error: --out: {e}");
            return ExitCode::from(exit::USAGE);
        }
    };
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("a tokio runtime");
    let out = match runtime.block_on(interpreter.interpret(&scene, &args.instruction)) {
        Ok(o) => o,
        Err(e) => {
            errln!("error: {e}");
            return ExitCode::from(exit::LLM);
        }
    };
    // A folder that fails now does not cost the result: it is still printed, then exit 4.
    let out_failed = match out_dir.map(|d| d.commit(&out)) {
        Some(Err(e)) => {
            errln!("error: --out: {e}");
            true
        }
        _ => false,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&out.to_json()).expect("plain data serializes"));
    } else {
        outln!("{}", out.problem.trim_end());
        if let Some(plan) = &out.plan {
            outln!("\n; plan\n{plan}");
        }
        if !out.feedback.is_empty() {
            errln!("{}", out.feedback);
        }
        errln!(
            "verdict: {:?} after {} LLM call(s), {} CR round(s), {:.0} ms",
            out.verdict,
            out.trace.steps.len(),
            out.rounds(),
            out.trace.total_ms
        );
    }
    if out_failed {
        return ExitCode::from(exit::OUTPUT);
    }
    ExitStatus::from(out.verdict).into()
}

fn seconds(s: &str) -> Result<Duration, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v < 1e9 => Ok(Duration::from_secs_f64(v)),
        _ => Err(format!("`{s}` is not a positive number of seconds")),
    }
}
