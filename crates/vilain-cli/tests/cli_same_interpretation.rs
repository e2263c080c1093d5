//! The `vilain interpret --json` of every ProDG problem is the library's `Interpretation`, field
//! for field: the command line is a thin layer over `vilain_core::Interpreter`, in the offline
//! configuration and with a scripted LLM. (tests/test_one_interpreter.py holds the Python
//! bindings to the same command, so the three front ends agree.)

#[path = "../../vilain-core/tests/support/mod.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use support::mock_llm::{MockLlm, MockReply};
use vilain_core::llm::{LlmClient, LlmConfig, RetryPolicy};
use vilain_core::{InterpretOptions, Interpretation, Interpreter, Knowledge, Scene};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Case {
    domain: PathBuf,
    knowledge: PathBuf,
    boxes: PathBuf,
    instruction: String,
}

fn case(name: &str, n: usize) -> Case {
    let dir = root().join("data/prodg").join(name);
    Case {
        domain: dir.join("domain.pddl"),
        knowledge: root().join(format!("knowledge/{name}.toml")),
        boxes: dir.join(format!("annotated_bboxes/problem{n}.json")),
        instruction: std::fs::read_to_string(dir.join(format!("instructions/problem{n}.txt")))
            .unwrap()
            .trim()
            .to_string(),
    }
}

fn cli(c: &Case, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_vilain"));
    cmd.arg("interpret").args(["--domain", &c.domain.display().to_string()]);
    cmd.args(["--knowledge", &c.knowledge.display().to_string(), "--detections", &c.boxes.display().to_string()]);
    cmd.args(["--instruction", &c.instruction, "--json"]).args(extra);
    for k in ["OPENAI_BASE_URL", "OPENAI_API_KEY", "OPENAI_MODEL", "VILAIN_LLM_CACHE", "VILAIN_LLM_CACHE_MODE"] {
        cmd.env_remove(k);
    }
    let o = cmd.output().unwrap();
    let json = serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
    (o.status.code(), json)
}

fn library(c: &Case, llm: Option<Arc<dyn vilain_core::llm::ChatModel>>, options: InterpretOptions) -> Interpretation {
    let domain = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(&c.domain).unwrap());
    let knowledge = Knowledge::load(&c.knowledge).unwrap();
    let scene = Scene::load(&c.boxes).unwrap();
    let interpreter = Interpreter::new(domain, knowledge, llm, options).unwrap();
    interpreter.interpret_blocking(&scene, &c.instruction).unwrap()
}

/// Every field the two report, timings aside (they differ run to run).
fn assert_same(what: &str, lib: &Interpretation, cli: &serde_json::Value) {
    let mut lib = serde_json::to_value(lib.to_json()).unwrap();
    let mut cli = cli.clone();
    for v in [&mut lib, &mut cli] {
        v["timings"] = serde_json::Value::Null;
        v["trace"]["total_ms"] = serde_json::Value::Null;
        for a in v["trace"]["attempts"].as_array_mut().unwrap() {
            a["check_ms"] = serde_json::Value::Null;
            a["plan_ms"] = serde_json::Value::Null;
        }
        for s in v["trace"]["steps"].as_array_mut().unwrap() {
            s["elapsed_ms"] = serde_json::Value::Null;
        }
    }
    assert_eq!(lib, cli, "{what}");
}

#[test]
fn offline_every_prodg_problem_gives_the_librarys_interpretation() {
    for name in ["cooking", "blocksworld", "hanoi"] {
        for n in 1..=10 {
            let c = case(name, n);
            let (status, json) = cli(&c, &["--offline"]);
            if (name, n) == ("blocksworld", 7) {
                // The instruction names a block the scene lacks: both refuse it.
                assert_eq!(status, Some(1));
                let domain = pddl::SourceFile::new("d", std::fs::read_to_string(&c.domain).unwrap());
                let i = Interpreter::new(domain, Knowledge::load(&c.knowledge).unwrap(), None, Default::default());
                let e = i.unwrap().interpret_blocking(&Scene::load(&c.boxes).unwrap(), &c.instruction).unwrap_err();
                assert_eq!(e.code(), "goal-unknown-word");
                continue;
            }
            assert_eq!(status, Some(0), "{name} {n}: {json}");
            assert_same(&format!("{name} {n}"), &library(&c, None, InterpretOptions::default()), &json);
        }
    }
}

#[test]
fn with_a_scripted_llm_each_domain_gives_the_librarys_interpretation() {
    for name in ["cooking", "blocksworld", "hanoi"] {
        let c = case(name, 2);
        let truth = std::fs::read_to_string(root().join(format!("data/prodg/{name}/problems/problem2.pddl"))).unwrap();
        let src = pddl::SourceFile::new("p", truth);
        let p = pddl::parse_problem(&src).ok().unwrap();
        let (init, goal) = (pddl::print::init_section(&p.init), pddl::print::goal_section(p.goal.as_ref().unwrap()));
        let mock = MockLlm::handler(move |r| {
            let last = r.last_user_message().unwrap_or_default();
            MockReply::ok(if last.contains("Write the initial state") { init.clone() } else { goal.clone() })
        });
        let url = mock.base_url();
        let (status, json) =
            cli(&c, &["--llm-url", &url, "--model", "mock", "--exclude-example", "problem2", "--cr", "0"]);
        assert_eq!(status, Some(0), "{name}: {json}");
        let config = LlmConfig::builder()
            .base_url(url)
            .model("mock")
            .retry(RetryPolicy { max_attempts: 1, ..RetryPolicy::default() })
            .build()
            .unwrap();
        let options =
            InterpretOptions { exclude_examples: vec!["problem2".into()], cr_rounds: 0, ..InterpretOptions::default() };
        let lib = library(&c, Some(Arc::new(LlmClient::new(config).unwrap())), options);
        assert_same(name, &lib, &json);
        assert_eq!(mock.request_count(), 4, "init and goal, from each front end");
    }
}
