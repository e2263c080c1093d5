//! Pulls a PDDL definition (or one section of it) out of an LLM's chat answer.
//!
//! Models wrap PDDL in prose and markdown, repeat the domain before the problem, give a first
//! attempt and then a corrected one, and get cut off mid-block. The rules, and why:
//!
//! - **Fenced blocks first.** Inside ```` ``` ```` or `~~~` fences (any info string: `pddl`,
//!   `lisp`, none) a `(define` is meant as code; in prose it is often a mention ("the
//!   `(define (problem ...))` block below"). Prose is searched only when no fence holds a candidate.
//! - **The kind is read from the header**: `(define (problem NAME)` or `(define (domain NAME)`,
//!   case-insensitive and whitespace-tolerant. A header without a name (`(problem ...)`) is a
//!   mention, not a candidate, unless it is code cut off right there.
//! - **The last complete candidate wins**: a model that writes two problems is correcting itself.
//! - **The end is found by balancing parentheses**, skipping `;` comments, and never across a
//!   fence boundary. A `(define` met before the block closes ends it as truncated: the model gave
//!   up on the first attempt and started again.
//! - **A truncated block is still returned** when no complete one exists, with an
//!   `unclosed-paren` warning: the parser then reports exactly what is missing, which is a more
//!   useful corrective prompt than "no PDDL found".
//! - **Nothing found is a [`Code::NoPddlFound`] error that says what was there instead** (the
//!   other kind of definition, a refusal, a non-PDDL code block, prose), because that message goes
//!   back to the model.
//!
//! [`Extracted::text`] is always `answer[start..start + text.len()]`, untouched (Windows line
//! endings included: the lexer treats `\r` as whitespace), so diagnostics on it map back to the
//! answer by adding `start`. Nothing here panics or indexes out of bounds on any input.

use crate::diagnostic::{Code, Diagnostic};
use crate::source::{SourceFile, Span};

/// The name of the [`SourceFile`] that extraction diagnostics point into.
pub const ANSWER_FILE: &str = "<llm answer>";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Want {
    Problem,
    Domain,
    Any,
}

#[derive(Clone, Debug)]
pub struct Extracted {
    /// The block, as written in the answer.
    pub text: String,
    /// Byte offset of `text` in the answer.
    pub start: usize,
    /// How many blocks of the wanted kind competed (fenced ones only, when there were any).
    pub candidates: usize,
    /// `several-pddl-blocks`, and `unclosed-paren` (as a warning) for a truncated block.
    pub warnings: Vec<Diagnostic>,
}

/// The `(define ...)` of the wanted kind; see the module doc for the rules.
// A `Diagnostic` is the error type of every fallible entry point here (`source_from_bytes` too);
// extraction runs once per LLM answer, so its size costs nothing.
#[allow(clippy::result_large_err)]
pub fn extract_definition(answer: &str, want: Want) -> Result<Extracted, Diagnostic> {
    let scan = Scan::new(answer);
    let all = scan.candidates(&Starter::Define);
    let wanted = |k: Kind| match want {
        Want::Any => true,
        Want::Problem => k == Kind::Problem,
        Want::Domain => k == Kind::Domain,
    };
    let what = match want {
        Want::Problem => "`(define (problem ...))`",
        Want::Domain => "`(define (domain ...))`",
        Want::Any => "`(define ...)`",
    };
    let pool: Vec<&Candidate> = all.iter().filter(|c| c.usable() && wanted(c.kind)).collect();
    scan.choose(pool, what).ok_or_else(|| scan.nothing_found(what, all.iter().find(|c| c.usable() && !wanted(c.kind))))
}

/// One section, `(:init ...)`, `(:goal ...)` or `(:objects ...)` (with or without the colon, any
/// case), out of an answer that gives just that section or a whole problem. Same rules as
/// [`extract_definition`].
#[allow(clippy::result_large_err)]
pub fn extract_section(answer: &str, section: &str) -> Result<Extracted, Diagnostic> {
    let keyword = format!(":{}", section.trim().trim_start_matches(':')).to_ascii_lowercase();
    let scan = Scan::new(answer);
    let found = scan.candidates(&Starter::Section(&keyword));
    let what = format!("`({keyword} ...)`");
    scan.choose(found.iter().collect(), &what).ok_or_else(|| {
        let defs = scan.candidates(&Starter::Define);
        scan.nothing_found(&what, defs.iter().find(|c| c.usable()))
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Domain,
    Problem,
    Section,
}

impl Kind {
    fn describe(self) -> &'static str {
        match self {
            Kind::Domain => "a domain definition",
            Kind::Problem => "a problem definition",
            Kind::Section => "a section",
        }
    }
}

/// What opens a candidate block.
enum Starter<'k> {
    Define,
    /// A lowercase keyword with its colon, `:init`.
    Section(&'k str),
}

#[derive(Debug)]
struct Candidate {
    start: usize,
    end: usize,
    complete: bool,
    kind: Kind,
    fenced: bool,
    /// The header names the definition; `(define (problem ...))` in prose does not.
    named: bool,
}

impl Candidate {
    /// A nameless header is a mention in prose, but in code cut off right after `(problem` it is
    /// the start of a truncated answer, which the parser can say more about than we can.
    fn usable(&self) -> bool {
        self.named || (self.fenced && !self.complete)
    }
}

/// A stretch of the answer scanned on its own: a fence's contents, or the prose between fences.
struct Region<'a> {
    start: usize,
    end: usize,
    /// The fence's info string (`pddl`, `python`, ``), for fenced regions.
    fence: Option<&'a str>,
}

struct Scan<'a> {
    text: &'a str,
    regions: Vec<Region<'a>>,
    file: SourceFile,
}

impl<'a> Scan<'a> {
    fn new(text: &'a str) -> Self {
        Scan { text, regions: regions(text), file: SourceFile::new(ANSWER_FILE, text) }
    }

    fn candidates(&self, starter: &Starter<'_>) -> Vec<Candidate> {
        let mut out = Vec::new();
        for r in &self.regions {
            let bytes = self.text.as_bytes();
            let mut i = r.start;
            while i < r.end {
                match bytes[i] {
                    // In code a `;` line is a comment (a commented-out attempt); in prose it is
                    // punctuation.
                    b';' if r.fence.is_some() => i = line_end(bytes, i, r.end),
                    b'(' => match starter_at(bytes, i, r.end, starter) {
                        Some((kind, named)) => {
                            let (end, complete) = block_end(bytes, i, r.end, starter);
                            out.push(Candidate { start: i, end, complete, kind, fenced: r.fence.is_some(), named });
                            i = end.max(i + 1);
                        }
                        None => i += 1,
                    },
                    _ => i += 1,
                }
            }
        }
        out
    }

    /// Fenced candidates over prose ones, then the last complete one, else the last one.
    fn choose(&self, pool: Vec<&Candidate>, what: &str) -> Option<Extracted> {
        let fenced: Vec<&Candidate> = pool.iter().copied().filter(|c| c.fenced).collect();
        let pool = if fenced.is_empty() { pool } else { fenced };
        let last = pool.len().checked_sub(1)?;
        let chosen = pool.iter().rposition(|c| c.complete).unwrap_or(last);
        let c = pool[chosen];
        let mut warnings = Vec::new();
        let lines = line_numbers(self.text, pool.iter().map(|p| p.start));
        let line = lines[chosen];
        if pool.len() > 1 {
            let which = if c.complete { "the last complete one" } else { "the last one" };
            const SHOWN: usize = 10;
            let mut listed: Vec<String> = lines.iter().take(SHOWN).map(usize::to_string).collect();
            if lines.len() > SHOWN {
                listed.push(format!("and {} more", lines.len() - SHOWN));
            }
            let msg = format!(
                "the answer holds {} {what} blocks (lines {}); using {which}, at line {line}",
                pool.len(),
                listed.join(", ")
            );
            warnings.push(
                Diagnostic::new(Code::SeveralPddlBlocks, &self.file, self.span(c.start, c.end), msg)
                    .with_help("give exactly one block"),
            );
        }
        if !c.complete {
            warnings.push(
                Diagnostic::new(
                    Code::TruncatedAnswer,
                    &self.file,
                    self.span(c.start, c.end),
                    format!("the {what} block at line {line} is never closed: the answer looks truncated"),
                )
                .with_help("finish the block: every `(` needs its `)`"),
            );
        }
        let text = self.text.get(c.start..c.end).unwrap_or_default().to_string();
        Some(Extracted { text, start: c.start, candidates: pool.len(), warnings })
    }

    /// The `no-pddl-found` error, saying what the answer holds instead.
    fn nothing_found(&self, what: &str, other: Option<&Candidate>) -> Diagnostic {
        let all = self.span(0, self.text.len());
        let (instead, span) = if let Some(o) = other {
            let line = self.file.line_col(clamp(o.start)).line;
            (format!("it contains {} (line {line})", o.kind.describe()), self.span(o.start, o.end))
        } else if self.text.trim().is_empty() {
            ("it is empty".to_string(), all)
        } else if let Some(r) = refusal(self.text) {
            (format!("it is a refusal: \"{r}\""), all)
        } else if let Some(heads) = self.section_heads() {
            (format!("it contains PDDL fragments ({heads}) but no such block"), all)
        } else if let Some(r) = self.regions.iter().find(|r| r.fence.is_some() && !self.slice(r).trim().is_empty()) {
            let lang = match r.fence {
                Some(l) if !l.is_empty() => format!(" (`{l}`)"),
                _ => String::new(),
            };
            (format!("it contains a fenced block{lang} that is not PDDL"), self.span(r.start, r.end))
        } else {
            (format!("it contains only prose (first words: \"{}\")", first_words(self.text, 8)), all)
        };
        Diagnostic::new(Code::NoPddlFound, &self.file, span, format!("the answer holds no {what}; {instead}"))
            .with_help(format!("answer with one {what} block in a ```pddl fence"))
    }

    /// `` `(:init`, `(:goal` `` when the answer holds section openers anywhere.
    fn section_heads(&self) -> Option<String> {
        let bytes = self.text.as_bytes();
        let mut heads: Vec<&str> = Vec::new();
        let mut i = 0;
        while i + 1 < bytes.len() {
            if bytes[i] == b'(' {
                let k = skip_ws(bytes, i + 1, bytes.len());
                if bytes.get(k) == Some(&b':') {
                    let end = word_end(bytes, k + 1, bytes.len());
                    if end > k + 1 {
                        let w = self.text.get(k..end).unwrap_or_default();
                        if !heads.iter().any(|h| h.eq_ignore_ascii_case(w)) && heads.len() < 4 {
                            heads.push(w);
                        }
                    }
                }
            }
            i += 1;
        }
        (!heads.is_empty()).then(|| heads.iter().map(|h| format!("`({h}`")).collect::<Vec<_>>().join(", "))
    }

    fn slice(&self, r: &Region<'_>) -> &str {
        self.text.get(r.start..r.end).unwrap_or_default()
    }

    fn span(&self, start: usize, end: usize) -> Span {
        Span::new(clamp(start), clamp(end))
    }
}

/// 1-based line of each offset (ascending), in one pass: `SourceFile::line_col` also counts
/// columns from the line start, which is quadratic over many blocks on one long line.
fn line_numbers(text: &str, offsets: impl Iterator<Item = usize>) -> Vec<usize> {
    let bytes = text.as_bytes();
    let (mut line, mut at) = (1, 0);
    offsets
        .map(|o| {
            let o = o.clamp(at, bytes.len());
            line += bytes.get(at..o).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count());
            at = o;
            line
        })
        .collect()
}

fn clamp(offset: usize) -> u32 {
    u32::try_from(offset).unwrap_or(u32::MAX)
}

/// Splits the answer into fenced contents and the prose around them. An unclosed fence runs to
/// the end: that is how a truncated answer looks.
fn regions(text: &str) -> Vec<Region<'_>> {
    let mut out = Vec::new();
    let mut prose_start = 0;
    // (fence char, run length, info, contents start)
    let mut open: Option<(u8, usize, &str, usize)> = None;
    let mut pos = 0;
    for raw in text.split_inclusive('\n') {
        let line_start = pos;
        pos += raw.len();
        let line = raw.trim_end_matches(['\n', '\r']).trim_start();
        let Some(ch) = line.bytes().next().filter(|b| *b == b'`' || *b == b'~') else { continue };
        let run = line.bytes().take_while(|b| *b == ch).count();
        if run < 3 {
            continue;
        }
        let rest = line.get(run..).unwrap_or_default().trim();
        match open {
            // CommonMark: a backtick fence's info string has no backtick, so "```(define ...)```"
            // is an inline code span in prose.
            None if ch == b'`' && rest.contains('`') => {}
            None => {
                if line_start > prose_start {
                    out.push(Region { start: prose_start, end: line_start, fence: None });
                }
                open = Some((ch, run, rest, pos));
            }
            Some((c, n, info, contents)) if c == ch && run >= n && rest.is_empty() => {
                out.push(Region { start: contents, end: line_start, fence: Some(info) });
                open = None;
                prose_start = pos;
            }
            Some(_) => {}
        }
    }
    match open {
        Some((_, _, info, contents)) => out.push(Region { start: contents, end: text.len(), fence: Some(info) }),
        None if prose_start < text.len() => out.push(Region { start: prose_start, end: text.len(), fence: None }),
        None => {}
    }
    out
}

fn skip_ws(bytes: &[u8], mut i: usize, end: usize) -> usize {
    while i < end && bytes.get(i).is_some_and(u8::is_ascii_whitespace) {
        i += 1;
    }
    i
}

/// End of a PDDL word: up to whitespace, a parenthesis or a `;`.
fn word_end(bytes: &[u8], mut i: usize, end: usize) -> usize {
    while i < end && bytes.get(i).is_some_and(|b| !b.is_ascii_whitespace() && !matches!(b, b'(' | b')' | b';')) {
        i += 1;
    }
    i
}

fn line_end(bytes: &[u8], mut i: usize, end: usize) -> usize {
    while i < end && bytes.get(i) != Some(&b'\n') {
        i += 1;
    }
    i
}

/// The word at `i` if it equals `kw` (ASCII case-insensitive); returns the offset after it.
fn keyword(bytes: &[u8], i: usize, end: usize, kw: &str) -> Option<usize> {
    let e = word_end(bytes, i, end);
    bytes.get(i..e).filter(|w| w.eq_ignore_ascii_case(kw.as_bytes())).map(|_| e)
}

/// Does a candidate open at the `(` at `i`? Its kind, and whether its header names it.
fn starter_at(bytes: &[u8], i: usize, end: usize, starter: &Starter<'_>) -> Option<(Kind, bool)> {
    let k = skip_ws(bytes, i + 1, end);
    match starter {
        Starter::Section(kw) => keyword(bytes, k, end, kw).map(|_| (Kind::Section, true)),
        Starter::Define => {
            let k = keyword(bytes, k, end, "define")?;
            let k = skip_ws(bytes, k, end);
            if bytes.get(k) != Some(&b'(') || k >= end {
                // `(define` cut off right there is a truncated candidate of unknown kind: ignore.
                return None;
            }
            let k = skip_ws(bytes, k + 1, end);
            let (kind, k) = match keyword(bytes, k, end, "problem") {
                Some(e) => (Kind::Problem, e),
                None => (Kind::Domain, keyword(bytes, k, end, "domain")?),
            };
            let n = skip_ws(bytes, k, end);
            let named = bytes.get(n).is_some_and(|b| b.is_ascii_alphanumeric() || *b == b'_') && n < end;
            Some((kind, named))
        }
    }
}

/// The end of the block opening at `i` and whether it closes before `end`.
fn block_end(bytes: &[u8], i: usize, end: usize, starter: &Starter<'_>) -> (usize, bool) {
    let mut depth = 0usize;
    let mut k = i;
    while k < end {
        match bytes.get(k) {
            Some(b';') => {
                k = line_end(bytes, k, end);
                continue;
            }
            Some(b'(') => {
                // A fresh start inside the block: the model abandoned this one.
                let restart = starter_at(bytes, k, end, starter).is_some()
                    || starter_at(bytes, k, end, &Starter::Define).is_some();
                if depth > 0 && restart {
                    return (trim_end(bytes, i, k), false);
                }
                depth += 1;
            }
            Some(b')') => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return (k + 1, true);
                }
            }
            _ => {}
        }
        k += 1;
    }
    (trim_end(bytes, i, end), false)
}

fn trim_end(bytes: &[u8], start: usize, mut end: usize) -> usize {
    while end > start && bytes.get(end - 1).is_some_and(u8::is_ascii_whitespace) {
        end -= 1;
    }
    end
}

/// The opening of a refusal, when the answer starts with one.
fn refusal(text: &str) -> Option<String> {
    const OPENINGS: &[&str] = &[
        "i'm sorry",
        "i am sorry",
        "sorry,",
        "i apologize",
        "i apologise",
        "i can't",
        "i cannot",
        "i can not",
        "i'm unable",
        "i am unable",
        "i'm not able",
        "i am not able",
        "i won't",
        "i will not",
        "as an ai",
        "unfortunately, i",
    ];
    let head: String = text.trim_start().chars().take(200).collect::<String>().replace('\u{2019}', "'");
    let lower = head.to_lowercase();
    OPENINGS.iter().any(|o| lower.starts_with(o)).then(|| first_words(&head, 12))
}

fn first_words(text: &str, n: usize) -> String {
    let words: Vec<&str> = text.split_whitespace().take(n + 1).collect();
    let mut s: String = words.iter().take(n).copied().collect::<Vec<_>>().join(" ");
    if s.chars().count() > 100 {
        s = s.chars().take(100).collect();
    }
    if words.len() > n || s.len() < words.join(" ").len() {
        s.push_str("...");
    }
    s
}
