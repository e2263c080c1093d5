//! Prompt texts, in the layout of the ViLaIn paper: for the initial state, the objects in PDDL
//! and each box's label, integer box and caption, then the answer; for the goal, the
//! instruction, the objects and the initial state; for a repair, the examples, the current
//! input, the problem and the diagnostics, with an optional chain-of-thought question first.
//!
//! Beyond the paper, every prompt names the domain's predicates with their parameters: LLMs
//! invent predicates less when they see the list, and the checker's diagnostics refer to it.
//! The texts are snapshot-tested (`tests/prompts.rs`): change them deliberately.

use crate::estimate::objects::Objects;
use crate::examples::Example;
use crate::llm::ChatMessage;
use crate::scene::Scene;
use std::fmt::Write as _;

const SYSTEM: &str = "You write PDDL problem descriptions for a symbolic task planner that drives a robot. \
Answer with PDDL only, in the form the question asks for.";

/// The question of the chain-of-thought step of corrective re-prompting.
pub const COT_QUESTION: &str = "What part of the PDDL problem do you think is causing this error?";

/// What every prompt knows about the domain.
pub struct DomainContext<'a> {
    pub domain: &'a pddl::Domain,
    pub characteristics: &'a str,
    pub facts: &'a [String],
}

impl DomainContext<'_> {
    fn header(&self, out: &mut String) {
        let _ = writeln!(out, "The PDDL domain is `{}`. Its predicates are:", self.domain.name.text);
        for p in &self.domain.predicates {
            let params: Vec<String> = p
                .params
                .iter()
                .map(|v| match &v.ty {
                    Some(t) => format!(
                        "?{} - {}",
                        v.var.name,
                        t.names().iter().map(|n| n.text.as_str()).collect::<Vec<_>>().join("|")
                    ),
                    None => format!("?{}", v.var.name),
                })
                .collect();
            let _ =
                writeln!(out, "    ({}{}{})", p.name.text, if params.is_empty() { "" } else { " " }, params.join(" "));
        }
        if !self.characteristics.trim().is_empty() {
            let _ = writeln!(out, "About the objects: {}", self.characteristics.trim());
        }
        if !self.facts.is_empty() {
            let _ = writeln!(out, "These facts always hold: {}", self.facts.join(" "));
        }
        out.push('\n');
    }
}

/// `label: bowl, bounding box: (61, 351, 204, 478), caption: a white bowl`, one line a box.
fn boxes(out: &mut String, scene: &Scene, named: &Objects) {
    for (i, d) in scene.detections.iter().enumerate() {
        let label = named.name_of(i).or(d.label.as_deref()).unwrap_or(&d.phrase);
        let [x1, y1, x2, y2] = d.int_box();
        let caption = if d.caption.trim().is_empty() { d.phrase.as_str() } else { d.caption.trim() };
        let _ = writeln!(out, "    label: {label}, bounding box: ({x1}, {y1}, {x2}, {y2}), caption: {caption}");
    }
}

fn conversation(user: String) -> Vec<ChatMessage> {
    vec![ChatMessage::system(SYSTEM), ChatMessage::user(user)]
}

/// The initial-state estimator's prompt.
pub fn initial_state(
    ctx: &DomainContext<'_>,
    examples: &[&Example],
    objects: &str,
    scene: &Scene,
    named: &Objects,
) -> Vec<ChatMessage> {
    let mut s = String::from(
        "Given the objects in PDDL and, for each detected object, its label, its bounding box \
         (x1, y1, x2, y2) in pixels and a caption, write the initial state in PDDL.\n",
    );
    ctx.header(&mut s);
    for (i, e) in examples.iter().enumerate() {
        let _ = writeln!(s, "Example {}:", i + 1);
        init_question(&mut s, &e.objects, &e.scene, &e.named);
        let _ = writeln!(s, "{}\n", e.init);
    }
    s.push_str("Now the scene to describe:\n");
    init_question(&mut s, objects, scene, named);
    conversation(s)
}

fn init_question(s: &mut String, objects: &str, scene: &Scene, named: &Objects) {
    let _ = writeln!(s, "The objects in PDDL are:\n{objects}\nThe detected objects are:");
    boxes(s, scene, named);
    s.push_str("Write the initial state in PDDL, as `(:init ...)`.\nAnswer:\n");
}

/// The goal estimator's prompt.
pub fn goal(
    ctx: &DomainContext<'_>,
    examples: &[&Example],
    instruction: &str,
    objects: &str,
    init: &str,
) -> Vec<ChatMessage> {
    let mut s = String::from(
        "Given an instruction, the objects in PDDL and the initial state in PDDL, write the goal \
         in PDDL.\n",
    );
    ctx.header(&mut s);
    for (i, e) in examples.iter().enumerate() {
        let _ = writeln!(s, "Example {}:", i + 1);
        goal_question(&mut s, &e.instruction, &e.objects, &e.init);
        let _ = writeln!(s, "{}\n", e.goal);
    }
    s.push_str("Now the task:\n");
    goal_question(&mut s, instruction, objects, init);
    conversation(s)
}

fn goal_question(s: &mut String, instruction: &str, objects: &str, init: &str) {
    let _ = writeln!(
        s,
        "The instruction is: {}\nThe objects in PDDL are:\n{objects}\nThe initial state in PDDL is:\n{init}\n\
         Write the goal in PDDL, as `(:goal ...)`.\nAnswer:",
        instruction.trim()
    );
}

/// What is being interpreted: the scene with its named boxes, and the instruction.
#[derive(Clone, Copy)]
pub struct Target<'a> {
    pub scene: &'a Scene,
    pub named: &'a Objects,
    pub instruction: &'a str,
}

/// The examples and the target input in the whole-problem layout (ViLaIn-whole and repairs).
fn whole_context(s: &mut String, ctx: &DomainContext<'_>, examples: &[&Example], t: Target<'_>) {
    let Target { scene, named, instruction } = t;
    s.push_str(
        "Given, for each detected object, its label, its bounding box (x1, y1, x2, y2) in pixels \
         and a caption, and an instruction, write the PDDL problem.\n",
    );
    ctx.header(s);
    for (i, e) in examples.iter().enumerate() {
        let _ = writeln!(s, "Example {}:\nThe detected objects are:", i + 1);
        boxes(s, &e.scene, &e.named);
        let _ =
            writeln!(s, "The instruction is: {}\nThe PDDL problem is:\n{}", e.instruction.trim(), e.problem.trim_end());
    }
    s.push_str("Now the new input.\nThe detected objects are:\n");
    boxes(s, scene, named);
    let _ = writeln!(s, "The instruction is: {}", instruction.trim());
}

/// ViLaIn-whole: one prompt that writes the whole problem.
pub fn whole(ctx: &DomainContext<'_>, examples: &[&Example], target: Target<'_>) -> Vec<ChatMessage> {
    let mut s = String::new();
    whole_context(&mut s, ctx, examples, target);
    s.push_str("Write the PDDL problem, as `(define (problem ...) ...)`.\nAnswer:\n");
    conversation(s)
}

/// The first message of a repair: the input, the problem and what is wrong with it. With
/// chain-of-thought the model is asked [`COT_QUESTION`] first; [`rewrite`] follows either way.
pub fn repair(
    ctx: &DomainContext<'_>,
    examples: &[&Example],
    target: Target<'_>,
    problem: &str,
    errors: &str,
    cot: bool,
) -> Vec<ChatMessage> {
    let mut s = String::new();
    whole_context(&mut s, ctx, examples, target);
    let _ = writeln!(
        s,
        "You wrote this PDDL problem for the new input:\n{}\nBut the PDDL checker and planner report:\n{}",
        problem.trim_end(),
        errors.trim_end()
    );
    if cot {
        s.push_str(COT_QUESTION);
        s.push('\n');
    } else {
        s.push_str(REWRITE);
    }
    conversation(s)
}

const REWRITE: &str = "Rewrite the PDDL problem to fix this error, as `(define (problem ...) ...)`, without \
further explanations.\nAnswer:\n";

/// After the chain-of-thought answer: the model's analysis stays in the conversation and the
/// rewrite is asked for.
pub fn rewrite(mut conversation: Vec<ChatMessage>, analysis: &str) -> Vec<ChatMessage> {
    conversation.push(ChatMessage::assistant(analysis));
    conversation.push(ChatMessage::user(REWRITE));
    conversation
}
