//! The planner facade: domain + problem → plan, proof of unsolvability with reasons, or the
//! limit that stopped the search. What the CLI and the interpreter call.
//!
//! Pipeline: [`normalize`](crate::normalize) → [`ground`](crate::ground) → relaxed
//! reachability check (unreachable goal ⇒ explained at once) → [`search`](crate::search) →
//! plan shortening (action elimination, then a bounded A* pass that only accepts cheaper
//! plans) → IPC output.

use crate::ast::{Domain, Problem};
use crate::explain::{self, Explanation};
use crate::heuristic::{CostMode, Heuristic, HeuristicKind};
use crate::limits::Limits;
pub use crate::limits::{Budget, Limit};
pub use crate::normalize::PlannerError;
/// Planning from source text lives in [`crate::pipeline`]; re-exported here for callers that
/// look for it beside [`plan`].
pub use crate::pipeline::{plan_sources, SourcesError};
pub use crate::search::SearchKind;
use crate::search::{SearchOutcome, SearchParams, SearchStats};
use crate::sexpr::Checkpoints;
use crate::task::{OpId, Task};
use serde::Serialize;
use std::fmt;
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct PlannerConfig {
    pub search: SearchKind,
    pub heuristic: HeuristicKind,
    /// Weight of h in weighted A*.
    pub weight: u32,
    /// Helpful actions as preferred operators (greedy searches with FF).
    pub preferred: bool,
    /// After a greedy search, shorten the plan (action elimination + a bounded uniform-cost
    /// pass that only accepts cheaper plans).
    pub improve: bool,
    /// Before a greedy search, a breadth-first (uniform-cost) search within this budget:
    /// optimal plans on small tasks (ProDG-sized: 10-disk hanoi has 59049 states) at a bounded
    /// price on large ones. A budget of work, not of time, so the result does not depend on
    /// how busy the machine is.
    pub optimal_prepass: Option<Budget>,
    pub time_limit: Option<Duration>,
    pub max_states: Option<usize>,
    /// Bytes the search may hold (states, open lists), counted by capacity. Plan for growth
    /// beyond it: a vector that doubles at the last checkpoint may reach twice this.
    pub max_memory: Option<usize>,
    pub cancel: Option<crate::limits::Cancel>,
}

impl PlannerConfig {
    /// The heuristic a search gets when none is chosen: h_max for A* (admissible, so its plans
    /// are optimal), FF for the others (informative, not admissible).
    pub fn default_heuristic(search: SearchKind) -> HeuristicKind {
        match search {
            SearchKind::Astar => HeuristicKind::Max,
            SearchKind::Gbfs
            | SearchKind::LazyGbfs
            | SearchKind::Wastar
            | SearchKind::Lama
            | SearchKind::Bfws
            | SearchKind::Portfolio => HeuristicKind::Ff,
        }
    }

    /// The default configuration with `search` and its [default heuristic](Self::default_heuristic).
    pub fn for_search(search: SearchKind) -> Self {
        PlannerConfig { search, heuristic: Self::default_heuristic(search), ..PlannerConfig::default() }
    }
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            search: SearchKind::Portfolio,
            heuristic: HeuristicKind::Ff,
            weight: 2,
            preferred: true,
            improve: true,
            optimal_prepass: Some(Budget::PREPASS),
            time_limit: None,
            max_states: None,
            max_memory: None,
            cancel: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct PlanStep {
    pub action: String,
    pub args: Vec<String>,
}

impl fmt::Display for PlanStep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}", self.action)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        write!(f, ")")
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Plan {
    pub steps: Vec<PlanStep>,
    pub cost: u64,
    /// No metric: the cost is the number of steps.
    pub unit_cost: bool,
}

impl fmt::Display for Plan {
    /// IPC format: one `(action args)` per line, then `; cost = N (unit cost)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for s in &self.steps {
            writeln!(f, "{s}")?;
        }
        let kind = if self.unit_cost { "unit cost" } else { "general cost" };
        writeln!(f, "; cost = {} ({kind})", self.cost)
    }
}

#[derive(Clone, Debug, Serialize)]
#[serde(tag = "status", rename_all = "kebab-case")]
pub enum Outcome {
    Solved(Plan),
    Unsolvable(Explanation),
    LimitReached { limit: Limit },
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Stats {
    /// Parse + check, when planning from sources ([`plan_sources`]); 0 otherwise.
    pub parse_ms: f64,
    pub normalize_ms: f64,
    /// Time of an optimal pre-pass that hit its state budget (0 when it decided the task).
    pub prepass_ms: f64,
    pub ground_ms: f64,
    pub improve_ms: f64,
    pub total_ms: f64,
    pub reachable_atoms: usize,
    pub facts: usize,
    pub operators: usize,
    /// The main search's own counters (its `search_ms` included), flattened into the JSON.
    #[serde(flatten)]
    pub search: SearchStats,
    pub expansions_per_s: f64,
    /// Length of the plan the search found, before shortening.
    pub raw_plan_length: Option<usize>,
}

#[derive(Clone, Debug, Serialize)]
pub struct PlanResult {
    pub outcome: Outcome,
    pub stats: Stats,
}

pub fn plan(domain: &Domain, problem: &Problem, config: &PlannerConfig) -> Result<PlanResult, PlannerError> {
    let t0 = Instant::now();
    let limits = run_limits(config, t0);
    plan_within(domain, problem, config, t0, &limits, &Checkpoints::new(&limits))
}

/// The limits of a run that started at `t0`: the time limit counts from there.
pub(crate) fn run_limits(config: &PlannerConfig, t0: Instant) -> Limits {
    Limits {
        deadline: config.time_limit.and_then(|d| Limits::deadline_after(t0, d)),
        max_states: config.max_states,
        max_generated: None,
        max_bytes: config.max_memory,
        cancel: config.cancel.clone(),
    }
}

/// [`plan`] for a run that started at `t0` under `limits` (its deadline counted from `t0`,
/// which may be before parsing); normalization checks them at `cp`'s checkpoints, grounding and
/// search at their own.
pub(crate) fn plan_within(
    domain: &Domain,
    problem: &Problem,
    config: &PlannerConfig,
    t0: Instant,
    limits: &Limits,
    cp: &Checkpoints,
) -> Result<PlanResult, PlannerError> {
    let tn = Instant::now();
    let norm = crate::normalize::normalize_within(domain, problem, cp);
    let mut stats = Stats { normalize_ms: ms(tn), ..Stats::default() };
    // A normalization cut short may also have failed on what it did not get to: the limit is
    // the answer either way.
    if let Some(limit) = cp.reached() {
        stats.total_ms = ms(t0);
        return Ok(PlanResult { outcome: Outcome::LimitReached { limit }, stats });
    }
    let norm = norm?;
    let t1 = Instant::now();
    let limits = limits.clone();
    let grounded = match crate::ground::ground_with(&norm, &limits) {
        Ok(g) => g,
        Err(crate::ground::GroundError::Input(e)) => return Err(e),
        Err(crate::ground::GroundError::Limit(limit)) => {
            stats.ground_ms = ms(t1);
            stats.total_ms = ms(t0);
            return Ok(PlanResult { outcome: Outcome::LimitReached { limit }, stats });
        }
    };
    stats.ground_ms = ms(t1);
    // One memory limit for the whole run: the search gets what grounding left of it.
    let limits = Limits { max_bytes: limits.max_bytes.map(|m| m.saturating_sub(grounded.stats.bytes)), ..limits };
    // Grounding may have ended just past a limit: say so before building heuristics on it.
    if let Some(limit) = limits.check_bytes(0) {
        stats.total_ms = ms(t0);
        return Ok(PlanResult { outcome: Outcome::LimitReached { limit }, stats });
    }
    let task = &grounded.task;
    stats.reachable_atoms = grounded.stats.reachable_atoms;
    stats.facts = task.fact_names.len();
    stats.operators = task.ops.len();

    // Relaxed reachability first: an unreachable goal needs no search, and gets reasons.
    let mut hmax = Heuristic::new(task, HeuristicKind::Max, CostMode::Unit);
    // A goal that grounding already decided false (a static or never-reached atom) has no
    // relaxed goal facts left: check it explicitly.
    let goal_false = task.goal.formula == Some(crate::task::GFormula::False);
    if goal_false || !hmax.relaxed_reachable(&task.init_state()) {
        hmax.explore_all(&task.init_state());
        let ex = explain::relaxed(&norm, &grounded, hmax.fact_costs());
        stats.total_ms = ms(t0);
        return Ok(PlanResult { outcome: Outcome::Unsolvable(ex), stats });
    }
    drop(hmax);

    let params = SearchParams {
        kind: config.search,
        heuristic: config.heuristic,
        weight: config.weight.max(1) as u64,
        preferred: config.preferred,
        bound: None,
    };
    let greedy = matches!(
        config.search,
        SearchKind::Gbfs | SearchKind::LazyGbfs | SearchKind::Lama | SearchKind::Bfws | SearchKind::Portfolio
    );
    let mut pre_out = None;
    // The budget the pre-pass ran out of, when it did: the bounded search of `improve` can then
    // find nothing within it.
    let mut prepass_spent = None;
    if let (true, Some(budget)) = (greedy, config.optimal_prepass) {
        let blind = SearchParams {
            kind: SearchKind::Astar,
            heuristic: HeuristicKind::Blind,
            weight: 1,
            preferred: false,
            bound: None,
        };
        let (out, sst) = crate::search::search(task, &blind, &budget.within(&limits));
        match out {
            // Its own budget ran out (not the caller's deadline, not a cancellation): go greedy.
            // A caller's state limit below the budget ends the greedy search too, and says so.
            SearchOutcome::Limit(Limit::States | Limit::Generated) => {
                stats.prepass_ms = sst.search_ms;
                prepass_spent = Some(budget);
            }
            out => pre_out = Some((out, sst)),
        }
    }
    // A plan from the pre-pass is optimal: nothing to shorten.
    let decided_by_prepass = pre_out.is_some();
    let (out, sst) = match pre_out {
        Some(x) => x,
        None => crate::search::search(task, &params, &limits),
    };
    add_search_stats(&mut stats, &sst);
    let outcome = match out {
        SearchOutcome::Plan(ops, _) => {
            stats.raw_plan_length = Some(ops.len());
            let t2 = Instant::now();
            let optimal =
                matches!(config.search, SearchKind::Astar) && config.heuristic.admissible() || decided_by_prepass;
            let ops = if config.improve && !optimal { improve(task, ops, &limits, &stats, prepass_spent) } else { ops };
            stats.improve_ms = ms(t2);
            Outcome::Solved(to_plan(task, &ops))
        }
        SearchOutcome::Exhausted => Outcome::Unsolvable(explain::exhausted(sst.states)),
        SearchOutcome::Limit(l) => Outcome::LimitReached { limit: l },
    };
    stats.total_ms = ms(t0);
    Ok(PlanResult { outcome, stats })
}

fn add_search_stats(stats: &mut Stats, s: &SearchStats) {
    stats.search = s.clone();
    stats.expansions_per_s = if s.search_ms > 0.0 { s.expanded as f64 / (s.search_ms / 1e3) } else { 0.0 };
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

pub fn plan_cost(task: &Task, ops: &[OpId]) -> u64 {
    ops.iter().fold(0u64, |c, &o| c.saturating_add(task.ops[o as usize].cost))
}

/// Shortens a plan: greedy action elimination, then a uniform-cost search bounded by the plan's
/// cost (only cheaper plans survive), with a work budget scaled to the search so far (blind
/// search is cheap per state; h_max costs more than it prunes here).
///
/// That search is left out when the optimal pre-pass ran out of a budget at least as large in
/// both counts (`prepass_spent`): both are blind uniform-cost searches from the initial state
/// that store and count every successor alike, and the bound only keeps successors at or above
/// it out of the open list, which are expanded after every cheaper one anyway. So the bounded
/// search expands a prefix of what the pre-pass expanded without reaching a goal, or has
/// expanded every state cheaper than the plan (then no cheaper plan exists).
fn improve(task: &Task, ops: Vec<OpId>, limits: &Limits, stats: &Stats, prepass_spent: Option<Budget>) -> Vec<OpId> {
    let mut best = crate::search::plan_tools::eliminate_actions(task, &ops);
    let cost = plan_cost(task, &best);
    let budget = Budget {
        states: (stats.search.states as usize * 4).clamp(20_000, 200_000),
        generated: (stats.search.generated * 2).clamp(100_000, 2_000_000),
    };
    if prepass_spent.is_some_and(|p| budget.states <= p.states && budget.generated <= p.generated) {
        return best;
    }
    let params = SearchParams {
        kind: SearchKind::Astar,
        heuristic: HeuristicKind::Blind,
        weight: 1,
        preferred: false,
        bound: Some(cost),
    };
    if let (SearchOutcome::Plan(p, c), _) = crate::search::search(task, &params, &budget.within(limits)) {
        if c < cost {
            best = crate::search::plan_tools::eliminate_actions(task, &p);
        }
    }
    best
}

fn to_plan(task: &Task, ops: &[OpId]) -> Plan {
    let steps = ops
        .iter()
        .filter(|&&o| !task.is_synthetic(o))
        .map(|&o| {
            let op = &task.ops[o as usize];
            PlanStep {
                action: task.schema_names[op.schema as usize].clone(),
                args: op.args.iter().map(|&a| task.objects[a as usize].clone()).collect(),
            }
        })
        .collect::<Vec<_>>();
    let cost = if task.unit_cost { steps.len() as u64 } else { plan_cost(task, ops) };
    Plan { steps, cost, unit_cost: task.unit_cost }
}
