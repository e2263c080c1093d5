//! The prompt texts, as snapshots: a change of wording shows up in review.

use std::path::{Path, PathBuf};
use vilain_core::estimate::objects;
use vilain_core::examples;
use vilain_core::llm::ChatMessage;
use vilain_core::prompt::{self, DomainContext};
use vilain_core::{Knowledge, Scene};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn show(messages: &[ChatMessage]) -> String {
    messages.iter().map(|m| format!("--- {:?} ---\n{}", m.role, m.content)).collect::<Vec<_>>().join("\n")
}

struct Fixture {
    domain: pddl::Domain,
    knowledge: Knowledge,
    pool: Vec<examples::Example>,
    scene: Scene,
    instruction: String,
}

fn cooking() -> Fixture {
    let d = root().join("data/prodg/cooking");
    let src = pddl::SourceFile::new("domain.pddl", std::fs::read_to_string(d.join("domain.pddl")).unwrap());
    let knowledge = Knowledge::load(&root().join("knowledge/cooking.toml")).unwrap();
    let pool = examples::load(&d, &knowledge).unwrap();
    Fixture {
        domain: pddl::parse_domain(&src).ok().unwrap(),
        scene: Scene::load(&d.join("annotated_bboxes/problem1.json")).unwrap(),
        instruction: std::fs::read_to_string(d.join("instructions/problem1.txt")).unwrap(),
        knowledge,
        pool,
    }
}

#[test]
fn examples_are_drawn_by_seed_and_never_the_target() {
    let f = cooking();
    assert_eq!(f.pool.len(), 10);
    let a: Vec<&str> = examples::draw(&f.pool, 3, 7, &["problem1"]).iter().map(|e| e.id.as_str()).collect();
    let b: Vec<&str> = examples::draw(&f.pool, 3, 7, &["problem1"]).iter().map(|e| e.id.as_str()).collect();
    assert_eq!(a, b);
    assert_eq!(a.len(), 3);
    for seed in 0..50 {
        let ids: Vec<String> = examples::draw(&f.pool, 9, seed, &["problem1"]).iter().map(|e| e.id.clone()).collect();
        assert_eq!(ids.len(), 9);
        assert!(!ids.contains(&"problem1".to_string()));
    }
    let other: Vec<&str> = examples::draw(&f.pool, 3, 8, &["problem1"]).iter().map(|e| e.id.as_str()).collect();
    assert_ne!(a, other, "another seed, another draw (for these two seeds)");
}

#[test]
fn prompt_texts() {
    let f = cooking();
    let ctx =
        DomainContext { domain: &f.domain, characteristics: &f.knowledge.characteristics, facts: &f.knowledge.facts };
    let ex = examples::draw(&f.pool, 2, 0, &["problem1"]);
    let named = objects::estimate(&f.scene, &f.knowledge);
    let objs = named.to_pddl();
    insta::assert_snapshot!("init", show(&prompt::initial_state(&ctx, &ex, &objs, &f.scene, &named)));
    let init = "(:init\n    (free a_bot))";
    insta::assert_snapshot!("goal", show(&prompt::goal(&ctx, &ex, &f.instruction, &objs, init)));
    let target = prompt::Target { scene: &f.scene, named: &named, instruction: &f.instruction };
    insta::assert_snapshot!("whole", show(&prompt::whole(&ctx, &ex[..1], target)));
    let repair = prompt::repair(
        &ctx,
        &ex[..1],
        target,
        "(define (problem p) (:domain cooking) (:objects) (:init) (:goal (at tomato bowl)))",
        "problem.pddl:1:72: error[undefined-object]: undefined object `tomato`",
        true,
    );
    insta::assert_snapshot!(
        "repair_cot",
        show(&prompt::rewrite(repair, "The goal names `tomato`, which is not an object."))
    );
}
