//! Logs on stderr: the libraries' `tracing` events (the LLM client's requests, retries and
//! waits; cache misses) through `tracing-subscriber`. The level is `RUST_LOG` when it is set,
//! else warnings, `-v` info, `-vv` debug, `-vvv` trace (the HTTP stack's too).
//!
//! The subscriber is the calling thread's default for one [`crate::run`] only, not the
//! process's global one, so that a host (Python) keeps its own logging between calls. No event
//! carries the API key: the client logs the model, the URL without credentials, and bodies.

use super::output::{self, Stream};
use std::io;
use tracing_subscriber::util::SubscriberInitExt;
use tracing_subscriber::EnvFilter;

/// Installs the subscriber for the current thread until the guard drops.
pub fn init(verbose: u8) -> tracing::subscriber::DefaultGuard {
    // -v and -vv: vilain's own events; the HTTP stack's only from -vvv, where it is wanted.
    let level = match verbose {
        0 => "warn",
        1 => "warn,pddl=info,vilain_core=info,vilain_cli=info",
        2 => "warn,pddl=debug,vilain_core=debug,vilain_cli=debug",
        _ => "trace",
    };
    let filter = match std::env::var("RUST_LOG") {
        Ok(directives) if !directives.trim().is_empty() => EnvFilter::try_new(&directives).unwrap_or_else(|e| {
            errln!("warning: RUST_LOG=`{directives}` ignored: {e}");
            EnvFilter::new(level)
        }),
        _ => EnvFilter::new(level),
    };
    tracing_subscriber::fmt().with_env_filter(filter).with_ansi(false).with_writer(|| StderrLog).finish().set_default()
}

/// Writes a log line to stderr like [`errln!`]: a failure is recorded for exit status 4, never
/// a panic (tracing-subscriber itself would `eprintln!` the error).
struct StderrLog;

impl io::Write for StderrLog {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if let Err(e) = io::stderr().lock().write_all(buf) {
            output::record(Stream::Stderr, e);
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}
