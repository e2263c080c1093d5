//! A place said after an action that moves nothing ("slice every vegetable on the counter",
//! "chop the carrot on the cutting board"): where the objects are, or where the action is
//! done, never where they go. "into"/"onto"/"to" after it still place them ("chop the carrot
//! into the bowl").

use super::phrases::{err, El, Np};
use super::reader::Reader;
use super::{GoalError, GoalErrorKind};
use crate::estimate::spatial::{inside, Tolerances};

/// Prepositions of where something is, not where it goes.
pub(super) const STATIC: &[&str] = &["in", "on", "at", "inside", "on top of", "upon", "atop", "within"];

/// A place after an action, left for the end of the instruction: it is the action's place only
/// if another clause places each object elsewhere.
pub(super) struct Locative {
    objs: Vec<usize>,
    emit: String,
    place: String,
    col: usize,
    text: String,
}

impl Reader<'_> {
    /// `els` follow the action's objects: the place word, then one place. Objects that are in
    /// the place already (their boxes say so) are described by it; for the others it waits.
    pub(super) fn locative(&mut self, els: &[El], pending: &mut Vec<Locative>) -> Result<(), GoalError> {
        let Some(El::Rel(rs, word, col)) = els.first() else { unreachable!("called at a relation") };
        let text = format!("{word} {}", els[1..].iter().filter_map(np_text).collect::<Vec<_>>().join(" "));
        let unclear = |m: String| err(GoalErrorKind::Ambiguous, Some(*col), Some(&text), m);
        let [El::Np(np)] = &els[1..] else {
            return Err(unclear(format!("`{text}` after an action is not read: say where the objects go")));
        };
        let Some(rel) = rs.iter().map(|&i| self.g.relations[i].clone()).find(|r| !r.reverse && !r.chain) else {
            return Err(unclear(format!("`{text}` after an action is not read")));
        };
        let place = self.r.resolve(np, &rel.y)?;
        let [place] = place.as_slice() else { return Err(unclear(format!("`{}` is not one place", np.text))) };
        let [place] = place.as_slice() else { return Err(unclear(format!("`{}` is more than one place", np.text))) };
        let objs = self.r.last.clone();
        let tol = Tolerances::default();
        let there = |i: usize| match (self.r.things[i].rect(), self.r.things[*place].rect()) {
            (Some(a), Some(b)) => inside(&a, &b, &tol),
            _ => false,
        };
        let names: Vec<String> = objs.iter().map(|&i| self.name(i)).collect();
        if !objs.is_empty() && objs.iter().all(|&i| there(i)) {
            self.out.patterns.push(format!("where they are, `{text}`: {}", names.join(", ")));
            return Ok(());
        }
        pending.push(Locative { objs, emit: rel.emit, place: self.name(*place), col: *col, text });
        Ok(())
    }

    /// Each waiting place: the objects must be placed elsewhere by the goal, or the place may
    /// be where they should end up, and that is not guessed.
    pub(super) fn settle_locatives(&mut self, pending: &[Locative]) -> Result<(), GoalError> {
        for l in pending {
            for &i in &l.objs {
                let name = self.name(i);
                let placed_elsewhere = self.out.atoms.iter().any(|a| {
                    let t: Vec<String> = super::reader::fill(&l.emit, &name, Some("\u{1}"))
                        .split_whitespace()
                        .map(str::to_string)
                        .collect();
                    let w: Vec<&str> = a.split_whitespace().collect();
                    w.len() == t.len()
                        && t.iter().zip(&w).all(|(t, w)| {
                            if t.contains('\u{1}') {
                                let y = w.trim_end_matches(')');
                                t.replace('\u{1}', y) == *w && y != l.place
                            } else {
                                t == w
                            }
                        })
                });
                if !placed_elsewhere {
                    return Err(err(
                        GoalErrorKind::Ambiguous,
                        Some(l.col),
                        Some(&l.text),
                        format!(
                            "`{}` after an action may say where {name} is, where to do it, or where it should \
                             end up: say \"put it {}\" or \"into\"",
                            l.text, l.text
                        ),
                    ));
                }
            }
            self.out.patterns.push(format!("where the action is done, `{}`", l.text));
        }
        Ok(())
    }
}

impl Reader<'_> {
    /// "the disks on the left peg (go onto the right one)", "move everything on the middle peg
    /// to ...": a place said right after the objects, before where they go, is where they are
    /// now. It must hold of each object the phrase names (their boxes say so), or the phrase
    /// may name only some of them, which is not guessed. The objects, for what follows.
    pub(super) fn where_now(
        &mut self,
        subject: &Np,
        rel: &El,
        place: &Np,
        goes_to: Option<&Np>,
    ) -> Result<Vec<usize>, GoalError> {
        let El::Rel(rs, word, col) = rel else { unreachable!("called at a relation") };
        let text = format!("{word} {}", place.text);
        let unclear = |m: String| err(GoalErrorKind::Ambiguous, Some(*col), Some(&text), m);
        let Some(r) = rs.iter().map(|&i| self.g.relations[i].clone()).find(|r| !r.reverse) else {
            return Err(unclear(format!("`{text}` after `{}` is not read", subject.text)));
        };
        let mut place = place.clone();
        // "the tower on the left to the right peg": "the left" is of the kind it goes to.
        if place.nouns.is_empty() && place.ordinal.is_some() {
            place.nouns = goes_to.map(|g| g.nouns.clone()).unwrap_or_default();
            // Else the one kind a place may be that is not placed: "the left" is the left peg.
            let placed: Vec<&str> = r.x.split('|').map(str::trim).collect();
            let kinds: Vec<&str> = r.y.split('|').map(str::trim).filter(|k| !placed.contains(k)).collect();
            if let ([k], true) = (kinds.as_slice(), place.nouns.is_empty()) {
                place.nouns = vec![k.to_string()];
            }
        }
        let objs: Vec<usize> = self.r.resolve(subject, &r.x)?.concat();
        let at = self.r.resolve(&place, &r.y)?.concat();
        let [at] = at[..] else { return Err(unclear(format!("`{}` is not one place", place.text))) };
        let tol = Tolerances::default();
        let there = |i: usize| match (self.r.things[i].rect(), self.r.things[at].rect()) {
            // In it, or threaded on it (its box around the place's axis, above its foot).
            (Some(a), Some(b)) => inside(&a, &b, &tol) || (a.x1 <= b.cx() && b.cx() <= a.x2 && a.cy() < b.y2),
            _ => false,
        };
        if objs.is_empty() || objs.contains(&at) {
            return Err(unclear(format!("`{text}` does not say where `{}` is", subject.text)));
        }
        if let Some(&i) = objs.iter().find(|&&i| !there(i)) {
            return Err(unclear(format!(
                "`{}` {text}: {} is not {text} now, so the phrase may name only some of them",
                subject.text,
                self.name(i)
            )));
        }
        let names: Vec<String> = objs.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("where they are now, `{text}`: {}", names.join(", ")));
        self.r.last = objs.clone();
        Ok(objs)
    }
}

fn np_text(e: &El) -> Option<String> {
    if let El::Np(n) = e {
        Some(n.text.clone())
    } else {
        None
    }
}
