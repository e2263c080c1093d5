//! "Reverse the order of the stack", "flip the current tower over", "turn the stack upside
//! down": the one stack the scene shows (its boxes say which blocks sit on which), built again
//! in the opposite order. What a purpose clause after it says ("so that pink ends up at the
//! bottom") is checked against that tower, never added: a clause that disagrees is refused.

use super::phrases::{err, El};
use super::reader::{fill, Reader};
use super::words::{End, Kind, Tok};
use super::{GoalError, GoalErrorKind};

const TURN: &[&str] = &["reverse", "flip", "invert", "turn"];
/// The words such a clause may have besides its verb and the stack.
const AROUND: &[&str] = &[
    "the", "order", "of", "current", "present", "existing", "this", "that", "over", "upside", "down", "around",
    "whole", "entire", "its", "sequence",
];

/// The clause, if it asks for the stack reversed: its verb.
pub(super) fn asks(clause: &[Tok]) -> Option<&Tok> {
    let content: Vec<&Tok> =
        clause.iter().filter(|t| !matches!(t.kind, Kind::Then | Kind::Conj | Kind::Punct(_))).collect();
    let verb = content.iter().position(|t| TURN.contains(&t.text.as_str()))?;
    let stack = content.iter().any(|t| matches!(t.text.as_str(), "stack" | "tower" | "pile" | "column"));
    let named = named_at(&content);
    let rest = content.iter().enumerate().all(|(k, t)| {
        k == verb
            || AROUND.contains(&t.text.as_str())
            || matches!(t.text.as_str(), "stack" | "tower" | "pile" | "column")
            || (k < verb && matches!(t.kind, Kind::Filler))
            || named.contains(&k)
    });
    // "turn" only as "turn ... upside down" or "turn ... over".
    let turn_said =
        content[verb].text != "turn" || content.iter().any(|t| matches!(t.text.as_str(), "upside" | "over"));
    (stack && rest && turn_said).then_some(content[verb])
}

/// "the pink-purple-blue stack": the names right before the stack's noun, which say its blocks
/// (`reverse_stack` checks them against the scene's stack).
fn named_at(content: &[&Tok]) -> Vec<usize> {
    let stack_word = |t: &Tok| matches!(t.text.as_str(), "stack" | "tower" | "pile" | "column");
    let noun = |t: &Tok| matches!(t.kind, Kind::Noun { plural: false, .. });
    (0..content.len())
        .filter(|&k| noun(content[k]) && content[k..].iter().find(|t| !noun(t)).is_some_and(|t| stack_word(t)))
        .collect()
}

/// The words of the blocks a reversal names its stack by ("the pink-purple-blue stack").
pub(super) fn members(clause: &[Tok]) -> Vec<String> {
    let content: Vec<&Tok> =
        clause.iter().filter(|t| !matches!(t.kind, Kind::Then | Kind::Conj | Kind::Punct(_))).collect();
    named_at(&content)
        .into_iter()
        .filter_map(|k| if let Kind::Noun { word, .. } = &content[k].kind { Some(word.clone()) } else { None })
        .collect()
}

impl Reader<'_> {
    /// Where things stack widest first, no goal atom may put a thing on a clearly narrower one:
    /// such a goal cannot be reached, and is refused as a contradiction.
    pub(super) fn widest_first_holds(&self) -> Result<(), GoalError> {
        for rel in self.g.relations.iter().filter(|r| r.stack == Some(super::StackOrder::WidestFirst)) {
            for x in 0..self.r.things.len() {
                for y in 0..self.r.things.len() {
                    let both = self.r.things[x].is(&rel.x) && self.r.things[y].is(&rel.x);
                    if x == y || !both {
                        continue;
                    }
                    let atom = fill(&rel.emit, &self.name(x), Some(&self.name(y)));
                    if self.out.atoms.contains(&atom) && self.r.width(y) < 0.98 * self.r.width(x) {
                        return Err(err(
                            GoalErrorKind::Contradiction,
                            None,
                            Some(&atom),
                            format!(
                                "the goal asks for {atom}, and {} is narrower than {}: against the stacking order",
                                self.name(y),
                                self.name(x)
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// "keep the tops of both stacks clear": the state of the top of each tower the goal's chain
    /// relation builds; as many towers as said, else refused.
    pub(super) fn tops_clear(&mut self, count: Option<usize>, col: usize, clear: usize) -> Result<(), GoalError> {
        let unsure = |m: String| err(GoalErrorKind::Ambiguous, Some(col), Some("tops"), m);
        let Some(rel) = self.g.relations.iter().find(|r| r.chain).cloned() else {
            return Err(unsure("\"the tops\" of stacks: nothing here chains".into()));
        };
        let mut pairs: Vec<(String, String)> = Vec::new();
        for x in 0..self.r.things.len() {
            for y in 0..self.r.things.len() {
                if x != y && self.out.atoms.contains(&fill(&rel.emit, &self.name(x), Some(&self.name(y)))) {
                    pairs.push((self.name(x), self.name(y)));
                }
            }
        }
        let mut tops: Vec<String> = Vec::new();
        for (x, _) in &pairs {
            if !pairs.iter().any(|(_, y)| y == x) && !tops.contains(x) {
                tops.push(x.clone());
            }
        }
        if tops.is_empty() || count.is_some_and(|k| k != tops.len()) {
            return Err(unsure(format!("\"the tops\": the goal builds {} towers", tops.len())));
        }
        let emit = self.g.actions[clear].emit.clone();
        for t in &tops {
            self.push(fill(&emit, t, None));
        }
        self.out.patterns.push(format!("tops clear: {}", tops.join(", ")));
        Ok(())
    }

    /// The scene's one stack of the chain relation's kind, reversed; its atoms are the goal's,
    /// and later clauses of the sentence are checked against them.
    pub(super) fn reverse_stack(&mut self, verb: &Tok, members: &[String]) -> Result<(), GoalError> {
        let unsure = |m: String| err(GoalErrorKind::Ambiguous, Some(verb.col), Some(&verb.text), m);
        let Some(rel) = self.g.relations.iter().find(|r| r.chain).cloned() else {
            return Err(unsure(format!("`{}` a stack: nothing here chains", verb.text)));
        };
        let up = self.scene_stack(&rel.x, verb)?;
        // A stack named by its blocks is the scene's stack only when they are its blocks, each
        // named once.
        if !members.is_empty() {
            let mut named: Vec<usize> = Vec::new();
            for w in members {
                let [i] = self.r.candidates(std::slice::from_ref(w), &rel.x)[..] else {
                    return Err(unsure(format!("`{w}` is not one block")));
                };
                named.push(i);
            }
            let mut sorted = named.clone();
            sorted.sort_unstable();
            sorted.dedup();
            let mut stack = up.clone();
            stack.sort_unstable();
            if sorted.len() != named.len() || sorted != stack {
                return Err(unsure(format!("the stack named by {} is not the scene's stack", members.join("-"))));
            }
        }
        // Reversed: each block on the one that is now on it.
        let mut atoms = Vec::new();
        for w in up.windows(2) {
            atoms.push(fill(&rel.emit, &self.name(w[0]), Some(&self.name(w[1]))));
        }
        for a in &atoms {
            self.push(a.clone());
        }
        let names: Vec<String> = up.iter().rev().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("stack reversed, bottom first: {}", names.join(", ")));
        let mut reversed_up = up.clone();
        reversed_up.reverse();
        self.reversed = Some((atoms, reversed_up.clone()));
        self.r.last = reversed_up;
        Ok(())
    }

    /// "turn the stack upside down and put the red block on top of it": a pronoun that stands
    /// for the whole stack just reversed, said as a chain's last place, is its new top block.
    /// Never as the thing placed ("put it on red" would move the stack, which is not read).
    pub(super) fn reversed_top(&self, np: &super::phrases::Np, parts: &[Vec<usize>]) -> Option<usize> {
        let (_, up) = self.reversed.as_ref()?;
        let [objs] = parts else { return None };
        let mut a = objs.clone();
        a.sort_unstable();
        let mut b = up.clone();
        b.sort_unstable();
        (np.pronoun && up.len() >= 2 && a == b).then(|| *up.last().expect("two or more"))
    }

    /// "turn the stack upside down and add the red block on top": one object said "on top" right
    /// after a reversal goes on the reversed stack's top, as "on top of it" does; `None` for
    /// anything else, a tower that `tower` reads.
    pub(super) fn on_top_of_reversed(&mut self, els: &[El]) -> Option<Result<(), GoalError>> {
        let [El::Np(np), El::End(End::Top, _)] = els else { return None };
        let (_, up) = self.reversed.clone()?;
        let rel = self.g.relations.iter().find(|r| r.chain)?.clone();
        let objs = match self.r.resolve(np, &rel.x) {
            Ok(o) => o.concat(),
            Err(e) => return Some(Err(e)),
        };
        let (&[x], Some(&top)) = (objs.as_slice(), up.last()) else { return None };
        if up.contains(&x) {
            return None;
        }
        self.push(fill(&rel.emit, &self.name(x), Some(&self.name(top))));
        self.out.patterns.push(format!("on top of the reversed stack: {}", self.name(x)));
        self.r.last = vec![x];
        Some(Ok(()))
    }

    /// "move the whole tower onto the orange block, keeping its order": the scene's one stack,
    /// in its order, its bottom on the place.
    pub(super) fn move_stack(&mut self, place: &super::phrases::Np, verb: &Tok) -> Result<(), GoalError> {
        let unsure = |m: String| err(GoalErrorKind::Ambiguous, Some(verb.col), Some(&verb.text), m);
        let Some(rel) = self.g.relations.iter().find(|r| r.chain).cloned() else {
            return Err(unsure("a stack moved: nothing here chains".into()));
        };
        let up = self.scene_stack(&rel.x, verb)?;
        let at = self.r.resolve(place, &rel.y)?.concat();
        let [at] = at[..] else { return Err(unsure(format!("`{}` is not one place", place.text))) };
        if up.contains(&at) {
            return Err(unsure(format!("{} is in the stack moved", self.name(at))));
        }
        self.push(fill(&rel.emit, &self.name(up[0]), Some(&self.name(at))));
        for w in up.windows(2) {
            self.push(fill(&rel.emit, &self.name(w[1]), Some(&self.name(w[0]))));
        }
        let names: Vec<String> = up.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("stack moved onto {}, bottom first: {}", self.name(at), names.join(", ")));
        self.moved_stack = true;
        self.r.last = up;
        Ok(())
    }

    /// The scene's one stack of `class`, bottom first, from the boxes.
    fn scene_stack(&self, class: &str, verb: &Tok) -> Result<Vec<usize>, GoalError> {
        let unsure = |m: String| err(GoalErrorKind::Ambiguous, Some(verb.col), Some(&verb.text), m);
        let rel_x = class;
        let things = self.r.things;
        let blocks: Vec<usize> =
            (0..things.len()).filter(|&i| things[i].is(rel_x) && things[i].rect().is_some()).collect();
        // x sits on y: their boxes overlap across most of the narrower one, x just above y.
        let on = |x: usize, y: usize| {
            let (a, b) = (things[x].rect().expect("boxed"), things[y].rect().expect("boxed"));
            let narrow = a.width().min(b.width());
            let h = a.height().min(b.height());
            a.x_overlap(&b) > 0.5 * narrow && a.cy() < b.cy() && (b.y1 - a.y2).abs() < 0.3 * h
        };
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for &x in &blocks {
            let below: Vec<usize> = blocks.iter().copied().filter(|&y| y != x && on(x, y)).collect();
            match below[..] {
                [] => {}
                [y] => pairs.push((x, y)),
                _ => return Err(unsure(format!("the scene does not show what {} sits on", self.name(x)))),
            }
        }
        // One stack: a chain from one bottom up.
        let bottoms: Vec<usize> = pairs.iter().map(|p| p.1).filter(|y| !pairs.iter().any(|p| p.0 == *y)).collect();
        let mut bottoms_unique = bottoms.clone();
        bottoms_unique.dedup();
        let [bottom] = bottoms_unique[..] else {
            return Err(unsure(format!("`{}`: the scene shows {} stacks, not one", verb.text, bottoms_unique.len())));
        };
        let mut up = vec![bottom];
        while let Some(&(x, _)) = pairs.iter().find(|p| p.1 == *up.last().expect("non-empty")) {
            if up.contains(&x) || pairs.iter().filter(|p| p.1 == *up.last().expect("non-empty")).count() > 1 {
                return Err(unsure("the scene's stack does not read as one column".into()));
            }
            up.push(x);
        }
        if up.len() != pairs.len() + 1 || up.len() < 2 {
            return Err(unsure(format!("`{}`: the scene shows no single stack", verb.text)));
        }
        Ok(up)
    }
}
