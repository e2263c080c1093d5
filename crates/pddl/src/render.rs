//! rustc-style rendering of a diagnostic with its source snippet (ariadne does the drawing).
//!
//! ariadne prints whole lines; a line longer than [`MAX_LINE`] (one-line LLM answers, a goal
//! nested 50 000 deep) would make a 300 KB report, so such a diagnostic gets a window of its
//! line drawn here instead.

use crate::diagnostic::{Diagnostic, Severity};
use crate::source::SourceFile;
use ariadne::{Config, IndexType, Label, Report, ReportKind};
use std::fmt::Write as _;

/// Longest line (in bytes) shown whole.
const MAX_LINE: usize = 240;
/// Characters shown on each side of the span's start in a long line.
const CONTEXT: usize = 60;

pub(crate) fn render(d: &Diagnostic, color: bool) -> String {
    let long = line_of(&d.file, d.span.start).len() > MAX_LINE
        || d.labels.iter().any(|l| line_of(&l.file, l.span.start).len() > MAX_LINE);
    if long {
        return render_window(d);
    }
    let kind = match d.severity {
        Severity::Error => ReportKind::Error,
        Severity::Warning => ReportKind::Warning,
    };
    let name = d.file.name().to_string();
    let config = Config::default().with_color(color).with_index_type(IndexType::Byte);
    let mut report = Report::build(kind, (name.clone(), d.span.range()))
        .with_config(config)
        .with_code(d.code.as_str())
        .with_message(&d.message)
        .with_label(
            Label::new((name.clone(), d.span.range()))
                .with_message(d.symbol.as_deref().map(|s| format!("`{s}`")).unwrap_or_else(|| "here".to_string())),
        );
    let mut files = vec![(name, d.file.text().to_string())];
    for l in &d.labels {
        let lname = l.file.name().to_string();
        if !files.iter().any(|(n, _)| *n == lname) {
            files.push((lname.clone(), l.file.text().to_string()));
        }
        report = report.with_label(Label::new((lname, l.span.range())).with_message(&l.message));
    }
    if let Some(help) = &d.help {
        report = report.with_help(help);
    }
    for n in &d.notes {
        report = report.with_note(n);
    }
    let mut out = Vec::new();
    if report.finish().write(ariadne::sources(files), &mut out).is_err() {
        return d.short();
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The text of the line holding `offset`, without its line break.
fn line_of(file: &SourceFile, offset: u32) -> &str {
    let text = file.text();
    let at = (offset as usize).min(text.len());
    let is_break = |c: char| c == '\n' || c == '\r';
    let start = text[..floor(text, at)].rfind(is_break).map_or(0, |i| i + 1);
    let end = text[floor(text, at)..].find(is_break).map_or(text.len(), |i| floor(text, at) + i);
    &text[start..end]
}

fn floor(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// A window of `2 * CONTEXT` characters around `span`'s start, and the underline under it.
fn window(file: &SourceFile, span: crate::source::Span) -> (String, String, u32) {
    let lc = file.line_col(span.start);
    let line = line_of(file, span.start);
    let col = lc.column as usize - 1;
    let from = col.saturating_sub(CONTEXT);
    let shown: String = line.chars().skip(from).take(2 * CONTEXT).collect();
    let width = (file.slice(span).chars().count().max(1)).min(2 * CONTEXT - (col - from));
    let lead = if from > 0 { "..." } else { "" };
    let tail = if from + 2 * CONTEXT < line.chars().count() { "..." } else { "" };
    let text = format!("{lead}{}{tail}", crate::sexpr::clip_line(&shown));
    let mark = format!("{}{}", " ".repeat(lead.len() + col - from), "^".repeat(width));
    (text, mark, lc.line)
}

fn render_window(d: &Diagnostic) -> String {
    let lc = d.file.line_col(d.span.start);
    let kind = match d.severity {
        Severity::Error => "Error",
        Severity::Warning => "Warning",
    };
    let mut out =
        format!("[{}] {kind}: {}\n   ╭─[ {}:{}:{} ]\n   │\n", d.code, d.message, d.file.name(), lc.line, lc.column);
    let (text, mark, line) = window(&d.file, d.span);
    let label = d.symbol.as_deref().map(|s| format!("`{}`", crate::sexpr::clip(s))).unwrap_or_else(|| "here".into());
    let _ = writeln!(out, "{line:>2} │ {text}\n   │ {mark} {label}");
    for l in &d.labels {
        let (text, mark, line) = window(&l.file, l.span);
        let at = l.file.line_col(l.span.start);
        let _ = writeln!(
            out,
            "   ├─[ {}:{}:{} ]\n{line:>2} │ {text}\n   │ {mark} {}",
            l.file.name(),
            at.line,
            at.column,
            l.message
        );
    }
    let _ = writeln!(
        out,
        "   │ Note: line {} is {} characters long; a window of it is shown",
        lc.line,
        line_of(&d.file, d.span.start).chars().count()
    );
    if let Some(help) = &d.help {
        let _ = writeln!(out, "   │ Help: {help}");
    }
    for n in &d.notes {
        let _ = writeln!(out, "   │ Note: {n}");
    }
    out.push_str("───╯\n");
    out
}
