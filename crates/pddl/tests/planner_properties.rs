//! Properties of the whole planner on small generated tasks (issue 9, item 4): normalize →
//! ground → search under limits never panics, every plan it returns is valid for the
//! independent validator at the cost the planner states, optimal configurations agree on the
//! optimal cost, and no task called unsolvable has a plan.

use pddl::heuristic::HeuristicKind;
use pddl::planner::{plan, Outcome, PlannerConfig, SearchKind};
use pddl::validate::{parse_plan, validate_in};
use pddl::{check_sources, Mode, SourceFile};
use proptest::prelude::*;
use std::fmt::Write;
use std::time::Duration;

/// A literal over an action's parameters (or, with none, over objects): predicate, two
/// argument choices (reduced modulo what is available), polarity.
type Lit = (usize, [usize; 2], bool);

#[derive(Clone, Debug)]
struct Action {
    params: usize,
    pre: Vec<Lit>,
    /// One disjunction of two literals, or none.
    or: Option<(Lit, Lit)>,
    distinct: bool,
    effects: Vec<Lit>,
    when: Option<(Lit, Lit)>,
    cost: Option<u8>,
}

#[derive(Clone, Debug)]
struct Gen {
    arity: Vec<usize>,
    objects: usize,
    actions: Vec<Action>,
    init: Vec<(usize, [usize; 2])>,
    goal: Vec<Lit>,
    metric: bool,
}

/// Mostly positive: negative literals everywhere make most tasks trivially unsolvable.
fn lit() -> impl Strategy<Value = Lit> {
    (0..4usize, [0..3usize, 0..3usize], prop::bool::weighted(0.75))
}

fn action() -> impl Strategy<Value = Action> {
    (
        0..3usize,
        prop::collection::vec(lit(), 0..4),
        prop::option::weighted(0.3, (lit(), lit())),
        prop::bool::weighted(0.2),
        prop::collection::vec(lit(), 1..5),
        prop::option::weighted(0.3, (lit(), lit())),
        prop::option::weighted(0.5, 0..5u8),
    )
        .prop_map(|(params, pre, or, distinct, effects, when, cost)| Action {
            params,
            pre,
            or,
            distinct,
            effects,
            when,
            cost,
        })
}

fn task() -> impl Strategy<Value = Gen> {
    (
        prop::collection::vec(0..3usize, 4),
        1..4usize,
        prop::collection::vec(action(), 1..6),
        prop::collection::vec((0..4usize, [0..3usize, 0..3usize]), 0..8),
        // Positive goals, so that most tasks need steps.
        prop::collection::vec((0..4usize, [0..3usize, 0..3usize], Just(true)), 1..5),
        any::<bool>(),
    )
        .prop_map(|(arity, objects, actions, init, goal, metric)| Gen {
            arity,
            objects,
            actions,
            init,
            goal,
            metric,
        })
}

impl Gen {
    /// `(p1 ?a ?b)` with arguments from `names`; `None` if the predicate needs arguments and
    /// there are none to choose from.
    fn atom(&self, (p, args, _): Lit, names: &[String]) -> Option<String> {
        let p = p % self.arity.len();
        let mut s = format!("(p{p}");
        for a in args.iter().take(self.arity[p]) {
            if names.is_empty() {
                return None;
            }
            write!(s, " {}", names[a % names.len()]).unwrap();
        }
        s.push(')');
        Some(s)
    }

    fn literal(&self, l: Lit, names: &[String]) -> Option<String> {
        let a = self.atom(l, names)?;
        Some(if l.2 { a } else { format!("(not {a})") })
    }

    fn objects(&self) -> Vec<String> {
        (0..self.objects).map(|i| format!("o{i}")).collect()
    }

    fn domain(&self) -> String {
        let mut s = String::from(
            "(define (domain gen) (:requirements :strips :negative-preconditions :disjunctive-preconditions :equality :conditional-effects :action-costs)\n  (:predicates",
        );
        for (p, &n) in self.arity.iter().enumerate() {
            write!(s, " (p{p}").unwrap();
            for i in 0..n {
                write!(s, " ?x{i}").unwrap();
            }
            s.push(')');
        }
        s.push_str(")\n  (:functions (total-cost))\n");
        for (i, a) in self.actions.iter().enumerate() {
            let names: Vec<String> = (0..a.params).map(|j| format!("?v{j}")).collect();
            let mut pre: Vec<String> = a.pre.iter().filter_map(|&l| self.literal(l, &names)).collect();
            if let Some((x, y)) = a.or {
                if let (Some(x), Some(y)) = (self.literal(x, &names), self.literal(y, &names)) {
                    pre.push(format!("(or {x} {y})"));
                }
            }
            if a.distinct && a.params >= 2 {
                pre.push("(not (= ?v0 ?v1))".into());
            }
            let mut eff: Vec<String> = a.effects.iter().filter_map(|&l| self.literal(l, &names)).collect();
            if let Some((c, e)) = a.when {
                if let (Some(c), Some(e)) = (self.literal(c, &names), self.literal(e, &names)) {
                    eff.push(format!("(when {c} {e})"));
                }
            }
            if let Some(c) = a.cost {
                eff.push(format!("(increase (total-cost) {c})"));
            }
            writeln!(
                s,
                "  (:action a{i} :parameters ({}) :precondition (and {}) :effect (and {}))",
                names.join(" "),
                pre.join(" "),
                eff.join(" ")
            )
            .unwrap();
        }
        s.push(')');
        s
    }

    fn problem(&self) -> String {
        let objs = self.objects();
        let init: Vec<String> = self.init.iter().filter_map(|&(p, a)| self.atom((p, a, true), &objs)).collect();
        let goal: Vec<String> = self.goal.iter().filter_map(|&l| self.literal(l, &objs)).collect();
        format!(
            "(define (problem g) (:domain gen) (:objects {}) (:init {}) (:goal (and {})){})",
            objs.join(" "),
            init.join(" "),
            goal.join(" "),
            if self.metric { " (:metric minimize (total-cost))" } else { "" }
        )
    }

    /// The planner and the validator count costs the same way: by the metric's costs when
    /// some action has one, by steps when there is neither. (A metric over a domain without
    /// costs is 0 for the planner, the plan length for the validator: reported, not tested.)
    fn costs_comparable(&self) -> bool {
        self.metric == self.actions.iter().any(|a| a.cost.is_some())
    }
}

fn config(search: SearchKind, heuristic: HeuristicKind) -> PlannerConfig {
    PlannerConfig {
        search,
        heuristic,
        time_limit: Some(Duration::from_secs(10)),
        max_states: Some(20_000),
        max_memory: Some(64 << 20),
        ..PlannerConfig::default()
    }
}

const CONFIGS: [(SearchKind, HeuristicKind); 6] = [
    (SearchKind::LazyGbfs, HeuristicKind::Ff),
    (SearchKind::Gbfs, HeuristicKind::Add),
    (SearchKind::Astar, HeuristicKind::Blind),
    (SearchKind::Astar, HeuristicKind::Max),
    (SearchKind::Wastar, HeuristicKind::Ff),
    (SearchKind::Gbfs, HeuristicKind::GoalCount),
];

proptest! {
    // Failures are reported with the generated task; add them as fixed cases, not to a
    // persistence file.
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn plans_validate_and_optimal_searches_agree(g in task()) {
        let (dtext, ptext) = (g.domain(), g.problem());
        let (dsrc, psrc) = (SourceFile::new("domain.pddl", dtext.clone()), SourceFile::new("problem.pddl", ptext.clone()));
        let report = check_sources(&dsrc, Some(&psrc), Mode::Strict);
        prop_assume!(report.ok());
        let (d, p) = (report.domain.unwrap(), report.problem.unwrap());
        let mut optimal: Option<u64> = None;
        let mut solvable = None;
        for (search, heuristic) in CONFIGS {
            let what = format!("{search:?}/{heuristic:?} on\n{dtext}\n{ptext}");
            let r = plan(&d, &p, &config(search, heuristic)).map_err(|e| TestCaseError::fail(format!("{what}: {e}")))?;
            match r.outcome {
                Outcome::Solved(plan) => {
                    let file = SourceFile::new("plan", plan.to_string());
                    let steps = parse_plan(&file).map_err(|e| TestCaseError::fail(format!("{what}: {e:?}")))?;
                    let v = validate_in(&d, &p, &file, &steps);
                    prop_assert!(v.valid, "{}: invalid plan\n{}{:?}", what, plan, v.failure.map(|f| f.message));
                    if g.costs_comparable() {
                        prop_assert_eq!(v.cost, plan.cost as f64, "{}: cost of\n{}", what, plan);
                    }
                    if search == SearchKind::Astar {
                        if let Some(c) = optimal {
                            prop_assert_eq!(c, plan.cost, "{}: optimal searches disagree", what);
                        }
                        optimal = Some(plan.cost);
                    }
                    prop_assert_ne!(solvable, Some(false), "{}: found a plan for a task called unsolvable", what);
                    solvable = Some(true);
                }
                Outcome::Unsolvable(why) => {
                    prop_assert_ne!(solvable, Some(true), "{}: called unsolvable ({}), another search found a plan", what, why);
                    solvable = Some(false);
                }
                Outcome::LimitReached { .. } => {}
            }
        }
    }
}
