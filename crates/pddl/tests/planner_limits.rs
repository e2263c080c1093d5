//! Grounding obeys the planner's limits (issue 9, item 3): time, memory and cancellation are
//! checked while grounding, not only once the search starts. A 3000-block blocksworld has 9
//! million `stack`/`unstack` instances: grounding it takes tens of seconds and gigabytes, so
//! every limit must strike long before that.

mod planner_common;

use pddl::ground::GroundError;
use pddl::limits::{Cancel, Limit, Limits};
use pddl::planner::{plan, Outcome, PlannerConfig};
use planner_common::parse_texts;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const DOMAIN: &str = include_str!("../../../data/prodg/blocksworld/domain.pddl");

/// `n` blocks on the table, the goal a tower of the first three.
fn blocksworld(n: usize) -> String {
    planner_common::blocks_on_table(n, 3)
}

fn limit_of(cfg: &PlannerConfig, n: usize) -> (Limit, Duration) {
    let (d, p) = parse_texts(DOMAIN, &blocksworld(n));
    let t0 = Instant::now();
    let r = plan(&d, &p, cfg).expect("plans");
    let took = t0.elapsed();
    match r.outcome {
        Outcome::LimitReached { limit } => (limit, took),
        other => panic!("expected a limit, got {other:?} after {took:?}"),
    }
}

#[test]
fn grounding_stops_at_the_time_limit() {
    let cfg = PlannerConfig { time_limit: Some(Duration::from_millis(500)), ..PlannerConfig::default() };
    let (limit, took) = limit_of(&cfg, 3000);
    assert_eq!(limit, Limit::Time);
    // Checkpoints come every few milliseconds even unoptimized; the rest is slack for a loaded
    // machine.
    assert!(took < Duration::from_millis(2500), "stopped after {took:?}");
}

#[test]
fn grounding_stops_at_the_memory_limit() {
    let cfg = PlannerConfig { max_memory: Some(16 << 20), ..PlannerConfig::default() };
    let (limit, took) = limit_of(&cfg, 3000);
    assert_eq!(limit, Limit::Memory);
    assert!(took < Duration::from_secs(10), "stopped after {took:?}");
}

#[test]
fn grounding_stops_when_cancelled() {
    let cancel = Arc::new(AtomicBool::new(false));
    let cfg = PlannerConfig { cancel: Some(Cancel::Flag(cancel.clone())), ..PlannerConfig::default() };
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(300));
        cancel.store(true, Ordering::Relaxed);
    });
    let (limit, took) = limit_of(&cfg, 3000);
    t.join().unwrap();
    assert_eq!(limit, Limit::Cancelled);
    assert!(took < Duration::from_millis(2500), "stopped after {took:?}");
}

/// A poll is called at the checkpoints, on the planner's own thread (how the Python bindings
/// check for Ctrl-C): the run stops at the first `true`, and polls went on until then.
#[test]
fn grounding_stops_when_a_poll_says_so() {
    use std::sync::atomic::AtomicUsize;
    let calls = Arc::new(AtomicUsize::new(0));
    let seen = calls.clone();
    let poll = move || seen.fetch_add(1, Ordering::Relaxed) >= 5;
    let cfg = PlannerConfig { cancel: Some(Cancel::Poll(Arc::new(poll))), ..PlannerConfig::default() };
    let (limit, _) = limit_of(&cfg, 3000);
    assert_eq!(limit, Limit::Cancelled);
    assert_eq!(calls.load(Ordering::Relaxed), 6, "polled at each checkpoint until it said stop");
}

/// Many objects: the initial atoms alone take seconds to index unoptimized (and took minutes
/// when their hashes collided); the time limit holds from the first of them.
#[test]
fn many_objects_stop_at_the_time_limit() {
    let (d, p) = parse_texts(DOMAIN, &blocksworld(100_000));
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    let t0 = Instant::now();
    let limits = Limits { deadline: Some(t0 + Duration::from_millis(300)), ..Limits::default() };
    let r = pddl::ground::ground_with(&norm, &limits);
    let took = t0.elapsed();
    assert!(matches!(r, Err(GroundError::Limit(Limit::Time))), "{:?}", r.err());
    assert!(took < Duration::from_millis(2300), "stopped after {took:?}");
}

#[test]
fn a_task_within_the_limits_still_plans() {
    let cfg = PlannerConfig {
        time_limit: Some(Duration::from_secs(30)),
        max_memory: Some(500 << 20),
        ..PlannerConfig::default()
    };
    let (d, p) = parse_texts(DOMAIN, &blocksworld(40));
    let r = plan(&d, &p, &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::Solved(_)), "{:?}", r.outcome);
}

/// A time limit too long to represent as a deadline (`--time-limit 1e19`) means no limit; it
/// used to panic adding it to the clock.
#[test]
fn an_enormous_time_limit_is_no_limit() {
    let cfg = PlannerConfig { time_limit: Some(Duration::MAX), ..PlannerConfig::default() };
    let (d, p) = parse_texts(DOMAIN, &blocksworld(4));
    let r = plan(&d, &p, &cfg).unwrap();
    assert!(matches!(r.outcome, Outcome::Solved(_)), "{:?}", r.outcome);
}

// ---- the front end (reading, checking, normalizing) obeys the same limits ----

use pddl::planner::plan_sources;
use pddl::SourceFile;
use std::sync::atomic::AtomicUsize;
use std::sync::Mutex;

fn sources(n: usize) -> (SourceFile, SourceFile) {
    (SourceFile::new("domain.pddl", DOMAIN), SourceFile::new("big.pddl", blocksworld(n)))
}

/// About 42 MB: a million blocks, two million `:init` atoms. Reading and checking it unlimited
/// takes seconds (tens of seconds in a debug build); a time limit of half a second must stop it
/// in the front end, near the limit, and say so as grounding does.
#[test]
fn a_huge_problem_stops_at_the_time_limit_before_planning() {
    let (d, p) = sources(1_000_000);
    assert!(p.text().len() > 40_000_000);
    let limit = Duration::from_millis(500);
    let cfg = PlannerConfig { time_limit: Some(limit), ..PlannerConfig::default() };
    let t0 = Instant::now();
    let r = plan_sources(&d, &p, &cfg).expect("a limit is no input error");
    let took = t0.elapsed();
    assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::Time }), "{:?}", r.outcome);
    assert!(took < limit + Duration::from_millis(1500), "stopped after {took:?}");
    assert!(r.stats.parse_ms > 0.0 && r.stats.total_ms >= r.stats.parse_ms);
    assert_eq!((r.stats.ground_ms, r.stats.facts), (0.0, 0), "grounding never started");
}

/// A poll that says "stop" is obeyed at the reader's first checkpoint, and not asked again.
#[test]
fn a_poll_is_obeyed_while_reading() {
    let (d, p) = sources(200_000);
    let calls = Arc::new(AtomicUsize::new(0));
    let c = calls.clone();
    let cancel = Cancel::Poll(Arc::new(move || {
        c.fetch_add(1, Ordering::SeqCst);
        true
    }));
    let cfg = PlannerConfig { cancel: Some(cancel), ..PlannerConfig::default() };
    let t0 = Instant::now();
    let r = plan_sources(&d, &p, &cfg).expect("a limit is no input error");
    assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::Cancelled }), "{:?}", r.outcome);
    assert_eq!(calls.load(Ordering::SeqCst), 1);
    assert!(t0.elapsed() < Duration::from_millis(500), "{:?}", t0.elapsed());
    assert_eq!(r.stats.normalize_ms, 0.0);
}

/// The poll is asked all along the front end, every few thousand tokens or atoms, and a "stop"
/// at any of its calls ends the run at that call: in the middle of reading and checking, and
/// in normalization (the calls made after `parse_ms`, before grounding).
#[test]
fn a_poll_is_obeyed_in_every_phase_of_the_front_end() {
    let (d, p) = sources(100_000);
    // First a run that never stops but notes when each call came (grounding ends at a 1 MiB
    // memory limit).
    let t0 = Arc::new(Mutex::new(Instant::now()));
    let times: Arc<Mutex<Vec<f64>>> = Arc::default();
    let (t, ts) = (t0.clone(), times.clone());
    let counting = Cancel::Poll(Arc::new(move || {
        ts.lock().unwrap().push(t.lock().unwrap().elapsed().as_secs_f64() * 1e3);
        false
    }));
    let cfg = PlannerConfig { cancel: Some(counting), max_memory: Some(1 << 20), ..PlannerConfig::default() };
    *t0.lock().unwrap() = Instant::now();
    let r = plan_sources(&d, &p, &cfg).expect("plans");
    let times = times.lock().unwrap().clone();
    let front = times.iter().filter(|&&t| t < r.stats.parse_ms).count();
    let normalizing =
        times.iter().filter(|&&t| t >= r.stats.parse_ms && t < r.stats.parse_ms + r.stats.normalize_ms).count();
    // 100k blocks: about 700k tokens, 300k names and atoms to check: a call per 4096 of them.
    assert!(front >= 100, "{front} calls in the front end");
    assert!(normalizing >= 10, "{normalizing} calls in normalization");

    let stop_at = |k: usize| {
        let calls = Arc::new(AtomicUsize::new(0));
        let c = calls.clone();
        let cancel = Cancel::Poll(Arc::new(move || c.fetch_add(1, Ordering::SeqCst) + 1 >= k));
        let cfg = PlannerConfig { cancel: Some(cancel), ..PlannerConfig::default() };
        let r = plan_sources(&d, &p, &cfg).expect("a limit is no input error");
        assert!(matches!(r.outcome, Outcome::LimitReached { limit: Limit::Cancelled }), "{k}: {:?}", r.outcome);
        assert_eq!(calls.load(Ordering::SeqCst), k, "not asked again once it said stop");
        r.stats
    };
    let mid = stop_at(front / 2);
    assert_eq!(mid.normalize_ms, 0.0, "stopped while reading or checking");
    let late = stop_at(front + normalizing / 2);
    assert!(late.normalize_ms > 0.0 && late.ground_ms == 0.0, "stopped while normalizing: {late:?}");
}
