//! The paper's derived numbers from sweep results, as pure functions on [`PointRecord`]s: the
//! constants of the two scaling laws of `b` with their uncertainties, the location of the minimum
//! of `b`, the onset of convection from the maximum convective speed `V`, and the difference
//! between fast- and slow-cooling `b` below and above the glass line.
//!
//! # Which points count
//! A point is *good* when it ran (`status = ok`, a finite `b > 0`), its measured window was steady
//! and its largest overlap stayed at most [`OVERLAP_LIMIT`] of the smaller radius. Everything else
//! is *flagged* ([`Quality`]): it is drawn distinctly and counted. The headline fits use every
//! point that ran with a steady window ([`FitPoints::Steady`]): the paper's soft grains are
//! compressed past 0.1 R already in the fluid regime, so a fit on good points only
//! ([`FitPoints::Strict`], reported beside it) is often empty. Unsteady points are never fitted.
//!
//! # The fit rule for `C_l` and `C_g`
//! In the units of the box, `u = Aω / sqrt(L g)` and `β = b sqrt(L/g)`, the fluid law
//! `b = C_l g/(Aω)` is `β = C_l / u` and the gas law `b = C_g Aω/L` is `β = C_g u`, so points of
//! different boxes pool. The points are chosen by the regime map:
//! 1. points admitted by the [`FitPoints`] policy with `Γ ≥ Γ_glass` (the glass line of the prior calibration, 1) and
//!    `Aω ≥ (Aω)_cr` (our measured onset when `V` was sampled, else the prior's
//!    `k_cr sqrt(R g)`): the others are solid, where no law holds;
//! 2. of these, points with `A` above the triple point (`A > A_t`, prior calibration) are gas
//!    (sublimation);
//! 3. the fluid–gas boundary is fitted: among all splits of the remaining points at a value of
//!    `u` (at least two points on each side), the one with the smallest sum of squared residuals
//!    of `ln β` of the two one-constant fits (fluid below, gas above) is taken. A single law over
//!    all points (fluid only, gas only) competes with the split on the residual variance per
//!    degree of freedom (`n − 1` for one law, `n − 3` for a split: two constants and the split),
//!    so data that cover one branch only give one constant and "not measured" for the other.
//!
//! Each constant is then the geometric-mean fit of [`fit_proportional_log`] (unweighted: the
//! points' own statistical errors are far smaller than their systematic scatter about a law),
//! with the standard error from the scatter.
//!
//! # The onset of convection
//! `(Aω)_cr` is where `V` first exceeds [`ONSET_FRACTION`] of `Aω`: for each frequency, scanning
//! the points upward in `Aω`, the geometric mean of the last point below and the first point at
//! or above the fraction (a bracket of two grid points; a frequency whose lowest point is
//! already above, or whose highest is still below, only bounds the onset and is left out). The
//! frequencies' onsets are pooled as a geometric mean; its error combines their scatter with the
//! bracket widths (a uniform distribution in `ln Aω` over each bracket).

use std::collections::BTreeMap;

use crate::physics::operating;
use crate::physics::regime::Calibration;
use crate::stats::fit_proportional_log;
use crate::stats::plain::{self, mean};
use crate::studies::sweep::{PointRecord, Protocol, Status};

/// Largest overlap (fraction of the smaller radius) of a point that is fitted and drawn normally.
pub const OVERLAP_LIMIT: f64 = 0.1;

/// `V / Aω` that marks the onset of convection.
pub const ONSET_FRACTION: f64 = 0.1;

/// The paper's numbers (Salueña, Pöschel & Esipov 1999), for the side-by-side table.
pub mod published {
    /// `C_l` of the fluid law (best fit of its Fig. 3a).
    pub const C_L: f64 = 0.45;
    /// `C_g` of the gas law.
    pub const C_G: f64 = 0.1;
    /// Minimum of `b` (fluid–gas boundary) in units of `sqrt(L g)`.
    pub const MINIMUM_IN_SQRT_LG: f64 = 2.1;
    /// Onset of convection [m/s] (≈ 60 cm/s).
    pub const ONSET: f64 = 0.6;
    /// `k_cr = (Aω)_cr / sqrt(R g)` at `R ≈ 1 cm` (our reading; the radius is not in our copy).
    pub const K_CR: f64 = 1.9;
}

/// Why a point is not fitted.
#[derive(Debug, Clone, PartialEq)]
pub enum Quality {
    /// Steady, overlap within [`OVERLAP_LIMIT`].
    Good,
    /// Did not run, or gave no `b` (the error).
    Failed(String),
    /// Ran but flagged: not steady, and/or overlap above the limit.
    Flagged {
        /// The window was not steady.
        unsteady: bool,
        /// The overlap ratio, if above the limit.
        overlap: Option<f64>,
    },
}

/// The quality of a results line.
pub fn quality(r: &PointRecord) -> Quality {
    if r.status == Status::Failed {
        return Quality::Failed(r.error.clone().unwrap_or_else(|| "failed".into()));
    }
    match r.figures.b {
        Some(b) if b.is_finite() && b > 0.0 => {}
        _ => return Quality::Failed("no positive b measured".into()),
    }
    let unsteady = r.figures.steady == Some(false);
    let overlap = r.figures.max_overlap_ratio.filter(|&o| o > OVERLAP_LIMIT);
    if unsteady || overlap.is_some() {
        Quality::Flagged { unsteady, overlap }
    } else {
        Quality::Good
    }
}

/// How many points of a set are good or why not.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// All lines.
    pub total: usize,
    /// Good points.
    pub good: usize,
    /// Failed points.
    pub failed: usize,
    /// Not steady (and ran).
    pub unsteady: usize,
    /// Overlap above the limit (and ran); a point may be both unsteady and overlapping.
    pub overlapping: usize,
    /// Ran but flagged (unsteady or overlapping or both).
    pub flagged: usize,
}

/// Counts the qualities of `records`.
pub fn counts(records: &[PointRecord]) -> Counts {
    let mut c = Counts {
        total: records.len(),
        ..Default::default()
    };
    for r in records {
        match quality(r) {
            Quality::Good => c.good += 1,
            Quality::Failed(_) => c.failed += 1,
            Quality::Flagged { unsteady, overlap } => {
                c.flagged += 1;
                c.unsteady += usize::from(unsteady);
                c.overlapping += usize::from(overlap.is_some());
            }
        }
    }
    c
}

/// Box length and grain radius for lines that do not carry them (older results files).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fallback {
    /// Box length `L` [m].
    pub box_length: Option<f64>,
    /// Mean radius `R` [m].
    pub radius: Option<f64>,
}

/// A results line with the numbers the paper's figures are drawn in.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperPoint {
    /// Index into the records given.
    pub index: usize,
    /// Protocol.
    pub protocol: Protocol,
    /// `f` [Hz].
    pub frequency: f64,
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// `A` [m].
    pub amplitude: f64,
    /// `Γ`.
    pub gamma: f64,
    /// `g` [m/s²] (`A ω²/Γ`).
    pub gravity: f64,
    /// `L` [m].
    pub box_length: f64,
    /// `R` [m].
    pub radius: f64,
    /// `b` [1/s] (`None` for a failed point).
    pub b: Option<f64>,
    /// Its standard error.
    pub b_stderr: Option<f64>,
    /// `V` [m/s], if sampled.
    pub v_max: Option<f64>,
    /// Good or why not.
    pub quality: Quality,
}

impl PaperPoint {
    /// `sqrt(L g)` [m/s].
    pub fn sqrt_lg(&self) -> f64 {
        (self.box_length * self.gravity).sqrt()
    }
    /// `sqrt(R g)` [m/s].
    pub fn sqrt_rg(&self) -> f64 {
        (self.radius * self.gravity).sqrt()
    }
    /// `u = Aω / sqrt(L g)`.
    pub fn u(&self) -> f64 {
        self.velocity_amplitude / self.sqrt_lg()
    }
    /// `β = b sqrt(L/g)` (good or flagged points with a `b`).
    pub fn beta(&self) -> Option<f64> {
        self.b.map(|b| b * (self.box_length / self.gravity).sqrt())
    }
    /// `ω sqrt(L/g)`.
    pub fn dimensionless_frequency(&self) -> f64 {
        operating::dimensionless_frequency(
            operating::omega(self.frequency),
            self.box_length,
            self.gravity,
        )
    }
    /// `A / L`.
    pub fn dimensionless_amplitude(&self) -> f64 {
        self.amplitude / self.box_length
    }
    /// Whether the point is good.
    pub fn good(&self) -> bool {
        self.quality == Quality::Good
    }
}

/// Why the records cannot be read as paper points.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PaperError {
    /// A line lacks `L` or `R` and no fallback was given.
    #[error("{sweep}: f = {frequency} Hz, Aω = {velocity_amplitude} m/s: the line does not record the {what} (written by an older version); give {flag}")]
    Missing {
        /// Sweep name.
        sweep: String,
        /// `f`.
        frequency: f64,
        /// `Aω`.
        velocity_amplitude: f64,
        /// What is missing.
        what: &'static str,
        /// The option that supplies it.
        flag: &'static str,
    },
}

/// The paper points of `records`; lines without gravity (`Γ` null) are left out (the paper's
/// numbers all need `g`).
pub fn paper_points(
    records: &[PointRecord],
    fallback: Fallback,
) -> Result<Vec<PaperPoint>, PaperError> {
    let mut out = Vec::new();
    for (index, r) in records.iter().enumerate() {
        let Some(gamma) = r.gamma.filter(|g| g.is_finite() && *g > 0.0) else {
            continue;
        };
        let missing = |what, flag| PaperError::Missing {
            sweep: r.sweep.clone(),
            frequency: r.frequency,
            velocity_amplitude: r.velocity_amplitude,
            what,
            flag,
        };
        let box_length = r
            .box_length
            .or(fallback.box_length)
            .ok_or_else(|| missing("box length", "--box-length"))?;
        let radius = r
            .radius
            .or(fallback.radius)
            .ok_or_else(|| missing("grain radius", "--radius"))?;
        let omega = operating::omega(r.frequency);
        let quality = quality(r);
        out.push(PaperPoint {
            index,
            protocol: r.protocol,
            frequency: r.frequency,
            velocity_amplitude: r.velocity_amplitude,
            amplitude: r.amplitude,
            gamma,
            gravity: r.amplitude * omega * omega / gamma,
            box_length,
            radius,
            b: if matches!(quality, Quality::Failed(_)) {
                None
            } else {
                r.figures.b
            },
            b_stderr: r.figures.b_stderr,
            v_max: r.figures.max_convective_speed.filter(|v| v.is_finite()),
            quality,
        });
    }
    Ok(out)
}

/// A fitted constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fitted {
    /// Value.
    pub value: f64,
    /// Standard error (`None` from one point).
    pub stderr: Option<f64>,
    /// Points used.
    pub n: usize,
}

impl Fitted {
    /// Relative standard error.
    pub fn rel(&self) -> Option<f64> {
        self.stderr.map(|e| e / self.value)
    }
}

/// Which regime a point was fitted in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// Not fitted (flagged, solid, or no `b`).
    None,
    /// Fluid law.
    Fluid,
    /// Gas law.
    Gas,
}

/// The fits of the two laws.
#[derive(Debug, Clone, PartialEq)]
pub struct LawFits {
    /// `C_l`, if any fluid points.
    pub c_l: Option<Fitted>,
    /// `C_g`, if any gas points.
    pub c_g: Option<Fitted>,
    /// The split in `u = Aω/sqrt(L g)` between the fluid and the gas points, if both exist.
    pub split_u: Option<f64>,
    /// The branch of each point (same order as the points given).
    pub branch: Vec<Branch>,
    /// `(Aω)_cr` [m/s] used to leave out the solid, and where it came from.
    pub onset_used: (f64, &'static str),
}

impl LawFits {
    /// The minimum of `C_l/u + C_g u`, i.e. `sqrt(C_l/C_g)`, in units of `sqrt(L g)`, with its
    /// standard error (`C_l`, `C_g` independent).
    pub fn minimum(&self) -> Option<(f64, Option<f64>)> {
        let (l, g) = (self.c_l?, self.c_g?);
        let m = (l.value / g.value).sqrt();
        let e = match (l.rel(), g.rel()) {
            (Some(a), Some(b)) => Some(m * 0.5 * a.hypot(b)),
            _ => None,
        };
        Some((m, e))
    }
}

/// Sum of squared residuals of `ln β = ln C + s ln u` (slope `s` fixed, `ln C` fitted).
fn sse(pts: &[(f64, f64)], slope: f64) -> f64 {
    if pts.is_empty() {
        return 0.0;
    }
    let z: Vec<f64> = pts.iter().map(|(lu, lb)| lb - slope * lu).collect();
    let m = mean(&z);
    z.iter().map(|v| (v - m).powi(2)).sum()
}

fn fit_const(pts: &[(f64, f64)], slope: f64) -> Option<Fitted> {
    if pts.is_empty() {
        return None;
    }
    // β = C · u^slope as y = C f(x) with f = u^slope.
    let fx: Vec<f64> = pts.iter().map(|(lu, _)| (slope * lu).exp()).collect();
    let y: Vec<f64> = pts.iter().map(|(_, lb)| lb.exp()).collect();
    let f = fit_proportional_log(&fx, &y, None).ok()?;
    Some(Fitted {
        value: f.c,
        stderr: f.c_err,
        n: pts.len(),
    })
}

/// Which points a fit may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitPoints {
    /// Points that ran with a steady window, whatever their overlap (the soft paper preset
    /// compresses grains past 0.1 R already in the fluid regime; this is the headline fit).
    Steady,
    /// Good points only: steady and overlap ≤ [`OVERLAP_LIMIT`].
    Strict,
}

impl FitPoints {
    /// Whether `p` may be fitted.
    pub fn admits(self, p: &PaperPoint) -> bool {
        match (self, &p.quality) {
            (_, Quality::Good) => true,
            (FitPoints::Steady, Quality::Flagged { unsteady, .. }) => !unsteady,
            _ => false,
        }
    }
}

/// Fits `C_l` and `C_g` by the rule of the module docs. `onset` is our measured `(Aω)_cr` [m/s]
/// (from [`onset`]), `None` to use the prior calibration's `k_cr sqrt(R g)`.
pub fn fit_laws(
    points: &[PaperPoint],
    prior: &Calibration,
    onset: Option<f64>,
    which: FitPoints,
) -> LawFits {
    let onset_of = |p: &PaperPoint| match onset {
        Some(v) => v,
        None => prior.k_cr.value * p.sqrt_rg(),
    };
    let mut eligible = Vec::new(); // (point index, ln u, ln β, forced gas)
    for (i, p) in points.iter().enumerate() {
        let Some(beta) = p.beta() else { continue };
        if !which.admits(p)
            || p.gamma < prior.glass_gamma.value
            || p.velocity_amplitude < onset_of(p)
        {
            continue;
        }
        let forced = p.amplitude > prior.triple_amplitude.value * p.box_length;
        eligible.push((i, p.u().ln(), beta.ln(), forced));
    }
    let mut branch = vec![Branch::None; points.len()];
    let onset_used = match (onset, points.first()) {
        (Some(v), _) => (v, "our onset of V"),
        (None, Some(p)) => (
            prior.k_cr.value * p.sqrt_rg(),
            "prior k_cr sqrt(R g) (V not measured)",
        ),
        (None, None) => (f64::NAN, "no points"),
    };
    if eligible.is_empty() {
        return LawFits {
            c_l: None,
            c_g: None,
            split_u: None,
            branch,
            onset_used,
        };
    }
    let forced: Vec<(f64, f64)> = eligible
        .iter()
        .filter(|e| e.3)
        .map(|e| (e.1, e.2))
        .collect();
    let mut free: Vec<(usize, f64, f64)> = eligible
        .iter()
        .filter(|e| !e.3)
        .map(|e| (e.0, e.1, e.2))
        .collect();
    free.sort_by(|a, b| a.1.total_cmp(&b.1));
    let n = eligible.len();
    let pairs = |s: &[(usize, f64, f64)]| s.iter().map(|e| (e.1, e.2)).collect::<Vec<_>>();
    // Candidate models: k = number of free points on the fluid side (0 = all gas, len = all fluid).
    let mut best: Option<(f64, usize)> = None;
    for k in 0..=free.len() {
        let (fl, ga) = free.split_at(k);
        let mut gas = pairs(ga);
        gas.extend_from_slice(&forced);
        let single = fl.is_empty() || gas.is_empty();
        if !single && (fl.len() < 2 || gas.len() < 2) {
            continue;
        }
        // The gas law holds only at Aω ≳ √(Lg) (paper): no gas side below u = 1.
        if !ga.is_empty() && ga[0].1 < 0.0 {
            continue;
        }
        // A split at equal u cannot separate points.
        if !single && k > 0 && k < free.len() && (free[k].1 - free[k - 1].1).abs() < 1e-12 {
            continue;
        }
        let params = if single { 1 } else { 3 };
        let ss = sse(&pairs(fl), -1.0) + sse(&gas, 1.0);
        let dof = n.saturating_sub(params).max(1) as f64;
        let score = ss / dof;
        if best.is_none_or(|(s, _)| score < s - 1e-15) {
            best = Some((score, k));
        }
    }
    let k = best.map_or(free.len(), |b| b.1);
    let (fl, ga) = free.split_at(k);
    for e in fl {
        branch[e.0] = Branch::Fluid;
    }
    for e in ga {
        branch[e.0] = Branch::Gas;
    }
    for e in eligible.iter().filter(|e| e.3) {
        branch[e.0] = Branch::Gas;
    }
    let mut gas = pairs(ga);
    gas.extend_from_slice(&forced);
    let split_u = (!fl.is_empty() && !gas.is_empty() && !ga.is_empty())
        .then(|| (0.5 * (fl[fl.len() - 1].1 + ga[0].1)).exp());
    LawFits {
        c_l: fit_const(&pairs(fl), -1.0),
        c_g: fit_const(&gas, 1.0),
        split_u,
        branch,
        onset_used,
    }
}

/// The onset of convection at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyOnset {
    /// `f` [Hz].
    pub frequency: f64,
    /// `(Aω)_cr` [m/s], geometric mean of the bracket.
    pub onset: f64,
    /// The bracket `(below, at or above)` [m/s].
    pub bracket: (f64, f64),
    /// `sqrt(R g)` of these points [m/s].
    pub sqrt_rg: f64,
}

/// The onset of convection pooled over frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct Onset {
    /// `(Aω)_cr` [m/s].
    pub value: f64,
    /// Its standard error [m/s].
    pub stderr: f64,
    /// `k_cr = (Aω)_cr / sqrt(R g)`.
    pub k_cr: f64,
    /// Its standard error.
    pub k_cr_stderr: f64,
    /// The frequencies that bracket it.
    pub per_frequency: Vec<FrequencyOnset>,
    /// Frequencies with `V` that do not bracket it, with why.
    pub unbracketed: Vec<(f64, String)>,
}

/// Groups the indices of `points` by frequency (bit pattern of the rounded value).
fn by_frequency(
    points: &[PaperPoint],
    keep: impl Fn(&PaperPoint) -> bool,
) -> BTreeMap<u64, Vec<&PaperPoint>> {
    let mut m: BTreeMap<u64, Vec<&PaperPoint>> = BTreeMap::new();
    for p in points.iter().filter(|p| keep(p)) {
        let key = (p.frequency * 1e6).round() as u64;
        m.entry(key).or_default().push(p);
    }
    for v in m.values_mut() {
        v.sort_by(|a, b| a.velocity_amplitude.total_cmp(&b.velocity_amplitude));
    }
    m
}

/// `(Aω)_cr` from the onset of `V` (rule in the module docs); `None` without any bracket. Points
/// that ran count (flagged ones too: `V` does not need a steady `b`), failed ones do not.
pub fn onset(points: &[PaperPoint]) -> Option<Onset> {
    let groups = by_frequency(points, |p| {
        p.v_max.is_some() && !matches!(p.quality, Quality::Failed(_))
    });
    let mut per = Vec::new();
    let mut unbracketed = Vec::new();
    for pts in groups.values() {
        let f = pts[0].frequency;
        // Average the protocols at the same Aω: take them in order, both count.
        let above =
            |p: &PaperPoint| p.v_max.unwrap_or(0.0) >= ONSET_FRACTION * p.velocity_amplitude;
        match pts.iter().position(|p| above(p)) {
            None => unbracketed.push((
                f,
                format!(
                    "V < {ONSET_FRACTION} Aω up to {:.3} m/s",
                    pts[pts.len() - 1].velocity_amplitude
                ),
            )),
            Some(0) => unbracketed.push((
                f,
                format!(
                    "V ≥ {ONSET_FRACTION} Aω already at the lowest point, {:.3} m/s",
                    pts[0].velocity_amplitude
                ),
            )),
            Some(k) => {
                let (lo, hi) = (pts[k - 1].velocity_amplitude, pts[k].velocity_amplitude);
                per.push(FrequencyOnset {
                    frequency: f,
                    onset: (lo * hi).sqrt(),
                    bracket: (lo, hi),
                    sqrt_rg: pts[k].sqrt_rg(),
                });
            }
        }
    }
    if per.is_empty() {
        return None;
    }
    let n = per.len() as f64;
    let pool = |vals: Vec<f64>| -> (f64, f64) {
        let l: Vec<f64> = vals.iter().map(|v| v.ln()).collect();
        let m = mean(&l);
        let scatter = if l.len() > 1 {
            l.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n
        } else {
            0.0
        };
        let bracket: f64 = per
            .iter()
            .map(|o| (0.5 * (o.bracket.1 / o.bracket.0).ln()).powi(2) / 3.0)
            .sum::<f64>()
            / (n * n);
        let v = m.exp();
        (v, v * (scatter + bracket).sqrt())
    };
    let (value, stderr) = pool(per.iter().map(|o| o.onset).collect());
    let (k_cr, k_cr_stderr) = pool(per.iter().map(|o| o.onset / o.sqrt_rg).collect());
    Some(Onset {
        value,
        stderr,
        k_cr,
        k_cr_stderr,
        per_frequency: per,
        unbracketed,
    })
}

/// Root-mean-square of a set of log ratios, with the count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rms {
    /// `sqrt(mean(r²))`.
    pub rms: f64,
    /// Values.
    pub n: usize,
}

fn rms(v: &[f64]) -> Option<Rms> {
    Some(Rms {
        rms: plain::rms(v)?,
        n: v.len(),
    })
}

/// Fast against slow cooling, below and above the glass line.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CoolingScatter {
    /// rms of `ln(b_fast / b_slow)`, `Γ < Γ_glass`: each fast point against the slow chain of
    /// its frequency, interpolated linearly in `ln b` over `ln Aω` between the two slow points
    /// around it (or at the same `Aω`).
    pub fast_vs_slow_below: Option<Rms>,
    /// The same, `Γ ≥ Γ_glass`.
    pub fast_vs_slow_above: Option<Rms>,
    /// Roughness of each protocol's curves: rms deviation of `ln b` of a point from the line
    /// (in `ln b` over `ln Aω`) through its two neighbours of the same frequency and protocol,
    /// all three on the same side of the glass line. `[fast below, fast above, slow below, slow
    /// above]`.
    pub roughness: [Option<Rms>; 4],
}

/// Interpolates `ln b` at `ln v` between the points around it (sorted by `Aω`).
fn interp_ln_b(pts: &[&PaperPoint], v: f64) -> Option<f64> {
    let lv = v.ln();
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (la, lb) = (a.velocity_amplitude.ln(), b.velocity_amplitude.ln());
        if (la - lv).abs() < 1e-9 {
            return Some(a.b?.ln());
        }
        if la < lv && lv <= lb + 1e-9 {
            let t = (lv - la) / (lb - la);
            return Some((1.0 - t) * a.b?.ln() + t * b.b?.ln());
        }
    }
    if pts.len() == 1 && (pts[0].velocity_amplitude.ln() - lv).abs() < 1e-9 {
        return Some(pts[0].b?.ln());
    }
    None
}

/// The scatter of fast against slow cooling (steady points, as the headline fits).
pub fn cooling_scatter(points: &[PaperPoint], glass_gamma: f64) -> CoolingScatter {
    let keep =
        |p: &PaperPoint, pr| FitPoints::Steady.admits(p) && p.b.is_some() && p.protocol == pr;
    let slow = by_frequency(points, |p| keep(p, Protocol::Slow));
    let fast = by_frequency(points, |p| keep(p, Protocol::Fast));
    let (mut below, mut above) = (Vec::new(), Vec::new());
    for (key, fpts) in &fast {
        let Some(spts) = slow.get(key) else { continue };
        for p in fpts {
            if let (Some(ls), Some(b)) = (interp_ln_b(spts, p.velocity_amplitude), p.b) {
                let r = b.ln() - ls;
                if p.gamma < glass_gamma {
                    below.push(r);
                } else {
                    above.push(r);
                }
            }
        }
    }
    let mut rough: [Vec<f64>; 4] = Default::default();
    for (slot, groups) in [(0, &fast), (2, &slow)] {
        for pts in groups.values() {
            for w in pts.windows(3) {
                let side = |p: &PaperPoint| p.gamma < glass_gamma;
                if side(w[0]) != side(w[1]) || side(w[1]) != side(w[2]) {
                    continue;
                }
                let (Some(b0), Some(b1), Some(b2)) = (w[0].b, w[1].b, w[2].b) else {
                    continue;
                };
                let (l0, l1, l2) = (
                    w[0].velocity_amplitude.ln(),
                    w[1].velocity_amplitude.ln(),
                    w[2].velocity_amplitude.ln(),
                );
                let t = (l1 - l0) / (l2 - l0);
                let r = b1.ln() - ((1.0 - t) * b0.ln() + t * b2.ln());
                rough[slot + usize::from(!side(w[1]))].push(r);
            }
        }
    }
    CoolingScatter {
        fast_vs_slow_below: rms(&below),
        fast_vs_slow_above: rms(&above),
        roughness: [
            rms(&rough[0]),
            rms(&rough[1]),
            rms(&rough[2]),
            rms(&rough[3]),
        ],
    }
}

/// Every derived number of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperNumbers {
    /// The fits of the two laws on the steady points ([`FitPoints::Steady`]).
    pub laws: LawFits,
    /// The same on the good points only ([`FitPoints::Strict`]).
    pub laws_strict: LawFits,
    /// The onset of convection, if `V` brackets it anywhere.
    pub onset: Option<Onset>,
    /// Fast against slow cooling.
    pub scatter: CoolingScatter,
    /// The lowest good `b` among the fitted points: `(Aω / sqrt(L g), f, Aω)`.
    pub lowest_b: Option<(f64, f64, f64)>,
    /// Quality counts over all lines.
    pub counts: Counts,
}

/// Derives every number from the records (glass line and triple point from `prior`).
pub fn derive(records: &[PointRecord], points: &[PaperPoint], prior: &Calibration) -> PaperNumbers {
    let onset = onset(points);
    let laws = fit_laws(
        points,
        prior,
        onset.as_ref().map(|o| o.value),
        FitPoints::Steady,
    );
    let laws_strict = fit_laws(
        points,
        prior,
        onset.as_ref().map(|o| o.value),
        FitPoints::Strict,
    );
    let lowest_b = points
        .iter()
        .zip(&laws.branch)
        .filter(|(_, b)| **b != Branch::None)
        .filter_map(|(p, _)| p.beta().map(|beta| (beta, p)))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, p)| (p.u(), p.frequency, p.velocity_amplitude));
    PaperNumbers {
        scatter: cooling_scatter(points, prior.glass_gamma.value),
        laws,
        laws_strict,
        onset,
        lowest_b,
        counts: counts(records),
    }
}

fn toml_str(s: &str) -> String {
    serde_json::to_string(s).expect("a string serialises")
}

/// A calibration file (the format `regime::Calibration::parse` reads) with our `C_l`, `C_g`,
/// `k_cr` where measured; constants not measured (and the glass line and triple point, which the
/// sweeps do not fit) keep the prior's value, uncertainty and source, said so in their source.
/// A constant fitted from one point (no error) keeps the prior's relative uncertainty.
/// A constant pooled over frequencies, as the calibration takes it: the geometric mean of the
/// per-frequency constants, its relative error from their scatter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PooledConstant {
    /// Value.
    pub value: f64,
    /// Relative standard error from the between-frequency scatter.
    pub rel: f64,
    /// Frequencies pooled.
    pub frequencies: usize,
    /// Points behind them.
    pub points: usize,
}

/// The calibration file of these results: `C_l` and `C_g` pooled over frequencies where
/// `pooled` gives them (`[C_l, C_g]`; a systematic spread between frequencies is the honest
/// error of a constant the map applies at any frequency), else the headline fit.
pub fn calibration_toml(
    numbers: &PaperNumbers,
    pooled: [Option<PooledConstant>; 2],
    prior: &Calibration,
    files: &[String],
) -> String {
    let source = format!("our sweeps: {}", files.join(", "));
    let mut s = String::new();
    s.push_str("# Constants of the regime map and of the scaling laws of b, fitted by\n");
    s.push_str(
        "# `damper figures` (src/design/paper.rs documents the rules) from the results files\n",
    );
    s.push_str(
        "# named in `source`. Constants the sweeps do not measure keep the previous values.\n\n",
    );
    s.push_str(&format!("source = {}\n", toml_str(&source)));
    let mut section = |name: &str,
                       fitted: Option<(f64, Option<f64>, String)>,
                       prior_c: &crate::physics::regime::Constant| {
        s.push_str(&format!("\n[{name}]\n"));
        match fitted {
            Some((v, rel, how)) => {
                let (rel, note) = match rel {
                    Some(r) if r.is_finite() && r >= 0.0 => (r, String::new()),
                    _ => (
                        prior_c.rel_uncertainty,
                        " (error not estimable from one point: the prior's relative uncertainty)"
                            .to_string(),
                    ),
                };
                s.push_str(&format!("value = {v:.6}\nrel_uncertainty = {rel:.6}\n"));
                s.push_str(&format!(
                    "source = {}\n",
                    toml_str(&format!("{source}: {how}{note}"))
                ));
            }
            None => {
                s.push_str(&format!(
                    "value = {}\nrel_uncertainty = {}\n",
                    prior_c.value, prior_c.rel_uncertainty
                ));
                s.push_str(&format!(
                    "source = {}\n",
                    toml_str(&format!(
                        "not measured in our sweeps; kept: {}",
                        prior_c.source
                    ))
                ));
            }
        }
    };
    let l = &numbers.laws;
    let pooled_or = |p: Option<PooledConstant>, fit: Option<Fitted>, law: &str, kind: &str| match p
    {
        Some(p) => Some((
            p.value,
            Some(p.rel),
            format!(
                "b = {law} pooled over {} frequencies ({} {kind} points): the geometric mean \
                     of the per-frequency constants, its error from their scatter",
                p.frequencies, p.points
            ),
        )),
        None => fit.map(|f| {
            (
                f.value,
                f.rel(),
                format!("fit of b = {law} to {} {kind} points", f.n),
            )
        }),
    };
    section(
        "c_l",
        pooled_or(pooled[0], l.c_l, "C_l g/(Aω)", "fluid"),
        &prior.c_l,
    );
    section(
        "c_g",
        pooled_or(pooled[1], l.c_g, "C_g Aω/L", "gas"),
        &prior.c_g,
    );
    section(
        "k_cr",
        numbers.onset.as_ref().map(|o| {
            (
                o.k_cr,
                Some(o.k_cr_stderr / o.k_cr),
                format!(
                    "onset of V ≥ {ONSET_FRACTION} Aω at {} frequencies",
                    o.per_frequency.len()
                ),
            )
        }),
        &prior.k_cr,
    );
    section("glass_gamma", None, &prior.glass_gamma);
    section("triple_amplitude", None, &prior.triple_amplitude);
    if let Some(d) = &prior.domain {
        // The sweeps ran on the prior's scene; its domain is kept as the prior states it.
        s.push_str(&format!(
            "\n[domain]\nsource = {}\nopen_top = {}\nlength_over_radius = [{:?}, {:?}]\nbed_layers = [{:?}, {:?}]\n",
            toml_str(&format!("kept from the prior: {}", d.source)),
            d.open_top,
            d.length_over_radius[0],
            d.length_over_radius[1],
            d.bed_layers[0],
            d.bed_layers[1]
        ));
    }
    s
}
