//! A fast non-cryptographic hasher (the rustc "Fx" multiply-rotate hash): hashing of ground
//! atoms and packed states dominates grounding and search, and SipHash costs several times more.

use std::hash::{BuildHasherDefault, Hasher};

#[derive(Default, Clone, Copy)]
pub struct FxHasher {
    hash: u64,
}

const SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FxHasher {
    #[inline]
    fn add(&mut self, w: u64) {
        self.hash = (self.hash.rotate_left(5) ^ w).wrapping_mul(SEED);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for c in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..c.len()].copy_from_slice(c);
            self.add(u64::from_le_bytes(b));
        }
    }
    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64)
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64)
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i)
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64)
    }
    /// Mixed before use: hash tables index by the low bits, and the multiply leaves those
    /// depending on the low bits of the input only. Atoms `[pred, x, y]` hashed as words
    /// `pred | x << 32`, `y` then collide for every `x` (3000-block blocksworld spent 20 s
    /// probing), unless the high bits are folded down.
    #[inline]
    fn finish(&self) -> u64 {
        avalanche(self.hash)
    }
}

pub type FxBuild = BuildHasherDefault<FxHasher>;
pub type FxHashMap<K, V> = std::collections::HashMap<K, V, FxBuild>;
pub type FxHashSet<K> = std::collections::HashSet<K, FxBuild>;

/// Hash of a word slice, for the state registry.
#[inline]
pub fn hash_words(ws: &[u64]) -> u64 {
    let mut h = FxHasher::default();
    for &w in ws {
        h.add(w);
    }
    avalanche(h.hash)
}

/// Final mixing so that the low bits used for table indexing depend on every input bit.
#[inline]
fn avalanche(x: u64) -> u64 {
    (x ^ (x >> 29)).wrapping_mul(0xbf58_476d_1ce4_e5b9) ^ (x >> 32)
}
