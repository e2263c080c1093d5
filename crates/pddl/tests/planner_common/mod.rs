//! Shared by the planner tests: a tiny plan simulator written straight on the AST,
//! independent of the planner's normalization and grounding (the real validator will replace
//! it), and loading helpers.
#![allow(dead_code)]

use pddl::ast::{Condition, Domain, Effect, InitElement, Problem, Term, TypeRef, TypedVar};
use pddl::planner::{plan, Outcome, Plan, PlanResult, PlannerConfig};
use std::collections::{HashMap, HashSet};
use std::path::Path;

type Fact = (String, Vec<String>);

pub struct World {
    /// object → its types with all ancestors (and "object").
    types: HashMap<String, HashSet<String>>,
    objects: Vec<String>,
}

fn tnames(t: &Option<TypeRef>) -> Vec<String> {
    match t {
        None => vec!["object".into()],
        Some(r) => r.names().iter().map(|n| n.key()).collect(),
    }
}

impl World {
    pub fn new(d: &Domain, p: &Problem) -> World {
        let mut parents: HashMap<String, Vec<String>> = HashMap::new();
        for t in &d.types {
            parents.entry(t.name.key()).or_default().extend(tnames(&t.ty));
        }
        let mut types: HashMap<String, HashSet<String>> = HashMap::new();
        let mut objects = Vec::new();
        for o in d.constants.iter().chain(&p.objects) {
            let k = o.name.key();
            if !types.contains_key(&k) {
                objects.push(k.clone());
            }
            let set = types.entry(k).or_default();
            let mut stack = tnames(&o.ty);
            while let Some(t) = stack.pop() {
                if set.insert(t.clone()) {
                    stack.extend(parents.get(&t).cloned().unwrap_or_default());
                }
            }
            set.insert("object".into());
        }
        World { types, objects }
    }

    fn of_type(&self, tv: &TypedVar) -> Vec<String> {
        let want = tnames(&tv.ty);
        self.objects.iter().filter(|o| want.iter().any(|t| self.types[*o].contains(t))).cloned().collect()
    }

    fn term(&self, t: &Term, env: &HashMap<String, String>) -> String {
        match t {
            Term::Name(n) => n.key(),
            Term::Var(v) => env[&v.key()].clone(),
        }
    }

    pub fn holds(&self, c: &Condition, s: &HashSet<Fact>, env: &mut HashMap<String, String>) -> bool {
        match c {
            Condition::Atom(a) => s.contains(&(a.predicate.key(), a.args.iter().map(|t| self.term(t, env)).collect())),
            Condition::Equal(a, b, _) => self.term(a, env) == self.term(b, env),
            Condition::Not(x, _) => !self.holds(x, s, env),
            Condition::And(xs, _) => xs.iter().all(|x| self.holds(x, s, env)),
            Condition::Or(xs, _) => xs.iter().any(|x| self.holds(x, s, env)),
            Condition::Imply(a, b, _) => !self.holds(a, s, env) || self.holds(b, s, env),
            Condition::Exists(vs, b, _) => self.quant(vs, b, s, env, false),
            Condition::Forall(vs, b, _) => self.quant(vs, b, s, env, true),
        }
    }

    fn quant(
        &self,
        vs: &[TypedVar],
        b: &Condition,
        s: &HashSet<Fact>,
        env: &mut HashMap<String, String>,
        all: bool,
    ) -> bool {
        let Some((v, rest)) = vs.split_first() else { return self.holds(b, s, env) };
        let saved = env.get(&v.var.key()).cloned();
        let mut result = all;
        for o in self.of_type(v) {
            env.insert(v.var.key(), o);
            if self.quant(rest, b, s, env, all) != all {
                result = !all;
                break;
            }
        }
        match saved {
            Some(x) => env.insert(v.var.key(), x),
            None => env.remove(&v.var.key()),
        };
        result
    }

    fn effects(
        &self,
        e: &Effect,
        s: &HashSet<Fact>,
        env: &mut HashMap<String, String>,
        add: &mut Vec<Fact>,
        del: &mut Vec<Fact>,
    ) {
        match e {
            Effect::Add(a) => add.push((a.predicate.key(), a.args.iter().map(|t| self.term(t, env)).collect())),
            Effect::Delete(a, _) => del.push((a.predicate.key(), a.args.iter().map(|t| self.term(t, env)).collect())),
            Effect::And(xs, _) => xs.iter().for_each(|x| self.effects(x, s, env, add, del)),
            Effect::When(c, x, _) => {
                if self.holds(c, s, env) {
                    self.effects(x, s, env, add, del)
                }
            }
            Effect::Forall(vs, x, _) => self.forall_eff(vs, x, s, env, add, del),
            Effect::Increase(..) => {}
        }
    }

    fn forall_eff(
        &self,
        vs: &[TypedVar],
        x: &Effect,
        s: &HashSet<Fact>,
        env: &mut HashMap<String, String>,
        add: &mut Vec<Fact>,
        del: &mut Vec<Fact>,
    ) {
        let Some((v, rest)) = vs.split_first() else { return self.effects(x, s, env, add, del) };
        for o in self.of_type(v) {
            env.insert(v.var.key(), o);
            self.forall_eff(rest, x, s, env, add, del);
        }
        env.remove(&v.var.key());
    }
}

/// Simulates `plan` step by step: every action exists, its arguments are objects of the
/// parameter types, its precondition holds; the goal holds at the end.
pub fn check_plan(d: &Domain, p: &Problem, plan: &Plan) -> Result<(), String> {
    let w = World::new(d, p);
    let mut s: HashSet<Fact> = HashSet::new();
    for el in &p.init {
        if let InitElement::Atom(a) = el {
            s.insert((a.predicate.key(), a.args.iter().map(|t| w.term(t, &HashMap::new())).collect()));
        }
    }
    for (i, step) in plan.steps.iter().enumerate() {
        let a =
            d.actions.iter().find(|a| a.name.is(&step.action)).ok_or(format!("step {i}: no action {}", step.action))?;
        if a.params.len() != step.args.len() {
            return Err(format!("step {i}: wrong arity"));
        }
        let mut env = HashMap::new();
        for (pv, arg) in a.params.iter().zip(&step.args) {
            let k = arg.to_ascii_lowercase();
            if !w.of_type(pv).contains(&k) {
                return Err(format!("step {i} {step}: {arg} is not of the type of ?{}", pv.var.name));
            }
            env.insert(pv.var.key(), k);
        }
        if let Some(pre) = &a.precondition {
            if !w.holds(pre, &s, &mut env) {
                return Err(format!("step {i} {step}: precondition false"));
            }
        }
        let (mut add, mut del) = (Vec::new(), Vec::new());
        if let Some(e) = &a.effect {
            w.effects(e, &s, &mut env, &mut add, &mut del);
        }
        for f in del {
            s.remove(&f);
        }
        s.extend(add);
    }
    match &p.goal {
        Some(g) if !w.holds(g, &s, &mut HashMap::new()) => Err("goal not reached".into()),
        _ => Ok(()),
    }
}

pub fn load_pair(dom: &Path, prob: &Path) -> (Domain, Problem) {
    let read = |p: &Path| pddl::source_from_bytes(&p.display().to_string(), &std::fs::read(p).unwrap()).unwrap();
    let d = pddl::parse_domain(&read(dom)).value.expect("domain parses");
    let p = pddl::parse_problem(&read(prob)).value.expect("problem parses");
    (d, p)
}

pub fn parse_texts(dom: &str, prob: &str) -> (Domain, Problem) {
    let d = pddl::parse_domain(&pddl::SourceFile::new("domain.pddl", dom)).value.expect("domain parses");
    let p = pddl::parse_problem(&pddl::SourceFile::new("problem.pddl", prob)).value.expect("problem parses");
    (d, p)
}

/// Plans and checks; returns the plan.
pub fn solve_checked(d: &Domain, p: &Problem, cfg: &PlannerConfig, what: &str) -> (Plan, PlanResult) {
    let r = plan(d, p, cfg).unwrap_or_else(|e| panic!("{what}: planner error {e}"));
    match &r.outcome {
        Outcome::Solved(pl) => {
            if let Err(e) = check_plan(d, p, pl) {
                panic!("{what}: invalid plan: {e}\n{pl}");
            }
            (pl.clone(), r)
        }
        o => panic!("{what}: not solved: {o:?}"),
    }
}
