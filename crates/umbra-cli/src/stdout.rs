//! Standard output that a reader closing early (`umbra render … | head -1`) does not turn into
//! a panic: once a write fails (a broken pipe), later lines are dropped and the command
//! carries on quietly, its files still written and its exit status unchanged.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once standard output could not be written.
static CLOSED: AtomicBool = AtomicBool::new(false);

/// Prints `args` and a newline on standard output, or nothing once it is closed.
pub fn line(args: std::fmt::Arguments) {
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    let written = out
        .write_fmt(args)
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    if written.is_err() {
        CLOSED.store(true, Ordering::Relaxed);
    }
}
