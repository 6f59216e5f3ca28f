//! The pocket surrogate: `b` of a closed 2D pocket shaken horizontally under gravity, from a
//! low-order fit over the groups of our pocket study (reports/pockets, README "damper regime").
//!
//! A closed, half-full pocket is not the paper's open deep bed: its `b` is not monotonic in `Aω`
//! (issue 12), so neither the fluid law nor the gas law holds. The surrogate interpolates the
//! simulated `ln β` over the sampled groups; it is not a law, and it says so. It holds inside the
//! ranges of the groups it was fitted on (its domain), nowhere else.
//!
//! # Groups (box units)
//! `u = Aω / sqrt(g L)`, `Γ = A ω²/g`, the fill fraction `N π R² / (φ L H)` (φ = 0.82), `H/L`,
//! `L/R`, the grain–wall restitution `e` at the impact speed `Aω` (the material's; softening
//! keeps it), the grain–wall contact time over the drive's time, `ω t_c` (the stiffness group,
//! below), and the friction coefficient `μ`. The damping parameter is reported as `β = b sqrt(L/g)`: `b`
//! is a rate [1/s], and `sqrt(L/g)` is the box's own time, so `β` compares boxes of any size.
//!
//! # The stiffness group `ω t_c`
//! Softening (README "Stiff materials: softening") keeps `e` at every speed but divides `Y*` by `k`, so the
//! contact lasts `k^{2/5}` longer and compresses `k^{2/5}` deeper; `e` cannot see it. `ω t_c`,
//! with `t_c = 3.2181 (m_eff/ρ)^{2/5} (Aω)^{−1/5}`, `ρ = (2/3) (Y*/k) sqrt(R)` the elastic
//! Hertz duration of a grain–wall impact at `Aω` (README "Restitution, contact time"), does:
//! it is how long a contact lasts next to the drive's time `1/ω`. We chose it over the largest
//! compression `ξ_max/R` at `Aω`: in the log-linear fit the two are the same feature up to the
//! others (`ln(ω t_c) − ln(ξ_max/R)` is a combination of `ln Γ`, `ln u`, `ln(L/R)`, the grain size
//! dropping out), so they give the same `b`; they differ in the domain, and there `ξ_max ∝ (Aω)^{4/5}`
//! moves 13× across the sampled speeds, so a real, unsoftened steel pocket at high `Aω` would
//! look like a softened one at low `Aω`, while `t_c ∝ (Aω)^{−1/5}` moves 1.9× and mostly measures
//! the stiffness.
//!
//! # The form
//! `ln β = c · x` with
//! `x = (1, ln u, (ln u)², ln Γ, ln fill, ln(H/L), ln(L/R), ln(1 − e), ln(ω t_c))`:
//! quadratic in `ln u` (the minimum of `b`), log-linear in the rest. `μ` is not a feature: with
//! the two materials sampled it moves with `e` and cannot be told apart; its range bounds the
//! domain. Without kriging the 68 % interval of a prediction is `ln β ± σ` with
//! `σ² = s² + xᵀ C x` (`s` the residual scatter across conditions, `C` the coefficients'
//! covariance).
//!
//! # Kriging of the residuals
//! The trend `c · x` misses whole boxes in one direction (a box whose `b` sits 40 % above it at
//! every speed): the residuals of neighbouring points are correlated. The `[pocket.kriging]`
//! table holds the fitted points' residuals `r_i` at their inputs
//! `z = (ln u, ln Γ, ln fill, ln(H/L), ln(L/R), ln(1 − e), ln(ω t_c))` and a squared-exponential
//! kernel with one length per input ([`crate::stats::kriging`]). The prediction is then
//! `ln β = c · x + k*ᵀ K_y⁻¹ r` and `σ² = xᵀ C x + τ² − k*ᵀ K_y⁻¹ k* + σ_n²`: near sampled points
//! it follows them, far from every one it falls back to the trend with `σ² ≈ xᵀCx + s²`.

use serde::Deserialize;

use super::domain::Bed;
use super::operating::OperatingPoint;
use crate::format::sig;
use crate::stats::kriging::{Kriging, KrigingParams};

/// Names of the features, in the order of [`PocketGroups::features`].
pub const FEATURES: [&str; 9] = [
    "1",
    "ln u",
    "(ln u)^2",
    "ln Γ",
    "ln fill",
    "ln(H/L)",
    "ln(L/R)",
    "ln(1 − e)",
    "ln(ω t_c)",
];

/// Number of features.
pub const N_FEATURES: usize = FEATURES.len();

/// The kriging inputs, as indices into [`FEATURES`] (see [`PocketGroups::kriging_inputs`]): the
/// log-groups of the trend, without its constant and its square.
pub const KRIGING_FEATURES: [usize; 7] = [1, 3, 4, 5, 6, 7, 8];

/// Number of kriging inputs.
pub const N_KRIGING_INPUTS: usize = KRIGING_FEATURES.len();

/// The kriging inputs' names, joined by `sep`.
pub fn kriging_input_names(sep: &str) -> String {
    KRIGING_FEATURES.map(|i| FEATURES[i]).join(sep)
}

/// The groups of a closed pocket at an operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PocketGroups {
    /// `u = Aω / sqrt(g L)` [-].
    pub u: f64,
    /// `Γ = A ω² / g` [-].
    pub gamma: f64,
    /// Fill fraction `N π R² / (φ L H)` [-].
    pub fill: f64,
    /// `H/L` [-].
    pub height_over_length: f64,
    /// `L/R` [-].
    pub length_over_radius: f64,
    /// Grain–wall restitution at the impact speed `Aω` [-].
    pub restitution: f64,
    /// `ω t_c`: the elastic Hertz duration of a grain–wall impact at `Aω` with the softened
    /// modulus, in units of `1/ω` [-] ([`super::domain::WallContact::contact_time_at`]).
    pub omega_contact_time: f64,
    /// Friction coefficient [-].
    pub friction: f64,
}

impl PocketGroups {
    /// The groups of a closed 2D bed shaken horizontally under gravity with a known contact;
    /// `None` otherwise (an open, 3D or vertical bed, g = 0, or no contact law given).
    pub fn of(point: &OperatingPoint, bed: &Bed) -> Option<Self> {
        let gamma = point.gamma()?;
        let contact = bed.wall_contact?;
        if bed.open_top || bed.three_d || bed.vertical || point.gravity <= 0.0 {
            return None;
        }
        let v = point.velocity_amplitude();
        Some(Self {
            u: v / point.sqrt_lg(),
            gamma,
            fill: bed.fill_fraction?,
            height_over_length: bed.height_over_length?,
            length_over_radius: bed.length_over_radius,
            restitution: contact.restitution_at(v),
            omega_contact_time: point.omega() * contact.contact_time_at(v),
            friction: contact.mu,
        })
    }

    /// The feature vector `x` of the surrogate.
    pub fn features(&self) -> [f64; N_FEATURES] {
        let lu = self.u.ln();
        [
            1.0,
            lu,
            lu * lu,
            self.gamma.ln(),
            self.fill.ln(),
            self.height_over_length.ln(),
            self.length_over_radius.ln(),
            (1.0 - self.restitution).max(1e-6).ln(),
            self.omega_contact_time.ln(),
        ]
    }

    /// The kriging inputs `z` (see the module docs): the features without `1` and `(ln u)²`.
    pub fn kriging_inputs(&self) -> Vec<f64> {
        let x = self.features();
        KRIGING_FEATURES.iter().map(|&i| x[i]).collect()
    }

    /// The frequency in the box's own time, `ω sqrt(L/g) = Γ/u` [-]: at a given `u` it fixes
    /// `Γ`, so its sampled range keeps the domain off the (u, Γ) corners no run reached.
    pub fn box_frequency(&self) -> f64 {
        self.gamma / self.u
    }

    /// The groups by their names in a `[pocket.domain]` table, with their symbols.
    fn named(&self) -> [(&'static str, &'static str, f64); 9] {
        [
            ("u", "u = Aω/sqrt(gL)", self.u),
            ("gamma", "Γ", self.gamma),
            ("box_frequency", "ω sqrt(L/g)", self.box_frequency()),
            ("fill", "fill fraction", self.fill),
            ("height_over_length", "H/L", self.height_over_length),
            ("length_over_radius", "L/R", self.length_over_radius),
            ("restitution", "restitution e at Aω", self.restitution),
            (
                "omega_contact_time",
                "contact stiffness ω t_c (grain–wall contact time at Aω, softened, over 1/ω)",
                self.omega_contact_time,
            ),
            ("friction", "μ", self.friction),
        ]
    }
}

/// Where the surrogate holds: the sampled range of each group (inclusive).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PocketDomain {
    /// Range of `u`.
    pub u: [f64; 2],
    /// Range of `Γ`.
    pub gamma: [f64; 2],
    /// Range of `ω sqrt(L/g)`.
    pub box_frequency: [f64; 2],
    /// Range of the fill fraction.
    pub fill: [f64; 2],
    /// Range of `H/L`.
    pub height_over_length: [f64; 2],
    /// Range of `L/R`.
    pub length_over_radius: [f64; 2],
    /// Range of the restitution at `Aω`.
    pub restitution: [f64; 2],
    /// Range of `ω t_c`.
    pub omega_contact_time: [f64; 2],
    /// Range of `μ`.
    pub friction: [f64; 2],
}

impl PocketDomain {
    fn ranges(&self) -> [[f64; 2]; 9] {
        [
            self.u,
            self.gamma,
            self.box_frequency,
            self.fill,
            self.height_over_length,
            self.length_over_radius,
            self.restitution,
            self.omega_contact_time,
            self.friction,
        ]
    }
}

/// The fitted surrogate (the `[pocket]` table of a calibration file).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PocketLaw {
    /// Where the fit comes from.
    pub source: String,
    /// The coefficients `c`, in the order of [`FEATURES`].
    pub coefficients: Vec<f64>,
    /// Their covariance matrix (rows in the order of [`FEATURES`]).
    pub covariance: Vec<Vec<f64>>,
    /// Residual scatter of `ln β` across conditions, `s`.
    pub residual_sigma: f64,
    /// Held-out coverage of the 68 % interval measured when the fit was made (a record).
    pub held_out_coverage: f64,
    /// The sampled ranges of the groups.
    pub domain: PocketDomain,
    /// The kriging of the trend's residuals; without it the trend alone predicts.
    #[serde(default)]
    pub kriging: Option<PocketKriging>,
}

/// The `[pocket.kriging]` table: the fitted points' residuals and the kernel.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PocketKriging {
    /// Kernel length per input, in the units of the inputs ([`KRIGING_FEATURES`]) [-].
    pub lengths: Vec<f64>,
    /// Variance of the correlated part of the residuals, `τ²`.
    pub signal_variance: f64,
    /// Variance of their independent part, `σ_n²`.
    pub noise_variance: f64,
    /// The fitted points' inputs `z`, one row each.
    pub inputs: Vec<Vec<f64>>,
    /// Their residuals `ln β − c · x`, in the same order.
    pub residuals: Vec<f64>,
}

impl PocketKriging {
    /// The conditioned model; `None` when the table does not condition one (shapes, values or a
    /// kernel matrix that is not positive definite).
    pub fn model(&self) -> Option<Kriging> {
        Kriging::new(
            &self.inputs,
            &self.residuals,
            &KrigingParams {
                lengths: self.lengths.clone(),
                signal_variance: self.signal_variance,
                noise_variance: self.noise_variance,
            },
        )
    }
}

/// A surrogate prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PocketPrediction {
    /// Predicted `ln β`.
    pub ln_beta: f64,
    /// Its one-sigma error (68 % interval `ln β ± σ`).
    pub sigma: f64,
}

impl PocketPrediction {
    /// `b` [1/s] for a box of length `box_length` [m] under `gravity` [m/s²]: `β sqrt(g/L)`.
    pub fn b(&self, box_length: f64, gravity: f64) -> f64 {
        self.ln_beta.exp() * (gravity / box_length).sqrt()
    }

    /// The 68 % interval of `b` [1/s].
    pub fn interval(&self, box_length: f64, gravity: f64) -> (f64, f64) {
        let b = self.b(box_length, gravity);
        (b * (-self.sigma).exp(), b * self.sigma.exp())
    }
}

impl PocketLaw {
    /// Checks shapes and values: `N_FEATURES` finite coefficients, a square finite covariance
    /// of that size, a positive finite residual, ordered positive ranges.
    pub fn check(&self) -> Result<(), String> {
        if self.coefficients.len() != N_FEATURES || self.coefficients.iter().any(|c| !c.is_finite())
        {
            return Err(format!(
                "pocket.coefficients must be {N_FEATURES} finite numbers ({})",
                FEATURES.join(", ")
            ));
        }
        if self.covariance.len() != N_FEATURES
            || self
                .covariance
                .iter()
                .any(|r| r.len() != N_FEATURES || r.iter().any(|c| !c.is_finite()))
        {
            return Err(format!(
                "pocket.covariance must be a {N_FEATURES} × {N_FEATURES} table of finite numbers"
            ));
        }
        if !(self.residual_sigma.is_finite() && self.residual_sigma > 0.0) {
            return Err(format!(
                "pocket.residual_sigma = {} must be positive and finite",
                self.residual_sigma
            ));
        }
        let empty = PocketGroups {
            u: 1.0,
            gamma: 1.0,
            fill: 1.0,
            height_over_length: 1.0,
            length_over_radius: 1.0,
            restitution: 0.5,
            omega_contact_time: 0.1,
            friction: 0.5,
        };
        if let Some(k) = &self.kriging {
            let n = k.residuals.len();
            if k.lengths.len() != N_KRIGING_INPUTS
                || k.inputs.len() != n
                || k.inputs.iter().any(|z| z.len() != N_KRIGING_INPUTS)
            {
                return Err(format!(
                    "pocket.kriging: {N_KRIGING_INPUTS} lengths, and one row of \
                     {N_KRIGING_INPUTS} inputs ({}) for each of the {n} residuals",
                    kriging_input_names(", ")
                ));
            }
            if k.model().is_none() {
                return Err(
                    "pocket.kriging does not give a model: lengths and variances must be \
                     positive and finite, inputs and residuals finite"
                        .to_string(),
                );
            }
        }
        for ((name, _, _), [lo, hi]) in empty.named().iter().zip(self.domain.ranges()) {
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi) {
                return Err(format!(
                    "pocket.domain.{name} = [{lo}, {hi}] must be two finite numbers ≥ 0, low ≤ high"
                ));
            }
        }
        Ok(())
    }

    /// Why the groups lie outside the sampled domain; empty when inside.
    pub fn outside(&self, g: &PocketGroups) -> Vec<String> {
        g.named()
            .iter()
            .zip(self.domain.ranges())
            .filter(|((_, _, v), [lo, hi])| !(lo..=hi).contains(&v))
            .map(|((_, label, v), [lo, hi])| {
                format!(
                    "{label} = {} outside [{}, {}]",
                    sig(*v, 3),
                    sig(lo, 3),
                    sig(hi, 3)
                )
            })
            .collect()
    }

    /// The prediction at `g` (whether inside the domain or not: check [`PocketLaw::outside`]).
    /// A kriging table that does not condition a model (refused by [`PocketLaw::check`]) leaves
    /// the trend alone.
    pub fn predict(&self, g: &PocketGroups) -> PocketPrediction {
        let model = self.kriging.as_ref().and_then(PocketKriging::model);
        predict_with(
            &self.coefficients,
            &self.covariance,
            self.residual_sigma,
            model.as_ref(),
            g,
        )
    }
}

/// The trend `ln β = c · x` at the groups `g`, with `σ² = s² + xᵀ C x`; with a kriging model of
/// the residuals, `ln β = c · x + m(z)` and `σ² = xᵀ C x + v(z)` (its mean and variance at the
/// kriging inputs `z`).
pub fn predict_with(
    coefficients: &[f64],
    covariance: &[Vec<f64>],
    residual_sigma: f64,
    kriging: Option<&Kriging>,
    g: &PocketGroups,
) -> PocketPrediction {
    let x = g.features();
    let trend: f64 = x.iter().zip(coefficients).map(|(a, b)| a * b).sum();
    let mut var = 0.0;
    for (i, xi) in x.iter().enumerate() {
        for (j, xj) in x.iter().enumerate() {
            var += xi * covariance[i][j] * xj;
        }
    }
    let (shift, local_var) = match kriging {
        Some(k) => k.predict(&g.kriging_inputs()),
        None => (0.0, residual_sigma * residual_sigma),
    };
    PocketPrediction {
        ln_beta: trend + shift,
        sigma: (var + local_var).max(0.0).sqrt(),
    }
}
