//! Lifted evaluation: conditions under a variable binding, with an explanation of the smallest
//! sub-condition that decides a failure, and effects collected against the pre-state.
//!
//! Quantifiers enumerate the objects of their type. A work budget bounds the enumeration so that
//! no input (say a fivefold `forall` over a thousand objects) can hang the validator; running out
//! is reported, never guessed.

use super::world::{fact_key, show_type, Fact, World};
use crate::ast::{Atom, Condition, Effect, NumericExpr, Term, TypedVar};
use std::cell::Cell;
use std::collections::HashSet;

/// Variable bindings, innermost last: (variable key, object key).
pub(crate) type Env = Vec<(String, String)>;

/// Atom and quantifier instantiations allowed for one step (or the goal): far above what any
/// benchmark step needs (thousands), and a fraction of a second of work in a release build.
const BUDGET: u64 = 2_000_000;

pub(crate) struct Eval<'w> {
    pub world: &'w World,
    pub state: &'w HashSet<Fact>,
    budget: Cell<u64>,
    scratch: Cell<String>,
}

/// Why a condition has the value it has.
pub(crate) struct Why {
    pub text: String,
    /// The ground atom (as a fact key) that decided it, when one did.
    pub fact: Option<Fact>,
    /// That atom as written, e.g. `(free a_bot)`.
    pub atom: Option<String>,
}

impl Why {
    fn plain(text: String) -> Why {
        Why { text, fact: None, atom: None }
    }
}

fn truth(v: bool) -> &'static str {
    if v {
        "holds"
    } else {
        "is false"
    }
}

impl<'w> Eval<'w> {
    pub fn new(world: &'w World, state: &'w HashSet<Fact>) -> Self {
        Eval { world, state, budget: Cell::new(BUDGET), scratch: Cell::new(String::new()) }
    }

    pub fn exhausted(&self) -> bool {
        self.budget.get() == 0
    }

    fn spend(&self) -> bool {
        let b = self.budget.get();
        if b == 0 {
            return false;
        }
        self.budget.set(b - 1);
        true
    }

    /// Appends the object key `t` names under `env` to `out` (an unbound variable as `?name`).
    /// Conditions are read millions of times on big states: this allocates nothing.
    fn push_term(&self, t: &Term, env: &Env, out: &mut String) {
        let lower = |out: &mut String, s: &str| out.extend(s.chars().map(|c| c.to_ascii_lowercase()));
        match t {
            Term::Name(n) => lower(out, &n.text),
            Term::Var(v) => match env.iter().rev().find(|(var, _)| var.eq_ignore_ascii_case(&v.name)) {
                Some((_, o)) => out.push_str(o),
                None => {
                    out.push('?');
                    lower(out, &v.name);
                }
            },
        }
    }

    fn term(&self, t: &Term, env: &Env) -> String {
        let mut s = String::new();
        self.push_term(t, env, &mut s);
        s
    }

    /// The fact key of `a` under `env` (as `world::fact_key` writes it) into `out`.
    fn write_fact(&self, a: &Atom, env: &Env, out: &mut String) {
        out.clear();
        out.extend(a.predicate.text.chars().map(|c| c.to_ascii_lowercase()));
        for t in &a.args {
            out.push(' ');
            self.push_term(t, env, out);
        }
    }

    pub fn fact(&self, a: &Atom, env: &Env) -> Fact {
        let mut k = String::new();
        self.write_fact(a, env, &mut k);
        k
    }

    /// Whether `a` holds under `env`, its key written into a buffer the evaluator keeps.
    fn atom_holds(&self, a: &Atom, env: &Env) -> bool {
        let mut buf = self.scratch.take();
        self.write_fact(a, env, &mut buf);
        let holds = self.state.contains(buf.as_str());
        self.scratch.set(buf);
        holds
    }

    fn show_term(&self, t: &Term, env: &Env) -> String {
        match t {
            Term::Name(n) => n.text.clone(),
            Term::Var(v) => {
                let k = v.key();
                match env.iter().rev().find(|(var, _)| *var == k) {
                    Some((_, o)) => self.world.show(o).to_string(),
                    None => format!("?{}", v.name),
                }
            }
        }
    }

    pub fn show_atom(&self, a: &Atom, env: &Env) -> String {
        let mut s = format!("({}", a.predicate.text);
        for t in &a.args {
            s.push(' ');
            s.push_str(&self.show_term(t, env));
        }
        s.push(')');
        s
    }

    /// The condition as PDDL, with bound variables replaced by their objects.
    pub fn show(&self, c: &Condition, env: &Env) -> String {
        crate::sexpr::deep(|| {
            let list = |head: &str, cs: &[Condition]| {
                let parts: Vec<String> = cs.iter().map(|c| self.show(c, env)).collect();
                if parts.is_empty() {
                    format!("({head})")
                } else {
                    format!("({head} {})", parts.join(" "))
                }
            };
            match c {
                Condition::Atom(a) => self.show_atom(a, env),
                Condition::Equal(a, b, _) => format!("(= {} {})", self.show_term(a, env), self.show_term(b, env)),
                Condition::Not(c, _) => format!("(not {})", self.show(c, env)),
                Condition::And(cs, _) => list("and", cs),
                Condition::Or(cs, _) => list("or", cs),
                Condition::Imply(a, b, _) => format!("(imply {} {})", self.show(a, env), self.show(b, env)),
                Condition::Exists(vs, b, _) | Condition::Forall(vs, b, _) => {
                    let head = if matches!(c, Condition::Exists(..)) { "exists" } else { "forall" };
                    // The quantified variables shadow outer bindings of the same name.
                    let mut inner = env.clone();
                    inner.retain(|(v, _)| !vs.iter().any(|tv| tv.var.key() == *v));
                    format!("({head} ({}) {})", show_vars(vs), self.show(b, &inner))
                }
            }
        })
    }

    pub fn holds(&self, c: &Condition, env: &mut Env) -> bool {
        crate::sexpr::deep(|| {
            if !self.spend() {
                return false;
            }
            match c {
                Condition::Atom(a) => self.atom_holds(a, env),
                Condition::Equal(a, b, _) => self.term(a, env) == self.term(b, env),
                Condition::Not(c, _) => !self.holds(c, env),
                Condition::And(cs, _) => cs.iter().all(|c| self.holds(c, env)),
                Condition::Or(cs, _) => cs.iter().any(|c| self.holds(c, env)),
                Condition::Imply(a, b, _) => !self.holds(a, env) || self.holds(b, env),
                Condition::Exists(vs, b, _) => self.find(vs, b, env, true).is_some(),
                Condition::Forall(vs, b, _) => self.find(vs, b, env, false).is_none(),
            }
        })
    }

    /// Bindings of `vs` (extending `env`) under which `body` evaluates to `want`, if any.
    ///
    /// Looking for a true conjunction (an `exists`, or a derived predicate's body), a conjunct
    /// is checked as soon as the variables of `vs` it reads are bound: when it is false, no
    /// extension of that binding makes the body true, so they are skipped. The answer is the
    /// enumeration's; only the work shrinks (from every binding of `vs` times the body to the
    /// bindings that get past the conjuncts, as a nested-loop join would).
    fn find(&self, vs: &[TypedVar], body: &Condition, env: &mut Env, want: bool) -> Option<Env> {
        let early: Vec<(usize, &Condition)> = match body {
            Condition::And(cs, _) if want && cs.len() > 1 => cs.iter().map(|c| (bound_after(c, vs), c)).collect(),
            _ => Vec::new(),
        };
        self.bind(vs, 0, body, &early, env, want)
    }

    fn bind(
        &self,
        vs: &[TypedVar],
        i: usize,
        body: &Condition,
        early: &[(usize, &Condition)],
        env: &mut Env,
        want: bool,
    ) -> Option<Env> {
        crate::sexpr::deep(|| {
            if i < vs.len() && early.iter().any(|&(at, c)| at == i && !self.holds(c, env)) {
                return None;
            }
            let Some(v) = vs.get(i) else {
                return (self.holds(body, env) == want).then(|| env.clone());
            };
            for o in self.world.of_type(v.ty.as_ref()) {
                if !self.spend() {
                    return None;
                }
                env.push((v.var.key(), o.to_string()));
                let found = self.bind(vs, i + 1, body, early, env, want);
                env.pop();
                if found.is_some() {
                    return found;
                }
            }
            None
        })
    }

    /// Explains why `c` evaluates to `value` (its actual value) by the smallest deciding part.
    pub fn why(&self, c: &Condition, env: &mut Env, value: bool) -> Why {
        crate::sexpr::deep(|| match c {
            Condition::Atom(a) => {
                let atom = self.show_atom(a, env);
                Why { text: format!("{atom} {}", truth(value)), fact: Some(self.fact(a, env)), atom: Some(atom) }
            }
            Condition::Equal(a, b, _) => {
                let (x, y) = (self.show_term(a, env), self.show_term(b, env));
                Why::plain(if value {
                    format!("{x} and {y} are the same object")
                } else {
                    format!("{x} and {y} are different objects")
                })
            }
            Condition::Not(inner, _) => {
                let w = self.why(inner, env, !value);
                let text = format!("{} {} because {}", self.show(c, env), truth(value), w.text);
                Why { text, ..w }
            }
            Condition::And(cs, _) if !value => match cs.iter().find(|c| !self.holds(c, &mut env.clone())) {
                Some(c) => self.why(c, env, false),
                None => Why::plain(format!("{} is false", self.show(c, env))),
            },
            Condition::Or(cs, _) if value => match cs.iter().find(|c| self.holds(c, &mut env.clone())) {
                Some(c) => self.why(c, env, true),
                None => Why::plain(format!("{} holds", self.show(c, env))),
            },
            Condition::Or(cs, _) => {
                let parts: Vec<Why> = cs.iter().map(|c| self.why(c, env, false)).collect();
                let texts: Vec<&str> = parts.iter().map(|w| w.text.as_str()).collect();
                let text = if cs.is_empty() {
                    "(or) is false: it has no alternatives".to_string()
                } else {
                    format!("none of the alternatives of {} holds: {}", self.show(c, env), texts.join("; "))
                };
                let first = parts.into_iter().next();
                Why { text, fact: first.as_ref().and_then(|w| w.fact.clone()), atom: first.and_then(|w| w.atom) }
            }
            Condition::Imply(a, b, _) if !value => {
                let w = self.why(b, env, false);
                Why { text: format!("{} (required because {} holds)", w.text, self.show(a, env)), ..w }
            }
            Condition::Exists(vs, body, _) if value => self.witness(vs, body, env, true),
            Condition::Forall(vs, body, _) if !value => self.witness(vs, body, env, false),
            Condition::Exists(vs, body, _) => {
                Why::plain(format!("no {} makes {} true", show_vars(vs), self.show(body, env)))
            }
            _ => Why::plain(format!("{} {}", self.show(c, env), truth(value))),
        })
    }

    /// "for ?x = b1: ..." — the binding that decides an `exists` (true) or a `forall` (false).
    fn witness(&self, vs: &[TypedVar], body: &Condition, env: &mut Env, want: bool) -> Why {
        let Some(mut found) = self.find(vs, body, &mut env.clone(), want) else {
            return Why::plain("the quantifier could not be evaluated".to_string());
        };
        let bound: Vec<String> =
            found[env.len()..].iter().map(|(v, o)| format!("?{v} = {}", self.world.show(o))).collect();
        let w = self.why(body, &mut found, want);
        Why { text: format!("for {}: {}", bound.join(", "), w.text), ..w }
    }

    /// Adds, deletes and cost of an effect, every condition read in the (unchanged) pre-state.
    pub fn collect(&self, e: &Effect, env: &mut Env, out: &mut Changes) {
        crate::sexpr::deep(|| {
            match e {
                Effect::Add(a) => out.adds.push(self.fact(a, env)),
                Effect::Delete(a, _) => out.dels.push(self.fact(a, env)),
                Effect::And(es, _) => es.iter().for_each(|e| self.collect(e, env, out)),
                Effect::When(c, body, _) => {
                    if self.holds(c, env) {
                        self.collect(body, env, out);
                    }
                }
                Effect::Forall(vs, body, _) => self.each(vs, body, env, out),
                Effect::Increase(f, value, _) => {
                    // Only `total-cost` is a metric; other fluents are outside what vilain supports.
                    if !f.function.is("total-cost") {
                        return;
                    }
                    match value {
                        NumericExpr::Number(n, _) => out.cost += n,
                        NumericExpr::Function(g) => {
                            let args: Vec<String> = g.args.iter().map(|t| self.term(t, env)).collect();
                            let key = fact_key(&g.function.text, args.iter().map(String::as_str));
                            match self.world.values.get(&key) {
                                Some(v) => out.cost += v,
                                None => {
                                    let shown: Vec<String> = g.args.iter().map(|t| self.show_term(t, env)).collect();
                                    let mut s = format!("({}", g.function.text);
                                    shown.iter().for_each(|a| s.push_str(&format!(" {a}")));
                                    s.push(')');
                                    out.undefined_cost.get_or_insert(s);
                                }
                            }
                        }
                    }
                }
            }
        })
    }

    fn each(&self, vs: &[TypedVar], body: &Effect, env: &mut Env, out: &mut Changes) {
        crate::sexpr::deep(|| {
            let Some((first, rest)) = vs.split_first() else {
                return self.collect(body, env, out);
            };
            for o in self.world.of_type(first.ty.as_ref()) {
                if !self.spend() {
                    return;
                }
                env.push((first.var.key(), o.to_string()));
                self.each(rest, body, env, out);
                env.pop();
            }
        })
    }
}

#[derive(Default)]
pub(crate) struct Changes {
    pub adds: Vec<Fact>,
    pub dels: Vec<Fact>,
    pub cost: f64,
    /// The first cost function application without a value in `:init`.
    pub undefined_cost: Option<String>,
}

pub(crate) fn show_vars(vs: &[TypedVar]) -> String {
    let parts: Vec<String> = vs.iter().map(|v| format!("?{} - {}", v.var.name, show_type(v.ty.as_ref()))).collect();
    parts.join(" ")
}

/// How many of `vs` must be bound before `c` can be evaluated: one past the last of them that
/// `c` reads free (a repeated name counts at its last, innermost, binding).
fn bound_after(c: &Condition, vs: &[TypedVar]) -> usize {
    let mut n = 0;
    free_vars(c, &mut Vec::new(), &mut |k| {
        if let Some(at) = vs.iter().rposition(|v| v.var.key() == k) {
            n = n.max(at + 1);
        }
    });
    n
}

/// Calls `f` with the key of every variable `c` reads that no quantifier inside `c` binds.
fn free_vars(c: &Condition, inner: &mut Vec<String>, f: &mut impl FnMut(&str)) {
    fn term(t: &Term, inner: &[String], f: &mut impl FnMut(&str)) {
        if let Term::Var(v) = t {
            let k = v.key();
            if !inner.contains(&k) {
                f(&k);
            }
        }
    }
    crate::sexpr::deep(|| match c {
        Condition::Atom(a) => a.args.iter().for_each(|t| term(t, inner, f)),
        Condition::Equal(a, b, _) => {
            term(a, inner, f);
            term(b, inner, f);
        }
        Condition::Not(x, _) => free_vars(x, inner, f),
        Condition::And(xs, _) | Condition::Or(xs, _) => xs.iter().for_each(|x| free_vars(x, inner, f)),
        Condition::Imply(a, b, _) => {
            free_vars(a, inner, f);
            free_vars(b, inner, f);
        }
        Condition::Exists(vs, x, _) | Condition::Forall(vs, x, _) => {
            let depth = inner.len();
            inner.extend(vs.iter().map(|v| v.var.key()));
            free_vars(x, inner, f);
            inner.truncate(depth);
        }
    })
}
