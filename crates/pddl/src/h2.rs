//! h² mutexes (Haslum & Geffner 2000) of a ground task, shared by the search's dead-end
//! operators (`search::prune`) and the equivalence invariants (`equiv`).
//!
//! h² over-approximates the pairs of facts that hold together in some reachable state; a pair
//! it never reaches is a mutex. The over-approximation must stay one, so the task is relaxed
//! wherever it could otherwise under-approximate: negative preconditions and residual formulas
//! are ignored (more actions apply), every conditional add is a possible add (its condition
//! ignored), and only unconditional deletes that are no possible add remove a fact (a
//! conditional delete may not fire). Induction on a path: if every pair of a reachable state is
//! reached, and an action applies there, its preconditions hold together with every fact of the
//! state; each pair of the successor is two possible adds, a possible add and a fact the action
//! does not delete for sure, or a pair of the state.
//!
//! The fixpoint counts its work against a [`Work`] budget; past it there is no h² (callers
//! then assume nothing). Deterministic: the work is counted, never timed.

use crate::task::{FactId, Task};

/// Work left, in machine words touched (roughly).
pub(crate) struct Work {
    left: u64,
}

impl Work {
    pub fn new(units: u64) -> Work {
        Work { left: units }
    }

    /// Spends `n`; false once the budget is gone (and from then on).
    pub fn spend(&mut self, n: usize) -> bool {
        let n = n as u64;
        if n > self.left {
            self.left = 0;
            return false;
        }
        self.left -= n;
        true
    }

    /// [`spend`](Self::spend) for `?`: `None` once the budget is gone.
    pub fn take(&mut self, n: usize) -> Option<()> {
        self.spend(n).then_some(())
    }
}

/// One operator, as the relaxation reads it.
pub(crate) struct RelaxedOp {
    pub pre: Vec<FactId>,
    /// Unconditional and conditional adds.
    pub adds: Vec<FactId>,
    /// Unconditional adds only.
    pub sure_adds: Vec<FactId>,
    /// Unconditional deletes that are not also possible adds.
    pub sure_dels: Vec<FactId>,
    /// Unconditional and conditional deletes.
    pub dels: Vec<FactId>,
}

pub(crate) fn sorted(mut v: Vec<FactId>) -> Vec<FactId> {
    v.sort_unstable();
    v.dedup();
    v
}

/// The operators of `task` as h² reads them.
pub(crate) fn relaxed(task: &Task) -> Vec<RelaxedOp> {
    task.ops
        .iter()
        .map(|o| {
            let adds = sorted(o.add.iter().chain(o.cond.iter().flat_map(|c| c.add.iter())).copied().collect());
            let dels = sorted(o.del.iter().chain(o.cond.iter().flat_map(|c| c.del.iter())).copied().collect());
            let sure_dels = sorted(o.del.iter().copied().filter(|f| adds.binary_search(f).is_err()).collect());
            RelaxedOp { pre: sorted(o.pre.pos.clone()), adds, sure_adds: sorted(o.add.clone()), sure_dels, dels }
        })
        .collect()
}

#[inline]
pub(crate) fn get(row: &[u64], q: usize) -> bool {
    (row[q >> 6] >> (q & 63)) & 1 == 1
}

#[inline]
pub(crate) fn set(row: &mut [u64], q: usize) {
    row[q >> 6] |= 1 << (q & 63);
}

/// The set bits of `row`, in order.
pub(crate) fn ones(row: &[u64]) -> impl Iterator<Item = usize> + '_ {
    bits(row, 0)
}

/// The clear bits of `row`, in order (past the last fact too: the caller bounds them).
pub(crate) fn zeros(row: &[u64]) -> impl Iterator<Item = usize> + '_ {
    bits(row, !0)
}

fn bits(row: &[u64], flip: u64) -> impl Iterator<Item = usize> + '_ {
    row.iter().enumerate().flat_map(move |(w, &bits)| {
        let mut b = bits ^ flip;
        std::iter::from_fn(move || {
            if b == 0 {
                return None;
            }
            let t = b.trailing_zeros() as usize;
            b &= b - 1;
            Some(w * 64 + t)
        })
    })
}

/// h² of a task: row `p` holds the facts that may hold together with `p` (`p` itself when `p`
/// may hold).
pub(crate) struct H2 {
    pub n: usize,
    pub words: usize,
    pairs: Vec<u64>,
    /// The diagonal: the facts that may hold at all.
    pub diag: Vec<u64>,
}

impl H2 {
    pub fn row(&self, p: usize) -> &[u64] {
        &self.pairs[p * self.words..(p + 1) * self.words]
    }

    /// `p` and `q` may hold together.
    pub fn pair(&self, p: FactId, q: FactId) -> bool {
        let (p, q) = (p as usize, q as usize);
        p < self.n && q < self.n && get(self.row(p), q)
    }

    /// Into `out`: the facts that may hold together with all of `facts`; false when `facts`
    /// may not hold together themselves (an action with these preconditions never applies, as
    /// far as h² knows).
    pub fn compatible(&self, facts: &[FactId], out: &mut [u64]) -> bool {
        out.copy_from_slice(&self.diag);
        for &p in facts {
            for (o, r) in out.iter_mut().zip(self.row(p as usize)) {
                *o &= r;
            }
        }
        facts.iter().all(|&p| get(out, p as usize))
    }

    /// The fixpoint over `ops` (from [`relaxed`]); `None` past the budget.
    pub fn compute(task: &Task, ops: &[RelaxedOp], work: &mut Work) -> Option<H2> {
        let n = task.fact_names.len();
        let words = n.div_ceil(64).max(1);
        work.take(n.checked_mul(words)?)?;
        let mut h = H2 { n, words, pairs: vec![0; n * words], diag: vec![0; words] };
        for &p in &task.init {
            set(&mut h.diag, p as usize);
            for &q in &task.init {
                set(&mut h.pairs[p as usize * words..(p as usize + 1) * words], q as usize);
            }
        }
        // Per operator, how many facts were compatible with its preconditions when it was last
        // applied: the set only grows, so the same count is the same set, nothing new.
        let mut last = vec![usize::MAX; ops.len()];
        let mut compat = vec![0u64; words];
        let mut after = Vec::new();
        loop {
            let mut changed = false;
            for (i, o) in ops.iter().enumerate() {
                work.take(words * (o.pre.len() + 1))?;
                if o.adds.is_empty() || !h.compatible(&o.pre, &mut compat) {
                    continue;
                }
                let count: usize = compat.iter().map(|w| w.count_ones() as usize).sum();
                if last[i] == count {
                    continue;
                }
                last[i] = count;
                // Beside an add, after the operator: what was compatible with its
                // preconditions and is not surely deleted, and its adds.
                for &d in &o.sure_dels {
                    compat[d as usize >> 6] &= !(1 << (d & 63));
                }
                for &a in &o.adds {
                    set(&mut compat, a as usize);
                }
                after.clear();
                after.extend(ones(&compat));
                work.take(o.adds.len() * (words + after.len()))?;
                for &a in &o.adds {
                    let a = a as usize;
                    for (slot, &c) in h.pairs[a * words..(a + 1) * words].iter_mut().zip(&compat) {
                        if *slot | c != *slot {
                            *slot |= c;
                            changed = true;
                        }
                    }
                    for &q in &after {
                        let slot = &mut h.pairs[q * words + (a >> 6)];
                        if (*slot >> (a & 63)) & 1 == 0 {
                            *slot |= 1 << (a & 63);
                            changed = true;
                        }
                    }
                    set(&mut h.diag, a);
                }
            }
            if !changed {
                return Some(h);
            }
        }
    }
}
