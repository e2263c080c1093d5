//! The offline chain on one ProDG problem, no LLM and no model weights: boxes → objects →
//! initial state (geometry) → goal (instruction grammar) → plan → validator.
//!
//!     cargo run --release -p vilain-core --example offline_chain -- data/prodg/hanoi 1 ["INSTRUCTION"]
//!
//! Run from the repository root (the knowledge file is `knowledge/<domain>.toml`). Prints which
//! estimator made each part, the problem, the plan and the validator's verdict.
//! Exit status 0 when a plan was found and validated, 1 otherwise.

use std::path::PathBuf;
use std::process::ExitCode;
use vilain_core::{InterpretOptions, Interpreter, Knowledge, Scene};

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "data/prodg/cooking".into()));
    let n = args.next().unwrap_or_else(|| "1".into());
    let name = dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let read = |p: PathBuf| std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()));
    let mut run = || -> Result<bool, String> {
        let domain =
            pddl::SourceFile::new(dir.join("domain.pddl").display().to_string(), read(dir.join("domain.pddl"))?);
        let knowledge_path = PathBuf::from(format!("knowledge/{name}.toml"));
        let knowledge = Knowledge::load(&knowledge_path).map_err(|e| e.to_string())?;
        let scene = Scene::load(&dir.join(format!("annotated_bboxes/problem{n}.json"))).map_err(|e| e.to_string())?;
        let instruction = match args.next() {
            Some(text) => text,
            None => read(dir.join(format!("instructions/problem{n}.txt")))?,
        };
        println!("instruction: {}", instruction.trim());
        // No LLM: the interpreter's offline configuration.
        let interpreter = Interpreter::new(domain, knowledge, None, InterpretOptions::default())
            .map_err(|e| format!("[{}] {e}", e.code()))?;
        let out = interpreter.interpret_blocking(&scene, &instruction).map_err(|e| format!("[{}] {e}", e.code()))?;
        for p in &out.trace.provenance {
            println!("{p}");
        }
        for w in &out.trace.warnings {
            println!("warning: {w}");
        }
        println!("\n{}", out.problem);
        match (&out.plan, &out.validation) {
            (Some(plan), Some(v)) => {
                print!("{plan}");
                println!("{}", if v.valid { "plan valid".to_string() } else { format!("plan INVALID: {}", v.message) });
                let t = &out.timings;
                println!(
                    "time: estimate {:.2} ms, check {:.2} ms, plan {:.2} ms, validate {:.2} ms",
                    t.estimate_ms, t.check_ms, t.plan_ms, t.validate_ms
                );
                Ok(v.valid)
            }
            _ => {
                println!("no plan ({:?}): {}", out.verdict, out.feedback);
                Ok(false)
            }
        }
    };
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
