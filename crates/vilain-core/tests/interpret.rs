//! The interpreter end to end against a real HTTP server on 127.0.0.1 that answers like an LLM:
//! estimators, extraction from chatty answers, corrective re-prompting with the checker's and
//! the planner's own words, retries through the real client, and cache replay.

mod support;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;
use support::mock_llm::{MockLlm, MockReply};
use support::prompts::stage;
use vilain_core::interpreter::Stage;
use vilain_core::llm::{CacheMode, LlmClient, LlmConfig, RetryPolicy};
use vilain_core::{InterpretOptions, Interpreter, Knowledge, Scene, Verdict};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cooking(rel: &str) -> PathBuf {
    root().join("data/prodg/cooking").join(rel)
}

/// Ground truth of cooking problem 1, cut into the sections the estimators answer with.
struct Truth {
    problem: String,
    init: String,
    goal: String,
}

fn truth() -> Truth {
    let problem = std::fs::read_to_string(cooking("problems/problem1.pddl")).unwrap();
    let src = pddl::SourceFile::new("p1", problem.clone());
    let p = pddl::parse_problem(&src).ok().unwrap();
    Truth {
        init: pddl::print::init_section(&p.init),
        goal: pddl::print::goal_section(p.goal.as_ref().unwrap()),
        problem,
    }
}

fn instruction() -> String {
    std::fs::read_to_string(cooking("instructions/problem1.txt")).unwrap()
}

fn client(mock: &MockLlm, cache: Option<(&Path, CacheMode)>) -> Arc<LlmClient> {
    let mut b = LlmConfig::builder()
        .base_url(mock.base_url())
        .model("mock-model")
        .request_timeout(Duration::from_secs(5))
        .retry(RetryPolicy {
            max_attempts: 3,
            base_delay: Duration::from_millis(5),
            max_delay: Duration::from_millis(20),
            max_retry_after: Duration::from_secs(2),
            max_total_wait: Duration::from_secs(5),
        });
    if let Some((dir, mode)) = cache {
        b = b.cache_dir(dir).cache_mode(mode);
    }
    Arc::new(LlmClient::new(b.build().unwrap()).unwrap())
}

fn interpreter(llm: Arc<LlmClient>, options: InterpretOptions) -> Interpreter {
    let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let knowledge = Knowledge::load(&root().join("knowledge/cooking.toml")).unwrap();
    Interpreter::new(
        domain,
        knowledge,
        Some(llm),
        InterpretOptions { exclude_examples: vec!["problem1".into()], ..options },
    )
    .unwrap()
}

fn scene() -> Scene {
    Scene::load(&cooking("annotated_bboxes/problem1.json")).unwrap()
}

fn rt() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap()
}

#[test]
fn corrective_reprompting_fixes_an_undeclared_object_in_one_round() {
    let t = truth();
    let (init, fixed) = (t.init.clone(), t.problem.clone());
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::prose("Here is the initial state:", &init, "Let me know if you need more."),
        // The scene holds a cucumber; the model says tomato.
        "goal" => MockReply::ok("(:goal (and (at tomato bowl) (is-sliced tomato)))"),
        "analysis" => MockReply::ok("The goal names `tomato`, but the only vegetable is `cucumber`."),
        "rewrite" => MockReply::prose("Sure, the corrected problem:", &fixed, ""),
        other => MockReply::error(400, format!("unexpected prompt: {other}")),
    });
    let out = rt()
        .block_on(interpreter(client(&mock, None), InterpretOptions::default()).interpret(&scene(), &instruction()));
    let out = out.unwrap();
    assert_eq!(out.verdict, Verdict::Solved, "{}", out.feedback);
    assert_eq!(out.trace.attempts.len(), 2, "first attempt + one CR round");
    let stages: Vec<Stage> = out.trace.steps.iter().map(|s| s.stage).collect();
    assert_eq!(stages, vec![Stage::InitialState, Stage::Goal, Stage::Analysis, Stage::Rewrite]);
    // The first attempt failed with the checker's located diagnostic, and that text was sent.
    let first = &out.trace.attempts[0];
    assert_eq!(first.verdict, Verdict::InputErrors);
    assert!(first.feedback.contains("undefined-object") && first.feedback.contains("tomato"), "{}", first.feedback);
    // The diagnostic is data: code, file, and where `tomato` is in the assembled problem.
    let (line, col) = first
        .problem
        .lines()
        .enumerate()
        .find_map(|(i, l)| l.find("tomato").map(|c| (i as u32 + 1, c as u32 + 1)))
        .unwrap();
    let d = first.errors().next().unwrap();
    assert_eq!((d.code.as_str(), d.file.as_str(), d.line, d.column), ("undefined-object", "problem.pddl", line, col));
    assert_eq!((d.end_line, d.end_column, d.symbol.as_deref()), (line, col + 6, Some("tomato")));
    assert_eq!(out.trace.code_counts(0).get("undefined-object"), Some(&2), "tomato twice in the goal");
    assert!(out.trace.code_counts(1).is_empty());
    let requests = mock.requests();
    assert_eq!(requests.len(), 4);
    let analysis = requests.iter().find(|r| stage(r) == "analysis").unwrap();
    let shown = analysis.last_user_message().unwrap();
    assert!(
        shown.contains(&format!("problem.pddl:{line}:{col}: error[undefined-object]: undefined object `tomato`")),
        "{shown}"
    );
    assert!(shown.contains(&first.feedback), "the prompt shows the feedback rendered from the data");
    // The rewrite request carries the model's own analysis as an assistant turn.
    let rewrite = requests.iter().find(|r| stage(r) == "rewrite").unwrap();
    assert!(rewrite.messages().iter().any(|(role, c)| role == "assistant" && c.contains("only vegetable")));
    let plan = out.plan.expect("a plan");
    assert!(plan.steps.iter().any(|s| s.action == "slice"));
    // The plan is valid for the final problem by the independent validator.
    let d = pddl::SourceFile::new("d", std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let p = pddl::SourceFile::new("p", out.problem.clone());
    let report = pddl::check_sources(&d, Some(&p), pddl::Mode::Strict);
    let steps: Vec<pddl::validate::PlanStep> =
        pddl::validate::parse_plan(&pddl::SourceFile::new("plan", plan.to_string())).unwrap();
    let v = pddl::validate::validate(report.domain.as_ref().unwrap(), report.problem.as_ref().unwrap(), &steps);
    assert!(v.valid, "{v:?}");
}

#[test]
fn the_target_is_never_its_own_example_even_unnamed() {
    let t = truth();
    let (init, goal) = (t.init.clone(), t.goal.clone());
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok(init.clone()),
        _ => MockReply::ok(goal.clone()),
    });
    let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let knowledge = Knowledge::load(&root().join("knowledge/cooking.toml")).unwrap();
    // No exclusion given, and k = 9 of a pool of 10: only the target can be left out.
    let options = InterpretOptions { k: Some(9), ..InterpretOptions::default() };
    let interp = Interpreter::new(domain, knowledge, Some(client(&mock, None)), options).unwrap();
    let out = rt().block_on(interp.interpret(&scene(), &instruction())).unwrap();
    assert_eq!(out.trace.examples.len(), 9);
    assert!(!out.trace.examples.contains(&"problem1".to_string()), "{:?}", out.trace.examples);
}

#[test]
fn the_first_try_plans_so_no_repair_is_asked() {
    let t = truth();
    let (init, goal) = (t.init.clone(), t.goal.clone());
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok(format!("```\n{init}\n```")),
        "goal" => MockReply::ok(goal.clone()),
        _ => MockReply::error(400, "no repair expected"),
    });
    let out = rt()
        .block_on(interpreter(client(&mock, None), InterpretOptions::default()).interpret(&scene(), &instruction()))
        .unwrap();
    assert_eq!(out.verdict, Verdict::Solved);
    assert_eq!(mock.request_count(), 2);
    assert!(out.problem.contains("(is-workspace cutting_board)"));
}

#[test]
fn an_unsolvable_problem_sends_the_planners_explanation() {
    let t = truth();
    // The knife is neither carried nor anywhere: nothing can slice.
    let init = t.init.replace("(carry b_bot knife)", "");
    let fixed = t.problem.clone();
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok(init.clone()),
        "goal" => MockReply::ok("(:goal (and (at cucumber bowl) (is-sliced cucumber)))"),
        "analysis" => MockReply::ok("The knife is missing from the initial state."),
        "rewrite" => MockReply::ok(fixed.clone()),
        _ => MockReply::error(400, "unexpected"),
    });
    let out = rt()
        .block_on(interpreter(client(&mock, None), InterpretOptions::default()).interpret(&scene(), &instruction()))
        .unwrap();
    assert_eq!(out.trace.attempts[0].verdict, Verdict::Unsolvable);
    let why = &out.trace.attempts[0].feedback;
    assert!(why.contains("is-sliced cucumber"), "{why}");
    let analysis = mock.requests().into_iter().find(|r| stage(r) == "analysis").unwrap();
    assert!(analysis.last_user_message().unwrap().contains(why.lines().next().unwrap()));
    assert_eq!(out.verdict, Verdict::Solved);
}

#[test]
fn repair_gives_up_after_n_rounds_and_says_why() {
    let mock = MockLlm::handler(|r| match stage(r) {
        "init" => MockReply::ok("(:init (free a_bot))"),
        "goal" => MockReply::ok("(:goal (at tomato bowl))"),
        "rewrite" => MockReply::ok("I am sorry, I cannot help with that."),
        _ => MockReply::error(400, "unexpected"),
    });
    let options = InterpretOptions { cr_rounds: 3, cot: false, ..InterpretOptions::default() };
    let out = rt().block_on(interpreter(client(&mock, None), options).interpret(&scene(), &instruction())).unwrap();
    assert_eq!(out.verdict, Verdict::InputErrors);
    assert_eq!(out.trace.attempts.len(), 4);
    assert_eq!(mock.request_count(), 2 + 3, "no CoT: one rewrite per round");
    assert!(out.feedback.contains("refusal") || out.feedback.contains("no `(define"), "{}", out.feedback);
}

#[test]
fn server_errors_are_retried_by_the_client_underneath() {
    let t = truth();
    let (init, goal) = (t.init.clone(), t.goal.clone());
    let calls = Arc::new(AtomicUsize::new(0));
    let c = calls.clone();
    let mock = MockLlm::handler(move |r| {
        let n = c.fetch_add(1, Ordering::SeqCst);
        match (n, stage(r)) {
            (0, _) => MockReply::status(500),
            (1, _) => MockReply::truncated(init.clone()),
            (_, "init") => MockReply::ok(init.clone()),
            (_, "goal") => MockReply::ok(goal.clone()),
            _ => MockReply::error(400, "unexpected"),
        }
    });
    let out = rt()
        .block_on(interpreter(client(&mock, None), InterpretOptions::default()).interpret(&scene(), &instruction()))
        .unwrap();
    assert_eq!(out.verdict, Verdict::Solved);
    assert_eq!(mock.request_count(), 4, "500, truncated, then init and goal");
}

#[test]
fn whole_mode_reads_a_fenced_problem() {
    let t = truth();
    let problem = t.problem.clone();
    let mock = MockLlm::handler(move |r| match stage(r) {
        "whole" => {
            MockReply::prose("Certainly! Here is the PDDL problem:", &problem, "This problem slices the cucumber.")
        }
        _ => MockReply::error(400, "unexpected"),
    });
    let options = InterpretOptions { whole: true, ..InterpretOptions::default() };
    let out = rt().block_on(interpreter(client(&mock, None), options).interpret(&scene(), &instruction())).unwrap();
    assert_eq!(out.verdict, Verdict::Solved);
    assert_eq!(out.problem.trim(), t.problem.trim());
    assert_eq!(mock.request_count(), 1);
}

#[test]
fn cache_replay_gives_the_same_problem_with_no_request() {
    let t = truth();
    let (init, goal) = (t.init.clone(), t.goal.clone());
    let dir = std::env::temp_dir().join(format!("vilain-cache-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok(init.clone()),
        "goal" => MockReply::ok(goal.clone()),
        _ => MockReply::error(400, "unexpected"),
    });
    let first = rt()
        .block_on(
            interpreter(client(&mock, Some((&dir, CacheMode::ReadWrite))), InterpretOptions::default())
                .interpret(&scene(), &instruction()),
        )
        .unwrap();
    assert_eq!(mock.request_count(), 2);
    let silent = MockLlm::handler(|_| MockReply::error(500, "must not be called"));
    let again = rt()
        .block_on(
            interpreter(client(&silent, Some((&dir, CacheMode::Replay))), InterpretOptions::default())
                .interpret(&scene(), &instruction()),
        )
        .unwrap();
    assert_eq!(silent.request_count(), 0);
    assert_eq!(again.problem, first.problem);
    assert!(again.trace.steps.iter().all(|s| s.cached));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A round whose P uses a predicate with the wrong arity: the checker points into the domain too.
fn wrong_arity_mock() -> MockLlm {
    let t = truth();
    let (init, fixed) = (t.init.clone(), t.problem.clone());
    MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok(init.clone()),
        "goal" => MockReply::ok("(:goal (and (at cucumber) (is-sliced cucumber)))"),
        "analysis" => MockReply::ok("`at` takes two arguments."),
        "rewrite" => MockReply::ok(fixed.clone()),
        _ => MockReply::error(400, "unexpected"),
    })
}

fn interpreter_with_domain_named(name: &str, llm: Arc<LlmClient>) -> Interpreter {
    let domain = pddl::SourceFile::new(name, std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let knowledge = Knowledge::load(&root().join("knowledge/cooking.toml")).unwrap();
    let options = InterpretOptions { exclude_examples: vec!["problem1".into()], ..InterpretOptions::default() };
    Interpreter::new(domain, knowledge, Some(llm), options).unwrap()
}

#[test]
fn no_local_path_reaches_a_prompt_and_replay_hits_from_another_path() {
    let dir = std::env::temp_dir().join(format!("vilain-path-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let absolute = cooking("domain.pddl").canonicalize().unwrap().display().to_string();
    let mock = wrong_arity_mock();
    let first = rt()
        .block_on(
            interpreter_with_domain_named(&absolute, client(&mock, Some((&dir, CacheMode::ReadWrite))))
                .interpret(&scene(), &instruction()),
        )
        .unwrap();
    assert_eq!(first.trace.attempts[0].errors().next().unwrap().code, "wrong-arity");
    assert_eq!(first.verdict, Verdict::Solved);
    let home = root().canonicalize().unwrap().display().to_string();
    for r in mock.requests() {
        for (_, content) in r.messages() {
            assert!(!content.contains(&home), "a local path in a prompt: {content}");
        }
    }
    // The same run from a relative path replays from the cache, every call a hit.
    let silent = MockLlm::handler(|_| MockReply::error(500, "must not be called"));
    let again = rt()
        .block_on(
            interpreter_with_domain_named(
                "data/prodg/cooking/domain.pddl",
                client(&silent, Some((&dir, CacheMode::Replay))),
            )
            .interpret(&scene(), &instruction()),
        )
        .unwrap();
    assert_eq!((silent.request_count(), again.problem), (0, first.problem));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_trace_round_trips_through_serde() {
    let out = rt()
        .block_on(
            interpreter(client(&wrong_arity_mock(), None), InterpretOptions::default())
                .interpret(&scene(), &instruction()),
        )
        .unwrap();
    let json = serde_json::to_value(&out.trace).unwrap();
    let back: vilain_core::Trace = serde_json::from_value(json.clone()).unwrap();
    assert_eq!(serde_json::to_value(&back).unwrap(), json);
    assert_eq!(json["attempts"][0]["diagnostics"][0]["code"], "wrong-arity");
    assert_eq!(json["attempts"][0]["diagnostics"][0]["file"], "problem.pddl");
    assert_eq!(json["attempts"][1]["verdict"], "solved");
    assert_eq!(back.verdicts(), vec![Verdict::InputErrors, Verdict::Solved]);
}

#[test]
fn several_blocks_and_an_empty_init_are_warnings_in_the_trace() {
    let t = truth();
    let (goal, problem) = (t.goal.clone(), t.problem.clone());
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok("(:init)"),
        "goal" => MockReply::ok(goal.clone()),
        "analysis" => MockReply::ok("The initial state is empty."),
        // A first try, then the corrected one: the last wins, and the trace says so.
        "rewrite" => MockReply::ok(format!(
            "```pddl\n{}\n```\nOops, corrected:\n```pddl\n{problem}\n```",
            problem.replace("cucumber", "tomato")
        )),
        _ => MockReply::error(400, "unexpected"),
    });
    let out = rt()
        .block_on(interpreter(client(&mock, None), InterpretOptions::default()).interpret(&scene(), &instruction()))
        .unwrap();
    assert_eq!(out.verdict, Verdict::Solved, "{}", out.feedback);
    assert!(out.trace.attempts[0].diagnostics.iter().any(|d| d.code == "empty-init" && !d.is_error()));
    assert!(out.trace.attempts[1].diagnostics.iter().any(|d| d.code == "several-pddl-blocks" && !d.is_error()));
    assert_eq!(out.trace.code_counts(1).get("several-pddl-blocks"), Some(&1));
    assert!(!out.problem.contains("tomato"), "the last block won");
}

#[test]
fn a_knowledge_type_not_in_the_domain_is_refused_before_any_call() {
    let mock = MockLlm::handler(|_| MockReply::ok("(:init)"));
    let text = std::fs::read_to_string(root().join("knowledge/cooking.toml")).unwrap();
    let text = text.replacen("type = \"vegetable\"", "type = \"vegetabl\"", 1);
    let knowledge = Knowledge::from_toml(&text, "cooking.toml", root().join("knowledge")).unwrap();
    let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let err =
        Interpreter::new(domain, knowledge, Some(client(&mock, None)), InterpretOptions::default()).err().unwrap();
    let text = err.to_string();
    assert!(text.contains("cooking.toml") && text.contains("[[object]]") && text.contains("`vegetabl`"), "{text}");
    assert_eq!(mock.request_count(), 0);
}

#[test]
fn an_impossible_box_is_refused_before_any_call() {
    let mock = MockLlm::handler(|_| MockReply::ok("(:init)"));
    let mut s = scene();
    s.detections[2].bbox = [300.0, 10.0, 200.0, 50.0];
    let err = rt()
        .block_on(interpreter(client(&mock, None), InterpretOptions::default()).interpret(&s, &instruction()))
        .unwrap_err();
    assert!(
        err.to_string().contains("box 2") && err.to_string().contains("x2 (200) is not right of x1 (300)"),
        "{err}"
    );
    assert_eq!(mock.request_count(), 0);
}

#[test]
fn the_knowledge_files_k_is_the_librarys_fallback() {
    let t = truth();
    let (init, goal) = (t.init.clone(), t.goal.clone());
    let mock = MockLlm::handler(move |r| match stage(r) {
        "init" => MockReply::ok(init.clone()),
        _ => MockReply::ok(goal.clone()),
    });
    let text = std::fs::read_to_string(root().join("knowledge/cooking.toml")).unwrap().replace("k = 3", "k = 5");
    let knowledge = Knowledge::from_toml(&text, "cooking.toml", root().join("knowledge")).unwrap();
    let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let options = InterpretOptions { exclude_examples: vec!["problem1".into()], ..InterpretOptions::default() };
    let interp =
        Interpreter::new(domain.clone(), knowledge.clone(), Some(client(&mock, None)), options.clone()).unwrap();
    assert_eq!(interp.options().k, Some(5));
    let out = rt().block_on(interp.interpret(&scene(), &instruction())).unwrap();
    assert_eq!(out.trace.examples.len(), 5);
    // An explicit k wins over the file's.
    let explicit = InterpretOptions { k: Some(2), ..options };
    assert_eq!(Interpreter::new(domain, knowledge, Some(client(&mock, None)), explicit).unwrap().options().k, Some(2));
}

#[test]
fn an_example_that_does_not_fit_the_domain_is_refused_before_any_call() {
    let dir = std::env::temp_dir().join(format!("vilain-bad-examples-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["problems", "instructions", "annotated_bboxes"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    let good = std::fs::read_to_string(cooking("problems/problem1.pddl")).unwrap();
    std::fs::write(dir.join("problems/problem1.pddl"), good.replacen("(is-workspace", "(is-worksapce", 1)).unwrap();
    std::fs::copy(cooking("instructions/problem1.txt"), dir.join("instructions/problem1.txt")).unwrap();
    std::fs::copy(cooking("annotated_bboxes/problem1.json"), dir.join("annotated_bboxes/problem1.json")).unwrap();
    let text = std::fs::read_to_string(root().join("knowledge/cooking.toml")).unwrap();
    let text = text.replace("dir = \"../data/prodg/cooking\"", &format!("dir = {:?}", dir.display().to_string()));
    let knowledge = Knowledge::from_toml(&text, "cooking.toml", root().join("knowledge")).unwrap();
    let mock = MockLlm::handler(|_| MockReply::ok("(:init)"));
    let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(cooking("domain.pddl")).unwrap());
    let err =
        Interpreter::new(domain, knowledge, Some(client(&mock, None)), InterpretOptions::default()).err().unwrap();
    let shown = err.to_string();
    assert!(shown.contains("example `problem1`") && shown.contains("undefined-predicate"), "{shown}");
    assert_eq!(mock.request_count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_interpreters_planner_defaults_are_the_command_lines() {
    // Same search and the same memory limit (half of `ulimit -v`) as `vilain plan`, so a huge
    // problem an LLM wrote ends with "memory limit" instead of an allocation abort.
    let cli = pddl::PlanOptions { time_limit: Some(std::time::Duration::from_secs(10)), ..Default::default() }.config();
    let lib = InterpretOptions::default().planner;
    assert_eq!((lib.search, lib.heuristic, lib.max_memory), (cli.search, cli.heuristic, cli.max_memory));
    assert_eq!(lib.max_memory, pddl::pipeline::address_space_memory_limit());
}
