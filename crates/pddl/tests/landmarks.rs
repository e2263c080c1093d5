//! Landmarks and LAMA's first iteration (`--search lama`): the landmark graphs of a small
//! blocksworld and a small logistics task against the ones derived by hand (in the comments),
//! soundness of every landmark and ordering along plans and random walks, the landmark count
//! 0 exactly at goal states, and the new search's plans checked by the validator.
mod common;
mod planner_common;

use pddl::heuristic::landmarks::{LandmarkCount, LandmarkGraph, Options};
use pddl::planner::{PlannerConfig, SearchKind};
use pddl::search::{search, Limits, SearchOutcome, SearchParams};
use pddl::task::{OpId, Task};
use planner_common::{load_pair, parse_texts, reaches_goal, solve_checked};

fn ground(dom: &str, prob: &str) -> Task {
    let (d, p) = parse_texts(dom, prob);
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    pddl::ground::ground(&norm).unwrap().task
}

fn names(task: &Task, g: &LandmarkGraph) -> (Vec<String>, Vec<(String, String)>) {
    let mut facts: Vec<String> = (0..g.len()).map(|i| g.name(task, i)).collect();
    facts.sort();
    (facts, pairs(task, g, g.orderings()))
}

fn pairs(task: &Task, g: &LandmarkGraph, v: Vec<(u32, u32)>) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> =
        v.into_iter().map(|(a, b)| (g.name(task, a as usize), g.name(task, b as usize))).collect();
    v.sort();
    v
}

fn sorted(v: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

fn sorted_pairs(v: &[(&str, &str)]) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = v.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    v.sort();
    v
}

fn corpus_domain(name: &str) -> Option<String> {
    let root = common::shared("benchmarks")?;
    Some(std::fs::read_to_string(root.join(name).join("domain.pddl")).unwrap())
}

/// Blocksworld (the corpus's 4-operator domain): a on b, b on the table; goal b on a.
///
/// By hand: `(on b a)` is the goal. Its only achiever is `stack b a` (pre `holding b`,
/// `clear a`): both landmarks, ordered before it. `(clear a)` holds initially. `holding b`:
/// `pick-up b` (pre `clear b`, `ontable b`, `handempty`) or `unstack b a` (needs `on b a`,
/// unreachable without `holding b` first): the first achiever is `pick-up b`, so `clear b`,
/// `ontable b`, `handempty` → `holding b`. `clear b`: `unstack a b` (pre `on a b`, `clear a`,
/// `handempty`); `put-down b` and `stack b ?` need `holding b`, which needs `clear b` first.
/// So `on a b`, `clear a`, `handempty` → `clear b`. The rest hold initially.
#[test]
fn blocksworld_landmarks_by_hand() {
    let Some(dom) = corpus_domain("blocks") else { return };
    let prob = "(define (problem two) (:domain BLOCKS) (:objects a b)
      (:init (clear a) (on a b) (ontable b) (handempty)) (:goal (on b a)))";
    let task = ground(&dom, prob);
    let g = LandmarkGraph::generate(&task);
    assert!(g.complete);
    let (facts, ord) = names(&task, &g);
    assert_eq!(
        facts,
        sorted(&["(on b a)", "(holding b)", "(clear a)", "(clear b)", "(ontable b)", "(handempty)", "(on a b)"])
    );
    assert_eq!(
        ord,
        sorted_pairs(&[
            ("(holding b)", "(on b a)"),
            ("(clear a)", "(on b a)"),
            ("(clear b)", "(holding b)"),
            ("(ontable b)", "(holding b)"),
            ("(handempty)", "(holding b)"),
            ("(on a b)", "(clear b)"),
            ("(clear a)", "(clear b)"),
            ("(handempty)", "(clear b)"),
        ])
    );
    let goal: Vec<String> = (0..g.len()).filter(|&i| g.goal[i]).map(|i| g.name(&task, i)).collect();
    assert_eq!(goal, ["(on b a)"]);
}

/// Logistics (the corpus's untyped domain): city c1 with l1 (airport) and l2, city c2 with
/// l3 (airport); truck t at l2, plane a at l3, package p at l2; goal p at l3.
///
/// By hand: `at p l3` (goal) ← only `unload-airplane p a l3` (no truck reaches l3): `in p a`,
/// `at a l3` (initial). `in p a` ← `load-airplane p a l1` (p reaches no other airport without
/// being in a first): `at p l1`, `at a l1`. `at p l1` ← `unload-truck p t l1` (unloading the
/// plane there needs `in p a` first): `at t l1`, `in p t`. `at a l1` ← `fly a l3 l1`:
/// `at a l3`. `at t l1` ← `drive t l2 l1 c1`: `at t l2`. `in p t` ← `load-truck p t l2` (p is
/// nowhere else before): `at t l2`, `at p l2`. Nine landmarks, ten orderings.
#[test]
fn logistics_landmarks_by_hand() {
    let Some(dom) = corpus_domain("logistics") else { return };
    let prob = "(define (problem small) (:domain logistics)
      (:objects p t a l1 l2 l3 c1 c2)
      (:init (package p) (truck t) (airplane a) (location l1) (location l2) (location l3)
             (airport l1) (airport l3) (city c1) (city c2)
             (in-city l1 c1) (in-city l2 c1) (in-city l3 c2)
             (at t l2) (at a l3) (at p l2))
      (:goal (at p l3)))";
    let task = ground(&dom, prob);
    let g = LandmarkGraph::generate(&task);
    let (facts, ord) = names(&task, &g);
    assert_eq!(
        facts,
        sorted(&[
            "(at p l3)",
            "(in p a)",
            "(at a l3)",
            "(at p l1)",
            "(at a l1)",
            "(at t l1)",
            "(in p t)",
            "(at t l2)",
            "(at p l2)",
        ])
    );
    assert_eq!(
        ord,
        sorted_pairs(&[
            ("(in p a)", "(at p l3)"),
            ("(at a l3)", "(at p l3)"),
            ("(at p l1)", "(in p a)"),
            ("(at a l1)", "(in p a)"),
            ("(at t l1)", "(at p l1)"),
            ("(in p t)", "(at p l1)"),
            ("(at a l3)", "(at a l1)"),
            ("(at t l2)", "(at t l1)"),
            ("(at t l2)", "(in p t)"),
            ("(at p l2)", "(in p t)"),
        ])
    );
    // The landmark count of the initial state: 9 landmarks, 3 true initially (accepted),
    // none of them false: h = 6. Preferred: `drive t l2 l1 c1` (achieves `at t l1`, whose
    // parent is accepted), `load-truck p t l2` (`in p t`) and `fly a l3 l1` (`at a l1`).
    let lm = LandmarkCount::new(&task);
    let s0 = task.init_state();
    let mut acc = vec![0u64; lm.words()];
    lm.progress(None, &s0, &mut acc);
    let mut pref = Vec::new();
    assert_eq!(lm.eval(&task, &s0, &acc, Some(&mut pref)), 6);
    let mut pref: Vec<String> = pref.iter().map(|&o| task.op_name(o)).collect();
    pref.sort();
    assert_eq!(pref, ["(drive-truck t l2 l1 c1)", "(fly-airplane a l3 l1)", "(load-truck p t l2)"]);
}

/// A door either of two keys opens (derived by hand). `(open-door)` is the goal; its achievers
/// are `open k1` (pre `have k1`) and `open k2` (pre `have k2`), both possible first achievers,
/// sharing no condition; every one has a `have` fact: `{have k1 | have k2}` is a disjunctive
/// landmark, greedy-necessarily before `(open-door)`. Its achievers `pick k1`, `pick k2` need
/// `free k1`, `free k2`: true initially, so no further disjunction (FD drops those), and nothing
/// is shared. Two landmarks, one ordering; with simple landmarks only, just the goal.
#[test]
fn disjunctive_landmark_by_hand() {
    let dom = "(define (domain keys) (:requirements :strips)
      (:predicates (free ?k) (have ?k) (fits ?k) (open-door))
      (:action pick :parameters (?k) :precondition (free ?k) :effect (and (have ?k) (not (free ?k))))
      (:action open :parameters (?k) :precondition (and (have ?k) (fits ?k)) :effect (open-door)))";
    let prob = "(define (problem two-keys) (:domain keys) (:objects k1 k2 k3)
      (:init (free k1) (free k2) (free k3) (fits k1) (fits k2)) (:goal (open-door)))";
    let task = ground(dom, prob);
    let g = LandmarkGraph::generate(&task);
    assert!(g.complete);
    let (facts, ord) = names(&task, &g);
    assert_eq!(facts, sorted(&["(have k1) | (have k2)", "(open-door)"]));
    assert_eq!(ord, sorted_pairs(&[("(have k1) | (have k2)", "(open-door)")]));
    assert!(g.reasonable_orderings().is_empty());
    let (facts, _) = names(&task, &LandmarkGraph::generate_with(&task, Options::SIMPLE));
    assert_eq!(facts, sorted(&["(open-door)"]));
    // The count: 2 initially; preferred `pick k1`, `pick k2` (the disjunction's parents are
    // none); after `pick k2` the disjunction is accepted: 1, preferred `open k2`.
    let lm = LandmarkCount::new(&task);
    let s0 = task.init_state();
    let mut acc = vec![0u64; lm.words()];
    lm.progress(None, &s0, &mut acc);
    let mut pref = Vec::new();
    assert_eq!(lm.eval(&task, &s0, &acc, Some(&mut pref)), 2);
    let pref_names = |pref: &[OpId]| {
        let mut v: Vec<String> = pref.iter().map(|&o| task.op_name(o)).collect();
        v.sort();
        v
    };
    assert_eq!(pref_names(&pref), ["(pick k1)", "(pick k2)"]);
    let o = (0..task.ops.len() as OpId).find(|&o| task.op_name(o) == "(pick k2)").unwrap();
    let mut s1 = s0.clone();
    task.apply(o, &s0, &mut s1);
    let mut acc1 = acc.clone();
    lm.progress(Some(&acc), &s1, &mut acc1);
    pref.clear();
    assert_eq!(lm.eval(&task, &s1, &acc1, Some(&mut pref)), 1);
    assert_eq!(pref_names(&pref), ["(open k2)"]);
}

/// Blocksworld, a b c on the table, goal `on a b` and `on b c` (derived by hand; h² mutexes
/// as h² finds them for blocksworld: `on x y` with `clear y`, `ontable x`, `holding y`).
///
/// Landmarks: the goals; `holding a` (← `pick-up a`: `clear a`, `ontable a`, `handempty`) and
/// `clear b` before `on a b`; `holding b` (← `pick-up b`: `clear b`, `ontable b`, `handempty`)
/// and `clear c` before `on b c`. Ten, the six but the goals and `holding ?` true initially.
/// Reasonable, goal `on a b` against every landmark not already its parent: `on b c`
/// interferes (`stack b c`, its only achiever, adds `clear b`, mutex with `on a b`: Hoffmann's
/// example), `holding b` and `ontable a` are mutex with it, `ontable b` interferes (`put-down
/// b` adds `clear b`); the rest neither (`clear a`, `clear c`, `handempty` and `holding a` have
/// achievers sharing no effect). Goal `on b c`: only `ontable b` (mutex). Non-goals false
/// initially: `holding a` (the other parent of `on a b`, `clear b`, does not interfere) and
/// `holding b` (`clear c` neither): none.
///
/// The count: 4 initially (the goals and `holding ?` not accepted). After `pick-up a`, `stack
/// a b`: `on a b` holds but waits for `on b c` and `holding b`; unaccepted `holding b`, `on b
/// c`, `on a b`, and required again `clear b` (false, before `holding b`) and `holding a`
/// (false, before `on a b`): 5. Greedy-necessary orderings only: `on a b` accepted, so 2
/// unaccepted and `clear b` required again: 3.
#[test]
fn reasonable_orderings_by_hand() {
    let Some(dom) = corpus_domain("blocks") else { return };
    let prob = "(define (problem three) (:domain BLOCKS) (:objects a b c)
      (:init (clear a) (clear b) (clear c) (ontable a) (ontable b) (ontable c) (handempty))
      (:goal (and (on a b) (on b c))))";
    let task = ground(&dom, prob);
    let g = LandmarkGraph::generate(&task);
    let (facts, ord) = names(&task, &g);
    assert_eq!(
        facts,
        sorted(&[
            "(on a b)",
            "(on b c)",
            "(holding a)",
            "(holding b)",
            "(clear a)",
            "(clear b)",
            "(clear c)",
            "(ontable a)",
            "(ontable b)",
            "(handempty)",
        ])
    );
    assert_eq!(
        ord,
        sorted_pairs(&[
            ("(holding a)", "(on a b)"),
            ("(clear b)", "(on a b)"),
            ("(holding b)", "(on b c)"),
            ("(clear c)", "(on b c)"),
            ("(clear a)", "(holding a)"),
            ("(ontable a)", "(holding a)"),
            ("(handempty)", "(holding a)"),
            ("(clear b)", "(holding b)"),
            ("(ontable b)", "(holding b)"),
            ("(handempty)", "(holding b)"),
        ])
    );
    assert_eq!(
        pairs(&task, &g, g.reasonable_orderings()),
        sorted_pairs(&[
            ("(on b c)", "(on a b)"),
            ("(holding b)", "(on a b)"),
            ("(ontable a)", "(on a b)"),
            ("(ontable b)", "(on a b)"),
            ("(ontable b)", "(on b c)"),
        ])
    );
    let op = |name: &str| (0..task.ops.len() as OpId).find(|&o| task.op_name(o) == name).unwrap();
    for (lm, h) in [(LandmarkCount::new(&task), 5), (LandmarkCount::with_options(&task, Options::SIMPLE), 3)] {
        let mut s = task.init_state();
        let mut acc = vec![0u64; lm.words()];
        lm.progress(None, &s, &mut acc);
        assert_eq!(lm.eval(&task, &s, &acc, None), 4);
        let mut next = s.clone();
        for o in [op("(pick-up a)"), op("(stack a b)")] {
            task.apply(o, &s, &mut next);
            let prev = acc.clone();
            lm.progress(Some(&prev), &next, &mut acc);
            std::mem::swap(&mut s, &mut next);
        }
        assert_eq!(lm.eval(&task, &s, &acc, None), h);
    }
}

/// Along a plan (or any path) from the initial state: every landmark becomes true (a
/// disjunctive one: one of its facts), and when one first does, each greedy-necessary parent
/// held in the state before. Returns the raw counts along the path.
fn check_path(task: &Task, lm: &LandmarkCount, ops: &[OpId], what: &str) -> Vec<u64> {
    let g = &lm.graph;
    let mut s = task.init_state();
    let mut seen: Vec<bool> = (0..g.len()).map(|i| g.holds(i, &s)).collect();
    let mut acc = vec![0u64; lm.words()];
    lm.progress(None, &s, &mut acc);
    let mut counts = vec![lm.count(&s, &acc)];
    let mut next = s.clone();
    for &o in ops {
        assert!(task.applicable(o, &s), "{what}: not applicable");
        task.apply(o, &s, &mut next);
        for (i, seen) in seen.iter_mut().enumerate() {
            if !*seen && g.holds(i, &next) {
                *seen = true;
                for &p in &g.parents[i] {
                    assert!(
                        g.holds(p as usize, &s),
                        "{what}: {} ordered before {} but false when it first became true",
                        g.name(task, p as usize),
                        g.name(task, i)
                    );
                }
            }
        }
        let prev = acc.clone();
        lm.progress(Some(&prev), &next, &mut acc);
        std::mem::swap(&mut s, &mut next);
        counts.push(lm.count(&s, &acc));
    }
    if task.is_goal(&s) {
        for (i, &seen) in seen.iter().enumerate() {
            assert!(seen, "{what}: landmark {} never true along a plan", g.name(task, i));
        }
    }
    counts
}

fn sample() -> Vec<(std::path::PathBuf, std::path::PathBuf)> {
    let Some(root) = common::shared("benchmarks") else { return Vec::new() };
    // The first two tasks of every domain.
    let pairs = common::benchmark_pairs(&root);
    let mut out = Vec::new();
    let mut last = (std::path::PathBuf::new(), 0);
    for (d, p) in pairs {
        let dir = p.parent().unwrap().to_path_buf();
        if dir != last.0 {
            last = (dir, 0);
        }
        if last.1 < 2 {
            out.push((d, p));
            last.1 += 1;
        }
    }
    out
}

fn lama_params() -> SearchParams {
    SearchParams {
        kind: SearchKind::Lama,
        heuristic: pddl::heuristic::HeuristicKind::Ff,
        weight: 1,
        preferred: true,
        bound: None,
    }
}

/// The landmarks hold along the plans of both the new search and the default one (different
/// plans), and the raw count without reasonable orderings is 0 at their goal states; `eval` is
/// 0 exactly at goal states.
#[test]
fn landmarks_sound_along_plans_and_zero_exactly_at_goals() {
    for (dp, pp) in sample() {
        let what = pp.display().to_string();
        let (d, p) = load_pair(&dp, &pp);
        let norm = pddl::normalize::normalize(&d, &p).unwrap();
        let task = pddl::ground::ground(&norm).unwrap().task;
        let lm = LandmarkCount::new(&task);
        let simple = LandmarkCount::with_options(&task, Options::SIMPLE);
        let limits = Limits { max_generated: Some(2_000_000), ..Limits::default() };
        for kind in [SearchKind::Lama, SearchKind::LazyGbfs] {
            let params = SearchParams { kind, ..lama_params() };
            let (out, _) = search(&task, &params, &limits);
            let SearchOutcome::Plan(ops, _) = out else { continue };
            check_path(&task, &lm, &ops, &what);
            // The raw count is 0 at the goal with greedy-necessary orderings only: they hold in
            // every plan, so each landmark is accepted when it first holds. Reasonable ones
            // may leave a landmark unaccepted at the goal (as in FD's LM-count); `eval`'s goal
            // test covers that, checked below.
            let counts = check_path(&task, &simple, &ops, &what);
            assert_eq!(*counts.last().unwrap(), 0, "{what}: count at the goal");
            // eval along the plan: 0 only at the end (the search stops at the first goal).
            let mut s = task.init_state();
            let mut acc = vec![0u64; lm.words()];
            lm.progress(None, &s, &mut acc);
            let mut next = s.clone();
            for (k, &o) in ops.iter().enumerate() {
                assert!(lm.eval(&task, &s, &acc, None) > 0, "{what}: h = 0 before the goal, step {k}");
                task.apply(o, &s, &mut next);
                let prev = acc.clone();
                lm.progress(Some(&prev), &next, &mut acc);
                std::mem::swap(&mut s, &mut next);
            }
            assert_eq!(lm.eval(&task, &s, &acc, None), 0, "{what}");
        }
        // Random walks (a fixed LCG): orderings hold wherever a landmark first becomes true,
        // and h is 0 exactly where the goal holds.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..5 {
            let mut s = task.init_state();
            let mut ops = Vec::new();
            let mut next = s.clone();
            for _ in 0..60 {
                let app: Vec<OpId> = (0..task.ops.len() as OpId).filter(|&o| task.applicable(o, &s)).collect();
                if app.is_empty() {
                    break;
                }
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let o = app[(seed >> 33) as usize % app.len()];
                task.apply(o, &s, &mut next);
                std::mem::swap(&mut s, &mut next);
                ops.push(o);
            }
            check_path(&task, &lm, &ops, &what);
            let mut s = task.init_state();
            let mut acc = vec![0u64; lm.words()];
            lm.progress(None, &s, &mut acc);
            for &o in &ops {
                assert_eq!(lm.eval(&task, &s, &acc, None) == 0, task.is_goal(&s), "{what}");
                task.apply(o, &s, &mut next);
                let prev = acc.clone();
                lm.progress(Some(&prev), &next, &mut acc);
                std::mem::swap(&mut s, &mut next);
            }
        }
    }
}

/// `--search lama` and `--search portfolio` through the planner on the first two tasks of
/// every corpus domain, every plan checked by the validator; deterministic.
#[test]
fn lama_plans_are_valid_and_deterministic() {
    for kind in [SearchKind::Lama, SearchKind::Portfolio] {
        let cfg = PlannerConfig::for_search(kind);
        let mut solved = 0;
        for (dp, pp) in sample() {
            let what = format!("{} {}", kind.name(), pp.display());
            let (d, p) = load_pair(&dp, &pp);
            let (a, _) = solve_checked(&d, &p, &cfg, &what);
            let (b, _) = solve_checked(&d, &p, &cfg, &what);
            assert_eq!(a.to_string(), b.to_string(), "{what}: not deterministic");
            solved += 1;
        }
        if solved > 0 {
            assert_eq!(solved, 42);
        }
    }
}

/// The grounded task of corpus problem `prob` of domain `dom`.
fn corpus_task(root: &std::path::Path, dom: &str, prob: &str) -> Task {
    let (d, p) = load_pair(&root.join(dom).join("domain.pddl"), &root.join(dom).join(format!("{prob}.pddl")));
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    pddl::ground::ground(&norm).unwrap().task
}

/// The portfolio's later stages run: a task the first stage's budget cannot finish (the
/// depots task lazy FF does not solve at 10 s) is solved, with more successors generated than
/// the first stage may.
#[test]
fn portfolio_hands_over_to_lama() {
    let Some(root) = common::shared("benchmarks") else { return };
    let task = corpus_task(&root, "depots", "p06");
    let params = SearchParams { kind: SearchKind::Portfolio, ..lama_params() };
    let (out, st) = search(&task, &params, &Limits::default());
    assert!(matches!(out, SearchOutcome::Plan(..)), "{out:?}");
    assert!(st.generated > pddl::search::PORTFOLIO_LAZY.generated, "{}", st.generated);
}

/// The portfolio's budgeted LAMA stage decides blocks-typed p13 before the width stages: lazy
/// FF runs out of its budget, then LAMA finds a plan within its own (2526 successors with
/// `--search lama`); before that stage the width stages spent most of 10 s on it.
#[test]
fn portfolio_runs_lama_within_a_budget_before_the_width_stages() {
    let Some(root) = common::shared("benchmarks") else { return };
    let task = corpus_task(&root, "blocks-typed", "p13");
    let params = SearchParams { kind: SearchKind::Portfolio, ..lama_params() };
    let (out, st) = search(&task, &params, &Limits::default());
    let SearchOutcome::Plan(ops, _) = out else { panic!("{out:?} after {} successors", st.generated) };
    let (lazy, lama) = (pddl::search::PORTFOLIO_LAZY.generated, pddl::search::PORTFOLIO_LAMA.generated);
    assert!(st.generated > lazy && st.generated <= lazy + lama, "{} successors", st.generated);
    assert!(reaches_goal(&task, &ops));
}

#[test]
fn lama_is_named() {
    for n in ["lama", "lama-first", "lazy-lm-ff", "LAMA"] {
        assert_eq!(SearchKind::parse(n), Some(SearchKind::Lama));
    }
    assert_eq!(SearchKind::Lama.name(), "lama");
    assert!(SearchKind::ALL.contains(&SearchKind::Lama));
}

/// Preferred operators are FF's helpful actions alone, as lama-first (`pref=false` on its
/// landmark heuristic): on blocks-typed p13 `--search lama` then needs 2526 successors (1863
/// expansions); with the landmark count's achievers added to the preferred queues it needed
/// 18006 (15872 expansions), past this bound.
#[test]
fn lama_prefers_ffs_helpful_actions_alone() {
    let Some(root) = common::shared("benchmarks") else { return };
    let task = corpus_task(&root, "blocks-typed", "p13");
    let limits = Limits { max_generated: Some(5_000), ..Limits::default() };
    let (out, st) = search(&task, &lama_params(), &limits);
    let SearchOutcome::Plan(ops, _) = out else { panic!("{out:?} after {} successors", st.generated) };
    assert!(reaches_goal(&task, &ops));
}
