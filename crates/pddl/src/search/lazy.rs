//! Lazy greedy best-first search: successors are queued with their parent's h and evaluated
//! only when popped, which saves most evaluations on large branching factors. Successors by
//! helpful actions also enter the preferred queue (boosted alternation, like LAMA's first
//! iteration); with FF, a third queue keyed by the parent's goal count (ties by FF) alternates
//! in, as LAMA alternates FF with its landmark count.

use super::open::Alternation;
use super::succ::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchParams, SearchStats, Space};
use crate::heuristic::{CostMode, Heuristic, HeuristicKind, INF};
use crate::task::{OpId, Task};

pub fn run(task: &Task, p: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let use_pref = p.preferred && p.heuristic == HeuristicKind::Ff;
    // A third queue ordered by goal count: a cheap second opinion that walks FF's plateaus
    // differently (it solves visitall instances FF alone gets lost on, and costs nothing
    // elsewhere on the corpus). Only with FF, as FF's partner.
    let use_gc = p.heuristic == HeuristicKind::Ff;
    let mut h = Heuristic::new(task, p.heuristic, CostMode::Unit);
    let succ = SuccessorGenerator::new(task);
    let mut sp = Space::new(task);
    let mut st = SearchStats::default();
    // Queue entries are runs of a state's successors (all with the parent's key) in `runs`:
    // one entry per expanded state and 4 bytes per successor, where one entry per successor
    // took 2 GB on a satellite task whose states have ~5000 applicable operators.
    let mut open: Alternation<Run> = Alternation::new();
    let mut runs: Vec<OpId> = Vec::new();

    let s0 = task.init_state();
    sp.insert(&s0, u32::MAX, u32::MAX, 0);
    let mut cur = s0.clone();
    let mut next = s0.clone();
    let mut ops = Vec::new();
    let mut pref = Vec::new();
    let mut best_h = INF;
    let mut pending = Some(0u32);
    let mut iter = 0u64;
    loop {
        // Evaluate and expand the state just reached (the initial one first).
        if let Some(id) = pending.take() {
            cur.copy_from_slice(sp.reg.get(id));
            if task.is_goal(&cur) {
                st.states = sp.reg.len() as u64;
                return (SearchOutcome::Plan(sp.plan(id), sp.g[id as usize]), st);
            }
            pref.clear();
            let hv = h.eval(task, &cur, if use_pref { Some(&mut pref) } else { None });
            st.evaluated += 1;
            if st.initial_h.is_none() {
                st.initial_h = Some(hv);
            }
            let g = sp.g[id as usize];
            if hv == INF || p.bound.is_some_and(|b| g.saturating_add(hv) >= b) {
                st.dead_ends += u64::from(hv == INF);
            } else {
                st.expanded += 1;
                if hv < best_h {
                    best_h = hv;
                    if use_pref {
                        open.boost();
                    }
                }
                succ.applicable(task, &cur, &mut ops);
                let gc = if use_gc {
                    (task.goal.pos.iter().filter(|&&f| !crate::task::bit(&cur, f)).count()
                        + task.goal.neg.iter().filter(|&&f| crate::task::bit(&cur, f)).count())
                        as u64
                } else {
                    0
                };
                if !ops.is_empty() {
                    let all = Run::push(&mut runs, id, ops.iter().copied());
                    if use_gc {
                        open.queues[2].push(gc, hv, all);
                    }
                    open.queues[0].push(hv, 0, all);
                    if use_pref {
                        let p = Run::push(&mut runs, id, ops.iter().copied().filter(|o| pref.binary_search(o).is_ok()));
                        if p.from < p.to {
                            open.queues[1].push(hv, 0, p);
                        }
                    }
                }
            }
        }
        iter += 1;
        if let Some(out) = sp.limit_reached(limits, &mut st, iter & 63 == 0, || open.bytes() + runs.capacity() * 4) {
            return (out, st);
        }
        let Some((parent, o)) = open.pop_step(|r| r.step(&runs)) else { break };
        cur.copy_from_slice(sp.reg.get(parent));
        succ.apply(task, o, &cur, &mut next);
        st.generated += 1;
        let ng = sp.g[parent as usize].saturating_add(task.ops[o as usize].cost);
        let (t, new) = sp.insert(&next, parent, o, ng);
        if new {
            pending = Some(t);
        }
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}

/// The successors of `parent` still to generate: `runs[from..to]` (both lazy searches).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct Run {
    pub(super) parent: u32,
    pub(super) from: u32,
    pub(super) to: u32,
}

impl Run {
    pub(super) fn push(runs: &mut Vec<OpId>, parent: u32, ops: impl Iterator<Item = OpId>) -> Run {
        let from = runs.len() as u32;
        runs.extend(ops);
        Run { parent, from, to: runs.len() as u32 }
    }

    /// The next successor, and whether the run is used up.
    pub(super) fn step(&mut self, runs: &[OpId]) -> ((u32, OpId), bool) {
        let o = runs[self.from as usize];
        self.from += 1;
        ((self.parent, o), self.from == self.to)
    }
}
