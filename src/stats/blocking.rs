//! Flyvbjerg–Petersen blocking: a cross-check of the correlated error for long series.

use super::correlated::{autocov, centred};
use super::{check, std_error_iid, Result};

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
