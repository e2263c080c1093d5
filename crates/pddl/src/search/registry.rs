//! Hash-consed state storage: every state's packed words live once in one arena; an
//! open-addressing table of state ids (hash-compared first) finds duplicates without
//! allocating per state.

use crate::ground::fx::hash_words;

pub type StateId = u32;

pub struct StateRegistry {
    words: usize,
    arena: Vec<u64>,
    hashes: Vec<u64>,
    /// Slots hold `id + 1`; 0 is empty.
    table: Vec<u32>,
    mask: usize,
}

impl StateRegistry {
    pub fn new(words: usize) -> StateRegistry {
        StateRegistry { words, arena: Vec::new(), hashes: Vec::new(), table: vec![0; 1024], mask: 1023 }
    }

    pub fn len(&self) -> usize {
        self.hashes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.hashes.is_empty()
    }

    #[inline]
    pub fn get(&self, id: StateId) -> &[u64] {
        let a = id as usize * self.words;
        &self.arena[a..a + self.words]
    }

    /// The id of `s`, and whether it was new.
    pub fn insert(&mut self, s: &[u64]) -> (StateId, bool) {
        let h = hash_words(s);
        let mut i = h as usize & self.mask;
        loop {
            let slot = self.table[i];
            if slot == 0 {
                break;
            }
            let id = slot - 1;
            if self.hashes[id as usize] == h && self.get(id) == s {
                return (id, false);
            }
            i = (i + 1) & self.mask;
        }
        let id = self.hashes.len() as StateId;
        self.arena.extend_from_slice(s);
        self.hashes.push(h);
        self.table[i] = id + 1;
        if self.hashes.len() * 2 > self.table.len() {
            self.grow();
        }
        (id, true)
    }

    fn grow(&mut self) {
        let n = self.table.len() * 2;
        self.table = vec![0; n];
        self.mask = n - 1;
        for (id, &h) in self.hashes.iter().enumerate() {
            let mut i = h as usize & self.mask;
            while self.table[i] != 0 {
                i = (i + 1) & self.mask;
            }
            self.table[i] = id as u32 + 1;
        }
    }

    /// Bytes held, for the memory statistics.
    pub fn bytes(&self) -> usize {
        self.arena.capacity() * 8 + self.hashes.capacity() * 8 + self.table.capacity() * 4
    }
}
