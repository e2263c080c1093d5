//! Fact landmarks (simple and disjunctive) with greedy-necessary and reasonable orderings, and
//! LAMA's landmark-count heuristic.
//!
//! # The generator
//! Close to RHW (Richter, Helmert & Westphal 2008) as Fast Downward's `lm_rhw` +
//! `lm_reasonable_orders_hps` build it for lama-first, over STRIPS facts instead of SAS+
//! variables: the backchaining over *possible first achievers* in the delete relaxation, with
//! disjunctive landmarks, then reasonable orderings. Not done: RHW's domain-transition-graph
//! lookahead (it needs SAS+ variables, which the ground task does not have), natural orderings
//! from relaxed exploration, obedient-reasonable orderings, conjunctive landmarks.
//!
//! - Every positive goal fact (and every fact the goal formula entails) is a landmark.
//! - For a landmark `L` (one fact, or a disjunction `{p1..pk}`: one of them holds at some
//!   point of every plan) false in the initial state, the possible first achievers are the
//!   achievers of `L`'s facts (operators, or one conditional effect of an operator) whose
//!   conditions are relaxed-reachable from the initial state *without ever adding a fact of
//!   `L`*. Every fact in the conditions of all of them is a landmark `p`, ordered `p →gn L`
//!   (greedy-necessary: `p` holds in the state right before `L` first becomes true).
//! - Disjunctive (as FD): facts of one predicate, not simple landmarks, such that each possible
//!   first achiever has one of them among its conditions, 2 to 4 of them, none true initially:
//!   a landmark `{p1..pk} →gn L`. One that overlaps a disjunctive landmark already found without
//!   being it is dropped (they stay disjoint); one with a fact that later turns out a simple
//!   landmark is removed (the simple one is more informative; its orderings go with it).
//!
//! Soundness of both: in any plan, the operator that first makes (a fact of) `L` true is
//! applied in a state reached by operators none of which added a fact of `L`, so it is
//! relaxed-reachable that way and is among the possible first achievers; its conditions
//! (positive literals, and the positive literals a residual formula entails) hold right before
//! it: each shared one, and one fact of each disjunction (each achiever has one). Conservative
//! throughout: negative conditions are dropped (so more is reachable, fewer facts are shared),
//! an operator that adds a fact of `L` unconditionally is excluded with all of its conditional
//! effects, one whose conditional effect adds it keeps its other effects. Derived facts
//! (`:derived`) may be landmarks but are never backchained from: what first makes an axiom's
//! head true is not one operator's condition. Axioms take part in the relaxed reachability as
//! zero-cost rules.
//!
//! The relaxed explorations cost one pass over the task per backchained landmark; past a work
//! budget ([`WORK_BUDGET`] condition visits) the generator stops backchaining. The landmarks
//! found so far stay sound: only fewer of them.
//!
//! # Reasonable orderings
//! As FD's `lm_reasonable_orders_hps` (Hoffmann, Porteous & Sebastia 2004), between simple
//! landmarks: `x →r p` when `x` *interferes* with `p` (achieving `p` before `x` means `p` is
//! false again once `x` is achieved): `x` and `p` are h² mutex ([`crate::h2`]), or every
//! achiever of `x` adds unconditionally some `e` h² mutex with `p`, or every achiever of `x`
//! deletes `p` unconditionally (STRIPS's form of FD's second test). Candidates: for a goal `p`,
//! every simple landmark; for a non-goal `p` false initially, with `p →gn c`, the other
//! greedy-necessary parents of `c` and their greedy-necessary ancestors. Reasonable orderings
//! are not facts of every plan (they are advice, and the heuristic is not admissible anyway):
//! they only delay acceptance. An ordering that would close a cycle over the orderings kept so
//! far is dropped (FD drops the weakest edge of each cycle afterwards; here, the later one in a
//! deterministic order), so every landmark can be accepted. Without h² (tasks with axioms, or
//! past its budget) only the deletion test applies; past [`REASONABLE_BUDGET`] no more
//! orderings are added.
//!
//! # The heuristic
//! LAMA's landmark count, with unit costs as lama-first: landmarks not yet accepted plus
//! accepted ones required again (false now, and a goal or greedy-necessarily ordered before a
//! landmark not yet accepted). A landmark is accepted in a node when it holds there (a
//! disjunctive one: any of its facts) and all its parents, greedy-necessary and reasonable, were
//! accepted in the node's parent (as FD's LM-count); once accepted it stays so along the path.
//! A state reached again keeps the intersection of what its paths accepted (as FD). Preferred
//! operators: applicable operators that add (a fact of) a landmark not accepted whose parents
//! all are, or of one required again.

use crate::h2::{relaxed, Work, H2};
use crate::task::{bit, FactId, OpId, Task};

const NONE: u32 = u32::MAX;
/// Condition visits the relaxed explorations of the generator may make in all.
pub const WORK_BUDGET: u64 = 50_000_000;
/// Work (list entries and h² lookups, roughly) the reasonable orderings may spend, h² apart.
pub const REASONABLE_BUDGET: u64 = 20_000_000;
/// The h² budget, as the search's dead-end analysis (`search::prune::WORK`).
const H2_WORK: u64 = crate::search::prune::WORK;
/// FD's limit on a disjunctive landmark's size (`< 5`).
const MAX_DISJUNCTION: usize = 4;

/// What the generator builds beyond simple landmarks with greedy-necessary orderings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    pub disjunctive: bool,
    pub reasonable: bool,
}

impl Options {
    /// Disjunctive landmarks and reasonable orderings (lama-first's `lm_rhw` + HPS orders).
    pub const RHW: Options = Options { disjunctive: true, reasonable: true };
    /// Simple landmarks, greedy-necessary orderings only.
    pub const SIMPLE: Options = Options { disjunctive: false, reasonable: false };
}

/// A relaxed rule: conditions (positive facts) → adds; `origin` is the operator (NONE for an
/// axiom), `effect` the conditional effect (NONE for the unconditional part).
struct Rule {
    pre: Vec<FactId>,
    add: Vec<FactId>,
    origin: u32,
    effect: u32,
}

/// The landmark graph: landmark `i` holds when one of `members[i]` does.
#[derive(Clone, Debug, Default)]
pub struct LandmarkGraph {
    /// Sorted facts: one for a simple landmark, 2 to 4 for a disjunctive one.
    pub members: Vec<Vec<FactId>>,
    /// Greedy-necessary orderings: `parents[i]` hold right before `i` first becomes true.
    pub parents: Vec<Vec<u32>>,
    pub children: Vec<Vec<u32>>,
    /// Reasonable orderings: `reasonable[i]` are ordered reasonably before `i`.
    pub reasonable: Vec<Vec<u32>>,
    pub goal: Vec<bool>,
    /// Achievers of each landmark's facts: (operator, conditional effect or NONE).
    pub achievers: Vec<Vec<(OpId, u32)>>,
    /// Whether the generator backchained from every landmark (false: stopped at the budget).
    pub complete: bool,
}

impl LandmarkGraph {
    pub fn len(&self) -> usize {
        self.members.len()
    }

    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// The fact of a simple landmark (`None` for a disjunctive one).
    pub fn fact(&self, i: usize) -> Option<FactId> {
        match self.members[i][..] {
            [f] => Some(f),
            _ => None,
        }
    }

    /// Whether landmark `i` holds in `s`.
    #[inline]
    pub fn holds(&self, i: usize, s: &[u64]) -> bool {
        self.members[i].iter().any(|&f| bit(s, f))
    }

    /// A landmark's name: its fact, or its facts joined by ` | `.
    pub fn name(&self, task: &Task, i: usize) -> String {
        let v: Vec<&str> = self.members[i].iter().map(|&f| task.fact_names[f as usize].as_str()).collect();
        v.join(" | ")
    }

    /// The greedy-necessary orderings as (before, after) landmark pairs, sorted.
    pub fn orderings(&self) -> Vec<(u32, u32)> {
        pairs(&self.parents)
    }

    /// The reasonable orderings as (before, after) landmark pairs, sorted.
    pub fn reasonable_orderings(&self) -> Vec<(u32, u32)> {
        pairs(&self.reasonable)
    }

    /// Generates the landmarks of `task` with disjunctions and reasonable orderings.
    pub fn generate(task: &Task) -> LandmarkGraph {
        Self::generate_with(task, Options::RHW)
    }

    /// Generates the landmarks of `task` (see the module doc).
    pub fn generate_with(task: &Task, opts: Options) -> LandmarkGraph {
        let n = task.fact_names.len();
        let mut rules = Vec::new();
        for (o, op) in task.ops.iter().enumerate() {
            let mut pre = op.pre.pos.clone();
            if let Some(g) = &op.pre.formula {
                g.necessary_facts(&mut pre);
            }
            let tidy = |mut v: Vec<FactId>| {
                v.sort_unstable();
                v.dedup();
                v
            };
            rules.push(Rule { pre: tidy(pre.clone()), add: op.add.clone(), origin: o as u32, effect: NONE });
            for (e, ce) in op.cond.iter().enumerate() {
                let mut p = pre.clone();
                p.extend(&ce.cond.pos);
                if let Some(g) = &ce.cond.formula {
                    g.necessary_facts(&mut p);
                }
                rules.push(Rule { pre: tidy(p), add: ce.add.clone(), origin: o as u32, effect: e as u32 });
            }
        }
        for ax in &task.axioms.list {
            let mut p = ax.cond.pos.clone();
            if let Some(g) = &ax.cond.formula {
                g.necessary_facts(&mut p);
            }
            p.sort_unstable();
            p.dedup();
            rules.push(Rule { pre: p, add: vec![ax.head], origin: NONE, effect: NONE });
        }
        // Rules by condition fact, and achieving rules by fact.
        let mut of: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut adders: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (r, rule) in rules.iter().enumerate() {
            rule.pre.iter().for_each(|&f| of[f as usize].push(r as u32));
            rule.add.iter().for_each(|&f| {
                if adders[f as usize].last() != Some(&(r as u32)) {
                    adders[f as usize].push(r as u32)
                }
            });
        }
        // Disjunction classes: a fact's predicate, by name (FD groups by PDDL predicate).
        let mut class_ids: std::collections::HashMap<&str, u32> = std::collections::HashMap::new();
        let class: Vec<u32> = task
            .fact_names
            .iter()
            .map(|name| {
                let head = name.trim_start_matches('(');
                let head = head.split([' ', ')']).next().unwrap_or("");
                let next = class_ids.len() as u32;
                *class_ids.entry(head).or_insert(next)
            })
            .collect();
        let s0 = task.init_state();
        let mut b = Builder {
            g: LandmarkGraph { complete: true, ..LandmarkGraph::default() },
            simple: vec![NONE; n],
            disj: vec![NONE; n],
            dead: Vec::new(),
            queue: std::collections::VecDeque::new(),
        };
        let mut goal = task.goal.pos.clone();
        if let Some(f) = &task.goal.formula {
            f.necessary_facts(&mut goal);
        }
        goal.sort_unstable();
        goal.dedup();
        for &f in &goal {
            let i = b.simple_lm(f);
            b.g.goal[i as usize] = true;
        }
        let mut work = 0u64;
        let mut reached = vec![false; n];
        let mut unsat: Vec<u32> = vec![0; rules.len()];
        let mut blocked = vec![false; rules.len()];
        let mut seen_rule = vec![false; rules.len()];
        let mut stack = Vec::new();
        let mut achieved_by: Vec<Vec<(OpId, u32)>> = Vec::new();
        while let Some(li) = b.queue.pop_front() {
            let li_us = li as usize;
            if b.dead[li_us] {
                continue;
            }
            let m = b.g.members[li_us].clone();
            if m.iter().any(|&f| bit(&s0, f) || task.axioms.is_derived(f)) {
                continue;
            }
            if work > WORK_BUDGET {
                b.g.complete = false;
                break;
            }
            // The rules adding a fact of `L`, once each; block them, and every effect of an
            // operator that adds one unconditionally.
            let mut add_rules: Vec<u32> = Vec::new();
            for &f in &m {
                for &r in &adders[f as usize] {
                    if !seen_rule[r as usize] {
                        seen_rule[r as usize] = true;
                        add_rules.push(r);
                    }
                }
            }
            let mut blocked_ops: Vec<u32> = Vec::new();
            for &r in &add_rules {
                seen_rule[r as usize] = false;
                blocked[r as usize] = true;
                let rule = &rules[r as usize];
                if rule.effect == NONE && rule.origin != NONE {
                    blocked_ops.push(rule.origin);
                }
            }
            blocked_ops.sort_unstable();
            blocked_ops.dedup();
            let op_blocked = |o: u32| blocked_ops.binary_search(&o).is_ok();
            // Relaxed reachability from the initial state, no fact of `L` ever added.
            reached.fill(false);
            for (r, rule) in rules.iter().enumerate() {
                unsat[r] = rule.pre.len() as u32;
            }
            stack.clear();
            for f in 0..n as FactId {
                if bit(&s0, f) {
                    reached[f as usize] = true;
                    stack.push(f);
                }
            }
            let fire = |r: usize, reached: &mut Vec<bool>, stack: &mut Vec<FactId>| {
                for &a in &rules[r].add {
                    if !reached[a as usize] {
                        reached[a as usize] = true;
                        stack.push(a);
                    }
                }
            };
            let usable = |r: usize| !blocked[r] && (rules[r].origin == NONE || !op_blocked(rules[r].origin));
            for (r, rule) in rules.iter().enumerate() {
                if rule.pre.is_empty() && usable(r) {
                    fire(r, &mut reached, &mut stack);
                }
            }
            while let Some(f) = stack.pop() {
                work += of[f as usize].len() as u64;
                for &r in &of[f as usize] {
                    let r = r as usize;
                    unsat[r] -= 1;
                    if unsat[r] == 0 && usable(r) {
                        fire(r, &mut reached, &mut stack);
                    }
                }
            }
            work += rules.len() as u64;
            // Possible first achievers: the (operator-)rules adding a fact of `L` whose
            // conditions are reached. Shared conditions are landmarks ordered before `L`.
            let mut first: Vec<u32> = Vec::new();
            let mut achievers = Vec::new();
            for &r in &add_rules {
                let rule = &rules[r as usize];
                blocked[r as usize] = false;
                if rule.origin == NONE {
                    continue;
                }
                achievers.push((rule.origin, rule.effect));
                if rule.pre.iter().all(|&p| reached[p as usize]) {
                    first.push(r);
                }
            }
            achievers.sort_unstable();
            achievers.dedup();
            achieved_by.resize(b.g.len(), Vec::new());
            achieved_by[li_us] = achievers;
            let mut shared: Option<Vec<FactId>> = None;
            for &r in &first {
                let pre = &rules[r as usize].pre;
                shared = Some(match shared {
                    None => pre.clone(),
                    Some(s) => s.into_iter().filter(|p| pre.binary_search(p).is_ok()).collect(),
                });
            }
            for p in shared.unwrap_or_default() {
                if m.binary_search(&p).is_err() {
                    let pi = b.found_simple(p);
                    b.order(pi, li);
                }
            }
            if !opts.disjunctive || first.is_empty() || b.dead[li_us] {
                continue;
            }
            // Disjunctive: (class, rule, fact) over the first achievers' conditions that are
            // not simple landmarks; a class every first achiever has a fact of.
            let mut cand: Vec<(u32, u32, FactId)> = Vec::new();
            for (k, &r) in first.iter().enumerate() {
                for &p in &rules[r as usize].pre {
                    if b.simple[p as usize] == NONE && m.binary_search(&p).is_err() {
                        cand.push((class[p as usize], k as u32, p));
                    }
                }
            }
            work += cand.len() as u64;
            cand.sort_unstable();
            for group in cand.chunk_by(|a, b| a.0 == b.0) {
                let mut users: Vec<u32> = group.iter().map(|c| c.1).collect();
                users.dedup();
                if users.len() != first.len() {
                    continue;
                }
                let mut set: Vec<FactId> = group.iter().map(|c| c.2).collect();
                set.sort_unstable();
                set.dedup();
                if set.len() < 2 || set.len() > MAX_DISJUNCTION || set.iter().any(|&f| bit(&s0, f)) {
                    continue;
                }
                if let Some(d) = b.found_disjunctive(set) {
                    b.order(d, li);
                }
            }
        }
        achieved_by.resize(b.g.len(), Vec::new());
        // Achievers of the landmarks not backchained from (true initially, or past the
        // budget), for preferred operators; derived ones have none (axioms are not operators).
        for (i, a) in achieved_by.iter_mut().enumerate() {
            if a.is_empty() {
                for &f in &b.g.members[i] {
                    a.extend(
                        adders[f as usize]
                            .iter()
                            .map(|&r| &rules[r as usize])
                            .filter(|r| r.origin != NONE)
                            .map(|r| (r.origin, r.effect)),
                    );
                }
                a.sort_unstable();
                a.dedup();
            }
        }
        b.g.achievers = achieved_by;
        let mut g = b.compact();
        for i in 0..g.len() {
            g.parents[i].sort_unstable();
            g.parents[i].dedup();
            g.children[i].sort_unstable();
            g.children[i].dedup();
        }
        g.reasonable = vec![Vec::new(); g.len()];
        if opts.reasonable {
            reasonable_orders(task, &mut g, &rules, &adders, &s0);
        }
        g
    }
}

fn pairs(parents: &[Vec<u32>]) -> Vec<(u32, u32)> {
    let mut v: Vec<(u32, u32)> =
        parents.iter().enumerate().flat_map(|(i, ps)| ps.iter().map(move |&p| (p, i as u32))).collect();
    v.sort_unstable();
    v
}

/// The graph under construction: landmark indices by fact, removed disjunctions, the queue.
struct Builder {
    g: LandmarkGraph,
    /// The simple landmark of each fact, and the disjunctive one it belongs to.
    simple: Vec<u32>,
    disj: Vec<u32>,
    dead: Vec<bool>,
    queue: std::collections::VecDeque<u32>,
}

impl Builder {
    fn push(&mut self, members: Vec<FactId>) -> u32 {
        let i = self.g.members.len() as u32;
        self.g.members.push(members);
        self.g.parents.push(Vec::new());
        self.g.children.push(Vec::new());
        self.g.goal.push(false);
        self.dead.push(false);
        self.queue.push_back(i);
        i
    }

    /// The simple landmark of `f`, new if need be (queued).
    fn simple_lm(&mut self, f: FactId) -> u32 {
        if self.simple[f as usize] == NONE {
            self.simple[f as usize] = self.push(vec![f]);
        }
        self.simple[f as usize]
    }

    /// A simple landmark found: a disjunctive one containing it is removed (as FD).
    fn found_simple(&mut self, f: FactId) -> u32 {
        let d = self.disj[f as usize];
        if d != NONE {
            self.dead[d as usize] = true;
            for k in 0..self.g.members[d as usize].len() {
                let x = self.g.members[d as usize][k];
                self.disj[x as usize] = NONE;
            }
        }
        self.simple_lm(f)
    }

    /// A disjunctive landmark found: the same one again, a new one, or `None` when it
    /// overlaps another or holds a simple landmark (as FD).
    fn found_disjunctive(&mut self, set: Vec<FactId>) -> Option<u32> {
        if set.iter().any(|&f| self.simple[f as usize] != NONE) {
            return None;
        }
        if let Some(&f) = set.iter().find(|&&f| self.disj[f as usize] != NONE) {
            let d = self.disj[f as usize];
            return (self.g.members[d as usize] == set).then_some(d);
        }
        let i = self.push(set);
        for k in 0..self.g.members[i as usize].len() {
            let x = self.g.members[i as usize][k];
            self.disj[x as usize] = i;
        }
        Some(i)
    }

    fn order(&mut self, before: u32, after: u32) {
        if before != after {
            self.g.parents[after as usize].push(before);
            self.g.children[before as usize].push(after);
        }
    }

    /// The graph without the removed landmarks (and their orderings), renumbered in order.
    fn compact(self) -> LandmarkGraph {
        let Builder { g, dead, .. } = self;
        if !dead.iter().any(|&d| d) {
            return g;
        }
        let mut new_id = vec![NONE; g.len()];
        let mut k = 0u32;
        for (i, &d) in dead.iter().enumerate() {
            if !d {
                new_id[i] = k;
                k += 1;
            }
        }
        let map = |v: &Vec<u32>| -> Vec<u32> {
            v.iter().filter(|&&x| new_id[x as usize] != NONE).map(|&x| new_id[x as usize]).collect()
        };
        let keep = |i: &usize| !dead[*i];
        let idx: Vec<usize> = (0..g.len()).filter(keep).collect();
        LandmarkGraph {
            members: idx.iter().map(|&i| g.members[i].clone()).collect(),
            parents: idx.iter().map(|&i| map(&g.parents[i])).collect(),
            children: idx.iter().map(|&i| map(&g.children[i])).collect(),
            reasonable: Vec::new(),
            goal: idx.iter().map(|&i| g.goal[i]).collect(),
            achievers: idx.iter().map(|&i| g.achievers[i].clone()).collect(),
            complete: g.complete,
        }
    }
}

/// Adds the reasonable orderings to `g` (see the module doc).
fn reasonable_orders(task: &Task, g: &mut LandmarkGraph, rules: &[Rule], adders: &[Vec<u32>], s0: &[u64]) {
    let h2 =
        if task.axioms.list.is_empty() { H2::compute(task, &relaxed(task), &mut Work::new(H2_WORK)) } else { None };
    let mutex = |a: FactId, b: FactId| h2.as_ref().is_some_and(|h| !h.pair(a, b));
    let simple: Vec<Option<FactId>> = (0..g.len()).map(|i| g.fact(i).filter(|&f| !task.axioms.is_derived(f))).collect();
    let mut work = 0u64;
    // Per simple landmark `x`: the unconditional adds every achiever of `x` has (but `x`), and
    // the unconditional deletes (not also added) every one has.
    let effects: Vec<(Vec<FactId>, Vec<FactId>)> = (0..g.len())
        .map(|x| {
            let Some(f) = simple[x] else { return (Vec::new(), Vec::new()) };
            let mut ops: Vec<u32> =
                adders[f as usize].iter().map(|&r| rules[r as usize].origin).filter(|&o| o != NONE).collect();
            ops.dedup();
            let (mut adds, mut dels): (Option<Vec<FactId>>, Option<Vec<FactId>>) = (None, None);
            for &o in &ops {
                if work > REASONABLE_BUDGET
                    || adds.as_ref().is_some_and(|a| a.is_empty()) && dels.as_ref().is_some_and(|d| d.is_empty())
                {
                    break;
                }
                let op = &task.ops[o as usize];
                work += (op.add.len() + op.del.len()) as u64;
                let mut a: Vec<FactId> = op.add.iter().copied().filter(|&e| e != f).collect();
                a.sort_unstable();
                let mut d: Vec<FactId> = op.del.iter().copied().filter(|e| !op.add.contains(e)).collect();
                d.sort_unstable();
                adds = Some(match adds {
                    None => a,
                    Some(s) => s.into_iter().filter(|e| a.binary_search(e).is_ok()).collect(),
                });
                dels = Some(match dels {
                    None => d,
                    Some(s) => s.into_iter().filter(|e| d.binary_search(e).is_ok()).collect(),
                });
            }
            (adds.unwrap_or_default(), dels.unwrap_or_default())
        })
        .collect();
    let interferes = |x: usize, p: usize, work: &mut u64| -> bool {
        let (Some(a), Some(b)) = (simple[x], simple[p]) else { return false };
        if a == b {
            return false;
        }
        if mutex(a, b) {
            return true;
        }
        let (adds, dels) = &effects[x];
        *work += adds.len() as u64 + 1;
        adds.iter().any(|&e| e != b && mutex(e, b)) || dels.binary_search(&b).is_ok()
    };
    // Reasonable children, for the cycle test; DFS marks by stamp.
    let mut rchildren: Vec<Vec<u32>> = vec![Vec::new(); g.len()];
    let mut mark = vec![0u32; g.len()];
    let mut stamp = 0u32;
    let mut stack: Vec<usize> = Vec::new();
    for p in 0..g.len() {
        if work > REASONABLE_BUDGET {
            break;
        }
        let Some(pf) = simple[p] else { continue };
        if bit(s0, pf) {
            continue;
        }
        let candidates: Vec<usize> = if g.goal[p] {
            work += g.len() as u64;
            (0..g.len()).collect()
        } else {
            // With `p →gn c`: the other greedy-necessary parents of `c`, and their ancestors.
            stamp += 1;
            stack.clear();
            for &c in &g.children[p] {
                for &q in &g.parents[c as usize] {
                    if q as usize != p && mark[q as usize] != stamp {
                        mark[q as usize] = stamp;
                        stack.push(q as usize);
                    }
                }
            }
            let mut found = Vec::new();
            while let Some(q) = stack.pop() {
                found.push(q);
                work += g.parents[q].len() as u64 + 1;
                for &a in &g.parents[q] {
                    if mark[a as usize] != stamp {
                        mark[a as usize] = stamp;
                        stack.push(a as usize);
                    }
                }
            }
            found.sort_unstable();
            found
        };
        for x in candidates {
            if x == p
                || simple[x].is_none()
                || g.parents[p].contains(&(x as u32))
                || g.reasonable[p].contains(&(x as u32))
            {
                continue;
            }
            if !interferes(x, p, &mut work) {
                continue;
            }
            // Dropped if `x` is reachable from `p` already (the ordering would close a cycle).
            stamp += 1;
            stack.clear();
            stack.push(p);
            mark[p] = stamp;
            let mut cycle = false;
            while let Some(q) = stack.pop() {
                if q == x {
                    cycle = true;
                    break;
                }
                work += (g.children[q].len() + rchildren[q].len() + 1) as u64;
                for &c in g.children[q].iter().chain(&rchildren[q]) {
                    if mark[c as usize] != stamp {
                        mark[c as usize] = stamp;
                        stack.push(c as usize);
                    }
                }
            }
            if !cycle {
                g.reasonable[p].push(x as u32);
                rchildren[x].push(p as u32);
            }
        }
    }
    for r in &mut g.reasonable {
        r.sort_unstable();
    }
}

/// LAMA's landmark-count heuristic over a [`LandmarkGraph`]; the accepted sets are bit
/// vectors of [`words`](Self::words) words the search keeps per node.
pub struct LandmarkCount {
    pub graph: LandmarkGraph,
    words: usize,
    /// Per landmark, its parents of both kinds (what acceptance waits for).
    all_parents: Vec<Vec<u32>>,
    /// Per landmark, its fact when simple (NONE when disjunctive): the common case unboxed.
    simple: Vec<FactId>,
}

impl LandmarkCount {
    /// With disjunctive landmarks and reasonable orderings ([`Options::RHW`]).
    pub fn new(task: &Task) -> LandmarkCount {
        Self::with_options(task, Options::RHW)
    }

    pub fn with_options(task: &Task, opts: Options) -> LandmarkCount {
        Self::from_graph(LandmarkGraph::generate_with(task, opts))
    }

    pub fn from_graph(graph: LandmarkGraph) -> LandmarkCount {
        let words = graph.len().div_ceil(64).max(1);
        let all_parents = (0..graph.len())
            .map(|i| {
                let mut v: Vec<u32> = graph.parents[i].iter().chain(&graph.reasonable[i]).copied().collect();
                v.sort_unstable();
                v.dedup();
                v
            })
            .collect();
        let simple = (0..graph.len()).map(|i| graph.fact(i).unwrap_or(NONE)).collect();
        LandmarkCount { graph, words, all_parents, simple }
    }

    #[inline]
    fn holds(&self, i: usize, s: &[u64]) -> bool {
        match self.simple[i] {
            NONE => self.graph.holds(i, s),
            f => bit(s, f),
        }
    }

    pub fn words(&self) -> usize {
        self.words
    }

    /// The accepted set of a node for state `s` whose parent accepted `parent` (`None` for
    /// the initial state): `parent` plus the landmarks true in `s` whose parents all are in
    /// `parent`.
    pub fn progress(&self, parent: Option<&[u64]>, s: &[u64], out: &mut [u64]) {
        match parent {
            Some(p) => out.copy_from_slice(p),
            None => out.fill(0),
        }
        let g = &self.graph;
        for i in 0..g.len() {
            if bit(out, i as u32) || !self.holds(i, s) {
                continue;
            }
            let ready = match parent {
                Some(p) => self.all_parents[i].iter().all(|&q| bit(p, q)),
                None => self.all_parents[i].is_empty(),
            };
            if ready {
                out[i >> 6] |= 1 << (i & 63);
            }
        }
    }

    /// The landmark count: not accepted + accepted but required again. Without the goal test
    /// of [`eval`](Self::eval).
    pub fn count(&self, s: &[u64], acc: &[u64]) -> u64 {
        let g = &self.graph;
        let mut h = 0u64;
        for i in 0..g.len() {
            if !bit(acc, i as u32) || self.required_again(i, s, acc) {
                h += 1;
            }
        }
        h
    }

    fn required_again(&self, i: usize, s: &[u64], acc: &[u64]) -> bool {
        let g = &self.graph;
        !self.holds(i, s) && (g.goal[i] || g.children[i].iter().any(|&c| !bit(acc, c)))
    }

    /// h(s) for a node that accepted `acc`: 0 exactly at goal states (a non-goal state whose
    /// count is 0 gets 1); preferred operators into `pref`, sorted.
    pub fn eval(&self, task: &Task, s: &[u64], acc: &[u64], pref: Option<&mut Vec<OpId>>) -> u64 {
        if task.is_goal(s) {
            return 0;
        }
        let h = self.count(s, acc).max(1);
        if let Some(v) = pref {
            let g = &self.graph;
            for i in 0..g.len() {
                let interesting = if bit(acc, i as u32) {
                    self.required_again(i, s, acc)
                } else {
                    self.all_parents[i].iter().all(|&p| bit(acc, p))
                };
                if !interesting {
                    continue;
                }
                for &(o, e) in &g.achievers[i] {
                    let op = &task.ops[o as usize];
                    if op.pre.holds(s) && (e == NONE || op.cond[e as usize].cond.holds(s)) {
                        v.push(o);
                    }
                }
            }
            v.sort_unstable();
            v.dedup();
        }
        h
    }
}
