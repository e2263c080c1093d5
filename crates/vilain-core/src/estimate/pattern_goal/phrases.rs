//! Noun phrases and clause elements from tokens, and their resolution to the scene's objects
//! (ordinals, numbers, plurals, pronouns, run-together names).

use super::words::{End, Kind, Order, Ordinal, Size, Tok};
use super::{GoalError, GoalErrorKind};
use crate::estimate::vocabulary::Thing;
use std::collections::BTreeSet;

#[derive(Clone, Debug, Default)]
pub(super) struct Np {
    pub(super) col: usize,
    pub(super) text: String,
    pub(super) all: bool,
    /// Has its own determiner (so an earlier adjective does not reach it).
    pub(super) det: bool,
    pub(super) adjectives: Vec<(usize, String, bool)>,
    /// Said of it after it ("the carrot, once sliced", "the tomato is already cut"): a state
    /// the goal asks for, or one that holds already.
    pub(super) post: Vec<(usize, String, bool)>,
    pub(super) ordinal: Option<Ordinal>,
    /// "the larger pink disk": which of the objects the other words name, by width.
    pub(super) size: Option<Size>,
    pub(super) number: Option<usize>,
    /// "all three": how many objects the phrase names.
    pub(super) count: Option<usize>,
    pub(super) nouns: Vec<String>,
    pub(super) plural: bool,
    pub(super) collective: bool,
    pub(super) pronoun: bool,
    /// "both" alone: the two objects named last.
    pub(super) both: bool,
    /// "which" after a comma: the object named last.
    pub(super) relative: bool,
    /// After "both" as in "both the carrot and the cucumber": the list it begins is one.
    pub(super) both_list: bool,
    /// "the slices": what an action made, with no noun of its own (the action's index).
    pub(super) result: Option<usize>,
    /// "the slices of each", "of both", "of them", "of all three": of every object the action
    /// was just asked of, not only the last clause's.
    pub(super) each_of: bool,
}

impl Np {
    /// Only adjectives: said of the phrase before it.
    fn is_predicate(&self) -> bool {
        self.nouns.is_empty()
            && !self.pronoun
            && !self.collective
            && self.ordinal.is_none()
            && self.number.is_none()
            && !self.adjectives.is_empty()
    }

    /// Names a group rather than objects: "the blocks", "a tower", "them" (a list's heading).
    pub(super) fn is_group(&self) -> bool {
        self.collective || self.pronoun || self.plural || (self.all && self.nouns.is_empty())
    }
}

#[derive(Clone, Debug)]
pub(super) enum El {
    Np(Np),
    Rel(Vec<usize>, String, usize),
    Conj,
    Order(Order),
    /// "with the tomato" after a place: more objects for it.
    With,
    End(End, usize),
}

pub(super) fn err(kind: GoalErrorKind, at: Option<usize>, symbol: Option<&str>, message: String) -> GoalError {
    GoalError { kind, at, symbol: symbol.map(str::to_string), message }
}

/// Verbs of wanting, whose object may be a small clause: "I need the carrot and the tomato sliced".
const WANT: &[&str] = &["want", "wants", "need", "needs", "like"];

/// Modals and forms of "be" after a subject.
const COPULA: &[&str] = &["should", "must", "will", "shall", "would", "can", "is", "are", "be", "need", "needs"];

/// After "both": one singular name, "and", and one more, each alone ("yellow and red").
fn both_bare_list(after: &[Tok]) -> bool {
    let bare = |t: Option<&Tok>| matches!(t.map(|t| &t.kind), Some(Kind::Noun { plural: false, .. }));
    bare(after.first()) && after.get(1).is_some_and(|t| t.text == "and") && bare(after.get(2))
}

/// Groups a clause's tokens into noun phrases, relations and conjunctions.
pub(super) fn elements(toks: &[Tok]) -> Result<Vec<El>, GoalError> {
    let mut out = Vec::new();
    let mut np: Option<Np> = None;
    let mut already = false;
    // Inside "from ...": the phrase is read (unknown words still fail) and then dropped.
    let mut source = false;
    // "from the first peg to the last one": a phrase with an ordinal and no noun takes the
    // noun of the last phrase that had both.
    let mut ordinal_nouns: Vec<String> = Vec::new();
    // Where the object of a verb of wanting begins ("I want | the carrot and the tomato sliced"):
    // the index in `out` its first phrase takes.
    let mut wanted: Option<usize> = None;
    let flush = |np: &mut Option<Np>,
                 out: &mut Vec<El>,
                 source: &mut bool,
                 ordinal_nouns: &mut Vec<String>,
                 wanted: Option<usize>|
     -> Result<(), GoalError> {
        let Some(mut n) = np.take() else { return Ok(()) };
        if n.ordinal.is_some() || n.number.is_some() {
            if n.nouns.is_empty() && !n.pronoun && !n.collective {
                n.nouns = ordinal_nouns.clone();
            } else if !n.nouns.is_empty() {
                *ordinal_nouns = n.nouns.clone();
            }
        }
        if std::mem::take(source) {
            return Ok(());
        }
        if n.is_predicate() {
            if let Some(list) = said_of(out) {
                // "the carrot and tomato chopped": said of a list whose later members share the
                // first one's determiner, it is said of them all; "the carrot and the tomato
                // chopped" may mean the tomato alone, so it is not guessed.
                // "both the carrot and the cucumber ... sliced": "both" makes the list one.
                let both = matches!(&out[list[0]], El::Np(m) if m.both_list);
                // "..., both cut": the predicate says it of the two.
                // "..., all sliced", "..., each cut into slices": a quantifier says it of them all.
                let quantified = n.all && n.det && n.nouns.is_empty() && !n.both;
                // "I want the carrot and the tomato sliced": the list and the predicate are the
                // object of the wanting (a small clause), so the predicate is said of the whole
                // list, as "I want them sliced" is.
                let small_clause = wanted == Some(list[0]);
                // "the sliced carrot and the tomato, sliced as well": where the members before
                // the last already have the state, both readings are one.
                let last = list.len() - 1;
                let coincide = list[..last].iter().all(|&k| {
                    matches!(&out[k], El::Np(m) if n.adjectives.iter().all(|a| m.adjectives.iter().any(|b| b.0 == a.0 && !b.2)))
                });
                let shared = both
                    || quantified
                    || coincide
                    || small_clause
                    || (n.both && list.len() == 2)
                    || list[1..].iter().all(|&k| matches!(&out[k], El::Np(m) if !m.det && m.adjectives.is_empty()));
                if list.len() > 1 && !shared {
                    return Err(err(
                        GoalErrorKind::Ambiguous,
                        Some(n.col),
                        Some(&n.text),
                        format!("`{}` may be said of the last object of the list before it or of them all", n.text),
                    ));
                }
                for k in list {
                    if let El::Np(b) = &mut out[k] {
                        b.post.extend(n.adjectives.iter().cloned());
                    }
                }
                return Ok(());
            }
        }
        out.push(El::Np(n));
        Ok(())
    };
    let mut prev: Option<&str> = None;
    for (ti, t) in toks.iter().enumerate() {
        fn starts(np: &mut Option<Np>, col: usize) -> &mut Np {
            np.get_or_insert_with(|| Np { col, ..Np::default() })
        }
        match &t.kind {
            Kind::Det { all } if *all && np.as_ref().is_some_and(|n| n.pronoun && n.nouns.is_empty()) => {
                // "them all", "them both": a quantifier floated after its pronoun is the pronoun's.
                if let Some(n) = np.as_mut() {
                    n.both |= t.text == "both";
                    n.each_of |= n.result.is_some() && prev == Some("of");
                }
            }
            // "both yellow and red clear": "both" before a list of bare singular names begins
            // the list, as "both the yellow and the red" does.
            Kind::Det { .. } if t.text == "both" && np.is_none() && both_bare_list(&toks[ti + 1..]) => {
                starts(&mut np, t.col).both_list = true;
            }
            Kind::Det { all } => {
                // A determiner after a noun begins the next phrase ("the red the blue" is two).
                if np.as_ref().is_some_and(|n| !n.nouns.is_empty() || n.pronoun) {
                    flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                }
                let n = starts(&mut np, t.col);
                n.all |= *all;
                n.det = true;
                n.both |= t.text == "both";
            }
            Kind::Already => already = true,
            Kind::Adjective(a) => {
                // After a noun or a pronoun it is said of it: "the tomato sliced", "it clear".
                if np.as_ref().is_some_and(|n| !n.nouns.is_empty() || n.pronoun) {
                    flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                }
                starts(&mut np, t.col).adjectives.push((*a, t.text.clone(), already));
                already = false;
            }
            Kind::Ordinal(o) => starts(&mut np, t.col).ordinal = Some(*o),
            Kind::Size(s) => starts(&mut np, t.col).size = Some(*s),
            Kind::Number(k) => starts(&mut np, t.col).number = Some(*k),
            Kind::Count(k) => starts(&mut np, t.col).count = Some(*k),
            Kind::Noun { word, plural } => {
                // "the stack orange, yellow, ...": a collective noun ends its phrase; so does a
                // pronoun ("they go red, blue, ...").
                if np.as_ref().is_some_and(|n| (n.collective || n.pronoun) && n.nouns.is_empty()) {
                    flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                }
                let n = starts(&mut np, t.col);
                n.nouns.push(word.clone());
                n.plural |= *plural;
            }
            Kind::Collective => {
                let n = starts(&mut np, t.col);
                n.collective = true;
                // "everything": all of them.
                n.all |= t.text == "everything";
            }
            Kind::Pronoun => {
                // "the bowl should have both in it": a pronoun after a noun is a phrase of its own.
                if np.as_ref().is_some_and(|n| !n.nouns.is_empty()) {
                    flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                }
                let n = starts(&mut np, t.col);
                n.each_of |= n.result.is_some() && prev == Some("of");
                n.pronoun = true;
                n.both |= t.text == "both";
                n.relative |= t.text == "which";
            }
            Kind::Result(a) => {
                // "the tomato slices" is the sliced tomato; "the slices", what was just sliced.
                let n = starts(&mut np, t.col);
                n.pronoun |= n.nouns.is_empty();
                if n.nouns.is_empty() {
                    n.result = Some(*a);
                }
                n.adjectives.push((*a, t.text.clone(), std::mem::take(&mut already)));
            }
            Kind::With => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                out.push(El::With);
            }
            Kind::End(e) => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                out.push(El::End(*e, t.col));
            }
            Kind::Relation(r) => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                out.push(El::Rel(r.clone(), t.text.clone(), t.col));
            }
            Kind::Conj | Kind::Punct(',') => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                if !matches!(out.last(), Some(El::Conj) | None) {
                    out.push(El::Conj);
                }
            }
            Kind::Order(o) => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                out.push(El::Order(*o));
            }
            Kind::From => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
                source = true;
            }
            // Before its list; a "both" floated after a phrase ("the tomato both") says nothing more.
            Kind::Filler if t.text == "both" && np.is_none() => {
                starts(&mut np, t.col).both_list = true;
            }
            // A verb ends the phrase before it: "they go red, blue, ...".
            Kind::Place | Kind::Action(_) if np.as_ref().is_some_and(|n| !n.nouns.is_empty() || n.pronoun) => {
                flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?
            }
            Kind::Place | Kind::Action(_) => {}
            Kind::Filler if WANT.contains(&t.text.as_str()) && np.is_none() => wanted = Some(out.len()),
            // "the carrot and the cucumber should end up sliced": a verb after the list makes
            // it the subject, and a state after the verb is said of the whole subject, as of
            // a small clause; so after a list set off by commas ("both vegetables, the carrot
            // and the cucumber, should ..."). The phrase is left open ("should both be").
            Kind::Filler
                if COPULA.contains(&t.text.as_str())
                    && (np.as_ref().is_some_and(|n| !n.nouns.is_empty()) || (np.is_none() && prev == Some(","))) =>
            {
                // Only a subject that begins its clause: no relation before it ("put the tomato
                // in the bowl, and the carrot should be sliced" keeps the bowl out).
                let open = np.is_some();
                let joined = matches!(out.last(), Some(El::Conj)) || !open;
                let first = |k: usize| !out[..k].iter().any(|e| matches!(e, El::Rel(..)));
                wanted = match said_of(&out) {
                    Some(list) if joined && first(list[0]) => Some(list[0]),
                    Some(_) if joined => wanted,
                    _ if open && first(out.len()) => Some(out.len()),
                    _ => wanted,
                };
            }
            Kind::Filler | Kind::Then | Kind::Punct(_) | Kind::Constraint | Kind::Same => {}
            Kind::Unknown => {
                return Err(err(
                    GoalErrorKind::UnknownWord,
                    Some(t.col),
                    Some(&t.text),
                    format!("the word `{}` names nothing in the scene and is not one of the grammar's words", t.text),
                ))
            }
        }
        if let Some(n) = np.as_mut() {
            if !n.text.is_empty() {
                n.text.push(' ');
            }
            n.text.push_str(&t.text);
        }
        prev = Some(t.text.as_str());
    }
    flush(&mut np, &mut out, &mut source, &mut ordinal_nouns, wanted)?;
    while matches!(out.last(), Some(El::Conj)) {
        out.pop();
    }
    Ok(out)
}

/// The phrases a predicate after them is said of: the list `Np (Conj Np)*` that ends the
/// elements (a trailing comma aside), as indices into `out`.
fn said_of(out: &[El]) -> Option<Vec<usize>> {
    let mut end = out.len();
    while end > 0 && matches!(out[end - 1], El::Conj) {
        end -= 1;
    }
    let last = end.checked_sub(1).filter(|&k| matches!(out[k], El::Np(_)))?;
    let mut list = vec![last];
    let mut k = last;
    while k >= 2 && matches!(out[k - 1], El::Conj) && matches!(out[k - 2], El::Np(_)) {
        k -= 2;
        list.insert(0, k);
    }
    Some(list)
}

pub(super) struct Resolver<'a> {
    pub(super) things: &'a [Thing],
    pub(super) bags: &'a [BTreeSet<String>],
    /// The objects of the last clause, for "it" and "them".
    pub(super) last: Vec<usize>,
    /// Every object named so far, the latest last, for "both".
    pub(super) mentioned: Vec<usize>,
    /// Each action asked so far: (clause, action, object), for "the slices of each".
    pub(super) acted: Vec<(usize, usize, usize)>,
    pub(super) warnings: Vec<String>,
}

impl Resolver<'_> {
    pub(super) fn width(&self, i: usize) -> f64 {
        self.things[i].rect().map_or(0.0, |r| r.width())
    }

    pub(super) fn cx(&self, i: usize) -> f64 {
        self.things[i].rect().map_or(f64::INFINITY, |r| r.cx())
    }

    pub(super) fn candidates(&self, nouns: &[String], class: &str) -> Vec<usize> {
        (0..self.things.len())
            .filter(|&i| self.things[i].is(class) && nouns.iter().all(|w| self.bags[i].contains(w)))
            .collect()
    }

    /// The objects a phrase names, among those of `class`. Several phrases come back when the
    /// words are two objects run together ("blue purple", a missing "over").
    pub(super) fn resolve(&mut self, np: &Np, class: &str) -> Result<Vec<Vec<usize>>, GoalError> {
        let e = |kind, m: String| err(kind, Some(np.col), Some(&np.text), m);
        if let Some(a) = np.result.filter(|_| np.pronoun && np.nouns.is_empty()) {
            if let Some(objs) = self.results(np, a, class)? {
                return Ok(vec![objs]);
            }
        }
        if np.pronoun && np.both && self.last.len() != 2 {
            // "the cucumber is already sliced; slice the carrot and put both in the bowl".
            let mut two: Vec<usize> = self.last.clone();
            for &i in self.mentioned.iter().rev() {
                if two.len() < 2 && !two.contains(&i) && self.things[i].is(class) {
                    two.insert(0, i);
                }
            }
            if two.len() != 2 {
                return Err(e(GoalErrorKind::Ambiguous, format!("`{}` does not name two objects before it", np.text)));
            }
            return Ok(vec![two]);
        }
        if np.relative {
            let Some(&i) = self.mentioned.iter().rev().find(|&&i| self.things[i].is(class)) else {
                return Err(e(GoalErrorKind::Incomplete, format!("`{}` refers to nothing before it", np.text)));
            };
            return Ok(vec![vec![i]]);
        }
        // "slice the carrot, then the tomato; move the two of them into the bowl": a count before
        // a pronoun counts the objects it means, as "the two" does (read as the tomato alone, a
        // wrong goal of blind10).
        let counted = np.pronoun && np.nouns.is_empty() && np.result.is_none() && np.count.is_some();
        if np.pronoun && !counted {
            if self.last.is_empty() {
                return Err(e(GoalErrorKind::Incomplete, format!("`{}` refers to nothing before it", np.text)));
            }
            // "put the carrot in the bowl with the knife after slicing it": what was just named
            // holds an object the action cannot take (a knife is never sliced), so which of them
            // the pronoun means is not guessed.
            // "slice the cucumber, slice the carrot, then put them in the bowl": a plural
            // pronoun after one object named last may mean more than it (it was read as the
            // carrot alone, a wrong goal found by probe). It is that object's pieces ("cut the
            // tomato into slices and put them in the bowl") only where no other object of its
            // class was named before; else which it means is not guessed.
            // "all of them", "each of them": the pronoun need not come first.
            let plural = np.text.split(' ').any(|w| matches!(w, "them" | "they" | "those" | "these"));
            if let ([x], true) = (self.last.as_slice(), plural) {
                let other = self.mentioned.iter().find(|&&i| i != *x && self.things[i].is(class));
                if let Some(&o) = other {
                    return Err(e(
                        GoalErrorKind::Ambiguous,
                        format!(
                            "`{}` may mean `{}` alone or with `{}` named before it: name them",
                            np.text, self.things[*x].name, self.things[o].name
                        ),
                    ));
                }
            }
            if let Some(&i) = self.last.iter().find(|&&i| !self.things[i].is(class)) {
                return Err(e(
                    GoalErrorKind::Ambiguous,
                    format!(
                        "`{}` may mean `{}`, which is no {class}: name what it means",
                        np.text, self.things[i].name
                    ),
                ));
            }
            return Ok(vec![self.last.clone()]);
        }
        if let Some(k) = np.count.filter(|_| np.nouns.is_empty() && !np.collective) {
            // "slice the carrot, the tomato and the cucumber and put all three in the bowl": a
            // count without a noun names the objects just named, never every object of the class.
            let of = |v: &[usize]| -> Vec<usize> { v.iter().copied().filter(|&i| self.things[i].is(class)).collect() };
            let last = of(&self.last);
            let mentioned = of(&self.mentioned);
            let pick = if last.len() == k {
                last
            } else if mentioned.len() == k {
                mentioned
            } else {
                return Err(e(
                    GoalErrorKind::Ambiguous,
                    format!("`{}` does not say which {k} objects: none or more than {k} were named before it", np.text),
                ));
            };
            return Ok(vec![pick]);
        }
        if np.is_predicate() && (!np.det || np.all) && !self.last.is_empty() {
            // "Tomato: sliced, in the bowl", "tomato and carrot: both sliced": said of what was
            // just named.
            if np.both && self.last.len() != 2 {
                return Err(e(GoalErrorKind::Ambiguous, format!("`{}` does not name two objects before it", np.text)));
            }
            return Ok(vec![self.last.clone()]);
        }
        if np.nouns.is_empty() && !np.collective && !np.all {
            return Err(e(GoalErrorKind::Incomplete, format!("`{}` names no object", np.text)));
        }
        if np.nouns.is_empty() && np.ordinal.is_some() && class.contains('|') {
            // "the third tower" in hanoi: third of the disks and pegs together is no place.
            return Err(e(GoalErrorKind::Ambiguous, format!("`{}` does not say of which kind", np.text)));
        }
        let c = self.named(np, class)?;
        for objs in &c {
            for &i in objs {
                self.mentioned.retain(|&m| m != i);
                self.mentioned.push(i);
            }
        }
        Ok(c)
    }

    /// "the slices of each": every object of `class` the action was asked of in the run of
    /// clauses that asked it last. "the slices" alone after several objects were cut one clause
    /// each may be the last one's or all of theirs, and is not guessed. `None`: read "the
    /// slices" as a pronoun.
    fn results(&self, np: &Np, a: usize, class: &str) -> Result<Option<Vec<usize>>, GoalError> {
        let e = |kind, m: String| err(kind, Some(np.col), Some(&np.text), m);
        let of_class = |i: &usize| self.things[*i].is(class);
        let mut clauses: Vec<usize> = self.acted.iter().filter(|(_, x, _)| *x == a).map(|(c, ..)| *c).collect();
        clauses.dedup();
        let mut run: Vec<usize> = Vec::new();
        if let Some(&top) = clauses.last() {
            let mut c = top;
            while clauses.contains(&c) {
                for &(k, x, i) in &self.acted {
                    if k == c && x == a && of_class(&i) && !run.contains(&i) {
                        run.push(i);
                    }
                }
                let Some(before) = c.checked_sub(1) else { break };
                c = before;
            }
        }
        run.sort_by_key(|i| self.acted.iter().position(|(_, _, j)| j == i));
        let last: Vec<usize> = self.last.iter().copied().filter(of_class).collect();
        // "every slice", "all the slices": of each object the action was asked of.
        if np.all && !np.each_of && !np.both && !run.is_empty() && last.iter().all(|i| run.contains(i)) {
            return Ok(Some(run));
        }
        if np.each_of {
            let want = if np.both { Some(2) } else { np.count };
            let fits = run.len() >= 2 && want.is_none_or(|k| run.len() == k) && last.iter().all(|i| run.contains(i));
            if !fits {
                return Err(e(
                    GoalErrorKind::Ambiguous,
                    format!(
                        "`{}` does not say which objects: the action before it was asked of {}",
                        np.text,
                        run.len()
                    ),
                ));
            }
            return Ok(Some(run));
        }
        let all: BTreeSet<usize> =
            self.acted.iter().filter(|(_, x, i)| *x == a && of_class(i)).map(|(.., i)| *i).collect();
        let said: BTreeSet<usize> = last.iter().copied().collect();
        if !all.is_empty() && !said.is_empty() && all != said && !np.both && np.count.is_none() {
            return Err(e(
                GoalErrorKind::Ambiguous,
                format!(
                    "`{}` may be what the last clause made or what all of them made: say \"the slices of each\" or name them",
                    np.text
                ),
            ));
        }
        Ok(None)
    }

    fn named(&mut self, np: &Np, class: &str) -> Result<Vec<Vec<usize>>, GoalError> {
        let e = |kind, m: String| err(kind, Some(np.col), Some(&np.text), m);
        let mut c = self.candidates(&np.nouns, class);
        if c.is_empty() && np.nouns.len() > 1 {
            let parts: Vec<Vec<usize>> =
                np.nouns.iter().map(|w| self.candidates(std::slice::from_ref(w), class)).collect();
            if parts.iter().all(|p| p.len() == 1) {
                let names: Vec<&str> = parts.iter().map(|p| self.things[p[0]].name.as_str()).collect();
                self.warnings.push(format!(
                    "`{}` at column {} names {} objects with nothing between them; read as a list: {}",
                    np.text,
                    np.col,
                    parts.len(),
                    names.join(", ")
                ));
                return Ok(parts);
            }
        }
        if c.is_empty() {
            return Err(e(GoalErrorKind::NoObject, format!("`{}` names no {class} in the scene", np.text)));
        }
        if let Some(k) = np.number {
            let named: Vec<usize> =
                c.iter().copied().filter(|&i| self.things[i].name.ends_with(&k.to_string())).collect();
            c = if named.len() == 1 {
                named
            } else {
                c.sort_by(|a, b| self.cx(*a).total_cmp(&self.cx(*b)));
                // Counted from the left only where they stand apart ("peg 2"), not in one stack.
                let apart = c.windows(2).all(|w| {
                    let narrow = self.width(w[0]).min(self.width(w[1]));
                    (self.cx(w[1]) - self.cx(w[0])).abs() > 0.5 * narrow
                });
                if !apart {
                    return Err(e(
                        GoalErrorKind::Ambiguous,
                        format!("`{}`: which is number {k} is not clear here", np.text),
                    ));
                }
                c.get(k - 1).map(|&i| vec![i]).unwrap_or_default()
            };
            if c.is_empty() {
                return Err(e(GoalErrorKind::NoObject, format!("there is no number {k} among `{}`", np.text)));
            }
        }
        if let Some(o) = np.ordinal {
            let by_x = |r: &Self, mut v: Vec<usize>| {
                v.sort_by(|a, b| r.cx(*a).total_cmp(&r.cx(*b)));
                v
            };
            let pick = match o {
                Ordinal::Nth(k) => by_x(self, c.clone()).get(k - 1).copied(),
                Ordinal::FromRight(k) => by_x(self, c.clone()).iter().rev().nth(k - 1).copied(),
                Ordinal::Last => by_x(self, c.clone()).last().copied(),
                Ordinal::Middle if c.len() % 2 == 1 => Some(by_x(self, c.clone())[c.len() / 2]),
                Ordinal::Middle => None,
                Ordinal::Widest => c.iter().copied().max_by(|a, b| self.width(*a).total_cmp(&self.width(*b))),
                Ordinal::Narrowest => c.iter().copied().min_by(|a, b| self.width(*a).total_cmp(&self.width(*b))),
            };
            c = match pick {
                Some(i) => vec![i],
                None => {
                    return Err(e(
                        GoalErrorKind::Ambiguous,
                        format!("`{}` does not pick one of {} objects", np.text, c.len()),
                    ))
                }
            };
        }
        if let Some(s) = np.size {
            // "the larger pink disk": of two, by width; "medium" of three. Among more it does
            // not say which.
            let mut by_w = c.clone();
            by_w.sort_by(|a, b| self.width(*a).total_cmp(&self.width(*b)));
            let pick = match (s, by_w.len()) {
                (_, 1) => Some(by_w[0]),
                (Size::Big, 2) => Some(by_w[1]),
                (Size::Small, 2) => Some(by_w[0]),
                (Size::Medium, 3) => Some(by_w[1]),
                _ => None,
            };
            // Two of nearly one width are not told apart by a size.
            let close = by_w.windows(2).any(|w| (self.width(w[1]) - self.width(w[0])) < 0.02 * self.width(w[1]));
            c = match pick {
                Some(i) if !close => vec![i],
                _ => {
                    return Err(e(
                        GoalErrorKind::Ambiguous,
                        format!("`{}` does not pick one of {} objects by its size", np.text, c.len()),
                    ))
                }
            };
        }
        // "all three vegetables" in a scene with two is not this scene's task.
        if let Some(k) = np.count.filter(|&k| !np.nouns.is_empty() && c.len() != k) {
            return Err(e(GoalErrorKind::NoObject, format!("`{}` names {} objects here, not {k}", np.text, c.len())));
        }
        // "everything", "all of the objects": a phrase naming no kind, over a place's several
        // kinds (vegetable|tool), is not guessed (the knife is rarely meant).
        let kinds: Vec<&str> = class.split('|').map(str::trim).collect();
        if kinds.len() > 1 && c.len() > 1 {
            let one_kind = kinds.iter().any(|k| c.iter().all(|&i| self.things[i].is(k)));
            if !one_kind {
                return Err(e(
                    GoalErrorKind::Ambiguous,
                    format!("`{}` names objects of several kinds ({}): say which", np.text, kinds.join(", ")),
                ));
            }
        }
        if np.both && c.len() != 2 {
            return Err(e(GoalErrorKind::Ambiguous, format!("`{}` names {} objects, not two", np.text, c.len())));
        }
        if c.len() > 1 && !(np.plural || np.all || np.collective || np.count.is_some()) {
            // "Move the tower to peg 3: orange on the peg, ...": "the" and the kind's name alone
            // is the one of that kind named last; with none named, it is not guessed.
            let the_kind = np.text.split_whitespace().next() == Some("the")
                && np.ordinal.is_none()
                && np.number.is_none()
                && np.size.is_none()
                && np.adjectives.is_empty()
                && !np.nouns.is_empty()
                && np.nouns.iter().all(|w| c.iter().all(|&i| self.things[i].is(w)));
            if let Some(&i) = self.mentioned.iter().rev().find(|i| c.contains(i)).filter(|_| the_kind) {
                return Ok(vec![vec![i]]);
            }
            let names: Vec<&str> = c.iter().map(|&i| self.things[i].name.as_str()).collect();
            return Err(e(GoalErrorKind::Ambiguous, format!("`{}` could be any of {}", np.text, names.join(", "))));
        }
        Ok(vec![c])
    }
}
