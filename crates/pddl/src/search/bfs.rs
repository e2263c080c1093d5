//! Breadth-first search for unit-cost tasks: what A* with the blind heuristic does, without a
//! heap or evaluations (a FIFO of state ids, goal test at generation). Optimal in plan length.

use super::succ::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchParams, SearchStats, Space};
use crate::task::Task;
use std::collections::VecDeque;

pub fn run(task: &Task, p: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let succ = SuccessorGenerator::new(task);
    let mut sp = Space::new(task);
    let mut st = SearchStats::default();
    let s0 = task.init_state();
    sp.insert(&s0, u32::MAX, u32::MAX, 0);
    st.initial_h = Some(u64::from(!task.is_goal(&s0)));
    if task.is_goal(&s0) {
        st.states = 1;
        return (SearchOutcome::Plan(Vec::new(), 0), st);
    }
    let mut queue = VecDeque::from([0u32]);
    let (mut cur, mut next, mut ops) = (s0.clone(), s0, Vec::new());
    while let Some(id) = queue.pop_front() {
        st.expanded += 1;
        if st.expanded & 255 == 0 {
            if let Some(l) = limits.check(sp.reg.len()) {
                st.states = sp.reg.len() as u64;
                return (SearchOutcome::Limit(l), st);
            }
        }
        let g = sp.g[id as usize] + 1;
        if p.bound.is_some_and(|b| g >= b) {
            break;
        }
        cur.copy_from_slice(sp.reg.get(id));
        succ.applicable(task, &cur, &mut ops);
        for &o in &ops {
            task.apply(o, &cur, &mut next);
            st.generated += 1;
            let (t, new) = sp.insert(&next, id, o, g);
            if new {
                if task.is_goal(&next) {
                    st.states = sp.reg.len() as u64;
                    return (SearchOutcome::Plan(sp.plan(t), g), st);
                }
                queue.push_back(t);
            }
        }
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}
