//! Plan post-processing: simulation and greedy action elimination (Nakhost & Müller 2010):
//! drop a step, drop every later step that became inapplicable, keep the cut if the goal still
//! holds; repeat until nothing can go.

use crate::task::{OpId, Task};

/// The final state of `ops` from the initial state, or `None` if a step is inapplicable.
pub fn simulate(task: &Task, ops: &[OpId], skip: &[bool]) -> Option<Vec<u64>> {
    let mut s = task.init_state();
    let mut n = s.clone();
    for (i, &o) in ops.iter().enumerate() {
        if skip[i] {
            continue;
        }
        if !task.applicable(o, &s) {
            return None;
        }
        task.apply(o, &s, &mut n);
        std::mem::swap(&mut s, &mut n);
    }
    Some(s)
}

pub fn eliminate_actions(task: &Task, ops: &[OpId]) -> Vec<OpId> {
    let mut ops = ops.to_vec();
    loop {
        let mut changed = false;
        let mut i = 0;
        while i < ops.len() {
            // Remove step i and every later step that is no longer applicable.
            let mut skip = vec![false; ops.len()];
            skip[i] = true;
            let mut s = task.init_state();
            let mut n = s.clone();
            for (j, &o) in ops.iter().enumerate() {
                if skip[j] {
                    continue;
                }
                if j > i && !task.applicable(o, &s) {
                    skip[j] = true;
                    continue;
                }
                task.apply(o, &s, &mut n);
                std::mem::swap(&mut s, &mut n);
            }
            if task.is_goal(&s) {
                ops = ops.iter().zip(&skip).filter(|(_, &k)| !k).map(|(&o, _)| o).collect();
                changed = true;
            } else {
                i += 1;
            }
        }
        if !changed {
            return ops;
        }
    }
}
