//! Fidelity: how hard a run works for its `b`. A preset (`draft`, `standard`, `final`) or an
//! explicit tolerance on the relative statistical error of `b` (`b_stderr / b`). With a
//! tolerance, a run keeps averaging cycles after `cycles_avg` (continuing the same simulation)
//! until the error is below it or a budget is spent, and says which happened ([`StopReason`]).
//!
//! | preset     | tolerance on b | steps per contact |
//! |------------|----------------|-------------------|
//! | `draft`    | 10 %           | 35                |
//! | `standard` | 5 %            | 50                |
//! | `final`    | 2 %            | 100               |
//!
//! In a design file, `tolerance` and `steps_per_contact` given beside `fidelity` win over the
//! preset's. On the command line, `--fidelity` replaces the file's fidelity, tolerance and steps
//! per contact; `--tolerance` then replaces the tolerance.

use serde::{Deserialize, Serialize};

use crate::config::design::RunSettings;

/// Default budget of averaged cycles with a tolerance, in multiples of `cycles_avg`.
pub const DEFAULT_MAX_CYCLES_FACTOR: usize = 8;

/// A fidelity preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fidelity {
    /// Quick look: 10 % on `b`, 35 steps per contact.
    Draft,
    /// Default quality: 5 % on `b`, 50 steps per contact.
    Standard,
    /// For the record: 2 % on `b`, 100 steps per contact.
    Final,
}

impl Fidelity {
    /// The name as written in a design file.
    pub fn as_str(self) -> &'static str {
        match self {
            Fidelity::Draft => "draft",
            Fidelity::Standard => "standard",
            Fidelity::Final => "final",
        }
    }

    /// Relative error of `b` the preset aims at.
    pub fn tolerance(self) -> f64 {
        match self {
            Fidelity::Draft => 0.10,
            Fidelity::Standard => 0.05,
            Fidelity::Final => 0.02,
        }
    }

    /// Time steps per contact of the preset.
    pub fn steps_per_contact(self) -> f64 {
        match self {
            Fidelity::Draft => 35.0,
            Fidelity::Standard => 50.0,
            Fidelity::Final => 100.0,
        }
    }

    /// Parses a preset name (for the command line).
    pub fn parse(text: &str) -> Result<Fidelity, String> {
        match text.trim() {
            "draft" => Ok(Fidelity::Draft),
            "standard" => Ok(Fidelity::Standard),
            "final" => Ok(Fidelity::Final),
            other => Err(format!(
                "--fidelity {other:?}: give draft (10 % on b, 35 steps per contact), standard (5 %, 50) or final (2 %, 100)"
            )),
        }
    }
}

/// Why the averaging of a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// No tolerance: exactly `cycles_avg` cycles were averaged.
    CyclesAvg,
    /// The relative error of `b` fell below the tolerance.
    ToleranceMet,
    /// The budget of averaged cycles (`run.max_cycles`) was spent first.
    MaxCycles,
    /// The wall-clock budget (`run.max_wall_time`) was spent first.
    MaxWallTime,
    /// Another cycle would exceed the step budget (`run.max_steps`).
    MaxSteps,
}

impl StopReason {
    /// The name used in JSON and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::CyclesAvg => "cycles_avg",
            StopReason::ToleranceMet => "tolerance_met",
            StopReason::MaxCycles => "max_cycles",
            StopReason::MaxWallTime => "max_wall_time",
            StopReason::MaxSteps => "max_steps",
        }
    }

    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::CyclesAvg => "averaged the cycles_avg cycles (no tolerance set)",
            StopReason::ToleranceMet => "the relative error of b fell below the tolerance",
            StopReason::MaxCycles => {
                "budget of averaged cycles (run.max_cycles) spent before the tolerance was met"
            }
            StopReason::MaxWallTime => {
                "wall-time budget (run.max_wall_time) spent before the tolerance was met"
            }
            StopReason::MaxSteps => {
                "step budget (run.max_steps) spent before the tolerance was met"
            }
        }
    }
}

/// Applies command-line fidelity settings to validated run settings: `fidelity` replaces the
/// tolerance and steps per contact by the preset's, then `tolerance` replaces the tolerance.
/// `tolerance` must be a fraction in (0, 1) (see `cli::convergence::parse_tolerance`).
pub fn apply_cli(run: &mut RunSettings, fidelity: Option<Fidelity>, tolerance: Option<f64>) {
    if let Some(f) = fidelity {
        run.fidelity = Some(f);
        run.tolerance = Some(f.tolerance());
        run.steps_per_contact = f.steps_per_contact();
    }
    if let Some(t) = tolerance {
        run.tolerance = Some(t);
    }
}

/// How many more cycles to average: the `1/sqrt(n)` law predicts `n (r/tol)²` in all; at least
/// one more, at most doubling what is there (the error estimate itself is noisy), within `room`.
pub fn next_batch(measured: usize, rel_error: f64, tolerance: f64, room: usize) -> usize {
    let n = measured.max(1) as f64;
    let predicted = if rel_error.is_finite() {
        (1.1 * n * (rel_error / tolerance).powi(2)).ceil() - n
    } else {
        n
    };
    (predicted.max(1.0).min(n) as usize).clamp(1, room.max(1))
}
