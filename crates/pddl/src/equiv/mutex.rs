//! Invariants of the ground task, for reasoning about goals past the state budget: h² mutexes
//! (`crate::h2`) and exactly-one groups.
//!
//! An exactly-one group is a set of pairwise mutex facts (at most one holds in any reachable
//! state) that holds exactly once initially, and that no action empties: each action that may
//! delete a member either adds a member unconditionally (adds win over deletes) or can only
//! delete members that are false whenever it applies (mutex with its preconditions). Candidate
//! groups are greedy cliques of the mutex graph grown from each initial fact; a candidate that
//! fails the check is dropped, never repaired.
//!
//! Both computations count their work; past the budget there are no invariants (the caller
//! stays undecided).

pub(crate) use crate::h2::Work;
use crate::h2::{get, ones, relaxed, zeros, RelaxedOp, H2};
use crate::task::{FactId, Task};

pub(crate) struct Invariants {
    h2: H2,
    /// Exactly-one groups, each sorted.
    pub groups: Vec<Vec<FactId>>,
    /// Per fact: the groups it is in.
    pub groups_of: Vec<Vec<u32>>,
}

impl Invariants {
    pub fn len(&self) -> usize {
        self.h2.n
    }

    fn row(&self, p: usize) -> &[u64] {
        self.h2.row(p)
    }

    /// `p` holds in some reachable state, as far as h² knows.
    pub fn reachable(&self, p: FactId) -> bool {
        self.pair(p, p)
    }

    /// `p` and `q` may hold together.
    pub fn pair(&self, p: FactId, q: FactId) -> bool {
        self.h2.pair(p, q)
    }

    /// The facts that never hold together with `p` (every fact when `p` never holds).
    pub fn mutex_with(&self, p: FactId) -> impl Iterator<Item = FactId> + '_ {
        let n = self.h2.n;
        zeros(self.row(p as usize)).take_while(move |&q| q < n).map(|q| q as FactId)
    }

    /// h² and the groups of `task`; `None` past the budget.
    pub fn compute(task: &Task, work: &mut Work) -> Option<Invariants> {
        let ops = relaxed(task);
        let h2 = H2::compute(task, &ops, work)?;
        let mut inv = Invariants { h2, groups: Vec::new(), groups_of: Vec::new() };
        inv.find_groups(task, &ops, work)?;
        Some(inv)
    }

    fn compatible(&self, pre: &[FactId], out: &mut [u64]) -> bool {
        self.h2.compatible(pre, out)
    }

    /// Greedy cliques of mutex facts from each initial fact, kept when verified.
    fn find_groups(&mut self, task: &Task, ops: &[RelaxedOp], work: &mut Work) -> Option<()> {
        let (n, words) = (self.h2.n, self.h2.words);
        let reach = self.h2.diag.clone();
        let mutex_row =
            |inv: &Invariants, p: usize| -> Vec<u64> { inv.row(p).iter().zip(&reach).map(|(r, m)| m & !r).collect() };
        let mut init: Vec<FactId> = task.init.clone();
        init.sort_unstable();
        init.dedup();
        let mut candidates: Vec<Vec<FactId>> = Vec::new();
        for &f in &init {
            if !work.spend(words * 4) {
                return None;
            }
            let first = mutex_row(self, f as usize);
            let mut covered = vec![0u64; words];
            let mut any = false;
            for g in ones(&first).collect::<Vec<_>>() {
                if get(&covered, g) {
                    continue;
                }
                any = true;
                let mut clique = vec![f, g as FactId];
                let mut cand: Vec<u64> = first.iter().zip(self.row(g)).map(|(c, r)| c & !r).collect();
                cand[g >> 6] &= !(1 << (g & 63));
                loop {
                    let Some(h) = ones(&cand).next() else { break };
                    if !work.spend(words) {
                        return None;
                    }
                    clique.push(h as FactId);
                    let row = self.row(h);
                    for (c, r) in cand.iter_mut().zip(row) {
                        *c &= !r;
                    }
                    cand[h >> 6] &= !(1 << (h & 63));
                }
                for &m in &clique {
                    covered[m as usize >> 6] |= 1 << (m & 63);
                }
                clique.sort_unstable();
                candidates.push(clique);
            }
            if !any {
                candidates.push(vec![f]);
            }
        }
        candidates.sort();
        candidates.dedup();
        let init_set: std::collections::HashSet<FactId> = init.iter().copied().collect();
        let mut groups_of: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (gi, g) in candidates.iter().enumerate() {
            g.iter().for_each(|&m| groups_of[m as usize].push(gi as u32));
        }
        let mut ok: Vec<bool> =
            candidates.iter().map(|g| g.iter().filter(|m| init_set.contains(m)).count() == 1).collect();
        let mut compat = vec![0u64; words];
        for o in ops {
            if !work.spend(words * (o.pre.len() + 1) + o.dels.len()) {
                return None;
            }
            let touched: Vec<u32> = {
                let mut t: Vec<u32> = o.dels.iter().flat_map(|&d| groups_of[d as usize].iter().copied()).collect();
                t.sort_unstable();
                t.dedup();
                t.retain(|&gi| ok[gi as usize]);
                t
            };
            if touched.is_empty() || !self.compatible(&o.pre, &mut compat) {
                continue;
            }
            for gi in touched {
                let g = &candidates[gi as usize];
                let refills = o.sure_adds.iter().any(|a| g.binary_search(a).is_ok());
                // Otherwise every member it may delete must be false whenever it applies.
                let harmless = o.dels.iter().filter(|d| g.binary_search(d).is_ok()).all(|&d| !get(&compat, d as usize));
                if !(refills || harmless) {
                    ok[gi as usize] = false;
                }
            }
        }
        let groups: Vec<Vec<FactId>> = candidates.into_iter().zip(&ok).filter(|(_, &k)| k).map(|(g, _)| g).collect();
        let mut groups_of: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (gi, g) in groups.iter().enumerate() {
            g.iter().for_each(|&m| groups_of[m as usize].push(gi as u32));
        }
        self.groups = groups;
        self.groups_of = groups_of;
        Some(())
    }
}
