//! Student's t distribution for small ensembles.

use super::{Result, StatsError};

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
