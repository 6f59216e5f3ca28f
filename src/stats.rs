//! Statistics shared by all layers: errors of means from correlated series, fits.
//! (Provisional minimal version; replaced by the full module.)

/// A ratio of means with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratio {
    /// `mean(num)/mean(den)`.
    pub value: f64,
    /// Standard error (delta method).
    pub stderr: f64,
}

/// `mean(num)/mean(den)` with its delta-method standard error.
pub fn ratio_estimate(num: &[f64], den: &[f64]) -> Option<Ratio> {
    let n = num.len();
    if n == 0 || den.len() != n {
        return None;
    }
    let mn = num.iter().sum::<f64>() / n as f64;
    let md = den.iter().sum::<f64>() / n as f64;
    let value = mn / md;
    let resid: Vec<f64> = num.iter().zip(den).map(|(a, b)| a - value * b).collect();
    let se = std_error_correlated(&resid).unwrap_or(f64::NAN) / md;
    Some(Ratio { value, stderr: se })
}

/// Standard error of the mean (iid).
pub fn std_error_correlated(x: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 2 {
        return None;
    }
    let m = x.iter().sum::<f64>() / n as f64;
    let v = x.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some((v / n as f64).sqrt())
}
