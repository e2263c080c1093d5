//! Eager best-first search: states are evaluated when generated. Greedy (key h, preferred
//! operators in a boosted second queue, goal test at generation, no reopening), A* (key g+h,
//! ties to lower h, goal test at expansion, reopening) and weighted A* (g + w·h).

use super::open::Alternation;
use super::succ::SuccessorGenerator;
use super::{Limits, SearchKind, SearchOutcome, SearchParams, SearchStats, Space};
use crate::heuristic::{CostMode, Heuristic, INF};
use crate::task::Task;

pub fn run(task: &Task, p: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let greedy = p.kind == SearchKind::Gbfs;
    let mode = if greedy { CostMode::Unit } else { CostMode::Real };
    let weight = match p.kind {
        SearchKind::Wastar => p.weight.max(1),
        _ => 1,
    };
    let use_pref = p.preferred && greedy && p.heuristic == crate::heuristic::HeuristicKind::Ff;
    let mut h = Heuristic::new(task, p.heuristic, mode);
    let succ = SuccessorGenerator::new(task);
    let mut sp = Space::new(task);
    let mut st = SearchStats::default();
    let mut hv: Vec<u64> = Vec::new();
    let mut closed: Vec<bool> = Vec::new();
    // Saturating: costs may be as large as the checker allows, and a wrapped key would reorder
    // the queue (or, through reopening, send the parent chain around a loop).
    let key = |g: u64, h: u64| if greedy { (h, 0) } else { (g.saturating_add(weight.saturating_mul(h)), h) };

    let s0 = task.init_state();
    let (id0, _) = sp.insert(&s0, u32::MAX, u32::MAX, 0);
    let h0 = h.eval(task, &s0, None);
    st.evaluated += 1;
    st.initial_h = Some(h0);
    hv.push(h0);
    closed.push(false);
    if h0 == INF {
        st.dead_ends += 1;
        st.states = 1;
        return (SearchOutcome::Exhausted, st);
    }
    let mut open: Alternation<u32> = Alternation::new();
    let (k1, k2) = key(0, h0);
    open.queues[0].push(k1, k2, id0);
    if use_pref {
        open.queues[1].push(k1, k2, id0);
    }
    let mut best_h = h0;
    let mut cur = s0.clone();
    let mut next = s0.clone();
    let mut ops = Vec::new();
    let mut pref = Vec::new();
    let mut iter = 0u64;
    while let Some(id) = open.pop() {
        iter += 1;
        let extra = || open.bytes() + hv.capacity() * 8 + closed.capacity();
        if let Some(out) = sp.limit_reached(limits, &mut st, iter & 7 == 0, extra) {
            return (out, st);
        }
        if closed[id as usize] {
            continue;
        }
        closed[id as usize] = true;
        cur.copy_from_slice(sp.reg.get(id));
        if task.is_goal(&cur) {
            st.states = sp.reg.len() as u64;
            let g = sp.g[id as usize];
            return (SearchOutcome::Plan(sp.plan(id), g), st);
        }
        st.expanded += 1;
        if use_pref {
            pref.clear();
            h.eval(task, &cur, Some(&mut pref));
        }
        succ.applicable(task, &cur, &mut ops);
        let g = sp.g[id as usize];
        for &o in &ops {
            succ.apply(task, o, &cur, &mut next);
            st.generated += 1;
            let ng = g.saturating_add(task.ops[o as usize].cost);
            let (t, new) = sp.insert(&next, id, o, ng);
            if new {
                let hn = h.eval(task, &next, None);
                st.evaluated += 1;
                hv.push(hn);
                closed.push(false);
                if hn == INF || p.bound.is_some_and(|b| ng.saturating_add(hn) >= b) {
                    st.dead_ends += u64::from(hn == INF);
                    closed[t as usize] = true;
                    continue;
                }
                if greedy && task.is_goal(&next) {
                    st.states = sp.reg.len() as u64;
                    return (SearchOutcome::Plan(sp.plan(t), ng), st);
                }
                let (k1, k2) = key(ng, hn);
                open.queues[0].push(k1, k2, t);
                if use_pref && pref.binary_search(&o).is_ok() {
                    open.queues[1].push(k1, k2, t);
                }
                if hn < best_h {
                    best_h = hn;
                    if use_pref {
                        open.boost();
                    }
                }
            } else if !greedy && ng < sp.g[t as usize] && hv[t as usize] != INF {
                // A cheaper path: reopen.
                sp.g[t as usize] = ng;
                sp.parent[t as usize] = id;
                sp.op[t as usize] = o;
                closed[t as usize] = false;
                let (k1, k2) = key(ng, hv[t as usize]);
                open.queues[0].push(k1, k2, t);
            }
        }
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}
