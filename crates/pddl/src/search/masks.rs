//! Conditions and effects on packed states as word masks: one `(word, bits, bits)` triple per
//! state word a condition or effect touches, so that testing or applying it is a few word
//! operations instead of a walk over fact lists.

use crate::task::FactId;

/// `s[word] & (set | clear) == set`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct WordTest {
    pub word: u32,
    pub set: u64,
    pub clear: u64,
}

impl WordTest {
    /// Passes on every state.
    pub const NONE: WordTest = WordTest { word: 0, set: 0, clear: 0 };

    #[inline]
    pub fn passes(&self, s: &[u64]) -> bool {
        s[self.word as usize] & (self.set | self.clear) == self.set
    }
}

/// `out[word] = (out[word] & !clear) | set`: deletes, then adds (add wins, as in PDDL).
#[derive(Clone, Copy, Debug)]
pub(super) struct WordEffect {
    pub word: u32,
    pub clear: u64,
    pub set: u64,
}

/// `first` and `second` grouped by state word: `(word, bits of first, bits of second)`, in
/// word order.
fn by_word(first: &[FactId], second: &[FactId]) -> Vec<(u32, u64, u64)> {
    let mut out: Vec<(u32, u64, u64)> = Vec::new();
    for (f, in_first) in first.iter().map(|&f| (f, true)).chain(second.iter().map(|&f| (f, false))) {
        let (word, bit) = (f >> 6, 1u64 << (f & 63));
        let i = match out.iter().position(|e| e.0 == word) {
            Some(i) => i,
            None => {
                out.push((word, 0, 0));
                out.len() - 1
            }
        };
        if in_first {
            out[i].1 |= bit;
        } else {
            out[i].2 |= bit;
        }
    }
    out.sort_by_key(|e| e.0);
    out
}

/// The test of "all of `pos` true, all of `neg` false".
pub(super) fn word_tests(pos: &[FactId], neg: &[FactId]) -> Vec<WordTest> {
    by_word(pos, neg).into_iter().map(|(word, set, clear)| WordTest { word, set, clear }).collect()
}

/// The effect "delete `del`, then add `add`".
pub(super) fn word_effects(add: &[FactId], del: &[FactId]) -> Vec<WordEffect> {
    by_word(add, del).into_iter().map(|(word, set, clear)| WordEffect { word, clear, set }).collect()
}

/// The tests that every list in `all` contains (bitwise, per word).
pub(super) fn intersect(all: &[Vec<WordTest>]) -> Vec<WordTest> {
    let Some((first, rest)) = all.split_first() else { return Vec::new() };
    let mut out = first.clone();
    for t in rest {
        for c in &mut out {
            match t.iter().find(|x| x.word == c.word) {
                Some(x) => {
                    c.set &= x.set;
                    c.clear &= x.clear;
                }
                None => {
                    c.set = 0;
                    c.clear = 0;
                }
            }
        }
    }
    out.retain(|c| c.set | c.clear != 0);
    out
}

pub(super) fn subtract(t: &[WordTest], common: &[WordTest]) -> Vec<WordTest> {
    let mut out: Vec<WordTest> = t
        .iter()
        .map(|x| match common.iter().find(|c| c.word == x.word) {
            Some(c) => WordTest { word: x.word, set: x.set & !c.set, clear: x.clear & !c.clear },
            None => *x,
        })
        .collect();
    out.retain(|c| c.set | c.clear != 0);
    out
}
