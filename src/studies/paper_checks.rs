//! The checks of the paper reproduction that look across frequencies and protocols
//! (`reports/paper/README.md`): the fluid and gas constants fitted per frequency and pooled with
//! the error of their between-frequency scatter, the measured minimum of `b` per frequency, the
//! `Aω` collapse, a bulk convection metric from the velocity fields with its noise, the failed
//! points with their cause, and the comparison of two scenes (the paper's material against its
//! stiffened twin). Pure functions on [`PaperPoint`]s and [`PointRecord`]s.

use std::collections::BTreeMap;

use super::paper::{Branch, FitPoints, LawFits, PaperPoint, PooledConstant};
use super::sweep::{FieldRecord, PointRecord, Protocol, Status};
use crate::stats::plain::{mean, rms, std_dev};

/// A constant fitted at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerFrequency {
    /// `f` [Hz].
    pub frequency: f64,
    /// The constant: geometric mean of `b Aω/g` (fluid) or `b L/(Aω)` (gas) over the points.
    pub value: f64,
    /// Log-log slope of `b` against `Aω` over the same points (fluid law: −1, gas law: +1);
    /// `None` from fewer than 3 points.
    pub slope: Option<f64>,
    /// Points.
    pub n: usize,
}

/// A constant pooled over frequencies: the geometric mean of the per-frequency values, its
/// error the standard error of that mean from their scatter (a systematic spread between
/// frequencies, not the points' statistical errors).
#[derive(Debug, Clone, PartialEq)]
pub struct Pooled {
    /// Per frequency (frequencies with at least 2 points).
    pub per_frequency: Vec<PerFrequency>,
    /// Geometric mean of the per-frequency values.
    pub value: f64,
    /// Its standard error from the between-frequency scatter (`None` from one frequency).
    pub stderr: Option<f64>,
    /// Relative spread (standard deviation of `ln`) between the frequencies.
    pub spread: Option<f64>,
}

impl Pooled {
    /// As the calibration file takes it; `None` from one frequency (no scatter to measure).
    pub fn constant(&self) -> Option<PooledConstant> {
        Some(PooledConstant {
            value: self.value,
            rel: self.stderr? / self.value,
            frequencies: self.per_frequency.len(),
            points: self.per_frequency.iter().map(|c| c.n).sum(),
        })
    }
}

/// Groups points by frequency (bit pattern of the rounded value), each sorted by `Aω`.
fn by_frequency<'p>(
    points: impl Iterator<Item = &'p PaperPoint>,
) -> BTreeMap<u64, Vec<&'p PaperPoint>> {
    let mut m: BTreeMap<u64, Vec<&PaperPoint>> = BTreeMap::new();
    for p in points {
        m.entry((p.frequency * 1e6).round() as u64)
            .or_default()
            .push(p);
    }
    for v in m.values_mut() {
        v.sort_by(|a, b| a.velocity_amplitude.total_cmp(&b.velocity_amplitude));
    }
    m
}

/// Least-squares slope of `y` on `x` (`None` from fewer than 3 points).
fn slope(xy: &[(f64, f64)]) -> Option<f64> {
    if xy.len() < 3 {
        return None;
    }
    let mx = mean(&xy.iter().map(|p| p.0).collect::<Vec<_>>());
    let my = mean(&xy.iter().map(|p| p.1).collect::<Vec<_>>());
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The constant of `branch` per frequency and pooled, over the points `laws` put on that
/// branch. `None` without a frequency of at least 2 such points.
pub fn pooled(points: &[PaperPoint], laws: &LawFits, branch: Branch) -> Option<Pooled> {
    let on = points
        .iter()
        .zip(&laws.branch)
        .filter(|(p, b)| **b == branch && p.b.is_some())
        .map(|(p, _)| p);
    let mut per_frequency = Vec::new();
    for pts in by_frequency(on).values() {
        if pts.len() < 2 {
            continue;
        }
        let logs: Vec<f64> = pts
            .iter()
            .map(|p| {
                let b = p.b.unwrap_or(f64::NAN);
                match branch {
                    Branch::Gas => (b * p.box_length / p.velocity_amplitude).ln(),
                    _ => (b * p.velocity_amplitude / p.gravity).ln(),
                }
            })
            .collect();
        let xy: Vec<(f64, f64)> = pts
            .iter()
            .map(|p| (p.velocity_amplitude.ln(), p.b.unwrap_or(f64::NAN).ln()))
            .collect();
        per_frequency.push(PerFrequency {
            frequency: pts[0].frequency,
            value: mean(&logs).exp(),
            slope: slope(&xy),
            n: pts.len(),
        });
    }
    if per_frequency.is_empty() {
        return None;
    }
    let logs: Vec<f64> = per_frequency.iter().map(|c| c.value.ln()).collect();
    let value = mean(&logs).exp();
    let spread = std_dev(&logs);
    Some(Pooled {
        value,
        stderr: spread.map(|s| value * s / (logs.len() as f64).sqrt()),
        spread,
        per_frequency,
    })
}

/// The lowest steady `b` of one frequency and protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Minimum {
    /// `f` [Hz].
    pub frequency: f64,
    /// Protocol.
    pub protocol: Protocol,
    /// `Aω` of the lowest `b` [m/s].
    pub velocity_amplitude: f64,
    /// That `Aω` over `sqrt(L g)`.
    pub u: f64,
    /// The lowest `b` [1/s].
    pub b: f64,
    /// Whether steady points on both sides have a higher `b` (a measured minimum, not the end
    /// of the measured range).
    pub bracketed: bool,
}

/// The measured minimum of `b` per frequency and protocol, on the steady points.
pub fn minima(points: &[PaperPoint]) -> Vec<Minimum> {
    let mut out = Vec::new();
    for protocol in [Protocol::Fast, Protocol::Slow] {
        let keep = points
            .iter()
            .filter(|p| p.protocol == protocol && FitPoints::Steady.admits(p) && p.b.is_some());
        for pts in by_frequency(keep).values() {
            let Some((k, p)) = pts
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.b.unwrap_or(0.0).total_cmp(&b.1.b.unwrap_or(0.0)))
            else {
                continue;
            };
            out.push(Minimum {
                frequency: p.frequency,
                protocol,
                velocity_amplitude: p.velocity_amplitude,
                u: p.u(),
                b: p.b.unwrap_or(f64::NAN),
                bracketed: k > 0 && k + 1 < pts.len(),
            });
        }
    }
    out
}

/// How well `b` collapses on `Aω` across frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct Collapse {
    /// Per `Aω` of the grid [m/s]: the frequencies that cover it and the rms of `ln b` about
    /// their mean there.
    pub at: Vec<(f64, usize, f64)>,
    /// rms of `ln b` about the per-`Aω` means, over every value of the grid.
    pub rms: Option<f64>,
    /// Values pooled.
    pub n: usize,
}

/// `Aω` grid of the collapse check [m/s]: 1–4 m/s, log spaced.
pub const COLLAPSE_GRID: [f64; 5] = [1.0, 1.41, 2.0, 2.83, 4.0];
/// Least `Γ` of the collapse check (well inside the fluidised range).
pub const COLLAPSE_MIN_GAMMA: f64 = 1.5;
/// Frequencies of the collapse check [Hz].
pub const COLLAPSE_FREQUENCIES: (f64, f64) = (5.0, 80.0);

/// The `Aω` collapse: steady points of `protocol` at `Γ ≥ 1.5` and 5–80 Hz, `ln b` of each
/// frequency interpolated (linearly over `ln Aω`) at each `Aω` of [`COLLAPSE_GRID`] its points
/// bracket; at each grid value with two or more frequencies, the deviations from their mean.
pub fn collapse(points: &[PaperPoint], protocol: Protocol) -> Collapse {
    let (f_lo, f_hi) = COLLAPSE_FREQUENCIES;
    let keep = points.iter().filter(|p| {
        p.protocol == protocol
            && FitPoints::Steady.admits(p)
            && p.b.is_some()
            && p.gamma >= COLLAPSE_MIN_GAMMA
            && (f_lo - 1e-9..=f_hi + 1e-9).contains(&p.frequency)
    });
    let groups = by_frequency(keep);
    let mut at = Vec::new();
    let mut dev = Vec::new();
    for &v in &COLLAPSE_GRID {
        let vals: Vec<f64> = groups
            .values()
            .filter_map(|pts| interp_ln_b(pts, v))
            .collect();
        if vals.len() >= 2 {
            let m = mean(&vals);
            let d: Vec<f64> = vals.iter().map(|x| x - m).collect();
            if let Some(r) = rms(&d) {
                at.push((v, vals.len(), r));
                dev.extend(d);
            }
        }
    }
    Collapse {
        at,
        rms: rms(&dev),
        n: dev.len(),
    }
}

/// `ln b` at `Aω = v` between the two points around it (sorted by `Aω`).
fn interp_ln_b(pts: &[&PaperPoint], v: f64) -> Option<f64> {
    let lv = v.ln();
    pts.windows(2).find_map(|w| {
        let (la, lb) = (w[0].velocity_amplitude.ln(), w[1].velocity_amplitude.ln());
        if !(la <= lv && lv <= lb && lb > la) {
            return None;
        }
        let t = (lv - la) / (lb - la);
        Some((1.0 - t) * w[0].b?.ln() + t * w[1].b?.ln())
    })
}

/// Bulk convection of one velocity field: the cells of the bed's lower part (rows whose top is
/// below [`BULK_DEPTH`] of the resting bed height), where the rolls turn over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bulk {
    /// Roll speed [m/s]: half the difference of the mean upward velocity in the wall columns
    /// and in the centre columns (> 0: up at the walls, down in the centre, the paper's two
    /// rolls).
    pub roll: f64,
    /// Its noise [m/s]: half the difference of the two halves of the window.
    pub roll_noise: Option<f64>,
    /// Rms cell speed of the bulk [m/s].
    pub rms: f64,
    /// Its noise [m/s] (halves, as above).
    pub rms_noise: Option<f64>,
    /// Mirror symmetry `(U_left − U_right)/(U_left + U_right)` of the roll speed of each half
    /// of the box (0: mirror rolls).
    pub symmetry: Option<f64>,
    /// Bulk cells with a velocity.
    pub cells: usize,
}

/// Part of the resting bed height whose cells make the bulk.
pub const BULK_DEPTH: f64 = 0.8;
/// Packing fraction of the resting 2D bed used for its height (as the initial state's).
const RESTING_PACKING: f64 = crate::core::init::RESTING_PACKING;

fn bulk_of(
    f: &FieldRecord,
    vx: &[Option<f64>],
    vy: &[Option<f64>],
    h0: f64,
) -> (f64, f64, f64, f64, usize) {
    let c = f.columns;
    let rows = (0..f.rows)
        .filter(|r| (*r + 1) as f64 * f.height / f.rows as f64 <= BULK_DEPTH * h0)
        .collect::<Vec<_>>();
    let wall = (c / 10).max(1);
    let centre = (c / 5).max(1);
    let mid = c / 2;
    let col_mean = |cols: &[usize]| {
        let v: Vec<f64> = rows
            .iter()
            .flat_map(|r| cols.iter().filter_map(move |k| vy[r * c + k]))
            .collect();
        if v.is_empty() {
            f64::NAN
        } else {
            mean(&v)
        }
    };
    let left: Vec<usize> = (0..wall).collect();
    let right: Vec<usize> = (c - wall..c).collect();
    let centre_l: Vec<usize> = (mid.saturating_sub(centre)..mid).collect();
    let centre_r: Vec<usize> = (mid..(mid + centre).min(c)).collect();
    let u_left = 0.5 * (col_mean(&left) - col_mean(&centre_l));
    let u_right = 0.5 * (col_mean(&right) - col_mean(&centre_r));
    let speeds: Vec<f64> = rows
        .iter()
        .flat_map(|r| (0..c).filter_map(move |k| Some(vx[r * c + k]?.hypot(vy[r * c + k]?))))
        .collect();
    let rms = if speeds.is_empty() {
        f64::NAN
    } else {
        (speeds.iter().map(|s| s * s).sum::<f64>() / speeds.len() as f64).sqrt()
    };
    (0.5 * (u_left + u_right), u_left, u_right, rms, speeds.len())
}

/// The bulk convection of a results line's field; `None` without a field. The resting bed
/// height is `N π R² / (φ L)` (mean radius).
pub fn bulk(r: &PointRecord) -> Option<Bulk> {
    let f = r.velocity_field.as_ref()?;
    let radius = r.radius?;
    let h0 =
        r.grains as f64 * std::f64::consts::PI * radius * radius / (RESTING_PACKING * f.length);
    let (roll, ul, ur, rms, cells) = bulk_of(f, &f.vx, &f.vy, h0);
    let halves = f
        .halves
        .as_ref()
        .map(|[a, b]| (bulk_of(f, &a[0], &a[1], h0), bulk_of(f, &b[0], &b[1], h0)));
    let fin = |x: f64| x.is_finite().then_some(x);
    Some(Bulk {
        roll,
        roll_noise: halves.and_then(|(a, b)| fin(0.5 * (a.0 - b.0).abs())),
        rms,
        rms_noise: halves.and_then(|(a, b)| fin(0.5 * (a.3 - b.3).abs())),
        // Only where the rolls stand out of their noise (3 σ): a ratio of noise is not symmetry.
        symmetry: fin((ul - ur) / (ul + ur)).filter(|_| {
            roll.abs() > 0.0
                && halves.is_none_or(|(a, b)| roll.abs() > 3.0 * 0.5 * (a.0 - b.0).abs())
        }),
        cells,
    })
}

/// Onset rule of bulk convection: the bulk rms speed exceeds this fraction of `Aω` and three
/// times its noise.
pub const BULK_ONSET_FRACTION: f64 = 0.05;

/// `(Aω)_cr` per frequency from the bulk rms speed: the geometric mean of the last `Aω` below
/// and the first at or above the rule ([`BULK_ONSET_FRACTION`], 3 noise); `None` where the
/// grid does not bracket it.
pub fn bulk_onsets(records: &[PointRecord]) -> Vec<(f64, Option<f64>)> {
    let mut by_f: BTreeMap<u64, Vec<(f64, bool)>> = BTreeMap::new();
    for r in records.iter().filter(|r| r.status == Status::Ok) {
        let Some(b) = bulk(r) else { continue };
        let moving = b.rms.is_finite()
            && b.rms > BULK_ONSET_FRACTION * r.velocity_amplitude
            && b.rms_noise.is_none_or(|n| b.rms > 3.0 * n);
        by_f.entry((r.frequency * 1e6).round() as u64)
            .or_default()
            .push((r.velocity_amplitude, moving));
    }
    by_f.into_iter()
        .map(|(k, mut v)| {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            let onset = v
                .windows(2)
                .find(|w| !w[0].1 && w[1].1)
                .map(|w| (w[0].0 * w[1].0).sqrt());
            (k as f64 / 1e6, onset)
        })
        .collect()
}

/// A failed point and why, in a few words.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Protocol.
    pub protocol: Protocol,
    /// `f` [Hz].
    pub frequency: f64,
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// The cause.
    pub cause: String,
}

/// The failed points, in grid order, with the first sentence of their error.
pub fn failures(records: &[PointRecord]) -> Vec<Failure> {
    let mut v: Vec<Failure> = records
        .iter()
        .filter(|r| r.status == Status::Failed)
        .map(|r| Failure {
            protocol: r.protocol,
            frequency: r.frequency,
            velocity_amplitude: r.velocity_amplitude,
            cause: r
                .error
                .as_deref()
                .unwrap_or("no reason recorded")
                .split(". ")
                .next()
                .unwrap_or("")
                .to_string(),
        })
        .collect();
    v.sort_by(|a, b| {
        a.frequency
            .total_cmp(&b.frequency)
            .then(b.velocity_amplitude.total_cmp(&a.velocity_amplitude))
    });
    v
}

/// One grid point run in both scenes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paired {
    /// Protocol.
    pub protocol: Protocol,
    /// `f` [Hz].
    pub frequency: f64,
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// `b` of the first scene [1/s].
    pub b_a: f64,
    /// `b` of the second scene [1/s].
    pub b_b: f64,
    /// Whether both were steady.
    pub both_steady: bool,
}

/// The points of `b` (the twin) against `a` at the same protocol and frequency: `b_a` is `a`'s
/// `b` at the same `Aω`, or interpolated linearly in `ln b` over `ln Aω` between the two points
/// of `a` around it (`a`'s grid may differ). Points of `b` outside `a`'s range are left out.
pub fn paired(a: &[PointRecord], b: &[PointRecord]) -> Vec<Paired> {
    let ok = |r: &&PointRecord| r.status == Status::Ok && r.figures.b.is_some_and(|b| b > 0.0);
    let mut v = Vec::new();
    for rb in b.iter().filter(ok) {
        let mut side: Vec<&PointRecord> = a
            .iter()
            .filter(ok)
            .filter(|ra| {
                ra.protocol == rb.protocol
                    && (ra.frequency - rb.frequency).abs() < 1e-6 * rb.frequency
            })
            .collect();
        side.sort_by(|x, y| x.velocity_amplitude.total_cmp(&y.velocity_amplitude));
        let lv = rb.velocity_amplitude.ln();
        let found = side.windows(2).find_map(|w| {
            let (la, lb) = (w[0].velocity_amplitude.ln(), w[1].velocity_amplitude.ln());
            if !(la - 1e-9 <= lv && lv <= lb + 1e-9 && lb > la) {
                return None;
            }
            let t = ((lv - la) / (lb - la)).clamp(0.0, 1.0);
            let (ba, bb) = (w[0].figures.b?, w[1].figures.b?);
            let steady = w.iter().all(|r| r.figures.steady == Some(true));
            Some(((1.0 - t) * ba.ln() + t * bb.ln(), steady))
        });
        let found = found.or_else(|| {
            side.iter()
                .find(|ra| (ra.velocity_amplitude.ln() - lv).abs() < 1e-9)
                .and_then(|ra| Some((ra.figures.b?.ln(), ra.figures.steady == Some(true))))
        });
        if let Some((ln_b, steady)) = found {
            v.push(Paired {
                protocol: rb.protocol,
                frequency: rb.frequency,
                velocity_amplitude: rb.velocity_amplitude,
                b_a: ln_b.exp(),
                b_b: rb.figures.b.unwrap_or(f64::NAN),
                both_steady: steady && rb.figures.steady == Some(true),
            });
        }
    }
    v.sort_by(|x, y| {
        x.frequency
            .total_cmp(&y.frequency)
            .then(x.velocity_amplitude.total_cmp(&y.velocity_amplitude))
    });
    v
}

/// Largest dissipation shares in deep contacts of one frequency's points up to a speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeepShare {
    /// `f` [Hz].
    pub frequency: f64,
    /// Points that ran.
    pub n: usize,
    /// Largest share of the dissipation in contacts beyond 0.1 R.
    pub beyond_0_1r: f64,
    /// Largest share beyond 0.3 R.
    pub beyond_0_3r: f64,
    /// Largest compression over the smaller radius.
    pub max_overlap: f64,
}

/// The deep-contact shares per frequency over the points that ran with `Aω ≤ v_max` [m/s].
pub fn deep_shares(records: &[PointRecord], v_max: f64) -> Vec<DeepShare> {
    let mut m: BTreeMap<u64, DeepShare> = BTreeMap::new();
    for r in records
        .iter()
        .filter(|r| r.status == Status::Ok && r.velocity_amplitude <= v_max * (1.0 + 1e-9))
    {
        let e = m
            .entry((r.frequency * 1e6).round() as u64)
            .or_insert(DeepShare {
                frequency: r.frequency,
                n: 0,
                beyond_0_1r: 0.0,
                beyond_0_3r: 0.0,
                max_overlap: 0.0,
            });
        let f = &r.figures;
        e.n += 1;
        e.beyond_0_1r = e
            .beyond_0_1r
            .max(f.dissipation_share_beyond_0_1r.unwrap_or(0.0));
        e.beyond_0_3r = e
            .beyond_0_3r
            .max(f.dissipation_share_beyond_0_3r.unwrap_or(0.0));
        e.max_overlap = e.max_overlap.max(f.max_overlap_ratio.unwrap_or(0.0));
    }
    m.into_values().collect()
}

/// `Aω` of the paper's minimum of `b` [m/s]: `2.1 sqrt(L g)` for the paper's 1 m box.
pub const PAPER_MINIMUM_SPEED: f64 = 6.6;

/// Every cross-frequency check of one scene's results.
#[derive(Debug, Clone, PartialEq)]
pub struct Checks {
    /// `C_l` per frequency and pooled.
    pub c_l: Option<Pooled>,
    /// `C_g` per frequency and pooled.
    pub c_g: Option<Pooled>,
    /// The measured minimum of `b` per frequency and protocol.
    pub minima: Vec<Minimum>,
    /// The `Aω` collapse, fast and slow cooling.
    pub collapse: [Collapse; 2],
    /// Bulk convection of every line with a field: `(f, Aω, bulk)`.
    pub bulk: Vec<(f64, f64, Bulk)>,
    /// `(Aω)_cr` per frequency from the bulk rms speed.
    pub bulk_onsets: Vec<(f64, Option<f64>)>,
    /// The failed points.
    pub failures: Vec<Failure>,
    /// Deep-contact shares per frequency up to the paper's minimum of `b`.
    pub deep: Vec<DeepShare>,
    /// Steady points among those that ran, and those that ran.
    pub steady: (usize, usize),
}

/// The checks of `records` (read as `points`, fitted as `laws`).
pub fn checks(records: &[PointRecord], points: &[PaperPoint], laws: &LawFits) -> Checks {
    let mut bulk_rows: Vec<(f64, f64, Bulk)> = records
        .iter()
        .filter(|r| r.status == Status::Ok)
        .filter_map(|r| Some((r.frequency, r.velocity_amplitude, bulk(r)?)))
        .collect();
    bulk_rows.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let ran = records.iter().filter(|r| r.status == Status::Ok);
    Checks {
        c_l: pooled(points, laws, Branch::Fluid),
        c_g: pooled(points, laws, Branch::Gas),
        minima: minima(points),
        collapse: [
            collapse(points, Protocol::Fast),
            collapse(points, Protocol::Slow),
        ],
        bulk: bulk_rows,
        bulk_onsets: bulk_onsets(records),
        failures: failures(records),
        deep: deep_shares(records, PAPER_MINIMUM_SPEED),
        steady: (
            ran.clone()
                .filter(|r| r.figures.steady == Some(true))
                .count(),
            ran.count(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let xy: Vec<(f64, f64)> = [1.0f64, 2.0, 4.0, 8.0]
            .iter()
            .map(|x| (x.ln(), (3.0 / x).ln()))
            .collect();
        assert!((slope(&xy).unwrap() + 1.0).abs() < 1e-12);
    }
}
