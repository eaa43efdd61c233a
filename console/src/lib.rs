//! What the stack's commands write for people on a terminal: the lines of [`outln!`], [`out!`]
//! and [`errln!`], which go on when their stream is closed (a run is never cut short, or made to
//! panic, by where its lines go), and [`progress::Progress`], the bar a lockstep run, a report
//! or a campaign shows while it works (only on a terminal, only once it has lasted).

pub mod progress;

/// `println!` that goes on when standard output is closed (`auv run ... | head -1`, a reader
/// that went away): a run is never cut short, or made to panic, by where its lines go.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `print!` that goes on when standard output is closed, as [`outln!`].
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($arg)*);
    }};
}

/// `eprintln!` that goes on when standard error is closed, as [`outln!`].
#[macro_export]
macro_rules! errln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
