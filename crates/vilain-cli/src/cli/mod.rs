//! Subcommands (one module each) and what they share: exit codes, colour, reading PDDL files.

pub mod args;
pub mod check;
pub mod interpret;
pub mod plan;
pub mod validate;

use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;

/// Exit statuses. Stable: scripts and the evaluation harness rely on them.
pub mod exit {
    /// Success: no errors (warnings allowed); for `plan`, a plan was found.
    pub const OK: u8 = 0;
    /// The inputs have errors (diagnostics were printed).
    pub const INPUT_ERRORS: u8 = 1;
    /// Usage error: bad arguments or an unreadable file.
    pub const USAGE: u8 = 2;
    /// `interpret`: the LLM could not be reached or kept failing after its retries.
    pub const LLM: u8 = 3;
    /// `plan`: the problem was proved unsolvable.
    pub const UNSOLVABLE: u8 = 11;
    /// `plan`: a time or memory limit was reached before a plan was found.
    pub const LIMIT: u8 = 12;
}

/// The exit-status table shown at the end of `--help`.
pub const EXIT_CODES: &str = "\
Exit status:
  0   success: no errors (warnings allowed); for `plan`, a plan was found
  1   the input has errors (diagnostics are printed)
  2   usage error: bad arguments, or a file that cannot be read
  3   `interpret`: the LLM could not be reached or kept failing after its retries
  11  `plan`: the problem is proved unsolvable
  12  `plan`: a time or memory limit was reached";

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorChoice {
    /// Colour when stderr is a terminal and NO_COLOR is unset.
    #[default]
    Auto,
    Always,
    Never,
}

impl ColorChoice {
    /// Whether to colour what goes to stderr.
    pub fn enabled(self) -> bool {
        match self {
            ColorChoice::Always => true,
            ColorChoice::Never => false,
            ColorChoice::Auto => {
                !matches!(std::env::var_os("NO_COLOR"), Some(v) if !v.is_empty()) && std::io::stderr().is_terminal()
            }
        }
    }
}

/// Reads a PDDL file. The outer error is an unreadable file, already reported on stderr (exit
/// with it); the inner one is a file that is not text (invalid UTF-8, too large), as a
/// diagnostic to show like any other.
pub fn read_source(path: &Path, what: &str) -> Result<Result<pddl::SourceFile, pddl::Diagnostic>, ExitCode> {
    match std::fs::read(path) {
        Ok(bytes) => Ok(pddl::source_from_bytes(&path.display().to_string(), &bytes)),
        Err(e) => {
            eprintln!("error: cannot read {what} file `{}`: {e}", path.display());
            Err(ExitCode::from(exit::USAGE))
        }
    }
}

/// `1 error`, `2 warnings`.
pub fn count(n: usize, noun: &str) -> String {
    format!("{n} {noun}{}", if n == 1 { "" } else { "s" })
}
