//! The `vilain` binary: [`vilain_cli::run`] on the process's arguments.

fn main() -> std::process::ExitCode {
    #[cfg(unix)]
    vilain_cli::restore_sigpipe();
    vilain_cli::run(std::env::args_os())
}
