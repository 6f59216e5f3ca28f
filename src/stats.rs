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
//! Blocking needs block lengths several times `τ_int` *and* many blocks at that length before
//! its plateau is visible; with 30 points there are only four levels (30, 15, 7, 3 blocks) and
//! the plateau is buried in noise (relative error of the error ≈ `1/sqrt(2 (n_b − 1))`). The
//! windowed estimator uses every lag of the raw series, is defined for any `n ≥ 4`, and with
//! the mean-subtraction correction is nearly unbiased already at `n = 30` (see the tests on
//! AR(1) series). Blocking stays available as a cross-check for long series.
//!
//! ## Mean-subtraction bias and its correction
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
//! ## Window
//!
//! The window `M` is the smallest `M ≥ 1` with `M ≥ c · τ̂_int(M)` (Sokal's self-consistent
//! window, `c =` [`SOKAL_C`] `= 5`), capped at `M ≤ n/4` so that the correction denominator
//! stays large. Estimates are floored at `τ_int = 1/2`: for the positively correlated series
//! produced by a simulation a smaller value is noise, and flooring keeps errors conservative.
//! Geyer's initial positive sequence is available through [`tau_int_with`].
//!
//! ## Calibration (AR(1), 4000 replicas; root-mean-square estimated error / true spread)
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

/// Sokal's window constant `c` (window `M ≥ c τ_int`).
pub const SOKAL_C: f64 = 5.0;

// ---------------------------------------------------------------------------------------------
// Input checks
// ---------------------------------------------------------------------------------------------

fn check(x: &[f64], needed: usize) -> Result<()> {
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

fn check_pair(a: &[f64], b: &[f64], needed: usize) -> Result<()> {
    if a.len() != b.len() {
        return Err(StatsError::LengthMismatch(a.len(), b.len()));
    }
    check(a, needed)?;
    check(b, needed)
}

fn finite(v: f64, what: &'static str) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(StatsError::Degenerate(what))
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Basic moments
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
// 2. Correlated data: integrated autocorrelation time, blocking
// ---------------------------------------------------------------------------------------------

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

fn centred(x: &[f64]) -> Result<Vec<f64>> {
    let m = mean(x)?;
    Ok(x.iter().map(|v| v - m).collect())
}

/// `C(t) = (1/n) Σ d_i d_{i+t}` on a centred series.
fn autocov(d: &[f64], t: usize) -> f64 {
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

/// One level of a blocking analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockLevel {
    /// Number of original points averaged into one block (`2^level`).
    pub block_size: usize,
    /// Number of blocks at this level.
    pub n_blocks: usize,
    /// Naive standard error of the mean computed from the block means, `sqrt(s_B² / n_B)`.
    pub stderr: f64,
    /// Its own uncertainty, `stderr / sqrt(2 (n_B − 1))` (Flyvbjerg & Petersen eq. 28).
    pub stderr_err: f64,
}

/// Result of a Flyvbjerg–Petersen blocking analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct Blocking {
    /// All levels with at least 2 blocks, from block size 1 upwards.
    pub levels: Vec<BlockLevel>,
    /// Index into `levels` of the level chosen as the plateau.
    pub chosen: usize,
    /// `false` when no level with at least 32 blocks passed the plateau test: the series is
    /// too short for its correlations (or to tell), and the chosen error is probably an
    /// underestimate.
    pub plateau_reached: bool,
}

impl Blocking {
    /// The chosen standard error of the mean.
    pub fn stderr(&self) -> f64 {
        self.levels[self.chosen].stderr
    }
}

/// Flyvbjerg–Petersen blocking (J. Chem. Phys. 91, 461 (1989)): repeatedly replace the series
/// by means of consecutive pairs (an odd last point is dropped) and compute the naive error of
/// the mean at each level; for block lengths well beyond the correlation time the error
/// reaches a plateau equal to the true error of the mean.
///
/// Plateau rule (among levels with at least 4 blocks): the first level from which on the
/// lag-1 autocorrelations of all blocked series are jointly consistent with zero (a χ² test at
/// the 99 % level, after M. Jonsson, Phys. Rev. E 98, 043304 (2018)). `plateau_reached` is
/// `true` only if that level has at least 32 blocks (error of the error ≤ 13 %; the test has
/// little power on fewer blocks). Without any
/// such level the largest error among the levels with ≥ 4 blocks is returned — a lower bound.
/// Needs `n ≥ 4`.
pub fn blocking(x: &[f64]) -> Result<Blocking> {
    check(x, 4)?;
    let mut levels = Vec::new();
    let mut rho1: Vec<(f64, usize)> = Vec::new();
    let mut cur: Vec<f64> = x.to_vec();
    let mut size = 1usize;
    while cur.len() >= 2 {
        let nb = cur.len();
        let se = std_error_iid(&cur)?;
        // Lag-1 autocorrelation of the blocked series (0 for a constant block series).
        let d = centred(&cur)?;
        let c0 = autocov(&d, 0);
        rho1.push((if c0 > 0.0 { autocov(&d, 1) / c0 } else { 0.0 }, nb));
        levels.push(BlockLevel {
            block_size: size,
            n_blocks: nb,
            stderr: se,
            stderr_err: se / (2.0 * (nb as f64 - 1.0)).sqrt(),
        });
        cur = cur.chunks_exact(2).map(|p| 0.5 * (p[0] + p[1])).collect();
        size *= 2;
    }
    let usable: Vec<usize> = (0..levels.len())
        .filter(|&i| levels[i].n_blocks >= 4)
        .collect();
    // Plateau test: at and beyond the plateau the blocked series are uncorrelated, so
    // M_j = Σ_{k ≥ j} n_k (ρ̂₁(k) + 1/n_k)² is approximately χ² with (#levels − j) degrees of
    // freedom (the idea of M. Jonsson, Phys. Rev. E 98, 043304 (2018)); take the first j with
    // M_j below the 99 % quantile.
    let stat: Vec<f64> = usable
        .iter()
        .map(|&i| {
            let nb = rho1[i].1 as f64;
            nb * (rho1[i].0 + 1.0 / nb).powi(2)
        })
        .collect();
    let mut plateau = None;
    for k in 0..usable.len() {
        let m: f64 = stat[k..].iter().sum();
        if m < chi2_quantile_99((usable.len() - k) as f64) {
            plateau = Some(usable[k]);
            break;
        }
    }
    let (chosen, plateau_reached) = match plateau {
        Some(i) => (i, levels[i].n_blocks >= 32),
        // No plateau: the largest usable error, still only a lower bound.
        None => {
            let best = usable
                .iter()
                .copied()
                .max_by(|&a, &b| levels[a].stderr.total_cmp(&levels[b].stderr))
                .unwrap_or(0);
            (best, false)
        }
    };
    Ok(Blocking {
        levels,
        chosen,
        plateau_reached,
    })
}

/// 99 % quantile of the χ² distribution with `nu` degrees of freedom (Wilson–Hilferty cube
/// approximation, accurate to a few per cent for `nu ≥ 1`).
fn chi2_quantile_99(nu: f64) -> f64 {
    const Z99: f64 = 2.326_347_874;
    let a = 2.0 / (9.0 * nu);
    nu * (1.0 - a + Z99 * a.sqrt()).powi(3)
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

// ---------------------------------------------------------------------------------------------
// 3. Ratio estimator
// ---------------------------------------------------------------------------------------------

/// A ratio of two time averages with its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RatioEstimate {
    /// `R = mean(num) / mean(den)`.
    pub value: f64,
    /// Standard error of `R` by the delta method, corrected for autocorrelation.
    pub stderr: f64,
    /// `τ_int` of the residual series `num − R·den`.
    pub tau_int: f64,
    /// Number of paired points.
    pub n: usize,
}

/// Ratio of means `R = mean(num)/mean(den)` of paired, correlated per-cycle series, e.g. the
/// damping parameter `b = ⟨P⟩ / (2 ⟨Σ m v²⟩)` (pass `num = P`, `den = 2 Σ m v²`).
///
/// Error by the delta method: to first order `R̂ − R ≈ mean(num − R·den) / mean(den)`, so with
/// the residual series `r_k = num_k − R̂ den_k` (whose mean is 0 by construction)
///
/// ```text
/// se(R) = se_corr(mean r) / |mean(den)|,   se_corr = sqrt(s_r²/n · 2 τ_int(r)).
/// ```
///
/// This accounts for the correlation between numerator and denominator and for their
/// autocorrelation in time (Sokal's notes, §3; the ratio/delta method is standard in survey
/// sampling, e.g. W. G. Cochran, *Sampling Techniques*, ch. 6). Needs `n ≥ 4` and
/// `mean(den) ≠ 0`.
pub fn ratio_estimate(num: &[f64], den: &[f64]) -> Result<RatioEstimate> {
    check_pair(num, den, 4)?;
    let mn = mean(num)?;
    let md = mean(den)?;
    if md == 0.0 {
        return Err(StatsError::Degenerate("mean of the denominator is zero"));
    }
    let r = finite(mn / md, "ratio overflows")?;
    let resid: Vec<f64> = num.iter().zip(den).map(|(a, b)| a - r * b).collect();
    let s = mean_with_error(&resid)?;
    Ok(RatioEstimate {
        value: r,
        stderr: finite(s.stderr / md.abs(), "ratio error overflows")?,
        tau_int: s.tau_int,
        n: num.len(),
    })
}

// ---------------------------------------------------------------------------------------------
// 4. Drift test
// ---------------------------------------------------------------------------------------------

/// Comparison of the first and second halves of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftTest {
    /// Mean of the first half.
    pub mean_first: f64,
    /// Mean of the second half.
    pub mean_second: f64,
    /// `(mean_second − mean_first) / |mean(all)|`.
    pub rel_diff: f64,
    /// Combined error of the difference, `sqrt(se₁² + se₂²)` (correlated errors of each half).
    pub sigma_diff: f64,
    /// Significance `|mean_second − mean_first| / sigma_diff` (∞ if the difference is
    /// non-zero with zero error, 0 if both are zero).
    pub n_sigma: f64,
}

/// Split a series into halves (for odd `n` the middle point is dropped) and compare their
/// means. Each half's error is the correlated error ([`std_error_correlated`]) of that half of
/// the *linearly detrended* series (residuals of a straight-line fit against the index): a
/// drift would otherwise inflate both the variance and the apparent correlation time and so
/// hide itself. For a steady series detrending costs only two degrees of freedom, and on
/// AR(1) tests it leaves the false-alarm rate unchanged while raising the detection rate of a
/// linear ramp markedly. (Detrending each half separately was tried and rejected: on short
/// correlated halves it removes real low-frequency noise and doubles the false alarms.)
///
/// Calibration: for Gaussian AR(1) noise with `φ = 0.6` the rate of `n_sigma > 2` is ≈ 12 %
/// at `n = 30`, 8 % at `n = 60`, 6 % at `n = 200` (≈ 4 % for uncorrelated noise) — the
/// correlated errors of 15-point halves are themselves noisy, so use a threshold of 2.5–3
/// for short runs. Needs `n ≥ 8` and `mean ≠ 0`.
pub fn drift_test(x: &[f64]) -> Result<DriftTest> {
    check(x, 8)?;
    let h = x.len() / 2;
    let (a, b) = (&x[..h], &x[x.len() - h..]);
    // Errors from the halves of the linearly detrended series (see the doc comment).
    let idx: Vec<f64> = (0..x.len()).map(|i| i as f64).collect();
    let line = linear_fit(&idx, x, None)?;
    let resid: Vec<f64> = x
        .iter()
        .zip(&idx)
        .map(|(v, i)| v - line.p0 - line.p1 * i)
        .collect();
    let sa = mean_with_error(&resid[..h])?;
    let sb = mean_with_error(&resid[x.len() - h..])?;
    let (ma, mb) = (mean(a)?, mean(b)?);
    let m = mean(x)?;
    if m == 0.0 {
        return Err(StatsError::Degenerate(
            "mean is zero: relative drift undefined",
        ));
    }
    let diff = mb - ma;
    let sigma = (sa.stderr * sa.stderr + sb.stderr * sb.stderr).sqrt();
    let z = if sigma > 0.0 {
        diff.abs() / sigma
    } else if diff == 0.0 {
        0.0
    } else {
        f64::INFINITY
    };
    Ok(DriftTest {
        mean_first: ma,
        mean_second: mb,
        rel_diff: diff / m.abs(),
        sigma_diff: sigma,
        n_sigma: z,
    })
}

/// `true` when the series is not in a steady state: the halves differ by more than `rel_tol`
/// (relative to the overall mean) **and** the difference is significant at more than
/// `n_sigma` combined standard errors. Requiring both avoids flagging irrelevant but
/// significant drifts in long runs and large but insignificant ones in noisy short runs.
/// Typical call: `is_drifting(x, 0.05, 2.0)`.
pub fn is_drifting(x: &[f64], rel_tol: f64, n_sigma: f64) -> Result<bool> {
    if !(rel_tol >= 0.0 && n_sigma >= 0.0) {
        return Err(StatsError::Degenerate("rel_tol and n_sigma must be ≥ 0"));
    }
    let d = drift_test(x)?;
    Ok(d.rel_diff.abs() > rel_tol && d.n_sigma > n_sigma)
}

// ---------------------------------------------------------------------------------------------
// 5. Least squares
// ---------------------------------------------------------------------------------------------

/// Straight-line fit `y = p0 + p1 x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFit {
    /// Intercept.
    pub p0: f64,
    /// Slope.
    pub p1: f64,
    /// Parameter covariance `[[var p0, cov], [cov, var p1]]`.
    pub cov: [[f64; 2]; 2],
    /// `Σ w_i r_i²` (with `w = 1/σ²`; unit weights for an unweighted fit).
    pub chi2: f64,
    /// Degrees of freedom `n − 2`.
    pub dof: usize,
    /// Number of points.
    pub n: usize,
    /// `true` when `cov` comes from the given errors, `false` when from residual scatter.
    pub cov_from_weights: bool,
}

impl LinearFit {
    /// Standard error of the intercept.
    pub fn p0_err(&self) -> f64 {
        self.cov[0][0].sqrt()
    }
    /// Standard error of the slope.
    pub fn p1_err(&self) -> f64 {
        self.cov[1][1].sqrt()
    }
    /// Reduced chi-square `chi2 / dof` (`None` if `dof = 0`).
    pub fn reduced_chi2(&self) -> Option<f64> {
        (self.dof > 0).then(|| self.chi2 / self.dof as f64)
    }
}

/// Weighted least-squares straight line `y = p0 + p1 x`, minimising `Σ w_i (y_i − p0 − p1 x_i)²`.
///
/// * With `sigma = Some(σ)` (absolute 1-σ errors of `y`, all > 0): `w_i = 1/σ_i²` and the
///   covariance is `(XᵀWX)⁻¹`, i.e. it trusts the errors (check `reduced_chi2`). Needs `n ≥ 2`.
/// * With `sigma = None`: unit weights and covariance `s² (XᵀX)⁻¹`, with the residual scatter
///   `s² = Σ r²/(n − 2)`. Needs `n ≥ 3`.
///
/// Closed form (centred to avoid cancellation): `x̄_w = Σwx/Σw`, `S_xx = Σ w (x − x̄_w)²`,
/// `p1 = Σ w (x − x̄_w)(y − ȳ_w) / S_xx`, `p0 = ȳ_w − p1 x̄_w`, `var p1 = 1/S_xx`,
/// `var p0 = 1/Σw + x̄_w²/S_xx`, `cov = −x̄_w/S_xx` (times `s²` when unweighted).
/// See e.g. Press et al., *Numerical Recipes*, §15.2.
pub fn linear_fit(x: &[f64], y: &[f64], sigma: Option<&[f64]>) -> Result<LinearFit> {
    let needed = if sigma.is_some() { 2 } else { 3 };
    check_pair(x, y, needed)?;
    let w: Vec<f64> = match sigma {
        Some(s) => {
            check_pair(x, s, needed)?;
            if s.iter().any(|&v| v <= 0.0) {
                return Err(StatsError::NonPositive("error of y"));
            }
            s.iter().map(|v| 1.0 / (v * v)).collect()
        }
        None => vec![1.0; x.len()],
    };
    let sw: f64 = w.iter().sum();
    let xm = x.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let ym = y.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let mut sxx = 0.0;
    let mut sxy = 0.0;
    for i in 0..x.len() {
        let dx = x[i] - xm;
        sxx += w[i] * dx * dx;
        sxy += w[i] * dx * (y[i] - ym);
    }
    if !sxx.is_finite() || sxx <= 0.0 {
        return Err(StatsError::Degenerate("all x values are equal"));
    }
    let p1 = sxy / sxx;
    let p0 = ym - p1 * xm;
    let chi2: f64 = (0..x.len())
        .map(|i| w[i] * (y[i] - p0 - p1 * x[i]).powi(2))
        .sum();
    let n = x.len();
    let dof = n - 2;
    let scale = if sigma.is_some() {
        1.0
    } else {
        chi2 / dof as f64
    };
    let cov = [
        [scale * (1.0 / sw + xm * xm / sxx), -scale * xm / sxx],
        [-scale * xm / sxx, scale / sxx],
    ];
    if !(p0.is_finite() && p1.is_finite() && cov.iter().flatten().all(|v| v.is_finite())) {
        return Err(StatsError::Degenerate("fit overflows"));
    }
    Ok(LinearFit {
        p0,
        p1,
        cov,
        chi2,
        dof,
        n,
        cov_from_weights: sigma.is_some(),
    })
}

/// One-parameter proportional law `y = C f(x)` fitted in log space.
#[derive(Debug, Clone, PartialEq)]
pub struct ProportionalFit {
    /// The constant `C = exp(ln C)`.
    pub c: f64,
    /// Standard error of `C`, `C · se(ln C)` (delta method); `None` when `n = 1`.
    pub c_err: Option<f64>,
    /// `ln C`.
    pub ln_c: f64,
    /// Standard error of `ln C` (≈ relative error of `C`); `None` when `n = 1`.
    pub ln_c_err: Option<f64>,
    /// Number of points.
    pub n: usize,
    /// Caveat about the error estimate (set when `n < 3`).
    pub note: Option<&'static str>,
}

/// Fit `y = C · f(x)` by minimising `Σ w_i (ln y_i − ln C − ln f_i)²`, given the values
/// `f_i = f(x_i)` (all > 0) and `y_i > 0` — e.g. the paper's laws `b = C g/(Aω)`
/// (`f_i = g/(A_i ω_i)`) and `b = C Aω/L` (`f_i = A_i ω_i / L_i`). See
/// [`fit_proportional_log_with`] for the variant taking `x` and a closure.
///
/// Weights: with `rel_err = Some(ε)` (relative 1-σ errors of `y`, all > 0), `w_i = 1/ε_i²`
/// (since `σ(ln y) ≈ σ(y)/y`); otherwise `w_i = 1`.
///
/// Solution: `ln C = Σ w_i (ln y_i − ln f_i) / Σ w_i`. The error always comes from the
/// residual scatter (the given relative errors only set the relative weights):
/// `se(ln C)² = Σ w_i r_i² / ((n − 1) Σ w_i)`, `se(C) = C se(ln C)`. With `n = 1` no error
/// can be given (`None`), with `n = 2` it rests on one degree of freedom; both set `note`.
pub fn fit_proportional_log(
    fx: &[f64],
    y: &[f64],
    rel_err: Option<&[f64]>,
) -> Result<ProportionalFit> {
    check_pair(fx, y, 1)?;
    if fx.iter().any(|&v| v <= 0.0) {
        return Err(StatsError::NonPositive("f(x)"));
    }
    if y.iter().any(|&v| v <= 0.0) {
        return Err(StatsError::NonPositive("y"));
    }
    let w: Vec<f64> = match rel_err {
        Some(e) => {
            check_pair(fx, e, 1)?;
            if e.iter().any(|&v| v <= 0.0) {
                return Err(StatsError::NonPositive("relative error of y"));
            }
            e.iter().map(|v| 1.0 / (v * v)).collect()
        }
        None => vec![1.0; y.len()],
    };
    let n = y.len();
    let z: Vec<f64> = y.iter().zip(fx).map(|(a, f)| a.ln() - f.ln()).collect();
    let sw: f64 = w.iter().sum();
    let ln_c = z.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>() / sw;
    let c = finite(ln_c.exp(), "fitted constant overflows")?;
    let (ln_c_err, note) = if n == 1 {
        (
            None,
            Some("one point: C is determined but its error is not"),
        )
    } else {
        let ss: f64 = z.iter().zip(&w).map(|(a, b)| b * (a - ln_c).powi(2)).sum();
        let e = (ss / ((n - 1) as f64 * sw)).sqrt();
        let note = (n == 2).then_some("two points: the error rests on a single degree of freedom");
        (Some(e), note)
    };
    Ok(ProportionalFit {
        c,
        c_err: ln_c_err.map(|e| c * e),
        ln_c,
        ln_c_err,
        n,
        note,
    })
}

/// [`fit_proportional_log`] with `f_i = f(x_i)` computed from `x` and a closure.
pub fn fit_proportional_log_with(
    x: &[f64],
    y: &[f64],
    rel_err: Option<&[f64]>,
    f: impl Fn(f64) -> f64,
) -> Result<ProportionalFit> {
    check_pair(x, y, 1)?;
    let fx: Vec<f64> = x.iter().map(|&v| f(v)).collect();
    if fx.iter().any(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite);
    }
    fit_proportional_log(&fx, y, rel_err)
}

/// Power law `y = c x^p` fitted as a straight line in log–log space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawFit {
    /// Prefactor `c`.
    pub c: f64,
    /// Standard error of `c`, `c · se(ln c)` (delta method).
    pub c_err: f64,
    /// Exponent `p`.
    pub p: f64,
    /// Standard error of `p`.
    pub p_err: f64,
    /// Covariance of `(ln c, p)`.
    pub cov_ln_c_p: f64,
    /// The underlying fit `ln y = ln c + p ln x`.
    pub log_fit: LinearFit,
}

/// Fit `y = c x^p` by [`linear_fit`] of `ln y` against `ln x` (all `x, y > 0`). With
/// `rel_err = Some(ε)` the log-space errors are `σ(ln y_i) = ε_i` and the covariance is taken
/// from them; otherwise from the residual scatter (needs `n ≥ 3`).
pub fn fit_power_law(x: &[f64], y: &[f64], rel_err: Option<&[f64]>) -> Result<PowerLawFit> {
    check_pair(x, y, 2)?;
    if x.iter().any(|&v| v <= 0.0) {
        return Err(StatsError::NonPositive("x"));
    }
    if y.iter().any(|&v| v <= 0.0) {
        return Err(StatsError::NonPositive("y"));
    }
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let fit = linear_fit(&lx, &ly, rel_err)?;
    let c = finite(fit.p0.exp(), "power-law prefactor overflows")?;
    Ok(PowerLawFit {
        c,
        c_err: c * fit.p0_err(),
        p: fit.p1,
        p_err: fit.p1_err(),
        cov_ln_c_p: fit.cov[0][1],
        log_fit: fit,
    })
}

// ---------------------------------------------------------------------------------------------
// 6. Spread across seeds
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// 7. Relative error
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

// ---------------------------------------------------------------------------------------------
// 8. Student's t for small ensembles
// ---------------------------------------------------------------------------------------------

/// One-sided probability of a standard normal below 1: the 68.27 % interval is `±1 σ`.
pub const ONE_SIGMA: f64 = 0.841_344_746_068_542_9;

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7, 9 terms; relative error < 1e-13).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let mut a = G[0];
    for (i, g) in G.iter().enumerate().skip(1) {
        a += g / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// `P(T ≤ t)` for Student's t with `nu` degrees of freedom, `t ≥ 0`: ½ plus the density
/// integrated from 0 to `t` (Simpson, 200 panels: error < 1e-9 for the `t ≤ 2` of the 68 %
/// quantiles used here, < 1e-6 up to `t = 10`).
fn t_cdf(t: f64, nu: f64) -> f64 {
    let ln_c =
        ln_gamma(0.5 * (nu + 1.0)) - ln_gamma(0.5 * nu) - 0.5 * (nu * std::f64::consts::PI).ln();
    let f = |x: f64| (ln_c - 0.5 * (nu + 1.0) * (1.0 + x * x / nu).ln()).exp();
    let n = 200;
    let h = t / n as f64;
    let mut s = f(0.0) + f(t);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    0.5 + s * h / 3.0
}

/// The `p` quantile (`p ∈ (½, 1)`) of Student's t with `nu ≥ 1` degrees of freedom, by
/// bisection on [`t_cdf`]. `t_quantile(ONE_SIGMA, nu)` is the factor that turns the scatter
/// error `s/√k` of `k = nu + 1` values into a 68 % interval: 1.837 (k = 2), 1.321 (3),
/// 1.197 (4), 1.142 (5), … → 1 (Student 1908; e.g. Press et al., *Numerical Recipes*, §6.14).
pub fn t_quantile(p: f64, nu: f64) -> Result<f64> {
    let valid = p > 0.5 && p < 1.0 && nu >= 1.0 && nu.is_finite();
    if !valid {
        return Err(StatsError::Degenerate(
            "t quantile needs p in (1/2, 1) and nu ≥ 1",
        ));
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while t_cdf(hi, nu) < p {
        hi *= 2.0;
        if hi > 1e3 {
            return Err(StatsError::Degenerate("t quantile beyond 1000"));
        }
    }
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

// ---------------------------------------------------------------------------------------------
// 9. Ensembles of independent runs
// ---------------------------------------------------------------------------------------------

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
        match (self.stderr_seeds, self.stderr_within) {
            (Some(s), Some(w)) => Some(if s >= w { "seeds" } else { "run" }),
            (Some(_), None) => Some("seeds"),
            (None, Some(_)) => Some("run"),
            (None, None) => None,
        }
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

// ---------------------------------------------------------------------------------------------
// 10. Start-up transient: MSER
// ---------------------------------------------------------------------------------------------

/// Fewest values MSER is applied to.
pub const MSER_MIN_POINTS: usize = 8;

/// The truncation point MSER chose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mser {
    /// Values to discard from the start.
    pub truncation: usize,
    /// `MSER(d)` at the chosen `d`.
    pub statistic: f64,
    /// The chosen `d` is the last one searched (half the series): the statistic was still
    /// falling, the transient may not be over, and the series is too short to tell.
    pub at_limit: bool,
}

/// MSER, the Marginal Standard Error Rule (K. P. White, Jr., *An effective truncation heuristic
/// for bias reduction in simulation output*, Simulation 69(6), 323–334, 1997; K. P. White,
/// M. J. Cobb & S. C. Spratt, WSC 2000): discard the first `d` values, where `d` minimises
///
/// ```text
/// MSER(d) = Σ_{i>d} (x_i − x̄_d)² / (n − d)²,
/// ```
///
/// the squared half-width of a confidence interval on the mean of what remains: discarding
/// a biased start narrows it, discarding steady data widens it. Searched over
/// `0 ≤ d ≤ n/2` (the usual guard against the rule's noise at the very end). When the minimum
/// sits at `n/2` the series is too short to show the end of the transient (`at_limit`).
/// The values here are per-cycle means, i.e. already batch means (White's MSER-5 batches raw
/// observations by 5 for the same purpose). Needs `n ≥` [`MSER_MIN_POINTS`].
pub fn mser(x: &[f64]) -> Result<Mser> {
    check(x, MSER_MIN_POINTS)?;
    let n = x.len();
    // Suffix sums give every MSER(d) in O(n).
    let (mut s1, mut s2) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let shift = mean(x)?;
    for i in (0..n).rev() {
        let v = x[i] - shift;
        s1[i] = s1[i + 1] + v;
        s2[i] = s2[i + 1] + v * v;
    }
    let limit = n / 2;
    let mut best = (0, f64::INFINITY);
    for d in 0..=limit {
        let m = (n - d) as f64;
        let ss = (s2[d] - s1[d] * s1[d] / m).max(0.0);
        let stat = ss / (m * m);
        if stat < best.1 {
            best = (d, stat);
        }
    }
    Ok(Mser {
        truncation: best.0,
        statistic: best.1,
        at_limit: best.0 == limit,
    })
}
