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

/// The largest finite value: sums saturate here, never at [`INF`], so that a large finite
/// cost is never mistaken for a dead end.
pub const MAX_FINITE: u64 = INF - 1;

/// `a + b` for finite values, saturating at [`MAX_FINITE`].
#[inline]
fn add_finite(a: u64, b: u64) -> u64 {
    a.saturating_add(b).min(MAX_FINITE)
}

/// How operator costs enter the heuristic: greedy search uses unit costs (as LAMA's first
/// iteration does), optimal search the real ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostMode {
    Unit,
    Real,
}

pub struct RelaxedTask {
    /// Task facts plus complement facts ("f is false") for facts used negatively.
    n_facts: usize,
    n_task_facts: usize,
    /// Complement fact `n_task_facts + i` stands for "not complement_of[i]".
    complement_of: Vec<FactId>,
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
    /// Number of preconditions per relaxed operator (the counters' start values).
    pre_count: Vec<u32>,
    no_pre: Vec<u32>,
    goal: Vec<FactId>,
}

impl RelaxedTask {
    pub fn new(task: &Task, mode: CostMode) -> RelaxedTask {
        // Negative conditions become positive conditions on complement facts, achieved by the
        // operators that delete the fact (the classic compilation), so that the relaxation
        // sees what it takes to make something false.
        let n_task = task.fact_names.len();
        let mut comp = vec![NONE; n_task];
        let mut complement_of = Vec::new();
        {
            // A negated derived fact gets no complement: it is dropped from the relaxed
            // conditions (read as true), since nothing deletes a derived fact and the
            // relaxation must stay an over-approximation.
            let mut mark = |f: FactId| {
                if comp[f as usize] == NONE && !task.axioms.is_derived(f) {
                    comp[f as usize] = (n_task + complement_of.len()) as u32;
                    complement_of.push(f);
                }
            };
            for op in &task.ops {
                op.pre.neg.iter().for_each(|&f| mark(f));
                for ce in &op.cond {
                    ce.cond.neg.iter().for_each(|&f| mark(f));
                }
            }
            task.goal.neg.iter().for_each(|&f| mark(f));
            for ax in &task.axioms.list {
                ax.cond.neg.iter().for_each(|&f| mark(f));
            }
        }
        let comps = |fs: &[FactId]| {
            fs.iter().filter(|&&f| comp[f as usize] != NONE).map(|&f| comp[f as usize]).collect::<Vec<_>>()
        };
        let mut rt = RelaxedTask {
            n_facts: n_task + complement_of.len(),
            n_task_facts: n_task,
            complement_of: complement_of.clone(),
            pre_start: vec![0],
            pre: Vec::new(),
            add_start: vec![0],
            add: Vec::new(),
            cost: Vec::new(),
            origin: Vec::new(),
            of_start: Vec::new(),
            of: Vec::new(),
            pre_count: Vec::new(),
            no_pre: Vec::new(),
            goal: Vec::new(),
        };
        let push = |rt: &mut RelaxedTask, pre: &mut Vec<FactId>, add: &[FactId], cost: u64, o: usize| {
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
            pre.extend(comps(&op.pre.neg));
            let mut add = op.add.clone();
            add.extend(comps(&op.del));
            push(&mut rt, &mut pre.clone(), &add, cost, o);
            for ce in &op.cond {
                let mut p = pre.clone();
                p.extend(&ce.cond.pos);
                if let Some(g) = &ce.cond.formula {
                    g.necessary_facts(&mut p);
                }
                p.extend(comps(&ce.cond.neg));
                let mut a = ce.add.clone();
                a.extend(comps(&ce.del));
                push(&mut rt, &mut p, &a, cost, o);
            }
        }
        // Axioms are zero-cost relaxed operators (no task operator behind them). Negated
        // derived facts in their bodies are dropped (read as true); negated basic facts are
        // complement facts as in operators. Both over-approximate: a state is never called a
        // dead end because of how the axioms were relaxed.
        for ax in &task.axioms.list {
            let mut p = ax.cond.pos.clone();
            if let Some(g) = &ax.cond.formula {
                g.necessary_facts(&mut p);
            }
            p.extend(comps(&ax.cond.neg));
            push(&mut rt, &mut p, &[ax.head], 0, AXIOM as usize);
        }
        let n_ops = rt.cost.len();
        rt.pre_count = (0..n_ops).map(|o| rt.pre_start[o + 1] - rt.pre_start[o]).collect();
        let mut count = vec![0u32; rt.n_facts + 1];
        for o in 0..n_ops {
            let (a, b) = (rt.pre_start[o] as usize, rt.pre_start[o + 1] as usize);
            if a == b {
                rt.no_pre.push(o as u32);
            }
            for i in a..b {
                count[rt.pre[i] as usize + 1] += 1;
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
        rt.goal.extend(comps(&task.goal.neg));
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
    pub fn n_ops(&self) -> usize {
        self.cost.len()
    }

    /// (relaxed operators, precondition entries, facts): for diagnostics and benchmarks.
    pub fn size(&self) -> (usize, usize, usize) {
        (self.cost.len(), self.pre.len(), self.n_facts)
    }

    /// Whether relaxed fact `f` (task fact or complement) is true in `s`.
    #[inline]
    pub fn holds(&self, s: &[u64], f: FactId) -> bool {
        if (f as usize) < self.n_task_facts {
            bit(s, f)
        } else {
            !bit(s, self.complement_of[f as usize - self.n_task_facts])
        }
    }
}

/// The priority queue of the exploration: a bucket queue for unit costs (much cheaper than the
/// heap), the heap for general costs and for far values.
/// `UNIT`: every cost is 0 or 1 (a constant, so that each exploration is compiled once per
/// queue kind and the hot loop tests nothing about it).
struct Queue<'a, const UNIT: bool> {
    heap: &'a mut BinaryHeap<Reverse<(u64, u32)>>,
    buckets: &'a mut Vec<Vec<u32>>,
    cursor: usize,
}

impl<const UNIT: bool> Queue<'_, UNIT> {
    #[inline]
    fn push(&mut self, c: u64, f: u32) {
        if UNIT && c < BUCKETS_MAX {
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
        if UNIT {
            while self.cursor < self.buckets.len() {
                if let Some(f) = self.buckets[self.cursor].pop() {
                    // A far value in the heap may be smaller than the next bucket: never here,
                    // since bucket values are all below BUCKETS_MAX and heap values above.
                    return Some((self.cursor as u64, f));
                }
                self.cursor += 1;
            }
        }
        self.heap.pop().map(|Reverse(x)| x)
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
/// The origin of a relaxed operator that stands for an axiom.
const AXIOM: u32 = u32::MAX;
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
        self.explore_impl(rt, s, comb, false)
    }

    /// Explores everything reachable (no early stop), for explanations.
    pub fn explore_all(&mut self, rt: &RelaxedTask, s: &[u64]) {
        self.explore_impl(rt, s, Combine::Max, true);
    }

    fn explore_impl(&mut self, rt: &RelaxedTask, s: &[u64], comb: Combine, full: bool) -> u64 {
        // Each combination compiled on its own: the inner loops then branch on neither.
        match (comb, self.unit) {
            (Combine::Add, true) => self.explore_mono::<true, true>(rt, s, full),
            (Combine::Add, false) => self.explore_mono::<true, false>(rt, s, full),
            (Combine::Max, true) => self.explore_mono::<false, true>(rt, s, full),
            (Combine::Max, false) => self.explore_mono::<false, false>(rt, s, full),
        }
    }

    /// [`explore_impl`](Self::explore_impl) with `ADD` (h_add, else h_max) and `UNIT` (the
    /// bucket queue) fixed.
    fn explore_mono<const ADD: bool, const UNIT: bool>(&mut self, rt: &RelaxedTask, s: &[u64], full: bool) -> u64 {
        let mut goals_left = 0usize;
        for &g in &rt.goal {
            if !rt.holds(s, g) {
                goals_left += 1;
            }
        }
        if goals_left == 0 && !full {
            return 0;
        }
        // Local borrows: the hot loop below must not reload every vector through `self`.
        let Exploration { fact_cost, supporter, unsat, acc, heap, buckets, goal_mark, .. } = self;
        let fact_cost = &mut fact_cost[..];
        let supporter = &mut supporter[..];
        let unsat = &mut unsat[..];
        let acc = &mut acc[..];
        let goal_mark = &mut goal_mark[..];
        fact_cost.fill(INF);
        supporter.fill(NONE);
        unsat.copy_from_slice(&rt.pre_count);
        acc.fill(0);
        let mut q = Queue::<UNIT> { heap, buckets, cursor: 0 };
        for (w, &word) in s.iter().enumerate() {
            let mut x = word;
            while x != 0 {
                let f = (w * 64) as u32 + x.trailing_zeros();
                x &= x - 1;
                if (f as usize) < rt.n_task_facts {
                    fact_cost[f as usize] = 0;
                    q.push(0, f);
                }
            }
        }
        for (i, &f) in rt.complement_of.iter().enumerate() {
            if !bit(s, f) {
                let c = rt.n_task_facts + i;
                fact_cost[c] = 0;
                q.push(0, c as u32);
            }
        }
        for &g in &rt.goal {
            if !rt.holds(s, g) {
                goal_mark[g as usize] = true;
            }
        }
        let (of_start, of, cost, add_start, add) =
            (&rt.of_start[..], &rt.of[..], &rt.cost[..], &rt.add_start[..], &rt.add[..]);
        let mut fire = |o: usize, q: &mut Queue<UNIT>, fact_cost: &mut [u64], acc: &[u64]| {
            let v = add_finite(acc[o], cost[o]);
            for &g in &add[add_start[o] as usize..add_start[o + 1] as usize] {
                if v < fact_cost[g as usize] {
                    fact_cost[g as usize] = v;
                    supporter[g as usize] = o as u32;
                    q.push(v, g);
                }
            }
        };
        for &o in &rt.no_pre {
            fire(o as usize, &mut q, fact_cost, acc);
        }
        while let Some((c, f)) = q.pop() {
            let f = f as usize;
            if c > fact_cost[f] {
                continue;
            }
            if goal_mark[f] {
                goal_mark[f] = false;
                goals_left -= 1;
                if goals_left == 0 && !full {
                    break;
                }
            }
            for &o in &of[of_start[f] as usize..of_start[f + 1] as usize] {
                let o = o as usize;
                acc[o] = if ADD { add_finite(acc[o], c) } else { acc[o].max(c) };
                unsat[o] -= 1;
                if unsat[o] == 0 {
                    fire(o, &mut q, fact_cost, acc);
                }
            }
        }
        q.heap.clear();
        for b in q.buckets.iter_mut() {
            b.clear();
        }
        if goals_left > 0 {
            for &g in &rt.goal {
                goal_mark[g as usize] = false;
            }
            return INF;
        }
        let mut total = 0u64;
        for &g in &rt.goal {
            let c = fact_cost[g as usize];
            total = if ADD { add_finite(total, c) } else { total.max(c) };
        }
        total
    }

    /// FF: the cost of a relaxed plan built from the best supporters of the last
    /// [`explore`](Self::explore) (with [`Combine::Add`]); collects helpful actions into `pref`.
    pub fn relaxed_plan(&mut self, rt: &RelaxedTask, s: &[u64], pref: Option<&mut Vec<OpId>>) -> u64 {
        self.relaxed_plan_with(rt, s, pref, None)
    }

    /// [`relaxed_plan`](Self::relaxed_plan), also collecting into `subgoals` (sorted) the task
    /// facts the relaxed plan makes true: the facts false in `s` it backchained through, goals
    /// included. Complement facts are left out: they are no state atoms.
    pub fn relaxed_plan_with(
        &mut self,
        rt: &RelaxedTask,
        s: &[u64],
        mut pref: Option<&mut Vec<OpId>>,
        subgoals: Option<&mut Vec<FactId>>,
    ) -> u64 {
        let mut h = 0u64;
        self.stack.clear();
        for &g in &rt.goal {
            if !rt.holds(s, g) {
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
            let is_axiom = origin == AXIOM;
            if !is_axiom && !self.marked_origin[origin as usize] {
                self.marked_origin[origin as usize] = true;
                self.touched_origin.push(origin);
                h = add_finite(h, rt.cost[o]);
            }
            let mut applicable = true;
            for &p in rt.pres(o) {
                if !rt.holds(s, p) {
                    applicable = false;
                    if !self.marked_fact[p as usize] {
                        self.stack.push(p);
                    }
                }
            }
            if applicable && !is_axiom {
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
        if let Some(out) = subgoals {
            out.clear();
            out.extend(self.touched_facts.iter().copied().filter(|&f| (f as usize) < rt.n_task_facts));
            out.sort_unstable();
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
