//! Value parsers shared by the subcommands' arguments (clap `value_parser`s): a bad value is a
//! usage error (exit 2) with clap's message naming the option, never a silent default.

use std::time::Duration;

/// A time limit in seconds, by the one rule every front end uses ([`pddl::limits::parse_seconds`]).
pub fn positive_seconds(s: &str) -> Result<Duration, String> {
    pddl::limits::parse_seconds(s)
}
