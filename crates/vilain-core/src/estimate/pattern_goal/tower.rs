//! A tower told by its ends: "green at the bottom, then yellow, with pink on top".

use super::phrases::{err, El, Np};
use super::reader::{fill, Reader};
use super::words::{End, Kind, Order, Tok};
use super::{GoalError, GoalErrorKind};

impl Reader<'_> {
    /// "blue on pink" after "pink on it": a phrase that says again the member named just before,
    /// by the same words (less the kind's: "pink" of "the pink disk") and the same size.
    fn names_again(&self, np: &Np, before: &Np) -> bool {
        let kind =
            |w: &String| self.g.relations.iter().any(|r| r.x.split('|').chain(r.y.split('|')).any(|c| c.trim() == w));
        let own = |n: &Np| n.nouns.iter().filter(|w| !kind(w)).cloned().collect::<Vec<String>>();
        let plain = |n: &Np| !n.pronoun && !n.is_group() && n.ordinal.is_none() && n.number.is_none();
        plain(np) && plain(before) && np.size == before.size && !own(np).is_empty() && own(np) == own(before)
    }

    /// "green at the bottom, then yellow, then red, with pink on top", "purple on top, then
    /// blue, and orange at the bottom": a list whose ends say which way it runs.
    /// `adjacent`: the sentence says that nothing stands between the tower's ends ([`adjacent`]).
    pub(super) fn tower(&mut self, els: &[El], order: Option<Order>, adjacent: bool) -> Result<(), GoalError> {
        self.ops.push((self.sentence, super::reader::Op::Other));
        if let Some(done) = self.on_top_of_reversed(els) {
            return done;
        }
        // "green at the bottom, yellow on it, then red", "orange at the bottom, pink on it, blue
        // on pink": "on it", or "on" the member named just before, says the list runs upwards
        // ("under it", downwards) and adds no member. The relations that link members: the
        // chain's, or where none chains, the size-stacked one's told forwards.
        let links = |r: &&super::RelationWords| {
            r.chain || (!self.g.relations.iter().any(|r| r.chain) && r.stack.is_some() && !r.reverse)
        };
        let mut said_order: Vec<(Order, usize)> = Vec::new();
        let mut kept: Vec<El> = Vec::new();
        let mut k = 0;
        while k < els.len() {
            if let (El::Rel(rs, _, col), Some(El::Np(it))) = (&els[k], els.get(k + 1)) {
                let lone_it = it.pronoun && it.nouns.is_empty() && !it.both && it.text == "it";
                let named_before =
                    kept.iter().rev().filter_map(|e| if let El::Np(n) = e { Some(n) } else { None }).nth(1);
                let again = named_before.is_some_and(|before| self.names_again(it, before));
                let base = self.g.relations.iter().find(links).map(|r| r.emit.replace(' ', ""));
                let chained: Vec<_> = rs.iter().map(|&i| &self.g.relations[i]).filter(links).collect();
                if let (true, Some(base), [r]) = (lone_it || again, base, chained.as_slice()) {
                    let up = r.emit.replace(' ', "") == base;
                    said_order.push((if up { Order::BottomToTop } else { Order::TopToBottom }, *col));
                    k += 2;
                    continue;
                }
            }
            kept.push(els[k].clone());
            k += 1;
        }
        let mut els = kept;
        // Where disks stack by size, "the last peg should end up with A at the bottom, then B"
        // or "A at the bottom, then B, on the last peg": the tower's place, taken out.
        let stack = self.g.relations.iter().position(|r| r.stack.is_some() && !r.chain);
        let mut place: Option<Vec<El>> = None;
        if let (None, Some(_)) = (self.g.relations.iter().position(|r| r.chain), stack) {
            let rels: Vec<usize> = (0..els.len()).filter(|&k| matches!(els[k], El::Rel(..))).collect();
            if let [k] = rels[..] {
                let reverse = matches!(&els[k], El::Rel(rs, ..) if rs.iter().any(|&i| self.g.relations[i].reverse));
                let np_at = if reverse { k.checked_sub(1) } else { Some(k + 1) };
                // "blue on orange" where orange is a member is no place, and stays unread.
                let member = |p: usize| {
                    let El::Np(at) = &els[p] else { return true };
                    els.iter().any(|e| matches!(e, El::Np(n) if !std::ptr::eq(n, at) && self.names_again(at, n)))
                };
                if let Some(p) = np_at.filter(|&p| matches!(els.get(p), Some(El::Np(_))) && !member(p)) {
                    let (lo, hi) = if reverse { (p, k) } else { (k, p) };
                    place = Some(els.drain(lo..=hi).collect());
                }
            }
        }
        let els = els.as_slice();
        if let Some(El::Rel(_, text, col)) = els.iter().find(|e| matches!(e, El::Rel(..))) {
            return Err(err(
                GoalErrorKind::Incomplete,
                Some(*col),
                Some(text),
                format!("`{text}` beside a tower's named ends (\"at the bottom\", \"on top\") is not understood"),
            ));
        }
        let Some(ri) = self.g.relations.iter().position(|r| r.chain).or(stack) else {
            return Err(err(
                GoalErrorKind::Incomplete,
                None,
                None,
                "a tower's ends without relation words, and no chain relation in [goal]".into(),
            ));
        };
        let rel = self.g.relations[ri].clone();
        let mut order = order.or_else(|| els.iter().find_map(|e| if let El::Order(o) = e { Some(*o) } else { None }));
        // Each end belongs to the phrase just before it, or else to the one just after.
        let mut said: Vec<(usize, End, usize)> = Vec::new();
        let members = Self::members(els);
        let index = |n: &Np| members.iter().position(|m| std::ptr::eq(*m, n));
        for (k, e) in els.iter().enumerate() {
            if let El::End(end, col) = e {
                let before = els[..k].last().and_then(|e| if let El::Np(n) = e { index(n) } else { None });
                let after = els[k + 1..].iter().find_map(|e| if let El::Np(n) = e { Some(n) } else { None });
                let Some(at) = before.or_else(|| after.and_then(index)) else {
                    return Err(err(
                        GoalErrorKind::Incomplete,
                        Some(*col),
                        None,
                        "a tower's end names no object".into(),
                    ));
                };
                said.push((at, *end, *col));
            }
        }
        let mut items = Vec::new();
        let mut item_of: Vec<usize> = Vec::new();
        // A colour named again where things stack by size: its objects by the size rule, in
        // the order the ends say (one order only).
        let fits_members = |o: Order| {
            said.iter().all(|&(at, end, _)| match (o, end) {
                (Order::BottomToTop, End::Bottom) | (Order::TopToBottom, End::Top) => at == 0,
                _ => at + 1 == members.len(),
            })
        };
        let by_members = match (fits_members(Order::BottomToTop), fits_members(Order::TopToBottom)) {
            (true, false) => Some(Order::BottomToTop),
            (false, true) => Some(Order::TopToBottom),
            _ => None,
        };
        let sized = match by_members.filter(|o| order.is_none_or(|w| w == *o)) {
            Some(o) if members.len() >= 2 => self.by_size_rule(&rel, &members, &format!("{}|{}", rel.x, rel.y), o)?,
            _ => None,
        };
        for (k, np) in members.iter().enumerate() {
            if let Some(picked) = &sized {
                item_of.push(k);
                items.push(picked[k]);
                continue;
            }
            let parts = self.r.resolve(np, &format!("{}|{}", rel.x, rel.y))?;
            let [o] = parts.concat()[..] else {
                return Err(err(
                    GoalErrorKind::Ambiguous,
                    Some(np.col),
                    Some(&np.text),
                    format!("`{}` in a tower must be one object", np.text),
                ));
            };
            // "a stack of green, yellow, red and pink, with green at the bottom": a block named
            // again is the one named before, and what is said of it is said of that one.
            match items.iter().position(|&i| i == o) {
                Some(first) => item_of.push(first),
                None => {
                    item_of.push(items.len());
                    items.push(o);
                }
            }
        }
        for s in &mut said {
            s.0 = item_of[s.0];
        }
        // "stack all the blocks with green at the bottom and pink on top": a group beside the
        // tower names more than its members; the ones between are not said.
        for el in els {
            let El::Np(g) = el else { continue };
            // "the tower", "a stack" name the tower told; "all the blocks", "the disks" its kind.
            let kind_named = (g.plural || g.all) && !g.collective && !g.nouns.is_empty();
            if members.iter().any(|m| std::ptr::eq(*m, g)) || g.pronoun || !kind_named {
                continue;
            }
            let group: Vec<usize> = self.r.resolve(g, &rel.x)?.concat();
            if let Some(&o) = group.iter().find(|o| !items.contains(o)) {
                return Err(err(
                    GoalErrorKind::Incomplete,
                    Some(g.col),
                    Some(&g.text),
                    format!("`{}` names {} too, which the tower told by its ends does not place", g.text, self.name(o)),
                ));
            }
        }
        // "Build one tower with red at the bottom and orange at the top" ("a", "a single", "the"
        // or no article alike): one tower of all the blocks, its middle not said; read as orange
        // right on red it left the others out (found by probe). Refused where the scene has more
        // of that kind that the goal has not placed yet, unless the words say nothing stands
        // between them ("orange right on red", "just those two", "only red and orange"); the
        // ends checked against a stack reversed before say only its ends.
        let two_said = els.iter().any(|e| matches!(e, El::Np(g) if g.count == Some(2) && !g.collective));
        let placed = |i: usize| {
            let name = self.name(i).to_ascii_lowercase();
            self.out.atoms.iter().any(|a| a.trim_matches(['(', ')']).split(' ').skip(1).any(|w| w == name))
        };
        let free =
            (0..self.r.things.len()).filter(|&i| self.r.things[i].is(&rel.x) && !items.contains(&i) && !placed(i));
        if !adjacent && !two_said && !self.checking && items.len() == 2 && said.len() == 2 && free.count() > 0 {
            return Err(err(
                GoalErrorKind::Incomplete,
                said.first().map(|s| s.2),
                None,
                "a tower told by its two ends does not say what stands between them: list it".into(),
            ));
        }
        let n = items.len();
        let fits = |o: Order| {
            said.iter().all(|&(at, end, _)| match (o, end) {
                (Order::BottomToTop, End::Bottom) | (Order::TopToBottom, End::Top) => at == 0,
                _ => at + 1 == n,
            })
        };
        let read = match (fits(Order::BottomToTop), fits(Order::TopToBottom)) {
            _ if n < 2 => None,
            (true, false) => Some(Order::BottomToTop),
            (false, true) => Some(Order::TopToBottom),
            _ => None,
        };
        let col = said.first().map(|s| s.2);
        let Some(read) = read else {
            return Err(err(
                GoalErrorKind::Contradiction,
                col,
                None,
                "a tower needs two or more objects, with the named ends (\"at the bottom\", \"on top\") at the ends of the list".into(),
            ));
        };
        if let Some((_, c)) = said_order.iter().find(|(o, _)| *o != read) {
            return Err(err(
                GoalErrorKind::Contradiction,
                Some(*c),
                None,
                "\"on it\" (or \"under it\") in the tower runs against its named ends".into(),
            ));
        }
        if order.is_some_and(|o| o != read) {
            return Err(err(GoalErrorKind::Contradiction, col, None, "the tower's ends and its order disagree".into()));
        }
        order = Some(read);
        if order == Some(Order::BottomToTop) {
            items.reverse();
        }
        // After "reverse the stack": the tower told must be that one, in order, its ends its ends.
        if let (true, Some((_, up))) = (self.checking, self.reversed.clone()) {
            let top_first: Vec<usize> = up.iter().rev().copied().collect();
            let mut rest = top_first.iter();
            let in_order = items.iter().all(|i| rest.any(|j| j == i));
            let ends_hold = said.iter().all(|&(at, end, _)| {
                let k = if order == Some(Order::BottomToTop) { items.len() - 1 - at } else { at };
                match end {
                    End::Top => k == 0 && items[0] == top_first[0],
                    End::Bottom => k + 1 == items.len() && items.last() == top_first.last(),
                }
            });
            if !in_order || !ends_hold {
                self.check_failed.get_or_insert("the tower told".into());
            }
            return Ok(());
        }
        if !rel.chain {
            return self.stack_order(items, place, col.unwrap_or(0));
        }
        for pair in items.windows(2) {
            let atom = fill(&rel.emit, &self.name(pair[0]), Some(&self.name(pair[1])));
            self.push(atom);
        }
        let names: Vec<String> = items.iter().map(|&i| self.name(i)).collect();
        self.out.patterns.push(format!("tower by its ends, top first: {}", names.join(" / ")));
        self.r.last = items;
        Ok(())
    }
}

/// "orange right on red", "directly on top", "just those two", "only red and orange": words
/// that say a tower told by its two ends has nothing between them.
pub(super) fn adjacent(toks: &[Tok]) -> bool {
    toks.iter().zip(toks.iter().skip(1)).any(|(t, next)| match t.text.as_str() {
        "right" | "directly" | "immediately" | "straight" => matches!(next.kind, Kind::Relation(_) | Kind::End(_)),
        "only" | "just" => {
            matches!(next.kind, Kind::Count(_) | Kind::Pronoun | Kind::Noun { .. }) || next.text == "the"
        }
        _ => false,
    })
}
