//! Open lists: binary heaps with deterministic FIFO tie-breaking (an insertion counter), and
//! FD's boosted alternation between the regular and the preferred-operator queue.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Min-heap on (key, tie, insertion order).
pub struct Heap<T: Ord> {
    heap: BinaryHeap<Reverse<(u64, u64, u64, T)>>,
    seq: u64,
}

impl<T: Ord> Heap<T> {
    pub fn new() -> Self {
        Heap { heap: BinaryHeap::new(), seq: 0 }
    }
    pub fn push(&mut self, key: u64, tie: u64, item: T) {
        self.seq += 1;
        self.heap.push(Reverse((key, tie, self.seq, item)));
    }
    pub fn pop(&mut self) -> Option<T> {
        self.heap.pop().map(|Reverse((_, _, _, t))| t)
    }
    pub fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }
}

impl<T: Ord> Default for Heap<T> {
    fn default() -> Self {
        Self::new()
    }
}

/// Regular queue (0), preferred queue (1) and an optional second-opinion queue (2); the
/// non-empty one with the lowest priority counter is served, each pop costs 1, and progress (a
/// new best h) boosts the preferred queue by 1000.
pub struct Alternation<T: Ord> {
    pub queues: [Heap<T>; 3],
    priority: [i64; 3],
}

pub const BOOST: i64 = 1000;

impl<T: Ord> Alternation<T> {
    pub fn new() -> Self {
        Alternation { queues: [Heap::new(), Heap::new(), Heap::new()], priority: [0, 0, 0] }
    }

    pub fn boost(&mut self) {
        self.priority[1] -= BOOST;
    }

    pub fn pop(&mut self) -> Option<T> {
        let best = (0..3).filter(|&i| !self.queues[i].is_empty()).min_by_key(|&i| (self.priority[i], i))?;
        self.priority[best] += 1;
        self.queues[best].pop()
    }
}

impl<T: Ord> Default for Alternation<T> {
    fn default() -> Self {
        Self::new()
    }
}
