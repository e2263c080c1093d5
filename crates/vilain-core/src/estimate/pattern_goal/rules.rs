//! Size rules beside a goal ("while keeping larger disks below", "never a bigger disk on a
//! smaller one"): checked against the domain's stacking order, never goals themselves.

use super::phrases::err;
use super::reader::Reader;
use super::words::{End, Kind, Tok, BIG, DOWN, NEGATION, ON, RULE_WORDS, SMALL, UP};
use super::{GoalError, GoalErrorKind, StackOrder};

impl Reader<'_> {
    /// "while keeping larger disks below", "never a bigger disk on a smaller one": checked
    /// against the stack order, never a goal. Each part (between commas and "and") with a size
    /// and a place must agree; a part with only one of them is not understood.
    pub(super) fn constraint(&mut self, toks: &[Tok]) -> Result<(), GoalError> {
        let text: Vec<&str> = toks.iter().map(|t| t.text.as_str()).collect();
        let text = text.join(" ");
        let whole = |m: String, kind| err(kind, toks.first().map(|t| t.col), Some(&text), m);
        let unread = || {
            whole(
                format!("`{text}` reads as a condition, and only size orders (\"larger disks below\") are understood"),
                GoalErrorKind::Incomplete,
            )
        };
        if !self.g.relations.iter().any(|r| r.stack == Some(StackOrder::WidestFirst)) {
            // "move the whole tower onto ..., keeping its order": kept by the move itself.
            // "..., same as now" (`idioms::same_as_now`) keeps it too.
            let kept = toks.iter().any(|t| {
                t.kind == Kind::Constraint
                    && (["order", "sequence", "arrangement"].iter().any(|w| t.text.contains(w))
                        || t.text.starts_with("the same as")
                        || t.text.starts_with("same as"))
            });
            let only =
                toks.iter().all(|t| matches!(t.kind, Kind::Constraint | Kind::Punct(_) | Kind::Conj | Kind::Filler));
            if self.moved_stack && kept && only {
                self.out.patterns.push("the stack moved keeps its order".into());
                return Ok(());
            }
            return Err(unread());
        }
        let known = |t: &Tok| [RULE_WORDS, DOWN, UP, ON, BIG, SMALL].iter().any(|set| set.contains(&t.text.as_str()));
        if let Some(t) = toks.iter().find(|t| t.kind == Kind::Unknown && !known(t)) {
            return Err(err(
                GoalErrorKind::UnknownWord,
                Some(t.col),
                Some(&t.text),
                format!("the word `{}` in the rule `{text}` is not one of the grammar's words", t.text),
            ));
        }
        let in_set = |t: &Tok, set: &[&str]| set.contains(&t.text.as_str());
        let mut understood = 0;
        // "on a bigger disk or an empty peg": each alternative a part of its own.
        let cut = |t: &Tok| matches!(t.kind, Kind::Conj | Kind::Punct(_)) || t.text == "or";
        for (k, part) in toks.split(|t| cut(t)).enumerate() {
            // "... or on the peg itself", "... or an empty peg": the other case, a place with no
            // size, after a part that said the size.
            let after_or = k > 0 && {
                let start: usize = toks.split(|t| cut(t)).take(k).map(|p| p.len() + 1).sum();
                toks[start - 1].text == "or"
            };
            if after_or && !part.iter().any(|t| in_set(t, BIG) || in_set(t, SMALL) || in_set(t, NEGATION)) {
                continue;
            }
            let size = part.iter().position(|t| in_set(t, BIG) || in_set(t, SMALL));
            // "setting a disk down on a smaller one": "down" before a place word is its verb's.
            let particle = |k: usize| part[k].text == "down" && part.get(k + 1).is_some_and(|n| in_set(n, ON));
            let place = (0..part.len()).find(|&k| {
                let t = &part[k];
                matches!(t.kind, Kind::End(_))
                    || (t.text != "up" && !particle(k) && (in_set(t, DOWN) || in_set(t, UP) || in_set(t, ON)))
            });
            let said = |w: &[&str]| part.iter().any(|t| w.contains(&t.text.as_str()));
            // "in the same order as now": checked at the end against the scene's stacks.
            let same = part.iter().find(|t| {
                t.kind == Kind::Constraint
                    && (["order", "sequence", "arrangement"].iter().any(|w| t.text.contains(w))
                        || t.text.starts_with("look")
                        || t.text.starts_with("exactly as")
                        || t.text.starts_with("just as")
                        // "the same as now" (`idioms::same_as_now`).
                        || t.text.starts_with("the same as")
                        || t.text.starts_with("same as"))
            });
            if let Some(t) = same.filter(|_| !said(NEGATION)) {
                self.same_order.get_or_insert(t.col);
                understood += 1;
                continue;
            }
            let (s, p) = match (size, place) {
                // "following the usual rules", "in order of size": the domain's own order, named.
                // "without breaking the size rule": a breach denied is the rule kept.
                (None, None)
                    if said(&["rule", "rules", "size", "sizes"])
                        && said(NEGATION) == said(&["breaking", "break", "violating", "violate"]) =>
                {
                    understood += 1;
                    continue;
                }
                (None, None) => continue,
                (Some(s), Some(p)) => (s, p),
                _ => return Err(unread()),
            };
            let big = in_set(&part[s], BIG);
            let down = match part[p].kind {
                Kind::End(e) => e == End::Bottom,
                _ => in_set(&part[p], DOWN),
            };
            // Before the place word the size is the subject's ("larger disks below"); after it,
            // the object's ("on a smaller one": the smaller is below).
            let subject = s < p || matches!(part[p].kind, Kind::End(_));
            let big_below = if subject { big == down } else { big != down };
            let negated = part.iter().any(|t| in_set(t, NEGATION));
            if big_below == negated {
                return Err(whole(
                    format!("`{text}` contradicts the domain's stacking order (widest at the bottom)"),
                    GoalErrorKind::Contradiction,
                ));
            }
            understood += 1;
        }
        if understood == 0 {
            return Err(unread());
        }
        self.out.patterns.push(format!("constraint `{text}`: agrees with widest-first stacking"));
        Ok(())
    }
}
