//! Operators proven to lead only to dead ends (`search/prune.rs`): hand-made domains where the
//! rule fires and where it must not, each pruned operator checked by brute force on every
//! reachable state (no goal reachable after it), the pruned breadth-first search as short as
//! the full one, and the default planner's plans checked by the validator.
mod common;
mod planner_common;

use pddl::planner::PlannerConfig;
use pddl::search::prune::dead_end_ops;
use pddl::search::succ::SuccessorGenerator;
use pddl::task::{OpId, Task};
use planner_common::{load_pair, parse_texts, solve_checked};
use std::collections::{HashMap, VecDeque};

/// The corpus's hanoi domain: `(smaller ?to ?disc)` lets a disk onto itself when the problem
/// declares `(smaller d d)`, as the corpus's problems do.
const HANOI: &str = "(define (domain hanoi) (:requirements :strips)
  (:predicates (clear ?x) (on ?x ?y) (smaller ?x ?y))
  (:action move :parameters (?disc ?from ?to)
    :precondition (and (smaller ?to ?disc) (on ?disc ?from) (clear ?disc) (clear ?to))
    :effect (and (clear ?from) (on ?disc ?to) (not (on ?disc ?from)) (not (clear ?to)))))";

/// Three disks, three pegs, with the corpus's self-declarations `(smaller dN dN)`.
fn hanoi3(self_smaller: bool) -> String {
    let mut init = String::new();
    for p in ["p1", "p2", "p3"] {
        for d in ["d1", "d2", "d3"] {
            init += &format!("(smaller {p} {d}) ");
        }
    }
    for (i, a) in ["d1", "d2", "d3"].iter().enumerate() {
        for (j, b) in ["d1", "d2", "d3"].iter().enumerate() {
            if j > i || (j == i && self_smaller) {
                init += &format!("(smaller {b} {a}) ");
            }
        }
    }
    format!(
        "(define (problem h3) (:domain hanoi) (:objects p1 p2 p3 d1 d2 d3)
          (:init {init} (clear p2) (clear p3) (clear d1) (on d3 p1) (on d2 d3) (on d1 d2))
          (:goal (and (on d3 p3) (on d2 d3) (on d1 d2))))"
    )
}

/// A key opens a door (consumed: the operator deletes its own precondition for good, and is
/// needed); burning a key also consumes it, and then no door opens.
const KEYS: &str = "(define (domain keys) (:requirements :strips)
  (:predicates (have ?k) (open ?d) (fits ?k ?d) (ash))
  (:action unlock :parameters (?k ?d) :precondition (and (have ?k) (fits ?k ?d))
    :effect (and (open ?d) (not (have ?k))))
  (:action burn :parameters (?k) :precondition (have ?k) :effect (and (ash) (not (have ?k)))))";
const ONE_KEY: &str = "(define (problem one) (:domain keys) (:objects k d)
  (:init (have k) (fits k d)) (:goal (open d)))";
/// Two keys for one door: burning either one leaves the other, so nothing may be pruned.
const TWO_KEYS: &str = "(define (problem two) (:domain keys) (:objects k1 k2 d)
  (:init (have k1) (have k2) (fits k1 d) (fits k2 d)) (:goal (open d)))";

fn ground(dom: &str, prob: &str) -> Task {
    let (d, p) = parse_texts(dom, prob);
    let norm = pddl::normalize::normalize(&d, &p).unwrap();
    pddl::ground::ground(&norm).unwrap().task
}

fn names(task: &Task, ops: &[OpId]) -> Vec<String> {
    let mut v: Vec<String> = ops.iter().map(|&o| task.op_name(o)).collect();
    v.sort();
    v
}

/// Every state reachable from the initial one, by breadth-first search with `succ`: the
/// states in order of discovery and, per state, its distance to the nearest goal state
/// (`None`: no goal state reachable).
type Explored = (Vec<Vec<u64>>, Vec<Option<usize>>, Option<usize>);

/// `None` past `max` states.
fn explore(task: &Task, succ: &SuccessorGenerator, max: usize) -> Option<Explored> {
    let s0 = task.init_state();
    let mut index: HashMap<Vec<u64>, usize> = HashMap::from([(s0.clone(), 0)]);
    let (mut states, mut edges) = (vec![s0], Vec::new());
    let mut queue = VecDeque::from([0usize]);
    let (mut ops, mut next) = (Vec::new(), vec![0u64; task.words()]);
    let mut depth = vec![0usize];
    let mut plan_len = None;
    while let Some(i) = queue.pop_front() {
        if states.len() > max {
            return None;
        }
        let s = states[i].clone();
        if task.is_goal(&s) && plan_len.is_none() {
            plan_len = Some(depth[i]);
        }
        succ.applicable(task, &s, &mut ops);
        for &o in &ops {
            succ.apply(task, o, &s, &mut next);
            let j = *index.entry(next.clone()).or_insert_with(|| {
                states.push(next.clone());
                depth.push(depth[i] + 1);
                queue.push_back(states.len() - 1);
                states.len() - 1
            });
            edges.push((i, j));
        }
    }
    // Distances to the goal, backwards over the edges.
    let mut to_goal: Vec<Option<usize>> = states.iter().map(|s| task.is_goal(s).then_some(0)).collect();
    loop {
        let mut changed = false;
        for &(i, j) in &edges {
            if let Some(d) = to_goal[j] {
                if to_goal[i].is_none_or(|e| e > d + 1) {
                    to_goal[i] = Some(d + 1);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Some((states, to_goal, plan_len))
}

/// The rule's claim, by brute force: wherever a pruned operator applies in a reachable state,
/// no goal state is reachable from its successor; and the search without the pruned operators
/// still finds a shortest plan. Returns the pruned operators that apply somewhere (the others
/// never apply: h² found two of their preconditions mutex), or `None` past `max` states.
fn check_by_brute_force(task: &Task, pruned: &[OpId], max: usize) -> Option<Vec<String>> {
    let full = SuccessorGenerator::new(task);
    let (states, to_goal, len_full) = explore(task, &full, max)?;
    let index: HashMap<&Vec<u64>, usize> = states.iter().enumerate().map(|(i, s)| (s, i)).collect();
    let mut next = vec![0u64; task.words()];
    let mut applied = Vec::new();
    for &o in pruned {
        for s in &states {
            if task.applicable(o, s) {
                task.apply(o, s, &mut next);
                assert_eq!(
                    to_goal[index[&next]],
                    None,
                    "{} leads to a state from which the goal is reachable",
                    task.op_name(o)
                );
                applied.push(o);
            }
        }
    }
    let (_, _, len_pruned) = explore(task, &SuccessorGenerator::without(task, pruned), max).unwrap();
    assert_eq!(len_pruned, len_full, "the pruned search's shortest plan");
    applied.dedup();
    Some(names(task, &applied))
}

/// Whether `(move ?disc ?from ?to)` names a move of a disk onto itself.
fn self_move(name: &str) -> bool {
    let a: Vec<&str> = name.trim_matches(|c| c == '(' || c == ')').split(' ').collect();
    a[0] == "move" && a[1] == a[3] && a[1] != a[2]
}

/// Every self-move is pruned (each applies in some reachable state); what else is pruned
/// never applies.
#[test]
fn fires_on_hanoi_self_moves() {
    let task = ground(HANOI, &hanoi3(true));
    let pruned = dead_end_ops(&task);
    let all: Vec<String> = (0..task.ops.len() as OpId).map(|o| task.op_name(o)).collect();
    let selves: Vec<&String> = all.iter().filter(|n| self_move(n)).collect();
    assert!(!selves.is_empty(), "{all:?}");
    let got = names(&task, &pruned);
    assert!(selves.iter().all(|n| got.contains(n)), "pruned {got:?}");
    let applied = check_by_brute_force(&task, &pruned, 100_000).unwrap();
    let mut want: Vec<String> = selves.into_iter().cloned().collect();
    want.sort();
    assert_eq!(applied, want);
    let (d, p) = parse_texts(HANOI, &hanoi3(true));
    let (plan, _) = solve_checked(&d, &p, &PlannerConfig::default(), "hanoi3 with self-moves");
    assert_eq!(plan.steps.len(), 7);
}

/// Without `(smaller d d)`, nothing that ever applies is pruned.
#[test]
fn silent_on_hanoi_without_self_moves() {
    let task = ground(HANOI, &hanoi3(false));
    let pruned = dead_end_ops(&task);
    assert!(!names(&task, &pruned).iter().any(|n| self_move(n)));
    assert_eq!(check_by_brute_force(&task, &pruned, 100_000).unwrap(), Vec::<String>::new());
    let (d, p) = parse_texts(HANOI, &hanoi3(false));
    solve_checked(&d, &p, &PlannerConfig::default(), "hanoi3");
}

/// A consumed key that is needed is kept; burning the only key is pruned, burning one of two
/// is not.
#[test]
fn consumed_resources() {
    let one = ground(KEYS, ONE_KEY);
    let pruned = dead_end_ops(&one);
    assert_eq!(names(&one, &pruned), vec!["(burn k)".to_string()]);
    assert_eq!(check_by_brute_force(&one, &pruned, 1000).unwrap(), vec!["(burn k)".to_string()]);
    let two = ground(KEYS, TWO_KEYS);
    assert_eq!(names(&two, &dead_end_ops(&two)), Vec::<String>::new());
    for (prob, what) in [(ONE_KEY, "one key"), (TWO_KEYS, "two keys")] {
        let (d, p) = parse_texts(KEYS, prob);
        solve_checked(&d, &p, &PlannerConfig::default(), what);
    }
}

/// The first task of every corpus domain and hanoi p01-p03: wherever the reachable states can
/// be enumerated (up to 200k), every pruned operator is checked by brute force; in hanoi, what
/// is pruned and applies somewhere is a self-move.
#[test]
fn corpus_tasks() {
    let Some(root) = common::shared("benchmarks") else { return };
    let mut checked = 0;
    for (d, p) in common::benchmark_pairs(&root) {
        let name = p.strip_prefix(&root).unwrap().display().to_string();
        let hanoi = name.starts_with("hanoi/") && ["p01", "p02", "p03"].iter().any(|n| name.contains(n));
        if !hanoi && !name.ends_with("p01.pddl") {
            continue;
        }
        let (dd, pp) = load_pair(&d, &p);
        let norm = pddl::normalize::normalize(&dd, &pp).unwrap();
        let task = pddl::ground::ground(&norm).unwrap().task;
        let pruned = dead_end_ops(&task);
        let applied = if pruned.is_empty() { Some(Vec::new()) } else { check_by_brute_force(&task, &pruned, 200_000) };
        let some: Vec<String> = names(&task, &pruned).into_iter().take(4).collect();
        eprintln!(
            "{name}: {} of {} operators pruned ({some:?}...), applying somewhere: {applied:?}",
            pruned.len(),
            task.ops.len()
        );
        if let Some(a) = &applied {
            checked += 1;
            if hanoi {
                assert!(a.iter().all(|n| self_move(n)), "{name}: {a:?}");
            }
        }
    }
    assert!(checked >= 15, "{checked} tasks checked");
}
