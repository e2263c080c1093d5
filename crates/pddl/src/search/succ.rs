//! Successor generation without scanning all operators, and operator application on packed
//! states by word masks.
//!
//! Each operator is filed under one of its positive preconditions (the one of the predicate
//! with most ground facts, i.e. the most specific and most rarely true), so a state only looks
//! at operators filed under its true facts. The operators of one bucket often share more of
//! their precondition than the key fact (hanoi's `(move ?d ?from ?to)` filed under
//! `(on ?d ?from)` all need `(clear ?d)`): that common part is tested once per bucket, and
//! rejects most buckets before any operator is looked at. Conditions are stored as
//! `(word, must-be-set, must-be-clear)` triples, one memory stream per bucket, because chasing
//! each operator's fact lists would take most of the search's time on small tasks.

use super::masks::{intersect, subtract, word_effects, word_tests, WordEffect, WordTest};
use crate::task::{Cond, FactId, OpId, Task};
use std::collections::HashMap;

/// A condition: its first word test inline (most conditions of small tasks fit one word, and
/// the inline test saves an indirection per operator), the others as a range into `tests`.
#[derive(Clone, Copy, Debug)]
struct Test {
    first: WordTest,
    from: u32,
    to: u32,
}

impl Test {
    fn new(t: &[WordTest], tests: &mut Vec<WordTest>) -> Test {
        let (first, more) = t.split_first().map_or((WordTest::NONE, &[][..]), |(f, m)| (*f, m));
        let from = tests.len() as u32;
        tests.extend_from_slice(more);
        Test { first, from, to: tests.len() as u32 }
    }
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    op: OpId,
    /// This operator's precondition, less what its bucket tests.
    test: Test,
    /// A residual formula remains to be evaluated on the full condition.
    formula: bool,
}

/// The operators filed under one fact, and what all of them need besides it.
///
/// Operators whose only other need is one fact of the same word (hanoi's `(clear ?to)`, a
/// truck's `(at ?t ?from)`...) form a switch: the state's word, masked, says at once which
/// of them apply, instead of a test per operator. The others are tested one by one.
#[derive(Clone, Copy, Debug)]
struct Bucket {
    from: u32,
    to: u32,
    common: Test,
    switch_word: u32,
    /// The facts the switch looks at; 0: no switch.
    switch_mask: u64,
    /// Into `switch_start`: one start per bit of the mask, then the end.
    switch_from: u32,
}

impl Bucket {
    const EMPTY: Bucket = Bucket {
        from: 0,
        to: 0,
        common: Test { first: WordTest::NONE, from: 0, to: 0 },
        switch_word: 0,
        switch_mask: 0,
        switch_from: 0,
    };
}

pub struct SuccessorGenerator {
    /// Per fact, and last for the operators without positive preconditions.
    buckets: Vec<Bucket>,
    /// The facts with operators filed under them, as a mask over the state's words: a state's
    /// true facts without operators cost nothing.
    keyed: Vec<u64>,
    entries: Vec<Entry>,
    tests: Vec<WordTest>,
    switch_start: Vec<u32>,
    switch_ops: Vec<OpId>,
    /// Per operator: range into `effects`; `None` for conditional effects (the slow path).
    effect_range: Vec<Option<(u32, u32)>>,
    effects: Vec<WordEffect>,
    /// The task has axioms: successors need their derived facts recomputed (else the call
    /// is skipped, a few per cent of a blind search's time).
    axioms: bool,
}

fn key_fact(task: &Task, cond: &Cond, per_pred: &HashMap<u32, usize>, users: &[u32]) -> Option<FactId> {
    cond.pos.iter().copied().max_by_key(|&f| {
        let p = task.fact_atoms[f as usize].0;
        (per_pred.get(&p).copied().unwrap_or(0), u32::MAX - users[f as usize], f)
    })
}

impl SuccessorGenerator {
    pub fn new(task: &Task) -> SuccessorGenerator {
        SuccessorGenerator::without(task, &[])
    }

    /// A generator that never yields the operators of `pruned` (sorted), such as
    /// [`prune::dead_end_ops`](super::prune::dead_end_ops).
    pub fn without(task: &Task, pruned: &[OpId]) -> SuccessorGenerator {
        let n = task.fact_names.len();
        // Facts per predicate: a proxy for how rarely a fact is true.
        let mut per_pred: HashMap<u32, usize> = HashMap::new();
        for (p, _) in &task.fact_atoms {
            *per_pred.entry(*p).or_default() += 1;
        }
        // How many operators need each fact: ties go to the less shared fact.
        let mut users = vec![0u32; n];
        for o in &task.ops {
            for &f in &o.pre.pos {
                users[f as usize] += 1;
            }
        }
        // Bucket `n` holds the operators with no positive precondition.
        let mut buckets: Vec<Vec<OpId>> = vec![Vec::new(); n + 1];
        for (i, o) in task.ops.iter().enumerate() {
            // A fact both needed and forbidden: never applicable (word tests cannot say so).
            if o.pre.neg.iter().any(|f| o.pre.pos.contains(f)) || pruned.binary_search(&(i as OpId)).is_ok() {
                continue;
            }
            let k = key_fact(task, &o.pre, &per_pred, &users).map_or(n, |f| f as usize);
            buckets[k].push(i as OpId);
        }
        let mut g = SuccessorGenerator {
            buckets: vec![Bucket::EMPTY; n + 1],
            keyed: vec![0; task.words()],
            entries: Vec::with_capacity(task.ops.len()),
            tests: Vec::new(),
            switch_start: Vec::new(),
            switch_ops: Vec::new(),
            effect_range: Vec::with_capacity(task.ops.len()),
            effects: Vec::new(),
            axioms: !task.axioms.list.is_empty(),
        };
        for (f, ops) in buckets.iter().enumerate() {
            if ops.is_empty() {
                continue;
            }
            let own: Vec<Vec<WordTest>> = ops
                .iter()
                .map(|&o| {
                    let pre = &task.ops[o as usize].pre;
                    // The key fact is known true when its bucket is visited.
                    let pos: Vec<FactId> = pre.pos.iter().copied().filter(|&p| p as usize != f).collect();
                    word_tests(&pos, &pre.neg)
                })
                .collect();
            let common_tests = if ops.len() > 1 { intersect(&own) } else { Vec::new() };
            let rest: Vec<Vec<WordTest>> = own.iter().map(|t| subtract(t, &common_tests)).collect();
            let single_bit = |i: usize| {
                let r = &rest[i];
                (r.len() == 1
                    && r[0].clear == 0
                    && r[0].set.count_ones() == 1
                    && task.ops[ops[i] as usize].pre.formula.is_none())
                .then(|| r[0].word)
            };
            // The word most single-fact operators look at; a switch pays from two operators.
            let mut words: Vec<u32> = (0..ops.len()).filter_map(single_bit).collect();
            words.sort_unstable();
            let switch_word = words
                .chunk_by(|a, b| a == b)
                .max_by_key(|c| (c.len(), std::cmp::Reverse(c[0])))
                .filter(|c| c.len() >= 2)
                .map(|c| c[0]);
            let in_switch = |i: usize| switch_word.is_some() && single_bit(i) == switch_word;
            let from = g.entries.len() as u32;
            for (i, (&o, t)) in ops.iter().zip(&rest).enumerate() {
                if !in_switch(i) {
                    let formula = task.ops[o as usize].pre.formula.is_some();
                    g.entries.push(Entry { op: o, test: Test::new(t, &mut g.tests), formula });
                }
            }
            let to = g.entries.len() as u32;
            let mut switched: Vec<(u32, OpId)> =
                (0..ops.len()).filter(|&i| in_switch(i)).map(|i| (rest[i][0].set.trailing_zeros(), ops[i])).collect();
            switched.sort_by_key(|&(bit, _)| bit);
            let switch_mask = switched.iter().fold(0u64, |m, &(bit, _)| m | 1 << bit);
            let switch_from = g.switch_start.len() as u32;
            for (k, &(bit, o)) in switched.iter().enumerate() {
                if k == 0 || switched[k - 1].0 != bit {
                    g.switch_start.push(g.switch_ops.len() as u32);
                }
                g.switch_ops.push(o);
            }
            g.switch_start.push(g.switch_ops.len() as u32);
            let common = Test::new(&common_tests, &mut g.tests);
            if f < n {
                g.keyed[f >> 6] |= 1 << (f & 63);
            }
            g.buckets[f] = Bucket { from, to, common, switch_word: switch_word.unwrap_or(0), switch_mask, switch_from };
        }
        for o in &task.ops {
            if o.cond.is_empty() {
                let from = g.effects.len() as u32;
                g.effects.extend(word_effects(&o.add, &o.del));
                g.effect_range.push(Some((from, g.effects.len() as u32)));
            } else {
                g.effect_range.push(None);
            }
        }
        g
    }

    #[inline(always)]
    fn passes(&self, t: &Test, s: &[u64]) -> bool {
        t.first.passes(s) && (t.from == t.to || self.tests[t.from as usize..t.to as usize].iter().all(|x| x.passes(s)))
    }

    #[inline(always)]
    fn visit(&self, task: &Task, b: &Bucket, s: &[u64], out: &mut Vec<OpId>) {
        if !self.passes(&b.common, s) {
            return;
        }
        for e in &self.entries[b.from as usize..b.to as usize] {
            if self.passes(&e.test, s) && (!e.formula || task.applicable(e.op, s)) {
                out.push(e.op);
            }
        }
        let mut x = s[b.switch_word as usize] & b.switch_mask;
        while x != 0 {
            let bit = x.trailing_zeros();
            x &= x - 1;
            let k = b.switch_from as usize + (b.switch_mask & ((1u64 << bit) - 1)).count_ones() as usize;
            let (lo, hi) = (self.switch_start[k] as usize, self.switch_start[k + 1] as usize);
            // Pushed one by one: a copy call costs more than the two or three operators here.
            for &o in &self.switch_ops[lo..hi] {
                out.push(o);
            }
        }
    }

    /// Applicable operators of `s`, in a deterministic order.
    pub fn applicable(&self, task: &Task, s: &[u64], out: &mut Vec<OpId>) {
        out.clear();
        if let Some(b) = self.buckets.last().filter(|b| b.from < b.to || b.switch_mask != 0) {
            self.visit(task, b, s, out);
        }
        for (w, (&word, &keyed)) in s.iter().zip(&self.keyed).enumerate() {
            let mut x = word & keyed;
            while x != 0 {
                let f = w * 64 + x.trailing_zeros() as usize;
                x &= x - 1;
                self.visit(task, &self.buckets[f], s, out);
            }
        }
    }

    /// Writes the successor of `s` under `op` into `out` (same length), as [`Task::apply`].
    #[inline]
    pub fn apply(&self, task: &Task, op: OpId, s: &[u64], out: &mut [u64]) {
        let Some((lo, hi)) = self.effect_range[op as usize] else {
            return task.apply(op, s, out);
        };
        out.copy_from_slice(s);
        for e in &self.effects[lo as usize..hi as usize] {
            let w = &mut out[e.word as usize];
            *w = (*w & !e.clear) | e.set;
        }
        if self.axioms {
            task.axioms.evaluate(out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{CondEffect, Op};

    fn task(ops: Vec<Op>, facts: usize) -> Task {
        Task {
            fact_names: (0..facts).map(|i| format!("(f{i})")).collect(),
            fact_atoms: (0..facts).map(|i| (0, vec![i as u32])).collect(),
            ops,
            schema_names: vec!["a".into()],
            objects: Vec::new(),
            init: Vec::new(),
            goal: Cond::default(),
            unit_cost: true,
            axioms: Default::default(),
        }
    }

    fn op(pos: &[u32], neg: &[u32], add: &[u32], del: &[u32]) -> Op {
        Op {
            pre: Cond { pos: pos.to_vec(), neg: neg.to_vec(), formula: None },
            add: add.to_vec(),
            del: del.to_vec(),
            cost: 1,
            ..Op::default()
        }
    }

    /// The generator agrees with checking every operator, on every state of a small task with
    /// facts spread over several words, shared and negative preconditions.
    #[test]
    fn agrees_with_a_scan() {
        let facts = 140;
        let mut ops = Vec::new();
        for i in 0..60u32 {
            let a = (i * 7) % facts as u32;
            let b = (i * 13 + 5) % facts as u32;
            let c = (i * 31 + 64) % facts as u32;
            ops.push(op(&[a, b], &[c], &[c], &[a]));
            ops.push(op(&[a, 3], &[], &[b], &[3]));
            ops.push(op(&[], &[a], &[a, b], &[b]));
        }
        let mut with_cond = op(&[1], &[], &[2], &[]);
        with_cond.cond.push(CondEffect { cond: Cond { pos: vec![4], ..Cond::default() }, add: vec![5], del: vec![1] });
        ops.push(with_cond);
        let t = task(ops, facts);
        let g = SuccessorGenerator::new(&t);
        let mut rng = 0x1234_5678_9abc_def0u64;
        let mut out = Vec::new();
        for _ in 0..500 {
            let mut s = vec![0u64; t.words()];
            for w in s.iter_mut() {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                *w = rng;
            }
            s[2] &= (1 << (facts - 128)) - 1;
            g.applicable(&t, &s, &mut out);
            let mut scan: Vec<OpId> = (0..t.ops.len() as OpId).filter(|&o| t.applicable(o, &s)).collect();
            let mut got = out.clone();
            got.sort();
            scan.sort();
            assert_eq!(got, scan);
            for o in 0..t.ops.len() as OpId {
                let (mut a, mut b) = (s.clone(), s.clone());
                t.apply(o, &s, &mut a);
                g.apply(&t, o, &s, &mut b);
                assert_eq!(a, b, "operator {o}");
            }
        }
    }
}
