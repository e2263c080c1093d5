//! State evaluators: FF (with helpful actions), h_add, h_max, goal count and blind; the
//! [landmark count](landmarks) keeps per-node state and is driven by its search.
//! [`INF`] marks a dead end; only the relaxation-based ones detect them, and soundly. Finite
//! values saturate at [`MAX_FINITE`], whatever the costs.

pub mod landmarks;
pub mod relaxed;

use crate::task::{bit, OpId, Task};
use relaxed::{Combine, Exploration, RelaxedTask};
pub use relaxed::{CostMode, INF, MAX_FINITE};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HeuristicKind {
    #[default]
    Ff,
    Add,
    Max,
    GoalCount,
    Blind,
}

impl HeuristicKind {
    /// Every heuristic, in the order `--help` lists them; [`HeuristicKind::name`] is the
    /// spelling every front end takes.
    pub const ALL: [HeuristicKind; 5] =
        [HeuristicKind::Ff, HeuristicKind::Add, HeuristicKind::Max, HeuristicKind::GoalCount, HeuristicKind::Blind];

    pub fn name(self) -> &'static str {
        match self {
            HeuristicKind::Ff => "ff",
            HeuristicKind::Add => "add",
            HeuristicKind::Max => "max",
            HeuristicKind::GoalCount => "goalcount",
            HeuristicKind::Blind => "blind",
        }
    }

    /// One line for `--help`.
    pub fn about(self) -> &'static str {
        match self {
            HeuristicKind::Ff => "FF, with helpful actions (the default)",
            HeuristicKind::Add => "h_add",
            HeuristicKind::Max => "h_max (admissible; the default for astar)",
            HeuristicKind::GoalCount => "Goal atoms not yet true",
            HeuristicKind::Blind => "0 at the goal, else the cheapest action's cost (admissible)",
        }
    }

    /// The name, or one of its aliases (`hadd`, `hmax`, `goal-count`), any case.
    pub fn parse(s: &str) -> Option<HeuristicKind> {
        Some(match s.to_ascii_lowercase().as_str() {
            "ff" => HeuristicKind::Ff,
            "add" | "hadd" => HeuristicKind::Add,
            "max" | "hmax" => HeuristicKind::Max,
            "goalcount" | "goal-count" => HeuristicKind::GoalCount,
            "blind" => HeuristicKind::Blind,
            _ => return None,
        })
    }

    /// Admissible: safe for optimal A*.
    pub fn admissible(self) -> bool {
        matches!(self, HeuristicKind::Max | HeuristicKind::Blind)
    }
}

impl std::str::FromStr for HeuristicKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        HeuristicKind::parse(s).ok_or_else(|| {
            let names: Vec<&str> = HeuristicKind::ALL.iter().map(|k| k.name()).collect();
            format!("unknown heuristic `{s}` ({})", names.join(", "))
        })
    }
}

pub struct Heuristic {
    kind: HeuristicKind,
    rt: RelaxedTask,
    ex: Exploration,
    min_cost: u64,
}

impl Heuristic {
    pub fn new(task: &Task, kind: HeuristicKind, mode: CostMode) -> Heuristic {
        let rt = RelaxedTask::new(task, mode);
        let ex = Exploration::new(&rt, task.ops.len());
        let min_cost = match mode {
            CostMode::Unit => 1,
            CostMode::Real => task.ops.iter().map(|o| o.cost).min().unwrap_or(0),
        };
        Heuristic { kind, rt, ex, min_cost }
    }

    /// (relaxed operators, precondition entries, facts).
    pub fn relaxed_size(&self) -> (usize, usize, usize) {
        self.rt.size()
    }

    pub fn kind(&self) -> HeuristicKind {
        self.kind
    }

    /// h(s), or [`INF`] for a proven dead end; helpful actions into `pref` (FF only).
    pub fn eval(&mut self, task: &Task, s: &[u64], pref: Option<&mut Vec<OpId>>) -> u64 {
        match self.kind {
            HeuristicKind::Ff => {
                let h = self.ex.explore(&self.rt, s, Combine::Add);
                if h == INF || h == 0 {
                    return h;
                }
                self.ex.relaxed_plan(&self.rt, s, pref)
            }
            HeuristicKind::Add => self.ex.explore(&self.rt, s, Combine::Add),
            HeuristicKind::Max => self.ex.explore(&self.rt, s, Combine::Max),
            HeuristicKind::GoalCount => {
                let g = &task.goal;
                let mut n =
                    g.pos.iter().filter(|&&f| !bit(s, f)).count() + g.neg.iter().filter(|&&f| bit(s, f)).count();
                if n == 0 && !task.is_goal(s) {
                    n = 1;
                }
                n as u64
            }
            HeuristicKind::Blind => {
                if task.is_goal(s) {
                    0
                } else {
                    self.min_cost
                }
            }
        }
    }

    /// FF's relaxed plan from `s` (unit or real costs as built), whatever this heuristic's
    /// kind: its cost ([`INF`] for a proven dead end) and, into `subgoals` (sorted), the task
    /// facts false in `s` it achieves (width-based search counts them on the way).
    pub fn relaxed_plan_facts(&mut self, s: &[u64], subgoals: &mut Vec<crate::task::FactId>) -> u64 {
        subgoals.clear();
        let h = self.ex.explore(&self.rt, s, Combine::Add);
        if h == INF || h == 0 {
            return h;
        }
        self.ex.relaxed_plan_with(&self.rt, s, None, Some(subgoals))
    }

    /// Whether the goal is reachable from `s` in the delete relaxation.
    pub fn relaxed_reachable(&mut self, s: &[u64]) -> bool {
        self.ex.explore(&self.rt, s, Combine::Max) != INF
    }

    /// Relaxed exploration of everything reachable from `s` (see [`fact_costs`](Self::fact_costs)).
    pub fn explore_all(&mut self, s: &[u64]) {
        self.ex.explore_all(&self.rt, s);
    }

    /// The h_max cost of every fact from the last exploration (INF = unreached).
    pub fn fact_costs(&self) -> &[u64] {
        &self.ex.fact_cost
    }
}
