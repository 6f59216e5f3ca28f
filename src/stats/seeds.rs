//! Independent runs (seeds): the spread across them and the ensemble mean.

use super::{
    check, check_pair, finite, mean, std_error_iid, t_quantile, Result, StatsError, ONE_SIGMA,
};

/// Combination of a few independent estimates (e.g. one per random seed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedSpread {
    /// Plain mean of the estimates.
    pub mean: f64,
    /// Scatter-based standard error `sqrt(s²/k)` (`None` for a single estimate).
    pub scatter_err: Option<f64>,
    /// Propagated error `sqrt(Σ σ_i²)/k` from the individual errors (`None` if not given).
    pub propagated_err: Option<f64>,
    /// Number of estimates `k`.
    pub n: usize,
}

impl SeedSpread {
    /// The more conservative of the two errors (scatter-based error if errors were not given,
    /// propagated error for a single estimate). `None` only for one estimate without error.
    pub fn err(&self) -> Option<f64> {
        match (self.scatter_err, self.propagated_err) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }

    /// Ratio of scatter to propagated error; ≫ 1 means the individual errors are
    /// underestimated (or the seeds disagree systematically).
    pub fn consistency(&self) -> Option<f64> {
        match (self.scatter_err, self.propagated_err) {
            (Some(a), Some(b)) if b > 0.0 => Some(a / b),
            _ => None,
        }
    }
}

/// Combine `k` independent estimates `v_i` (with optional 1-σ errors `σ_i ≥ 0`) by their plain
/// mean — seeds are runs of equal length, and inverse-variance weights built from noisy error
/// estimates would bias the result. Reports both the scatter-based error `sqrt(s²/k)`
/// (honest but itself uncertain by ≈ `1/sqrt(2(k−1))` for small `k`) and the propagated error
/// `sqrt(Σ σ_i²)/k`. Needs `k ≥ 1`.
pub fn combine_seeds(values: &[f64], errors: Option<&[f64]>) -> Result<SeedSpread> {
    check(values, 1)?;
    let propagated_err = match errors {
        Some(e) => {
            check_pair(values, e, 1)?;
            if e.iter().any(|&v| v < 0.0) {
                return Err(StatsError::NonPositive("error (must be ≥ 0)"));
            }
            let s: f64 = e.iter().map(|v| v * v).sum();
            Some(finite(
                s.sqrt() / values.len() as f64,
                "propagated error overflows",
            )?)
        }
        None => None,
    };
    let scatter_err = if values.len() >= 2 {
        Some(std_error_iid(values)?)
    } else {
        None
    };
    Ok(SeedSpread {
        mean: mean(values)?,
        scatter_err,
        propagated_err,
        n: values.len(),
    })
}

/// The mean of `k` independent runs (seeds) and its error in two parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnsembleMean {
    /// Plain mean of the runs' values.
    pub mean: f64,
    /// The error of the mean from the runs' own (within-run) errors, `sqrt(Σ σ_i²)/k`.
    pub stderr_within: Option<f64>,
    /// The error of the mean from the scatter between the runs, t-scaled to a 68 % interval:
    /// `t(k − 1) · s/√k` (`None` for one run).
    pub stderr_seeds: Option<f64>,
    /// The stated error: `max(stderr_seeds, stderr_within)` (see [`ensemble_mean`]).
    pub stderr: Option<f64>,
    /// `(s/√k) / stderr_within`, the plain scatter over the within-run error: ≈ 1 when the runs'
    /// own errors explain their spread, ≫ 1 when the state depends on the initial bed.
    pub ratio: Option<f64>,
    /// Runs.
    pub n: usize,
}

impl EnsembleMean {
    /// Which part sets the stated error: `"seeds"` or `"run"` (`None` with no error).
    pub fn dominated_by(&self) -> Option<&'static str> {
        dominated_by(self.stderr_seeds, self.stderr_within)
    }
}

/// Which part of an ensemble's error is the larger: `"seeds"` (the spread between the runs) or
/// `"run"` (the runs' own errors); `None` with neither.
pub fn dominated_by(stderr_seeds: Option<f64>, stderr_within: Option<f64>) -> Option<&'static str> {
    match (stderr_seeds, stderr_within) {
        (Some(s), Some(w)) => Some(if s >= w { "seeds" } else { "run" }),
        (Some(_), None) => Some("seeds"),
        (None, Some(_)) => Some("run"),
        (None, None) => None,
    }
}

/// Combines `k` independent runs (one per seed): the value is their plain mean (runs of equal
/// length; weights from noisy error estimates would bias it). The error has two parts:
///
/// * **between seeds**: each run's value scatters by `σ_seed² + σ_i²` (the bed's own variation
///   plus the run's noise), so `s/√k` estimates the whole error of the mean; with few seeds it
///   rests on `k − 1` degrees of freedom, so it is scaled by Student's `t(k − 1)` at 84.13 %
///   to give a 68 % interval (1.84 for 2 seeds, 1.32 for 3);
/// * **within runs**: `sqrt(Σ σ_i²)/k` from the runs' correlated errors, a floor (the mean of
///   the runs cannot be more precise than its runs).
///
/// The stated error is the larger of the two, not their quadrature sum: the scatter already
/// contains the runs' noise, and adding it again would overstate the error by up to √2 when
/// the seeds agree. Needs `k ≥ 1`; errors, if given, must be ≥ 0 and one per value.
pub fn ensemble_mean(values: &[f64], errors: Option<&[f64]>) -> Result<EnsembleMean> {
    let s = combine_seeds(values, errors)?;
    let k = values.len();
    let stderr_seeds = match s.scatter_err {
        Some(e) => Some(e * t_quantile(ONE_SIGMA, (k - 1) as f64)?),
        None => None,
    };
    let stderr = match (stderr_seeds, s.propagated_err) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    Ok(EnsembleMean {
        mean: s.mean,
        stderr_within: s.propagated_err,
        stderr_seeds,
        stderr,
        ratio: s.consistency(),
        n: k,
    })
}
