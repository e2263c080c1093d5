//! The Rust side of `bench/python_overhead.py`: `pddl::planner::plan_sources` (what
//! `vilain.plan` calls) on in-memory sources, the median of N calls per problem, in µs.
//!
//! `cargo run --release -p vilain-py --example plan_median -- [--cpu] REPS DOMAIN PROBLEM [DOMAIN PROBLEM ...]`
//! prints one JSON object `{"PROBLEM": median_us, ...}`. With `--cpu` the times are the calling
//! thread's CPU time (Python's `time.thread_time`), not wall time: on a machine busy with other
//! work, wall time also counts the waits for a core, and the two sides wait differently.
//!
//! `plan_median [--cpu] --serve DOMAIN PROBLEM [DOMAIN PROBLEM ...]` reads the sources once, then
//! answers lines on stdin: `K` makes one call on the K-th pair and prints its µs (the benchmark
//! alternates one Rust call and one Python call, so that the machine's changes of speed, this
//! VM's swing by 30-50 % within seconds, fall on both sides alike); `threads N ROUNDS` plans
//! every pair ROUNDS times in all on N threads (each thread ROUNDS / N rounds, starting at its
//! own pair) and prints the seconds taken: the Python threads' workload, without Python.

use std::time::{Duration, Instant};

/// The wheel's allocator (see the crate's lib.rs), so that both sides plan under the same one.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// This thread's CPU time so far (zero where it cannot be read).
fn thread_cpu() -> Duration {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes one timespec through a pointer to a live one.
        if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0 {
            return Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32);
        }
    }
    Duration::ZERO
}

type Sources = Vec<(pddl::SourceFile, pddl::SourceFile)>;

/// Seconds for `n` threads to plan every pair `rounds` times in all, thread `i` starting at pair
/// `i * len / n` (so that the threads plan different problems at once). The clock starts when
/// every thread has planned one untimed round: a new thread's first round also grows its
/// allocator heap (page faults), which a long-lived worker pays once, not per round.
fn threads(sources: &Sources, config: &pddl::planner::PlannerConfig, n: usize, rounds: usize) -> f64 {
    let ready = std::sync::Barrier::new(n + 1);
    let round = |start: usize| {
        for k in 0..sources.len() {
            let (d, p) = &sources[(start + k) % sources.len()];
            std::hint::black_box(pddl::planner::plan_sources(d, p, config).is_ok());
        }
    };
    std::thread::scope(|scope| {
        for i in 0..n {
            let (round, ready) = (&round, &ready);
            scope.spawn(move || {
                let start = i * sources.len() / n;
                round(start);
                ready.wait();
                for _ in 0..rounds / n {
                    round(start);
                }
            });
        }
        ready.wait();
        let t = Instant::now();
        // The scope joins the threads before it returns, so the time is taken after that.
        t
    })
    .elapsed()
    .as_secs_f64()
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    // `--cpu`: thread CPU time; `--min`: the fastest call instead of the median (on a machine
    // whose neighbours come and go, the least disturbed call is the most repeatable figure).
    let mut flag = |name: &str| match args.iter().position(|a| a == name) {
        Some(i) => {
            args.remove(i);
            true
        }
        None => false,
    };
    let (cpu, min, serve) = (flag("--cpu"), flag("--min"), flag("--serve"));
    let (reps, pairs) = match args.split_first() {
        Some(_) if serve => (0, &args[..]),
        Some((reps, pairs)) => (reps.parse().unwrap_or(20).max(1), pairs),
        None => {
            eprintln!("usage: plan_median [--cpu] [--min] REPS DOMAIN PROBLEM [DOMAIN PROBLEM ...]");
            eprintln!("       plan_median [--cpu] --serve DOMAIN PROBLEM [DOMAIN PROBLEM ...]");
            std::process::exit(2);
        }
    };
    let read = |p: &str| match std::fs::read_to_string(p) {
        Ok(t) => pddl::SourceFile::new(p, t),
        Err(e) => {
            eprintln!("cannot read {p}: {e}");
            std::process::exit(2);
        }
    };
    let sources: Sources = pairs.chunks_exact(2).map(|pair| (read(&pair[0]), read(&pair[1]))).collect();
    let config = pddl::planner::PlannerConfig::default();
    let once = |(d, p): &(pddl::SourceFile, pddl::SourceFile)| {
        let (t, c) = (Instant::now(), thread_cpu());
        let r = pddl::planner::plan_sources(d, p, &config);
        let us = if cpu { thread_cpu() - c } else { t.elapsed() }.as_secs_f64() * 1e6;
        std::hint::black_box(r.is_ok());
        us
    };
    if serve {
        use std::io::{BufRead, Write};
        let mut stdout = std::io::stdout().lock();
        for line in std::io::stdin().lock().lines() {
            let line = line.unwrap_or_default();
            let words: Vec<usize> = line.split_whitespace().filter_map(|w| w.parse().ok()).collect();
            let answer = match (line.starts_with("threads"), &words[..]) {
                (true, &[n, rounds]) if n > 0 => threads(&sources, &config, n, rounds),
                (false, &[k]) if k < sources.len() => once(&sources[k]),
                _ => {
                    eprintln!("plan_median --serve: expected K (below {}) or `threads N ROUNDS`", sources.len());
                    std::process::exit(2);
                }
            };
            if writeln!(stdout, "{answer}").and_then(|_| stdout.flush()).is_err() {
                return;
            }
        }
        return;
    }
    let mut out = serde_json::Map::new();
    for pair in &sources {
        let mut times: Vec<f64> = (0..reps).map(|_| once(pair)).collect();
        times.sort_by(f64::total_cmp);
        let at = if min { 0 } else { times.len() / 2 };
        out.insert(pair.1.name().to_string(), serde_json::json!(times[at]));
    }
    println!("{}", serde_json::Value::Object(out));
}
