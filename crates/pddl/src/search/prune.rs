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
//! no possible add remove a fact (`crate::h2`, shared with `equiv`'s invariants). Tasks with axioms are left alone: derived facts change outside any
//! operator's effects, so `U(o)` would not bound them.
//!
//! **Cost.** One h² fixpoint, then a relaxed exploration per operator that passes a cheap
//! filter (some fact it surely deletes has no achiever whose conditions all lie in `U(o)`;
//! a reversible operator fails it at once). Both count their work against [`WORK`]: past it
//! h² gives up (nothing is pruned), and the checks stop (what they proved stays proved).
//! Deterministic: the work is counted, never timed.

use crate::h2::{get, relaxed, set, sorted, Work, H2};
use crate::task::{FactId, OpId, Task};

/// Work units (machine words and list entries touched, roughly) that the analysis may spend:
/// chosen to stay a few milliseconds on the 2-core project machine, below the first stage of
/// the default portfolio on any task that reaches it (not tuned on the corpus's outcomes).
pub const WORK: u64 = 40_000_000;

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
        work.take(self.pre.len() + n)?;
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
            work.take(self.of[f as usize].len())?;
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
    let mut work = Work::new(WORK);
    let ops = relaxed(task);
    let Some(h2) = H2::compute(task, &ops, &mut work) else { return Vec::new() };
    let rules = Rules::new(task);
    let goal = sorted(task.goal.pos.clone());
    let words = h2.words;
    let (mut u, mut scratch, mut out) = (vec![0u64; words], Scratch::default(), Vec::new());
    for (i, (o, r)) in task.ops.iter().zip(&ops).enumerate() {
        if !work.spend(words * (r.pre.len() + r.adds.len() + 1)) {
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
            for (x, y) in u.iter_mut().zip(h2.row(a as usize)) {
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
        if !work.spend(r.sure_dels.iter().map(|&d| rules.adders[d as usize].len()).sum()) {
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
