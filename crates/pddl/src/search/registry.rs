//! Hash-consed state storage: every state's packed words live once in one arena; an
//! open-addressing table of state ids (hash-compared first) finds duplicates without
//! allocating per state.

use crate::ground::fx::hash_words;

pub type StateId = u32;

/// The most states [`StateRegistry::with_capacity`] sizes for: 2 MiB of table (the
/// breadth-first pre-pass's budget, 100k states, fits under it).
pub const PRESIZE_MAX: usize = 1 << 17;

pub struct StateRegistry {
    words: usize,
    arena: Vec<u64>,
    len: usize,
    /// Slots hold the hash's high half above `id + 1`; 0 is empty. Probing compares the
    /// hash half in the slot itself, without a second memory access per probe. The table is
    /// `table[base..base + mask + 1]` (see [`zeroed_slots`]).
    table: Vec<u64>,
    base: usize,
    mask: usize,
}

/// Bytes of a transparent huge page (x86_64, aarch64 with 4 KiB pages).
#[cfg(target_os = "linux")]
const HUGE_PAGE: usize = 2 << 20;

/// A zeroed table of `slots` slots (a power of two), as `(vector, base)`: the table is
/// `vector[base..base + slots]`.
///
/// On Linux a table of 2 MiB or more starts on a 2 MiB boundary (the vector holds 2 MiB more,
/// never touched, so never backed by memory) and the kernel is asked to back it with
/// transparent huge pages. Slots are touched at random from the first state on, so a table of
/// 4 KiB pages takes a page fault per page early in the search: 512 for the pre-pass's
/// 2 MiB, which on the project's 2-core virtual machine cost 1.5-3 ms more than one huge page
/// does (a C loop touching such a table at random: 2.8-4.8 ms against 1.4-2.0 ms), against
/// 30-40 ms for a typical corpus task's whole run. Where the kernel has no huge pages to give,
/// the advice changes nothing.
fn zeroed_slots(slots: usize) -> (Vec<u64>, usize) {
    #[cfg(target_os = "linux")]
    if slots * 8 >= HUGE_PAGE {
        let v = vec![0u64; slots + HUGE_PAGE / 8];
        let addr = v.as_ptr() as usize;
        let base = (addr.next_multiple_of(HUGE_PAGE) - addr) / 8;
        // SAFETY: `base + slots` is within the vector's length, and advice on memory it owns
        // changes how the kernel backs the pages, never what they hold (zeros until written).
        unsafe { libc::madvise(v.as_ptr().add(base) as *mut libc::c_void, slots * 8, libc::MADV_HUGEPAGE) };
        return (v, base);
    }
    (vec![0; slots], 0)
}

#[inline]
fn slot(h: u64, id: StateId) -> u64 {
    (h & 0xffff_ffff_0000_0000) | (id as u64 + 1)
}

/// Whether a stored state equals `s`: for a width `W` known at compile time as arrays (the
/// comparison unrolls), else word by word (states are a few words, and a memcmp call costs
/// more).
#[inline(always)]
fn same<const W: usize>(stored: &[u64], s: &[u64]) -> bool {
    if W == 0 {
        stored.iter().zip(s).all(|(a, b)| a == b)
    } else {
        let stored: &[u64; W] = stored.try_into().expect("a stored state");
        let s: &[u64; W] = s.try_into().expect("a state of the registry's width");
        stored == s
    }
}

impl StateRegistry {
    pub fn new(words: usize) -> StateRegistry {
        StateRegistry { words, arena: Vec::new(), len: 0, table: vec![0; 1024], base: 0, mask: 1023 }
    }

    /// A registry sized for about `states` states from the start (a search that knows its
    /// state budget), so that it neither rehashes nor copies its arena on the way there.
    /// Capped at [`PRESIZE_MAX`] states: past it, growing costs little beside the search.
    pub fn with_capacity(words: usize, states: usize) -> StateRegistry {
        let states = states.min(PRESIZE_MAX);
        let slots = (states * 2 + 1).next_power_of_two().max(1024);
        let arena = Vec::with_capacity((states * words).min(PRESIZE_MAX * 8));
        let (table, base) = zeroed_slots(slots);
        StateRegistry { words, arena, len: 0, table, base, mask: slots - 1 }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    pub fn get(&self, id: StateId) -> &[u64] {
        let a = id as usize * self.words;
        &self.arena[a..a + self.words]
    }

    /// The id of `s`, and whether it was new.
    #[inline]
    pub fn insert(&mut self, s: &[u64]) -> (StateId, bool) {
        self.insert_hashed(s, hash_words(s))
    }

    /// Hints the cache that an insert of hash `h` comes soon. Probing a table larger than
    /// the cache is the search's main memory stall; a search that hashes a state's successors
    /// first and prefetches their slots waits for them all at once instead of one by one.
    #[inline]
    pub fn prefetch(&self, h: u64) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let p = self.table.as_ptr().wrapping_add(self.base + (h as usize & self.mask));
            // SAFETY: a prefetch is only a hint: it never faults, whatever the address, and
            // reads nothing the program sees. SSE is part of the x86_64 baseline.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p as *const i8) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = h;
    }

    /// [`insert`](Self::insert) with `h == hash_words(s)` already computed.
    #[inline]
    pub fn insert_hashed(&mut self, s: &[u64], h: u64) -> (StateId, bool) {
        self.probe::<0>(s, h)
    }

    /// [`insert_hashed`](Self::insert_hashed) for a registry of `W`-word states (`W` is
    /// [`words`](Self::new), at least 1), compiled per width and inlined into the caller's
    /// loop: the comparison and the copy unroll, and the call goes away. The same ids as
    /// `insert_hashed` (the same table, probed by the same loop).
    #[inline(always)]
    pub fn insert_hashed_w<const W: usize>(&mut self, s: &[u64], h: u64) -> (StateId, bool) {
        debug_assert!(W > 0);
        self.probe::<W>(s, h)
    }

    /// The one probe loop behind both inserts: `W` is the state width, or 0 for the
    /// registry's own ([`words`](Self::new)) read at run time. Only the comparison and the copy
    /// differ by `W`, and the compiler folds the test on it away.
    #[inline(always)]
    fn probe<const W: usize>(&mut self, s: &[u64], h: u64) -> (StateId, bool) {
        debug_assert!(W == 0 || self.words == W);
        debug_assert_eq!(h, hash_words(s));
        let w = if W == 0 { self.words } else { W };
        // Checked once here, so that the length is known in the loop.
        let s: &[u64] = if W == 0 { s } else { <&[u64; W]>::try_from(s).expect("a state of the registry's width") };
        let tag = h & 0xffff_ffff_0000_0000;
        let mut i = h as usize & self.mask;
        loop {
            let e = self.table[self.base + i];
            if e == 0 {
                break;
            }
            if e & 0xffff_ffff_0000_0000 == tag {
                let id = (e as u32).wrapping_sub(1);
                let a = id as usize * w;
                if same::<W>(&self.arena[a..a + w], s) {
                    return (id, false);
                }
            }
            i = (i + 1) & self.mask;
        }
        let id = self.len as StateId;
        if W == 0 {
            for &x in s {
                self.arena.push(x);
            }
        } else {
            self.arena.extend_from_slice(&s[..W]);
        }
        self.len += 1;
        self.table[self.base + i] = slot(h, id);
        if self.len * 2 > self.mask + 1 {
            self.grow();
        }
        (id, true)
    }

    fn grow(&mut self) {
        let n = (self.mask + 1) * 2;
        (self.table, self.base) = zeroed_slots(n);
        self.mask = n - 1;
        // Hashes are recomputed rather than stored: a few words each, and one array less to
        // keep in cache during the search.
        for id in 0..self.len {
            let h = hash_words(self.get(id as StateId));
            let mut i = h as usize & self.mask;
            while self.table[self.base + i] != 0 {
                i = (i + 1) & self.mask;
            }
            self.table[self.base + i] = slot(h, id as StateId);
        }
    }

    /// Bytes held, for the memory statistics.
    pub fn bytes(&self) -> usize {
        self.arena.capacity() * 8 + (self.mask + 1) * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// States of `w` words from `k`, with duplicates among them (k and k + 1000 collide).
    fn state(k: u64, w: usize) -> Vec<u64> {
        (0..w as u64).map(|i| (k % 1000).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ i).collect()
    }

    fn ids<const W: usize>(mut reg: StateRegistry, n: u64, inline: bool) -> Vec<(StateId, bool)> {
        (0..n)
            .map(|k| {
                let s = state(k * 7, W);
                let h = hash_words(&s);
                if inline {
                    reg.insert_hashed_w::<W>(&s, h)
                } else {
                    reg.insert_hashed(&s, h)
                }
            })
            .collect()
    }

    #[test]
    fn the_inlined_insert_hands_out_the_same_ids() {
        for presize in [0, 100_000] {
            let a = ids::<1>(StateRegistry::with_capacity(1, presize), 5000, false);
            let b = ids::<1>(StateRegistry::with_capacity(1, presize), 5000, true);
            assert_eq!(a, b);
            let a = ids::<3>(StateRegistry::with_capacity(3, presize), 5000, false);
            let b = ids::<3>(StateRegistry::with_capacity(3, presize), 5000, true);
            assert_eq!(a, b);
            assert_eq!(a.iter().filter(|x| x.1).count(), 1000);
        }
    }

    #[test]
    fn a_large_table_finds_every_state_after_growing() {
        // Presized at 2 MiB of slots (aligned for huge pages on Linux), grown to 4 and 8 MiB.
        let mut reg = StateRegistry::with_capacity(2, PRESIZE_MAX / 2);
        assert_eq!(reg.bytes(), reg.arena.capacity() * 8 + (2 << 20));
        #[cfg(target_os = "linux")]
        assert_eq!(reg.table[reg.base..].as_ptr() as usize % HUGE_PAGE, 0);
        let n = 400_000u64;
        for k in 0..n {
            assert_eq!(reg.insert(&[k, !k]), (k as StateId, true));
        }
        for k in (0..n).step_by(97) {
            assert_eq!(reg.insert(&[k, !k]), (k as StateId, false));
            assert_eq!(reg.get(k as StateId), &[k, !k]);
        }
        assert_eq!(reg.len(), n as usize);
        // The table's slots, not the untouched padding before an aligned table, count.
        assert!(reg.bytes() <= reg.arena.capacity() * 8 + 4 * n as usize * 8);
    }
}
