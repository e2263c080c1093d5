//! The delete relaxation and the heuristics on it: h_max, h_add and FF (relaxed plan
//! extraction from h_add best supporters, with helpful actions = relaxed-plan operators
//! applicable in the evaluated state).
//!
//! Negative conditions are dropped and non-conjunctive residual conditions are replaced by the
//! positive literals they entail: a relaxation, so h_max stays admissible and an infinite value
//! proves a dead end. Each conditional effect is its own relaxed operator with the operator's
//! precondition plus the effect condition.

use crate::task::{bit, FactId, OpId, Task};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

pub const INF: u64 = u64::MAX / 4;

/// How operator costs enter the heuristic: greedy search uses unit costs (as LAMA's first
/// iteration does), optimal search the real ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostMode {
    Unit,
    Real,
}

pub struct RelaxedTask {
    n_facts: usize,
    /// CSR: preconditions of relaxed operator o are pre[pre_start[o]..pre_start[o+1]].
    pre_start: Vec<u32>,
    pre: Vec<FactId>,
    add_start: Vec<u32>,
    add: Vec<FactId>,
    cost: Vec<u64>,
    /// The task operator each relaxed operator comes from.
    pub origin: Vec<OpId>,
    /// CSR: relaxed operators with fact f as precondition.
    of_start: Vec<u32>,
    of: Vec<u32>,
    no_pre: Vec<u32>,
    goal: Vec<FactId>,
}

impl RelaxedTask {
    pub fn new(task: &Task, mode: CostMode) -> RelaxedTask {
        let mut rt = RelaxedTask {
            n_facts: task.fact_names.len(),
            pre_start: vec![0],
            pre: Vec::new(),
            add_start: vec![0],
            add: Vec::new(),
            cost: Vec::new(),
            origin: Vec::new(),
            of_start: Vec::new(),
            of: Vec::new(),
            no_pre: Vec::new(),
            goal: Vec::new(),
        };
        let mut push = |rt: &mut RelaxedTask, pre: &mut Vec<FactId>, add: &[FactId], cost: u64, o: usize| {
            if add.is_empty() {
                return;
            }
            pre.sort_unstable();
            pre.dedup();
            rt.pre.extend_from_slice(pre);
            rt.pre_start.push(rt.pre.len() as u32);
            rt.add.extend_from_slice(add);
            rt.add_start.push(rt.add.len() as u32);
            rt.cost.push(cost);
            rt.origin.push(o as OpId);
        };
        for (o, op) in task.ops.iter().enumerate() {
            let cost = match mode {
                CostMode::Unit => u64::from(!task.is_synthetic(o as OpId)),
                CostMode::Real => op.cost,
            };
            let mut pre = op.pre.pos.clone();
            if let Some(g) = &op.pre.formula {
                g.necessary_facts(&mut pre);
            }
            push(&mut rt, &mut pre.clone(), &op.add, cost, o);
            for ce in &op.cond {
                let mut p = pre.clone();
                p.extend(&ce.cond.pos);
                if let Some(g) = &ce.cond.formula {
                    g.necessary_facts(&mut p);
                }
                push(&mut rt, &mut p, &ce.add, cost, o);
            }
        }
        let n_ops = rt.cost.len();
        let mut count = vec![0u32; rt.n_facts + 1];
        for o in 0..n_ops {
            let ps = rt.pres(o);
            if ps.is_empty() {
                rt.no_pre.push(o as u32);
            }
            for &f in ps {
                count[f as usize + 1] += 1;
            }
        }
        for i in 1..count.len() {
            count[i] += count[i - 1];
        }
        rt.of_start = count.clone();
        rt.of = vec![0; *count.last().unwrap() as usize];
        let mut fill = count;
        for o in 0..n_ops {
            let (a, b) = (rt.pre_start[o] as usize, rt.pre_start[o + 1] as usize);
            for i in a..b {
                let f = rt.pre[i] as usize;
                rt.of[fill[f] as usize] = o as u32;
                fill[f] += 1;
            }
        }
        rt.goal = task.goal.pos.clone();
        if let Some(g) = &task.goal.formula {
            g.necessary_facts(&mut rt.goal);
        }
        rt.goal.sort_unstable();
        rt.goal.dedup();
        rt
    }

    #[inline]
    fn pres(&self, o: usize) -> &[FactId] {
        &self.pre[self.pre_start[o] as usize..self.pre_start[o + 1] as usize]
    }
    #[inline]
    fn adds(&self, o: usize) -> &[FactId] {
        &self.add[self.add_start[o] as usize..self.add_start[o + 1] as usize]
    }
    pub fn n_ops(&self) -> usize {
        self.cost.len()
    }
}

/// Scratch space for one evaluation, reused across states.
pub struct Exploration {
    pub fact_cost: Vec<u64>,
    pub supporter: Vec<u32>,
    unsat: Vec<u32>,
    acc: Vec<u64>,
    heap: BinaryHeap<Reverse<(u64, u32)>>,
    /// Bucket queue for unit costs (much cheaper than the heap); far values go to the heap.
    buckets: Vec<Vec<u32>>,
    cursor: usize,
    unit: bool,
    goal_mark: Vec<bool>,
    marked_rop: Vec<bool>,
    marked_origin: Vec<bool>,
    marked_fact: Vec<bool>,
    stack: Vec<FactId>,
    touched: Vec<u32>,
    touched_origin: Vec<u32>,
    touched_facts: Vec<FactId>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Combine {
    Max,
    Add,
}

const NONE: u32 = u32::MAX;
const BUCKETS_MAX: u64 = 1 << 20;

impl Exploration {
    pub fn new(rt: &RelaxedTask, n_task_ops: usize) -> Exploration {
        Exploration {
            fact_cost: vec![INF; rt.n_facts],
            supporter: vec![NONE; rt.n_facts],
            unsat: vec![0; rt.n_ops()],
            acc: vec![0; rt.n_ops()],
            heap: BinaryHeap::new(),
            buckets: Vec::new(),
            cursor: 0,
            unit: rt.cost.iter().all(|&c| c <= 1),
            goal_mark: vec![false; rt.n_facts],
            marked_rop: vec![false; rt.n_ops()],
            marked_origin: vec![false; n_task_ops],
            marked_fact: vec![false; rt.n_facts],
            stack: Vec::new(),
            touched: Vec::new(),
            touched_origin: Vec::new(),
            touched_facts: Vec::new(),
        }
    }

    /// Generalized Dijkstra from `s`, stopping once every goal is settled; returns the
    /// combined cost of the goals (INF if one is unreachable).
    pub fn explore(&mut self, rt: &RelaxedTask, s: &[u64], comb: Combine) -> u64 {
        let mut goals_left = 0usize;
        for &g in &rt.goal {
            if !bit(s, g) {
                goals_left += 1;
            }
        }
        if goals_left == 0 {
            return 0;
        }
        self.fact_cost.fill(INF);
        self.supporter.fill(NONE);
        for o in 0..rt.n_ops() {
            self.unsat[o] = rt.pre_start[o + 1] - rt.pre_start[o];
        }
        self.acc.fill(0);
        self.cursor = 0;
        for (w, &word) in s.iter().enumerate() {
            let mut x = word;
            while x != 0 {
                let f = (w * 64) as u32 + x.trailing_zeros();
                x &= x - 1;
                if (f as usize) < rt.n_facts {
                    self.fact_cost[f as usize] = 0;
                    self.push(0, f);
                }
            }
        }
        for &g in &rt.goal {
            if !bit(s, g) {
                self.goal_mark[g as usize] = true;
            }
        }
        for i in 0..rt.no_pre.len() {
            self.fire(rt, rt.no_pre[i] as usize);
        }
        while let Some((c, f)) = self.pop() {
            let f = f as usize;
            if c > self.fact_cost[f] {
                continue;
            }
            if self.goal_mark[f] {
                self.goal_mark[f] = false;
                goals_left -= 1;
                if goals_left == 0 {
                    break;
                }
            }
            let (a, b) = (rt.of_start[f] as usize, rt.of_start[f + 1] as usize);
            for i in a..b {
                let o = rt.of[i] as usize;
                self.acc[o] = match comb {
                    Combine::Add => self.acc[o].saturating_add(c).min(INF),
                    Combine::Max => self.acc[o].max(c),
                };
                self.unsat[o] -= 1;
                if self.unsat[o] == 0 {
                    self.fire(rt, o);
                }
            }
        }
        self.heap.clear();
        for b in &mut self.buckets {
            b.clear();
        }
        if goals_left > 0 {
            for &g in &rt.goal {
                self.goal_mark[g as usize] = false;
            }
            return INF;
        }
        let mut total = 0u64;
        for &g in &rt.goal {
            let c = self.fact_cost[g as usize];
            total = match comb {
                Combine::Add => total.saturating_add(c).min(INF),
                Combine::Max => total.max(c),
            };
        }
        total
    }

    #[inline]
    fn fire(&mut self, rt: &RelaxedTask, o: usize) {
        let v = self.acc[o].saturating_add(rt.cost[o]).min(INF);
        let (a, b) = (rt.add_start[o] as usize, rt.add_start[o + 1] as usize);
        for i in a..b {
            let g = rt.add[i] as usize;
            if v < self.fact_cost[g] {
                self.fact_cost[g] = v;
                self.supporter[g] = o as u32;
                self.push(v, g as u32);
            }
        }
    }

    #[inline]
    fn push(&mut self, c: u64, f: u32) {
        if self.unit && c < BUCKETS_MAX {
            let c = c as usize;
            if self.buckets.len() <= c {
                self.buckets.resize(c + 1, Vec::new());
            }
            self.buckets[c].push(f);
        } else {
            self.heap.push(Reverse((c, f)));
        }
    }

    #[inline]
    fn pop(&mut self) -> Option<(u64, u32)> {
        if self.unit {
            while self.cursor < self.buckets.len() {
                if let Some(f) = self.buckets[self.cursor].pop() {
                    return Some((self.cursor as u64, f));
                }
                self.cursor += 1;
            }
        }
        self.heap.pop().map(|Reverse(x)| x)
    }

    /// FF: the cost of a relaxed plan built from the best supporters of the last
    /// [`explore`](Self::explore) (with [`Combine::Add`]); collects helpful actions into `pref`.
    pub fn relaxed_plan(&mut self, rt: &RelaxedTask, s: &[u64], mut pref: Option<&mut Vec<OpId>>) -> u64 {
        let mut h = 0u64;
        self.stack.clear();
        for &g in &rt.goal {
            if !bit(s, g) {
                self.stack.push(g);
            }
        }
        while let Some(f) = self.stack.pop() {
            if self.marked_fact[f as usize] {
                continue;
            }
            self.marked_fact[f as usize] = true;
            self.touched_facts.push(f);
            let o = self.supporter[f as usize];
            if o == NONE || self.marked_rop[o as usize] {
                continue;
            }
            let o = o as usize;
            self.marked_rop[o] = true;
            self.touched.push(o as u32);
            let origin = rt.origin[o];
            if !self.marked_origin[origin as usize] {
                self.marked_origin[origin as usize] = true;
                self.touched_origin.push(origin);
                h += rt.cost[o];
            }
            let mut applicable = true;
            for &p in rt.pres(o) {
                if !bit(s, p) {
                    applicable = false;
                    if !self.marked_fact[p as usize] {
                        self.stack.push(p);
                    }
                }
            }
            if applicable {
                if let Some(v) = pref.as_deref_mut() {
                    v.push(origin);
                }
            }
        }
        for &o in &self.touched {
            self.marked_rop[o as usize] = false;
        }
        for &o in &self.touched_origin {
            self.marked_origin[o as usize] = false;
        }
        for &f in &self.touched_facts {
            self.marked_fact[f as usize] = false;
        }
        self.touched.clear();
        self.touched_origin.clear();
        self.touched_facts.clear();
        if let Some(v) = pref {
            v.sort_unstable();
            v.dedup();
        }
        h
    }
}
