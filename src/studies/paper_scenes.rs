//! Candidate scenes for the paper reproduction (`reports/paper/README.md`, "Candidate scenes"):
//! the paper does not give its grain count, radii or top boundary, so each candidate scene runs
//! the same reduced grid (fast cooling at one frequency) and is scored against what the paper
//! states — the fluid constant `C_l`, the gas constant `C_g`, the depth and the position of the
//! minimum of `b` — by the rms of the logarithmic misfits. A screening, not a result: on a few
//! points of one frequency and one seed, so every value says how many of its points were not
//! steady. Pure functions on [`PointRecord`]s.

use std::collections::BTreeMap;

use super::paper_checks::PAPER_MINIMUM_SPEED;
use super::sweep::{PointRecord, Protocol, Status};
use crate::stats::plain::{geo_mean, rms};

/// The paper's fluid constant in `b = C_l g/(Aω)`.
pub const PAPER_C_L: f64 = 0.45;
/// The paper's gas constant in `b = C_g Aω/L`.
pub const PAPER_C_G: f64 = 0.1;
/// The paper's lowest `b` [1/s]: the two laws meet at `2 sqrt(C_l C_g g/L)` = 0.67 1/s (1 m box).
pub const PAPER_B_MIN: f64 = 0.67;
/// `Aω` window of the fluid constant [m/s]: from the paper's onset of convection (≈ 0.6 m/s)
/// to half the paper's minimum, where the fluid law alone holds.
pub const FLUID_WINDOW: (f64, f64) = (0.6, 0.5 * PAPER_MINIMUM_SPEED);
/// Least `Aω` of the gas constant [m/s]: twice the paper's minimum, where the gas law alone holds.
pub const GAS_FROM: f64 = 2.0 * PAPER_MINIMUM_SPEED;

/// A constant estimated on a candidate's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Geometric mean over the points.
    pub value: f64,
    /// Points.
    pub n: usize,
    /// Of which not steady.
    pub unsteady: usize,
}

/// The lowest `b` a candidate measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lowest {
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// `b` [1/s].
    pub b: f64,
    /// Whether points on both sides have a higher `b` (not the end of the grid).
    pub bracketed: bool,
    /// Whether that point was steady.
    pub steady: bool,
}

/// One candidate scene scored against the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its name (the sweep's name; the chosen scene's is given by the caller).
    pub name: String,
    /// Grains.
    pub grains: usize,
    /// Mean radius [m], where recorded.
    pub radius: Option<f64>,
    /// Frequency of its grid [Hz].
    pub frequency: f64,
    /// Points that ran.
    pub ran: usize,
    /// Of which steady.
    pub steady: usize,
    /// Points that failed, in all and up to the paper's minimum of `b`.
    pub failed: (usize, usize),
    /// Largest compression over the smaller radius among the points up to the paper's minimum.
    pub max_overlap: f64,
    /// `C_l`: `b Aω/g` over the points in [`FLUID_WINDOW`] with `Γ ≥ 1`.
    pub c_l: Option<Estimate>,
    /// `C_g`: `b L/(Aω)` over the points from [`GAS_FROM`].
    pub c_g: Option<Estimate>,
    /// The lowest `b` measured.
    pub lowest: Option<Lowest>,
    /// rms of the natural logs of ours over the paper's for `C_l`, `C_g`, the lowest `b` and its
    /// `Aω` (those measured), and how many of the four entered.
    pub misfit: Option<(f64, usize)>,
}

fn estimate(pts: &[&PointRecord], value: impl Fn(&PointRecord, f64) -> f64) -> Option<Estimate> {
    let v: Vec<f64> = pts
        .iter()
        .filter_map(|r| Some(value(r, r.figures.b?)))
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    (!v.is_empty()).then(|| Estimate {
        value: geo_mean(&v),
        n: v.len(),
        unsteady: pts
            .iter()
            .filter(|r| r.figures.steady != Some(true))
            .count(),
    })
}

/// Scores one candidate's points (one frequency, fast cooling; gravity `g` [m/s²]).
pub fn score(name: &str, points: &[&PointRecord], g: f64) -> Candidate {
    let mut ran: Vec<&PointRecord> = points
        .iter()
        .copied()
        .filter(|r| r.status == Status::Ok && r.figures.b.is_some_and(|b| b > 0.0))
        .collect();
    ran.sort_by(|a, b| a.velocity_amplitude.total_cmp(&b.velocity_amplitude));
    let below_min = |r: &PointRecord| r.velocity_amplitude <= PAPER_MINIMUM_SPEED * (1.0 + 1e-9);
    let failed: Vec<&&PointRecord> = points
        .iter()
        .filter(|r| r.status == Status::Failed)
        .collect();
    let fluid: Vec<&PointRecord> = ran
        .iter()
        .copied()
        .filter(|r| {
            (FLUID_WINDOW.0..=FLUID_WINDOW.1).contains(&r.velocity_amplitude)
                && r.gamma.is_some_and(|g| g >= 1.0)
        })
        .collect();
    let gas: Vec<&PointRecord> = ran
        .iter()
        .copied()
        .filter(|r| r.velocity_amplitude >= GAS_FROM * (1.0 - 1e-9))
        .collect();
    let c_l = estimate(&fluid, |r, b| b * r.velocity_amplitude / g);
    let c_g = estimate(&gas, |r, b| {
        b * r.box_length.unwrap_or(f64::NAN) / r.velocity_amplitude
    });
    let lowest = ran
        .iter()
        .enumerate()
        .min_by(|a, b| {
            a.1.figures
                .b
                .unwrap_or(0.0)
                .total_cmp(&b.1.figures.b.unwrap_or(0.0))
        })
        .map(|(k, r)| Lowest {
            velocity_amplitude: r.velocity_amplitude,
            b: r.figures.b.unwrap_or(f64::NAN),
            bracketed: k > 0 && k + 1 < ran.len(),
            steady: r.figures.steady == Some(true),
        });
    let mut logs = Vec::new();
    logs.extend(c_l.map(|c| (c.value / PAPER_C_L).ln()));
    logs.extend(c_g.map(|c| (c.value / PAPER_C_G).ln()));
    if let Some(l) = lowest {
        logs.push((l.b / PAPER_B_MIN).ln());
        logs.push((l.velocity_amplitude / PAPER_MINIMUM_SPEED).ln());
    }
    let misfit = rms(&logs).map(|r| (r, logs.len()));
    let first = points.first();
    Candidate {
        name: name.to_string(),
        grains: first.map_or(0, |r| r.grains),
        radius: first.and_then(|r| r.radius),
        frequency: first.map_or(f64::NAN, |r| r.frequency),
        ran: ran.len(),
        steady: ran
            .iter()
            .filter(|r| r.figures.steady == Some(true))
            .count(),
        failed: (failed.len(), failed.iter().filter(|r| below_min(r)).count()),
        max_overlap: ran
            .iter()
            .filter(|r| below_min(r))
            .filter_map(|r| r.figures.max_overlap_ratio)
            .fold(0.0, f64::max),
        c_l,
        c_g,
        lowest,
        misfit,
    }
}

/// The candidates' records grouped by sweep name, in name order.
pub fn by_sweep(records: &[PointRecord]) -> Vec<(String, Vec<&PointRecord>)> {
    let mut m: BTreeMap<&str, Vec<&PointRecord>> = BTreeMap::new();
    for r in records {
        m.entry(r.sweep.as_str()).or_default().push(r);
    }
    m.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

/// The points of `main` on the candidates' grid: the same protocol (fast), frequency and `Aω`
/// as some candidate point (to 1e-6 relative), so the chosen scene is scored on the same grid.
pub fn on_grid<'a>(main: &'a [PointRecord], grid: &[&PointRecord]) -> Vec<&'a PointRecord> {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(b.abs());
    main.iter()
        .filter(|r| {
            r.protocol == Protocol::Fast
                && grid.iter().any(|c| {
                    same(c.frequency, r.frequency)
                        && same(c.velocity_amplitude, r.velocity_amplitude)
                })
        })
        .collect()
}

/// Every candidate scored, the chosen scene (`main`'s points on the same grid, named
/// `chosen`) among them, best (lowest misfit) first; candidates without a misfit last.
pub fn candidates(
    candidates: &[PointRecord],
    main: &[PointRecord],
    chosen: &str,
    g: f64,
) -> Vec<Candidate> {
    let groups = by_sweep(candidates);
    let grid: Vec<&PointRecord> = candidates.iter().collect();
    let mut out: Vec<Candidate> = groups.iter().map(|(n, pts)| score(n, pts, g)).collect();
    let mine = on_grid(main, &grid);
    if !mine.is_empty() {
        out.push(score(chosen, &mine, g));
    }
    out.sort_by(|a, b| {
        let key = |c: &Candidate| c.misfit.map_or(f64::INFINITY, |m| m.0);
        key(a).total_cmp(&key(b))
    });
    out
}
