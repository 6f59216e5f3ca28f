//! Statistics shared by all layers: errors of means from correlated series, ratio estimators,
//! drift tests and least-squares fits (`value ± error` is formatted by [`crate::format`]).
//!
//! Everything here is a pure function on slices of `f64`. Empty, too short, non-finite or
//! degenerate input is reported as a [`StatsError`]; no function returns NaN silently and none
//! panics on bad data.
//!
//! # Conventions
//!
//! * `variance` is the unbiased sample variance `s² = Σ (x_i − x̄)² / (n − 1)`.
//! * The **integrated autocorrelation time** follows Sokal's convention
//!   `τ_int = 1/2 + Σ_{t≥1} ρ(t)`, so that `τ_int = 1/2` for uncorrelated data and the
//!   variance of the mean of `n` correlated samples is `Var(x̄) ≈ (s²/n) · 2τ_int`.
//!   For an AR(1) series `x_k = φ x_{k−1} + ε_k`, `τ_int = (1 + φ) / (2 (1 − φ))`.
//! * Standard errors are one standard deviation (≈ 68 % coverage for Gaussian estimates).
//!
//! One file an estimator family: `correlated` (autocorrelation time, the default error of a
//! mean), `blocking`, `ratio`, `drift` (drift test, start-up transient), `fit` (least
//! squares), `kriging` (Gaussian-process interpolation of a fit's residuals), `seeds` (spread
//! across seeds, ensembles) and `student` (Student's t).

mod blocking;
mod correlated;
mod drift;
mod fit;
pub mod kriging;
pub mod plain;
mod ratio;
mod seeds;
mod student;

pub use blocking::{blocking, BlockLevel, Blocking};
pub use correlated::{
    autocorrelation, mean_with_error, std_error_correlated, tau_int, tau_int_with, Summary, TauInt,
    Window, SOKAL_C,
};
pub use drift::{drift_test, is_drifting, mser, DriftTest, Mser, MSER_MIN_POINTS};
pub use fit::{
    fit_power_law, fit_proportional_log, fit_proportional_log_with, linear_fit, LinearFit,
    PowerLawFit, ProportionalFit,
};
pub use ratio::{ratio_estimate, RatioEstimate};
pub use seeds::{combine_seeds, dominated_by, ensemble_mean, EnsembleMean, SeedSpread};
pub use student::{t_quantile, ONE_SIGMA};

/// Why a statistic could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// Fewer data points than the statistic needs.
    #[error("need at least {needed} data points, got {got}")]
    TooFewPoints { needed: usize, got: usize },
    /// Input contains NaN or ±∞.
    #[error("input contains a non-finite value (NaN or infinity)")]
    NonFinite,
    /// Paired inputs have different lengths.
    #[error("paired inputs have different lengths ({0} vs {1})")]
    LengthMismatch(usize, usize),
    /// An input that must be strictly positive is not (e.g. a value to be logged, an error).
    #[error("{0} must be strictly positive")]
    NonPositive(&'static str),
    /// The data do not determine the statistic (zero variance of x in a fit, zero mean, …).
    #[error("degenerate input: {0}")]
    Degenerate(&'static str),
}

/// Result type of this module.
pub type Result<T> = std::result::Result<T, StatsError>;

// ---------------------------------------------------------------------------------------------
// Input checks
// ---------------------------------------------------------------------------------------------

pub(super) fn check(x: &[f64], needed: usize) -> Result<()> {
    if x.len() < needed {
        return Err(StatsError::TooFewPoints {
            needed,
            got: x.len(),
        });
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite);
    }
    Ok(())
}

pub(super) fn check_pair(a: &[f64], b: &[f64], needed: usize) -> Result<()> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch(a.len(), b.len()));
    }
    check(a, needed)?;
    check(b, needed)
}

pub(super) fn finite(v: f64, what: &'static str) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(StatsError::Degenerate(what))
    }
}

// ---------------------------------------------------------------------------------------------
// Basic moments
// ---------------------------------------------------------------------------------------------

/// Arithmetic mean `x̄ = Σ x_i / n`. Needs `n ≥ 1` finite values.
pub fn mean(x: &[f64]) -> Result<f64> {
    check(x, 1)?;
    // Two-pass (shifted) sum for accuracy when |x̄| ≫ spread.
    let shift = x[0];
    let s: f64 = x.iter().map(|v| v - shift).sum();
    finite(shift + s / x.len() as f64, "mean overflows")
}

/// Unbiased sample variance `s² = Σ (x_i − x̄)² / (n − 1)`. Needs `n ≥ 2`.
pub fn variance(x: &[f64]) -> Result<f64> {
    check(x, 2)?;
    let m = mean(x)?;
    let ss: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
    finite(ss / (x.len() - 1) as f64, "variance overflows")
}

/// Standard error of the mean for independent data, `sqrt(s² / n)`. Needs `n ≥ 2`.
pub fn std_error_iid(x: &[f64]) -> Result<f64> {
    Ok((variance(x)? / x.len() as f64).sqrt())
}
// ---------------------------------------------------------------------------------------------
// Relative error
// ---------------------------------------------------------------------------------------------

/// Relative deviation `(a − reference) / |reference|`. Errors if `reference` is zero or
/// either argument is not finite.
pub fn relative_error(a: f64, reference: f64) -> Result<f64> {
    if !a.is_finite() || !reference.is_finite() {
        return Err(StatsError::NonFinite);
    }
    if reference == 0.0 {
        return Err(StatsError::Degenerate("reference is zero"));
    }
    finite(
        (a - reference) / reference.abs(),
        "relative error overflows",
    )
}
