//! LAMA's first iteration (Fast Downward's `lama-first`): lazy greedy best-first search with
//! two heuristics, FF and the [landmark count](crate::heuristic::landmarks), each with a
//! regular and a preferred-operator queue, served in alternation; a new best value of either
//! heuristic boosts both preferred queues by [`BOOST`] (1000). Preferred operators are FF's
//! helpful actions alone, in both preferred queues, as lama-first (its landmark heuristic is
//! `pref=false`): the landmark count's achievers of its next landmarks, added to them before,
//! widened the preferred queues and left blocks-typed p15 and satellite p16 past 10 s
//! (BENCHMARKS.md). Unit costs in both heuristics, as lama-first. Successors are queued with
//! their parent's values and evaluated when popped; ties go by insertion order, so runs are
//! deterministic.
//!
//! Every search node keeps its landmark acceptance set (a bit vector per registered state):
//! the parent's plus what is true in it; a state reached again by another path keeps the
//! intersection.

use super::lazy::Run;
use super::open::{Heap, BOOST};
use super::succ::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchParams, SearchStats, Space};
use crate::heuristic::landmarks::{LandmarkCount, Options};
use crate::heuristic::{CostMode, Heuristic, HeuristicKind, INF};
use crate::task::{OpId, Task};

/// The four queues: FF, FF preferred, landmarks, landmarks preferred.
const QUEUES: usize = 4;

struct Open {
    queues: [Heap<Run>; QUEUES],
    priority: [i64; QUEUES],
}

impl Open {
    fn next(&mut self) -> Option<usize> {
        let best = (0..QUEUES).filter(|&i| !self.queues[i].is_empty()).min_by_key(|&i| (self.priority[i], i))?;
        self.priority[best] += 1;
        Some(best)
    }

    fn boost(&mut self) {
        self.priority[1] -= BOOST;
        self.priority[3] -= BOOST;
    }

    fn bytes(&self) -> usize {
        self.queues.iter().map(Heap::bytes).sum()
    }
}

/// `--search lama`: RHW-style landmarks ([`Options::RHW`]: disjunctive landmarks, reasonable
/// orderings).
pub fn run(task: &Task, p: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    run_with(task, &SuccessorGenerator::new(task), p, limits, Options::RHW)
}

/// [`run`] with the successors of `succ` and the landmarks of `opts` (the default portfolio's
/// last stage passes [`Options::RHW`] too, measured against [`Options::SIMPLE`] there in
/// BENCHMARKS.md; the width stages of `bfws.rs` keep [`Options::SIMPLE`]).
pub fn run_with(
    task: &Task,
    succ: &SuccessorGenerator,
    p: &SearchParams,
    limits: &Limits,
    opts: Options,
) -> (SearchOutcome, SearchStats) {
    let mut ff = Heuristic::new(task, HeuristicKind::Ff, CostMode::Unit);
    let lm = LandmarkCount::with_options(task, opts);
    let lw = lm.words();
    let use_pref = p.preferred;
    let mut sp = Space::new(task);
    let mut st = SearchStats::default();
    let mut open = Open { queues: std::array::from_fn(|_| Heap::new()), priority: [0; QUEUES] };
    let mut runs: Vec<OpId> = Vec::new();
    // Acceptance sets, `lw` words per registered state.
    let mut accepted: Vec<u64> = Vec::new();

    let s0 = task.init_state();
    sp.insert(&s0, u32::MAX, u32::MAX, 0);
    accepted.resize(lw, 0);
    lm.progress(None, &s0, &mut accepted[..lw]);
    let mut cur = s0.clone();
    let mut next = s0.clone();
    let mut acc_next = vec![0u64; lw];
    let mut ops = Vec::new();
    let mut pref = Vec::new();
    let (mut best_ff, mut best_lm) = (INF, INF);
    let mut pending = Some(0u32);
    let mut iter = 0u64;
    loop {
        if let Some(id) = pending.take() {
            cur.copy_from_slice(sp.reg.get(id));
            if task.is_goal(&cur) {
                st.states = sp.reg.len() as u64;
                return (SearchOutcome::Plan(sp.plan(id), sp.g[id as usize]), st);
            }
            pref.clear();
            let hf = ff.eval(task, &cur, if use_pref { Some(&mut pref) } else { None });
            st.evaluated += 1;
            if st.initial_h.is_none() {
                st.initial_h = Some(hf);
            }
            if hf == INF {
                st.dead_ends += 1;
            } else {
                let a = id as usize * lw;
                let hl = lm.eval(task, &cur, &accepted[a..a + lw], None);
                st.expanded += 1;
                let mut progress = false;
                if hf < best_ff {
                    best_ff = hf;
                    progress = true;
                }
                if hl < best_lm {
                    best_lm = hl;
                    progress = true;
                }
                if progress && use_pref {
                    open.boost();
                }
                succ.applicable(task, &cur, &mut ops);
                if !ops.is_empty() {
                    let all = Run::push(&mut runs, id, ops.iter().copied());
                    open.queues[0].push(hf, 0, all);
                    open.queues[2].push(hl, 0, all);
                    if use_pref {
                        let pr =
                            Run::push(&mut runs, id, ops.iter().copied().filter(|o| pref.binary_search(o).is_ok()));
                        if pr.from < pr.to {
                            open.queues[1].push(hf, 0, pr);
                            open.queues[3].push(hl, 0, pr);
                        }
                    }
                }
            }
        }
        iter += 1;
        let extra = || open.bytes() + runs.capacity() * 4 + accepted.capacity() * 8;
        if let Some(out) = sp.limit_reached(limits, &mut st, iter & 63 == 0, extra) {
            return (out, st);
        }
        // A run is shared by two queues: each queue's entry keeps its own cursor.
        let Some(q) = open.next() else { break };
        let Some((parent, o)) = open.queues[q].pop_step(|r| r.step(&runs)) else { break };
        cur.copy_from_slice(sp.reg.get(parent));
        succ.apply(task, o, &cur, &mut next);
        st.generated += 1;
        let ng = sp.g[parent as usize].saturating_add(task.ops[o as usize].cost);
        let pa = parent as usize * lw;
        lm.progress(Some(&accepted[pa..pa + lw]), &next, &mut acc_next);
        let (t, new) = sp.insert(&next, parent, o, ng);
        if new {
            accepted.extend_from_slice(&acc_next);
            pending = Some(t);
        } else {
            let ta = t as usize * lw;
            for (w, &x) in accepted[ta..ta + lw].iter_mut().zip(&acc_next) {
                *w &= x;
            }
        }
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}
