//! Kriging (Gaussian-process regression) of residuals: the interpolating part of a surrogate
//! whose trend is a least-squares fit. Where the trend misses a whole region of the inputs in
//! the same direction (a box whose `b` sits above the fit at every speed), the residuals of
//! neighbouring points are correlated, and kriging carries them to a new point nearby, with a
//! variance that shrinks near the data and returns to the prior far from it.
//!
//! # The model (Rasmussen & Williams, *Gaussian Processes for Machine Learning*, 2006, §2.2, §5.4)
//! Residual `r(z)` with covariance `k(z, z') = τ² exp(−½ Σ_d ((z_d − z'_d)/ℓ_d)²)` (one length
//! `ℓ_d` per input: automatic relevance determination; an irrelevant input gets a long one) and
//! an independent noise of variance `σ_n²` on each point. With `K_y = K + σ_n² I`:
//! - mean at `z*`: `k*ᵀ K_y⁻¹ r`;
//! - variance of a new point there: `τ² − k*ᵀ K_y⁻¹ k* + σ_n²`;
//! - log marginal likelihood `−½ rᵀ K_y⁻¹ r − Σ ln L_ii − (n/2) ln 2π` (`L` the Cholesky factor
//!   of `K_y`), which [`fit_lengths`] maximises over the lengths and the split of the residual
//!   variance between `τ²` and `σ_n²`.
//!
//! Inputs are used as given: the caller scales them (e.g. by their spread) so that one grid of
//! lengths serves every input.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// The kernel's parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct KrigingParams {
    /// Length per input, in the inputs' units [-].
    pub lengths: Vec<f64>,
    /// Variance of the correlated part `τ²`.
    pub signal_variance: f64,
    /// Variance of the independent part `σ_n²`.
    pub noise_variance: f64,
}

/// A kriging model conditioned on data.
#[derive(Debug, Clone)]
pub struct Kriging {
    inputs: Vec<Vec<f64>>,
    params: KrigingParams,
    chol: Cholesky<f64, Dyn>,
    alpha: DVector<f64>,
    log_likelihood: f64,
}

impl Kriging {
    /// The model of `residuals` at `inputs` (rows of equal length) with `params`; `None` when the
    /// shapes disagree, a value is not finite, a length or variance is not positive, or `K_y` is
    /// not positive definite.
    pub fn new(inputs: &[Vec<f64>], residuals: &[f64], params: &KrigingParams) -> Option<Self> {
        let n = inputs.len();
        let dim = params.lengths.len();
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if n == 0
            || residuals.len() != n
            || inputs
                .iter()
                .any(|z| z.len() != dim || z.iter().any(|v| !v.is_finite()))
            || residuals.iter().any(|v| !v.is_finite())
            || !params.lengths.iter().all(|&l| positive(l))
            || !positive(params.signal_variance)
            || !positive(params.noise_variance)
        {
            return None;
        }
        let k = DMatrix::from_fn(n, n, |i, j| {
            kernel(params, &inputs[i], &inputs[j])
                + if i == j { params.noise_variance } else { 0.0 }
        });
        let chol = k.cholesky()?;
        let r = DVector::from_column_slice(residuals);
        let alpha = chol.solve(&r);
        let log_det: f64 = chol.l_dirty().diagonal().iter().map(|v| v.ln()).sum();
        let log_likelihood =
            -0.5 * r.dot(&alpha) - log_det - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
        Some(Self {
            inputs: inputs.to_vec(),
            params: params.clone(),
            chol,
            alpha,
            log_likelihood,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &KrigingParams {
        &self.params
    }

    /// The log marginal likelihood of the data under the parameters.
    pub fn log_likelihood(&self) -> f64 {
        self.log_likelihood
    }

    /// Mean and variance of a new point's residual at `z` (the variance includes the noise).
    pub fn predict(&self, z: &[f64]) -> (f64, f64) {
        let k = DVector::from_iterator(
            self.inputs.len(),
            self.inputs.iter().map(|zi| kernel(&self.params, zi, z)),
        );
        let mean = k.dot(&self.alpha);
        let w = self.chol.solve(&k);
        let var = (self.params.signal_variance - k.dot(&w)).max(0.0) + self.params.noise_variance;
        (mean, var)
    }
}

/// `τ² exp(−½ Σ ((a_d − b_d)/ℓ_d)²)`.
fn kernel(p: &KrigingParams, a: &[f64], b: &[f64]) -> f64 {
    let d2: f64 = a
        .iter()
        .zip(b)
        .zip(&p.lengths)
        .map(|((x, y), l)| ((x - y) / l).powi(2))
        .sum();
    p.signal_variance * (-0.5 * d2).exp()
}

/// Lengths tried for each input, short to long; the longest means "irrelevant".
pub const LENGTH_GRID: [f64; 9] = [0.5, 0.7, 1.0, 1.4, 2.0, 2.8, 4.0, 8.0, 100.0];

/// Shares of the residual variance given to the correlated part `τ²` (the rest is noise).
pub const SIGNAL_SHARE_GRID: [f64; 11] = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95];

/// The kernel that maximises the log marginal likelihood of `residuals` at `inputs`, by
/// coordinate search over [`LENGTH_GRID`] for each input and [`SIGNAL_SHARE_GRID`] for the
/// split of the residuals' mean square `v` into `τ² = share · v` and `σ_n² = (1 − share) v`
/// (`rounds` sweeps over the coordinates, from all lengths 1 and share 0.8). Deterministic.
/// `None` when no kernel conditions the data (see [`Kriging::new`]).
pub fn fit_lengths(inputs: &[Vec<f64>], residuals: &[f64], rounds: usize) -> Option<Kriging> {
    let dim = inputs.first()?.len();
    let v = residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len().max(1) as f64;
    let make = |lengths: &[f64], share: f64| {
        Kriging::new(
            inputs,
            residuals,
            &KrigingParams {
                lengths: lengths.to_vec(),
                signal_variance: share * v,
                noise_variance: (1.0 - share) * v,
            },
        )
    };
    let (mut lengths, mut share) = (vec![1.0; dim], 0.8);
    let mut best = make(&lengths, share)?;
    for _ in 0..rounds {
        for d in 0..=dim {
            let grid: &[f64] = if d < dim {
                &LENGTH_GRID
            } else {
                &SIGNAL_SHARE_GRID
            };
            for &g in grid {
                let (mut l, mut s) = (lengths.clone(), share);
                if d < dim {
                    l[d] = g;
                } else {
                    s = g;
                }
                if let Some(k) = make(&l, s) {
                    if k.log_likelihood > best.log_likelihood {
                        best = k;
                        (lengths, share) = (l, s);
                    }
                }
            }
        }
    }
    Some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(l: f64, t2: f64, n2: f64) -> KrigingParams {
        KrigingParams {
            lengths: vec![l],
            signal_variance: t2,
            noise_variance: n2,
        }
    }

    #[test]
    fn one_point_gives_the_textbook_posterior() {
        // One datum r at z = 0: mean k r/(τ² + σ_n²), variance τ² − k²/(τ²+σ_n²) + σ_n².
        let (t2, n2, r) = (0.09, 0.01, 0.3);
        let k = Kriging::new(&[vec![0.0]], &[r], &params(1.0, t2, n2)).unwrap();
        let (m, v) = k.predict(&[0.0]);
        assert!((m - t2 * r / (t2 + n2)).abs() < 1e-12);
        assert!((v - (t2 - t2 * t2 / (t2 + n2) + n2)).abs() < 1e-12);
        // One length away the covariance is τ² e^{−1/2}.
        let (m1, v1) = k.predict(&[1.0]);
        let k1 = t2 * (-0.5f64).exp();
        assert!((m1 - k1 * r / (t2 + n2)).abs() < 1e-12);
        assert!((v1 - (t2 - k1 * k1 / (t2 + n2) + n2)).abs() < 1e-12);
        // Far away: the prior (mean 0, variance τ² + σ_n²).
        let (mf, vf) = k.predict(&[50.0]);
        assert!(mf.abs() < 1e-12 && (vf - (t2 + n2)).abs() < 1e-12);
        // The likelihood of one Gaussian datum.
        let s2 = t2 + n2;
        let want = -0.5 * r * r / s2 - 0.5 * (2.0 * std::f64::consts::PI * s2).ln();
        assert!((k.log_likelihood() - want).abs() < 1e-12);
    }

    #[test]
    fn bad_shapes_and_values_are_refused() {
        let p = params(1.0, 0.1, 0.01);
        assert!(Kriging::new(&[], &[], &p).is_none());
        assert!(Kriging::new(&[vec![0.0]], &[0.1, 0.2], &p).is_none());
        assert!(Kriging::new(&[vec![0.0, 1.0]], &[0.1], &p).is_none());
        assert!(Kriging::new(&[vec![f64::NAN]], &[0.1], &p).is_none());
        assert!(Kriging::new(&[vec![0.0]], &[0.1], &params(0.0, 0.1, 0.01)).is_none());
        assert!(Kriging::new(&[vec![0.0]], &[0.1], &params(1.0, 0.1, 0.0)).is_none());
    }

    #[test]
    fn the_fit_finds_the_relevant_input_and_interpolates_a_shared_offset() {
        // Residuals that depend on the first input only (a smooth bump), sampled on a grid, with
        // a small deterministic jitter; the second input is irrelevant.
        let mut z = vec![];
        let mut r = vec![];
        let mut k = 3u64;
        for i in 0..12 {
            for j in 0..5 {
                let (a, b) = (i as f64 * 0.4, j as f64 * 0.9);
                k = k
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let jitter = 0.02 * ((k >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
                z.push(vec![a, b]);
                r.push(0.5 * (-(a - 2.0f64).powi(2) / 2.0).exp() + jitter);
            }
        }
        let g = fit_lengths(&z, &r, 3).unwrap();
        let l = &g.params().lengths;
        assert!(l[0] <= 2.0, "relevant input given length {}", l[0]);
        assert!(l[1] >= 8.0, "irrelevant input given length {}", l[1]);
        // Between the samples, at any value of the irrelevant input, the bump is recovered.
        let (m, v) = g.predict(&[2.2, 7.3]);
        let want = 0.5 * (-(0.2f64).powi(2) / 2.0).exp();
        assert!((m - want).abs() < 0.03, "{m} vs {want}");
        assert!(v.sqrt() < 0.1, "{}", v.sqrt());
        // Better than no correlation at all.
        let flat = Kriging::new(
            &z,
            &r,
            &KrigingParams {
                lengths: vec![1e-3, 1e-3],
                ..g.params().clone()
            },
        )
        .unwrap();
        assert!(g.log_likelihood() > flat.log_likelihood());
    }
}
