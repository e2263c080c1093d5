//! The location invariant both targets assert (the same as `tests/robustness.rs`, minus the slow
//! parts): a span that slices its text, a line:column that agrees with counting, a message.

pub fn check(diags: &[pddl::Diagnostic]) {
    for (i, d) in diags.iter().enumerate() {
        let text = d.file.text();
        assert!(!d.message.trim().is_empty(), "empty message: {d:?}");
        assert!(d.span.start <= d.span.end && text.get(d.span.range()).is_some(), "bad span: {d:?}");
        for l in &d.labels {
            assert!(l.file.text().get(l.span.range()).is_some(), "bad label span: {d:?}");
        }
        // The recount is linear in the offset: on a few only, or it dominates every execution.
        if i >= 8 {
            continue;
        }
        let lc = d.file.line_col(d.span.start);
        let before = &text[..d.span.start as usize];
        let line = before.matches('\n').count() as u32 + 1;
        let column = before.rsplit('\n').next().unwrap_or("").chars().count() as u32 + 1;
        assert_eq!((lc.line, lc.column), (line, column), "wrong line:column: {d:?}");
    }
}
