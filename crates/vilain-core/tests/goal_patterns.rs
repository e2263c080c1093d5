//! The instruction grammar: ProDG's 30 instructions give their ground-truth goals, and
//! held-out paraphrases written here (synonyms, reordered clauses, lists, "both", "already
//! sliced", orders, pronouns) give the goals a person would expect. Unreadable instructions get
//! a plain error that points to the LLM options.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use vilain_core::estimate::pattern_goal::{self, GoalErrorKind, PatternGoal};
use vilain_core::estimate::vocabulary::{self, Thing};
use vilain_core::estimate::objects;
use vilain_core::{Knowledge, Scene};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Domain {
    knowledge: Knowledge,
    pddl: pddl::Domain,
}

fn domain(name: &str) -> Domain {
    let dir = root().join("data/prodg").join(name);
    let knowledge = Knowledge::load(&root().join(format!("knowledge/{name}.toml"))).unwrap();
    let src = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(dir.join("domain.pddl")).unwrap());
    Domain { knowledge, pddl: pddl::parse_domain(&src).value.unwrap() }
}

fn things(d: &Domain, name: &str, n: usize) -> Vec<Thing> {
    let scene = Scene::load(&root().join(format!("data/prodg/{name}/annotated_bboxes/problem{n}.json"))).unwrap();
    let objs = objects::estimate(&scene, &d.knowledge);
    vocabulary::things(&objs, &scene, &d.knowledge, Some(&d.pddl))
}

fn read(d: &Domain, things: &[Thing], text: &str) -> Result<PatternGoal, pattern_goal::GoalError> {
    pattern_goal::estimate(d.knowledge.goal.as_ref(), things, text)
}

fn truth_goal(name: &str, n: usize) -> BTreeSet<String> {
    let path = root().join(format!("data/prodg/{name}/problems/problem{n}.pddl"));
    let src = pddl::SourceFile::new(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let p = pddl::parse_problem(&src).value.unwrap();
    let mut out = BTreeSet::new();
    let mut stack = vec![p.goal.unwrap()];
    while let Some(c) = stack.pop() {
        match c {
            pddl::ast::Condition::And(v, _) => stack.extend(v),
            pddl::ast::Condition::Atom(a) => {
                out.insert(pddl::print::atom_to_string(&a).to_ascii_lowercase());
            }
            other => panic!("unexpected goal part {other:?}"),
        }
    }
    out
}

fn set(items: &[&str]) -> BTreeSet<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn atoms(g: &PatternGoal) -> BTreeSet<String> {
    g.atoms.iter().cloned().collect()
}

/// Goals ProDG's instructions do not say, and why.
const GOAL_EXCEPTIONS: &[(&str, usize, &str)] = &[
    // The ground truth adds (clear red_block) (clear yellow_block), the tops of the two stacks;
    // the instruction does not ask for it and the other two-stack problems (6, 8, 10) omit it.
    ("blocksworld", 3, "ground truth adds clear for the stack tops, unlike problems 6, 8, 10"),
    // The instruction's blue block is the box annotated "orange block" (tests/objects.rs): the
    // scene has no blue block, and the grammar says so rather than guess.
    ("blocksworld", 7, "dataset error: no blue block in the scene"),
];

#[test]
fn prodg_instructions_give_the_ground_truth_goals() {
    let mut wrong = Vec::new();
    for name in ["cooking", "blocksworld", "hanoi"] {
        let d = domain(name);
        for n in 1..=10 {
            let text = std::fs::read_to_string(root().join(format!("data/prodg/{name}/instructions/problem{n}.txt"))).unwrap();
            let ts = things(&d, name, n);
            match read(&d, &ts, &text) {
                Ok(g) => {
                    let want = truth_goal(name, n);
                    if atoms(&g) != want {
                        wrong.push((name, n, format!("got {:?}, want {want:?}", g.atoms)));
                    }
                }
                Err(e) => wrong.push((name, n, e.to_string())),
            }
        }
    }
    let unexpected: Vec<_> =
        wrong.iter().filter(|(d, n, _)| !GOAL_EXCEPTIONS.iter().any(|(ed, en, _)| ed == d && en == n)).collect();
    assert!(unexpected.is_empty(), "{unexpected:#?}");
    assert_eq!(wrong.len(), GOAL_EXCEPTIONS.len(), "an exception went away: {wrong:?}");
    assert!(wrong[0].2.contains("(clear red_block)"), "{wrong:?}");
    assert!(wrong[1].2.contains("goal-unknown-word") && wrong[1].2.contains("`blue`"), "{wrong:?}");
}

#[test]
fn the_sliced_state_the_instruction_implies_is_evidence_for_the_initial_state() {
    let d = domain("cooking");
    let g = read(&d, &things(&d, "cooking", 8), "Slice the cucumber and place the sliced cucumbers and tomatoes in a bowl").unwrap();
    let described: Vec<&str> = g.evidence.described.iter().map(|x| x.object.as_str()).collect();
    assert!(described.contains(&"tomato") && described.contains(&"cucumber"), "{g:?}");
    assert!(g.evidence.asked.contains("(is-sliced cucumber)") && !g.evidence.asked.contains("(is-sliced tomato)"));
}
