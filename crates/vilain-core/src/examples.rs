//! The few-shot example pool: solved problems with their instructions and boxes, laid out as
//! ProDG is (`problems/problemN.pddl`, `instructions/problemN.txt`,
//! `annotated_bboxes/problemN.json`), and the seeded draw of k of them for a prompt.

use crate::estimate::objects::{self, Objects};
use crate::knowledge::Knowledge;
use crate::scene::Scene;
use rand::seq::index::sample;
use rand::SeedableRng;
use std::path::Path;

#[derive(Clone, Debug)]
pub struct Example {
    /// `problem3`.
    pub id: String,
    pub instruction: String,
    pub scene: Scene,
    /// The example's boxes named by the same rules as the target's, so that the labels in the
    /// prompt mean the same thing in the examples and in the question.
    pub named: Objects,
    /// The solved problem, whole, and its three parts (canonical PDDL).
    pub problem: String,
    pub objects: String,
    pub init: String,
    pub goal: String,
}

#[derive(Debug, thiserror::Error)]
pub enum ExamplesError {
    #[error("cannot read example folder `{path}`: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("example `{id}` in `{dir}`: {message}")]
    Bad { id: String, dir: String, message: String },
    /// An example problem that does not check against the domain: it would teach the model
    /// the mistake.
    #[error("example `{id}` does not fit the domain:\n{}", .diagnostics.iter().map(|d| d.short()).collect::<Vec<_>>().join("\n"))]
    Invalid { id: String, diagnostics: Vec<pddl::Diagnostic> },
}

/// Loads every `problems/*.pddl` that has its instruction and boxes beside it.
pub fn load(dir: &Path, knowledge: &Knowledge) -> Result<Vec<Example>, ExamplesError> {
    let io = |source| ExamplesError::Io { path: dir.display().to_string(), source };
    let mut ids: Vec<String> = std::fs::read_dir(dir.join("problems"))
        .map_err(io)?
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.strip_suffix(".pddl").map(str::to_string))
        .collect();
    // problem2 before problem10.
    ids.sort_by_key(|id| {
        (id.trim_start_matches(|c: char| !c.is_ascii_digit()).parse::<u64>().unwrap_or(u64::MAX), id.clone())
    });
    let mut out = Vec::new();
    for id in ids {
        let bad = |message: String| ExamplesError::Bad { id: id.clone(), dir: dir.display().to_string(), message };
        let read = |p: &Path| pddl::input::read_text(p).map_err(|e| bad(format!("{}: {e}", p.display())));
        let instruction_path = dir.join("instructions").join(format!("{id}.txt"));
        let boxes_path = dir.join("annotated_bboxes").join(format!("{id}.json"));
        if !instruction_path.exists() || !boxes_path.exists() {
            continue;
        }
        let problem_path = dir.join("problems").join(format!("{id}.pddl"));
        let text = read(&problem_path)?;
        let src = pddl::SourceFile::new(problem_path.display().to_string(), text);
        let problem = pddl::parse_problem(&src).ok().map_err(|d| {
            bad(d.iter().find(|d| d.is_error()).map(|d| d.short()).unwrap_or_else(|| "unreadable problem".into()))
        })?;
        let scene =
            Scene::from_json(&read(&boxes_path)?, &boxes_path.display().to_string()).map_err(|e| bad(e.to_string()))?;
        let goal = problem.goal.as_ref().map(pddl::print::goal_section).unwrap_or_else(|| "(:goal (and))".into());
        out.push(Example {
            instruction: read(&instruction_path)?.trim().to_string(),
            named: objects::estimate(&scene, knowledge),
            scene,
            objects: pddl::print::objects_section(&problem.objects),
            init: pddl::print::init_section(&problem.init),
            goal,
            problem: pddl::print::problem_to_string(&problem),
            id,
        });
    }
    Ok(out)
}

/// Checks every example problem against the domain (strictly), before any LLM call.
pub fn check(pool: &[Example], domain: &pddl::Domain, domain_file: &pddl::SourceFile) -> Result<(), ExamplesError> {
    for e in pool {
        let file = pddl::SourceFile::new(format!("{}.pddl", e.id), e.problem.as_str());
        let parsed = pddl::parse_problem(&file);
        let mut found = parsed.diagnostics;
        if let Some(p) = &parsed.value {
            found.extend(pddl::check::check_problem(domain, domain_file, p, &file, pddl::Mode::Strict));
        }
        let errors: Vec<pddl::Diagnostic> = found.into_iter().filter(|d| d.is_error()).collect();
        if !errors.is_empty() {
            return Err(ExamplesError::Invalid { id: e.id.clone(), diagnostics: errors });
        }
    }
    Ok(())
}

/// `k` examples drawn by `seed`, never the ones in `exclude`, in pool order. The same seed and
/// pool give the same draw on every machine (ChaCha8 is specified, not platform-dependent).
pub fn draw<'a>(pool: &'a [Example], k: usize, seed: u64, exclude: &[&str]) -> Vec<&'a Example> {
    let eligible: Vec<&Example> = pool.iter().filter(|e| !exclude.contains(&e.id.as_str())).collect();
    let k = k.min(eligible.len());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut picked: Vec<usize> = sample(&mut rng, eligible.len(), k).into_vec();
    picked.sort_unstable();
    picked.into_iter().map(|i| eligible[i]).collect()
}
