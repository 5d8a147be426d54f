//! Progress on stderr (indicatif), shared by `symdyn sweep`, `analyze`, `derive` and `check`.
//!
//! indicatif draws only when stderr is a terminal, so a redirected or piped stderr gets no
//! bars; `--quiet` hides them too.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::Duration;

/// A bar of `len` steps on stderr, `template` in indicatif's syntax; hidden if `quiet`.
pub fn bar(len: u64, quiet: bool, template: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// A spinner on stderr that shows the running stage (its message) and the time spent in
/// it, ticking by itself; hidden if `quiet`.
pub fn spinner(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    b.enable_steady_tick(Duration::from_millis(120));
    b
}

/// A [`spinner`] that clears itself when dropped, so that an early return (an error) leaves
/// no spinner line above the error message.
pub struct Transient(pub ProgressBar);

impl Transient {
    /// A spinner showing `stage`; hidden if `quiet`.
    pub fn new(stage: &str, quiet: bool) -> Self {
        let s = spinner(quiet);
        s.set_message(stage.to_string());
        Transient(s)
    }

    /// Shows `stage` instead, its time counted from now.
    pub fn stage(&self, stage: &str) {
        self.0.set_message(stage.to_string());
        self.0.reset_elapsed();
    }
}

impl Drop for Transient {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
