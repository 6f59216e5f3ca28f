//! The pocket study (issue 12): the pocket surrogate of [`crate::physics::pocket`] fitted to
//! the simulated `b` of closed 2D pockets, with its held-out test. Pure functions of points →
//! fit; the points come from sweep records and their designs (the report reads those).
//!
//! # Which points count
//! Only points that ran with a steady window and an overlap at most
//! [`crate::studies::paper::OVERLAP_LIMIT`] of the radius ([`crate::studies::paper::quality`]
//! is `Good`); the others are counted and dropped.
//!
//! # The fit
//! Ordinary least squares of `ln β` on the features `x` (unweighted: the points' own errors,
//! about 1–5 %, are far below the scatter across conditions), `s² = RSS/(n − p)`, coefficient
//! covariance `C = s² (XᵀX)⁻¹`. Then the kriging of the residuals
//! ([`crate::physics::pocket`], "Kriging of the residuals"): each input scaled by its spread over
//! the fitted points, the kernel's lengths and the split of the residual variance chosen by the
//! log marginal likelihood ([`crate::stats::kriging::fit_lengths`]); an input that does not
//! correlate the residuals gets the longest length, i.e. drops out.
//!
//! # The held-out test
//! Leave one condition out: each condition (a sweep: one box, fill and material) is predicted
//! by the fit of all the others, trend and kriging (its kernel too) refitted without it. Leave
//! one box out, the stricter test and the one the calibration records: the same with a box's
//! softening twins leaving together (kriging would otherwise read a held-out box off its twin). A held-out point is covered when
//! `|ln β_sim − ln β_pred| ≤ σ` with `σ² = s² + xᵀ C x + (b_stderr/b)²` (the fit's scatter,
//! its parameter uncertainty and the point's own error): the 68 % interval. The coverage is the
//! fraction covered; the issue wants 55–80 %.

use nalgebra::{DMatrix, DVector};

use crate::studies::paper::{quality, Quality};
use crate::studies::sweep::PointRecord;

use crate::physics::pocket::{
    kriging_input_names, predict_with, PocketDomain, PocketGroups, PocketKriging, PocketPrediction,
    FEATURES, N_FEATURES, N_KRIGING_INPUTS,
};
use crate::stats::kriging::{fit_lengths, Kriging};
use crate::stats::plain;

/// Coordinate-search rounds of the kriging kernel's fit.
const KRIGING_ROUNDS: usize = 2;

/// One simulated point of the study with its groups.
#[derive(Debug, Clone, PartialEq)]
pub struct PocketPoint {
    /// The condition (the sweep's name): the unit left out by the held-out test.
    pub condition: String,
    /// Frequency [Hz].
    pub frequency: f64,
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// The groups.
    pub groups: PocketGroups,
    /// Simulated `ln β = ln(b sqrt(L/g))`.
    pub ln_beta: f64,
    /// Its own error, `b_stderr / b` (0 when unknown).
    pub ln_error: f64,
}

/// A fit of the surrogate.
#[derive(Debug, Clone, PartialEq)]
pub struct PocketFit {
    /// Coefficients in the order of [`FEATURES`].
    pub coefficients: Vec<f64>,
    /// Their covariance `s² (XᵀX)⁻¹`.
    pub covariance: Vec<Vec<f64>>,
    /// Residual scatter `s` of `ln β`.
    pub residual_sigma: f64,
    /// Points fitted.
    pub n: usize,
    /// The kriging of the residuals (`None` when they are all zero or no kernel fits them).
    pub kriging: Option<PocketKriging>,
}

impl PocketFit {
    /// The conditioned kriging model, when there is one.
    pub fn model(&self) -> Option<Kriging> {
        self.kriging.as_ref().and_then(PocketKriging::model)
    }

    /// The prediction at `g`, without a point's own error.
    pub fn predict(&self, g: &PocketGroups) -> PocketPrediction {
        self.predict_in(self.model().as_ref(), g)
    }

    /// The prediction at `g` with the model of [`PocketFit::model`] made once by the caller.
    pub fn predict_in(&self, model: Option<&Kriging>, g: &PocketGroups) -> PocketPrediction {
        predict_with(
            &self.coefficients,
            &self.covariance,
            self.residual_sigma,
            model,
            g,
        )
    }
}

/// The kriging of the residuals `r` of the trend at `points`: inputs scaled by their spread, the
/// kernel by the log marginal likelihood, lengths returned in the inputs' own units.
fn krige(points: &[PocketPoint], r: &[f64]) -> Option<PocketKriging> {
    let inputs: Vec<Vec<f64>> = points.iter().map(|p| p.groups.kriging_inputs()).collect();
    let dim = N_KRIGING_INPUTS;
    // Each input scaled by its spread over the points (a constant input keeps scale 1).
    let spread: Vec<f64> = (0..dim)
        .map(|d| {
            let column: Vec<f64> = inputs.iter().map(|z| z[d]).collect();
            plain::population_std_dev(&column)
                .filter(|&s| s > 1e-9)
                .unwrap_or(1.0)
        })
        .collect();
    let scaled: Vec<Vec<f64>> = inputs
        .iter()
        .map(|z| z.iter().zip(&spread).map(|(v, s)| v / s).collect())
        .collect();
    let k = fit_lengths(&scaled, r, KRIGING_ROUNDS)?;
    let p = k.params();
    Some(PocketKriging {
        lengths: p.lengths.iter().zip(&spread).map(|(l, s)| l * s).collect(),
        signal_variance: p.signal_variance,
        noise_variance: p.noise_variance,
        inputs,
        residuals: r.to_vec(),
    })
}

/// Why no fit was made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer points than features + 2.
    #[error("{n} points for {p} coefficients: at least {} are needed", p + 2)]
    TooFew {
        /// Points.
        n: usize,
        /// Coefficients.
        p: usize,
    },
    /// `XᵀX` is singular: the groups do not vary independently enough.
    #[error(
        "the groups of the points do not separate the {} features (XᵀX is singular)",
        N_FEATURES
    )]
    Singular,
}

/// Least squares of `ln β` on the features of `points`.
pub fn fit(points: &[PocketPoint]) -> Result<PocketFit, FitError> {
    let (n, p) = (points.len(), N_FEATURES);
    if n < p + 2 {
        return Err(FitError::TooFew { n, p });
    }
    let x = DMatrix::from_fn(n, p, |i, j| points[i].groups.features()[j]);
    let y = DVector::from_iterator(n, points.iter().map(|q| q.ln_beta));
    let xtx = x.transpose() * &x;
    let sv = xtx.clone().singular_values();
    // NaN singular values count as singular too.
    if sv.min().is_nan() || sv.min() <= 1e-12 * sv.max() {
        return Err(FitError::Singular);
    }
    let inv = xtx.try_inverse().ok_or(FitError::Singular)?;
    if inv.iter().any(|v| !v.is_finite()) {
        return Err(FitError::Singular);
    }
    let c = &inv * x.transpose() * &y;
    let r = &y - &x * &c;
    let s2 = r.norm_squared() / (n - p) as f64;
    let cov = inv * s2;
    let residuals: Vec<f64> = r.iter().copied().collect();
    Ok(PocketFit {
        kriging: krige(points, &residuals),
        coefficients: c.iter().copied().collect(),
        covariance: (0..p)
            .map(|i| (0..p).map(|j| cov[(i, j)]).collect())
            .collect(),
        residual_sigma: s2.sqrt(),
        n,
    })
}

/// A held-out point and its prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOut {
    /// The point.
    pub point: PocketPoint,
    /// Predicted `ln β` by the fit without its condition.
    pub predicted: f64,
    /// The 68 % half-width: `sqrt(s² + xᵀCx + own²)`.
    pub sigma: f64,
}

impl HeldOut {
    /// `(ln β_sim − ln β_pred) / σ`.
    pub fn z(&self) -> f64 {
        (self.point.ln_beta - self.predicted) / self.sigma
    }

    /// Within the 68 % interval.
    pub fn covered(&self) -> bool {
        self.z().abs() <= 1.0
    }
}

/// The held-out prediction of `point` by `fit`: the fit's interval widened by the point's own
/// error.
pub fn hold_out(fit: &PocketFit, point: &PocketPoint) -> HeldOut {
    hold_out_in(fit, fit.model().as_ref(), point)
}

/// [`hold_out`] with the fit's kriging model made once by the caller.
fn hold_out_in(fit: &PocketFit, model: Option<&Kriging>, point: &PocketPoint) -> HeldOut {
    let p = fit.predict_in(model, &point.groups);
    HeldOut {
        point: point.clone(),
        predicted: p.ln_beta,
        sigma: p.sigma.hypot(point.ln_error),
    }
}

/// Leave-one-condition-out: every point predicted by the fit of the other conditions. A
/// condition whose complement cannot be fitted is skipped (and its points are not in the
/// result).
pub fn leave_one_condition_out(points: &[PocketPoint]) -> Vec<HeldOut> {
    leave_out_by(points, |p| p.condition.clone())
}

/// Leave one box out: as [`leave_one_condition_out`], but the conditions of the same box and
/// grains (`L/R`, `H/L`, fill, `μ`: the same pocket at another softening) leave together, so a
/// softening twin cannot stand in for the pocket held out. The stricter test.
pub fn leave_one_box_out(points: &[PocketPoint]) -> Vec<HeldOut> {
    leave_out_by(points, |p| {
        let g = &p.groups;
        format!(
            "{:.1} {:.2} {:.2} {:.2}",
            g.length_over_radius, g.height_over_length, g.fill, g.friction
        )
    })
}

/// Every point predicted by the fit of the points of the other keys.
fn leave_out_by(points: &[PocketPoint], key: impl Fn(&PocketPoint) -> String) -> Vec<HeldOut> {
    let keys: Vec<String> = points.iter().map(&key).collect();
    let mut unique = keys.clone();
    unique.sort_unstable();
    unique.dedup();
    let mut out = Vec::new();
    for c in &unique {
        let train: Vec<PocketPoint> = points
            .iter()
            .zip(&keys)
            .filter(|(_, k)| *k != c)
            .map(|(p, _)| p.clone())
            .collect();
        let Ok(f) = fit(&train) else { continue };
        let model = f.model();
        out.extend(
            points
                .iter()
                .zip(&keys)
                .filter(|(_, k)| *k == c)
                .map(|(p, _)| hold_out_in(&f, model.as_ref(), p)),
        );
    }
    out
}

/// Fraction of held-out points inside their 68 % interval (`None` without points).
pub fn coverage(held: &[HeldOut]) -> Option<f64> {
    (!held.is_empty())
        .then(|| held.iter().filter(|h| h.covered()).count() as f64 / held.len() as f64)
}

/// The worst misses, largest `|z|` first.
pub fn worst(held: &[HeldOut], k: usize) -> Vec<&HeldOut> {
    let mut v: Vec<&HeldOut> = held.iter().collect();
    v.sort_by(|a, b| b.z().abs().total_cmp(&a.z().abs()));
    v.truncate(k);
    v
}

/// The sampled ranges of the groups of `points` (the surrogate's domain).
pub fn domain(points: &[PocketPoint]) -> Option<PocketDomain> {
    if points.is_empty() {
        return None;
    }
    let range = |f: &dyn Fn(&PocketGroups) -> f64| {
        points
            .iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], p| {
                let v = f(&p.groups);
                [lo.min(v), hi.max(v)]
            })
    };
    Some(PocketDomain {
        u: range(&|g| g.u),
        gamma: range(&|g| g.gamma),
        box_frequency: range(&|g| g.box_frequency()),
        fill: range(&|g| g.fill),
        height_over_length: range(&|g| g.height_over_length),
        length_over_radius: range(&|g| g.length_over_radius),
        restitution: range(&|g| g.restitution),
        omega_contact_time: range(&|g| g.omega_contact_time),
        friction: range(&|g| g.friction),
    })
}

/// The `[pocket]` table of a calibration file for `fit` on `domain`.
pub fn calibration_toml(
    fit: &PocketFit,
    domain: &PocketDomain,
    coverage: f64,
    source: &str,
) -> String {
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let r = |[lo, hi]: [f64; 2]| format!("[{lo:.6}, {hi:.6}]");
    let mut s = String::new();
    s.push_str(
        "# The pocket surrogate of `damper regime` and `damper design` for closed 2D pockets\n\
         # (README \"damper regime\", reports/pockets/README.md): ln β = c · x + kriging of the\n\
         # residuals, β = b sqrt(L/g), 68 % interval ln β ± σ (src/physics/pocket.rs, \"Kriging of\n\
         # the residuals\"). Written by `damper pockets` (regenerate:\n\
         # bash reports/pockets/regenerate.sh); compiled in, so a change needs a rebuild.\n\n",
    );
    s.push_str("[pocket]\n");
    s.push_str(&format!("source = \"{}\"\n", source.replace('"', "'")));
    s.push_str(&format!("# features: {}\n", FEATURES.join(", ")));
    s.push_str(&format!("coefficients = [{}]\n", list(&fit.coefficients)));
    s.push_str("covariance = [\n");
    for row in &fit.covariance {
        s.push_str(&format!("    [{}],\n", list(row)));
    }
    s.push_str("]\n");
    s.push_str(&format!("residual_sigma = {:.4}\n", fit.residual_sigma));
    s.push_str(&format!("held_out_coverage = {coverage:.3}\n"));
    s.push_str("\n[pocket.domain]\n");
    // Rounded outward (to 1e-6: ω t_c is of order 0.01) so that every fitted point stays inside.
    let out = |[lo, hi]: [f64; 2]| [(lo * 1e6).floor() / 1e6, (hi * 1e6).ceil() / 1e6];
    for (name, v) in [
        ("u", domain.u),
        ("gamma", domain.gamma),
        ("box_frequency", domain.box_frequency),
        ("fill", domain.fill),
        ("height_over_length", domain.height_over_length),
        ("length_over_radius", domain.length_over_radius),
        ("restitution", domain.restitution),
        ("omega_contact_time", domain.omega_contact_time),
        ("friction", domain.friction),
    ] {
        s.push_str(&format!("{name} = {}\n", r(out(v))));
    }
    if let Some(k) = &fit.kriging {
        s.push_str("\n[pocket.kriging]\n");
        s.push_str(&format!("# inputs: {}\n", kriging_input_names(", ")));
        s.push_str(&format!("lengths = [{}]\n", list(&k.lengths)));
        s.push_str(&format!("signal_variance = {:e}\n", k.signal_variance));
        s.push_str(&format!("noise_variance = {:e}\n", k.noise_variance));
        s.push_str(&format!("residuals = [{}]\n", list(&k.residuals)));
        s.push_str("inputs = [\n");
        for z in &k.inputs {
            s.push_str(&format!("    [{}],\n", list(z)));
        }
        s.push_str("]\n");
    }
    s
}

/// How many points of a condition were used or dropped, and why.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConditionCounts {
    /// The condition.
    pub condition: String,
    /// Lines read.
    pub total: usize,
    /// Steady, overlap within the limit: used.
    pub used: usize,
    /// Failed (no b).
    pub failed: usize,
    /// Not steady.
    pub unsteady: usize,
    /// Overlap above the limit.
    pub overlapping: usize,
    /// Without groups (not a closed 2D pocket under gravity).
    pub no_groups: usize,
}

/// The points of one condition that count, from its records and their groups (`None`: the
/// design is not a closed 2D pocket), with the counts of those dropped.
pub fn select(
    condition: &str,
    records: &[(PointRecord, Option<PocketGroups>)],
) -> (Vec<PocketPoint>, ConditionCounts) {
    let mut c = ConditionCounts {
        condition: condition.to_string(),
        total: records.len(),
        ..Default::default()
    };
    let mut out = Vec::new();
    for (r, g) in records {
        match quality(r) {
            Quality::Good => {}
            Quality::Failed(_) => {
                c.failed += 1;
                continue;
            }
            Quality::Flagged { unsteady, overlap } => {
                c.unsteady += usize::from(unsteady);
                c.overlapping += usize::from(overlap.is_some());
                continue;
            }
        }
        let (Some(g), Some(b), Some(l)) = (g, r.figures.b, r.box_length) else {
            c.no_groups += 1;
            continue;
        };
        let gravity = r.velocity_amplitude * 2.0 * std::f64::consts::PI * r.frequency / g.gamma;
        c.used += 1;
        out.push(PocketPoint {
            condition: condition.to_string(),
            frequency: r.frequency,
            velocity_amplitude: r.velocity_amplitude,
            groups: *g,
            ln_beta: (b * (l / gravity).sqrt()).ln(),
            ln_error: r.figures.b_stderr.map_or(0.0, |e| e / b),
        });
    }
    (out, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthetic points on a grid of groups with `ln β = c·x + noise` (a deterministic
    /// pseudo-noise of amplitude `noise`), `conditions` of them.
    pub(crate) fn synthetic(c: &[f64; N_FEATURES], noise: f64) -> Vec<PocketPoint> {
        let mut pts = Vec::new();
        let mut k = 0u64;
        // The last number: the condition's contact time at 1 m/s [s] (its stiffness).
        for (ci, (fill, hl, lr, e, tc)) in [
            (0.3, 1.0, 30.0, 0.9, 2e-4),
            (0.5, 0.5, 15.0, 0.9, 1e-4),
            (0.8, 1.5, 50.0, 0.9, 5e-5),
            (0.5, 1.0, 30.0, 0.4, 1e-4),
            (0.3, 0.5, 50.0, 0.5, 2e-4),
            (0.8, 1.0, 15.0, 0.6, 5e-5),
            (0.5, 1.5, 20.0, 0.8, 2e-4),
            (0.3, 0.8, 40.0, 0.7, 1e-4),
        ]
        .into_iter()
        .enumerate()
        {
            for f in [25.0, 50.0] {
                for v in [0.05, 0.1, 0.2, 0.4, 0.8] {
                    let l: f64 = lr * 0.002;
                    let w = 2.0 * std::f64::consts::PI * f;
                    let g = PocketGroups {
                        u: v / (9.81 * l).sqrt(),
                        gamma: v * w / 9.81,
                        fill,
                        height_over_length: hl,
                        length_over_radius: lr,
                        restitution: e,
                        omega_contact_time: w * tc * f64::powf(v, -0.2),
                        friction: 0.3,
                    };
                    let x = g.features();
                    // A fixed ±1 pattern, scaled: zero mean over the grid, not correlated with x.
                    k = k
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let eps = if (k >> 33) & 1 == 0 { noise } else { -noise };
                    pts.push(PocketPoint {
                        condition: format!("c{ci}"),
                        frequency: f,
                        velocity_amplitude: v,
                        groups: g,
                        ln_beta: x.iter().zip(c).map(|(a, b)| a * b).sum::<f64>() + eps,
                        ln_error: 0.0,
                    });
                }
            }
        }
        pts
    }

    const C: [f64; N_FEATURES] = [1.2, -0.6, 0.15, 0.3, -0.4, 0.25, 0.5, 0.2, 0.35];

    #[test]
    fn the_fit_recovers_known_coefficients_from_exact_records() {
        let f = fit(&synthetic(&C, 0.0)).unwrap();
        for (got, want) in f.coefficients.iter().zip(C) {
            assert!((got - want).abs() < 1e-8, "{got} vs {want}");
        }
        assert!(f.residual_sigma < 1e-8);
    }

    #[test]
    fn with_noise_the_residual_sigma_is_the_noise_and_the_coefficients_are_within_errors() {
        let pts = synthetic(&C, 0.1);
        let f = fit(&pts).unwrap();
        // ±0.1 noise: s ≈ 0.1 (n − p correction: slightly above).
        assert!(
            (f.residual_sigma - 0.1).abs() < 0.02,
            "{}",
            f.residual_sigma
        );
        for (i, (got, want)) in f.coefficients.iter().zip(C).enumerate() {
            let err = f.covariance[i][i].sqrt();
            assert!(
                (got - want).abs() < 4.0 * err,
                "{i}: {got} vs {want} ± {err}"
            );
        }
    }

    #[test]
    fn coverage_counts_the_points_inside_one_sigma() {
        // Hand-made held-out points with z = (sim − pred)/σ of 0.5, 1.5, −0.9, −0.2, −1.1, 1.0.
        let base = synthetic(&C, 0.0).remove(0);
        let held: Vec<HeldOut> = [0.5, 1.5, -0.9, -0.2, -1.1, 1.0]
            .iter()
            .map(|z| HeldOut {
                point: PocketPoint {
                    ln_beta: 2.0 + 0.3 * z,
                    ..base.clone()
                },
                predicted: 2.0,
                sigma: 0.3,
            })
            .collect();
        // 0.5, −0.9, −0.2 and 1.0 (the edge counts) are inside: 4 of 6.
        assert!((coverage(&held).unwrap() - 4.0 / 6.0).abs() < 1e-12);
        assert_eq!(coverage(&[]), None);
        let w = worst(&held, 2);
        assert!((w[0].z() - 1.5).abs() < 1e-9 && (w[1].z() + 1.1).abs() < 1e-9);
        // The point's own error widens the interval: σ = hypot(fit σ, own).
        let f = fit(&synthetic(&C, 0.1)).unwrap();
        let mut p = base.clone();
        p.ln_error = 0.3;
        let h = hold_out(&f, &p);
        assert!((h.sigma - f.predict(&p.groups).sigma.hypot(0.3)).abs() < 1e-12);
    }

    #[test]
    fn a_gaussian_scatter_gives_a_coverage_near_68_percent() {
        // Residuals from a fixed quasi-normal sequence (sum of 4 uniforms) of σ = 0.2.
        let mut pts = synthetic(&C, 0.0);
        let mut k = 7u64;
        for p in &mut pts {
            let mut s = 0.0;
            for _ in 0..4 {
                k = k
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                s += (k >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            }
            // Sum of 4 uniforms on [-½, ½]: variance 4/12.
            p.ln_beta += 0.2 * s / (4.0f64 / 12.0).sqrt();
        }
        let cov = coverage(&leave_one_condition_out(&pts)).unwrap();
        assert!((0.55..=0.85).contains(&cov), "{cov}");
    }

    #[test]
    fn leaving_out_a_box_takes_its_softening_twins_with_it() {
        // Two copies of each condition differing only in their stiffness group: a twin.
        let mut pts = synthetic(&C, 0.1);
        let twins: Vec<PocketPoint> = pts
            .iter()
            .map(|p| {
                let mut q = p.clone();
                q.condition.push_str("-stiff");
                q.groups.omega_contact_time *= 0.5;
                q.ln_beta -= C[8] * 2f64.ln();
                q
            })
            .collect();
        pts.extend(twins);
        let by_condition = leave_one_condition_out(&pts);
        let by_box = leave_one_box_out(&pts);
        assert_eq!(by_condition.len(), pts.len());
        assert_eq!(by_box.len(), pts.len());
        // Held out with its twin in the fit, a point is predicted from its own box's noise too;
        // held out by box, not: the predictions differ.
        let same = |a: &HeldOut, b: &HeldOut| {
            a.point.condition == b.point.condition
                && a.point.frequency == b.point.frequency
                && a.point.velocity_amplitude == b.point.velocity_amplitude
        };
        for a in &by_condition {
            let b = by_box.iter().find(|b| same(a, b)).unwrap();
            assert!(
                (a.predicted - b.predicted).abs() > 1e-6,
                "{}",
                a.point.condition
            );
        }
    }

    #[test]
    fn too_few_or_degenerate_points_are_refused() {
        let pts = synthetic(&C, 0.0);
        assert!(matches!(fit(&pts[..5]), Err(FitError::TooFew { .. })));
        // One condition only (its 10 points twice, enough in number): fill, H/L, L/R, e are
        // constant, collinear with the intercept.
        let one: Vec<PocketPoint> = pts
            .iter()
            .chain(&pts)
            .filter(|p| p.condition == "c0")
            .cloned()
            .collect();
        assert_eq!(fit(&one), Err(FitError::Singular));
    }

    #[test]
    fn the_calibration_table_parses_back_and_keeps_every_fitted_point_inside() {
        let pts = synthetic(&C, 0.1);
        let f = fit(&pts).unwrap();
        let d = domain(&pts).unwrap();
        let text = calibration_toml(&f, &d, 0.7, "synthetic");
        let law: crate::physics::pocket::PocketLaw = toml::from_str::<toml::Table>(&text).unwrap()
            ["pocket"]
            .clone()
            .try_into()
            .unwrap();
        law.check().unwrap();
        for p in &pts {
            assert!(
                law.outside(&p.groups).is_empty(),
                "{:?}",
                law.outside(&p.groups)
            );
            let got = law.predict(&p.groups).ln_beta;
            assert!((got - f.predict(&p.groups).ln_beta).abs() < 1e-6);
        }
    }
}
