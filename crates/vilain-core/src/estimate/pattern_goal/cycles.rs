//! A stack cannot stand on itself: a goal that puts `a` on `b` and `b` on `a`, or any longer
//! ring ("red on blue, blue on green, green on red"), has no state that holds it, and a planner
//! given it would search in vain. However the ring was read (a misread pronoun, a chain said
//! twice, a reversal read against the wrong stack), it is refused, never emitted.

use super::phrases::err;
use super::{GoalError, GoalErrorKind};

/// `pairs` are a stacking predicate's `(x, y)`, x on y, each x on one y at most (the contradiction
/// check before this one makes it so): following x to y from any object must end, not come back.
pub(super) fn no_ring(pred: &str, pairs: &[(&str, &str)]) -> Result<(), GoalError> {
    for &(start, _) in pairs {
        let mut ring = vec![start];
        let mut at = start;
        while let Some(&(_, below)) = pairs.iter().find(|(x, _)| *x == at) {
            if below == start {
                let shown: Vec<String> = ring
                    .iter()
                    .zip(ring.iter().skip(1).chain([&start]))
                    .map(|(x, y)| format!("({pred} {x} {y})"))
                    .collect();
                return Err(err(
                    GoalErrorKind::Contradiction,
                    None,
                    Some(start),
                    format!("the goal asks for {}, a stack on itself, which cannot hold", shown.join(" and ")),
                ));
            }
            if ring.contains(&below) {
                break;
            }
            ring.push(below);
            at = below;
        }
    }
    Ok(())
}
