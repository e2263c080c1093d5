//! Hostile input: the front end must never panic, never recurse deeply, and answer every rejected
//! input with at least one error whose location is real (a span that slices the text, a line and
//! column that agree with a naive recount, a non-empty message).
//!
//! Everything runs on the default test thread stack on purpose: the reader is iterative and
//! nesting is capped, so a stack overflow here is a bug, not a test-setup problem.
//! The checker may still be a stub; nothing below depends on what it reports, only on how.
mod common;

use common::*;
use pddl::{Code, Diagnostic, Mode, SourceFile};
use proptest::prelude::*;
use std::path::PathBuf;

/// Every diagnostic points into its file, and its line:column is what counting by hand gives.
fn assert_located(diags: &[Diagnostic]) {
    for (i, d) in diags.iter().enumerate() {
        let text = d.file.text();
        assert!(!d.message.trim().is_empty(), "empty message: {d:?}");
        assert!(d.span.start <= d.span.end, "reversed span in {}", d.short());
        assert!(
            text.get(d.span.range()).is_some(),
            "span {:?} does not slice the text ({} bytes): {}",
            d.span,
            text.len(),
            d.short()
        );
        for l in &d.labels {
            assert!(
                l.file.text().get(l.span.range()).is_some(),
                "label span {:?} outside its file: {}",
                l.span,
                d.short()
            );
            assert!(!l.message.trim().is_empty());
        }
        let j = d.to_json();
        assert!((j.line, j.column) <= (j.end_line, j.end_column), "end before start: {}", d.short());
        // The recount is linear in the offset: do it for the first few, which is where bugs show.
        if i < 20 {
            // Lines end at `\n`, `\r\n` or a lone `\r`: count them as `\n` after folding.
            let before = text[..d.span.start as usize].replace("\r\n", "\n").replace('\r', "\n");
            let line = before.matches('\n').count() as u32 + 1;
            let column = before.rsplit('\n').next().unwrap_or("").chars().count() as u32 + 1;
            assert_eq!((j.line, j.column), (line, column), "wrong line:column for {}", d.short());
        }
        // Rendering copies the whole text: only where that is cheap.
        if i < 5 && text.len() < 100_000 {
            assert!(!d.render(false).is_empty());
        }
    }
}

fn assert_rejected(diags: &[Diagnostic]) {
    assert!(diags.iter().any(Diagnostic::is_error), "no error reported");
    assert_located(diags);
}

/// Reads one text every way the crate offers: alone, as a problem of a real domain, and (when small:
/// debug builds read about 1 MB/s) as a domain and in VAL mode too.
/// Returns the diagnostics of reading it alone.
fn read_every_way(text: &str) -> Vec<Diagnostic> {
    let f = SourceFile::new("input.pddl", text);
    let parsed = pddl::parse(&f);
    assert!(parsed.value.is_some() || parsed.has_errors(), "no tree and no error");
    assert_located(&parsed.diagnostics);
    let small = text.len() < 100_000;
    if small {
        let r = pddl::check_sources(&f, None, Mode::Strict);
        assert!(r.domain.is_some() || !r.ok(), "domain rejected without an error");
        assert_located(&r.diagnostics);
    }
    let dom = load(&blocksworld_domain());
    for mode in [Mode::Strict, Mode::ValCompat].into_iter().take(if small { 2 } else { 1 }) {
        let r = pddl::check_sources(&dom, Some(&f), mode);
        assert!(r.problem.is_some() || !r.ok(), "problem rejected without an error");
        assert_located(&r.diagnostics);
    }
    parsed.diagnostics
}

fn codes(diags: &[Diagnostic]) -> Vec<Code> {
    diags.iter().map(|d| d.code).collect()
}

fn blocksworld_domain() -> PathBuf {
    prodg().join("blocksworld/domain.pddl")
}

fn blocksworld_problem() -> String {
    std::fs::read_to_string(prodg().join("blocksworld/problems/problem1.pddl")).unwrap()
}

/// Splits `text` at the first occurrence of `at`, inserting `what` there.
fn insert_after(text: &str, at: &str, what: &str) -> String {
    let i = text.find(at).expect("anchor present") + at.len();
    format!("{}{what}{}", &text[..i], &text[i..])
}

#[test]
fn empty_whitespace_and_comments_only() {
    for text in ["", " \t\r\n\n  ", "; nothing here\n;; still nothing", "; no newline at the end"] {
        let d = read_every_way(text);
        assert_rejected(&d);
        assert_eq!(codes(&d), [Code::EmptyInput], "{text:?}");
    }
}

#[test]
fn invalid_utf8_is_located_at_the_first_bad_byte() {
    for (bytes, at) in [
        (&b"\xff"[..], 0u32),
        (b"(define \xc3(", 8),
        (b"(define (problem p)\n  (:objects \xe2\x82) ", 32),
        (b"ok\n\xf0\x9f\x98", 3),
    ] {
        let d = pddl::source_from_bytes("bad.pddl", bytes).expect_err("not UTF-8");
        assert_eq!(d.code, Code::InvalidUtf8);
        assert_eq!(d.span.start, at, "{bytes:?}");
        assert_located(&[d]);
    }
}

#[test]
fn random_bytes() {
    // xorshift: deterministic junk without a dependency.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    for round in 0..200 {
        let len = (next() % 2000) as usize;
        // Odd rounds stay in ASCII so that the reader, not only the UTF-8 check, sees junk.
        let bytes: Vec<u8> =
            (0..len).map(|_| if round % 2 == 1 { (next() % 128) as u8 } else { next() as u8 }).collect();
        match pddl::source_from_bytes("junk.pddl", &bytes) {
            Ok(f) => {
                read_every_way(f.text());
            }
            Err(d) => {
                assert_eq!(d.code, Code::InvalidUtf8);
                assert_eq!(d.span.start as usize, std::str::from_utf8(&bytes).unwrap_err().valid_up_to());
                assert_located(&[d]);
            }
        }
    }
}

#[test]
fn deep_nesting_closed_and_unclosed() {
    let n = 200_000;
    let closed = format!("{}{}", "(".repeat(n), ")".repeat(n));
    assert!(codes(&read_every_way(&closed)).contains(&Code::NestingTooDeep));
    let unclosed = "(".repeat(n);
    let d = read_every_way(&unclosed);
    assert!(codes(&d).contains(&Code::UnclosedParen) && codes(&d).contains(&Code::NestingTooDeep), "{:?}", codes(&d));
    // The same inside a real problem, where the grammar's builders walk what the reader kept.
    // Past the cap the reader only counts parentheses, so a shallower 10 000 tests the same path
    // at a twentieth of the debug-build time.
    let (p, n) = (blocksworld_problem(), 10_000);
    let goal = insert_after(&p, "(:goal ", &format!("{}{}", "(and ".repeat(n), ")".repeat(n)));
    assert_rejected(&read_every_way(&goal));
    let init = insert_after(&p, "(:init", &"(not ".repeat(n));
    assert_rejected(&read_every_way(&init));
}

#[test]
fn nesting_just_under_the_cap_reaches_the_builders() {
    // Depth close to MAX_DEPTH but under it: the tree is built, and the grammar's recursion (and the
    // checker's, and Drop's) must manage it on an ordinary stack in a debug build.
    let depth = pddl::sexpr::MAX_DEPTH - 8;
    let p = blocksworld_problem();
    for (open, close) in
        [("(and ", ")"), ("(not ", ")"), ("(or ", ")"), ("(forall (?z - block) ", ")"), ("(imply (clear ?z) ", ")")]
    {
        let deep = format!("{}(clear red_block){}", open.repeat(depth), close.repeat(depth));
        let text = p.replace(
            "(:goal (and (on pink_block red_block) (on red_block yellow_block) (on yellow_block green_block)))",
            &format!("(:goal {deep})"),
        );
        read_every_way(&text);
    }
    let dom = std::fs::read_to_string(blocksworld_domain()).unwrap();
    let deep_eff = format!("{}(holding ?x){}", "(and ".repeat(depth), ")".repeat(depth));
    read_every_way(&insert_after(&dom, ":effect (and", &deep_eff));
    let deep_when = format!("{}(holding ?x){}", "(when (clear ?x) ".repeat(depth / 2), ")".repeat(depth / 2));
    read_every_way(&insert_after(&dom, ":effect (and", &deep_when));
}

#[test]
fn large_problem_parses_cleanly() {
    let text = large_problem(50_000);
    assert!(text.len() > 9_000_000, "{} bytes", text.len());
    let dom = load(&blocksworld_domain());
    let prob = SourceFile::new("large.pddl", text);
    let r = pddl::check_sources(&dom, Some(&prob), Mode::Strict);
    let errs: Vec<String> = r.diagnostics.iter().filter(|d| d.is_error()).take(5).map(|d| d.short()).collect();
    assert!(errs.is_empty(), "{}", errs.join("\n"));
    assert_eq!(r.problem.expect("a problem").init.len(), 200_001);
}

#[test]
fn trailing_text_and_stray_parens() {
    let p = blocksworld_problem();
    let prose = format!("{p}\n\nThis problem has four blocks; the goal stacks them.\n");
    let d = read_every_way(&prose);
    assert_rejected(&d);
    assert!(codes(&d).contains(&Code::TrailingText), "{:?}", codes(&d));
    let stray = format!("{p}))");
    assert!(codes(&read_every_way(&stray)).contains(&Code::TrailingText));
    let d = read_every_way(")");
    assert_rejected(&d);
    assert!(codes(&d).contains(&Code::UnmatchedParen));
    assert_rejected(&read_every_way(") (define (problem x))"));
    assert_rejected(&read_every_way("Here is the problem:\n(define"));
}

#[test]
fn nul_bytes_and_control_characters() {
    assert_rejected(&read_every_way("\0"));
    assert_rejected(&read_every_way("\0\0(\0)\0"));
    let p = blocksworld_problem();
    assert_rejected(&read_every_way(&p.replace("red_block", "red\0block")));
    read_every_way(&p.replace(' ', "\0"));
    read_every_way(&p.replace('\n', "\r\n"));
    read_every_way(&p.replace('\n', "\x0b\x0c\x1b"));
}

#[test]
fn non_ascii_text_is_located_on_char_boundaries() {
    let p = blocksworld_problem();
    assert_rejected(&read_every_way(&p.replace("red_block", "rød_blöck")));
    assert_rejected(&read_every_way(&p.replace("(:init", "(:init 🧱 (ontable 🟥)")));
    read_every_way(&p.replace(")", "\u{feff})"));
    read_every_way(&format!("\u{feff}{p}"));
}

#[test]
fn huge_numbers() {
    let big = "9".repeat(5_000);
    let p = blocksworld_problem();
    for n in [big.as_str(), "1e999999", "-0", "0.", ".5", "--1", "1.2.3", "18446744073709551616", "NaN", "inf"] {
        read_every_way(&insert_after(&p, "(:init", &format!(" (= (total-cost) {n})")));
        read_every_way(&insert_after(&p, "(:objects", &format!(" {n} - block")));
        read_every_way(&format!(
            "(define (problem p) (:domain blocksworld) (:metric minimize (+ {n} (total-cost))) (:goal (clear {n})))"
        ));
    }
}

#[test]
fn very_long_names() {
    let p = blocksworld_problem();
    let long = format!("b{}", "x".repeat(1_000_000));
    let text = p.replace("red_block", &long);
    let d = read_every_way(&text);
    assert!(!d.iter().any(Diagnostic::is_error), "{:?}", codes(&d));
    // Invalid long words: messages must clip them, not repeat the whole word.
    let long = &long[..100_000];
    for bad in [format!("?{long}"), format!(":{long}"), format!("9{long}"), "-".repeat(100_000)] {
        let d = read_every_way(&p.replace("red_block", &bad));
        assert_rejected(&d);
        assert!(d.iter().all(|d| d.message.len() < 10_000), "unclipped message");
    }
}

/// One byte-level edit of a real file.
#[derive(Clone, Debug)]
enum Mutation {
    Delete(prop::sample::Index, u8),
    Duplicate(prop::sample::Index, u8, prop::sample::Index),
    Swap(prop::sample::Index, prop::sample::Index, u8),
    Insert(prop::sample::Index, &'static str),
    Truncate(prop::sample::Index),
}

/// What LLM output gets wrong, and what moves the parser between its states.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "?x",
    "?",
    "-",
    "- block",
    ":init",
    ":goal",
    "(:init",
    "(:objects",
    "(not",
    "(not ",
    "either",
    "(either block robot)",
    "(and",
    "(or",
    "(forall (?y)",
    "(exists (?x - block)",
    "(when",
    "(=",
    "(increase",
    "(define",
    "(domain",
    "(problem",
    "(:action",
    ":parameters",
    ":precondition",
    ":effect",
    "(:predicates",
    "(:types",
    ":typing",
    "()",
    ";",
    "\n",
    " ",
    "0",
    "-1.5",
    "1e9",
    "\"",
    "é",
    "\0",
    "object",
    "total-cost",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    use prop::sample::{select, Index};
    prop_oneof![
        1 => (any::<Index>(), any::<u8>()).prop_map(|(a, n)| Mutation::Delete(a, n)),
        1 => (any::<Index>(), any::<u8>(), any::<Index>()).prop_map(|(a, n, b)| Mutation::Duplicate(a, n, b)),
        1 => (any::<Index>(), any::<Index>(), any::<u8>()).prop_map(|(a, b, n)| Mutation::Swap(a, b, n)),
        3 => (any::<Index>(), select(TOKENS)).prop_map(|(a, t)| Mutation::Insert(a, t)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    let len = bytes.len();
    if len == 0 {
        if let Mutation::Insert(_, t) = m {
            bytes.extend_from_slice(t.as_bytes());
        }
        return;
    }
    let range = |a: &prop::sample::Index, n: u8| {
        let s = a.index(len);
        s..(s + n as usize).min(len)
    };
    match m {
        Mutation::Delete(a, n) => {
            bytes.drain(range(a, *n));
        }
        Mutation::Duplicate(a, n, b) => {
            let chunk = bytes[range(a, *n)].to_vec();
            let at = b.index(len + 1);
            bytes.splice(at..at, chunk);
        }
        Mutation::Swap(a, b, n) => {
            // Two equal-length chunks trade places; overlap just degrades to a copy.
            let (ra, rb) = (range(a, *n), range(b, *n));
            let k = ra.len().min(rb.len());
            let ca = bytes[ra.start..ra.start + k].to_vec();
            let cb = bytes[rb.start..rb.start + k].to_vec();
            bytes[rb.start..rb.start + k].copy_from_slice(&ca);
            bytes[ra.start..ra.start + k].copy_from_slice(&cb);
        }
        Mutation::Insert(a, t) => {
            let at = a.index(len + 1);
            bytes.splice(at..at, t.bytes());
        }
        Mutation::Truncate(a) => bytes.truncate(a.index(len)),
    }
}

/// (problem name, domain bytes, problem bytes).
type Pair = (String, Vec<u8>, Vec<u8>);

/// Every ProDG problem with its domain, read once.
fn real_pairs() -> &'static [Pair] {
    static PAIRS: std::sync::OnceLock<Vec<Pair>> = std::sync::OnceLock::new();
    PAIRS.get_or_init(|| {
        prodg_pairs(&prodg())
            .into_iter()
            .map(|(d, p)| (p.display().to_string(), std::fs::read(d).unwrap(), std::fs::read(p).unwrap()))
            .collect()
    })
}

proptest! {
    // Failures are reported with the mutated input; add them below as fixed cases, not to a
    // persistence file.
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_real_files_are_handled(
        pair in any::<prop::sample::Index>(),
        mutate_domain in any::<bool>(),
        edits in prop::collection::vec(mutation(), 1..8),
    ) {
        let pairs = real_pairs();
        let (name, dom, prob) = &pairs[pair.index(pairs.len())];
        let (mut dom, mut prob) = (dom.clone(), prob.clone());
        let target = if mutate_domain { &mut dom } else { &mut prob };
        for e in &edits {
            apply(target, e);
        }
        let read = |n: &str, b: &[u8]| match pddl::source_from_bytes(n, b) {
            Ok(f) => Some(f),
            Err(d) => {
                assert_eq!(d.code, Code::InvalidUtf8);
                assert_located(&[d]);
                None
            }
        };
        let (Some(d), Some(p)) = (read("domain.pddl", &dom), read(name, &prob)) else { return Ok(()) };
        for f in [&d, &p] {
            let parsed = pddl::parse(f);
            prop_assert!(parsed.value.is_some() || parsed.has_errors());
            assert_located(&parsed.diagnostics);
        }
        for mode in [Mode::Strict, Mode::ValCompat] {
            let r = pddl::check_sources(&d, Some(&p), mode);
            prop_assert!(r.domain.is_some() || !r.ok(), "domain rejected without an error");
            // Except where VAL itself says nothing: an untyped domain's problem that does not
            // parse (VAL's type checker returns before it looks; src/check/val.rs).
            let val_blind = mode == Mode::ValCompat && r.domain.as_ref().is_some_and(|d| d.types.is_empty());
            prop_assert!(r.problem.is_some() || !r.ok() || val_blind, "problem rejected without an error");
            assert_located(&r.diagnostics);
        }
    }
}

/// Issue 9 item 7: `peg4` is equally near `peg1`, `peg2` and `peg3`; the suggestion must not
/// depend on hash-map order (it did: three different answers in twelve runs).
#[test]
fn did_you_mean_is_the_same_on_every_run() {
    let domain = SourceFile::new(
        "d.pddl",
        "(define (domain hanoi) (:requirements :typing) (:types peg)
           (:predicates (clear ?p - peg)))",
    );
    let problem = SourceFile::new(
        "p.pddl",
        "(define (problem p) (:domain hanoi) (:objects peg1 peg2 peg3 - peg) (:init (clear peg4)) (:goal (clear peg1)))",
    );
    let helps: std::collections::BTreeSet<Option<String>> = (0..40)
        .map(|_| {
            let r = pddl::check_sources(&domain, Some(&problem), Mode::Strict);
            let d = r.diagnostics.iter().find(|d| d.code == Code::UndefinedObject).expect("undefined peg4");
            d.help.clone()
        })
        .collect();
    assert_eq!(helps.into_iter().collect::<Vec<_>>(), vec![Some("did you mean `peg1`?".to_string())]);
}

/// Issue 9: with CR-only line endings everything was on line 1, and a `;` comment ran to the
/// end of the file.
#[test]
fn carriage_return_line_endings() {
    let text = "(define (domain d) ; a comment\r  (:predicates (p))\r  (:action a :parameters () :precondition (q) :effect (p)))\r";
    let f = SourceFile::new("cr.pddl", text);
    let r = pddl::check_sources(&f, None, Mode::Strict);
    assert_eq!(codes(&r.diagnostics), vec![Code::UndefinedPredicate], "{:?}", r.diagnostics);
    let at = f.line_col(r.diagnostics[0].span.start);
    assert_eq!((at.line, at.column), (3, 44));
    assert_located(&r.diagnostics);
    // The rendered snippet shows the third line, not the whole file.
    let shown = r.diagnostics[0].render(false);
    assert!(shown.contains(" 3 │") && !shown.contains("a comment"), "{shown}");
}

/// Issue 9: a BOM or a NUL was reported as "found ``"; it must show escaped.
#[test]
fn invisible_characters_are_shown_escaped() {
    let r = pddl::check_sources(&SourceFile::new("bom.pddl", "\u{feff}(define (domain d))"), None, Mode::Strict);
    assert_eq!(codes(&r.diagnostics), vec![Code::ExpectedDefine]);
    assert!(r.diagnostics[0].message.contains("found `\\u{feff}`"), "{}", r.diagnostics[0].message);
    assert!(r.diagnostics[0].help.as_deref().is_some_and(|h| h.contains("byte-order mark")));
    let r = pddl::check_sources(
        &SourceFile::new("nul.pddl", "(define (domain d) \0 (:predicates (p)))"),
        None,
        Mode::Strict,
    );
    assert_eq!(codes(&r.diagnostics), vec![Code::StrayWord]);
    assert!(r.diagnostics[0].message.contains("found `\\u{0}`"), "{}", r.diagnostics[0].message);
    assert!(!r.diagnostics[0].message.contains('\0'));
}

/// Issue 9: a 50 000-deep goal on one line echoed the whole 300 KB line in the report.
#[test]
fn a_report_on_a_huge_line_shows_a_window_of_it() {
    let goal = format!("{}(on a b){}", "(and ".repeat(50_000), ")".repeat(50_000));
    let text = format!("(define (problem p) (:domain d) (:objects a b) (:init) (:goal {goal}))");
    let f = SourceFile::new("deep.pddl", text.clone());
    let r = pddl::check_sources(&f, None, Mode::Strict);
    let d = r.diagnostics.iter().find(|d| d.code == Code::NestingTooDeep).expect("nesting-too-deep");
    let shown = d.render(false);
    assert!(shown.len() < 2_000, "{} bytes", shown.len());
    let lc = f.line_col(d.span.start);
    assert!(shown.contains(&format!("deep.pddl:1:{}", lc.column)), "{shown}");
    assert!(shown.contains("^") && shown.contains(&format!("is {} characters long", text.len())), "{shown}");
    // Every diagnostic of the file renders small.
    for d in &r.diagnostics {
        assert!(d.render(false).len() < 2_000, "{}", d.short());
    }
}

/// Issue 9: an extra `)` inside `:init` gave a cascade ("unknown problem section", "no
/// (:goal)", "trailing text") instead of one error at that parenthesis.
#[test]
fn an_extra_paren_in_init_is_one_error_at_it() {
    let dom = SourceFile::new("d.pddl", std::fs::read_to_string(blocksworld_domain()).unwrap());
    let p = blocksworld_problem();
    let at = p.find("(:init").unwrap();
    let close = at + p[at..].find(')').unwrap(); // after the first fact
    let broken = format!("{}){}", &p[..=close], &p[close + 1..]);
    let f = SourceFile::new("p.pddl", broken);
    let r = pddl::check_sources(&dom, Some(&f), Mode::Strict);
    let errors: Vec<_> = r.diagnostics.iter().filter(|d| d.is_error()).collect();
    assert_eq!(errors.len(), 1, "{:?}", r.diagnostics.iter().map(|d| d.short()).collect::<Vec<_>>());
    assert_eq!(errors[0].code, Code::UnmatchedParen);
    assert_eq!(errors[0].span.start as usize, close + 1);
    assert!(r.problem.is_some_and(|p| p.goal.is_some()), "the rest of the file is still read");
}
