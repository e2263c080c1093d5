//! The offline chain on all 30 ProDG problems (annotated boxes, no LLM): a plan is found and the
//! validator accepts it, and the objects, initial state and goal equal the ground truth in the
//! counts asserted here (atom sets compared after parsing both problems with `pddl`). And the
//! cross-check of another initial state: located disagreements in the scene's terms.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use vilain_core::cross_check::{self, Side};
use vilain_core::estimate;
use vilain_core::{
    InitSource, InterpretError, InterpretOptions, Interpretation, Interpreter, Knowledge, Scene, Verdict,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Parts {
    objects: BTreeSet<String>,
    init: BTreeSet<String>,
    goal: BTreeSet<String>,
}

fn parts(text: &str) -> Parts {
    let src = pddl::SourceFile::new("p.pddl", text.to_string());
    let p = pddl::parse_problem(&src).value.unwrap();
    let objects = p
        .objects
        .iter()
        .map(|o| format!("{} - {}", o.name.key(), o.ty.as_ref().map(|t| t.names()[0].key()).unwrap_or_default()))
        .collect();
    let init = p
        .init
        .iter()
        .filter_map(|e| match e {
            pddl::ast::InitElement::Atom(a) => Some(pddl::print::atom_to_string(a).to_ascii_lowercase()),
            _ => None,
        })
        .collect();
    let mut goal = BTreeSet::new();
    let mut stack = vec![p.goal.unwrap()];
    while let Some(c) = stack.pop() {
        match c {
            pddl::ast::Condition::And(v, _) => stack.extend(v),
            pddl::ast::Condition::Atom(a) => {
                goal.insert(pddl::print::atom_to_string(&a).to_ascii_lowercase());
            }
            other => panic!("{other:?}"),
        }
    }
    Parts { objects, init, goal }
}

fn load(name: &str) -> (pddl::SourceFile, Knowledge) {
    let dir = root().join("data/prodg").join(name);
    let d = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(dir.join("domain.pddl")).unwrap());
    (d, Knowledge::load(&root().join(format!("knowledge/{name}.toml"))).unwrap())
}

/// The offline configuration: an interpreter with no LLM.
fn offline(d: &pddl::SourceFile, k: &Knowledge, scene: &Scene, text: &str) -> Result<Interpretation, InterpretError> {
    Interpreter::new(d.clone(), k.clone(), None, InterpretOptions::default())?.interpret_blocking(scene, text)
}

fn run(name: &str, n: usize) -> Interpretation {
    let (d, k) = load(name);
    let dir = root().join("data/prodg").join(name);
    let scene = Scene::load(&dir.join(format!("annotated_bboxes/problem{n}.json"))).unwrap();
    let text = std::fs::read_to_string(dir.join(format!("instructions/problem{n}.txt"))).unwrap();
    offline(&d, &k, &scene, &text).unwrap_or_else(|e| panic!("{name} {n}: {e}"))
}

#[test]
fn the_chain_plans_and_validates_every_prodg_problem_and_matches_the_ground_truth() {
    // Exact matches per domain (objects, init and goal), of the
    // problems that plan. blocksworld 7 does not run: the box phrased "orange block" is
    // blue_block in the ground truth, and the grammar refuses the instruction's `blue`, which
    // names nothing in the scene. blocksworld 3's ground truth also makes its towers' tops
    // `clear`, which its instruction does not say: its goal lacks those atoms alone.
    let expected = [("cooking", (10, 10, 10)), ("blocksworld", (9, 9, 8)), ("hanoi", (10, 10, 10))];
    for (name, (eo, ei, eg)) in expected {
        let (mut o, mut i, mut g) = (0, 0, 0);
        for n in 1..=10 {
            if (name, n) == ("blocksworld", 7) {
                // The instruction names a blue block that the scene does not have: no goal, said.
                let (d, k) = load(name);
                let dir = root().join("data/prodg").join(name);
                let scene = Scene::load(&dir.join("annotated_bboxes/problem7.json")).unwrap();
                let text = std::fs::read_to_string(dir.join("instructions/problem7.txt")).unwrap();
                let e = offline(&d, &k, &scene, &text).unwrap_err();
                assert_eq!(e.code(), "goal-unknown-word", "{e}");
                continue;
            }
            let out = run(name, n);
            assert_eq!(out.verdict, Verdict::Solved, "{name} {n}: {}\n{}", out.feedback, out.problem);
            let v = out.validation.as_ref().unwrap();
            assert!(v.valid, "{name} {n}: {}", v.message);
            // blocksworld 4 says "blue purple" for "blue over purple": read as a chain, and said.
            if (name, n) == ("blocksworld", 4) {
                let w = &out.trace.warnings;
                assert!(w.len() == 1 && w[0].contains("`blue purple`"), "{w:?}");
            } else {
                assert!(out.trace.warnings.is_empty(), "{name} {n}: {:?}", out.trace.warnings);
            }
            let truth =
                std::fs::read_to_string(root().join(format!("data/prodg/{name}/problems/problem{n}.pddl"))).unwrap();
            let (got, want) = (parts(&out.problem), parts(&truth));
            o += usize::from(got.objects == want.objects);
            i += usize::from(got.init == want.init);
            let missing: Vec<&String> = want.goal.difference(&got.goal).collect();
            assert!(got.goal.is_subset(&want.goal), "{name} {n}: {:?}", got.goal);
            assert!(missing.iter().all(|a| a.starts_with("(clear ")), "{name} {n}: {missing:?}");
            assert_eq!(missing.is_empty(), (name, n) != ("blocksworld", 3), "{name} {n}: {missing:?}");
            g += usize::from(got.goal == want.goal);
        }
        assert_eq!((o, i, g), (eo, ei, eg), "{name}: exact matches (objects, init, goal)");
    }
}

#[test]
fn each_part_says_which_estimator_made_it() {
    let out = run("cooking", 8);
    let provenance = &out.trace.provenance;
    let shown: Vec<String> = provenance.iter().map(|p| p.to_string()).collect();
    assert_eq!(shown[0], "objects: knowledge rules");
    assert_eq!(shown[1], "init: geometry");
    assert!(shown[2].starts_with("goal: pattern: action `slice` on cucumber"), "{shown:?}");
    // The tomato's sliced state comes from the instruction, and the trace says so.
    assert!(
        provenance[1]
            .details
            .iter()
            .any(|d| d.starts_with("(is-sliced tomato) <- state: the instruction calls tomato")),
        "{:?}",
        provenance[1].details
    );
    assert!(out.problem.contains("(carry b_bot knife)") && out.problem.contains("(at tomato cutting_board)"));
}

#[test]
fn cross_check_locates_an_llms_wrong_stack_in_the_scenes_terms() {
    // blocksworld 2: pink on purple on blue; red alone on the table.
    let (d, k) = load("blocksworld");
    let dir = root().join("data/prodg/blocksworld");
    let scene = Scene::load(&dir.join("annotated_bboxes/problem2.json")).unwrap();
    let domain = pddl::parse_domain(&d).value.unwrap();
    let estimate::Offline { things, init: geo, .. } = estimate::offline(&domain, &k, &scene, "red over blue").unwrap();
    let llm = "(:init\n    (ontable blue_block) (ontable red_block)\n    (on red_block blue_block)\n    (on pink_block purple_block)\n    (clear pink_block) (handempty robot))";
    let rules = k.init.as_ref().unwrap();
    let found = cross_check::cross_check(rules, &geo, llm, &things);
    let wrong = found.iter().find(|x| x.atom == "(on red_block blue_block)").unwrap();
    assert_eq!((wrong.side, wrong.line, wrong.column), (Side::OnlyOther, Some(3), Some(5)));
    assert_eq!(
        wrong.message,
        "you wrote (on red_block blue_block) but red_block's box is beside blue_block's (to its right), not above it"
    );
    let missing = found.iter().find(|x| x.atom == "(on purple_block blue_block)").unwrap();
    assert_eq!(missing.side, Side::OnlyGeometry);
    assert_eq!(
        missing.message,
        "you left out (on purple_block blue_block) but purple_block's box rests on blue_block's"
    );
    let clear = found.iter().find(|x| x.atom == "(clear red_block)").unwrap();
    assert_eq!(clear.message, "you left out (clear red_block) but the boxes give no (on _ red_block)");
    let clear_pink = found.iter().find(|x| x.atom == "(clear purple_block)");
    assert!(clear_pink.is_none(), "neither side has it: {found:?}");
    let prompt = cross_check::render_disagreements(&found);
    assert!(prompt.starts_with("warning: init line 3, column 5: you wrote (on red_block blue_block)"), "{prompt}");
    assert!(!found.iter().any(|x| x.atom == "(on pink_block purple_block)"), "agreed atoms are not reported");
    // An agreeing init has no disagreement.
    assert!(cross_check::cross_check(rules, &geo, &geo.to_pddl(), &things).is_empty());

    let by = |p| cross_check::decide_init(p, rules, &things, &geo, llm, |_| true);
    assert_eq!(by(InitSource::Geometry), geo.to_pddl());
    assert!(by(InitSource::Llm).contains("(on red_block blue_block)"));
    let agreed = by(InitSource::Agreement);
    assert!(agreed.contains("(on pink_block purple_block)") && !agreed.contains("(on red_block blue_block)"));
}

/// `agreement` (issue 21): the boxes' atoms all stay; of the model's, those the boxes refute go,
/// and those they cannot judge stay (a predicate no rule emits), unless the caller's check of the
/// domain and the declared objects refuses them. Expected sets by hand from the scene
/// (blocksworld 2: pink on purple on blue; red alone on the table).
#[test]
fn agreement_follows_the_boxes_where_they_decide_and_keeps_what_they_cannot_judge() {
    let (d, k) = load("blocksworld");
    let scene = Scene::load(&root().join("data/prodg/blocksworld/annotated_bboxes/problem2.json")).unwrap();
    let domain = pddl::parse_domain(&d).value.unwrap();
    let estimate::Offline { things, init: geo, .. } = estimate::offline(&domain, &k, &scene, "red over blue").unwrap();
    let rules = k.init.as_ref().unwrap();
    // Refuted: red is beside blue. Not judged: `holding` (no rule emits it). Refused by the
    // caller: a block the problem does not declare.
    let llm = "(:init (on red_block blue_block) (holding red_block) (ontable green_block) (handempty robot))";
    let declared = |a: &str| !a.contains("green_block");
    let agreed = cross_check::decide_init(InitSource::Agreement, rules, &things, &geo, llm, declared);
    let atoms: BTreeSet<&str> =
        agreed.lines().map(str::trim).filter(|l| l.starts_with('(') && l != &"(:init").collect();
    let mut want: BTreeSet<&str> = geo.atoms.iter().map(|a| a.atom.as_str()).collect();
    assert!(want.contains("(on purple_block blue_block)") && want.contains("(ontable red_block)"), "{want:?}");
    want.insert("(holding red_block)");
    assert_eq!(atoms, want, "{agreed}");
}

#[test]
fn no_rules_or_an_unreadable_goal_is_a_named_error() {
    let (d, mut k) = load("hanoi");
    let scene = Scene::load(&root().join("data/prodg/hanoi/annotated_bboxes/problem1.json")).unwrap();
    let e = offline(&d, &k, &scene, "Juggle the disks").unwrap_err();
    assert_eq!(e.code(), "goal-unknown-word");
    assert!(e.to_string().contains("`juggle`") && e.to_string().contains("--llm-url"), "{e}");
    k.init = None;
    let e = offline(&d, &k, &scene, "Move all disks to peg 3").unwrap_err();
    assert_eq!(e.code(), "config");
    assert!(e.to_string().contains("no [init] rules"), "{e}");
    let (c, _) = load("cooking");
    let (_, k) = load("hanoi");
    let e = offline(&c, &k, &scene, "x").unwrap_err();
    assert_eq!(e.code(), "domain-mismatch");
}

#[test]
fn cross_check_explains_hanoi_size_facts_by_the_widths() {
    let (d, k) = load("hanoi");
    let scene = Scene::load(&root().join("data/prodg/hanoi/annotated_bboxes/problem1.json")).unwrap();
    let domain = pddl::parse_domain(&d).value.unwrap();
    let estimate::Offline { things, init: geo, .. } =
        estimate::offline(&domain, &k, &scene, "Move all disks to peg 3").unwrap();
    // The LLM reversed one size fact and put the top disk on the peg.
    let llm = "(smaller green_disk1 blue_disk1) (on green_disk1 peg1)";
    let found = cross_check::cross_check(k.init.as_ref().unwrap(), &geo, llm, &things);
    let size = found.iter().find(|x| x.atom == "(smaller green_disk1 blue_disk1)").unwrap();
    assert_eq!(
        size.message,
        "you wrote (smaller green_disk1 blue_disk1) but green_disk1's box is not wider than blue_disk1's (56 vs 74 px)"
    );
    let peg = found.iter().find(|x| x.atom == "(on green_disk1 peg1)").unwrap();
    assert_eq!(peg.message, "you wrote (on green_disk1 peg1) but green_disk1's box rests on blue_disk1's");
    let missing = found.iter().find(|x| x.atom == "(smaller blue_disk1 green_disk1)").unwrap();
    assert_eq!(
        missing.message,
        "you left out (smaller blue_disk1 green_disk1) but blue_disk1's box is wider than green_disk1's (74 vs 56 px)"
    );
    let all_pairs = found.iter().find(|x| x.atom == "(smaller peg1 green_disk1)").unwrap();
    assert_eq!(all_pairs.message, "you left out (smaller peg1 green_disk1) but rule 5 gives it for every peg and disk");
}
