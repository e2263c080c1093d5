//! What a robot stack embeds: one perception [`Session`] and one [`Interpreter`] (no LLM), fed
//! frame after frame: camera image → detections → PDDL problem → plan → validator.
//!
//!     VILAIN_PYTHON=target/py-test-venv/bin/python \
//!         cargo run --release -p vilain-core --example robot_loop -- data/prodg/hanoi 4
//!
//!     robot_loop [DOMAIN_DIR [N ...]] [--repeat R] [--instruction TEXT]
//!
//! Run from the repository root (the knowledge file is `knowledge/<domain>.toml`). Without a
//! problem number the frames are the domain's 10 observations (`observations/problemN.jpg`, each
//! with its own `instructions/problemN.txt`); `--repeat R` runs R frames over each image given
//! (R over the one image of `data/prodg/hanoi 4`, as a camera watching a still scene would).
//! The default domain is `data/prodg/hanoi`. `VILAIN_PYTHON` names the Python with `vilain.models`
//! and OpenCV (ColorDetector); else `python3`.
//!
//! One line per frame: verdict, plan length, validator, and the ms of detect, interpret and the
//! whole frame. At the end the median per-frame ms of each, warm (the first frame excluded), in a
//! `summary:` line that `bench/frame.py` parses. Exit status 0 only when every frame was solved
//! with a plan the validator accepts, 1 otherwise, 2 on a setup error.
//!
//! Why the session stays loaded: the detector lives in Python (`vilain.models`), in its own
//! process. Starting that process per frame pays Python's start, the imports (OpenCV, numpy) and
//! the models' load every time — about half a second for ColorDetector, seconds for a neural
//! detector's weights — against a few ms of detection. A [`Session`] starts the worker once and
//! then only sends image paths over a pipe, and the [`Interpreter`] parses and checks the domain
//! and knowledge file once; per frame only the work that depends on the image is left.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use vilain_core::perception::{PerceptionOptions, Query, Session};
use vilain_core::{InterpretOptions, Interpreter, Knowledge, Verdict};

struct Frame {
    image: PathBuf,
    instruction: String,
}

struct Args {
    dir: PathBuf,
    problems: Vec<String>,
    repeat: usize,
    instruction: Option<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args { dir: PathBuf::from("data/prodg/hanoi"), problems: Vec::new(), repeat: 1, instruction: None };
    let mut it = std::env::args().skip(1);
    let mut dir = None;
    while let Some(a) = it.next() {
        match a.as_str() {
            "--repeat" => {
                let v = it.next().ok_or("--repeat needs a number")?;
                args.repeat =
                    v.parse().ok().filter(|&r| r > 0).ok_or(format!("--repeat {v}: not a positive number"))?;
            }
            "--instruction" => args.instruction = Some(it.next().ok_or("--instruction needs a text")?),
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            _ if dir.is_none() => dir = Some(PathBuf::from(a)),
            _ => args.problems.push(a),
        }
    }
    if let Some(d) = dir {
        args.dir = d;
    }
    Ok(args)
}

fn read(p: &Path) -> Result<String, String> {
    std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))
}

fn median(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        (v[m - 1] + v[m]) / 2.0
    }
}

fn run() -> Result<bool, String> {
    let args = parse_args()?;
    let dir = &args.dir;
    let name = dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let problems: Vec<String> =
        if args.problems.is_empty() { (1..=10).map(|n| n.to_string()).collect() } else { args.problems.clone() };
    let mut frames = Vec::new();
    for n in &problems {
        let instruction = match &args.instruction {
            Some(text) => text.clone(),
            None => read(&dir.join(format!("instructions/problem{n}.txt")))?,
        };
        for _ in 0..args.repeat {
            frames.push(Frame {
                image: dir.join(format!("observations/problem{n}.jpg")),
                instruction: instruction.clone(),
            });
        }
    }

    // Loaded once: the domain and knowledge (parsed and checked), the detector worker.
    let t0 = Instant::now();
    let domain_path = dir.join("domain.pddl");
    let domain = pddl::SourceFile::new(domain_path.display().to_string(), read(&domain_path)?);
    let knowledge = Knowledge::load(Path::new(&format!("knowledge/{name}.toml"))).map_err(|e| e.to_string())?;
    let query = Query::from_knowledge(&knowledge);
    let interpreter = Interpreter::new(domain, knowledge, None, InterpretOptions::default())
        .map_err(|e| format!("[{}] {e}", e.code()))?;
    let setup_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t0 = Instant::now();
    let mut session = Session::start(&PerceptionOptions::default()).map_err(|e| format!("[{}] {e}", e.code()))?;
    let start_ms = t0.elapsed().as_secs_f64() * 1e3;
    println!(
        "{name}: {} frames; interpreter ready in {setup_ms:.1} ms, detector worker (pid {}) in {start_ms:.0} ms",
        frames.len(),
        session.pid().map_or("?".into(), |p| p.to_string())
    );

    let (mut detect_ms, mut interpret_ms, mut frame_ms) = (Vec::new(), Vec::new(), Vec::new());
    let mut all_ok = true;
    for (i, frame) in frames.iter().enumerate() {
        let t0 = Instant::now();
        let detected = session.detect(&frame.image, &query);
        let t1 = Instant::now();
        let result = detected.as_ref().map_err(|e| format!("detect [{}] {e}", e.code())).and_then(|d| {
            interpreter
                .interpret_blocking(&d.scene, &frame.instruction)
                .map_err(|e| format!("interpret [{}] {e}", e.code()))
        });
        let t2 = Instant::now();
        let (d, n, f) = ((t1 - t0).as_secs_f64() * 1e3, (t2 - t1).as_secs_f64() * 1e3, (t2 - t0).as_secs_f64() * 1e3);
        let image = frame.image.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let status = match &result {
            Ok(out) => {
                let steps = out.plan.as_ref().map_or("-".into(), |p| p.steps.len().to_string());
                let validator = match &out.validation {
                    Some(v) if v.valid => "valid".to_string(),
                    Some(v) => format!("INVALID ({})", v.message),
                    None => "-".into(),
                };
                let ok = out.verdict == Verdict::Solved && out.validation.as_ref().is_some_and(|v| v.valid);
                all_ok &= ok;
                format!("{:?}, plan {steps} steps, validator {validator}", out.verdict)
            }
            Err(e) => {
                all_ok = false;
                format!("error: {e}")
            }
        };
        println!("frame {:>3} {image}: {status}; detect {d:.2} ms, interpret {n:.2} ms, frame {f:.2} ms", i + 1);
        if i > 0 {
            detect_ms.push(d);
            interpret_ms.push(n);
            frame_ms.push(f);
        }
    }
    println!(
        "summary: warm frames {} (first excluded), median detect {:.2} ms, interpret {:.2} ms, frame {:.2} ms; \
         worker starts {}; all solved and valid: {all_ok}",
        frame_ms.len(),
        median(&detect_ms),
        median(&interpret_ms),
        median(&frame_ms),
        session.starts()
    );
    Ok(all_ok)
}

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
