//! Plain moments of the small samples the paper studies summarise (a handful of seeds, points
//! or log ratios): naive sums, no checks beyond the count, so each study reads as its formula.
//! The checked estimators with errors are [`super::mean`], [`super::variance`] and the rest of
//! this module.

/// Arithmetic mean `Σ x / n` (NaN for no value).
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Sample standard deviation `sqrt(Σ (x − x̄)² / (n − 1))` (`None` from fewer than 2 values).
pub fn std_dev(v: &[f64]) -> Option<f64> {
    (v.len() >= 2).then(|| {
        let m = mean(v);
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    })
}

/// Population standard deviation `sqrt(Σ (x − x̄)² / n)` (`None` for no value): the spread of
/// a whole set, as the kriging scales its inputs by.
pub fn population_std_dev(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| {
        let m = mean(v);
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    })
}

/// Sample standard deviation of `ln x` (`None` from fewer than 2 values): the relative
/// spread of positive values such as `b` over seeds.
pub fn std_ln(v: &[f64]) -> Option<f64> {
    std_dev(&v.iter().map(|x| x.ln()).collect::<Vec<_>>())
}

/// Root-mean-square `sqrt(Σ x² / n)` (`None` for no value).
pub fn rms(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt())
}

/// Geometric mean `exp(Σ ln x / n)` of positive values (NaN for no value).
pub fn geo_mean(v: &[f64]) -> f64 {
    mean(&v.iter().map(|x| x.ln()).collect::<Vec<_>>()).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_of_a_small_sample() {
        let v = [1.0, 2.0, 4.0];
        assert!((mean(&v) - 7.0 / 3.0).abs() < 1e-15);
        // Σ (x − 7/3)² = 16/9 + 1/9 + 25/9 = 42/9, over n − 1 = 2
        assert!((std_dev(&v).unwrap() - (42.0f64 / 18.0).sqrt()).abs() < 1e-15);
        assert!((geo_mean(&v) - 2.0).abs() < 1e-15);
        assert!((rms(&v).unwrap() - 7.0f64.sqrt()).abs() < 1e-15);
        assert!((std_ln(&[1.0, std::f64::consts::E]).unwrap() - 0.5f64.sqrt()).abs() < 1e-15);
        // Σ (x − 7/3)² = 42/9, over n = 3
        assert!((population_std_dev(&v).unwrap() - (42.0f64 / 27.0).sqrt()).abs() < 1e-15);
        assert_eq!(population_std_dev(&[]), None);
        assert_eq!(std_dev(&[1.0]), None);
        assert_eq!(rms(&[]), None);
    }
}
