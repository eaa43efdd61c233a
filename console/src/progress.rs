//! [`Progress`]: a progress bar on standard error for work that lasts, shown only once it has
//! lasted [`SHOW_AFTER`] and only when standard error is a terminal (tests and CI see none).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Work that ends sooner than this shows no bar.
pub const SHOW_AFTER: Duration = Duration::from_secs(1);

/// A bar of `total` units, hidden until it is worth showing; cleared when dropped.
pub struct Progress {
    bar: ProgressBar,
    started: Instant,
    /// Whether the bar may ever be drawn (standard error is a terminal).
    may_show: bool,
    shown: bool,
}

impl Progress {
    /// A bar for `total` units of what `unit` names ("cycles", "%"), headed by `message`.
    pub fn new(total: u64, message: &str, unit: &str) -> Progress {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        let template = format!("{{msg}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}} left)");
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(message.to_string());
        Progress {
            bar,
            started: Instant::now(),
            may_show: std::io::stderr().is_terminal(),
            shown: false,
        }
    }

    /// Says what is being done.
    pub fn set_message(&self, message: &str) {
        self.bar.set_message(message.to_string());
    }

    /// Sets the units done; draws the bar once the work has lasted [`SHOW_AFTER`].
    pub fn set(&mut self, done: u64) {
        self.bar.set_position(done);
        if self.may_show && !self.shown && self.started.elapsed() >= SHOW_AFTER {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
            self.shown = true;
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}
