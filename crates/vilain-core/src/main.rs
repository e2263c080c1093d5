//! The `vilain` command-line program. Each subcommand lives in its own file under `src/cli/`;
//! adding one takes a `pub mod` line in `cli/mod.rs`, a variant in [`Command`] and an arm in
//! `main`.

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "vilain", version, about = "Vision-language interpreter for robot task planning")]
#[command(propagate_version = true, arg_required_else_help = true, after_help = cli::EXIT_CODES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Check(cli::check::Args),
    Interpret(Box<cli::interpret::Args>),
    Plan(cli::plan::Args),
    Validate(cli::validate::Args),
}

/// `vilain plan ... | head` must end quietly when the pipe closes, as Unix tools do, instead of
/// panicking in `println!`: restore the default SIGPIPE action that Rust's runtime ignores.
#[cfg(unix)]
fn restore_sigpipe() {
    extern "C" {
        fn signal(signum: i32, handler: usize) -> usize;
    }
    const SIGPIPE: i32 = 13;
    const SIG_DFL: usize = 0;
    // SAFETY: setting a signal's disposition to its default before any thread starts.
    unsafe {
        signal(SIGPIPE, SIG_DFL);
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    restore_sigpipe();
    match Cli::parse().command {
        Command::Check(args) => cli::check::run(args),
        Command::Interpret(args) => cli::interpret::run(*args),
        Command::Plan(args) => cli::plan::run(args),
        Command::Validate(args) => cli::validate::run(args),
    }
}
