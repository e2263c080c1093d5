//! Successor generation without scanning all operators: each operator is filed under one of
//! its positive preconditions (the one of the predicate with most ground facts, i.e. the most
//! specific and most rarely true), so a state only looks at operators filed under its true
//! facts, and checks the rest of their precondition.

use crate::task::{OpId, Task};

pub struct SuccessorGenerator {
    start: Vec<u32>,
    ops: Vec<OpId>,
    always: Vec<OpId>,
}

impl SuccessorGenerator {
    pub fn new(task: &Task) -> SuccessorGenerator {
        let n = task.fact_names.len();
        // Facts per predicate: a proxy for how rarely a fact is true.
        let mut per_pred: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
        for (p, _) in &task.fact_atoms {
            *per_pred.entry(*p).or_default() += 1;
        }
        // How many operators need each fact: ties go to the less shared fact.
        let mut users = vec![0u32; n];
        for o in &task.ops {
            for &f in &o.pre.pos {
                users[f as usize] += 1;
            }
        }
        let mut key = Vec::with_capacity(task.ops.len());
        let mut count = vec![0u32; n + 1];
        let mut always = Vec::new();
        for (i, o) in task.ops.iter().enumerate() {
            let best = o.pre.pos.iter().copied().max_by_key(|&f| {
                let p = task.fact_atoms[f as usize].0;
                (per_pred.get(&p).copied().unwrap_or(0), u32::MAX - users[f as usize], f)
            });
            match best {
                Some(f) => {
                    count[f as usize + 1] += 1;
                    key.push(f);
                }
                None => {
                    always.push(i as OpId);
                    key.push(u32::MAX);
                }
            }
        }
        for i in 1..count.len() {
            count[i] += count[i - 1];
        }
        let start = count.clone();
        let mut fill = count;
        let mut ops = vec![0; *start.last().unwrap() as usize];
        for (i, &f) in key.iter().enumerate() {
            if f != u32::MAX {
                ops[fill[f as usize] as usize] = i as OpId;
                fill[f as usize] += 1;
            }
        }
        SuccessorGenerator { start, ops, always }
    }

    /// Applicable operators of `s`, in a deterministic order.
    pub fn applicable(&self, task: &Task, s: &[u64], out: &mut Vec<OpId>) {
        out.clear();
        for &o in &self.always {
            if task.applicable(o, s) {
                out.push(o);
            }
        }
        let n = self.start.len() - 1;
        for (w, &word) in s.iter().enumerate() {
            let mut x = word;
            while x != 0 {
                let f = w * 64 + x.trailing_zeros() as usize;
                x &= x - 1;
                if f >= n {
                    break;
                }
                for &o in &self.ops[self.start[f] as usize..self.start[f + 1] as usize] {
                    if task.applicable(o, s) {
                        out.push(o);
                    }
                }
            }
        }
    }
}
