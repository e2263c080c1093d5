//! "green, yellow, pink and purple, orange, red, each top to bottom": an "and" before more than
//! one member of an ordered list ends one list and begins another, where a single list has its
//! "and" before its last member only. Read as one list, it stacked the first list's bottom on
//! the second's top (a wrong goal, found by probe); it is refused, with "end each list with ;"
//! for the reading it may mean.

use super::phrases::err;
use super::words::{Kind, Tok};
use super::{GoalError, GoalErrorKind};

/// Refuses an ordered list whose "and" has a comma and another object after it.
pub(super) fn one_list(clause: &[Tok]) -> Result<(), GoalError> {
    // Only where the list is all that follows: an order said before the "and" already parts
    // the lists ("red, pink, blue from the bottom up, and green, orange, yellow ..."), and "and"
    // first in its clause ("...; and green, orange, yellow") begins one.
    let listed = |c: &Tok| {
        matches!(
            c.kind,
            Kind::Noun { .. }
                | Kind::Det { .. }
                | Kind::Size(_)
                | Kind::Ordinal(_)
                | Kind::Number(_)
                | Kind::Punct(',')
                | Kind::Conj
                | Kind::Order(_)
                | Kind::Filler
        )
    };
    for (k, t) in clause.iter().enumerate() {
        if t.kind != Kind::Conj || t.text != "and" || k == 0 {
            continue;
        }
        if clause[..k].iter().any(|c| matches!(c.kind, Kind::Order(_))) {
            continue;
        }
        let rest = &clause[k + 1..];
        let more = rest.iter().all(listed)
            && rest
                .iter()
                .position(|c| c.kind == Kind::Punct(','))
                .is_some_and(|p| rest[p + 1..].iter().any(|c| matches!(c.kind, Kind::Noun { .. })));
        if more {
            return Err(err(
                GoalErrorKind::Ambiguous,
                Some(t.col),
                Some(&t.text),
                format!(
                    "`{}` before more than one member of an ordered list may end one list and begin another: \
                     end each list with \";\" or say one list",
                    t.text
                ),
            ));
        }
    }
    Ok(())
}
