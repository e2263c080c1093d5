//! Forward state-space search over the ground [`Task`]: eager best-first (greedy, A*,
//! weighted A*) and lazy greedy best-first, with FF's helpful actions as preferred operators
//! in a boosted dual queue (as Fast Downward does), and LAMA's first iteration (FF and the
//! landmark count alternating, `lama`), and best-first width search (`bfws`: novelty pruning,
//! then landmarks and FF with novelty). Ties are broken by insertion order, so
//! runs are deterministic. The default's later stages leave out the operators that
//! [`prune`] proves to lead only to dead ends. [`Limits`] (time, stored states, generated
//! successors, memory, cancellation) are checked every few hundred expansions.

mod bfs;
pub mod bfws;
mod eager;
mod lama;
mod lazy;
mod masks;
pub mod novelty;
pub mod open;
pub mod plan_tools;
pub mod prune;
pub mod registry;
pub mod succ;

use crate::heuristic::HeuristicKind;
pub use crate::limits::{Limit, Limits, Usage};
use crate::task::{OpId, Task};
use registry::{StateId, StateRegistry};
use serde::{Deserialize, Serialize};
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SearchKind {
    /// Eager greedy best-first search.
    Gbfs,
    /// Lazy greedy best-first search (deferred evaluation).
    LazyGbfs,
    Astar,
    /// Weighted A* (f = g + w·h).
    Wastar,
    /// LAMA's first iteration: lazy greedy search alternating FF and the landmark count.
    Lama,
    /// Dual-BFWS: best-first width search with novelty pruning over goal count and
    /// relaxed-plan atoms, then landmarks and FF with novelty (`search/bfws.rs`).
    Bfws,
    /// Lazy greedy FF within [`PORTFOLIO_LAZY`] work, [`Lama`](SearchKind::Lama) within
    /// [`PORTFOLIO_LAMA`], the width-based stages of [`PORTFOLIO_WIDTH`], then
    /// [`Lama`](SearchKind::Lama) with what is left of the limits:
    /// the default. The stages after the first leave out the operators
    /// [`prune::dead_end_ops`] proves useless.
    #[default]
    Portfolio,
}

/// The first stage of [`SearchKind::Portfolio`]: a budget of work, so that the outcome does
/// not depend on how busy the machine is. The default lazy FF solves most corpus tasks it
/// solves at all within it (blocks-typed p14, the one the landmark search misses at 10 s,
/// takes 7k successors); past it the landmark search takes over after well under a second.
pub const PORTFOLIO_LAZY: crate::limits::Budget = crate::limits::Budget { states: 50_000, generated: 50_000 };

/// The second stage of [`SearchKind::Portfolio`]: LAMA (RHW landmarks) within this budget of
/// work, before the width-based stages. With lama-first's preferred operators (FF's helpful
/// actions alone) it solves the corpus tasks that outlast lazy FF and that the width stages
/// spend most of 10 s on, within 10k successors: satellite p16 8.9k, blocks-typed p13 2.5k,
/// p15 4.5k (chosen on those three corpus tasks, so the corpus measurement is in-sample for it).
/// Where it decides nothing it costs about a second before the width stages.
pub const PORTFOLIO_LAMA: crate::limits::Budget = crate::limits::Budget { states: 20_000, generated: 20_000 };

/// The width-based stages of [`SearchKind::Portfolio`], between lazy FF and LAMA, each within
/// its budget of work: the landmark-count width search (the depots and driverlog tasks LAMA
/// takes 2-7 s on come out within 0.2-3 s, driverlog p15 within 430k successors), then
/// landmarks and FF with novelty (blocks-typed p13, which LAMA misses at 10 s, within 55k
/// successors; FF on every successor makes it the dearer one per successor). Where they
/// decide nothing they cost a few seconds on the project's 2-core machine: blocks-typed p15,
/// which LAMA alone solved at 8.6 s, is lost to them.
pub const PORTFOLIO_WIDTH: [(bfws::Stage, Option<crate::limits::Budget>); 2] = [
    (bfws::Stage::Landmarks, Some(crate::limits::Budget { states: 450_000, generated: 450_000 })),
    (bfws::Stage::LandmarksFf, Some(crate::limits::Budget { states: 60_000, generated: 60_000 })),
];

impl SearchKind {
    /// Every search, in the order `--help` lists them; [`SearchKind::name`] is the spelling
    /// every front end takes (the CLI's `--search`, Python's `search=`).
    pub const ALL: [SearchKind; 7] = [
        SearchKind::Portfolio,
        SearchKind::LazyGbfs,
        SearchKind::Gbfs,
        SearchKind::Astar,
        SearchKind::Wastar,
        SearchKind::Lama,
        SearchKind::Bfws,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SearchKind::Gbfs => "gbfs",
            SearchKind::LazyGbfs => "lazy-gbfs",
            SearchKind::Astar => "astar",
            SearchKind::Wastar => "wastar",
            SearchKind::Lama => "lama",
            SearchKind::Bfws => "bfws",
            SearchKind::Portfolio => "portfolio",
        }
    }

    /// One line for `--help`.
    pub fn about(self) -> &'static str {
        match self {
            SearchKind::Gbfs => "Eager greedy best-first search",
            SearchKind::LazyGbfs => "Lazy greedy best-first search",
            SearchKind::Astar => "A* (optimal with an admissible heuristic: max or blind)",
            SearchKind::Wastar => "Weighted A* (see --weight)",
            SearchKind::Lama => "LAMA's first iteration: lazy greedy, FF and landmarks (ignores --heuristic)",
            SearchKind::Bfws => "Dual-BFWS: width search by novelty, then landmarks + FF (ignores --heuristic)",
            SearchKind::Portfolio => "lazy-gbfs, lama, then bfws stages, within work budgets, then lama (the default)",
        }
    }

    /// The name, or one of its aliases (`lazy`, `greedy`, `a*`, ...), any case.
    pub fn parse(s: &str) -> Option<SearchKind> {
        Some(match s.to_ascii_lowercase().as_str() {
            "gbfs" | "eager-gbfs" | "greedy" => SearchKind::Gbfs,
            "lazy-gbfs" | "lazy" => SearchKind::LazyGbfs,
            "astar" | "a*" => SearchKind::Astar,
            "wastar" | "wa*" => SearchKind::Wastar,
            "lama" | "lama-first" | "lazy-lm-ff" => SearchKind::Lama,
            "bfws" | "dual-bfws" => SearchKind::Bfws,
            "portfolio" => SearchKind::Portfolio,
            _ => return None,
        })
    }
}

impl std::str::FromStr for SearchKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SearchKind::parse(s).ok_or_else(|| {
            let names: Vec<&str> = SearchKind::ALL.iter().map(|k| k.name()).collect();
            format!("unknown search `{s}` ({})", names.join(", "))
        })
    }
}

pub struct SearchParams {
    pub kind: SearchKind,
    pub heuristic: HeuristicKind,
    pub weight: u64,
    pub preferred: bool,
    /// Prune nodes with g + h ≥ bound (plan improvement).
    pub bound: Option<u64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SearchOutcome {
    Plan(Vec<OpId>, u64),
    /// Every state reachable (and not a proven dead end) was expanded: no plan exists
    /// (within the bound, when one is set).
    Exhausted,
    Limit(Limit),
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct SearchStats {
    pub expanded: u64,
    pub generated: u64,
    pub evaluated: u64,
    pub dead_ends: u64,
    pub states: u64,
    pub initial_h: Option<u64>,
    /// Wall-clock time of the search.
    pub search_ms: f64,
    /// CPU time of the search's thread (0 where the platform has no thread clock): what Fast
    /// Downward's "Search time" measures (process CPU time, one thread), so that expansions
    /// per second compare on the same clock on a machine whose other load stretches the wall.
    pub search_cpu_ms: f64,
}

pub fn search(task: &Task, params: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let t0 = Instant::now();
    let c0 = thread_cpu_ms();
    let (out, mut stats) = match params.kind {
        SearchKind::LazyGbfs => lazy::run(task, params, limits),
        SearchKind::Lama => lama::run(task, params, limits),
        SearchKind::Bfws => bfws::run(task, limits),
        SearchKind::Portfolio => portfolio(task, params, limits),
        SearchKind::Astar if params.heuristic == HeuristicKind::Blind && task.unit_cost => {
            bfs::run(task, params, limits)
        }
        _ => eager::run(task, params, limits),
    };
    stats.search_ms = t0.elapsed().as_secs_f64() * 1e3;
    stats.search_cpu_ms = thread_cpu_ms() - c0;
    (out, stats)
}

/// CPU time the calling thread has used, in ms; 0 where there is no thread clock.
fn thread_cpu_ms() -> f64 {
    #[cfg(unix)]
    {
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: `ts` is a valid, writable timespec; the call only writes it.
        if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0 {
            return ts.tv_sec as f64 * 1e3 + ts.tv_nsec as f64 / 1e6;
        }
    }
    0.0
}

/// [`SearchKind::Portfolio`]: lazy FF within [`PORTFOLIO_LAZY`]; when that budget (not the
/// caller's) runs out, LAMA within [`PORTFOLIO_LAMA`], the width-based stages of
/// [`PORTFOLIO_WIDTH`], then LAMA with the
/// caller's limits and RHW-style landmarks (as `--search lama`), each later stage with the
/// successors already generated taken off them and without the operators of
/// [`prune::dead_end_ops`] (sound: no plan uses one, so a stage finds what it would find with
/// them, and an exhausted stage still proves the task unsolvable). The statistics add up the
/// stages.
fn portfolio(task: &Task, params: &SearchParams, limits: &Limits) -> (SearchOutcome, SearchStats) {
    let first = SearchParams { kind: SearchKind::LazyGbfs, heuristic: HeuristicKind::Ff, ..*params };
    let (out, s1) = lazy::run(task, &first, &PORTFOLIO_LAZY.within(limits));
    match out {
        SearchOutcome::Limit(l) if !caller_binds(limits, PORTFOLIO_LAZY, l) => {}
        out => return (out, s1),
    }
    // The later stages leave out the operators proven to lead only to dead ends
    // (`search/prune.rs`): an analysis that only the tasks outlasting the first stage pay for.
    let succ = succ::SuccessorGenerator::without(task, &prune::dead_end_ops(task));
    let rhw = crate::heuristic::landmarks::Options::RHW;
    let after_lazy = rest_after(limits, s1.generated);
    let (out, s2) = lama::run_with(task, &succ, params, &PORTFOLIO_LAMA.within(&after_lazy), rhw);
    let st = add_stats(s1, s2);
    match out {
        SearchOutcome::Limit(l) if !caller_binds(&after_lazy, PORTFOLIO_LAMA, l) => {}
        out => return (out, st),
    }
    let (out, s2) = bfws::run_stages(task, &succ, &rest_after(limits, st.generated), &PORTFOLIO_WIDTH);
    let st = add_stats(st, s2);
    if let Some(out) = out {
        return (out, st);
    }
    let (out, s3) = lama::run_with(task, &succ, params, &rest_after(limits, st.generated), rhw);
    (out, add_stats(st, s3))
}

/// Whether limit `l`, which stopped a stage run within `budget.within(limits)`, is the
/// caller's own (then the whole search stops) rather than the stage's budget.
pub(crate) fn caller_binds(limits: &Limits, budget: crate::limits::Budget, l: Limit) -> bool {
    match l {
        Limit::States => limits.max_states.is_some_and(|m| m <= budget.states),
        Limit::Generated => limits.max_generated.is_some_and(|m| m <= budget.generated),
        _ => true,
    }
}

/// The caller's limits for a later stage, less the successors earlier ones generated.
pub(crate) fn rest_after(limits: &Limits, generated: u64) -> Limits {
    Limits { max_generated: limits.max_generated.map(|m| m.saturating_sub(generated)), ..limits.clone() }
}

/// The statistics of two stages run one after the other (the later one's outcome).
pub(crate) fn add_stats(s1: SearchStats, mut s2: SearchStats) -> SearchStats {
    s2.expanded += s1.expanded;
    s2.generated += s1.generated;
    s2.evaluated += s1.evaluated;
    s2.dead_ends += s1.dead_ends;
    s2.states = s2.states.max(s1.states);
    s2.initial_h = s1.initial_h;
    s2
}

/// Per-state search data beside the registry.
pub(crate) struct Space {
    pub reg: StateRegistry,
    pub parent: Vec<StateId>,
    pub op: Vec<OpId>,
    pub g: Vec<u64>,
}

impl Space {
    pub fn new(task: &Task) -> Space {
        Space { reg: StateRegistry::new(task.words()), parent: Vec::new(), op: Vec::new(), g: Vec::new() }
    }

    /// Registers `s`; new states get the given parent data.
    pub fn insert(&mut self, s: &[u64], parent: StateId, op: OpId, g: u64) -> (StateId, bool) {
        self.insert_hashed(s, crate::ground::fx::hash_words(s), parent, op, g)
    }

    pub fn insert_hashed(&mut self, s: &[u64], h: u64, parent: StateId, op: OpId, g: u64) -> (StateId, bool) {
        let (id, new) = self.reg.insert_hashed(s, h);
        if new {
            self.parent.push(parent);
            self.op.push(op);
            self.g.push(g);
        }
        (id, new)
    }

    /// Bytes held by the states and their search data.
    pub fn bytes(&self) -> usize {
        self.reg.bytes() + self.parent.capacity() * 4 + self.op.capacity() * 4 + self.g.capacity() * 8
    }

    /// The usage at a checkpoint, with `extra` bytes the search holds besides.
    pub fn usage(&self, generated: u64, extra: usize) -> Usage {
        Usage { states: self.reg.len(), generated, bytes: self.bytes() + extra }
    }

    /// The limits a search checks before each expansion: the state bound every time, and the
    /// time, memory and cancellation when `check` holds (the search's own period); `extra` is
    /// what the search holds besides this space. On a limit, `st.states` is set for the return.
    pub fn limit_reached(
        &self,
        limits: &Limits,
        st: &mut SearchStats,
        check: bool,
        extra: impl FnOnce() -> usize,
    ) -> Option<SearchOutcome> {
        let l = if limits.states_reached(self.reg.len()) {
            Limit::States
        } else if check {
            limits.check(self.usage(st.generated, extra()))?
        } else {
            return None;
        };
        st.states = self.reg.len() as u64;
        Some(SearchOutcome::Limit(l))
    }

    pub fn plan(&self, mut id: StateId) -> Vec<OpId> {
        let mut ops = Vec::new();
        // Each state is on the path once; the length bound keeps a corrupted parent chain (it
        // took wrapped costs once) a wrong answer the validator catches, never a hang.
        while self.parent[id as usize] != StateId::MAX && ops.len() < self.parent.len() {
            ops.push(self.op[id as usize]);
            id = self.parent[id as usize];
        }
        ops.reverse();
        ops
    }
}
