//! Errors of the core. A numerical blow-up is an error with step, time, grain and cause.

use thiserror::Error;

/// Why the core refused or stopped a run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// The run became numerically unstable or left the model's range; nothing is measured.
    #[error("run stopped at step {step} (t = {time:.6} s), grain {grain}: {cause}. {advice}")]
    Unstable {
        /// Step at which it was detected.
        step: u64,
        /// Time [s].
        time: f64,
        /// Grain concerned (its stable id, `Particles::id`).
        grain: usize,
        /// What went wrong.
        cause: String,
        /// What to change.
        advice: String,
    },
    /// The requested settings cannot run stably; refused before the run starts.
    #[error("{0}")]
    Refused(String),
}
