//! rustc-style rendering of a diagnostic with its source snippet (ariadne does the drawing).

use crate::diagnostic::{Diagnostic, Severity};
use ariadne::{Config, IndexType, Label, Report, ReportKind};

pub(crate) fn render(d: &Diagnostic, color: bool) -> String {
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
