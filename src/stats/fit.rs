//! Least squares: straight lines, proportional laws on log scales, power laws.

use super::{check_pair, finite, Result, StatsError};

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
