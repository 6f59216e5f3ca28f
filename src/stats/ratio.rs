//! Ratio of two time averages with its error (delta method).

use super::{check_pair, finite, mean, mean_with_error, Result, StatsError};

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
