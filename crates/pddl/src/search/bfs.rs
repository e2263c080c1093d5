//! Breadth-first search for unit-cost tasks: what A* with the blind heuristic does, without a
//! heap or evaluations (goal test at generation). Optimal in plan length.
//!
//! The registry hands out ids in insertion order and breadth-first search inserts states in
//! the order it must expand them, so the FIFO is the id counter itself. The loop is compiled
//! once per state width up to four words (constant-length states unroll copying, hashing and
//! comparing: most of the work on ProDG-sized tasks), and once for any width.

use super::registry::{StateRegistry, PRESIZE_MAX};
use super::succ::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchParams, SearchStats, Space};
use crate::ground::fx::hash_words;
use crate::limits::Limit;
use crate::task::Task;

pub fn run(task: &Task, p: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    match task.words() {
        1 => run_w::<1>(task, p, limits),
        2 => run_w::<2>(task, p, limits),
        3 => run_w::<3>(task, p, limits),
        4 => run_w::<4>(task, p, limits),
        _ => run_w::<0>(task, p, limits),
    }
}

/// `W` words per state; 0: as many as the task needs.
fn run_w<const W: usize>(task: &Task, p: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let w = if W == 0 { task.words() } else { W };
    let succ = SuccessorGenerator::new(task);
    // Sized for the state budget: the pre-pass of the default planner runs to its budget on
    // most tasks it does not solve, and growing there (rehashing, copying) costs a tenth of it.
    // No g per state: ids are handed out in breadth-first order, so a state's depth is its
    // layer's, and the layers are counted as the loop passes their ends.
    let n = limits.max_states.unwrap_or(0).min(PRESIZE_MAX);
    let mut sp = Space {
        reg: StateRegistry::with_capacity(w, n),
        parent: Vec::with_capacity(n),
        op: Vec::with_capacity(n),
        g: Vec::new(),
    };
    let mut st = SearchStats::default();
    let s0 = task.init_state();
    sp.reg.insert(&s0);
    sp.parent.push(u32::MAX);
    sp.op.push(u32::MAX);
    st.initial_h = Some(u64::from(!task.is_goal(&s0)));
    if task.is_goal(&s0) {
        st.states = 1;
        return (SearchOutcome::Plan(Vec::new(), 0), st);
    }
    let (mut cur, mut next, mut ops, mut hashes) = (s0.clone(), Vec::new(), Vec::new(), Vec::new());
    let mut id = 0u32;
    // The depth of the states being expanded, and the first id of the next layer.
    let (mut depth, mut layer_end) = (0u64, 1u32);
    while (id as usize) < sp.reg.len() {
        if limits.states_reached(sp.reg.len()) {
            st.states = sp.reg.len() as u64;
            return (SearchOutcome::Limit(Limit::States), st);
        }
        st.expanded += 1;
        if st.expanded & 255 == 0 {
            if let Some(l) = limits.check(sp.usage(st.generated, 0)) {
                st.states = sp.reg.len() as u64;
                return (SearchOutcome::Limit(l), st);
            }
        }
        if id == layer_end {
            // Every state of the layer before is expanded: the next layer is all registered.
            depth += 1;
            layer_end = sp.reg.len() as u32;
        }
        let g = depth + 1;
        if p.bound.is_some_and(|b| g >= b) {
            break;
        }
        let cur = &mut cur[..w];
        cur.copy_from_slice(&sp.reg.get(id)[..w]);
        succ.applicable(task, cur, &mut ops);
        // All successors first, their table slots prefetched, then the lookups.
        next.resize(ops.len() * w, 0);
        hashes.clear();
        for (k, &o) in ops.iter().enumerate() {
            let out = &mut next[k * w..][..w];
            succ.apply(task, o, cur, out);
            let h = hash_words(out);
            sp.reg.prefetch(h);
            hashes.push(h);
        }
        for (k, &o) in ops.iter().enumerate() {
            let out = &next[k * w..][..w];
            st.generated += 1;
            let (t, new) =
                if W == 0 { sp.reg.insert_hashed(out, hashes[k]) } else { sp.reg.insert_hashed_w::<W>(out, hashes[k]) };
            if new {
                sp.parent.push(id);
                sp.op.push(o);
                if task.is_goal(out) {
                    st.states = sp.reg.len() as u64;
                    return (SearchOutcome::Plan(sp.plan(t), g), st);
                }
            }
        }
        id += 1;
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}
