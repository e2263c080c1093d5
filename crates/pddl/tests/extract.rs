//! Pulling PDDL out of LLM chat answers: fences, prose, several blocks, truncation, refusals.

use pddl::extract::{extract_definition, extract_section, Extracted, Want, ANSWER_FILE};
use pddl::{parse_problem, Code, Severity, SourceFile};
use proptest::prelude::*;

const PROBLEM: &str = "(define (problem cooking1)
  (:domain cooking)
  (:objects cucumber - vegetable bowl counter - location a_bot - robot)
  (:init (available cucumber) (free a_bot) (at cucumber counter))
  (:goal (and (at cucumber bowl))))";

const DOMAIN: &str = "(define (domain cooking)
  (:requirements :typing)
  (:types vegetable location robot)
  (:predicates (available ?o - vegetable) (free ?r - robot) (at ?o - vegetable ?l - location)))";

fn ok(answer: &str, want: Want) -> Extracted {
    match extract_definition(answer, want) {
        Ok(e) => {
            assert_eq!(&answer[e.start..e.start + e.text.len()], e.text, "text must be the answer's own bytes");
            e
        }
        Err(d) => panic!("no block: {}", d.short()),
    }
}

fn err(answer: &str, want: Want) -> pddl::Diagnostic {
    match extract_definition(answer, want) {
        Ok(e) => panic!("unexpected block: {}", e.text),
        Err(d) => {
            assert_eq!(d.code, Code::NoPddlFound);
            assert_eq!(d.file.name(), ANSWER_FILE);
            d
        }
    }
}

fn parses_cleanly(text: &str) {
    let parsed = parse_problem(&SourceFile::new("extracted", text));
    let errs: Vec<String> = parsed.diagnostics.iter().map(|d| d.short()).collect();
    assert!(errs.is_empty() && parsed.value.is_some(), "{}\n---\n{text}", errs.join("\n"));
}

#[test]
fn realistic_gpt_style_answer() {
    let answer = format!(
        "Sure! Based on the image, the cucumber is on the counter and the robot `a_bot` is free. \
         Here is the PDDL problem file:\n\n```pddl\n{PROBLEM}\n```\n\n**Explanation:**\n- `(:objects ...)` \
         lists everything in the scene (note: `(define (problem ...))` is the header).\n- The goal puts the \
         cucumber in the bowl.\n\nLet me know if you need anything else!"
    );
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, PROBLEM);
    assert_eq!(e.start, answer.find("(define").unwrap());
    assert_eq!(e.candidates, 1);
    assert!(e.warnings.is_empty(), "{:?}", e.warnings);
    parses_cleanly(&e.text);
}

#[test]
fn fence_flavours() {
    for (open, close) in
        [("```lisp", "```"), ("```", "```"), ("~~~", "~~~"), ("````scheme", "````"), ("  ```PDDL", "  ```")]
    {
        let answer = format!("The problem:\n{open}\n{PROBLEM}\n{close}\nDone.");
        let e = ok(&answer, Want::Problem);
        assert_eq!(e.text, PROBLEM, "fence {open}");
        assert!(e.warnings.is_empty());
    }
}

#[test]
fn bare_block_in_prose() {
    let answer = format!("Here you go:\n{PROBLEM}\nThis should solve the task; the robot moves the cucumber.");
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, PROBLEM);
    parses_cleanly(&e.text);
}

#[test]
fn domain_repeated_before_problem() {
    let answer =
        format!("First, the domain you gave me:\n```pddl\n{DOMAIN}\n```\nAnd the problem:\n```pddl\n{PROBLEM}\n```\n");
    let p = ok(&answer, Want::Problem);
    assert_eq!(p.text, PROBLEM);
    assert_eq!(p.candidates, 1);
    assert!(p.warnings.is_empty(), "a domain beside the problem is no competition");
    assert_eq!(ok(&answer, Want::Domain).text, DOMAIN);
    let any = ok(&answer, Want::Any);
    assert_eq!(any.text, PROBLEM, "Any takes the last block");
    assert_eq!(any.candidates, 2);
    assert!(any.warnings.iter().any(|w| w.code == Code::SeveralPddlBlocks));
}

#[test]
fn corrected_second_attempt_wins() {
    let first = PROBLEM.replace("(free a_bot)", "(free a-bot)");
    let answer = format!(
        "```pddl\n{first}\n```\n\nWait, I used the wrong robot name. Here is the corrected version:\n\n```pddl\n{PROBLEM}\n```"
    );
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, PROBLEM);
    assert_eq!(e.candidates, 2);
    let w = e.warnings.iter().find(|w| w.code == Code::SeveralPddlBlocks).expect("warning");
    assert_eq!(w.severity, Severity::Warning);
    let line = answer[..e.start].matches('\n').count() + 1;
    assert!(w.message.contains(&format!("at line {line}")), "{}", w.message);
    assert!(w.message.contains("lines 2, "), "{}", w.message);
    assert_eq!(w.file.line_col(w.span.start).line as usize, line);
}

#[test]
fn truncated_answer_is_returned_with_a_warning() {
    let cut = &PROBLEM[..PROBLEM.find("(:goal").unwrap() + 12];
    let answer = format!("Here is the problem:\n```pddl\n{cut}");
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, cut.trim_end());
    let w = e.warnings.iter().find(|w| w.code == Code::TruncatedAnswer).expect("truncation warning");
    assert_eq!(w.severity, Severity::Warning);
    assert!(w.message.contains("truncated"), "{}", w.message);
    // The parser then says precisely what is missing.
    let parsed = parse_problem(&SourceFile::new("x", e.text.as_str()));
    assert!(parsed.diagnostics.iter().any(|d| d.code == Code::UnclosedParen));
}

#[test]
fn complete_block_beats_a_later_truncated_one() {
    let cut = &PROBLEM[..60];
    let answer = format!("```pddl\n{PROBLEM}\n```\nA shorter version:\n```pddl\n{cut}\n```");
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, PROBLEM);
    assert_eq!(e.candidates, 2);
    assert!(e.warnings.iter().all(|w| w.code != Code::TruncatedAnswer));
}

#[test]
fn restart_inside_one_fence_ends_the_abandoned_block() {
    let cut = &PROBLEM[..80];
    let answer = format!("```pddl\n{cut}\n\n{PROBLEM}\n```");
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, PROBLEM);
    assert_eq!(e.candidates, 2);
}

#[test]
fn windows_line_endings() {
    let crlf = PROBLEM.replace('\n', "\r\n");
    let answer = format!("Sure.\r\n\r\n```pddl\r\n{crlf}\r\n```\r\n\r\nHope this helps.\r\n");
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, crlf);
    assert!(e.warnings.is_empty());
    parses_cleanly(&e.text);
}

#[test]
fn refusal() {
    let d = err("I'm sorry, I can't help with identifying objects in this image.", Want::Problem);
    assert!(d.message.contains("refusal"), "{}", d.message);
    assert!(d.message.contains("I'm sorry, I can't"), "{}", d.message);
    let d = err("I\u{2019}m unable to generate PDDL for this request.", Want::Problem);
    assert!(d.message.contains("refusal"), "{}", d.message);
}

#[test]
fn only_a_domain_when_a_problem_is_wanted() {
    let d = err(&format!("```pddl\n{DOMAIN}\n```"), Want::Problem);
    assert!(d.message.contains("no `(define (problem ...))`"), "{}", d.message);
    assert!(d.message.contains("it contains a domain definition (line 2)"), "{}", d.message);
    assert_eq!(d.file.slice(d.span), DOMAIN, "points at the domain");
    let d = err(PROBLEM, Want::Domain);
    assert!(d.message.contains("it contains a problem definition"), "{}", d.message);
}

#[test]
fn prose_fences_and_fragments_are_described() {
    let d = err("The cucumber should be moved to the bowl by the left arm, then sliced.", Want::Problem);
    assert!(
        d.message.contains("only prose (first words: \"The cucumber should be moved to the bowl...\")"),
        "{}",
        d.message
    );
    let d = err("Here:\n```python\nprint('hello')\n```", Want::Problem);
    assert!(d.message.contains("fenced block (`python`) that is not PDDL"), "{}", d.message);
    let d = err("```pddl\n(:init (at cucumber counter))\n(:goal (at cucumber bowl))\n```", Want::Problem);
    assert!(d.message.contains("`(:init`, `(:goal`"), "{}", d.message);
    let d = err("   \n ", Want::Any);
    assert!(d.message.contains("empty"), "{}", d.message);
    // A mention is not a block.
    let d = err("You must answer with `(define (problem ...))` and nothing else.", Want::Problem);
    assert!(d.message.contains("only prose"), "{}", d.message);
}

#[test]
fn header_is_case_and_whitespace_tolerant() {
    let odd = "( DEFINE\n   ( Problem  p1 )\n (:domain d) (:goal (p)))";
    let e = ok(&format!("Answer: {odd}"), Want::Problem);
    assert_eq!(e.text, odd);
}

#[test]
fn comments_do_not_unbalance_and_commented_attempts_are_ignored() {
    let body = "(define (problem p1) ; a comment with ) and ((( in it\n (:domain d)\n (:goal (p)))";
    let answer = format!("```pddl\n; (define (problem old) (:domain d)\n{body}\n```");
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, body);
    assert_eq!(e.candidates, 1);
}

#[test]
fn fenced_block_beats_later_prose_example() {
    let answer = format!(
        "```pddl\n{PROBLEM}\n```\nA problem has the form (define (problem name) (:domain d) (:goal g)), as above."
    );
    let e = ok(&answer, Want::Problem);
    assert_eq!(e.text, PROBLEM);
    assert_eq!(e.candidates, 1);
}

#[test]
fn sections() {
    let answer = "The initial state is:\n```pddl\n(:init\n  (available cucumber) ; on the counter\n  (at cucumber counter))\n```";
    let e = extract_section(answer, "init").unwrap();
    assert_eq!(e.text, "(:init\n  (available cucumber) ; on the counter\n  (at cucumber counter))");
    assert!(e.warnings.is_empty());

    let whole = format!("```pddl\n{PROBLEM}\n```");
    assert_eq!(extract_section(&whole, ":goal").unwrap().text, "(:goal (and (at cucumber bowl)))");
    assert_eq!(
        extract_section(&whole, "OBJECTS").unwrap().text,
        "(:objects cucumber - vegetable bowl counter - location a_bot - robot)"
    );

    let two = "(:goal (at cucumber counter))\nNo wait, the bowl:\n(:goal (at cucumber bowl))";
    let e = extract_section(two, "goal").unwrap();
    assert_eq!(e.text, "(:goal (at cucumber bowl))");
    assert!(e.warnings.iter().any(|w| w.code == Code::SeveralPddlBlocks));

    let d = extract_section("(:goal (at cucumber bowl))", "init").unwrap_err();
    assert_eq!(d.code, Code::NoPddlFound);
    assert!(d.message.contains("no `(:init ...)`") && d.message.contains("`(:goal`"), "{}", d.message);
    let d = extract_section("I cannot determine the initial state.", "init").unwrap_err();
    assert!(d.message.contains("refusal"), "{}", d.message);

    let cut = extract_section("```\n(:init (at a b) (at c", "init").unwrap();
    assert_eq!(cut.text, "(:init (at a b) (at c");
    assert!(cut.warnings.iter().any(|w| w.code == Code::TruncatedAnswer));
}

#[test]
fn multibyte_prose_and_odd_fences() {
    let answer = format!("Voilà — le problème 🥒:\n``` pddl\n{PROBLEM}\n```\n``\n`````");
    assert_eq!(ok(&answer, Want::Problem).text, PROBLEM);
    // A fence opened inside and never closed runs to the end.
    let answer = format!("```\n{PROBLEM}");
    assert_eq!(ok(&answer, Want::Problem).text, PROBLEM);
}

#[test]
fn markdown_oddities() {
    // A one-line code span is prose, not a fence.
    let one_line = "Answer: ```(define (problem p) (:domain d) (:goal (q)))```";
    assert_eq!(ok(one_line, Want::Problem).text, "(define (problem p) (:domain d) (:goal (q)))");
    // A fence opened mid-line is no fence; the stray closing one opens an empty block.
    let answer = format!("Here it is: ```pddl\n{PROBLEM}\n```\nThanks!");
    assert_eq!(ok(&answer, Want::Problem).text, PROBLEM);
    // Cut right after the header, inside a fence: still handed to the parser, with a warning.
    let e = ok("```pddl\n(define (problem", Want::Problem);
    assert_eq!(e.text, "(define (problem");
    assert!(e.warnings.iter().any(|w| w.code == Code::TruncatedAnswer));
}

#[test]
fn large_pathological_answers_stay_linear() {
    let restarts = "(define (problem p) (:init (a) ".repeat(20_000);
    let e = ok(&format!("```\n{restarts}"), Want::Problem);
    assert_eq!(e.candidates, 20_000);
    assert!(e.warnings.iter().any(|w| w.code == Code::TruncatedAnswer));
    let opens = "(".repeat(1 << 20);
    err(&opens, Want::Problem);
    assert!(extract_section(&"(:init (:init ".repeat(50_000), "init").is_ok());
}

fn check_invariants(s: &str) {
    for want in [Want::Problem, Want::Domain, Want::Any] {
        if let Ok(e) = extract_definition(s, want) {
            assert_eq!(s.get(e.start..e.start + e.text.len()), Some(e.text.as_str()));
        }
    }
    for sec in ["init", "goal", ""] {
        if let Ok(e) = extract_section(s, sec) {
            assert_eq!(s.get(e.start..e.start + e.text.len()), Some(e.text.as_str()));
        }
    }
}

proptest! {
    #[test]
    fn arbitrary_text_never_panics(s in any::<String>()) {
        check_invariants(&s);
    }

    /// Strings made of the pieces the scanner looks at, so that its branches are actually hit.
    #[test]
    fn pddl_shaped_text_never_panics(parts in prop::collection::vec(
        prop::sample::select(vec![
            "(", ")", "(define", "(problem", "(domain", " p1", "(:init", "(:goal", ";", "\n", "\r\n",
            "```", "```pddl\n", "~~~", " ", "é", "I'm sorry", "x", ":",
        ]),
        0..60,
    )) {
        check_invariants(&parts.concat());
    }
}
