//! Best-first width search, Dual-BFWS style (Lipovetzky & Geffner, AAAI 2017; Francès et al.,
//! IPC 2018), in stages, each a search of its own from the initial state.
//!
//! **First stage, BFWS(f5) with novelty pruning** ([`Stage::Pruned`]). States are evaluated
//! when generated: `#g`, the goal atoms not yet true, and `#r`, how many atoms of a relaxed
//! plan have been made true on the path to the state. The relaxed plan is FF's, computed
//! afresh whenever `#g` drops (and in the initial state); a state inherits its parent's
//! otherwise, with the parent's achieved atoms plus those the last step made true. The
//! novelty `w` of a state is taken within the partition of the states with its (`#g`, `#r`)
//! ([`Novelty`], atoms and atom pairs); the queue is ordered by (`w`, `#g`), ties first-in
//! first-out, and states of novelty above 2 are pruned. A relaxed plan that cannot be found
//! proves a dead end. The goal is tested at generation; duplicates are dropped (no reopening:
//! the search is greedy).
//!
//! **Then, when it runs out of unpruned states or of [`FIRST_STAGE`] work:** the same search
//! with the landmark count `hL` in place of `#g` (accepted sets as in [`lama`](super::lama)),
//! nothing pruned ([`Stage::Landmarks`], within [`LANDMARK_STAGE`]); last, landmarks and FF
//! with novelty 2, as Dual-BFWS's fallback ([`Stage::LandmarksFf`]): every generated state
//! is evaluated by `hL` and FF `hFF`, ordered by (`w`, `hL`, `hFF`), `w` the novelty (1, 2,
//! or 3 for beyond) within the partition of (`hL`, `hFF`). Both are complete: they end in a
//! plan, an exhausted state space or a limit.
//!
//! Unit costs in both heuristics, as the other greedy searches. Deterministic: budgets count
//! work, queues break ties by insertion order, and the tables are looked up, never iterated.

use super::novelty::{Novelty, BEYOND};
use super::open::Heap;
use super::succ::SuccessorGenerator;
use super::{Limits, SearchOutcome, SearchStats, Space};
use crate::heuristic::landmarks::{LandmarkCount, Options};
use crate::heuristic::{CostMode, Heuristic, HeuristicKind, INF};
use crate::limits::Budget;
use crate::task::{bit, FactId, Task};

/// The first stage's work before the later ones take over, should it neither find a plan nor
/// run out of unpruned states.
pub const FIRST_STAGE: Budget = Budget { states: 200_000, generated: 2_000_000 };

/// The landmark stage's work before the last, complete one takes over.
pub const LANDMARK_STAGE: Budget = Budget { states: 1_000_000, generated: 1_000_000 };

/// Expansions between two full limit checks (the state bound is checked before every one).
const CHECK_EVERY: u64 = 8;

/// The stages of [`run`], each a search of its own from the initial state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// BFWS(f5): novelty in (`#g`, `#r`), ordered by (`w`, `#g`), novelty above 2 pruned.
    Pruned,
    /// The same with the landmark count for `#g`, nothing pruned.
    Landmarks,
    /// Novelty in (`hL`, `hFF`), ordered by (`w`, `hL`, `hFF`), nothing pruned.
    LandmarksFf,
}

/// One stage within `budget` (`None`: the caller's limits alone). `None` back when the stage
/// ended without deciding the task (its own budget, or pruned states left): the next stage's
/// turn, with [`rest_after`](super::rest_after) the successors it generated.
pub fn stage(
    task: &Task,
    limits: &Limits,
    which: Stage,
    budget: Option<Budget>,
) -> (Option<SearchOutcome>, SearchStats) {
    stage_with(task, &SuccessorGenerator::new(task), limits, which, budget)
}

/// [`stage`] with the successors of `succ`.
fn stage_with(
    task: &Task,
    succ: &SuccessorGenerator,
    limits: &Limits,
    which: Stage,
    budget: Option<Budget>,
) -> (Option<SearchOutcome>, SearchStats) {
    let own = budget.map(|b| b.within(limits));
    let l = own.as_ref().unwrap_or(limits);
    let (out, st) = match which {
        Stage::Pruned => width(task, succ, l, Measure::Goals, true),
        Stage::Landmarks => width(task, succ, l, Measure::Landmarks, false),
        Stage::LandmarksFf => landmarks_ff(task, succ, l),
    };
    let undecided = match &out {
        SearchOutcome::Plan(..) => false,
        SearchOutcome::Exhausted => which == Stage::Pruned,
        SearchOutcome::Limit(lim) => budget.is_some_and(|b| !super::caller_binds(limits, b, *lim)),
    };
    (if undecided { None } else { Some(out) }, st)
}

/// Runs `stages` in turn, each within its budget and the caller's limits, until one decides.
/// The last should be complete and without a budget of its own.
pub fn run_stages(
    task: &Task,
    succ: &SuccessorGenerator,
    limits: &Limits,
    stages: &[(Stage, Option<Budget>)],
) -> (Option<SearchOutcome>, SearchStats) {
    let mut total: Option<SearchStats> = None;
    for &(which, budget) in stages {
        let used = total.as_ref().map_or(0, |s| s.generated);
        let (out, st) = stage_with(task, succ, &super::rest_after(limits, used), which, budget);
        let st = match total.take() {
            Some(t) => super::add_stats(t, st),
            None => st,
        };
        if out.is_some() {
            return (out, st);
        }
        total = Some(st);
    }
    (None, total.unwrap_or_default())
}

/// `bfws`: the pruned first stage, the landmark stage, then landmarks and FF with novelty.
pub fn run(task: &Task, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let stages =
        [(Stage::Pruned, Some(FIRST_STAGE)), (Stage::Landmarks, Some(LANDMARK_STAGE)), (Stage::LandmarksFf, None)];
    let (out, st) = run_stages(task, &SuccessorGenerator::new(task), limits, &stages);
    (out.unwrap_or(SearchOutcome::Exhausted), st)
}

/// Goal literals not true in `s`; 1 for a non-goal state whose literals all hold (a goal
/// formula left).
fn goal_count(task: &Task, s: &[u64]) -> u32 {
    let g = &task.goal;
    let n = g.pos.iter().filter(|&&f| !bit(s, f)).count() + g.neg.iter().filter(|&&f| bit(s, f)).count();
    if n == 0 && !task.is_goal(s) {
        1
    } else {
        n as u32
    }
}

/// The relaxed plans of the first stage, and each node's achieved atoms among its plan's.
struct Plans {
    /// Relaxed plan `i` is `atoms[start[i]..start[i + 1]]`, sorted.
    atoms: Vec<FactId>,
    start: Vec<u32>,
    /// Per node: its relaxed plan, `#r`, and the offset of its achieved bits in `done`.
    plan: Vec<u32>,
    r: Vec<u32>,
    off: Vec<usize>,
    done: Vec<u64>,
}

impl Plans {
    fn range(&self, p: u32) -> (usize, usize) {
        (self.start[p as usize] as usize, self.start[p as usize + 1] as usize)
    }

    /// A node with a fresh relaxed plan `atoms` (false in its state, so none achieved yet).
    fn fresh(&mut self, atoms: &[FactId]) {
        self.atoms.extend_from_slice(atoms);
        self.start.push(self.atoms.len() as u32);
        self.plan.push(self.start.len() as u32 - 2);
        self.r.push(0);
        self.off.push(self.done.len());
        self.done.resize(self.done.len() + atoms.len().div_ceil(64), 0);
    }

    /// A node that inherits `parent`'s relaxed plan: its achieved atoms plus those among
    /// `made_true` (facts true in the node, false in the parent). Returns `#r`.
    fn inherit(&mut self, parent: usize, made_true: impl Iterator<Item = FactId>) -> u32 {
        let p = self.plan[parent];
        let (a, b) = self.range(p);
        let words = (b - a).div_ceil(64);
        let (po, off) = (self.off[parent], self.done.len());
        self.done.extend_from_within(po..po + words);
        let mut r = self.r[parent];
        if a < b {
            for f in made_true {
                if let Ok(i) = self.atoms[a..b].binary_search(&f) {
                    let m = 1u64 << (i & 63);
                    let w = &mut self.done[off + (i >> 6)];
                    if *w & m == 0 {
                        *w |= m;
                        r += 1;
                    }
                }
            }
        }
        self.plan.push(p);
        self.r.push(r);
        self.off.push(off);
        r
    }

    /// A node left out of the search (a dead end): no data of its own.
    fn none(&mut self) {
        self.plan.push(0);
        self.r.push(0);
        self.off.push(0);
    }

    fn bytes(&self) -> usize {
        self.atoms.capacity() * 4
            + self.start.capacity() * 4
            + self.plan.capacity() * 4
            + self.r.capacity() * 4
            + self.off.capacity() * 8
            + self.done.capacity() * 8
    }
}

/// Facts true in `next` and false in `cur`.
fn made_true<'a>(cur: &'a [u64], next: &'a [u64]) -> impl Iterator<Item = FactId> + 'a {
    next.iter().zip(cur).enumerate().flat_map(|(w, (&n, &c))| {
        let mut x = n & !c;
        std::iter::from_fn(move || {
            (x != 0).then(|| {
                let b = x.trailing_zeros();
                x &= x - 1;
                (w * 64) as FactId + b
            })
        })
    })
}

/// Records the landmarks accepted on the path to state `t`: a new state takes `acc`, and a
/// known one reached again keeps what both paths accepted. Returns whether `t` is new.
fn record_accepted(accepted: &mut Vec<u64>, lw: usize, t: u32, new: bool, acc: &[u64]) -> bool {
    if new {
        accepted.extend_from_slice(acc);
    } else {
        let ta = t as usize * lw;
        for (w, &x) in accepted[ta..ta + lw].iter_mut().zip(acc) {
            *w &= x;
        }
    }
    new
}

/// What one generated successor comes to, for the stages' successor loops.
enum Generated {
    /// A state already registered (its accepted landmarks updated): nothing more to do.
    Known,
    /// A new goal state: the plan.
    Goal(SearchOutcome),
    /// A new state, id `t`, to evaluate.
    New(u32),
}

/// The shared start of both width stages' successor loops: applies `o` to `cur` (node `id`)
/// into `next`, progresses the landmarks accepted on the path when `lm` is given (into
/// `acc_next`, `lw` words per node in `accepted`), registers the state and tests the goal.
#[allow(clippy::too_many_arguments)]
fn generate(
    task: &Task,
    succ: &SuccessorGenerator,
    lm: Option<&LandmarkCount>,
    sp: &mut Space,
    st: &mut SearchStats,
    (accepted, acc_next, lw): (&mut Vec<u64>, &mut [u64], usize),
    id: u32,
    o: crate::task::OpId,
    cur: &[u64],
    next: &mut [u64],
) -> Generated {
    succ.apply(task, o, cur, next);
    st.generated += 1;
    let ng = sp.g[id as usize].saturating_add(task.ops[o as usize].cost);
    if let Some(lm) = lm {
        let pa = id as usize * lw;
        lm.progress(Some(&accepted[pa..pa + lw]), next, acc_next);
    }
    let (t, new) = sp.insert(next, id, o, ng);
    if !record_accepted(accepted, lw, t, new, acc_next) {
        return Generated::Known;
    }
    if task.is_goal(next) {
        st.states = sp.reg.len() as u64;
        return Generated::Goal(SearchOutcome::Plan(sp.plan(t), ng));
    }
    Generated::New(t)
}

fn key(a: u64, b: u64) -> u64 {
    (a.min(u32::MAX as u64) << 32) | b.min(u32::MAX as u64)
}

/// What the width search counts down: goal atoms not yet true (`#g`), or the landmark count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Measure {
    Goals,
    Landmarks,
}

/// BFWS ordered by (novelty in (`m`, `#r`), `m`) where `m` is the [`Measure`]; with `prune`,
/// states of novelty above 2 are dropped and `Exhausted` means only that no unpruned state
/// is left.
fn width(
    task: &Task,
    succ: &SuccessorGenerator,
    limits: &Limits,
    measure: Measure,
    prune: bool,
) -> (SearchOutcome, SearchStats) {
    let mut ff = Heuristic::new(task, HeuristicKind::Ff, CostMode::Unit);
    let lm = (measure == Measure::Landmarks).then(|| LandmarkCount::with_options(task, Options::SIMPLE));
    let lw = lm.as_ref().map_or(0, LandmarkCount::words);
    let mut accepted: Vec<u64> = Vec::new();
    let mut acc_next = vec![0u64; lw];
    let mut sp = Space::new(task);
    let mut st = SearchStats::default();
    let mut nov = Novelty::new(task.fact_names.len(), 2);
    let mut plans =
        Plans { atoms: Vec::new(), start: vec![0], plan: Vec::new(), r: Vec::new(), off: Vec::new(), done: Vec::new() };
    let mut gc: Vec<u32> = Vec::new();
    let mut part: Vec<u64> = Vec::new();
    let mut sub = Vec::new();

    let s0 = task.init_state();
    sp.insert(&s0, u32::MAX, u32::MAX, 0);
    if task.is_goal(&s0) {
        st.states = 1;
        st.initial_h = Some(0);
        return (SearchOutcome::Plan(Vec::new(), 0), st);
    }
    let h0 = ff.relaxed_plan_facts(&s0, &mut sub);
    st.evaluated += 1;
    st.initial_h = Some(h0);
    if h0 == INF {
        st.dead_ends += 1;
        st.states = 1;
        return (SearchOutcome::Exhausted, st);
    }
    plans.fresh(&sub);
    let g0 = match &lm {
        None => goal_count(task, &s0),
        Some(lm) => {
            accepted.resize(lw, 0);
            lm.progress(None, &s0, &mut accepted[..lw]);
            lm.eval(task, &s0, &accepted[..lw], None).min(u32::MAX as u64) as u32
        }
    };
    gc.push(g0);
    part.push(key(g0 as u64, 0));
    nov.eval(part[0], &s0, None);
    let mut open: Heap<u32> = Heap::new();
    open.push(1, g0 as u64, 0);
    let (mut cur, mut next, mut ops) = (s0.clone(), s0.clone(), Vec::new());
    let mut iter = 0u64;
    while let Some(id) = open.pop() {
        iter += 1;
        let extra = || {
            open.bytes()
                + plans.bytes()
                + nov.bytes()
                + gc.capacity() * 4
                + part.capacity() * 8
                + accepted.capacity() * 8
        };
        if let Some(out) = sp.limit_reached(limits, &mut st, iter.is_multiple_of(CHECK_EVERY), extra) {
            return (out, st);
        }
        st.expanded += 1;
        let pid = id as usize;
        cur.copy_from_slice(sp.reg.get(id));
        succ.applicable(task, &cur, &mut ops);
        for &o in &ops {
            let acc = (&mut accepted, &mut acc_next[..], lw);
            let t = match generate(task, succ, lm.as_ref(), &mut sp, &mut st, acc, id, o, &cur, &mut next) {
                Generated::Known => continue,
                Generated::Goal(out) => return (out, st),
                Generated::New(t) => t,
            };
            let gt = match &lm {
                None => goal_count(task, &next),
                Some(lm) => lm.eval(task, &next, &acc_next, None).min(u32::MAX as u64) as u32,
            };
            let r = if gt < gc[pid] {
                let h = ff.relaxed_plan_facts(&next, &mut sub);
                st.evaluated += 1;
                if h == INF {
                    st.dead_ends += 1;
                    plans.none();
                    gc.push(gt);
                    part.push(u64::MAX);
                    continue;
                }
                plans.fresh(&sub);
                0
            } else {
                plans.inherit(pid, made_true(&cur, &next))
            };
            let k = key(gt as u64, r as u64);
            let w = nov.eval(k, &next, (k == part[pid]).then_some(&cur[..]));
            gc.push(gt);
            part.push(k);
            if w == BEYOND && prune {
                continue;
            }
            open.push(w as u64, gt as u64, t);
        }
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}

/// The complete fallback: no pruning, ordered by (novelty in (`hL`, `hFF`), `hL`, `hFF`).
fn landmarks_ff(task: &Task, succ: &SuccessorGenerator, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let mut ff = Heuristic::new(task, HeuristicKind::Ff, CostMode::Unit);
    let lm = LandmarkCount::with_options(task, Options::SIMPLE);
    let lw = lm.words();
    let mut sp = Space::new(task);
    let mut st = SearchStats::default();
    let mut nov = Novelty::new(task.fact_names.len(), 2);
    let mut accepted: Vec<u64> = vec![0; lw];
    let mut part: Vec<u64> = Vec::new();
    let mut acc_next = vec![0u64; lw];

    let s0 = task.init_state();
    sp.insert(&s0, u32::MAX, u32::MAX, 0);
    if task.is_goal(&s0) {
        st.states = 1;
        st.initial_h = Some(0);
        return (SearchOutcome::Plan(Vec::new(), 0), st);
    }
    lm.progress(None, &s0, &mut accepted[..lw]);
    let hf0 = ff.eval(task, &s0, None);
    st.evaluated += 1;
    st.initial_h = Some(hf0);
    if hf0 == INF {
        st.dead_ends += 1;
        st.states = 1;
        return (SearchOutcome::Exhausted, st);
    }
    let hl0 = lm.eval(task, &s0, &accepted[..lw], None);
    part.push(key(hl0, hf0));
    nov.eval(part[0], &s0, None);
    let mut open: Heap<u32> = Heap::new();
    open.push(key(1, hl0), hf0, 0);
    let (mut cur, mut next, mut ops) = (s0.clone(), s0.clone(), Vec::new());
    let mut iter = 0u64;
    while let Some(id) = open.pop() {
        iter += 1;
        let extra = || open.bytes() + nov.bytes() + accepted.capacity() * 8 + part.capacity() * 8;
        if let Some(out) = sp.limit_reached(limits, &mut st, iter.is_multiple_of(CHECK_EVERY), extra) {
            return (out, st);
        }
        st.expanded += 1;
        let pid = id as usize;
        cur.copy_from_slice(sp.reg.get(id));
        succ.applicable(task, &cur, &mut ops);
        for &o in &ops {
            let acc = (&mut accepted, &mut acc_next[..], lw);
            let t = match generate(task, succ, Some(&lm), &mut sp, &mut st, acc, id, o, &cur, &mut next) {
                Generated::Known => continue,
                Generated::Goal(out) => return (out, st),
                Generated::New(t) => t,
            };
            let hf = ff.eval(task, &next, None);
            st.evaluated += 1;
            if hf == INF {
                st.dead_ends += 1;
                part.push(u64::MAX);
                continue;
            }
            let hl = lm.eval(task, &next, &acc_next, None);
            let k = key(hl, hf);
            let w = nov.eval(k, &next, (k == part[pid]).then_some(&cur[..]));
            part.push(k);
            open.push(key(w as u64, hl), hf, t);
        }
    }
    st.states = sp.reg.len() as u64;
    (SearchOutcome::Exhausted, st)
}
