//! Why the design job failed.

use crate::run::RunError;

/// Why the job failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The job cannot be done as asked (settings, an added-mass budget no point meets); raised
    /// before any simulation.
    #[error("{0}")]
    BadInput(String),
    /// A run was refused before it started or stopped by a guard.
    #[error("{label}: {source}")]
    Run {
        /// Which run.
        label: String,
        /// Why it was refused or stopped.
        source: RunError,
    },
    /// The tuner failed for a reason of its own.
    #[error("tuner: {0}")]
    Tune(String),
}
