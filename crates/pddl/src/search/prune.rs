//! Operators that lead only to dead ends, found before the search and left out of it.
//!
//! **The rule.** Let `M` be a set of mutex pairs: pairs of facts that hold together in no
//! reachable state (here h², Haslum & Geffner 2000). Take a ground operator `o` without
//! conditional effects, applied in a reachable state `s`. Every fact of the successor `s'` is
//! an add of `o`, or a fact of `s` that `o` does not delete (adds win over deletes). A fact `f`
//! of `s` is mutex with none of `o`'s positive preconditions (they hold in `s` too), and a
//! fact of `s'` is mutex with none of `o`'s adds (`s'` is reachable). So `s'` lies within
//!
//! > `U(o)` = `add(o)` ∪ { `f` ∉ `del(o)` : `f` may hold, `f` mutex with no positive
//! > precondition and no add of `o` }.
//!
//! If the goal's positive facts are not all reachable from `U(o)` in the delete relaxation
//! (every operator and conditional effect, negative conditions and residual formulas ignored:
//! more applies, so the relaxation only over-approximates, and reachability is monotone in the
//! start set), no state reachable from `s'` is a goal state: every successor by `o` is a dead
//! end, so no plan uses `o`, and a search without `o` finds every plan it would find with it
//! (and an exhausted search still proves that none exists). An operator that h² says never
//! applies (two of its preconditions mutex) is left out too, by the same soundness of h².
//!
//! Example: the corpus's hanoi declares `(smaller d d)`, so `(move d x d)` applies: it puts
//! disk `d` onto itself and deletes `(clear d)`, which only a move of the disk on `d` could
//! restore, and h² knows that no disk is on `d` while `(clear d)` holds. `U(o)` has neither
//! `(clear d)` nor any `(on e d)`, so `d` never moves again: half of hanoi's successors.
//!
//! **h²** over-approximates the pairs of facts that hold together in some reachable state, with
//! the task relaxed wherever it could under-approximate: negative preconditions and residual
//! formulas ignored, every conditional add a possible add, only unconditional deletes that are
//! no possible add remove a fact. (The same construction as `equiv`'s invariants, which that
//! module keeps private.) Tasks with axioms are left alone: derived facts change outside any
//! operator's effects, so `U(o)` would not bound them.
//!
//! **Cost.** One h² fixpoint, then a relaxed exploration per operator that passes a cheap
//! filter (some fact it surely deletes has no achiever whose conditions all lie in `U(o)`;
//! a reversible operator fails it at once). Both count their work against [`WORK`]: past it
//! h² gives up (nothing is pruned), and the checks stop (what they proved stays proved).
//! Deterministic: the work is counted, never timed.

use crate::task::{FactId, OpId, Task};

/// Work units (machine words and list entries touched, roughly) that the analysis may spend:
/// chosen to stay a few milliseconds on the 2-core project machine, below the first stage of
/// the default portfolio on any task that reaches it (not tuned on the corpus's outcomes).
pub const WORK: u64 = 40_000_000;

/// One operator as h² and the checks read it.
struct RelOp {
    pre: Vec<FactId>,
    /// Unconditional and conditional adds.
    adds: Vec<FactId>,
    /// Unconditional deletes that are no possible add.
    sure_dels: Vec<FactId>,
}

fn sorted(mut v: Vec<FactId>) -> Vec<FactId> {
    v.sort_unstable();
    v.dedup();
    v
}

fn relaxed(task: &Task) -> Vec<RelOp> {
    task.ops
        .iter()
        .map(|o| {
            let adds = sorted(o.add.iter().chain(o.cond.iter().flat_map(|c| c.add.iter())).copied().collect());
            let sure_dels = sorted(o.del.iter().copied().filter(|f| adds.binary_search(f).is_err()).collect());
            RelOp { pre: sorted(o.pre.pos.clone()), adds, sure_dels }
        })
        .collect()
}

#[inline]
fn get(row: &[u64], q: usize) -> bool {
    (row[q >> 6] >> (q & 63)) & 1 == 1
}

#[inline]
fn set(row: &mut [u64], q: usize) {
    row[q >> 6] |= 1 << (q & 63);
}

/// h²: row `p` holds the facts that may hold together with `p`.
struct H2 {
    words: usize,
    pairs: Vec<u64>,
    /// The facts that may hold at all.
    diag: Vec<u64>,
}

impl H2 {
    fn row(&self, p: FactId) -> &[u64] {
        &self.pairs[p as usize * self.words..(p as usize + 1) * self.words]
    }

    /// Into `out`: the facts that may hold together with all of `facts`; false when `facts`
    /// may not hold together themselves.
    fn compatible(&self, facts: &[FactId], out: &mut [u64]) -> bool {
        out.copy_from_slice(&self.diag);
        for &p in facts {
            for (o, r) in out.iter_mut().zip(self.row(p)) {
                *o &= r;
            }
        }
        facts.iter().all(|&p| get(out, p as usize))
    }

    fn compute(task: &Task, ops: &[RelOp], work: &mut Work) -> Option<H2> {
        let n = task.fact_names.len();
        let words = n.div_ceil(64).max(1);
        work.spend(n.checked_mul(words)?)?;
        let mut h = H2 { words, pairs: vec![0; n * words], diag: vec![0; words] };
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
                work.spend(words * (o.pre.len() + 1))?;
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
                for (w, &bits) in compat.iter().enumerate() {
                    let mut b = bits;
                    while b != 0 {
                        after.push(w * 64 + b.trailing_zeros() as usize);
                        b &= b - 1;
                    }
                }
                work.spend(o.adds.len() * (words + after.len()))?;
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

struct Work(u64);

impl Work {
    /// `None` once the budget is gone.
    fn spend(&mut self, n: usize) -> Option<()> {
        self.0 = self.0.checked_sub(n as u64)?;
        Some(())
    }
}

/// The relaxed rules for reachability: an operator's unconditional part, and each conditional
/// effect with the operator's precondition, positive facts only.
struct Rules {
    pre: Vec<Vec<FactId>>,
    add: Vec<Vec<FactId>>,
    /// Per fact: the rules with it as a condition, and the rules adding it.
    of: Vec<Vec<u32>>,
    adders: Vec<Vec<u32>>,
}

impl Rules {
    fn new(task: &Task) -> Rules {
        let n = task.fact_names.len();
        let mut r = Rules { pre: Vec::new(), add: Vec::new(), of: vec![Vec::new(); n], adders: vec![Vec::new(); n] };
        for o in &task.ops {
            let pre = sorted(o.pre.pos.clone());
            r.push(pre.clone(), sorted(o.add.clone()));
            for c in &o.cond {
                r.push(sorted(pre.iter().chain(&c.cond.pos).copied().collect()), sorted(c.add.clone()));
            }
        }
        r
    }

    fn push(&mut self, pre: Vec<FactId>, add: Vec<FactId>) {
        let i = self.pre.len() as u32;
        pre.iter().for_each(|&f| self.of[f as usize].push(i));
        add.iter().for_each(|&f| self.adders[f as usize].push(i));
        self.pre.push(pre);
        self.add.push(add);
    }

    /// Whether every fact of `goal` is relaxed-reachable from the facts of `start` (a bit set).
    fn reaches(&self, start: &[u64], goal: &[FactId], work: &mut Work, scratch: &mut Scratch) -> Option<bool> {
        let n = self.of.len();
        work.spend(self.pre.len() + n)?;
        let Scratch { reached, unsat, stack } = scratch;
        reached.clear();
        reached.resize(n, false);
        unsat.clear();
        unsat.extend(self.pre.iter().map(|p| p.len() as u32));
        stack.clear();
        for (f, r) in reached.iter_mut().enumerate() {
            if get(start, f) {
                *r = true;
                stack.push(f as FactId);
            }
        }
        for i in 0..self.pre.len() {
            if self.pre[i].is_empty() {
                for &a in &self.add[i] {
                    if !reached[a as usize] {
                        reached[a as usize] = true;
                        stack.push(a);
                    }
                }
            }
        }
        let mut goals_left = goal.iter().filter(|&&g| !reached[g as usize]).count();
        while let Some(f) = stack.pop() {
            if goals_left == 0 {
                return Some(true);
            }
            work.spend(self.of[f as usize].len())?;
            for &i in &self.of[f as usize] {
                let i = i as usize;
                unsat[i] -= 1;
                if unsat[i] == 0 {
                    for &a in &self.add[i] {
                        if !reached[a as usize] {
                            reached[a as usize] = true;
                            stack.push(a);
                            goals_left -= usize::from(goal.binary_search(&a).is_ok());
                        }
                    }
                }
            }
        }
        Some(goals_left == 0)
    }
}

#[derive(Default)]
struct Scratch {
    reached: Vec<bool>,
    unsat: Vec<u32>,
    stack: Vec<FactId>,
}

/// The operators of `task` that the rule of the module doc proves useless, sorted; empty for
/// a task with axioms, or when h² does not fit in [`WORK`].
pub fn dead_end_ops(task: &Task) -> Vec<OpId> {
    if !task.axioms.list.is_empty() {
        return Vec::new();
    }
    let mut work = Work(WORK);
    let ops = relaxed(task);
    let Some(h2) = H2::compute(task, &ops, &mut work) else { return Vec::new() };
    let rules = Rules::new(task);
    let goal = sorted(task.goal.pos.clone());
    let words = h2.words;
    let (mut u, mut scratch, mut out) = (vec![0u64; words], Scratch::default(), Vec::new());
    for (i, (o, r)) in task.ops.iter().zip(&ops).enumerate() {
        if work.spend(words * (r.pre.len() + r.adds.len() + 1)).is_none() {
            break;
        }
        if !h2.compatible(&r.pre, &mut u) {
            // Never applicable in a reachable state, as far as h² knows.
            out.push(i as OpId);
            continue;
        }
        if !o.cond.is_empty() || r.sure_dels.is_empty() {
            continue;
        }
        // U(o): compatible with the preconditions and the adds, not deleted; and the adds.
        for &a in &r.adds {
            for (x, y) in u.iter_mut().zip(h2.row(a)) {
                *x &= y;
            }
        }
        for &d in &r.sure_dels {
            u[d as usize >> 6] &= !(1 << (d & 63));
        }
        for &a in &r.adds {
            set(&mut u, a as usize);
        }
        // The filter: a surely deleted fact that no rule can add from within U(o).
        if work.spend(r.sure_dels.iter().map(|&d| rules.adders[d as usize].len()).sum()).is_none() {
            break;
        }
        let stuck = r.sure_dels.iter().any(|&d| {
            rules.adders[d as usize].iter().all(|&k| rules.pre[k as usize].iter().any(|&p| !get(&u, p as usize)))
        });
        if !stuck {
            continue;
        }
        match rules.reaches(&u, &goal, &mut work, &mut scratch) {
            Some(true) => {}
            Some(false) => out.push(i as OpId),
            None => break,
        }
    }
    out
}
