//! Source text, byte spans and the one place where offsets become line:column.

use serde::Serialize;
use std::sync::Arc;

/// A half-open byte range `[start, end)` into one source file.
///
/// Spans are `u32` to keep AST nodes small; inputs over 4 GiB are rejected before parsing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub struct Span {
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub const fn new(start: u32, end: u32) -> Self {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn cover(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// 1-based line and column; columns count Unicode scalar values, as editors and VAL do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LineCol {
    pub line: u32,
    pub column: u32,
}

/// A named source file. Cheap to clone: diagnostics keep a handle to the text they point into.
#[derive(Clone, Debug)]
pub struct SourceFile {
    inner: Arc<SourceInner>,
}

#[derive(Debug)]
struct SourceInner {
    name: String,
    text: String,
    line_starts: Vec<u32>,
    /// Per line: all ASCII, so a column is a byte difference (one-line LLM answers with
    /// thousands of diagnostics would otherwise cost a scan of the line each).
    line_ascii: Vec<bool>,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text = text.into();
        // A line ends at `\n`, `\r\n`, or a lone `\r` (old Mac files, and some LLM output).
        let bytes = text.as_bytes();
        let mut line_starts = vec![0u32];
        line_starts.extend(
            bytes
                .iter()
                .enumerate()
                .filter(|&(i, &b)| b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')))
                .map(|(i, _)| (i + 1) as u32),
        );
        let line_ascii = line_starts
            .iter()
            .enumerate()
            .map(|(i, &start)| {
                let end = line_starts.get(i + 1).map_or(text.len(), |&e| e as usize);
                text.as_bytes()[start as usize..end].is_ascii()
            })
            .collect();
        SourceFile { inner: Arc::new(SourceInner { name: name.into(), text, line_starts, line_ascii }) }
    }

    pub fn name(&self) -> &str {
        &self.inner.name
    }

    pub fn text(&self) -> &str {
        &self.inner.text
    }

    pub fn slice(&self, span: Span) -> &str {
        self.inner.text.get(span.range()).unwrap_or("")
    }

    /// Line and column of a byte offset (clamped to the text, snapped back to a char boundary).
    pub fn line_col(&self, offset: u32) -> LineCol {
        let text = &self.inner.text;
        let mut offset = (offset as usize).min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = match self.inner.line_starts.binary_search(&(offset as u32)) {
            Ok(i) => i,
            Err(i) => i - 1,
        };
        let start = self.inner.line_starts[line] as usize;
        let column = if self.inner.line_ascii[line] { offset - start } else { text[start..offset].chars().count() } + 1;
        LineCol { line: line as u32 + 1, column: column as u32 }
    }
}

/// Largest input we accept: spans are `u32`.
pub const MAX_INPUT_BYTES: usize = u32::MAX as usize;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one_and_handles_multibyte() {
        let f = SourceFile::new("t", "ab\ncé d\n");
        assert_eq!(f.line_col(0), LineCol { line: 1, column: 1 });
        assert_eq!(f.line_col(3), LineCol { line: 2, column: 1 });
        // 'é' is two bytes; 'd' is at byte 7, the fourth char of line 2.
        assert_eq!(f.line_col(7), LineCol { line: 2, column: 4 });
        // Offset inside 'é' snaps back to it.
        assert_eq!(f.line_col(5), LineCol { line: 2, column: 2 });
        assert_eq!(f.line_col(999), LineCol { line: 3, column: 1 });
    }

    #[test]
    fn a_lone_carriage_return_ends_a_line() {
        let f = SourceFile::new("t", "ab\rcd\r\nef");
        assert_eq!(f.line_col(3), LineCol { line: 2, column: 1 });
        assert_eq!(f.line_col(4), LineCol { line: 2, column: 2 });
        // `\r\n` is one line break.
        assert_eq!(f.line_col(7), LineCol { line: 3, column: 1 });
    }
}
