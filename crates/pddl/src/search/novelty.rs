//! Novelty tables for width-based search (Lipovetzky & Geffner): the novelty of a state within
//! a partition (states sharing a key, e.g. their goal count) is the size of the smallest set
//! of its atoms that no state of that partition seen before had all true: 1 for a new atom,
//! 2 for a new pair of atoms, [`BEYOND`] otherwise.
//!
//! Each partition has one bit per atom and, for width 2, one bit per unordered atom pair
//! (`q·(q−1)/2 + p` for atoms `p < q`), allocated when the partition first needs it. Pair
//! tables grow as atoms² / 16 bytes: past [`PAIR_BYTES_MAX`] in all, partitions made later get
//! none, and a state of one of them with no new atom counts as novelty 2 (not pruned): the
//! bound trades pruning, never completeness of what is kept.
//!
//! A state evaluated in its parent's partition can only be new through the atoms its parent
//! lacks (every tuple of the parent's atoms is in the table already), so only tuples with one
//! of those are looked at: the same answer for a fraction of the work.

use crate::ground::fx::FxHashMap;

/// The novelty of a state none of whose atom pairs is new (or past the width tracked).
pub const BEYOND: u8 = 3;

/// Bytes all pair tables of one [`Novelty`] may take.
pub const PAIR_BYTES_MAX: usize = 256 << 20;

pub struct Novelty {
    atoms: usize,
    words: usize,
    width: u8,
    index: FxHashMap<u64, u32>,
    /// `words` per partition.
    seen: Vec<u64>,
    pairs: Vec<Option<Box<[u64]>>>,
    pair_bytes: usize,
    pair_bytes_max: usize,
    facts: Vec<u32>,
    added: Vec<u32>,
}

#[inline]
fn pair_index(p: u32, q: u32) -> usize {
    debug_assert!(p < q);
    q as usize * (q as usize - 1) / 2 + p as usize
}

/// Sets bit `i`; whether it was clear.
#[inline]
fn test_set(bits: &mut [u64], i: usize) -> bool {
    let (w, m) = (i >> 6, 1u64 << (i & 63));
    let new = bits[w] & m == 0;
    bits[w] |= m;
    new
}

impl Novelty {
    /// Tables over the first `atoms` facts of a state, tracking novelty up to `width` (1 or 2).
    pub fn new(atoms: usize, width: u8) -> Novelty {
        Novelty::with_pair_bound(atoms, width, PAIR_BYTES_MAX)
    }

    /// [`new`](Self::new) with another bound on the pair tables' bytes.
    pub fn with_pair_bound(atoms: usize, width: u8, pair_bytes_max: usize) -> Novelty {
        Novelty {
            atoms,
            words: atoms.div_ceil(64).max(1),
            width: width.clamp(1, 2),
            index: FxHashMap::default(),
            seen: Vec::new(),
            pairs: Vec::new(),
            pair_bytes: 0,
            pair_bytes_max,
            facts: Vec::new(),
            added: Vec::new(),
        }
    }

    /// Partitions made so far.
    pub fn partitions(&self) -> usize {
        self.pairs.len()
    }

    /// Bytes held, for the memory limit.
    pub fn bytes(&self) -> usize {
        self.seen.capacity() * 8 + self.pair_bytes + self.index.capacity() * 16 + self.pairs.capacity() * 16
    }

    fn partition(&mut self, key: u64) -> usize {
        let next = self.pairs.len() as u32;
        let id = *self.index.entry(key).or_insert(next) as usize;
        if id == self.pairs.len() {
            self.seen.resize(self.seen.len() + self.words, 0);
            self.pairs.push(None);
        }
        id
    }

    /// The novelty of `s` in partition `key`, recording its atoms and pairs there. With
    /// `parent`, the state `s` was generated from, evaluated before in the same partition,
    /// only tuples with an atom the parent lacks are looked at.
    pub fn eval(&mut self, key: u64, s: &[u64], parent: Option<&[u64]>) -> u8 {
        let part = self.partition(key);
        let n = self.atoms;
        self.facts.clear();
        self.added.clear();
        for (w, &word) in s.iter().enumerate() {
            let mut x = word;
            let fresh = parent.map_or(word, |p| word & !p[w]);
            while x != 0 {
                let b = x.trailing_zeros();
                x &= x - 1;
                let f = (w * 64) as u32 + b;
                if f as usize >= n {
                    break;
                }
                self.facts.push(f);
                if fresh >> b & 1 == 1 {
                    self.added.push(f);
                }
            }
        }
        let mut w = BEYOND;
        let seen = &mut self.seen[part * self.words..(part + 1) * self.words];
        for &f in &self.added {
            if test_set(seen, f as usize) {
                w = 1;
            }
        }
        if self.width < 2 {
            return w;
        }
        if self.pairs[part].is_none() {
            let bits = n * n.saturating_sub(1) / 2;
            let bytes = bits.div_ceil(64) * 8;
            if self.pair_bytes + bytes <= self.pair_bytes_max {
                self.pairs[part] = Some(vec![0u64; bits.div_ceil(64).max(1)].into_boxed_slice());
                self.pair_bytes += bytes;
            } else {
                // Untracked: not provably beyond 2, so kept.
                return w.min(2);
            }
        }
        let table = self.pairs[part].as_deref_mut().expect("allocated above");
        if parent.is_none() {
            for (i, &q) in self.facts.iter().enumerate() {
                for &p in &self.facts[..i] {
                    if test_set(table, pair_index(p, q)) && w > 2 {
                        w = 2;
                    }
                }
            }
        } else {
            for &a in &self.added {
                for &f in &self.facts {
                    if f != a {
                        let i = if f < a { pair_index(f, a) } else { pair_index(a, f) };
                        if test_set(table, i) && w > 2 {
                            w = 2;
                        }
                    }
                }
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(facts: &[u32]) -> Vec<u64> {
        let mut s = vec![0u64; 2];
        for &f in facts {
            s[f as usize >> 6] |= 1 << (f & 63);
        }
        s
    }

    /// Novelties worked out by hand over atoms {0, 1, 2, 70}.
    #[test]
    fn novelty_by_hand() {
        let mut n = Novelty::new(80, 2);
        assert_eq!(n.eval(0, &state(&[0, 1]), None), 1, "everything is new at first");
        assert_eq!(n.eval(0, &state(&[0]), None), BEYOND, "0 and no pair: seen");
        assert_eq!(n.eval(0, &state(&[1, 70]), None), 1, "70 is new");
        assert_eq!(n.eval(0, &state(&[0, 70]), None), 2, "{{0, 70}} is a new pair");
        assert_eq!(n.eval(0, &state(&[0, 1, 70]), None), BEYOND, "its pairs all seen");
        assert_eq!(n.eval(7, &state(&[0]), None), 1, "another partition starts empty");
        // From a parent evaluated in the same partition: {0, 1} (the first state) → {0, 1, 2}.
        assert_eq!(n.eval(0, &state(&[0, 1, 2]), Some(&state(&[0, 1]))), 1, "2 is new");
        // {0, 1, 2} → {1, 2, 70}: {1, 2} came with the parent, {1, 70} with the third state.
        assert_eq!(n.eval(0, &state(&[1, 2, 70]), Some(&state(&[0, 1, 2]))), 2, "{{2, 70}} is new");
        assert_eq!(n.eval(7, &state(&[0]), None), BEYOND, "partition 7 saw 0 already");
    }

    /// The parent shortcut gives the full evaluation's answer.
    #[test]
    fn parent_shortcut_agrees() {
        let mut full = Novelty::new(128, 2);
        let mut fast = Novelty::new(128, 2);
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut prev = state(&[3, 5]);
        full.eval(1, &prev, None);
        fast.eval(1, &prev, None);
        for _ in 0..400 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            let mut s = prev.clone();
            s[(rng & 1) as usize] ^= 1 << (rng >> 8 & 63);
            s[((rng >> 1) & 1) as usize] ^= 1 << (rng >> 20 & 63);
            assert_eq!(full.eval(1, &s, None), fast.eval(1, &s, Some(&prev)));
            prev = s;
        }
    }

    #[test]
    fn past_the_pair_bound_nothing_is_pruned() {
        let mut n = Novelty::with_pair_bound(100, 2, 0);
        assert_eq!(n.eval(0, &state(&[1, 2]), None), 1);
        assert_eq!(n.eval(0, &state(&[1, 2]), None), 2);
    }
}
