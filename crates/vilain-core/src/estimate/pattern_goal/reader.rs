//! The constructions: actions on objects, placements, chains, ordered lists, stacks,
//! surfaces, and size constraints, each writing goal atoms and the evidence for the init.

use super::phrases::{err, El, Np, Resolver};
use super::words::{Order, Tok};
use super::{GoalError, GoalErrorKind, GoalGrammar, PatternGoal, StackOrder, StackTop};
use crate::estimate::geometric_init::Described;

pub(super) struct Reader<'a> {
    pub(super) g: &'a GoalGrammar,
    pub(super) r: Resolver<'a>,
    pub(super) out: PatternGoal,
    /// The clause being read, and for each placement atom the clause that wrote it: a later
    /// clause that places the same object again says where it ends up ("put the tomato on the
    /// board, slice it, then move it to the bowl").
    pub(super) clause: usize,
    pub(super) placed: Vec<(String, usize)>,
    /// Where things stack by size: orders told without a place ("from top to bottom: A, B, C"),
    /// top first, each checked at the end against the stacks the goal builds.
    pub(super) checks: Vec<(Vec<usize>, usize)>,
    /// "in the same order as now": the goal's stacks must keep the scene's order.
    pub(super) same_order: Option<usize>,
    /// The sentence being read, and what each sentence did to its objects, for "do the same
    /// with ...": an action, or a plain placement (relation, place).
    pub(super) sentence: usize,
    pub(super) ops: Vec<(usize, Op)>,
    /// "reverse the stack": its atoms and its blocks bottom first; while `checking`, what a
    /// clause would add must be among those atoms (the first that is not is kept here).
    pub(super) reversed: Option<(Vec<String>, Vec<usize>)>,
    pub(super) checking: bool,
    pub(super) check_failed: Option<String>,
    /// "move the whole tower onto ...": the scene's stack moved in its order.
    pub(super) moved_stack: bool,
    /// The clause being read says what holds now ("the carrot is already sliced on the
    /// board"): "already", and no verb that acts or places.
    pub(super) said_now: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Op {
    Action(usize),
    Place(usize, usize),
    /// Anything else ("stack", "chain", "surface"): not repeated.
    Other,
}

pub(super) fn fill(template: &str, x: &str, y: Option<&str>) -> String {
    let t = template.to_ascii_lowercase().replace("?x", &x.to_ascii_lowercase());
    match y {
        Some(y) => t.replace("?y", &y.to_ascii_lowercase()),
        None => t,
    }
}

impl Reader<'_> {
    /// Ends a purpose checked against the reversed stack: what it would have added must all
    /// have been among the reversed stack's atoms.
    pub(super) fn end_check(&mut self) -> Result<(), GoalError> {
        self.checking = false;
        match self.check_failed.take() {
            Some(a) => Err(err(
                GoalErrorKind::Contradiction,
                None,
                None,
                format!("the purpose after reversing the stack does not hold of the reversed stack ({a})"),
            )),
            None => Ok(()),
        }
    }

    pub(super) fn push(&mut self, atom: String) {
        if self.checking {
            if !self.reversed.as_ref().is_some_and(|(r, _)| r.contains(&atom)) {
                self.check_failed.get_or_insert(atom);
            }
            return;
        }
        if !self.out.atoms.contains(&atom) {
            self.out.atoms.push(atom);
        }
    }

    pub(super) fn name(&self, i: usize) -> String {
        self.r.things[i].name.to_ascii_lowercase()
    }

    /// Adjectives of a list: each phrase's own, and an earlier one's for a phrase without a
    /// determiner ("the sliced cucumbers and tomatoes").
    pub(super) fn adjectives(&mut self, list: &[(Np, Vec<usize>)]) {
        let mut carried: Vec<(usize, String, bool)> = Vec::new();
        for (np, objs) in list {
            if !np.adjectives.is_empty() {
                carried = np.adjectives.clone();
            } else if np.det {
                carried.clear();
            }
            for (a, word, already) in carried.clone() {
                let action = &self.g.actions[a];
                for &i in objs {
                    if !self.r.things[i].is(&action.class) {
                        continue;
                    }
                    let atom = fill(&action.emit, &self.name(i), None);
                    self.push(atom);
                    self.out.evidence.described.push(Described { object: self.name(i), word: word.clone(), already });
                }
            }
            // Said after the phrase: asked for ("once sliced"), unless it holds already.
            for (a, word, already) in &np.post {
                let action = &self.g.actions[*a];
                for &i in objs {
                    if !self.r.things[i].is(&action.class) {
                        continue;
                    }
                    let atom = fill(&action.emit, &self.name(i), None);
                    self.push(atom.clone());
                    if *already {
                        let d = Described { object: self.name(i), word: word.clone(), already: true };
                        self.out.evidence.described.push(d);
                    } else {
                        self.out.evidence.asked.insert(atom);
                    }
                }
            }
        }
    }

    /// "the tomato is already cut", "I want the carrot sliced": what is said of the objects.
    pub(super) fn state(&mut self, els: &[El]) -> Result<(), GoalError> {
        let mut list = Vec::new();
        for el in els {
            if let El::Np(np) = el {
                let class = np
                    .post
                    .first()
                    .or(np.adjectives.first())
                    .map_or("", |(a, ..)| self.g.actions[*a].class.as_str())
                    .to_string();
                for objs in self.r.resolve(np, &class)? {
                    list.push((np.clone(), objs));
                }
            }
        }
        self.adjectives(&list);
        let objs: Vec<usize> = list.iter().flat_map(|(_, o)| o.clone()).collect();
        let names: Vec<String> = objs.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("state of {}", names.join(", ")));
        self.r.last = objs;
        Ok(())
    }

    /// Takes out the placements of `x` by `emit` that an earlier clause wrote.
    fn replace_earlier(&mut self, emit: &str, x: &str) {
        let shape: Vec<String> = fill(emit, x, Some("\u{1}")).split_whitespace().map(str::to_string).collect();
        let fits = |a: &str| {
            let w: Vec<&str> = a.split_whitespace().collect();
            w.len() == shape.len() && shape.iter().zip(&w).all(|(s, w)| s.contains('\u{1}') || s == w)
        };
        let clause = self.clause;
        let earlier: Vec<String> =
            self.placed.iter().filter(|(a, c)| *c < clause && fits(a)).map(|(a, _)| a.clone()).collect();
        if earlier.is_empty() || self.checking {
            return;
        }
        self.out.atoms.retain(|a| !earlier.contains(a));
        self.placed.retain(|(a, _)| !earlier.contains(a));
        self.out.patterns.push(format!("placed again later: {} replaced", earlier.join(", ")));
    }

    /// An object goes to one place, and on a stack one thing sits on another: "move the disks to
    /// the third peg, then the green disk to peg 2" asks for both, which cannot hold together.
    pub(super) fn one_place_each(&self) -> Result<(), GoalError> {
        let mut seen: Vec<&str> = Vec::new();
        for rel in &self.g.relations {
            let Some(pred) = rel.emit.trim().strip_prefix('(').and_then(|t| t.split_whitespace().next()) else {
                continue;
            };
            // "under" writes `on` the other way round: each predicate once, by its first relation.
            if seen.contains(&pred) {
                continue;
            }
            seen.push(pred);
            let shape: Vec<&str> = rel.emit.trim_matches(|c| c == '(' || c == ')').split_whitespace().collect();
            let (Some(xi), Some(yi)) = (shape.iter().position(|w| *w == "?x"), shape.iter().position(|w| *w == "?y"))
            else {
                continue;
            };
            let pairs: Vec<(&str, &str)> = self
                .out
                .atoms
                .iter()
                .map(|a| a.trim_matches(|c| c == '(' || c == ')').split_whitespace().collect::<Vec<_>>())
                .filter(|w| w.len() == shape.len() && w[0] == pred.to_ascii_lowercase())
                .map(|w| (w[xi], w[yi]))
                .collect();
            let stacked = rel.chain || rel.stack.is_some();
            // "pink on red, and the blocks on the table": on the table and on red at once.
            for (x, y) in &pairs {
                let on_surface = self.g.surfaces.iter().find(|s| self.out.atoms.contains(&fill(&s.emit, x, None)));
                if let Some(s) = on_surface {
                    return Err(err(
                        GoalErrorKind::Contradiction,
                        None,
                        Some(x),
                        format!(
                            "the goal asks for ({pred} {x} {y}) and {}, which cannot both hold",
                            fill(&s.emit, x, None)
                        ),
                    ));
                }
            }
            for (k, (x, y)) in pairs.iter().enumerate() {
                let clash =
                    pairs[k + 1..].iter().find(|(x2, y2)| (x2 == x && y2 != y) || (stacked && y2 == y && x2 != x));
                if let Some((x2, y2)) = clash {
                    return Err(err(
                        GoalErrorKind::Contradiction,
                        None,
                        Some(x),
                        format!("the goal asks for ({pred} {x} {y}) and ({pred} {x2} {y2}), which cannot both hold"),
                    ));
                }
            }
            if stacked {
                super::cycles::no_ring(pred, &pairs)?;
            }
        }
        Ok(())
    }

    /// An object a plain placement moves ("put the carrot in the bowl") that an action could
    /// change ("slice"), where the instruction says that action of other objects and nothing of
    /// it ("tomato: cut it; then the tomato and the carrot into the bowl"): whether it should be
    /// sliced too, or is already, is not said, and is not guessed. Stacks and chains (blocks, disks) are not asked.
    pub(super) fn states_said(&self) -> Result<(), GoalError> {
        for rel in self.g.relations.iter().filter(|r| !r.chain && r.stack.is_none()) {
            for (i, t) in self.r.things.iter().enumerate() {
                let name = self.name(i);
                let placed = self.placed.iter().any(|(a, _)| {
                    let y = a.split_whitespace().last().map(|w| w.trim_end_matches(')')).unwrap_or("");
                    *a == fill(&rel.emit, &name, Some(y))
                });
                if !placed {
                    continue;
                }
                for action in self.g.actions.iter().filter(|a| t.is(&a.class)) {
                    let atom = fill(&action.emit, &name, None);
                    // Only beside another object that the action is said of: "put the carrot on
                    // the board" alone says the carrot is moved as it is.
                    let said_of_others = (0..self.r.things.len())
                        .any(|j| j != i && self.out.atoms.contains(&fill(&action.emit, &self.name(j), None)));
                    if said_of_others && !self.out.atoms.contains(&atom) {
                        return Err(err(
                            GoalErrorKind::Incomplete,
                            None,
                            Some(&name),
                            format!(
                                "the instruction places {name} and does not say whether it is {} or should be: \
                                 say so (\"the {name}, already {}\" or \"{} the {name}\")",
                                action.adjectives.first().map_or("changed", String::as_str),
                                action.adjectives.first().map_or("changed", String::as_str),
                                action.words.first().map_or("change", String::as_str),
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// "clear" (the action whose adjective is "clear") of a block that the goal stacks something
    /// on ("put pink on red, with nothing on red") cannot hold.
    pub(super) fn clear_tops_free(&self) -> Result<(), GoalError> {
        let Some(clear) = self.g.actions.iter().find(|a| a.adjectives.iter().any(|w| w.eq_ignore_ascii_case("clear")))
        else {
            return Ok(());
        };
        // The first chain relation says which side is below ("under" writes it the other way).
        if let Some(rel) = self.g.relations.iter().find(|r| r.chain) {
            for y in 0..self.r.things.len() {
                let yname = self.name(y);
                if !self.out.atoms.contains(&fill(&clear.emit, &yname, None)) {
                    continue;
                }
                for x in 0..self.r.things.len() {
                    let atom = fill(&rel.emit, &self.name(x), Some(&yname));
                    if x != y && self.out.atoms.contains(&atom) {
                        return Err(err(
                            GoalErrorKind::Contradiction,
                            None,
                            Some(&yname),
                            format!(
                                "the goal asks for {atom} and {}, which cannot both hold",
                                fill(&clear.emit, &yname, None)
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// "take the tomato": the objects, for a pronoun or an omitted object after it; no goal.
    pub(super) fn introduce(&mut self, els: &[El]) -> Result<(), GoalError> {
        let mut kinds: Vec<&str> = self.g.relations.iter().map(|r| r.x.as_str()).collect();
        kinds.extend(self.g.actions.iter().map(|a| a.class.as_str()));
        let class = kinds.join("|");
        let mut objs = Vec::new();
        // "grab the sliced carrot": a state said before the noun, of an action that makes
        // things ("sliced"), holds as it does in "put the sliced carrot in the bowl"; a state
        // that makes nothing ("the clear block") only picks the object out.
        let mut stated = Vec::new();
        for el in els {
            if let El::Np(np) = el {
                let makes = !np.adjectives.is_empty()
                    && np.adjectives.iter().all(|(a, _, _)| !self.g.actions[*a].results.is_empty());
                for o in self.r.resolve(np, &class)? {
                    if makes {
                        stated.push((np.clone(), o.clone()));
                    }
                    objs.extend(o);
                }
            }
        }
        self.adjectives(&stated);
        let names: Vec<String> = objs.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("named: {}", names.join(", ")));
        self.r.last = objs;
        Ok(())
    }

    pub(super) fn action(&mut self, a: usize, els: &[El], verb: &Tok) -> Result<(), GoalError> {
        let action = &self.g.actions[a];
        let mut list = Vec::new();
        // Only called without relations; an order word means nothing to an action.
        for el in els {
            if let El::Np(np) = el {
                for objs in self.r.resolve(np, &action.class)? {
                    list.push((np.clone(), objs));
                }
            }
        }
        if list.is_empty() {
            return Err(err(
                GoalErrorKind::Incomplete,
                Some(verb.col),
                Some(&verb.text),
                format!("`{}` names no object", verb.text),
            ));
        }
        let objs: Vec<usize> = list.iter().flat_map(|(_, o)| o.clone()).collect();
        self.ops.push((self.sentence, Op::Action(a)));
        for &i in &objs {
            self.r.acted.push((self.clause, a, i));
            let atom = fill(&action.emit, &self.name(i), None);
            self.out.evidence.asked.insert(atom.clone());
            self.push(atom);
        }
        self.adjectives(&list);
        let names: Vec<String> = objs.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("action `{}` on {}", verb.text, names.join(", ")));
        self.r.last = objs;
        Ok(())
    }

    /// Relations: "X and Y in Z", chains "A over B over C, D over E", stacks "all disks to P".
    pub(super) fn relation(&mut self, els: &[El], order: Option<Order>) -> Result<(), GoalError> {
        let resumed = self.resumptive(els);
        let els = resumed.as_deref().unwrap_or(els);
        let (rels, text, col) = els
            .iter()
            .find_map(|e| match e {
                El::Rel(r, t, c) => Some((r.clone(), t.clone(), *c)),
                _ => None,
            })
            .expect("called with a relation");
        let rel_count = els.iter().filter(|e| matches!(e, El::Rel(..))).count();
        if rel_count > 1 && rels.iter().all(|&ri| !self.g.relations[ri].chain) {
            // "the carrot in the bowl and the tomato on the board": one placement per group;
            // a group without a relation word joins the next ("the carrot and the tomato in ...").
            let mut pending: Vec<El> = Vec::new();
            for group in els.split(|e| matches!(e, El::Conj)) {
                if !pending.is_empty() {
                    pending.push(El::Conj);
                }
                pending.extend(group.iter().cloned());
                match group.iter().filter(|e| matches!(e, El::Rel(..))).count() {
                    0 => {}
                    // Each group is read with one relation word, so this never recurses again.
                    1 => self.relation(&std::mem::take(&mut pending), order)?,
                    _ => {
                        return Err(err(
                            GoalErrorKind::Incomplete,
                            Some(col),
                            Some(&text),
                            format!("`{text}` does not chain"),
                        ))
                    }
                }
            }
            if !pending.is_empty() {
                return Err(err(
                    GoalErrorKind::Incomplete,
                    Some(col),
                    Some(&text),
                    "objects after the last place have no place".into(),
                ));
            }
            return Ok(());
        }
        // "put the green block on the table": a surface ends a placement, never a chain.
        let ends_on_surface =
            els.iter().rev().find_map(|e| if let El::Np(n) = e { Some(n) } else { None }).is_some_and(|n| {
                n.nouns
                    .last()
                    .is_some_and(|w| self.g.surfaces.iter().any(|s| s.words.iter().any(|x| x.eq_ignore_ascii_case(w))))
            });
        let mut first = None;
        for &ri in &rels {
            let saved = (self.out.clone(), self.r.last.clone(), self.r.warnings.len());
            let res = if self.g.relations[ri].chain && !ends_on_surface {
                self.chain(ri, els)
            } else {
                self.place(ri, els, &text, col, order)
            };
            match res {
                Ok(()) => {
                    if order.is_some() && self.g.relations[ri].stack.is_none() {
                        self.r
                            .warnings
                            .push("an order (\"from bottom to top\") beside explicit relations is ignored".into());
                    }
                    return Ok(());
                }
                Err(e) => {
                    (self.out, self.r.last) = (saved.0, saved.1);
                    self.r.warnings.truncate(saved.2);
                    first.get_or_insert(e);
                }
            }
        }
        Err(first.expect("a relation word has at least one relation"))
    }

    /// "the bowl should end up with A and B in it", "a bowl with A in it", "the bowl should
    /// have A in it": the place named first, "in it" at the end says it again. The elements
    /// with that place once, or none where no place comes first.
    fn resumptive(&self, els: &[El]) -> Option<Vec<El>> {
        let n = els.len();
        let it = |e: &El| matches!(e, El::Np(p) if p.pronoun && p.nouns.is_empty() && !p.both && !p.relative);
        let forward = |e: &El| matches!(e, El::Rel(rs, ..) if rs.iter().any(|&i| !self.g.relations[i].reverse));
        let reverse = |e: &El| matches!(e, El::Rel(rs, ..) if rs.iter().all(|&i| self.g.relations[i].reverse));
        if n < 4 || !it(&els[n - 1]) || !forward(&els[n - 2]) {
            return None;
        }
        let body = &els[..n - 2];
        let place = |e: &El| matches!(e, El::Np(p) if !p.pronoun && !p.nouns.is_empty());
        if body.iter().any(reverse) && body.iter().filter(|e| matches!(e, El::Rel(..))).count() == 1 {
            return Some(body.to_vec());
        }
        // "a bowl with A and B in it", "the bowl should have A in it".
        let objects_at = match body {
            [p, El::With, ..] if place(p) => 2,
            [p, El::Np(_), ..] if place(p) => 1,
            _ => return None,
        };
        if body.iter().any(|e| matches!(e, El::Rel(..) | El::With)) && objects_at == 1 {
            return None;
        }
        if body[objects_at..].iter().any(|e| matches!(e, El::Rel(..) | El::With)) {
            return None;
        }
        let mut out = body[objects_at..].to_vec();
        out.push(els[n - 2].clone());
        out.push(body[0].clone());
        Some(out)
    }

    pub(super) fn place(
        &mut self,
        ri: usize,
        els: &[El],
        text: &str,
        col: usize,
        order: Option<Order>,
    ) -> Result<(), GoalError> {
        let rel = self.g.relations[ri].clone();
        let at = els.iter().position(|e| matches!(e, El::Rel(..))).expect("has a relation");
        let incomplete = |m: String| err(GoalErrorKind::Incomplete, Some(col), Some(text), m);
        if els[at + 1..].iter().any(|e| matches!(e, El::Rel(..))) {
            return Err(incomplete(format!("`{text}` does not chain")));
        }
        // "the bowl should contain X": the place comes first.
        let (before, after) = if rel.reverse { (&els[at + 1..], &els[..at]) } else { (&els[..at], &els[at + 1..]) };
        // "in the bowl along with the carrot": more objects after the place.
        let with = after.iter().position(|e| matches!(e, El::With)).unwrap_or(after.len());
        let nps = |e: &[El]| -> Vec<Np> {
            e.iter().filter_map(|e| if let El::Np(n) = e { Some(n.clone()) } else { None }).collect()
        };
        let right = nps(&after[..with]);
        let mut left = Vec::new();
        let listed: Vec<Np> = nps(before).into_iter().chain(nps(&after[with..])).collect();
        // "on the last peg, bottom to top: orange, pink, orange": a colour named again is told
        // apart by the size rule.
        let sized = match order {
            Some(o) if listed.len() >= 2 => {
                let refs: Vec<&Np> = listed.iter().collect();
                self.by_size_rule(&rel, &refs, &rel.x, o)?
            }
            _ => None,
        };
        if let Some(picked) = sized {
            left.extend(listed.iter().cloned().zip(picked).map(|(np, o)| (np, vec![o])));
        } else {
            for np in &listed {
                for objs in self.r.resolve(np, &rel.x)? {
                    left.push((np.clone(), objs));
                }
            }
        }
        if nps(before).is_empty() && !self.r.last.is_empty() {
            // "slice the carrot and put in the bowl": the objects of the clause before.
            let last: Vec<usize> = self.r.last.iter().copied().filter(|&i| self.r.things[i].is(&rel.x)).collect();
            if !last.is_empty() {
                left.insert(0, (Np { pronoun: true, ..Np::default() }, last));
            }
        }
        if left.is_empty() || right.len() != 1 {
            return Err(incomplete(format!("`{text}` needs one or more objects before it and one place after it")));
        }
        // "in the bowl, both sliced": said of what goes there.
        if !right[0].post.is_empty() {
            for (np, _) in &mut left {
                np.post.extend(right[0].post.iter().cloned());
            }
        }
        let right: Vec<&Np> = right.iter().collect();
        let surface = right[0]
            .nouns
            .last()
            .and_then(|w| self.g.surfaces.iter().find(|s| s.words.iter().any(|x| x.eq_ignore_ascii_case(w))));
        if let Some(surface) = surface {
            self.ops.push((self.sentence, Op::Other));
            let xs: Vec<usize> =
                left.iter().flat_map(|(_, o)| o.clone()).filter(|&x| self.r.things[x].is(&surface.class)).collect();
            if xs.is_empty() {
                return Err(incomplete(format!("nothing before `{text}` can go on `{}`", right[0].text)));
            }
            for &x in &xs {
                let atom = fill(&surface.emit, &self.name(x), None);
                self.push(atom);
            }
            let names: Vec<String> = xs.iter().map(|&i| self.name(i)).collect();
            self.out.patterns.push(format!("surface `{}`: {}", right[0].text, names.join(", ")));
            self.adjectives(&left);
            self.r.last = xs;
            return Ok(());
        }
        let target = self.r.resolve(right[0], &rel.y)?;
        let [target] = target.as_slice() else { return Err(incomplete(format!("one place after `{text}`"))) };
        let [y] = target.as_slice() else {
            return Err(err(
                GoalErrorKind::Ambiguous,
                Some(right[0].col),
                Some(&right[0].text),
                format!("`{}` is more than one place", right[0].text),
            ));
        };
        // "the stack of disks" names the disks twice; each is placed once.
        let mut xs: Vec<usize> = Vec::new();
        for x in left.iter().flat_map(|(_, o)| o.iter().copied()) {
            if x != *y && !xs.contains(&x) {
                xs.push(x);
            }
        }
        let emit = rel.emit.clone();
        let yname = self.name(*y);
        let stack = rel.stack;
        if self.said_now && stack.is_none() && !rel.chain {
            // "both should be sliced and in the bowl; the carrot is already sliced on the
            // board": where a thing is now is no goal place, and does not replace the place an
            // earlier clause asked for (it put the carrot on the board, a wrong goal of blind10).
            let clause = self.clause;
            let shape = |x: &str| fill(&emit, x, Some("\u{1}"));
            let asked = |a: &str, x: &str| {
                let (s, w): (Vec<String>, Vec<&str>) =
                    (shape(x).split_whitespace().map(str::to_string).collect(), a.split_whitespace().collect());
                s.len() == w.len() && s.iter().zip(&w).all(|(s, w)| s.contains('\u{1}') || s == w)
            };
            let now: Vec<usize> = xs
                .iter()
                .copied()
                .filter(|&x| self.placed.iter().any(|(a, c)| *c < clause && asked(a, &self.name(x))))
                .collect();
            if !now.is_empty() {
                let names: Vec<String> = now.iter().map(|&i| self.name(i)).collect();
                self.out.patterns.push(format!("where it is now, not the goal: {} `{text}` {yname}", names.join(", ")));
                xs.retain(|x| !now.contains(x));
                if xs.is_empty() {
                    self.adjectives(&left);
                    self.r.last = now;
                    return Ok(());
                }
            }
        }
        for &x in &xs {
            self.replace_earlier(&emit, &self.name(x));
        }
        let op = if stack.is_none() && !rel.chain { Op::Place(ri, *y) } else { Op::Other };
        self.ops.push((self.sentence, op));
        match stack {
            Some(StackOrder::WidestFirst) if xs.len() > 1 => {
                let mut tower = xs.clone();
                tower.sort_by(|a, b| self.r.width(*b).total_cmp(&self.r.width(*a)));
                // "from the bottom up, the peg should hold A, B, C": the list's order must be
                // the stacking order.
                if let Some(o) = order {
                    let mut listed = xs.clone();
                    if o == Order::TopToBottom {
                        listed.reverse();
                    }
                    if listed != tower {
                        return Err(err(
                            GoalErrorKind::Contradiction,
                            Some(col),
                            Some(text),
                            format!("the order of the disks listed at `{text}` is not widest at the bottom"),
                        ));
                    }
                }
                let mut below = yname.clone();
                for &x in &tower {
                    let atom = fill(&emit, &self.name(x), Some(&below));
                    self.placed.push((atom.clone(), self.clause));
                    self.push(atom);
                    below = self.name(x);
                }
                let names: Vec<String> = tower.iter().map(|&i| self.name(i)).collect();
                self.out.patterns.push(format!("stack `{text}` on {yname}, widest first: {}", names.join(", ")));
            }
            _ => {
                for &x in &xs {
                    let atom = fill(&emit, &self.name(x), Some(&yname));
                    self.placed.push((atom.clone(), self.clause));
                    self.push(atom);
                }
                let names: Vec<String> = xs.iter().map(|&i| self.name(i)).collect();
                self.out.patterns.push(format!("relation `{text}`: {} → {yname}", names.join(", ")));
            }
        }
        self.adjectives(&left);
        self.r.last = xs;
        Ok(())
    }

    /// "do the same with the tomato": the actions and plain placements of the sentence before
    /// (or of this one, before "the same"), done to these objects.
    pub(super) fn same(&mut self, els: &[El], here: bool, col: usize) -> Result<(), GoalError> {
        let from = if here { self.sentence } else { self.sentence.saturating_sub(1) };
        let ops: Vec<Op> = self.ops.iter().filter(|(s, _)| *s == from).map(|(_, o)| o.clone()).collect();
        let unclear = |m: String| err(GoalErrorKind::Incomplete, Some(col), Some("the same"), m);
        if ops.is_empty() || ops.contains(&Op::Other) || (!here && self.sentence == 0) {
            return Err(unclear("\"the same\" says no action or plain placement before it to repeat".into()));
        }
        let mut names = Vec::new();
        let mut objs = Vec::new();
        for el in els {
            if let El::Np(np) = el {
                let mut kinds: Vec<&str> = self.g.relations.iter().map(|r| r.x.as_str()).collect();
                kinds.extend(self.g.actions.iter().map(|a| a.class.as_str()));
                for o in self.r.resolve(np, &kinds.join("|"))? {
                    objs.extend(o);
                }
            }
        }
        if objs.is_empty() || els.iter().any(|e| matches!(e, El::Rel(..) | El::End(..) | El::Order(_))) {
            return Err(unclear("\"the same with\" needs only the objects it is done to".into()));
        }
        for op in &ops {
            for &x in &objs {
                let atom = match op {
                    Op::Action(a) if self.r.things[x].is(&self.g.actions[*a].class) => {
                        let atom = fill(&self.g.actions[*a].emit, &self.name(x), None);
                        self.out.evidence.asked.insert(atom.clone());
                        atom
                    }
                    Op::Place(ri, y) if self.r.things[x].is(&self.g.relations[*ri].x) => {
                        let atom = fill(&self.g.relations[*ri].emit, &self.name(x), Some(&self.name(*y)));
                        self.placed.push((atom.clone(), self.clause));
                        atom
                    }
                    _ => return Err(unclear(format!("\"the same\" cannot be done to {}", self.name(x)))),
                };
                self.push(atom);
            }
        }
        names.extend(objs.iter().map(|&i| self.name(i)));
        self.out.patterns.push(format!("the same as before, for {}", names.join(", ")));
        self.r.last = objs;
        Ok(())
    }

    pub(super) fn chain(&mut self, ri: usize, els: &[El]) -> Result<(), GoalError> {
        self.ops.push((self.sentence, Op::Other));
        let rel = self.g.relations[ri].clone();
        // Segments between conjunctions; each is Np (Rel Np)+.
        let mut all = Vec::new();
        let mut last_top: Option<usize> = None;
        for seg in els.split(|e| matches!(e, El::Conj | El::With)) {
            // "a stack with yellow on red, red on blue": the heading names no link.
            let heading = !seg.iter().any(|e| matches!(e, El::Rel(..)))
                && seg.iter().all(|e| !matches!(e, El::Np(n) if !n.is_group()));
            if heading && all.is_empty() {
                continue;
            }
            if seg.is_empty() {
                continue;
            }
            // "..., with yellow and red clear": a state of blocks, not a link.
            if let [El::Np(np)] = seg {
                if !np.post.is_empty() && !seg.iter().any(|e| matches!(e, El::Rel(..))) {
                    // "red goes on purple, with nothing above it": the block just put on top.
                    if let Some(&top) = last_top.as_ref() {
                        self.r.last = vec![top];
                    }
                    self.state(seg)?;
                    continue;
                }
            }
            // "a tower of blue over pink over red": the group named first is the chain itself;
            // so is a pronoun right before the chain's first object ("so it goes yellow on red").
            let lead = seg.iter().take_while(|e| matches!(e, El::Np(n) if n.is_group() && !n.pronoun)).count();
            let told_by_it = matches!(seg, [El::Np(it), El::Np(first), ..] if it.pronoun && !first.is_group());
            let lead = if lead == 0 && told_by_it { 1 } else { lead };
            let seg = if lead > 0 && seg[lead..].iter().any(|e| matches!(e, El::Np(_))) { &seg[lead..] } else { seg };
            let mut items: Vec<usize> = Vec::new();
            let mut reversed_at: Vec<bool> = Vec::new();
            let mut expect_np = true;
            let mut seg_words = Vec::new();
            for (at, el) in seg.iter().enumerate() {
                match el {
                    El::Np(np) => {
                        let mut parts = self.r.resolve(np, &format!("{}|{}", rel.x, rel.y))?;
                        // Only where the link puts the thing before it on this one ("on", not
                        // "under", which would move the stack).
                        let x_first = rel.emit.find("?x") < rel.emit.find("?y");
                        let last_place =
                            at + 1 == seg.len() && expect_np && reversed_at.last() == Some(&false) && x_first;
                        if let Some(top) = self.reversed_top(np, &parts).filter(|_| last_place) {
                            parts = vec![vec![top]];
                        }
                        for (k, objs) in parts.iter().enumerate() {
                            let [o] = objs.as_slice() else {
                                return Err(err(
                                    GoalErrorKind::Ambiguous,
                                    Some(np.col),
                                    Some(&np.text),
                                    format!("`{}` in a chain must be one object", np.text),
                                ));
                            };
                            if !expect_np && k == 0 {
                                self.r.warnings.push(format!(
                                    "no relation word before `{}` at column {}; read as `{}`",
                                    np.text,
                                    np.col,
                                    rel.words.first().map(String::as_str).unwrap_or("the chain's relation")
                                ));
                            }
                            if !expect_np || k > 0 {
                                reversed_at.push(false);
                            }
                            items.push(*o);
                        }
                        seg_words.push(np.text.clone());
                        expect_np = false;
                    }
                    El::Rel(rs, text, col) => {
                        if expect_np {
                            return Err(err(
                                GoalErrorKind::Incomplete,
                                Some(*col),
                                Some(text),
                                format!("`{text}` has no object before it"),
                            ));
                        }
                        // The segment's own relation word decides each link's direction.
                        let this = rs.iter().map(|&i| &self.g.relations[i]).find(|r| r.chain).ok_or_else(|| {
                            err(GoalErrorKind::Incomplete, Some(*col), Some(text), format!("`{text}` does not chain"))
                        })?;
                        reversed_at.push(this.emit.replace(' ', "") != rel.emit.replace(' ', ""));
                        expect_np = true;
                    }
                    _ => {}
                }
            }
            if items.len() < 2 || expect_np {
                return Err(err(
                    GoalErrorKind::Incomplete,
                    None,
                    Some(&seg_words.join(" ")),
                    format!("`{}` is not a chain of objects joined by relation words", seg_words.join(" ")),
                ));
            }
            for (k, pair) in items.windows(2).enumerate() {
                let (a, b) =
                    if reversed_at.get(k).copied().unwrap_or(false) { (pair[1], pair[0]) } else { (pair[0], pair[1]) };
                let atom = fill(&rel.emit, &self.name(a), Some(&self.name(b)));
                self.push(atom);
            }
            let names: Vec<String> = items.iter().map(|&i| self.name(i)).collect();
            self.out.patterns.push(format!("chain: {}", names.join(" / ")));
            last_top = items.first().copied().filter(|_| !reversed_at.first().copied().unwrap_or(false));
            all.extend(items);
        }
        self.r.last = all;
        Ok(())
    }

    /// A list's members: its phrases, less the ones that name the group ("the blocks", "a tower")
    /// when two or more others name its members.
    pub(super) fn members(els: &[El]) -> Vec<&Np> {
        let nps: Vec<&Np> = els.iter().filter_map(|e| if let El::Np(n) = e { Some(n) } else { None }).collect();
        if nps.iter().filter(|n| !n.is_group()).count() >= 2 {
            nps.into_iter().filter(|n| !n.is_group()).collect()
        } else {
            nps
        }
    }

    /// "from bottom to top: green, yellow, red" with no relation word: the first chain relation.
    pub(super) fn ordered(&mut self, els: &[El], order: Order) -> Result<(), GoalError> {
        self.ops.push((self.sentence, Op::Other));
        let stack = self.g.relations.iter().position(|r| r.stack.is_some() && !r.chain);
        let Some(ri) = self.g.relations.iter().position(|r| r.chain).or(stack) else {
            return Err(err(
                GoalErrorKind::Incomplete,
                None,
                None,
                "an order without relation words, and no chain relation in [goal]".into(),
            ));
        };
        let rel = self.g.relations[ri].clone();
        let mut items = Vec::new();
        let class = format!("{}|{}", rel.x, rel.y);
        let members = Self::members(els);
        if let Some(picked) = self.by_size_rule(&rel, &members, &class, order)? {
            items = picked;
        } else {
            for np in members {
                for objs in self.r.resolve(np, &class)? {
                    items.extend(objs);
                }
            }
        }
        if items.len() < 2 {
            return Err(err(GoalErrorKind::Incomplete, None, None, "an order needs at least two objects".into()));
        }
        if order == Order::BottomToTop {
            items.reverse();
        }
        if !rel.chain {
            let col = els.iter().find_map(|e| if let El::Np(n) = e { Some(n.col) } else { None }).unwrap_or(0);
            return self.stack_order(items, None, col);
        }
        for pair in items.windows(2) {
            let atom = fill(&rel.emit, &self.name(pair[0]), Some(&self.name(pair[1])));
            self.push(atom);
        }
        let names: Vec<String> = items.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("ordered list, top first: {}", names.join(" / ")));
        self.r.last = items;
        Ok(())
    }

    /// A tower told in order where things stack widest first and a colour names several of
    /// them ("bottom to top: orange, pink, blue, orange, pink"): each time a colour comes back
    /// it is the next narrower of its objects up the tower, which the size rule makes certain.
    /// Only where the list names each of that colour's objects once, and the whole list then
    /// narrows upward; else refused. `None`: no colour names several objects here.
    pub(super) fn by_size_rule(
        &mut self,
        rel: &super::RelationWords,
        members: &[&Np],
        class: &str,
        order: Order,
    ) -> Result<Option<Vec<usize>>, GoalError> {
        if rel.stack != Some(StackOrder::WidestFirst) || rel.chain {
            return Ok(None);
        }
        let plain = |n: &Np| {
            !n.pronoun
                && !n.both
                && !n.relative
                && !n.plural
                && !n.all
                && !n.collective
                && n.ordinal.is_none()
                && n.size.is_none()
                && n.number.is_none()
                && n.count.is_none()
                && !n.nouns.is_empty()
        };
        let cands: Vec<Vec<usize>> = members.iter().map(|n| self.r.candidates(&n.nouns, class)).collect();
        let repeated: Vec<usize> = (0..members.len()).filter(|&k| cands[k].len() > 1 && plain(members[k])).collect();
        if repeated.is_empty() {
            return Ok(None);
        }
        let unsure = |n: &Np, m: String| err(GoalErrorKind::Ambiguous, Some(n.col), Some(&n.text), m);
        // Bottom first.
        let mut up: Vec<usize> = (0..members.len()).collect();
        if order == Order::TopToBottom {
            up.reverse();
        }
        let mut picked: Vec<Option<usize>> = vec![None; members.len()];
        for &k in &repeated {
            if picked[k].is_some() {
                continue;
            }
            let same: Vec<usize> =
                up.iter().copied().filter(|&j| repeated.contains(&j) && cands[j] == cands[k]).collect();
            if same.len() != cands[k].len() {
                let n = members[k];
                return Err(unsure(
                    n,
                    format!(
                        "`{}` could be any of {} objects, and the list names it {} times",
                        n.text,
                        cands[k].len(),
                        same.len()
                    ),
                ));
            }
            let mut widest = cands[k].clone();
            widest.sort_by(|a, b| self.r.width(*b).total_cmp(&self.r.width(*a)));
            for (j, o) in same.into_iter().zip(widest) {
                picked[j] = Some(o);
            }
        }
        let mut bottom_up = Vec::new();
        for &k in &up {
            let o = match picked[k] {
                Some(o) => o,
                None => match self.r.resolve(members[k], class)?.concat()[..] {
                    [o] => o,
                    _ => {
                        return Err(unsure(members[k], format!("`{}` in a tower must be one object", members[k].text)))
                    }
                },
            };
            if bottom_up.contains(&o) {
                return Err(unsure(
                    members[k],
                    format!("`{}` names {} twice in one tower", members[k].text, self.name(o)),
                ));
            }
            bottom_up.push(o);
        }
        // Each one narrower than the one below it, told apart by more than a little.
        for w in bottom_up.windows(2) {
            let (lo, hi) = (self.r.width(w[0]), self.r.width(w[1]));
            let narrower = hi < 0.98 * lo;
            if !narrower {
                let k = up[bottom_up.iter().position(|&o| o == w[1]).expect("in the list")];
                return Err(unsure(
                    members[k],
                    format!(
                        "the colours named more than once are told apart by the size rule, and {} is not narrower than {}",
                        self.name(w[1]),
                        self.name(w[0])
                    ),
                ));
            }
        }
        for &o in &bottom_up {
            self.r.mentioned.retain(|&m| m != o);
            self.r.mentioned.push(o);
        }
        // In the list's own order, as the callers read it.
        if order == Order::TopToBottom {
            bottom_up.reverse();
        }
        Ok(Some(bottom_up))
    }

    /// A list of things that stack by size, top first: with a place ("on the last peg"), stacked
    /// there; without one, a check on the goal's stacks, run at the end.
    pub(super) fn stack_order(
        &mut self,
        items: Vec<usize>,
        place: Option<Vec<El>>,
        col: usize,
    ) -> Result<(), GoalError> {
        if items.len() < 2 {
            return Err(err(GoalErrorKind::Incomplete, Some(col), None, "an order needs at least two objects".into()));
        }
        if let Some(place) = place {
            let mut els: Vec<El> = Vec::new();
            for &i in items.iter().rev() {
                if !els.is_empty() {
                    els.push(El::Conj);
                }
                let name = self.r.things[i].name.clone();
                els.push(El::Np(Np { col, text: name.clone(), nouns: vec![name], det: true, ..Np::default() }));
            }
            let reverse = !matches!(place.first(), Some(El::Rel(..)));
            let mut all = Vec::new();
            if reverse {
                all.extend(place.iter().cloned());
                all.extend(els);
            } else {
                all.extend(els);
                all.extend(place.iter().cloned());
            }
            self.relation(&all, Some(Order::BottomToTop))?;
        }
        self.checks.push((items.clone(), col));
        let names: Vec<String> = items.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("stacking order, top first: {}", names.join(" / ")));
        self.r.last = items;
        Ok(())
    }

    /// The orders told without relation words, and "the same order as now", against the goal's
    /// stacks: each told pair must be a goal atom, and each stacked pair must be stacked so now.
    pub(super) fn check_orders(&self) -> Result<(), GoalError> {
        let Some(rel) = self.g.relations.iter().find(|r| r.stack.is_some() && !r.chain) else { return Ok(()) };
        for (items, col) in &self.checks {
            for pair in items.windows(2) {
                let atom = fill(&rel.emit, &self.name(pair[0]), Some(&self.name(pair[1])));
                if !self.out.atoms.contains(&atom) {
                    return Err(err(
                        GoalErrorKind::Incomplete,
                        Some(*col),
                        None,
                        format!(
                            "the order told puts {} on {}, and no part of the instruction says where that stack goes",
                            self.name(pair[0]),
                            self.name(pair[1])
                        ),
                    ));
                }
            }
        }
        if let Some(col) = self.same_order {
            let stacked = self.stacked_pairs(&rel.emit);
            let unsure = |m: String| err(GoalErrorKind::Ambiguous, Some(col), Some("same order"), m);
            if stacked.is_empty() {
                return Err(unsure("\"the same order\" names no stack the goal builds".into()));
            }
            for (x, y) in stacked {
                let (Some(a), Some(b)) = (self.r.things[x].rect(), self.r.things[y].rect()) else {
                    return Err(unsure("\"the same order\": the scene does not show where the disks are".into()));
                };
                // Now on one stack, x just above y.
                let one_stack = (a.cx() - b.cx()).abs() < 0.5 * a.width().min(b.width());
                if !one_stack || a.cy() >= b.cy() {
                    return Err(unsure(format!(
                        "\"the same order\": {} is not on {}'s stack above it now",
                        self.name(x),
                        self.name(y)
                    )));
                }
            }
        }
        Ok(())
    }

    /// The goal's pairs (x on y) by `emit` where both are things that stack (not their base).
    fn stacked_pairs(&self, emit: &str) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for x in 0..self.r.things.len() {
            for y in 0..self.r.things.len() {
                if x != y
                    && self.r.things[y].is(self
                        .g
                        .relations
                        .iter()
                        .find(|r| r.stack.is_some())
                        .map_or("", |r| r.x.as_str()))
                    && self.out.atoms.contains(&fill(emit, &self.name(x), Some(&self.name(y))))
                {
                    out.push((x, y));
                }
            }
        }
        out
    }

    /// `[goal.stack_top]`: the top of each stack the goal describes, over all its clauses (a
    /// block that one clause tops and another puts something on is no top).
    pub(super) fn stack_tops(&mut self, rule: &StackTop) -> Result<(), GoalError> {
        let bad = |m: String| err(GoalErrorKind::BadRule, None, Some(&rule.stacked), m);
        let shape: Vec<String> = rule
            .stacked
            .trim()
            .strip_prefix('(')
            .and_then(|t| t.strip_suffix(')'))
            .map(|t| t.split_whitespace().map(str::to_ascii_lowercase).collect())
            .unwrap_or_default();
        let at = |v: &str| shape.iter().position(|w| w == v).filter(|&i| i > 0);
        let (Some(xi), Some(yi)) = (at("?x"), at("?y")) else {
            return Err(bad(format!(
                "knowledge [goal.stack_top] `stacked = \"{}\"` is not `(predicate ... ?x ... ?y ...)`",
                rule.stacked
            )));
        };
        if rule.emit.contains("?y") || !rule.emit.contains("?x") {
            return Err(bad(format!("knowledge [goal.stack_top] `emit = \"{}\"` must name ?x and not ?y", rule.emit)));
        }
        let mut uppers: Vec<String> = Vec::new();
        let mut lowers: Vec<String> = Vec::new();
        for atom in &self.out.atoms {
            let words: Vec<&str> = atom.trim_matches(|c| c == '(' || c == ')').split_whitespace().collect();
            let fits = words.len() == shape.len()
                && shape.iter().zip(&words).all(|(s, w)| s.starts_with('?') || s.as_str() == *w);
            if fits {
                uppers.push(words[xi].to_string());
                lowers.push(words[yi].to_string());
            }
        }
        let mut tops: Vec<String> = Vec::new();
        for x in uppers {
            if !lowers.contains(&x) && !tops.contains(&x) {
                tops.push(x);
            }
        }
        if tops.is_empty() {
            return Ok(());
        }
        for t in &tops {
            self.push(fill(&rule.emit, t, None));
        }
        self.out.patterns.push(format!("stack tops `{}`: {}", rule.emit, tops.join(", ")));
        Ok(())
    }
}
