//! Terse notations people use for a goal in a note: `right peg = a / b / c`, `a, b | c, d`,
//! `end state -> ...`. Each sign stands for the punctuation the grammar already reads: "/" lists
//! (a comma), as "+" does ("carrot + tomato"), "|" parts one list from the next (";", as "end
//! each list with ;" asks), and "=", "->", "=>" or an arrow put what is said after a heading
//! (":"; a pipeline of arrows is `pipeline.rs`'s). The lexer asks here for every
//! sign it does not keep itself, so the signs are read, never skipped: before this a "/" was
//! dropped and "small blue / green" read as one name.

/// The punctuation a notation sign stands for, given the sign and the word being read before it
/// (a run of dashes before ">" is the arrow's shaft: "->", "-->").
pub(super) fn sign(c: char, word: &str) -> Option<char> {
    match c {
        // "carrot + tomato": one more of the list.
        '/' | '+' => Some(','),
        '|' => Some(';'),
        '=' | '\u{2192}' | '\u{21d2}' => Some(':'),
        '>' if !word.is_empty() && word.chars().all(|c| c == '-') => Some(':'),
        _ => None,
    }
}
