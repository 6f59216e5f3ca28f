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

/// One bar over the runs of an ensemble (they run in parallel): each seed reports to its own
/// [`SeedBar`], the bar shows their sum.
#[derive(Clone)]
pub struct EnsembleBar {
    bar: ProgressBar,
    parts: std::sync::Arc<std::sync::Mutex<Vec<(u64, u64)>>>,
}

impl EnsembleBar {
    /// A bar for `seeds` runs with a label, hidden unless `show`.
    pub fn new(label: &str, seeds: usize, show: bool) -> Self {
        let bar = styled(show, "");
        bar.set_message(label.to_string());
        EnsembleBar {
            bar,
            parts: std::sync::Arc::new(std::sync::Mutex::new(vec![(0, 1); seeds.max(1)])),
        }
    }

    /// The sink of the `k`-th seed.
    pub fn seed(&self, k: usize) -> Box<dyn Progress + Send> {
        Box::new(SeedBar {
            whole: self.clone(),
            k,
        })
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// One seed's share of an [`EnsembleBar`].
pub struct SeedBar {
    whole: EnsembleBar,
    k: usize,
}

impl Progress for SeedBar {
    fn advance(&mut self, done: u64, total: u64) {
        if let Ok(mut p) = self.whole.parts.lock() {
            if let Some(slot) = p.get_mut(self.k) {
                *slot = (done, total);
            }
            let (d, t) = p.iter().fold((0, 0), |(d, t), &(a, b)| (d + a, t + b));
            self.whole.bar.set_length(t);
            self.whole.bar.set_position(d);
            if d >= t {
                self.whole.bar.finish_and_clear();
            }
        }
    }
}
