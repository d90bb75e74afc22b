//! Standard output, written so that a reader that goes away ends the run quietly.
//!
//! `objloc demo | head -3` closes the pipe after three lines. `println!` then panics with
//! "failed printing to stdout: Broken pipe" (Rust ignores SIGPIPE, and `unsafe_code` is
//! forbidden, so it cannot be reset). Every result line goes through [`write_fmt`] instead,
//! by `outln!` and `out!`: a closed pipe exits with status 0 and says nothing — the reader
//! had what it wanted — and any other write error (a full disk under `> file`) is one line on
//! standard error and exit status 1.
//!
//! `cmd/mod.rs` also routes the `println!` and `print!` of every module through here, so a
//! line printed with the standard macros cannot bring the panic back.

use std::fmt;
use std::io::{self, Write};

/// Writes `args` to standard output; a closed pipe ends the process with status 0.
pub fn write_fmt(args: fmt::Arguments<'_>) {
    if let Err(e) = io::stdout().lock().write_fmt(args) {
        closed(&e);
    }
}

/// Flushes standard output (what `print!` left without a newline), like [`write_fmt`] on error.
pub fn flush() {
    if let Err(e) = io::stdout().lock().flush() {
        closed(&e);
    }
}

/// Ends the process after a failed write to standard output.
fn closed(e: &io::Error) -> ! {
    if e.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
    eprintln!("objloc: error: writing standard output: {e}");
    std::process::exit(1);
}

/// `println!` to standard output through [`write_fmt`].
macro_rules! outln {
    () => {
        $crate::cmd::out::write_fmt(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cmd::out::write_fmt(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` to standard output through [`write_fmt`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cmd::out::write_fmt(format_args!($($arg)*))
    };
}
