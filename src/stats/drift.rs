//! Is a series steady: the drift test and the start-up transient (MSER).

use super::{check, linear_fit, mean, mean_with_error, Result, StatsError};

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
///
/// [`std_error_correlated`]: super::std_error_correlated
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
