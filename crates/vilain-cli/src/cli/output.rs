//! Printing that never panics. `println!` panics when stdout cannot be written (`>/dev/full`);
//! these macros write the same text, and the first write error is kept, as C's `ferror` keeps
//! it, so that the subcommands keep their straight-line printing code and [`finish`] turns a
//! failed write into exit status 4 with a message at the end of [`crate::run`].
//!
//! The error is kept per thread: `run` prints from the thread that called it (the Python
//! bindings may call it from any thread, one call at a time per thread).

use super::exit;
use std::cell::RefCell;
use std::fmt;
use std::io::{self, Write};
use std::process::ExitCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    Stdout,
    Stderr,
}

impl Stream {
    fn name(self) -> &'static str {
        match self {
            Stream::Stdout => "stdout",
            Stream::Stderr => "stderr",
        }
    }
}

thread_local! {
    static FAILED: RefCell<Option<(Stream, io::Error)>> = const { RefCell::new(None) };
}

/// Keeps `e` unless an earlier write already failed: the first failure is the one to report.
pub fn record(stream: Stream, e: io::Error) {
    FAILED.with(|f| {
        f.borrow_mut().get_or_insert((stream, e));
    });
}

/// Writes formatted text to `stream`; a failure is recorded, not returned (see the module note).
pub fn write(stream: Stream, args: fmt::Arguments<'_>) {
    let result = match stream {
        Stream::Stdout => io::stdout().lock().write_fmt(args),
        Stream::Stderr => io::stderr().lock().write_fmt(args),
    };
    if let Err(e) = result {
        record(stream, e);
    }
}

/// Takes this thread's failure, if any: for printing done on other threads (a runtime's
/// workers), whose failure the calling thread then [`record`]s.
pub fn take() -> Option<(Stream, io::Error)> {
    FAILED.with(|f| f.borrow_mut().take())
}

/// Forgets an earlier call's failure: called when [`crate::run`] starts.
pub fn reset() {
    FAILED.with(|f| f.borrow_mut().take());
}

/// Flushes stdout and returns `code`, or exit status 4 when any write failed. A failed stdout
/// is reported on stderr; a closed pipe (EPIPE, where SIGPIPE is ignored, as under Python) ends
/// quietly, as Unix tools do; a failed stderr cannot be reported anywhere.
pub fn finish(code: ExitCode) -> ExitCode {
    if let Err(e) = io::stdout().lock().flush() {
        record(Stream::Stdout, e);
    }
    match FAILED.with(|f| f.borrow_mut().take()) {
        None => code,
        Some((stream, e)) => {
            if stream == Stream::Stdout && e.kind() != io::ErrorKind::BrokenPipe {
                let _ = writeln!(io::stderr().lock(), "error: cannot write to {}: {e}", stream.name());
            }
            ExitCode::from(exit::OUTPUT)
        }
    }
}

/// `print!` to stdout, without the panic.
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::output::write($crate::cli::output::Stream::Stdout, format_args!($($arg)*)) };
}

/// `println!` to stdout, without the panic.
macro_rules! outln {
    () => { $crate::cli::output::write($crate::cli::output::Stream::Stdout, format_args!("\n")) };
    ($($arg:tt)*) => {
        $crate::cli::output::write($crate::cli::output::Stream::Stdout, format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!`, without the panic.
macro_rules! err {
    ($($arg:tt)*) => { $crate::cli::output::write($crate::cli::output::Stream::Stderr, format_args!($($arg)*)) };
}

/// `eprintln!`, without the panic.
macro_rules! errln {
    () => { $crate::cli::output::write($crate::cli::output::Stream::Stderr, format_args!("\n")) };
    ($($arg:tt)*) => {
        $crate::cli::output::write($crate::cli::output::Stream::Stderr, format_args!("{}\n", format_args!($($arg)*)))
    };
}
