//! The plan validator: hand-written ProDG plans, their corruptions, ADL semantics on a small
//! synthetic domain, plan-file syntax, and agreement with VAL on the plans Fast Downward found
//! for GPT-4's ProDG problems.
mod common;

use common::*;
use pddl::validate::{parse_plan, validate, Validation};
use pddl::{Code, Domain, Problem, SourceFile};
use std::path::Path;

fn domain_of(path: &Path) -> Domain {
    pddl::parse_domain(&load(path)).value.expect("domain parses")
}

fn problem_of(path: &Path) -> Problem {
    pddl::parse_problem(&load(path)).value.expect("problem parses")
}

fn check(domain: &Domain, problem: &Problem, plan: &str) -> Validation {
    let file = SourceFile::new("test.plan", plan);
    let steps = parse_plan(&file).unwrap_or_else(|e| panic!("plan parses: {}", e[0].short()));
    validate(domain, problem, &steps)
}

fn prodg_task(domain: &str, k: u32) -> (Domain, Problem) {
    let root = prodg().join(domain);
    (domain_of(&root.join("domain.pddl")), problem_of(&root.join(format!("problems/problem{k}.pddl"))))
}

/// The failure's code, 1-based step and deciding atoms, for compact assertions.
fn failure(v: &Validation) -> (Code, Option<usize>, Vec<String>, String) {
    let f = v.failure.as_ref().expect("a failure");
    assert!(!v.valid);
    (f.code, f.step, f.atoms.clone(), f.message.clone())
}

const COOKING1: &str = "\
(pick a_bot cucumber counter)
(place a_bot cucumber cutting_board)
(slice b_bot cucumber knife cutting_board)
(pick a_bot cucumber cutting_board)
(place a_bot cucumber bowl)
; cost = 5 (unit cost)
";

const BLOCKS1: &str = "\
(pick-up yellow_block robot)
(stack yellow_block green_block robot)
(pick-up red_block robot)
(stack red_block yellow_block robot)
(pick-up pink_block robot)
(stack pink_block red_block robot)
";

const HANOI1: &str = "\
(move green_disk1 blue_disk1 peg3)
(move blue_disk1 pink_disk1 peg2)
(move green_disk1 peg3 blue_disk1)
(move pink_disk1 peg1 peg3)
(move green_disk1 blue_disk1 peg1)
(move blue_disk1 peg2 pink_disk1)
(move green_disk1 peg1 blue_disk1)
";

#[test]
fn hand_written_prodg_plans_are_valid() {
    for (dom, k, plan, len) in [("cooking", 1, COOKING1, 5), ("blocksworld", 1, BLOCKS1, 6), ("hanoi", 1, HANOI1, 7)] {
        let (d, p) = prodg_task(dom, k);
        let v = check(&d, &p, plan);
        assert!(v.valid, "{dom}{k}: {:?}", v.failure.map(|f| f.message));
        assert_eq!(v.steps_executed, len);
        assert_eq!(v.cost, len as f64);
    }
}

#[test]
fn cooking_five_two_vegetables() {
    let (d, p) = prodg_task("cooking", 5);
    let plan = "\
0: (pick a_bot cucumber counter)
1: (place a_bot cucumber cutting_board)
2: (slice b_bot cucumber knife cutting_board)
3: (pick a_bot cucumber cutting_board)
4: (place a_bot cucumber bowl)
5: (PICK A_BOT Tomato Counter)
6: (place a_bot tomato cutting_board)
7: (slice b_bot tomato knife cutting_board)
8: (pick a_bot tomato cutting_board)
9: (place a_bot tomato bowl)";
    assert!(check(&d, &p, plan).valid);
}

fn edit(plan: &str, f: impl FnOnce(&mut Vec<String>)) -> String {
    let mut lines: Vec<String> = plan.lines().map(str::to_string).collect();
    f(&mut lines);
    lines.join("\n")
}

#[test]
fn removed_step_fails_at_the_step_that_needed_it() {
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, &edit(COOKING1, |l| drop(l.remove(1))));
    let (code, step, atoms, msg) = failure(&v);
    assert_eq!((code, step), (Code::PreconditionViolated, Some(2)));
    assert_eq!(atoms, ["(at cucumber cutting_board)"]);
    assert!(msg.contains("(at cucumber cutting_board) is false"), "{msg}");
    assert_eq!(v.steps_executed, 1);
    let f = v.failure.unwrap();
    assert_eq!(f.step_text.as_deref(), Some("(slice b_bot cucumber knife cutting_board)"));
    // Located on the step's line of the plan file.
    assert_eq!(f.diagnostic.to_json().line, 2);
    assert!(f.diagnostic.notes.iter().any(|n| n.contains("no earlier step adds it")), "{:?}", f.diagnostic.notes);
}

#[test]
fn swapped_steps_fail_at_the_first() {
    let (d, p) = prodg_task("cooking", 1);
    let (code, step, atoms, _) = failure(&check(&d, &p, &edit(COOKING1, |l| l.swap(0, 1))));
    assert_eq!((code, step), (Code::PreconditionViolated, Some(1)));
    assert_eq!(atoms, ["(carry a_bot cucumber)"]);
}

#[test]
fn wrong_robot_fails_on_free() {
    let (d, p) = prodg_task("cooking", 1);
    let plan = edit(COOKING1, |l| l[0] = "(pick b_bot cucumber counter)".into());
    let v = check(&d, &p, &plan);
    let (code, step, atoms, msg) = failure(&v);
    assert_eq!((code, step), (Code::PreconditionViolated, Some(1)));
    assert_eq!(atoms, ["(free b_bot)"]);
    assert!(msg.contains("(free b_bot) is false"), "{msg}");
}

#[test]
fn hanoi_step_undone_by_an_earlier_one_names_it() {
    let (d, p) = prodg_task("hanoi", 1);
    // Step 3 moves green back onto peg3 — but step 1 already put it there: not (on green blue).
    let plan = edit(HANOI1, |l| l[2] = "(move green_disk1 blue_disk1 peg3)".into());
    let v = check(&d, &p, &plan);
    let (code, step, atoms, _) = failure(&v);
    assert_eq!((code, step), (Code::PreconditionViolated, Some(3)));
    assert_eq!(atoms, ["(on green_disk1 blue_disk1)"]);
    let notes = &v.failure.unwrap().diagnostic.notes;
    assert!(notes.iter().any(|n| n.contains("made false by step 1")), "{notes:?}");
}

#[test]
fn unknown_action_is_named_with_a_suggestion() {
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, &edit(COOKING1, |l| l[3] = "(pik a_bot cucumber cutting_board)".into()));
    let (code, step, _, _) = failure(&v);
    assert_eq!((code, step), (Code::UnknownAction, Some(4)));
    assert_eq!(v.steps_executed, 3);
    assert_eq!(v.failure.unwrap().diagnostic.help.as_deref(), Some("did you mean `pick`?"));
}

#[test]
fn extra_argument_is_wrong_arity() {
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, &edit(COOKING1, |l| l[0] = "(pick a_bot cucumber counter bowl)".into()));
    let (code, step, _, msg) = failure(&v);
    assert_eq!((code, step), (Code::PlanWrongArity, Some(1)));
    assert!(msg.contains("takes 3 arguments"), "{msg}");
    // The span covers the surplus argument.
    let f = v.failure.unwrap();
    assert_eq!(f.diagnostic.file.slice(f.diagnostic.span), "bowl");
}

#[test]
fn undeclared_object_and_wrong_type() {
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, &edit(COOKING1, |l| l[0] = "(pick a_bot carrot counter)".into()));
    assert_eq!(failure(&v).0, Code::PlanUndeclaredObject);
    let f = v.failure.unwrap();
    assert_eq!(f.diagnostic.file.slice(f.diagnostic.span), "carrot");

    let v = check(&d, &p, &edit(COOKING1, |l| l[0] = "(pick a_bot cucumber knife)".into()));
    let (code, step, _, msg) = failure(&v);
    assert_eq!((code, step), (Code::PlanTypeMismatch, Some(1)));
    assert!(msg.contains("must be of type location"), "{msg}");
}

#[test]
fn robot_is_an_object_although_its_type_has_no_parent() {
    // `robot` is declared without a parent; PDDL makes it an `object`, so `?obj - object` takes it.
    // VAL disagrees (see the module docs): the plan's steps are well typed for us.
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, "(pick a_bot a_bot counter)");
    let (code, _, atoms, _) = failure(&v);
    assert_eq!(code, Code::PreconditionViolated);
    assert_eq!(atoms, ["(available a_bot)"]);
}

#[test]
fn unmet_goal_lists_the_missing_atoms() {
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, &edit(COOKING1, |l| l.truncate(3)));
    let (code, step, atoms, msg) = failure(&v);
    assert_eq!((code, step), (Code::GoalNotReached, None));
    assert_eq!(atoms, ["(at cucumber bowl)"]);
    assert!(msg.contains("after the last step (step 3)"), "{msg}");
    assert_eq!(v.steps_executed, 3);

    let v = check(&d, &p, "; nothing\n");
    assert_eq!(failure(&v).2, ["(at cucumber bowl)", "(is-sliced cucumber)"]);
}

#[test]
fn json_output_carries_the_verdict_and_the_located_diagnostic() {
    let (d, p) = prodg_task("cooking", 1);
    let v = check(&d, &p, &edit(COOKING1, |l| l.swap(0, 1)));
    let js = serde_json::to_value(&v).unwrap();
    assert_eq!(js["valid"], false);
    assert_eq!(js["failure"]["code"], "precondition-violated");
    assert_eq!(js["failure"]["step"], 1);
    assert_eq!(js["failure"]["diagnostic"]["line"], 1);
    assert_eq!(js["failure"]["diagnostic"]["code"], "precondition-violated");
}

// ---- ADL semantics on a synthetic domain ----

const ADL_DOMAIN: &str = "(define (domain adl)
  (:requirements :adl :action-costs)
  (:types room - place box ball - item item place)
  (:constants hall - room)
  (:predicates (at ?i - item ?p - place) (lit ?r - room) (broken ?i - item) (marked ?x))
  (:functions (total-cost) - number (dist ?a ?b - place) - number)
  (:action walk :parameters (?a ?b - room)
    :precondition (and (not (= ?a ?b)) (or (lit ?a) (lit ?b)))
    :effect (increase (total-cost) (dist ?a ?b)))
  (:action sweep :parameters (?r - room)
    :precondition (forall (?i - item) (imply (at ?i ?r) (not (broken ?i))))
    :effect (and (forall (?i - item) (when (at ?i ?r) (and (not (at ?i ?r)) (at ?i hall))))
                 (increase (total-cost) 2)))
  (:action toggle :parameters (?r - room)
    :precondition (exists (?i - (either box ball)) (at ?i ?r))
    :effect (and (when (lit ?r) (not (lit ?r))) (when (not (lit ?r)) (lit ?r))))
  (:action mark :parameters (?x - object)
    :precondition (not (marked ?x))
    :effect (and (not (marked ?x)) (marked ?x))))";

const ADL_PROBLEM: &str = "(define (problem p) (:domain adl)
  (:objects kitchen attic - room b1 - box c1 - ball)
  (:init (lit kitchen) (at b1 kitchen) (at c1 attic) (broken c1)
         (= (dist kitchen attic) 5) (= (dist attic kitchen) 5) (= (total-cost) 0))
  (:goal (and (at b1 hall) (lit attic) (marked b1))))";

fn adl() -> (Domain, Problem) {
    let d = pddl::parse_domain(&SourceFile::new("adl.pddl", ADL_DOMAIN)).ok().expect("domain");
    let p = pddl::parse_problem(&SourceFile::new("adl-p.pddl", ADL_PROBLEM)).ok().expect("problem");
    (d, p)
}

#[test]
fn adl_plan_with_costs_from_function_values() {
    let (d, p) = adl();
    let v = check(&d, &p, "(walk kitchen attic)\n(sweep kitchen)\n(toggle attic)\n(mark b1)\n(mark hall)");
    assert!(v.valid, "{:?}", v.failure.map(|f| f.message));
    assert_eq!(v.cost, 7.0);
}

#[test]
fn conditional_effects_read_the_pre_state() {
    let (d, p) = adl();
    // toggle on a lit room: `(when (lit ?r) (not (lit ?r)))` fires, `(when (not (lit ?r)) ...)`
    // does not (its condition is read before the step), so the kitchen ends dark.
    let v = check(&d, &p, "(toggle kitchen)\n(walk kitchen attic)");
    let (code, step, atoms, msg) = failure(&v);
    assert_eq!((code, step), (Code::PreconditionViolated, Some(2)));
    assert!(msg.contains("none of the alternatives"), "{msg}");
    assert_eq!(atoms, ["(lit kitchen)"]);
}

#[test]
fn add_wins_over_delete_and_negation_is_explained() {
    let (d, p) = adl();
    let v = check(&d, &p, "(mark b1)\n(mark b1)");
    let (code, step, atoms, msg) = failure(&v);
    assert_eq!((code, step), (Code::PreconditionViolated, Some(2)));
    assert_eq!(atoms, ["(marked b1)"]);
    assert!(msg.contains("(not (marked b1)) is false because (marked b1) holds"), "{msg}");
}

#[test]
fn forall_and_equality_failures_name_the_instance() {
    let (d, p) = adl();
    let (_, _, atoms, msg) = failure(&check(&d, &p, "(sweep attic)"));
    assert!(msg.contains("for ?i = c1"), "{msg}");
    assert_eq!(atoms, ["(broken c1)"]);
    let (_, _, _, msg) = failure(&check(&d, &p, "(walk kitchen kitchen)"));
    assert!(msg.contains("kitchen and kitchen are the same object"), "{msg}");
    // `either` in a quantifier, and a failing exists.
    let (_, _, _, msg) = failure(&check(&d, &p, "(sweep kitchen)\n(toggle kitchen)"));
    assert!(msg.contains("no ?i - (either box ball) makes (at ?i kitchen) true"), "{msg}");
}

#[test]
fn constants_are_objects_and_subtypes_check() {
    let (d, p) = adl();
    // `hall` is a domain constant of type room; b1 is a box, not a room.
    assert_eq!(failure(&check(&d, &p, "(walk hall hall)")).0, Code::PreconditionViolated);
    let (code, _, _, msg) = failure(&check(&d, &p, "(walk b1 kitchen)"));
    assert_eq!(code, Code::PlanTypeMismatch);
    assert!(msg.contains("`b1` is of type box"), "{msg}");
}

#[test]
fn undefined_cost_is_reported() {
    let (d, p) = adl();
    let (code, step, _, msg) = failure(&check(&d, &p, "(walk kitchen hall)"));
    assert_eq!((code, step), (Code::UndefinedCost, Some(1)));
    assert!(msg.contains("(dist kitchen hall)"), "{msg}");
}

// ---- plan files ----

#[test]
fn plan_syntax_variants() {
    let f = SourceFile::new("p", "; header\n\n0.000: (Pick A b)  [1]\n1: (place a\n   b) ; two lines\n(done)\n");
    let steps = parse_plan(&f).unwrap();
    assert_eq!(steps.len(), 3);
    assert_eq!(steps[0].action.key(), "pick");
    assert_eq!(steps[0].args.len(), 2);
    assert_eq!(steps[1].text(), "(place a b)");
    assert_eq!(steps[2].args.len(), 0);
    assert!(parse_plan(&SourceFile::new("p", "")).unwrap().is_empty());
}

#[test]
fn plan_syntax_errors_are_all_reported() {
    let f = SourceFile::new("p", "pick a b\n(place (a) b)\n()\n(x ?y)\n(unclosed");
    let errs = parse_plan(&f).unwrap_err();
    let codes: Vec<Code> = errs.iter().map(|d| d.code).collect();
    assert_eq!(codes.iter().filter(|c| **c == Code::PlanSyntax).count(), 6, "{codes:?}");
    assert!(codes.contains(&Code::UnclosedParen));
}

#[test]
fn never_panics_on_odd_plans() {
    let (d, p) = prodg_task("cooking", 1);
    for plan in ["(", ")", "(()", "(pick)", "(pick a_bot)", "[1]", "0:", "(pick a_bot cucumber counter) [x]", "\u{0}"] {
        let f = SourceFile::new("p", plan);
        if let Ok(steps) = parse_plan(&f) {
            let _ = validate(&d, &p, &steps);
        }
    }
}

// ---- agreement with VAL on GPT-4's problems ----

/// Agreement with VAL's plan_ok on the Fast Downward plans for GPT-4's problems, three ways:
/// simulation alone; the checker first (strict PDDL), as `vilain validate` does; the checker in
/// VAL-compatible mode first. Simulation alone may only disagree where VAL rejects the problem
/// outright (syntax_ok=0): VAL then never says "Plan valid", whatever the plan.
#[test]
fn gpt4_plans_agree_with_val() {
    let (Some(gpt), Some(truth)) = (shared("prodg-gpt4-plain"), shared("prodg")) else { return };
    let tsv = std::fs::read_to_string(gpt.join("val_verdicts.tsv")).unwrap();
    let modes = ["simulation", "strict check + simulation", "val-compat check + simulation"];
    let mut agree = [0usize; 3];
    let mut differ: [Vec<String>; 3] = Default::default();
    let (mut total, mut plan_files, mut plan_files_valid, mut unparsed) = (0, 0, 0, Vec::new());
    for line in tsv.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let (dom, k, syntax_ok, plan_ok) = (f[0], f[1], f[2] == "1", f[3] == "1");
        let plans: Vec<_> =
            (1..=10).map(|n| gpt.join(dom).join(format!("plans/problem{k}.{n}"))).take_while(|p| p.exists()).collect();
        if plans.is_empty() {
            continue;
        }
        let dfile = load(&truth.join(dom).join("domain.pddl"));
        let pfile = load(&gpt.join(dom).join(format!("problems/problem{k}.pddl")));
        let d = pddl::parse_domain(&dfile).value.unwrap();
        let Some(p) = pddl::parse_problem(&pfile).ok().ok() else {
            unparsed.push(format!("{dom}{k}"));
            continue;
        };
        let verdicts: Vec<bool> = plans
            .iter()
            .map(|path| parse_plan(&load(path)).is_ok_and(|steps| validate(&d, &p, &steps).valid))
            .collect();
        plan_files += verdicts.len();
        plan_files_valid += verdicts.iter().filter(|v| **v).count();
        let sim = verdicts.contains(&true);
        let strict = pddl::check_sources(&dfile, Some(&pfile), pddl::Mode::Strict).ok();
        let compat = pddl::check_sources(&dfile, Some(&pfile), pddl::Mode::ValCompat).ok();
        total += 1;
        for (i, ours) in [sim, strict && sim, compat && sim].into_iter().enumerate() {
            if ours == plan_ok {
                agree[i] += 1;
            } else {
                differ[i].push(format!("{dom}{k} (ours {ours}, VAL syntax_ok {syntax_ok} plan_ok {plan_ok})"));
            }
        }
        if sim != plan_ok {
            assert!(!syntax_ok && !plan_ok, "{dom} {k}: simulation says {sim}, VAL plan_ok={plan_ok}");
        }
    }
    eprintln!(
        "GPT-4 problems with plans: {total}; plan files valid by simulation: {plan_files_valid}/{plan_files}; \
               problems that do not parse: {unparsed:?}"
    );
    for i in 0..3 {
        eprintln!("agreement with VAL plan_ok, {}: {}/{total}; differ: {:?}", modes[i], agree[i], differ[i]);
    }
    // The claim in crates/pddl/README.md: checked first (either verdict), then simulated, the
    // problems agree with VAL's `Plan valid` on all 72. (Simulation alone differs only where VAL
    // rejects the problem itself, asserted in the loop.)
    assert_eq!(total, 72, "GPT-4 problems with Fast Downward plans");
    assert_eq!(agree[1], total, "strict check + simulation vs VAL plan_ok: {:?}", differ[1]);
    assert_eq!(agree[2], total, "val-compat check + simulation vs VAL plan_ok: {:?}", differ[2]);
}

/// Every plan a reference planner found must validate, at the cost the planner reported.
/// `tests/data/reference_plans` holds Fast Downward's (lama-first) plans for ProDG and the
/// corpus, as `bench/compare.py --save-plans DIR` writes them: DIR/planner/suite/domain/task.plan.
/// `VILAIN_PLANS_DIR=bench/results/plans cargo test -p pddl --test validate saved` checks a fresh
/// run's instead. Every plan file is accounted for: validated, or (corpus plans, only outside CI)
/// skipped because `../shared/benchmarks` is absent.
#[test]
fn saved_reference_plans_validate() {
    let dir = match std::env::var("VILAIN_PLANS_DIR") {
        Ok(d) => repo_root().join(d),
        Err(_) => Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference_plans"),
    };
    let mut pairs: Vec<(String, String, std::path::PathBuf, std::path::PathBuf)> = Vec::new();
    let corpus = shared("benchmarks");
    if let Some(root) = &corpus {
        for (d, p) in benchmark_pairs(root) {
            let dom = p.parent().unwrap().file_name().unwrap().to_string_lossy().to_string();
            pairs.push(("corpus".into(), format!("{dom}/{}", p.file_stem().unwrap().to_string_lossy()), d, p));
        }
    }
    for (d, p) in prodg_pairs(&prodg()) {
        let dom = d.parent().unwrap().file_name().unwrap().to_string_lossy().to_string();
        pairs.push(("prodg".into(), format!("{dom}/{}", p.file_stem().unwrap().to_string_lossy()), d, p));
    }
    let planners: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.path())
        .collect();
    let (mut checked, mut bad) = (Vec::new(), Vec::new());
    for planner in &planners {
        for (suite, task, d, p) in &pairs {
            let plan = planner.join(suite).join(format!("{task}.plan"));
            if !plan.exists() {
                continue;
            }
            let (dom, prob) = (domain_of(d), problem_of(p));
            checked.push(plan.to_string_lossy().replace('\\', "/"));
            let file = load(&plan);
            // The planner's own cost, when compare.py recorded it as `; cost = N`.
            let claimed = file.text().lines().find_map(|l| l.strip_prefix("; cost = ")?.parse::<f64>().ok());
            match parse_plan(&file) {
                Ok(steps) => {
                    let v = validate(&dom, &prob, &steps);
                    if !v.valid {
                        bad.push(format!("{}: {}", plan.display(), v.failure.unwrap().message));
                    } else if claimed.is_some_and(|c| (c - v.cost).abs() > 1e-6) {
                        bad.push(format!("{}: cost {} but the planner says {claimed:?}", plan.display(), v.cost));
                    }
                }
                Err(e) => bad.push(format!("{}: {}", plan.display(), e[0].short())),
            }
        }
    }
    // Plan files that match no task: corpus plans when ../shared/benchmarks is absent (outside
    // CI only: `shared` fails the test under CI), anything else is a stray file.
    let unmatched: Vec<String> = plan_files(&dir).into_iter().filter(|f| !checked.contains(f)).collect();
    let skipped = if corpus.is_none() { unmatched.iter().filter(|f| f.contains("/corpus/")).count() } else { 0 };
    eprintln!(
        "saved plans in {}: {} validated, {} rejected, {skipped} skipped",
        dir.display(),
        checked.len(),
        bad.len()
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    assert!(!checked.is_empty(), "no plan found under {}", dir.display());
    assert_eq!(unmatched.len(), skipped, "plan files that match no task: {unmatched:?}");
}

/// Every `*.plan` file below `dir`, as a path with `/` separators.
fn plan_files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "plan") {
                out.push(p.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out
}

#[test]
fn failures_render_with_their_code() {
    let (d, p) = prodg_task("cooking", 1);
    for plan in [edit(COOKING1, |l| drop(l.remove(1))), edit(COOKING1, |l| l.truncate(3)), "(pik a b)".to_string()] {
        let v = check(&d, &p, &plan);
        let f = v.failure.unwrap();
        let text = f.diagnostic.render(false);
        assert!(text.contains(f.code.as_str()), "{text}");
        if std::env::var_os("VILAIN_SHOW").is_some() {
            eprintln!("{}\n{text}", f.message);
        }
    }
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    const WORDS: &[&str] = &[
        "pick",
        "place",
        "slice",
        "a_bot",
        "b_bot",
        "cucumber",
        "knife",
        "counter",
        "bowl",
        "cutting_board",
        "?x",
        "0:",
        "[1]",
        "(",
        ")",
        ";",
        "\n",
        "x",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn arbitrary_text(text in "[()a-z_ ;:\\[\\]0-9.\n?-]{0,120}") {
            let (d, p) = prodg_task("cooking", 1);
            if let Ok(steps) = parse_plan(&SourceFile::new("p", text)) {
                let _ = validate(&d, &p, &steps);
            }
        }

        #[test]
        fn plan_shaped_text(words in proptest::collection::vec(0..WORDS.len(), 0..60)) {
            let (d, p) = prodg_task("cooking", 1);
            let text: Vec<&str> = words.iter().map(|i| WORDS[*i]).collect();
            if let Ok(steps) = parse_plan(&SourceFile::new("p", text.join(" "))) {
                let v = validate(&d, &p, &steps);
                prop_assert!(v.valid || v.failure.is_some());
            }
        }
    }
}

#[test]
fn huge_quantifiers_hit_the_work_limit_instead_of_hanging() {
    let objs: Vec<String> = (0..40).map(|i| format!("o{i}")).collect();
    let facts: Vec<String> = objs.iter().map(|o| format!("(p {o})")).collect();
    let d = "(define (domain big) (:requirements :adl) (:predicates (p ?x) (done))
      (:action go :parameters () :precondition (forall (?a ?b ?c ?d ?e) (p ?a)) :effect (done)))";
    let p = format!(
        "(define (problem b) (:domain big) (:objects {}) (:init {}) (:goal (done)))",
        objs.join(" "),
        facts.join(" ")
    );
    let d = pddl::parse_domain(&SourceFile::new("d", d)).ok().unwrap();
    let p = pddl::parse_problem(&SourceFile::new("p", p)).ok().unwrap();
    let t = std::time::Instant::now();
    let (code, step, _, _) = failure(&check(&d, &p, "(go)"));
    assert_eq!((code, step), (Code::ValidationLimit, Some(1)));
    assert!(t.elapsed().as_secs() < 60);
}

#[test]
fn valid_plan_json_has_no_failure() {
    let (d, p) = prodg_task("cooking", 1);
    let js = serde_json::to_value(check(&d, &p, COOKING1)).unwrap();
    assert_eq!(js, serde_json::json!({"valid": true, "cost": 5.0, "steps_executed": 5, "failure": null}));
}

/// The planner's `Plan` goes to the validator directly; failures point into its IPC text.
#[test]
fn validate_plan_takes_the_planners_plan() {
    use pddl::planner::{Plan, PlanStep};
    use pddl::validate::validate_plan;
    let (d, p) = prodg_task("cooking", 1);
    let step =
        |a: &str, args: &[&str]| PlanStep { action: a.into(), args: args.iter().map(|s| s.to_string()).collect() };
    let mut plan = Plan {
        steps: vec![
            step("pick", &["a_bot", "cucumber", "counter"]),
            step("place", &["a_bot", "cucumber", "cutting_board"]),
            step("slice", &["b_bot", "cucumber", "knife", "cutting_board"]),
            step("pick", &["a_bot", "cucumber", "cutting_board"]),
            step("place", &["a_bot", "cucumber", "bowl"]),
        ],
        cost: 5,
        unit_cost: true,
    };
    let v = validate_plan(&d, &p, &plan);
    assert!(v.valid && v.failure.is_none(), "{:?}", v.failure);
    assert_eq!((v.cost, v.steps_executed), (5.0, 5));
    plan.steps[1] = step("plaice", &["a_bot", "cucumber", "cutting_board"]);
    let v = validate_plan(&d, &p, &plan);
    let (code, step_no, _, msg) = failure(&v);
    assert_eq!((code, step_no), (Code::UnknownAction, Some(2)), "{msg}");
    let short = v.failure.unwrap().diagnostic.short();
    assert!(short.starts_with("plan:2:2: error[unknown-action]"), "{short}");
}

/// `validate_sources` checks the inputs first: a plan for a broken problem gets no verdict.
#[test]
fn validate_sources_checks_the_inputs_first() {
    let root = prodg().join("cooking");
    let (dfile, pfile) = (load(&root.join("domain.pddl")), load(&root.join("problems/problem1.pddl")));
    let plan = SourceFile::new("p.plan", COOKING1);
    let ok = pddl::validate_sources(&dfile, &pfile, &plan, pddl::Mode::Strict);
    assert!(ok.valid());
    assert_eq!(ok.validation.as_ref().map(|v| v.steps_executed), Some(5));
    let broken = SourceFile::new("problem.pddl", pfile.text().replace("(at cucumber counter)", "(at tomato counter)"));
    let bad = pddl::validate_sources(&dfile, &broken, &plan, pddl::Mode::Strict);
    assert!(!bad.valid() && bad.validation.is_none());
    let codes: Vec<Code> = bad.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.code).collect();
    assert_eq!(codes, [Code::UndefinedObject]);
    let json = serde_json::to_value(bad.to_json()).unwrap();
    assert_eq!((json["valid"].clone(), json["failure"].clone()), (false.into(), serde_json::Value::Null));
    // A plan-file syntax error: no verdict either, and the error is among the diagnostics.
    let garbled =
        pddl::validate_sources(&dfile, &pfile, &SourceFile::new("p.plan", "pick a_bot\n"), pddl::Mode::Strict);
    assert!(garbled.validation.is_none());
    assert_eq!(garbled.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>(), [Code::PlanSyntax, Code::PlanSyntax]);
}
