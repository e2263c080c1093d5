//! The instruction grammar: ProDG's 30 instructions give their ground-truth goals, and
//! held-out paraphrases written here (synonyms, reordered clauses, lists, "both", "already
//! sliced", orders, pronouns) give the goals a person would expect. Unreadable instructions get
//! a plain error that points to the LLM options.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use vilain_core::estimate::objects;
use vilain_core::estimate::pattern_goal::{self, GoalErrorKind, PatternGoal, StackTop};
use vilain_core::estimate::vocabulary::{self, Thing};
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
    // The instruction's blue block is the box annotated "orange block" (tests/objects.rs): the
    // scene has no blue block, and the grammar says so rather than guess.
    ("blocksworld", 7, "dataset error: no blue block in the scene"),
];

#[test]
fn prodg_instructions_give_the_ground_truth_goals() {
    let (mut wrong, mut exact) = (Vec::new(), 0);
    for name in ["cooking", "blocksworld", "hanoi"] {
        let d = domain(name);
        for n in 1..=10 {
            let text =
                std::fs::read_to_string(root().join(format!("data/prodg/{name}/instructions/problem{n}.txt"))).unwrap();
            let ts = things(&d, name, n);
            match read(&d, &ts, &text) {
                Ok(g) => {
                    let (got, want) = (atoms(&g), truth_goal(name, n));
                    // ProDG blocksworld 3's ground truth also makes its two towers' tops clear,
                    // which its instruction never says (6, 8 and 10, worded alike, leave them
                    // out): there the goal read lacks exactly those `clear` atoms.
                    let missing: Vec<&String> = want.difference(&got).collect();
                    let tops = missing.iter().all(|a| (name, n) == ("blocksworld", 3) && a.starts_with("(clear "));
                    if !got.is_subset(&want) || !tops {
                        wrong.push((name, n, format!("got {:?}, want {want:?}", g.atoms)));
                    }
                    exact += usize::from(missing.is_empty());
                }
                Err(e) => wrong.push((name, n, e.to_string())),
            }
        }
    }
    let unexpected: Vec<_> =
        wrong.iter().filter(|(d, n, _)| !GOAL_EXCEPTIONS.iter().any(|(ed, en, _)| ed == d && en == n)).collect();
    assert!(unexpected.is_empty(), "{unexpected:#?}");
    assert_eq!(wrong.len(), GOAL_EXCEPTIONS.len(), "an exception went away: {wrong:?}");
    assert!(wrong[0].2.contains("goal-unknown-word") && wrong[0].2.contains("`blue`"), "{wrong:?}");
    // 29 of 30 read; exactly the ground truth on all but blocksworld 3 (its tops' `clear`).
    assert_eq!(exact, 28);
}

/// `[goal.stack_top]`, a knowledge file's optional rule, given here: no shipped domain sets it
/// (blocksworld's was fitted to ProDG problem 3; knowledge/blocksworld.toml says why).
fn with_stack_top() -> Domain {
    let mut d = domain("blocksworld");
    d.knowledge.goal.as_mut().unwrap().stack_top =
        Some(StackTop { stacked: "(on ?x ?y)".into(), emit: "(clear ?x)".into() });
    d
}

#[test]
fn a_stack_top_rule_makes_the_tops_of_described_stacks_clear() {
    let d = with_stack_top();
    let text = std::fs::read_to_string(root().join("data/prodg/blocksworld/instructions/problem3.txt")).unwrap();
    let g = read(&d, &things(&d, "blocksworld", 3), &text).unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 3), "ProDG blocksworld 3's goal, clear tops included");
    assert!(g.patterns.iter().any(|p| p == "stack tops `(clear ?x)`: yellow_block, red_block"), "{:?}", g.patterns);

    // Over the whole goal: red tops the first sentence's stack, the second puts pink on it.
    let ts = things(&d, "blocksworld", 3);
    let g = read(&d, &ts, "Put red over purple. Then put pink over red.").unwrap();
    assert_eq!(atoms(&g), set(&["(on red_block purple_block)", "(on pink_block red_block)", "(clear pink_block)"]));
    // "under" chains the other way: the top is the last block named.
    let g = read(&d, &ts, "Stack pink under green under yellow").unwrap();
    assert!(atoms(&g).contains("(clear yellow_block)") && !atoms(&g).contains("(clear pink_block)"), "{g:?}");

    // None as shipped.
    let plain = domain("blocksworld");
    assert!(plain.knowledge.goal.as_ref().unwrap().stack_top.is_none());
    let g = read(&plain, &ts, &text).unwrap();
    assert!(!g.atoms.iter().any(|a| a.starts_with("(clear")), "{g:?}");

    // A rule that does not say which side is on top is the knowledge file's error, named.
    let mut bad = with_stack_top();
    bad.knowledge.goal.as_mut().unwrap().stack_top.as_mut().unwrap().stacked = "(on ?x)".into();
    let e = read(&bad, &ts, &text).unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::BadRule);
    assert!(e.to_string().contains("[goal.stack_top]") && e.to_string().contains("(on ?x)"), "{e}");
}

#[test]
fn the_sliced_state_the_instruction_implies_is_evidence_for_the_initial_state() {
    let d = domain("cooking");
    let g =
        read(&d, &things(&d, "cooking", 8), "Slice the cucumber and place the sliced cucumbers and tomatoes in a bowl")
            .unwrap();
    let described: Vec<&str> = g.evidence.described.iter().map(|x| x.object.as_str()).collect();
    assert!(described.contains(&"tomato") && described.contains(&"cucumber"), "{g:?}");
    assert!(g.evidence.asked.contains("(is-sliced cucumber)") && !g.evidence.asked.contains("(is-sliced tomato)"));
}

/// (domain, scene, instruction, expected goal): worded as people word these tasks, none of them
/// ProDG's sentences.
const PARAPHRASES: &[(&str, usize, &str, &[&str])] = &[
    ("cooking", 2, "Cut the tomato, then put it into the bowl.", &["(is-sliced tomato)", "(at tomato bowl)"]),
    ("cooking", 3, "Dice the carrot. Place the carrot in the dish.", &["(is-sliced carrot)", "(at carrot bowl)"]),
    (
        "cooking",
        6,
        "Chop both the carrot and the cucumber and put them in the bowl",
        &["(is-sliced carrot)", "(is-sliced cucumber)", "(at carrot bowl)", "(at cucumber bowl)"],
    ),
    (
        "cooking",
        7,
        "Please slice the cucumber, the carrot and the tomato, then move all of them to the bowl.",
        &[
            "(is-sliced cucumber)",
            "(is-sliced carrot)",
            "(is-sliced tomato)",
            "(at cucumber bowl)",
            "(at carrot bowl)",
            "(at tomato bowl)",
        ],
    ),
    (
        "cooking",
        8,
        "Put the already sliced tomato and the cucumber into the bowl after slicing the cucumber.",
        &["(at tomato bowl)", "(at cucumber bowl)", "(is-sliced tomato)", "(is-sliced cucumber)"],
    ),
    (
        "cooking",
        1,
        "Place the cucumber in the bowl once you have sliced it",
        &["(at cucumber bowl)", "(is-sliced cucumber)"],
    ),
    ("cooking", 4, "Put the whole carrot on the cutting board.", &["(at carrot cutting_board)"]),
    (
        "blocksworld",
        1,
        "Stack the pink block on the red one, the red on the yellow, and the yellow on the green.",
        &["(on pink_block red_block)", "(on red_block yellow_block)", "(on yellow_block green_block)"],
    ),
    (
        "blocksworld",
        1,
        "Build a tower from bottom to top: green, yellow, red, pink.",
        &["(on pink_block red_block)", "(on red_block yellow_block)", "(on yellow_block green_block)"],
    ),
    (
        "blocksworld",
        2,
        "Put the red cube on top of the blue cube, the blue on the purple and the purple on the pink",
        &["(on red_block blue_block)", "(on blue_block purple_block)", "(on purple_block pink_block)"],
    ),
    (
        "blocksworld",
        3,
        "Make two towers; yellow on green on pink, and red on purple.",
        &["(on yellow_block green_block)", "(on green_block pink_block)", "(on red_block purple_block)"],
    ),
    ("blocksworld", 6, "Place the purple block under the pink one.", &["(on pink_block purple_block)"]),
    (
        "blocksworld",
        9,
        "From top to bottom, stack purple, blue, green, yellow, red and orange.",
        &[
            "(on purple_block blue_block)",
            "(on blue_block green_block)",
            "(on green_block yellow_block)",
            "(on yellow_block red_block)",
            "(on red_block orange_block)",
        ],
    ),
    (
        "hanoi",
        1,
        "Transfer every disk onto the third peg, larger disks at the bottom.",
        &["(on pink_disk1 peg3)", "(on blue_disk1 pink_disk1)", "(on green_disk1 blue_disk1)"],
    ),
    (
        "hanoi",
        1,
        "Move the whole tower to the middle rod.",
        &["(on pink_disk1 peg2)", "(on blue_disk1 pink_disk1)", "(on green_disk1 blue_disk1)"],
    ),
    ("hanoi", 3, "Put all the discs on peg 3", &["(on orange_disk2 peg3)", "(on orange_disk1 orange_disk2)"]),
    (
        "hanoi",
        4,
        "Move both disks to the leftmost peg, keeping smaller ones on top.",
        &["(on orange_disk1 peg1)", "(on green_disk1 orange_disk1)"],
    ),
    ("hanoi", 4, "Put the green disk on the orange disk.", &["(on green_disk1 orange_disk1)"]),
    (
        "hanoi",
        1,
        "Move every ring to the right pole",
        &["(on pink_disk1 peg3)", "(on blue_disk1 pink_disk1)", "(on green_disk1 blue_disk1)"],
    ),
    (
        "hanoi",
        1,
        "Move the disks from the first peg to the last peg",
        &["(on pink_disk1 peg3)", "(on blue_disk1 pink_disk1)", "(on green_disk1 blue_disk1)"],
    ),
    ("blocksworld", 1, "I want the pink block on top of the red block", &["(on pink_block red_block)"]),
    ("blocksworld", 5, "Put the green block on the table", &["(ontable green_block)"]),
    (
        "blocksworld",
        1,
        "Place pink onto red, then red onto yellow, then yellow onto green",
        &["(on pink_block red_block)", "(on red_block yellow_block)", "(on yellow_block green_block)"],
    ),
    (
        "cooking",
        7,
        "Slice all the vegetables and put them in the bowl",
        &[
            "(is-sliced cucumber)",
            "(is-sliced carrot)",
            "(is-sliced tomato)",
            "(at cucumber bowl)",
            "(at carrot bowl)",
            "(at tomato bowl)",
        ],
    ),
    ("cooking", 4, "Chop the carrot into the bowl", &["(is-sliced carrot)", "(at carrot bowl)"]),
    (
        "cooking",
        4,
        "Slice the carrot and the tomato, put the carrot in the bowl and the tomato on the cutting board",
        &["(is-sliced carrot)", "(is-sliced tomato)", "(at carrot bowl)", "(at tomato cutting_board)"],
    ),
];

#[test]
fn held_out_paraphrases_give_the_expected_goals() {
    let mut wrong = Vec::new();
    for (name, n, text, want) in PARAPHRASES {
        let d = domain(name);
        match read(&d, &things(&d, name, *n), text) {
            Ok(g) if atoms(&g) == set(want) => {}
            Ok(g) => wrong.push(format!("{name} {n} `{text}`: got {:?} ({:?})", g.atoms, g.patterns)),
            Err(e) => wrong.push(format!("{name} {n} `{text}`: {e}")),
        }
    }
    assert!(wrong.is_empty(), "{} of {} wrong:\n{}", wrong.len(), PARAPHRASES.len(), wrong.join("\n"));
}

#[test]
fn already_sliced_is_evidence_even_when_slicing_is_asked() {
    let d = domain("cooking");
    let g = read(
        &d,
        &things(&d, "cooking", 8),
        "Put the already sliced tomato and the cucumber into the bowl after slicing the cucumber.",
    )
    .unwrap();
    let t: Vec<_> = g.evidence.described.iter().filter(|x| x.object == "tomato").collect();
    assert!(t.len() == 1 && t[0].already, "{g:?}");
    assert!(
        !g.evidence.described.iter().any(|x| x.object == "cucumber"),
        "the adjective does not reach `the cucumber`: {g:?}"
    );
}

#[test]
fn a_missing_relation_word_in_a_chain_is_read_as_a_list_and_said() {
    let d = domain("blocksworld");
    let g = read(&d, &things(&d, "blocksworld", 4), "orange over yellow over blue purple over red").unwrap();
    assert!(atoms(&g).contains("(on blue_block purple_block)"), "{g:?}");
    assert!(g.warnings.iter().any(|w| w.contains("`blue purple`")), "{:?}", g.warnings);
}

#[test]
fn what_the_grammar_cannot_read_is_said_plainly_with_the_llm_options() {
    let cases: &[(&str, usize, &str, GoalErrorKind, Option<&str>)] = &[
        ("cooking", 1, "Make me a sandwich", GoalErrorKind::UnknownWord, Some("sandwich")),
        ("cooking", 1, "Slice the potato and put it in the bowl", GoalErrorKind::UnknownWord, Some("potato")),
        ("cooking", 4, "Put the vegetable in the bowl", GoalErrorKind::Ambiguous, Some("the vegetable")),
        ("blocksworld", 1, "Put the block on the red block", GoalErrorKind::Ambiguous, Some("the block")),
        ("blocksworld", 1, "pink over", GoalErrorKind::Incomplete, None),
        (
            "hanoi",
            1,
            "Move all disks to the rightmost peg with larger disks on top",
            GoalErrorKind::Contradiction,
            None,
        ),
        ("hanoi", 1, "", GoalErrorKind::NoGoal, None),
        ("cooking", 1, "Slice it", GoalErrorKind::Incomplete, Some("it")),
        ("cooking", 4, "Put the carrot in the bowl in the cutting board", GoalErrorKind::Incomplete, Some("in")),
        // Negation is not understood: refused, not read as "slice the carrot".
        ("cooking", 4, "Don't slice the carrot", GoalErrorKind::UnknownWord, Some("dont")),
        // A tower's named end in the middle of its list says no order.
        ("blocksworld", 1, "Pink, then green at the bottom, then red", GoalErrorKind::Contradiction, None),
        (
            "blocksworld",
            1,
            "Green at the bottom, then yellow, with pink on top and red on top",
            GoalErrorKind::Contradiction,
            None,
        ),
        // "both" of three vegetables, and an ordinal with no noun to take.
        ("cooking", 7, "Slice both vegetables", GoalErrorKind::Ambiguous, Some("both vegetables")),
        ("hanoi", 1, "Move all disks to the third", GoalErrorKind::Incomplete, Some("the third")),
        // A word a size rule does not know is named, not skipped.
        (
            "hanoi",
            1,
            "Move all disks to peg 3, larger disks below unless red",
            GoalErrorKind::UnknownWord,
            Some("unless"),
        ),
        (
            "hanoi",
            1,
            "Move all disks to peg 3, never a larger disk below a smaller one",
            GoalErrorKind::Contradiction,
            None,
        ),
        ("cooking", 4, "Never slice the carrot", GoalErrorKind::Incomplete, None),
        // A clause that says only what is not so now tells the scene (`not_yet.rs`): no goal.
        ("cooking", 4, "The carrot is not sliced", GoalErrorKind::NoGoal, None),
        ("cooking", 4, "The carrot is not sliced on purpose", GoalErrorKind::UnknownWord, Some("not")),
        // "rebuild" is moving, but which tower and where is not said.
        ("blocksworld", 1, "Rebuild the tower", GoalErrorKind::Incomplete, Some("rebuild the tower")),
    ];
    for (name, n, text, kind, symbol) in cases {
        let d = domain(name);
        let e = read(&d, &things(&d, name, *n), text).unwrap_err();
        assert_eq!(e.kind, *kind, "`{text}`: {e}");
        if let Some(s) = symbol {
            assert_eq!(e.symbol.as_deref(), Some(*s), "`{text}`: {e}");
            assert!(e.at.is_some(), "`{text}`: {e}");
        }
        let shown = e.to_string();
        assert!(
            shown.contains("--llm-url") && shown.contains("OPENAI_BASE_URL") && shown.contains(kind.code()),
            "{shown}"
        );
    }
    let e = pattern_goal::estimate(None, &[], "anything").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::NoGrammar);
}

/// Random word salad over the grammar's and the scene's words: every sentence gets an answer
/// (a goal or a named error), never a panic or a hang.
#[test]
fn word_salad_never_panics() {
    let words = [
        "slice",
        "the",
        "tomato",
        "and",
        "put",
        "it",
        "in",
        "on",
        "over",
        "under",
        "bowl",
        "all",
        "disks",
        "peg",
        "3",
        ",",
        ".",
        ":",
        ";",
        "then",
        "both",
        "them",
        "from",
        "bottom",
        "to",
        "top",
        "sliced",
        "already",
        "red",
        "blue",
        "block",
        "rightmost",
        "third",
        "while",
        "larger",
        "below",
        "table",
        "cucumbers",
        "after",
        "slicing",
        "tower",
        "first",
        "one",
        "of",
        "a",
        "with",
        "at the bottom",
        "on top",
        "never",
        "slices",
        "contain",
        "once",
        "is",
        "on the right end",
        "goes",
        "along with",
        "from the bottom up",
        "the last one",
        "smaller",
        "has been",
    ];
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |n: usize| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % n
    };
    for (name, n) in [("cooking", 4), ("blocksworld", 2), ("hanoi", 5)] {
        let d = domain(name);
        let ts = things(&d, name, n);
        for _ in 0..1000 {
            let len = 1 + next(14);
            let text: Vec<&str> = (0..len).map(|_| words[next(words.len())]).collect();
            let text = text.join(" ");
            if let Err(e) = read(&d, &ts, &text) {
                assert!(e.to_string().contains("--llm-url"), "{text}: {e}");
            }
        }
    }
}

/// The structures behind the first test set's five wrong goals (tests/rewordings.rs), in
/// sentences written here: each is read right where English says one thing, and refused where
/// it may say two. Expected goals by hand.
#[test]
fn lists_floated_quantifiers_and_several_stacks_read_right_or_refuse() {
    let cooking = domain("cooking");
    let things4 = things(&cooking, "cooking", 4);
    let sliced_in_bowl = set(&["(at carrot bowl)", "(at tomato bowl)", "(is-sliced carrot)", "(is-sliced tomato)"]);
    // A participle after a list whose later members share its determiner is said of them all.
    for text in
        ["The tomato and carrot sliced, then both in the bowl.", "Put the tomato and carrot, chopped, in the bowl."]
    {
        let g = read(&cooking, &things4, text).unwrap_or_else(|e| panic!("`{text}`: {e}"));
        assert_eq!(atoms(&g), sliced_in_bowl, "`{text}`: {:?}", g.patterns);
    }
    // With a determiner of its own, the last member may be the only one meant: refused.
    let e = read(&cooking, &things4, "The tomato and the carrot sliced, then both in the bowl.").unwrap_err();
    assert_eq!((e.kind, e.symbol.as_deref(), e.at), (GoalErrorKind::Ambiguous, Some("sliced"), Some(27)), "{e}");
    // "them all" is what "them" names, never every object of the place's classes (the knife).
    let things7 = things(&cooking, "cooking", 7);
    let g = read(&cooking, &things7, "Chop each vegetable, then put them all in the bowl.").unwrap();
    let want =
        ["cucumber", "carrot", "tomato"].iter().flat_map(|v| [format!("(at {v} bowl)"), format!("(is-sliced {v})")]);
    assert_eq!(atoms(&g), want.collect::<BTreeSet<_>>(), "{:?}", g.patterns);

    let blocks = domain("blocksworld");
    let things8 = things(&blocks, "blocksworld", 8);
    // Several stacks in one ordered list: where it splits is not said.
    for (text, word) in [
        ("Make two stacks: green, yellow, pink, red, orange, purple from the bottom up.", "stacks"),
        ("Bottom to top, the towers are green, yellow, pink, red, orange, purple.", "towers"),
    ] {
        let e = read(&blocks, &things8, text).unwrap_err();
        assert_eq!((e.kind, e.symbol.as_deref()), (GoalErrorKind::Ambiguous, Some(word)), "`{text}`: {e}");
    }
    // Each tower after its label ("one tower is ..., and the other is ..."): the split is said,
    // and the sentence's order holds for both.
    let g = read(
        &blocks,
        &things8,
        "Bottom to top, one tower is green, yellow, pink and the other is red, orange, purple.",
    )
    .unwrap();
    let want = [
        "(on yellow_block green_block)",
        "(on pink_block yellow_block)",
        "(on orange_block red_block)",
        "(on purple_block orange_block)",
    ];
    assert_eq!(atoms(&g), set(&want), "{g:?}");
    let things10 = things(&blocks, "blocksworld", 10);
    for text in [
        "Make a tower of blue over pink over red and another of yellow over orange over green.",
        "The first tower, top to bottom: blue, pink, red. The second, top to bottom: yellow, orange, green.",
        "Build the first tower with red at the bottom, then pink, then blue on top; and the second with green at \
         the bottom, then orange, then yellow on top.",
    ] {
        assert_eq!(atoms(&read(&blocks, &things10, text).unwrap()), truth_goal("blocksworld", 10), "{text}");
    }
    // "the other blocks" names blocks, no tower: on the table and on red at once is refused.
    let e = read(&blocks, &things8, "Put pink on red and the other one on the table.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Contradiction, "{e}");
    // Two lists, each ended by ";", under a heading of two stacks.
    let g = read(
        &blocks,
        &things8,
        "Make two stacks: green, yellow, pink from the bottom up; red, orange, purple from the bottom up.",
    )
    .unwrap();
    let want = ["(on yellow_block green_block)", "(on pink_block yellow_block)", "(on orange_block red_block)"];
    assert!(want.iter().all(|a| g.atoms.contains(&a.to_string())), "{:?}", g.atoms);
    assert!(g.atoms.contains(&"(on purple_block orange_block)".to_string()), "{:?}", g.atoms);
    // A collective noun ends its phrase: "the tower" is a heading, "orange" the list's first.
    let things4 = things(&blocks, "blocksworld", 4);
    let g =
        read(&blocks, &things4, "From the top down, the tower has to be orange, yellow, blue, purple, red.").unwrap();
    let chain = ["(on orange_block yellow_block)", "(on yellow_block blue_block)", "(on blue_block purple_block)"];
    assert!(chain.iter().all(|a| g.atoms.contains(&a.to_string())), "{:?}", g.atoms);

    // "the stack of disks" names each disk twice; each is placed once, never on itself.
    let hanoi = domain("hanoi");
    let g =
        read(&hanoi, &things(&hanoi, "hanoi", 2), "Put the tower of disks on peg three, larger disks below.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 2), "{:?}", g.patterns);
}

/// A count without a noun names the objects just named. It once read as every object of the
/// place's classes, so "put all three in the bowl" put the knife there too.
#[test]
fn a_count_without_a_noun_names_the_objects_just_named() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 7);
    let g = read(&d, &ts, "Cut the tomato, the carrot and the cucumber, and move all three into the bowl").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 7), "{g:?}");
    let g = read(&d, &ts, "Chop the carrot, then the cucumber; put the two in the bowl").unwrap();
    let want = ["(is-sliced carrot)", "(is-sliced cucumber)", "(at carrot bowl)", "(at cucumber bowl)"];
    assert_eq!(atoms(&g), set(&want), "{g:?}");
    // Fewer named than counted, or no kind named over a place's several kinds: not guessed.
    for text in ["Slice the carrot and put all three in the bowl", "Put all of the objects in the bowl"] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{text}: {e}");
    }
    // A count the scene does not have is not this scene's task.
    let e = read(&d, &ts, "Slice all four vegetables").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::NoObject, "{e}");
}

/// A place said after an action that moves nothing is where the objects are or where the action
/// is done. "slice every vegetable on the counter" once read as a placement on the counter.
#[test]
fn a_place_after_an_action_that_moves_nothing_is_where_things_are() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 7);
    // The scene's vegetables are on the counter: a description.
    let g = read(&d, &ts, "First slice every vegetable on the counter, then move them all to the bowl").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 7), "{g:?}");
    let g = read(&d, &ts, "Slice every vegetable on the counter").unwrap();
    assert_eq!(atoms(&g), set(&["(is-sliced carrot)", "(is-sliced cucumber)", "(is-sliced tomato)"]), "{g:?}");
    // Not there yet: where to slice it, when a later clause places it elsewhere...
    let ts = things(&d, "cooking", 3);
    let g = read(&d, &ts, "Chop the carrot on the cutting board and put it in the bowl").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 3), "{g:?}");
    // ...and otherwise maybe where it should end up: refused.
    let e = read(&d, &ts, "Chop the carrot on the cutting board").unwrap_err();
    assert_eq!((e.kind, e.symbol.as_deref()), (GoalErrorKind::Ambiguous, Some("on the cutting board")), "{e}");
    // "into" still places it.
    let g = read(&d, &ts, "Chop the carrot into the bowl").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 3), "{g:?}");
}

/// Structures of English the grammar reads (issue 20 item 5), each in a sentence of its own.
#[test]
fn gapping_relatives_pick_up_verbs_and_purpose_clauses() {
    let cooking = domain("cooking");
    let ts = things(&cooking, "cooking", 2);
    for text in [
        // A verb that picks up names the objects; the action then has them.
        "Grab the tomato, slice it and put it in the bowl",
        "Get the tomato cut into pieces and put them in the bowl",
        // A hyphenated word read as its parts.
        "Put the tomato in the bowl once it is well-sliced",
    ] {
        match read(&cooking, &ts, text) {
            Ok(g) => assert_eq!(atoms(&g), truth_goal("cooking", 2), "{text}: {g:?}"),
            Err(e) => assert!(text.contains("well-sliced") && e.symbol.as_deref() == Some("well"), "{text}: {e}"),
        }
    }
    // The place of the clause before, for a clause of objects alone.
    let ts = things(&cooking, "cooking", 4);
    let g =
        read(&cooking, &ts, "Slice the carrot and the tomato. Put the carrot in the bowl, then the tomato").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 4), "{g:?}");

    let bw = domain("blocksworld");
    let ts = things(&bw, "blocksworld", 2);
    let want = truth_goal("blocksworld", 2);
    for text in [
        "Red on top of blue, which sits on purple, which in turn sits on pink.",
        "Stack the blocks so that red is on blue, blue is on purple and purple is on pink.",
        "Pink at the bottom, purple on it, then blue, and red at the top.",
    ] {
        assert_eq!(atoms(&read(&bw, &ts, text).unwrap()), want, "{text}");
    }
    // "under it" runs the other way than the ends say.
    let e = read(&bw, &ts, "Pink at the bottom, purple under it, then blue, and red at the top.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Contradiction, "{e}");
    // In a chain domain a clause of objects alone is not given the last place: "stack orange on
    // green, then yellow" may mean yellow on orange.
    assert!(read(&bw, &ts, "Put red on blue, then purple.").is_err());

    let hanoi = domain("hanoi");
    let ts = things(&hanoi, "hanoi", 5);
    for text in [
        "Move all seven disks to the right end peg, and no disk may ever sit on a smaller one.",
        "Move the tower to the third rod one disk at a time, always keeping smaller discs above larger discs.",
    ] {
        assert_eq!(atoms(&read(&hanoi, &ts, text).unwrap()), truth_goal("hanoi", 5), "{text}");
    }
}

/// Readings that would lose part of the task are refused, located: "in slices" with no action
/// before it asks for one, and "there" is a place said before.
#[test]
fn words_that_would_drop_part_of_the_task_are_refused() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 10);
    for (text, word) in [
        ("Get the tomato into the bowl in slices.", "slices"),
        ("Slice the tomato and put it in the bowl. The carrot, already sliced, goes there too.", "there"),
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!((e.kind, e.symbol.as_deref()), (GoalErrorKind::UnknownWord, Some(word)), "{text}: {e}");
    }
    // Pegs by letter, and "the final peg".
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 1);
    for text in ["Move the disks from peg A to peg C.", "Move every disk onto the final peg."] {
        assert_eq!(atoms(&read(&h, &ts, text).unwrap()), truth_goal("hanoi", 1), "{text}");
    }
}

/// An ordinal over a phrase naming no kind, where a place may be of several kinds, is refused:
/// "the third tower" in hanoi once read as the third of the disks and pegs together.
#[test]
fn an_ordinal_of_no_kind_over_several_kinds_is_refused() {
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 1);
    let e = read(&h, &ts, "Move the disks to the third tower.").unwrap_err();
    assert_eq!((e.kind, e.symbol.as_deref()), (GoalErrorKind::Ambiguous, Some("the third tower")), "{e}");
}

/// A later clause that places an object again says where it ends up; one clause placing it in
/// two places, or "leave"/"stay" with a place (where it is now, or where it should stay), is
/// refused.
#[test]
fn a_later_placement_says_where_an_object_ends_up() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 2);
    let g = read(&d, &ts, "Put the tomato on the cutting board, slice it, then move it into the bowl.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 2), "{g:?}");
    let e = read(&d, &ts, "Slice the tomato and put it in the bowl, leaving the knife on the counter.").unwrap_err();
    assert_eq!((e.kind, e.symbol.as_deref()), (GoalErrorKind::Ambiguous, Some("leaving")), "{e}");
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 1);
    let g = read(&h, &ts, "Move the disks to the middle peg and then to the right peg.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    // Two blocks on one: refused.
    let b = domain("blocksworld");
    let ts = things(&b, "blocksworld", 1);
    let e = read(&b, &ts, "Put pink on red. Put yellow on red.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Contradiction, "{e}");
}

/// "but" joins clauses ("put them in the bowl, but slice them first"); before a phrase it
/// excepts ("all but the tomato"), which the grammar does not read: refused, never all of them.
#[test]
fn but_before_a_phrase_is_refused() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 7);
    for text in ["Slice all but the tomato.", "Slice every vegetable but the tomato and put them in the bowl."] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!((e.kind, e.symbol.as_deref()), (GoalErrorKind::UnknownWord, Some("but")), "{text}: {e}");
    }
    let ts = things(&d, "cooking", 4);
    let g = read(&d, &ts, "Put the carrot and the tomato in the bowl, but slice them first.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 4), "{g:?}");
}

/// A tool used is no antecedent: "slice the cucumber using the knife and put it in a bowl" once
/// put the knife in the bowl.
#[test]
fn a_tool_used_is_not_what_it_refers_to() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 1);
    let g = read(&d, &ts, "Slice the cucumber using the knife and put it in a bowl.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 1), "{g:?}");
}

/// "the slices of each" (of both, of them, of all three) after a noun made by an action is
/// every object that action was just asked of, not only the last clause's; "the slices" alone
/// after objects cut one clause each may be the last one's or all of theirs, and is refused, as
/// is "of each" after one object.
#[test]
fn what_an_action_made_of_each_is_every_object_it_was_asked_of() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 4);
    for text in [
        "Cut the tomato, cut the carrot, and move the slices of each to the bowl.",
        "Slice the carrot, then slice the tomato, and put the slices of them in the bowl.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("cooking", 4), "{text}: {g:?}");
    }
    for text in [
        "Cut the tomato, cut the carrot, and move the slices to the bowl.",
        "Cut the tomato and move the slices of each to the bowl.",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{text}: {e}");
    }
    let ts = things(&d, "cooking", 7);
    let g =
        read(&d, &ts, "Cut the carrot, cut the tomato, cut the cucumber, and put the slices of all three in the bowl.")
            .unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 7), "{g:?}");
}

/// Where disks stack widest first, a colour named again in a tower told in order is the next
/// narrower disk of that colour up the tower: the size rule makes it certain. A list that names
/// a colour fewer times than it has disks, or that then does not narrow upward, is refused.
#[test]
fn a_colour_named_again_in_a_tower_is_told_apart_by_the_size_rule() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 10);
    for text in [
        "On the last peg, from the bottom up: orange, pink, yellow, pink, blue.",
        "Rebuild the stack on the right peg: orange at the bottom, then pink, yellow, pink, and blue on top.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 10), "{text}: {g:?}");
    }
    for text in [
        "On the last peg, from the bottom up: orange, pink, yellow, blue.",
        "On the last peg, from the bottom up: orange, pink, yellow, blue, pink.",
        "On the last peg, from the top down: orange, pink, yellow, pink, blue.",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert!(matches!(e.kind, GoalErrorKind::Ambiguous | GoalErrorKind::Contradiction), "{text}: {e}");
    }
}

/// Places among their kind counted otherwise: "the first peg from the right", "two pegs to the
/// right" (from where the disks stand now, which must be one peg), and a place after the objects
/// before where they go, which says where they are now and must hold of each ("everything on
/// the left peg": in hanoi 4 the orange disk is on the middle one, so it is refused).
#[test]
fn places_counted_from_the_right_or_from_here_and_where_things_are_now() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    for text in [
        "Move the tower to the first peg from the right.",
        "Move the stack two pegs to the right.",
        "The disks on the left peg should all end up on the right peg.",
        "Take the tower on the left and put it on the last peg.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{text}: {g:?}");
    }
    let g = read(&d, &ts, "Move the tower to the second peg from the right.").unwrap();
    assert!(atoms(&g).contains("(on pink_disk1 peg2)"), "{g:?}");
    for text in ["Move the tower three pegs to the right.", "Move the tower to the last peg from the right."] {
        assert!(read(&d, &ts, text).is_err(), "{text}");
    }
    let ts = things(&d, "hanoi", 4);
    for text in ["Everything on the left peg goes onto the right peg.", "Move the disks one peg to the right."] {
        assert!(read(&d, &ts, text).is_err(), "{text}");
    }
}

/// Size rules in other words: the other case after "or" ("on a bigger disk or an empty peg",
/// "either on a bigger disk or on the peg itself"), a breach denied ("without breaking the size
/// rule"), "down" as a verb's particle ("never setting a disk down on a smaller one"). A rule
/// turned around is still refused.
#[test]
fn size_rules_in_other_words() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    for text in [
        "Move the disks to the last peg; a disk may only go on a bigger disk or an empty peg.",
        "Move the disks to the last peg so that each disk sits either on a larger disk or on the peg itself.",
        "Move the disks to the last peg without breaking the size rule.",
        "Move the disks to the last peg, never setting a disk down on a smaller one.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{text}: {g:?}");
    }
    for text in [
        "Move the disks to the last peg, setting a bigger disk down on a smaller one.",
        "Move the disks to the last peg; a disk may only go on a smaller disk or an empty peg.",
        "Move the disks to the last peg, breaking the size rule.",
    ] {
        assert!(read(&d, &ts, text).is_err(), "{text}");
    }
}

/// A quantifier after a list says its predicate of every member ("the carrot and the tomato,
/// each cut into slices", "..., all sliced"), where a bare participle after "the carrot and the
/// tomato" is still refused unless a verb of wanting takes them ("I'd like the carrot and the
/// tomato sliced"); "every slice", "all the slices" are of every object the action was
/// asked of; "would you mind ..." asks politely.
#[test]
fn quantified_predicates_every_slice_and_polite_requests() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 4);
    for text in [
        "I want the carrot and the tomato in the bowl, each cut into slices.",
        "I'd like the carrot and the tomato all sliced and in the bowl.",
        "Cut the tomato, cut the carrot, and put every slice in the bowl.",
        "Would you mind slicing the tomato and the carrot and putting them in the bowl?",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("cooking", 4), "{text}: {g:?}");
    }
    // Outside the object of a verb of wanting, the participle may be the last object's alone.
    let e = read(&d, &ts, "Put the carrot and the tomato sliced in the bowl.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{e}");
    // The object of "want", "need", "like" is a small clause: the participle is the whole list's.
    let g = read(&d, &ts, "I'd like the carrot and the tomato sliced and in the bowl.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 4), "{g:?}");
}

/// "Reverse the stack", "flip the tower over", "turn the stack upside down": the scene's one
/// stack in the opposite order; a purpose after it is checked against that tower and refused
/// where it disagrees; a goal after "then" is read as ever.
#[test]
fn a_stack_reversed_is_the_scenes_stack_in_the_opposite_order() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 5);
    for text in [
        "Reverse the order of the stack.",
        "Flip the stack over so that green is at the bottom and yellow at the top.",
        "Turn the tower upside down so that yellow is on red, red on blue, blue on orange and orange on green.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("blocksworld", 5), "{text}: {g:?}");
    }
    for text in ["Reverse the stack so that green ends up on top.", "Reverse the stack so that red is on yellow."] {
        assert!(read(&d, &ts, text).is_err(), "{text}");
    }
    let ts = things(&d, "blocksworld", 2);
    let g = read(&d, &ts, "Flip the stack over, then put the red block on the blue one.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
}

/// "keep the tops of both stacks clear": the state of the top of each tower the goal builds,
/// as many towers as said ("both": two), else refused.
#[test]
fn the_tops_of_the_stacks_are_the_tops_of_the_towers_built() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 3);
    let g =
        read(&d, &ts, "Put green on pink, yellow on green and red on purple, and keep the tops of both stacks clear.")
            .unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 3), "{g:?}");
    let e = read(&d, &ts, "Put green on pink and yellow on green; keep the tops of both stacks clear.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{e}");
}

/// Other words for what the grammar reads: "looks the same as it does now" (the order kept),
/// "X is the base", "as its base" (the bottom), "what I need is ..." and "for its part" (no
/// goal of their own).
#[test]
fn other_words_for_orders_bottoms_and_asides() {
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 1);
    let g = read(&h, &ts, "Move the disks to the last peg so that the tower looks the same as it does now.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 2);
    let g = read(&d, &ts, "Build a stack where pink is the base, purple sits on it, then blue, and red goes on top.")
        .unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
    let ts = things(&d, "blocksworld", 5);
    let g = read(&d, &ts, "From the top down, what I want is yellow, red, blue, orange, green.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 5), "{g:?}");
    let ts = things(&d, "blocksworld", 6);
    let g =
        read(&d, &ts, "Put the yellow block on the orange one; the pink one, for its part, goes on purple.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 6), "{g:?}");
}

/// A heading that places the disks before a body of relations ("Rebuild the stack on the third
/// peg: green on blue and blue on pink") is a sentence of its own; what the body says must then
/// keep the widest at the bottom: no goal puts a disk on a clearly narrower one.
#[test]
fn a_heading_before_relations_and_no_disk_on_a_narrower_one() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "Move the stack to the third peg: green on blue and blue on pink.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    for text in ["Move the stack to the third peg: blue on green and green on pink.", "Put pink on green."] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Contradiction, "{text}: {e}");
    }
}

/// A place said first, before a comma and a verb whose clause names no place, is that clause's
/// place: "On the last peg, put the pink disk, then ...", "In the bowl, put the carrot and the
/// tomato".
#[test]
fn a_place_said_first_is_the_next_clauses_place() {
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 1);
    let g = read(&h, &ts, "On the last peg, set the pink disk, then blue on pink and green on blue.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let d = domain("cooking");
    let ts = things(&d, "cooking", 4);
    let g = read(&d, &ts, "In the bowl, put the carrot and the tomato, both sliced.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 4), "{g:?}");
}

/// Parentheses: a list of names after a group is its members (its count must be theirs); "(A is
/// the left one)" says the lettering again; a tower told in them is checked against the goal;
/// an unmatched one is refused.
#[test]
fn what_is_said_in_parentheses() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 7);
    let g = read(&d, &ts, "Cut all three vegetables (tomato, cucumber and carrot) and put them in the bowl.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 7), "{g:?}");
    assert!(read(&d, &ts, "Cut all three vegetables (tomato, carrot) and put them in the bowl.").is_err());
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 1);
    for text in [
        "Move the three disks (pink at the bottom, then blue, then green) to the last peg.",
        "Move the disks from peg A to peg C (A is the left one).",
    ] {
        let g = read(&h, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{text}: {g:?}");
    }
    for text in [
        "Move the three disks (green at the bottom, then blue, then pink) to the last peg.",
        "Move the disks from peg A to peg C (A is the right one).",
        "Move the disks (to the last peg.",
    ] {
        assert!(read(&h, &ts, text).is_err(), "{text}");
    }
}

/// "..., and remember: <rule>": the rule after the goal is a sentence of its own, checked as
/// ever (a rule turned around is refused).
#[test]
fn a_rule_after_remember_and_a_colon() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "Move the tower to the last peg, and remember: smaller disks go on bigger ones.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let e =
        read(&d, &ts, "Move the tower to the last peg, and remember: bigger disks go on smaller ones.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Contradiction, "{e}");
}

/// "Put the whole stack onto the orange block (in the same order)": where blocks chain, the
/// scene's one stack in its order, its bottom on the place; a place inside the stack is refused.
#[test]
fn a_stack_moved_whole_keeps_its_order() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 9);
    for text in ["Move the whole tower onto the orange block.", "Put the stack on the orange block, in the same order."]
    {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("blocksworld", 9), "{text}: {g:?}");
    }
    let ts = things(&d, "blocksworld", 5);
    assert!(read(&d, &ts, "Move the stack onto the green block.").is_err());
}

/// A pronoun after a list that holds an object the action cannot take is not narrowed to the
/// objects it can: "slicing it" after "the carrot ... with the knife" read `(is-sliced knife)`
/// (found by hand, 2026-12-21; a knife is a tool, and `is-sliced` takes a vegetable).
#[test]
fn a_pronoun_over_an_object_the_action_cannot_take_is_refused_at_the_pronoun() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 3);
    let e = read(&d, &ts, "Put the carrot in the bowl with the knife after slicing it.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{e}");
    assert_eq!(e.symbol.as_deref(), Some("it"), "{e}");
    assert!(e.message.contains("knife"), "{e}");
    // Named alone, the same pronoun reads as before.
    let g = read(&d, &ts, "Put the carrot in the bowl after slicing it.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 3), "{g:?}");
}

/// "and don't ever put ...", "do not put ...", "nothing big on anything small": a rule whose verb
/// follows a negation, checked as ever (a rule turned around is refused); a negated goal outside
/// a rule is not read.
#[test]
fn a_rule_after_a_negated_verb() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 3);
    for text in [
        "Move both disks to peg three and don't ever place a large disk on a small one.",
        "Move both disks to peg three and do not put a wide disk on a narrow one.",
        "Move both disks to peg three, nothing big on anything smaller.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 3), "{text}: {g:?}");
    }
    for text in [
        "Move both disks to peg three and don't ever place a small disk on a large one.",
        "Move both disks to peg three, nothing small on anything larger.",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Contradiction, "{text}: {e}");
    }
    assert!(read(&d, &ts, "Don't move the disks to the last peg.").is_err());
}

/// A tower told by its ends with links between ("orange at the bottom, pink on it, blue on pink,
/// and purple on top"): a link to "it" or to the member named just before adds no member; a link
/// to any other member is not read.
#[test]
fn a_towers_ends_beside_links_to_the_member_before() {
    let h = domain("hanoi");
    let ts = things(&h, "hanoi", 2);
    let g = read(
        &h,
        &ts,
        "Stack the disks on the third peg with orange at the bottom, pink on it, blue on pink and purple on top.",
    )
    .unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 2), "{g:?}");
    let text =
        "Stack the disks on the third peg with orange at the bottom, pink on it, blue on orange and purple on top.";
    assert!(read(&h, &ts, text).is_err(), "{text}");
    let b = domain("blocksworld");
    let ts = things(&b, "blocksworld", 1);
    let g = read(&b, &ts, "Green at the bottom, yellow on green, red on yellow, and pink on top.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
    let text = "Green at the bottom, yellow on green, red on green, and pink on top.";
    assert!(read(&b, &ts, text).is_err(), "{text}");
}

/// "a tower starting with green: yellow, red, then pink": the member the heading's order starts
/// from is the list's first (it was dropped with the heading, and the goal left green out; found
/// by hand, 2026-12-21).
#[test]
fn the_member_a_headings_order_starts_from_begins_the_list() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    for text in [
        "Build a tower starting with green: yellow, red, then pink.",
        "Make a stack going up from green: yellow, red, pink.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{text}: {g:?}");
    }
    let ts = things(&d, "blocksworld", 2);
    let g = read(&d, &ts, "One tower, working down from red: blue, purple, pink.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
}

/// Hanoi's "below", "beneath", "under": the disk after it goes on the one before; turned
/// against the sizes, refused.
#[test]
fn a_disk_below_another() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 4);
    let g =
        read(&d, &ts, "Move both disks onto the rightmost peg, with the orange one beneath the green one.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 4), "{g:?}");
    let text = "Move both disks onto the rightmost peg, with the green one beneath the orange one.";
    assert!(read(&d, &ts, text).is_err(), "{text}");
}

/// "the peg" where there are several: the peg named last ("Move the tower to peg 3: orange on
/// the peg, ..."); with none named before, it is not guessed.
#[test]
fn the_kind_alone_is_the_one_of_that_kind_named_last() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "Stack the disks on peg three: pink on the peg, blue on pink, green on blue.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let e = read(&d, &ts, "Pink on the peg, blue on pink, green on blue.").unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{e}");
}

/// "the empty peg on the right": its side says which; "the empty peg" alone says it by a state
/// the grammar does not read, and is refused at "empty".
#[test]
fn an_empty_peg_told_by_its_side() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "Move the three disks onto the empty peg furthest to the right.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let e = read(&d, &ts, "Move the three disks onto the empty peg.").unwrap_err();
    assert_eq!(e.symbol.as_deref(), Some("empty"), "{e}");
}

/// A place used as a verb, as the knowledge lists it ("bowl it" = "put it in the bowl"); a
/// synonym of the place ("dish it") is no verb, and the place as the subject of a heading
/// ("Bowl: ...") is not one either.
#[test]
fn a_place_used_as_a_verb() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 3);
    for text in ["Cut the carrot and bowl it.", "Slice the carrot, then bowl.", "Bowl the carrot after slicing it."] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("cooking", 3), "{text}: {g:?}");
    }
    assert!(read(&d, &ts, "Cut the carrot and dish it.").is_err());
}

/// "the tomato is done", "tomato's done": already in the state of the domain's one action that
/// makes things (sliced); "when the cucumber is done" is a time to come, and is not read so.
#[test]
fn done_is_the_one_actions_state_already() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 8);
    for text in [
        "Cucumber needs slicing; the tomato is done. Both into the bowl.",
        "Slice the cucumber; tomato's done, so put both in the bowl.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("cooking", 8), "{text}: {g:?}");
    }
    assert!(read(&d, &ts, "When the cucumber is done, put it in the bowl.").is_err());
}

/// A place said first with a verb of going after it ("into the bowl it goes", "into the bowl go
/// both"), read in the usual order; with a verb that takes an object ("into the bowl put the
/// carrot") it is not turned round, and is refused.
#[test]
fn a_place_first_with_a_verb_of_going() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 3);
    for text in ["Slice the carrot, and into the bowl it goes.", "Slice the carrot; into the bowl goes the carrot."] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("cooking", 3), "{text}: {g:?}");
    }
    assert!(read(&d, &ts, "Slice the carrot. Into the bowl put the carrot.").is_err());
}

/// A count of a kind in a heading that is every object of that kind in the scene ("A puzzle of
/// three disks: move them all ...") names them for a pronoun after it; a count that is not the
/// scene's names none, and the pronoun is refused.
#[test]
fn a_headings_count_of_a_kind_names_them() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "A puzzle of three disks: move them all to the last peg.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    assert!(read(&d, &ts, "A puzzle of four disks: move them all to the last peg.").is_err());
}

/// "so it goes yellow on red, red on blue, ...": a pronoun right before a chain's first object
/// is the chain itself; after "flip the stack" the chain is still checked against the reversal.
#[test]
fn a_pronoun_before_a_chain_is_the_chain() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 5);
    let text = "Flip the stack around so it goes yellow on red, red on blue, blue on orange, orange on green.";
    let g = read(&d, &ts, text).unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 5), "{g:?}");
    let text = "Flip the stack around so it goes green on orange, orange on blue, blue on red, red on yellow.";
    assert!(read(&d, &ts, text).is_err(), "{text}");
}

/// Terse notations: "/" lists as a comma, "|" parts one list from the next as ";", and "=",
/// "->" or "=>" put what follows a heading as ":"; a sign is never dropped ("small blue / green"
/// is two disks, not one name).
#[test]
fn notation_signs_read_as_the_punctuation_they_stand_for() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 8);
    for text in [
        "Two stacks, top to bottom: green / yellow / pink | purple / orange / red",
        "end state -> green on yellow, yellow on pink | purple on orange, orange on red",
        "goal => green on yellow on pink | purple on orange on red",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("blocksworld", 8), "{text}: {g:?}");
    }
    let ts = things(&d, "blocksworld", 2);
    assert!(read(&d, &ts, "red -> blue").is_err());
}

/// An order in parentheses ("Tower (bottom up): A, B", "right peg: A, B (top down)") is the
/// heading's order, whichever side of the list it stands; read the other way round, the list is
/// another tower, or against the sizes, refused.
#[test]
fn an_order_in_parentheses_is_the_headings() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    for text in ["Tower (bottom up): green, yellow, red, pink.", "Tower: pink, red, yellow, green (from the top)."] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{text}: {g:?}");
    }
    let g = read(&d, &ts, "Tower (bottom up): pink, red, yellow, green.").unwrap();
    assert_ne!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "right peg: pink, blue, green (bottom up)").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    assert!(read(&d, &ts, "Right peg (top down): pink, blue, green.").is_err());
}

/// A heading that is a peg alone ("right peg: A, B, C") is where the list stands, as "on the
/// right peg:" says; one of state words before it ("final: right peg = ...") only says the
/// goal follows. A chain after such a heading is refused, not read without its bottom's place.
#[test]
fn a_heading_that_is_a_peg_alone_places_the_list() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    for text in ["right peg: pink, blue, green", "final: the third peg = green / blue / pink"] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{text}: {g:?}");
    }
    assert!(read(&d, &ts, "the right peg: green on blue, blue on pink").is_err());
}

/// An existential "there" with a modal verb of being ("there should be", "there needs to be")
/// only says the phrase after it is to be; "there is" may tell the scene as it is, and is not
/// read so.
#[test]
fn an_existential_there_with_a_modal_says_the_goal() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 1);
    let g = read(&d, &ts, "There must be a sliced cucumber in the bowl.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 1), "{g:?}");
    assert!(read(&d, &ts, "There is a sliced cucumber in the bowl.").is_err());
}

/// "out of" after a stack's noun ("a tower out of the four blocks") is its "of"; elsewhere
/// ("take the cucumber out of the bowl") it stays unread.
#[test]
fn out_of_after_a_stacks_noun_says_what_it_is_made_of() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    let g = read(&d, &ts, "Build a tower out of the blocks, bottom up: green, yellow, red, pink.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
    let d = domain("cooking");
    let ts = things(&d, "cooking", 1);
    assert!(read(&d, &ts, "Take the cucumber out of the bowl.").is_err());
}

/// Where the relation does not chain (hanoi), "A on B on C on the peg" is a chain said once,
/// read as "A on B, B on C, C on the peg"; with only two disks before a peg ("green on the
/// orange disk on the right peg") the middle phrase may name a disk by where it is: refused.
#[test]
fn a_chain_said_once_where_the_relation_does_not_chain() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "green on blue on pink on the right peg").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let ts = things(&d, "hanoi", 4);
    assert!(read(&d, &ts, "Put the green disk on the orange disk on the right peg.").is_err());
}

/// A reversal ends at "and" before a verb as it does at "then": "flip the tower over and put
/// red on blue" reverses the stack and puts red on it; what contradicts the reversal is refused.
/// A stack named by its blocks ("the pink-purple-blue stack") is reversed only when they are
/// the scene's stack; "it" after the reversal, as the place, is the stack's new top.
#[test]
fn a_reversal_ends_at_and_before_a_verb() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 2);
    let g = read(&d, &ts, "Flip the tower over and put red on blue.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
    assert!(read(&d, &ts, "Reverse the tower and put red on pink.").is_err());
    // The stack named by its blocks: only the scene's stack, all of it.
    let g = read(&d, &ts, "Turn the pink-purple-blue stack upside down and put red on blue.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
    assert!(read(&d, &ts, "Turn the pink-purple stack upside down and put red on blue.").is_err());
    assert!(read(&d, &ts, "Turn the pink-red-blue stack upside down and put red on blue.").is_err());
    // "it", the stack just reversed, as the last place is its new top; never the thing moved.
    let g = read(&d, &ts, "Turn the stack upside down and put red on top of it.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
    assert!(read(&d, &ts, "Reverse the stack, then put it on red.").is_err());
    assert!(read(&d, &ts, "Reverse the stack, then put red under it.").is_err());
    // One block "on top" right after the reversal goes on its top; a member of it is refused.
    let g = read(&d, &ts, "Reverse the stack, then put red on top.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
    assert!(read(&d, &ts, "Reverse the stack, then put pink on top.").is_err());
    assert!(read(&d, &ts, "Put red on top.").is_err());
    // "add" puts, and ends the reversal as another verb does.
    let g = read(&d, &ts, "Turn the stack upside down and add the red block on top of the blue one.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 2), "{g:?}");
}

/// A parenthesis after a name that holds only an end of the tower ("green (base), yellow, red,
/// pink (top)") says that end, as "green at the bottom" does.
#[test]
fn an_end_in_parentheses_after_a_name_is_that_end() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    let g = read(&d, &ts, "One tower: green (base), yellow, red, pink (top).").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
    let g = read(&d, &ts, "One tower: green (top), yellow, red, pink (bottom).").unwrap();
    assert_ne!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
}

/// A tower told by its ends after a heading that is only its place ("On the right peg: orange
/// at the bottom, green on top") stands on that place; against the sizes it is refused.
#[test]
fn a_tower_by_its_ends_after_a_place_heading_stands_there() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 4);
    for text in
        ["On the right peg: orange at the bottom, green on top", "right peg: orange at the bottom, green on top"]
    {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("hanoi", 4), "{text}: {g:?}");
    }
    assert!(read(&d, &ts, "On the right peg: green at the bottom, orange on top").is_err());
}

/// A list of things put somewhere, its first member said "first" ("orange first, then pink,
/// ..., and purple last"), goes on from the bottom up; after a verb that takes things off it is
/// not read so, and against the sizes it is refused.
#[test]
fn a_first_to_last_list_of_things_put_is_from_the_bottom_up() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 2);
    let g = read(&d, &ts, "Move all four discs to the right peg. Orange first, then pink, then blue, and purple last.")
        .unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 2), "{g:?}");
    assert!(read(
        &d,
        &ts,
        "Move all four discs to the right peg: purple first, then blue, then pink, and orange last."
    )
    .is_err());
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    assert!(read(&d, &ts, "Take the blocks off the tower: pink first, then red, then yellow, and green last.").is_err());
}

/// A parenthesis after a place named by its position that names the same position again ("the
/// third peg (the right one)") is dropped; one that names another is refused.
#[test]
fn a_place_said_again_in_parentheses_is_dropped_when_it_agrees() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "Move all disks to the third peg (the right one).").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    assert!(read(&d, &ts, "Move all disks to the third peg (the left one).").is_err());
    assert!(read(&d, &ts, "Move all disks to the middle peg (the third one).").is_err());
}

/// Where the relation builds towers, "leave X on Y" and "X stays on Y" are in the goal, read as
/// "put"; elsewhere ("leaving the knife on the board") still refused.
#[test]
fn what_stays_in_a_tower_is_in_the_goal() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 4);
    let g =
        read(&d, &ts, "Leave purple on red, then stack blue on purple, yellow on blue and orange on yellow.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 4), "{g:?}");
    let d = domain("cooking");
    let ts = things(&d, "cooking", 1);
    assert!(read(&d, &ts, "Slice the cucumber and put it in the bowl, leaving the knife on the board.").is_err());
}

/// After a verb of keeping, "as it is" and "where it is" only say the thing is there now: they
/// go ("leaving purple on red as it is"); elsewhere ("put purple where it is") refused.
#[test]
fn as_it_is_after_a_verb_of_keeping_goes() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 4);
    let text = "Put blue on purple, yellow on blue and orange on yellow, leaving purple on red as it is.";
    let g = read(&d, &ts, text).unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 4), "{g:?}");
    assert!(read(&d, &ts, "Put purple where it is.").is_err());
}

/// "keep" with named objects and a relation that builds towers ("keep purple on red") says what
/// stays in the tower, in the goal; as a rule ("keeping every disk on a larger one", "keeping
/// its order") it stays a rule; in cooking it is not read.
#[test]
fn keep_with_a_towers_relation_places() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 4);
    let g = read(&d, &ts, "Keep purple on red, and put blue on purple, yellow on blue and orange on yellow.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 4), "{g:?}");
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 5);
    let g = read(&d, &ts, "Carry the whole stack over to the third peg, keeping every disk on a larger one.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 5), "{g:?}");
    let d = domain("cooking");
    let ts = things(&d, "cooking", 1);
    assert!(read(&d, &ts, "Slice the cucumber and put it in the bowl; keep the knife on the board.").is_err());
}

/// A sentence that opens by saying it speaks of the present ("Right now the purple block is on
/// the pink one") tells the scene, not the goal: refused, never read as a goal.
#[test]
fn a_sentence_of_the_present_is_no_goal() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 6);
    assert!(read(&d, &ts, "Right now the purple block is on the pink one. Put yellow on orange.").is_err());
    assert!(read(&d, &ts, "At the moment the purple block is on the pink one. Put yellow on orange.").is_err());
}

/// A verb of exchanging with a purpose ("swap the red and purple blocks so that red is on
/// purple") says in the purpose where they end up; without one it is refused.
#[test]
fn a_swap_with_a_purpose_is_the_purpose() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 6);
    let g = read(&d, &ts, "Switch the pink and purple blocks so that pink is on purple, and put yellow on orange.")
        .unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 6), "{g:?}");
    assert!(read(&d, &ts, "Swap pink and purple, and put yellow on orange.").is_err());
}

/// The lexicon's cut results and states include halves ("halve the carrot", "the tomato
/// halves"), wedges, strips and cubes.
#[test]
fn halves_and_wedges_are_cut_results() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 3);
    for text in
        ["Halve the carrot and put the halves in the bowl.", "Cut the carrot into wedges and drop them in the bowl."]
    {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("cooking", 3), "{text}: {g:?}");
    }
}

/// A tower told by its two ends and the members "in between" them is the list from end to end;
/// several members need their order said, one does not.
#[test]
fn members_in_between_a_towers_ends() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    let g =
        read(&d, &ts, "Build a tower with green at the bottom, pink on top, and yellow and red in between, going up.")
            .unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
    assert!(
        read(&d, &ts, "Build a tower with green at the bottom, pink on top, and yellow and red in between.").is_err()
    );
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let g = read(&d, &ts, "On the right peg: pink at the bottom, green on top, and blue in between.").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
}

/// Where disks stack, a purpose that says a tower's end first ("so that the pink one is at the
/// bottom, ...") is the goal; "is lowest", "is highest" after a name is that end.
#[test]
fn a_purpose_that_names_a_towers_end_and_is_lowest() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 1);
    let text = "Shift all three rings onto the rightmost rod so that the pink one is lowest, the blue ring sits on the pink, and the green ring sits on the blue.";
    let g = read(&d, &ts, text).unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 1), "{g:?}");
    let text = "Shift all three rings onto the rightmost rod so that the green one is lowest, the blue ring sits on the green, and the pink ring sits on the blue.";
    assert!(read(&d, &ts, text).is_err());
}

/// "the same as now", "stacked the same as it is now" is the order kept, as "in the same order
/// as now" is; without its "now" it is not read so.
#[test]
fn the_same_as_now_is_the_order_kept() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 9);
    let g = read(&d, &ts, "Move the tower onto the orange block, stacked the same as it is now.").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 9), "{g:?}");
    assert!(read(&d, &ts, "Move the tower onto the orange block, the same as the red one.").is_err());
}

/// After a verb that picks up ("grab the sliced carrot"), a state said before the noun of an
/// action that makes things holds as after "put"; one that makes nothing ("the clear red
/// block") only picks the object out.
#[test]
fn a_state_before_a_picked_noun_holds() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 10);
    let text =
        "Take the sliced carrot off the board and drop it in the bowl; then chop the tomato and put it in the bowl.";
    let g = read(&d, &ts, text).unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 10), "{g:?}");
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 2);
    let g = read(&d, &ts, "Take the clear red block and put it on the blue one.").unwrap();
    assert_eq!(atoms(&g), set(&["(on red_block blue_block)"]), "{g:?}");
}

/// A sentence that only says something is free ("Nothing else matters.", "The red block
/// doesn't matter.") says nothing of the goal, and is dropped; the same words inside a sentence
/// that says more are still refused.
#[test]
fn a_sentence_that_frees_something_is_dropped() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 6);
    for text in [
        "Put pink on purple and yellow on orange. Nothing else matters.",
        "Put pink on purple and yellow on orange. The red block doesn't matter.",
    ] {
        let g = read(&d, &ts, text).unwrap();
        assert_eq!(atoms(&g), truth_goal("blocksworld", 6), "{text}: {g:?}");
    }
    assert!(read(&d, &ts, "Put pink on purple and yellow on orange. Red doesn't matter on blue.").is_err());
}

/// A goal that stacks things in a ring ("pink on red and red on pink", or a longer one) cannot
/// hold, however it was read: refused as a contradiction, never emitted.
#[test]
fn a_ring_of_stacked_things_is_refused() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 1);
    for text in [
        "Put pink on red and red on pink.",
        "Put pink on red, red on yellow and yellow on pink.",
        "pink on red on yellow on pink",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Contradiction, "{text}: {e}");
    }
    assert!(read(&d, &ts, "Put pink on red, red on yellow and yellow on green.").is_ok());
}

/// An "and" before more than one member of an ordered list ("green, yellow, pink and purple,
/// orange, red, top to bottom") may part two lists: refused, never read as one tower; an "and"
/// before the last member, or after an order that parts the lists, still reads.
#[test]
fn an_and_inside_an_ordered_list_is_refused() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 8);
    for text in [
        "green, yellow, pink and purple, orange, red, top to bottom",
        "green/yellow/pink and purple/orange/red top to bottom",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{text}: {e}");
    }
    let ts = things(&d, "blocksworld", 1);
    let g = read(&d, &ts, "top to bottom: pink, red, yellow and green").unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 1), "{g:?}");
}

/// "them" after one object named last, where another of its class was named before ("slice the
/// cucumber, slice the carrot, then put them in the bowl"), may mean both: refused, never read as
/// the last one alone; after one object alone it is that object's pieces.
#[test]
fn a_plural_pronoun_after_one_of_several_is_refused() {
    let d = domain("cooking");
    let ts = things(&d, "cooking", 6);
    for text in [
        "Slice the cucumber, slice the carrot, then put them in the bowl.",
        "Slice the cucumber. Slice the carrot. Put them in the bowl.",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Ambiguous, "{text}: {e}");
    }
    let ts = things(&d, "cooking", 1);
    let g = read(&d, &ts, "Cut the cucumber into slices and put them in the bowl.").unwrap();
    assert_eq!(atoms(&g), truth_goal("cooking", 1), "{g:?}");
}

/// "has" after a place is what it holds only where the sentence speaks of the goal ("Goal: the
/// right rod has ...", "the right rod should have ..."); "the left peg has four disks" may tell
/// the scene, and is not read as a goal.
#[test]
fn has_after_a_place_holds_only_in_a_goal() {
    let d = domain("hanoi");
    let ts = things(&d, "hanoi", 2);
    let g = read(&d, &ts, "Goal: the right rod has orange (bottom), pink, blue, purple (top).").unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 2), "{g:?}");
    assert!(read(&d, &ts, "The right peg has orange, pink, blue, purple from the bottom up.").is_err());
}

/// "Build a single tower with red at the bottom and orange at the top", with more blocks in the
/// scene, does not say what stands between the ends: refused, never read as orange right on red;
/// so with "one", "a", "the" or no article, and in hanoi. Said to stand right on each other, or
/// with the other blocks placed already, the two ends read as before.
#[test]
fn a_single_tower_told_by_two_ends_alone_is_refused() {
    let d = domain("blocksworld");
    let ts = things(&d, "blocksworld", 4);
    for text in [
        "Build a single tower with red at the bottom and orange at the top.",
        "Build one tower with red at the bottom and orange at the top.",
        "Build a tower with red at the bottom and orange at the top.",
        "Build the tower with red at the bottom and orange at the top.",
        "Red at the bottom and orange at the top.",
    ] {
        let e = read(&d, &ts, text).unwrap_err();
        assert_eq!(e.kind, GoalErrorKind::Incomplete, "{text}: {e}");
    }
    let g = read(&d, &ts, "Build a tower with red at the bottom and orange directly on top.").unwrap();
    assert_eq!(g.atoms, ["(on orange_block red_block)"], "{g:?}");
    let g = read(&d, &ts, "Build a tower with just those two, red at the bottom and orange at the top.").unwrap();
    assert_eq!(g.atoms, ["(on orange_block red_block)"], "{g:?}");
    let three = things(&d, "blocksworld", 3);
    let text = "Build a tower with pink at the bottom, green on it, and yellow on top. Then build one with purple at the bottom and red at the top.";
    assert!(read(&d, &three, text).is_ok());
    let h = domain("hanoi");
    let e = read(
        &h,
        &things(&h, "hanoi", 2),
        "Build one tower on the third peg with orange at the bottom and purple at the top.",
    )
    .unwrap_err();
    assert_eq!(e.kind, GoalErrorKind::Incomplete, "{e}");
    let g = read(
        &h,
        &things(&h, "hanoi", 4),
        "Build one tower on the third peg with orange at the bottom and green at the top.",
    )
    .unwrap();
    assert_eq!(atoms(&g), truth_goal("hanoi", 4), "{g:?}");
    let g = read(
        &d,
        &ts,
        "Build a single tower with red at the bottom and orange at the top: red, purple, blue, yellow, orange.",
    )
    .unwrap();
    assert_eq!(atoms(&g), truth_goal("blocksworld", 4), "{g:?}");
}
