//! Fidelity: how hard a run works for its `b`. A preset (`draft`, `standard`, `final`) or an
//! explicit tolerance on the relative statistical error of `b` (`b_stderr / b`). With a
//! tolerance, a run keeps averaging cycles after `cycles_avg` (continuing the same simulation)
//! until the error is below it or a budget is spent, and says which happened
//! ([`crate::run::StopReason`]).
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

    /// Parses a preset name (for the command line); the error says what is allowed.
    pub fn parse(text: &str) -> Result<Fidelity, String> {
        match text.trim() {
            "draft" => Ok(Fidelity::Draft),
            "standard" => Ok(Fidelity::Standard),
            "final" => Ok(Fidelity::Final),
            _ => Err(
                "give draft (10 % on b, 35 steps per contact), standard (5 %, 50) or final (2 %, 100)"
                    .into(),
            ),
        }
    }
}
