//! A progress bar on a terminal (indicatif draws nothing when stderr is not a terminal).

use indicatif::{ProgressBar, ProgressStyle};

use crate::run::Progress;

/// The tool's one bar style (`prefix` before the message), hidden unless `show`.
pub fn styled(show: bool, prefix: &str) -> ProgressBar {
    let bar = if show {
        ProgressBar::new(1)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{prefix}{{msg}} [{{bar:40}}] {{percent:>3}}% {{elapsed_precise}} eta {{eta}}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar
}

/// A progress bar over the steps of one run, cleared when dropped.
pub struct Bar(ProgressBar);

impl Bar {
    /// A bar with a label, hidden unless `show`.
    pub fn new(label: &str, show: bool) -> Self {
        let bar = styled(show, "");
        bar.set_message(label.to_string());
        Bar(bar)
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Progress for Bar {
    fn advance(&mut self, done: u64, total: u64) {
        self.0.set_length(total);
        self.0.set_position(done);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
