//! Correlated data: the integrated autocorrelation time and the error of a mean (the default).
//!
//! # Which correlated-error estimator is the default
//!
//! The simulation produces one value of each measured quantity per driving cycle, and
//! production runs are short: 10 to 100 cycles. Two classical estimators of the error of a
//! mean of correlated data are provided:
//!
//! * [`tau_int`] / [`std_error_correlated`] — the windowed autocorrelation sum (Sokal's
//!   self-consistent window, A. D. Sokal, *Monte Carlo Methods in Statistical Mechanics:
//!   Foundations and New Algorithms*, Cargèse lectures 1996, §3; N. Madras & A. D. Sokal,
//!   J. Stat. Phys. 50, 109 (1988)), with an explicit correction for the bias caused by
//!   subtracting the sample mean (derived below). **This is the default.**
//! * [`blocking`] — the Flyvbjerg–Petersen renormalisation-group blocking
//!   (H. Flyvbjerg & H. G. Petersen, J. Chem. Phys. 91, 461 (1989)).
//!
//! [`blocking`]: super::blocking()
//!
//! Blocking needs block lengths several times `τ_int` *and* many blocks at that length before
//! its plateau is visible; with 30 points there are only four levels (30, 15, 7, 3 blocks) and
//! the plateau is buried in noise (relative error of the error ≈ `1/sqrt(2 (n_b − 1))`). The
//! windowed estimator uses every lag of the raw series, is defined for any `n ≥ 4`, and with
//! the mean-subtraction correction is nearly unbiased already at `n = 30` (see the tests on
//! AR(1) series). Blocking stays available as a cross-check for long series.
//!
//! # Mean-subtraction bias and its correction
//!
//! With `d_i = x_i − x̄` and the autocovariance estimate `C(t) = (1/n) Σ_{i=1}^{n−t} d_i d_{i+t}`,
//! one has, for `n ≫ τ_int`, `E[d_i d_j] ≈ γ(i−j) − V`, where `V = Var(x̄)`. Hence
//! `E[C(t)] ≈ (1 − t/n) (γ(t) − V)` and the windowed sum
//! `S_M = C(0) + 2 Σ_{t=1}^{M} C(t)` satisfies, once the window `M` covers the correlations,
//! `E[S_M] ≈ n V − V (2M + 1 − M(M+1)/n)` (because `n V = Σ_{|t|<n} (1 − |t|/n) γ(t)`). So
//!
//! ```text
//! V̂(M) = S_M / (n − (2M + 1) + M(M + 1)/n),      τ̂_int(M) = n V̂(M) / (2 s²).
//! ```
//!
//! For `M = 0` this reduces exactly to `V̂ = s²/n`, `τ̂ = 1/2`. The naive estimator
//! `S_M / C(0) / 2` is biased low by a relative amount ≈ `(2M + 1)/n`, i.e. by 30–70 % at
//! `n = 30` — which is why the correction matters here.
//!
//! # Window
//!
//! The window `M` is the smallest `M ≥ 1` with `M ≥ c · τ̂_int(M)` (Sokal's self-consistent
//! window, `c =` [`SOKAL_C`] `= 5`), capped at `M ≤ n/4` so that the correction denominator
//! stays large. Estimates are floored at `τ_int = 1/2`: for the positively correlated series
//! produced by a simulation a smaller value is noise, and flooring keeps errors conservative.
//! Geyer's initial positive sequence is available through [`tau_int_with`].
//!
//! # Calibration (AR(1), 4000 replicas; root-mean-square estimated error / true spread)
//!
//! | `n`  | `φ = 0` | `φ = 0.6` (τ = 2) | `φ = 0.8` (τ = 4.5) | blocking `φ = 0` | blocking `φ = 0.6` |
//! |------|---------|-------------------|---------------------|------------------|--------------------|
//! | 30   | 1.15    | 1.00              | 0.86                | 1.00             | 0.61               |
//! | 100  | 1.07    | 1.09              | 1.05                | 1.00             | 0.74               |
//!
//! The excess at `φ = 0` is the price of the floor. When `n` is only a few times `τ_int`
//! (`φ = 0.8` at `n = 30`, `φ ≥ 0.6` at `n = 10`) every estimator underestimates; the flag
//! [`TauInt::window_capped`] then often reports it.

use std::fmt;

use crate::format;

use super::{check, finite, mean, variance, Result, StatsError};

/// Sokal's window constant `c` (window `M ≥ c τ_int`).
pub const SOKAL_C: f64 = 5.0;

/// Normalised autocorrelation function `ρ(t) = C(t)/C(0)` for `t = 0..=max_lag`
/// (clamped to `n − 1`), with `C(t) = (1/n) Σ_{i=1}^{n−t} (x_i − x̄)(x_{i+t} − x̄)`
/// (the usual biased, positive-definite estimator; no mean-subtraction correction).
/// Needs `n ≥ 2` and a non-constant series.
pub fn autocorrelation(x: &[f64], max_lag: usize) -> Result<Vec<f64>> {
    check(x, 2)?;
    let d = centred(x)?;
    let c0 = autocov(&d, 0);
    if c0 <= 0.0 {
        return Err(StatsError::Degenerate(
            "constant series has no autocorrelation",
        ));
    }
    let max_lag = max_lag.min(x.len() - 1);
    Ok((0..=max_lag).map(|t| autocov(&d, t) / c0).collect())
}

pub(super) fn centred(x: &[f64]) -> Result<Vec<f64>> {
    let m = mean(x)?;
    Ok(x.iter().map(|v| v - m).collect())
}

/// `C(t) = (1/n) Σ d_i d_{i+t}` on a centred series.
pub(super) fn autocov(d: &[f64], t: usize) -> f64 {
    let n = d.len();
    if t >= n {
        return 0.0;
    }
    d[..n - t]
        .iter()
        .zip(&d[t..])
        .map(|(a, b)| a * b)
        .sum::<f64>()
        / n as f64
}

/// How the summation window of the autocorrelation function is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Window {
    /// Sokal's self-consistent window: smallest `M` with `M ≥ c τ̂_int(M)`.
    Sokal { c: f64 },
    /// Geyer's initial positive sequence (C. J. Geyer, Stat. Sci. 7, 473 (1992)): sum the pair
    /// sums `Γ_k = C(2k) + C(2k+1)` up to (excluding) the first `Γ_k ≤ 0`, i.e. `M = 2K − 1`.
    GeyerIps,
    /// A fixed window `M` (clamped to the allowed range).
    Fixed(usize),
}

impl Default for Window {
    fn default() -> Self {
        Window::Sokal { c: SOKAL_C }
    }
}

/// Result of an integrated-autocorrelation-time estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TauInt {
    /// `τ_int` (Sokal's convention, ≥ 1/2 after flooring).
    pub tau: f64,
    /// Summation window `M` actually used (largest lag included).
    pub window: usize,
    /// Number of data points.
    pub n: usize,
    /// `true` when the window hit its cap `n/4` before becoming self-consistent (or, for
    /// Geyer's rule, before the pair sums turned non-positive): the series is too short for
    /// its correlations and `tau` is probably an underestimate.
    pub window_capped: bool,
    /// `true` when the raw estimate was below 1/2 and was floored to 1/2.
    pub floored: bool,
}

/// Largest window allowed for a series of length `n`.
fn max_window(n: usize) -> usize {
    (n / 4).max(1)
}

/// Bias-corrected `τ̂_int(M)` from the windowed sum `S_M` (see the module docs).
fn tau_from_window_sum(s_m: f64, c0: f64, n: usize, m: usize) -> f64 {
    let nf = n as f64;
    let mf = m as f64;
    let denom = nf - (2.0 * mf + 1.0) + mf * (mf + 1.0) / nf;
    // Var(x̄) = S_M / denom;  s² = n C(0)/(n − 1);  τ = n Var / (2 s²).
    let var_mean = s_m / denom;
    let s2 = nf * c0 / (nf - 1.0);
    nf * var_mean / (2.0 * s2)
}

/// Integrated autocorrelation time with the default window (Sokal, `c = 5`) and the
/// mean-subtraction bias correction described in the module docs. Needs `n ≥ 4` and a
/// non-constant series.
pub fn tau_int(x: &[f64]) -> Result<TauInt> {
    tau_int_with(x, Window::default())
}

/// Integrated autocorrelation time with an explicit window rule. See [`tau_int`].
pub fn tau_int_with(x: &[f64], window: Window) -> Result<TauInt> {
    check(x, 4)?;
    let n = x.len();
    let d = centred(x)?;
    let c0 = autocov(&d, 0);
    if c0 <= 0.0 {
        return Err(StatsError::Degenerate("constant series: τ_int undefined"));
    }
    let m_max = max_window(n);
    let (m, s_m, capped) = match window {
        Window::Fixed(m) => {
            let m = m.min(m_max);
            let s: f64 = c0 + 2.0 * (1..=m).map(|t| autocov(&d, t)).sum::<f64>();
            (m, s, false)
        }
        Window::Sokal { c } => {
            if !(c.is_finite() && c > 0.0) {
                return Err(StatsError::NonPositive("Sokal window constant c"));
            }
            let mut s = c0;
            let mut found = None;
            for m in 1..=m_max {
                s += 2.0 * autocov(&d, m);
                let tau = tau_from_window_sum(s, c0, n, m);
                if m as f64 >= c * tau {
                    found = Some((m, s));
                    break;
                }
            }
            match found {
                Some((m, s)) => (m, s, false),
                None => (m_max, s, true),
            }
        }
        Window::GeyerIps => {
            // S_M = 2 Σ_{k<K} Γ_k − C(0), M = 2K − 1.
            let mut sum_gamma = 0.0;
            let mut k = 0usize;
            let mut capped = true;
            while 2 * k < m_max {
                let g = autocov(&d, 2 * k) + autocov(&d, 2 * k + 1);
                if g <= 0.0 {
                    capped = false;
                    break;
                }
                sum_gamma += g;
                k += 1;
            }
            if k == 0 {
                (0, c0, false)
            } else {
                (2 * k - 1, 2.0 * sum_gamma - c0, capped)
            }
        }
    };
    let raw = tau_from_window_sum(s_m, c0, n, m);
    let raw = finite(raw, "τ_int estimate is not finite")?;
    let floored = raw < 0.5;
    Ok(TauInt {
        tau: raw.max(0.5),
        window: m,
        n,
        window_capped: capped,
        floored,
    })
}

/// Standard error of the mean of a correlated series,
/// `sqrt(s²/n · 2 τ_int)`, with `τ_int` from [`tau_int`] (default window). This is the default
/// error estimate of the crate. Needs `n ≥ 4`; a constant series has error 0.
pub fn std_error_correlated(x: &[f64]) -> Result<f64> {
    Ok(mean_with_error(x)?.stderr)
}

/// Mean of a (possibly correlated) series with its error: `{ mean, stderr, tau_int, n }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Sample mean.
    pub mean: f64,
    /// Standard error of the mean, `sqrt(s²/n · 2τ_int)`.
    pub stderr: f64,
    /// Integrated autocorrelation time used (1/2 = uncorrelated).
    pub tau_int: f64,
    /// Number of data points.
    pub n: usize,
}

impl Summary {
    /// `mean ± stderr` rounded by [`format::with_error`].
    pub fn formatted(&self) -> String {
        format::with_error(self.mean, self.stderr)
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.formatted())
    }
}

/// Mean, correlated standard error and `τ_int` of a series (default estimator). Needs `n ≥ 4`.
/// A constant series gives `stderr = 0`, `tau_int = 0.5`.
pub fn mean_with_error(x: &[f64]) -> Result<Summary> {
    check(x, 4)?;
    let m = mean(x)?;
    let s2 = variance(x)?;
    if s2 == 0.0 {
        return Ok(Summary {
            mean: m,
            stderr: 0.0,
            tau_int: 0.5,
            n: x.len(),
        });
    }
    let t = tau_int(x)?;
    let se = (s2 / x.len() as f64 * 2.0 * t.tau).sqrt();
    Ok(Summary {
        mean: m,
        stderr: finite(se, "standard error overflows")?,
        tau_int: t.tau,
        n: x.len(),
    })
}
