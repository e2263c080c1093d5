//! What `vilain` reads: only regular files, at most `--max-input-mb`. A FIFO given as a domain,
//! problem, knowledge or detections file used to hang forever, and `score` read a problem linked
//! to `/dev/zero` until memory ran out (issue 23); each is now a prompt, named error.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("inputs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fifo(dir: &Path, name: &str) -> PathBuf {
    let p = dir.join(name);
    assert!(Command::new("mkfifo").arg(&p).status().unwrap().success());
    p
}

/// `vilain ARGS` from the checkout's root, with no stdin.
fn vilain(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_vilain"));
    c.args(args).current_dir(root()).stdin(Stdio::null());
    c
}

/// Runs `vilain ARGS`, killed (and the test failed) if it takes more than 20 s: a hang is the bug.
fn run(args: &[&str]) -> Output {
    let mut child = vilain(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("vilain {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const DOMAIN: &str = "data/prodg/hanoi/domain.pddl";
const PROBLEM: &str = "data/prodg/hanoi/problems/problem1.pddl";

#[test]
fn a_fifo_is_refused_at_once_wherever_a_file_is_read() {
    let dir = scratch("fifo");
    let f = fifo(&dir, "input");
    let f = f.to_str().unwrap();
    let cases: [Vec<&str>; 6] = [
        vec!["check", f],
        vec!["check", DOMAIN, f],
        vec!["plan", DOMAIN, f],
        vec!["interpret", "--domain", DOMAIN, "--knowledge", f, "--detections", "x.json", "--instruction", "x"],
        vec![
            "interpret",
            "--domain",
            DOMAIN,
            "--knowledge",
            "knowledge/hanoi.toml",
            "--detections",
            f,
            "--instruction",
            "x",
        ],
        vec![
            "interpret",
            "--domain",
            f,
            "--knowledge",
            "knowledge/hanoi.toml",
            "--detections",
            f,
            "--instruction",
            "x",
        ],
    ];
    for args in cases {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("a FIFO: only a regular file is read"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn score_names_a_problem_linked_to_a_device_and_goes_on() {
    let dir = scratch("score-dev-zero");
    for n in 1..=10 {
        let src = root().join(format!("data/prodg/hanoi/problems/problem{n}.pddl"));
        let dst = dir.join(format!("problem{n}.pddl"));
        if n == 3 {
            std::os::unix::fs::symlink("/dev/zero", &dst).unwrap();
        } else {
            std::fs::copy(src, dst).unwrap();
        }
    }
    let gen = dir.to_str().unwrap();
    let o = run(&["score", "--data", "data/prodg", "--domain", "hanoi", "--generated", gen, "--repeat", "1", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let row = &v["rows"][2];
    assert_eq!((row["k"].as_u64(), row["syntax_ok"].as_bool()), (Some(3), Some(false)), "{row}");
    assert_eq!(row["codes"], serde_json::json!(["unreadable-file"]), "{row}");
    assert_eq!(v["metrics"]["r_syntax"], 0.9);
}

/// Files named like generated problems that the numbering leaves out used to be skipped without a
/// word (issue 23): a `--repeat` too small then pairs generations with the wrong ground truth.
#[test]
fn score_names_every_problem_file_it_does_not_score() {
    let dir = scratch("score-ignored");
    for n in 1..=10 {
        std::fs::copy(
            root().join(format!("data/prodg/hanoi/problems/problem{n}.pddl")),
            dir.join(format!("problem{n}.pddl")),
        )
        .unwrap();
    }
    for extra in ["problem0.pddl", "problem01.pddl", "problem007.pddl", "problem11.pddl", "problemX.pddl", "notes.pddl"]
    {
        std::fs::copy(root().join(PROBLEM), dir.join(extra)).unwrap();
    }
    let gen = dir.to_str().unwrap();
    let o = run(&["score", "--data", "data/prodg", "--domain", "hanoi", "--generated", gen, "--repeat", "1", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let files: Vec<&str> = v["ignored"].as_array().unwrap().iter().map(|i| i["file"].as_str().unwrap()).collect();
    // By hand: the names of the form problem<digits>.pddl outside problem1 .. problem10.
    assert_eq!(files, ["problem0.pddl", "problem007.pddl", "problem01.pddl", "problem11.pddl"]);
    assert_eq!(v["metrics"]["counts"]["problems"], 10);
    let err = stderr(&o);
    assert!(err.contains("warning: generated `problem01.pddl` not scored: a leading zero"), "{err}");
    assert!(
        err.contains("`problem11.pddl` not scored: past the last generation, problem10.pddl (10 ground-truth problems x --repeat 1)"),
        "{err}"
    );
}

#[test]
fn max_input_mb_bounds_what_is_read() {
    let dir = scratch("limit");
    let big = dir.join("big.pddl");
    let mut text = std::fs::read_to_string(root().join(PROBLEM)).unwrap();
    text.push_str(&format!("\n;{}\n", "x".repeat(2 << 20)));
    std::fs::write(&big, text).unwrap();
    let big = big.to_str().unwrap();
    let o = run(&["--max-input-mb", "1", "check", DOMAIN, big]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("larger than the input limit of 1 MiB (raise it with --max-input-mb)"),
        "{}",
        stderr(&o)
    );
    // The default limit reads it, and the comment makes no difference.
    let o = run(&["check", DOMAIN, big]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(&["--max-input-mb", "0", "check", DOMAIN, big]);
    assert_eq!(o.status.code(), Some(2), "0 MiB is no limit: {}", stderr(&o));
}

/// A PNG whose header declares `w` x `h` pixels, with no pixel data: what a decompression bomb
/// looks like before it is decoded.
fn png_header(w: u32, h: u32) -> Vec<u8> {
    let mut b = b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR".to_vec();
    b.extend(w.to_be_bytes());
    b.extend(h.to_be_bytes());
    b.extend([8, 2, 0, 0, 0, 0, 0, 0, 0]); // depth, colour type, methods, a CRC nobody reads first
    b
}

#[test]
fn an_image_is_checked_before_anything_decodes_it() {
    let dir = scratch("images");
    let bomb = dir.join("bomb.png");
    std::fs::write(&bomb, png_header(15000, 15000)).unwrap();
    let empty = dir.join("empty.jpg");
    std::fs::write(&empty, b"").unwrap();
    let fifo = fifo(&dir, "fifo.jpg");
    let base = ["interpret", "--offline", "--domain", DOMAIN, "--knowledge", "knowledge/hanoi.toml"];
    let cases = [
        (
            bomb.clone(),
            "the header declares 15000x15000 = 225000000 pixels, more than the limit of 64000000 (--max-pixels)",
        ),
        (empty, "an empty file, not an image"),
        (fifo, "not a regular file (a folder, a FIFO or a device)"),
        (dir.clone(), "not a regular file (a folder, a FIFO or a device)"),
    ];
    for (image, says) in cases {
        let image = image.to_str().unwrap();
        let o = run(&[&base[..], &["--image", image, "--instruction", "Move all disks to peg 3"]].concat());
        assert_eq!(o.status.code(), Some(2), "{image}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{image}: {}", stderr(&o));
    }
    // The limit is the option's: a 1-pixel limit refuses a 512x512 photo.
    let photo = root().join("data/prodg/hanoi/observations/problem1.jpg");
    let o =
        run(&[&base[..], &["--image", photo.to_str().unwrap(), "--max-pixels", "1", "--instruction", "x"]].concat());
    assert!(stderr(&o).contains("512x512 = 262144 pixels, more than the limit of 1 (--max-pixels)"), "{}", stderr(&o));
}

#[test]
fn repeat_has_one_bound_for_score_and_eval() {
    // 4294967295 once made `score` allocate 9.6 TB and abort (exit 134); the bound is the core's.
    let bound = vilain_core::eval::MAX_REPEAT.to_string();
    let over = (vilain_core::eval::MAX_REPEAT + 1).to_string();
    for repeat in ["4294967295", over.as_str()] {
        let score = ["score", "--data", "data/prodg", "--domain", "hanoi", "--generated", "data/prodg/hanoi/problems"];
        let o = run(&[&score[..], &["--repeat", repeat]].concat());
        assert_eq!(o.status.code(), Some(2), "{repeat}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("1..={bound}")), "{}", stderr(&o));
        let out = scratch("repeat-eval");
        let eval = ["eval", "--offline", "--data", "data/prodg", "--domain", "hanoi", "--out", out.to_str().unwrap()];
        let o = run(&[&eval[..], &["--repeat", repeat]].concat());
        assert_eq!(o.status.code(), Some(2), "{repeat}: {}", stderr(&o));
    }
    // The library refuses what the CLI cannot pass.
    let options = vilain_core::eval::ScoreOptions { repeat: vilain_core::eval::MAX_REPEAT + 1, ..Default::default() };
    let e = vilain_core::eval::score_dir(&root().join("data/prodg"), "hanoi", &root().join("x"), &options).unwrap_err();
    assert!(e.to_string().contains("more than 10000 generations per problem"), "{e}");
}

#[test]
fn eval_out_naming_a_file_says_so() {
    let dir = scratch("eval-out-file");
    let file = dir.join("results.txt");
    std::fs::write(&file, "mine").unwrap();
    let o = run(&["eval", "--offline", "--data", "data/prodg", "--domain", "hanoi", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is not a folder: --out names the results folder"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("os error 17"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine", "untouched");
}

fn eval_offline(out: &Path) -> Output {
    let out = out.to_str().unwrap();
    run(&["eval", "--offline", "--data", "data/prodg", "--domain", "hanoi", "--repeat", "1", "--out", out])
}

#[test]
fn an_eval_folder_takes_one_run_at_a_time() {
    // Two runs on one folder both exited 0 with every generation recorded twice (issue 23).
    let out = scratch("eval-lock");
    let lock = std::fs::File::create(out.join(".vilain-eval.lock")).unwrap();
    lock.try_lock().unwrap();
    let o = eval_offline(&out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is in use by another `vilain eval`"), "{}", stderr(&o));
    assert!(!out.join("results.jsonl").exists(), "nothing written");
    drop(lock);
    let o = eval_offline(&out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(out.join("results.jsonl")).unwrap().lines().count(), 10);
}

#[test]
fn hand_edited_results_lines_are_checked_against_the_configuration() {
    let out = scratch("eval-lines");
    assert_eq!(eval_offline(&out).status.code(), Some(0));
    let results = out.join("results.jsonl");
    let good = std::fs::read_to_string(&results).unwrap();
    // Lines are in the order generations finished: find generation 1's.
    let lines: Vec<serde_json::Value> = good.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let at = lines.iter().position(|v| v["k"] == 1).unwrap();
    let first = lines[at].clone();
    let appended = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = first.clone();
        f(&mut v);
        format!("{good}{}\n", serde_json::to_string(&v).unwrap())
    };
    let changed = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut all = lines.clone();
        f(&mut all[at]);
        all.iter().map(|v| serde_json::to_string(v).unwrap() + "\n").collect::<String>()
    };
    let (line, first_line) = (format!("line {} is", at + 1), at + 1);
    let cases = [
        (
            appended(&|_| {}),
            format!(
                "line 11 is not a result vilain wrote (generation 1 is recorded twice (first on line {first_line}))"
            ),
        ),
        (
            appended(&|v| v["k"] = 0.into()),
            "line 11 is not a result vilain wrote (generation 0 is not one of this run's 1..=10)".into(),
        ),
        (
            appended(&|v| v["k"] = 999.into()),
            "line 11 is not a result vilain wrote (generation 999 is not one of".into(),
        ),
        (
            changed(&|v| v["seed"] = 77.into()),
            format!("{line} not a result vilain wrote (its seed 77 is not this configuration's 1)"),
        ),
        (
            changed(&|v| v["ground_truth"] = 4.into()),
            format!("{line} not a result vilain wrote (generation 1 belongs to problem 1, not 4)"),
        ),
    ];
    for (text, says) in cases {
        std::fs::write(&results, &text).unwrap();
        let o = eval_offline(&out);
        assert_eq!(o.status.code(), Some(2), "{says}: {}", stderr(&o));
        assert!(stderr(&o).contains(says.as_str()), "{says}: {}", stderr(&o));
        assert_eq!(std::fs::read_to_string(&results).unwrap(), text, "a refused file is left as it was");
    }
}

/// The peak memory (VmHWM, KiB) of an offline `eval --repeat REPEAT`, read once 20 generations are
/// recorded; the run is then stopped.
#[cfg(target_os = "linux")]
fn eval_peak_kib(repeat: &str) -> u64 {
    let out = scratch(&format!("eval-stream-{repeat}"));
    let args = ["eval", "--offline", "--data", "data/prodg", "--domain", "hanoi", "--concurrency", "1", "--repeat"];
    let mut child = vilain(&[&args[..], &[repeat, "--out", out.to_str().unwrap()]].concat())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let recorded = || std::fs::read_to_string(out.join("results.jsonl")).map_or(0, |s| s.lines().count());
    while recorded() < 20 {
        assert!(child.try_wait().unwrap().is_none(), "eval --repeat {repeat} ended before 20 generations");
        assert!(t0.elapsed() < Duration::from_secs(120), "eval --repeat {repeat}: no 20 generations in 120 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    let _ = child.kill();
    let _ = child.wait();
    let line = status.lines().find(|l| l.starts_with("VmHWM:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[cfg(target_os = "linux")]
#[test]
fn eval_streams_its_generations_instead_of_building_them_all() {
    // Issue 23: every generation's task (an interpreter each) was built before the first ran, so
    // memory grew with --repeat (--repeat 100000: about 3 GB). Streamed, at most --concurrency
    // exist at once, and the peak does not depend on --repeat. At 2f3ca5f, 20 generations into
    // the run, this measured 49-67 MB at --repeat 10000 against 18-19 MB at 10; now both ~20 MB.
    let (small, large) = (eval_peak_kib("10"), eval_peak_kib("10000"));
    assert!(large < small + 16 * 1024, "peak {large} KiB at --repeat 10000 against {small} KiB at 10");
}
