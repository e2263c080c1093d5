//! Open lists: binary heaps with deterministic FIFO tie-breaking (an insertion counter), and
//! FD's boosted alternation between the regular and the preferred-operator queue.

use std::cmp::Reverse;
use std::collections::binary_heap::PeekMut;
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
    /// One step of the least item: `step` advances it in place and says whether it is used up
    /// (then it leaves the heap). An item that stands for a run of entries pushed at once with
    /// one key (a lazy search's successors of one state) is served in exactly the order those
    /// entries would be, at the memory of one.
    pub fn pop_step<R>(&mut self, step: impl FnOnce(&mut T) -> (R, bool)) -> Option<R> {
        let mut top = self.heap.peek_mut()?;
        let (r, done) = step(&mut top.0 .3);
        if done {
            PeekMut::pop(top);
        }
        Some(r)
    }
    pub fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }
    pub fn bytes(&self) -> usize {
        self.heap.capacity() * std::mem::size_of::<Reverse<(u64, u64, u64, T)>>()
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

    pub fn bytes(&self) -> usize {
        self.queues.iter().map(Heap::bytes).sum()
    }

    pub fn boost(&mut self) {
        self.priority[1] -= BOOST;
    }

    pub fn pop(&mut self) -> Option<T> {
        let best = self.next()?;
        self.queues[best].pop()
    }

    /// [`Heap::pop_step`] on the queue whose turn it is.
    pub fn pop_step<R>(&mut self, step: impl FnOnce(&mut T) -> (R, bool)) -> Option<R> {
        let best = self.next()?;
        self.queues[best].pop_step(step)
    }

    fn next(&mut self) -> Option<usize> {
        let best = (0..3).filter(|&i| !self.queues[i].is_empty()).min_by_key(|&i| (self.priority[i], i))?;
        self.priority[best] += 1;
        Some(best)
    }
}

impl<T: Ord> Default for Alternation<T> {
    fn default() -> Self {
        Self::new()
    }
}
