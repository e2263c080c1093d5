//! The action costs the planner supports: whole numbers from 0 to [`MAX_ACTION_COST`].
//!
//! One definition for the checker (which reports a cost outside it at its number, with the
//! number as written) and the planner (which refuses one from an unchecked AST). Fractional
//! costs are refused, as Fast Downward refuses them, rather than rounded: a rounded cost makes
//! A* call a plan optimal that is not, and the plan's cost disagree with the validator's. The
//! bound keeps every sum the search forms exact: a path the search can store has fewer than
//! 2^32 steps, so its cost stays below 2^64.

use super::Checker;
use crate::diagnostic::Code;
use crate::source::Span;

/// The largest cost one action (all its `increase` terms together) may have.
pub const MAX_ACTION_COST: u64 = u32::MAX as u64;

/// Why a number is not a supported action cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostIssue {
    Negative,
    Fractional,
    TooLarge,
}

impl CostIssue {
    /// What the number breaks, for messages: "action costs must ...".
    pub fn rule(self) -> String {
        match self {
            CostIssue::Negative => "action costs must not be negative".into(),
            CostIssue::Fractional => "action costs must be whole numbers (fractional costs are not supported)".into(),
            CostIssue::TooLarge => format!("action costs must not exceed {MAX_ACTION_COST}"),
        }
    }
}

/// The cost `v` stands for, or why it is not one.
pub fn action_cost(v: f64) -> Result<u64, CostIssue> {
    if v < 0.0 {
        Err(CostIssue::Negative)
    } else if v.is_nan() || v.fract() != 0.0 && v.is_finite() {
        Err(CostIssue::Fractional)
    } else if v > MAX_ACTION_COST as f64 {
        Err(CostIssue::TooLarge)
    } else {
        Ok(v as u64)
    }
}

impl Checker<'_> {
    /// Reports the number `v` at `span` (written `symbol`) if it is no supported cost.
    pub(crate) fn cost_value(&mut self, v: f64, span: Span, symbol: &str) {
        let Err(issue) = action_cost(v) else { return };
        let code = match issue {
            CostIssue::Negative => Code::NegativeCost,
            CostIssue::Fractional => Code::FractionalCost,
            CostIssue::TooLarge => Code::CostOutOfRange,
        };
        let mut d = self.diag(code, span, format!("{}, found {symbol}", issue.rule())).with_symbol(symbol);
        if issue == CostIssue::Fractional {
            d = d.with_help(scale_hint(symbol));
        }
        self.emit(d);
    }
}

/// "multiply every cost by 10 (2.4 becomes 24)": the written number's decimals say by what.
fn scale_hint(symbol: &str) -> String {
    let decimals = symbol.split_once('.').map_or(0, |(_, f)| f.len());
    let whole: String = symbol.chars().filter(|&c| c != '.').collect();
    let whole = whole.trim_start_matches('0');
    format!(
        "multiply every cost by 1{} ({symbol} becomes {})",
        "0".repeat(decimals),
        if whole.is_empty() { "0" } else { whole }
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_numbers_in_range_only() {
        assert_eq!(action_cost(0.0), Ok(0));
        assert_eq!(action_cost(7.0), Ok(7));
        assert_eq!(action_cost(MAX_ACTION_COST as f64), Ok(MAX_ACTION_COST));
        assert_eq!(action_cost(MAX_ACTION_COST as f64 + 1.0), Err(CostIssue::TooLarge));
        assert_eq!(action_cost(9_223_372_036_854_775_807u64 as f64), Err(CostIssue::TooLarge));
        assert_eq!(action_cost(1e23), Err(CostIssue::TooLarge));
        assert_eq!(action_cost(f64::INFINITY), Err(CostIssue::TooLarge));
        assert_eq!(action_cost(2.4), Err(CostIssue::Fractional));
        assert_eq!(action_cost(f64::NAN), Err(CostIssue::Fractional));
        assert_eq!(action_cost(-1.0), Err(CostIssue::Negative));
    }

    #[test]
    fn the_hint_scales_by_the_decimals_written() {
        assert_eq!(scale_hint("2.4"), "multiply every cost by 10 (2.4 becomes 24)");
        assert_eq!(scale_hint("0.05"), "multiply every cost by 100 (0.05 becomes 5)");
    }
}
