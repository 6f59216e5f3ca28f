//! Glassy scatter (`reports/paper/README.md`, "Glassy scatter, seed by seed"): the paper sees
//! fast-cooling `b` scatter strongly below `Γ ≈ 1`, where the bed does not fluidise and keeps the
//! packing it started from, while slow cooling (each point from the previous one's state) gives
//! a smooth curve. Here the scatter is measured as the spread of `ln b` between independent
//! initial beds (seeds) at the same point, below and above the glass line, for both protocols.
//! Pure functions on [`PointRecord`]s: fast points carry their seeds' `b` (`b_per_seed`), slow
//! chains are one results line per seed.

use std::collections::BTreeMap;

use super::sweep::{PointRecord, Protocol, Status};
use crate::stats::plain::{rms, std_ln};

/// One grid point run from several seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedSpread {
    /// Protocol.
    pub protocol: Protocol,
    /// `f` [Hz].
    pub frequency: f64,
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// `Γ`.
    pub gamma: f64,
    /// `b` of each seed that ran [1/s].
    pub b: Vec<f64>,
    /// Whether every line of the point was steady.
    pub steady: bool,
    /// Sample standard deviation of `ln b` between the seeds (`None` from fewer than 2).
    pub spread: Option<f64>,
}

/// The seeds' `b` of one results line: its ensemble's, or its own.
fn seed_values(r: &PointRecord) -> Vec<f64> {
    if r.ensemble.b_per_seed.is_empty() {
        r.figures.b.into_iter().collect()
    } else {
        r.ensemble.b_per_seed.iter().flatten().copied().collect()
    }
}

/// The points of `records` with their seeds' `b`, grouped by protocol, frequency and `Aω`
/// (sorted so), failed lines left out.
pub fn seed_spreads(records: &[PointRecord]) -> Vec<SeedSpread> {
    let mut m: BTreeMap<(u8, u64, u64), SeedSpread> = BTreeMap::new();
    for r in records.iter().filter(|r| r.status == Status::Ok) {
        let key = (
            matches!(r.protocol, Protocol::Slow) as u8,
            (r.frequency * 1e6).round() as u64,
            (r.velocity_amplitude * 1e6).round() as u64,
        );
        let e = m.entry(key).or_insert_with(|| SeedSpread {
            protocol: r.protocol,
            frequency: r.frequency,
            velocity_amplitude: r.velocity_amplitude,
            gamma: r.gamma.unwrap_or(f64::NAN),
            b: Vec::new(),
            steady: true,
            spread: None,
        });
        e.b.extend(seed_values(r).into_iter().filter(|b| *b > 0.0));
        e.steady &= r.figures.steady == Some(true);
    }
    m.into_values()
        .map(|mut s| {
            s.spread = std_ln(&s.b);
            s
        })
        .collect()
}

/// The seed-to-seed spread of one protocol on one side of the glass line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    /// Protocol.
    pub protocol: Protocol,
    /// Below the glass line (`Γ < Γ_glass`).
    pub below: bool,
    /// rms over the points of their spread of `ln b` (`None` without a point of 2 seeds).
    pub rms_spread: Option<f64>,
    /// The same over the points steady in every seed only (`None` without one).
    pub rms_spread_steady: Option<f64>,
    /// Largest spread of a point.
    pub max_spread: Option<f64>,
    /// Points with at least 2 seeds.
    pub n: usize,
    /// Of which not steady in some seed.
    pub unsteady: usize,
}

/// Fast and slow, below and above `glass_gamma` (in that order).
pub fn sides(spreads: &[SeedSpread], glass_gamma: f64) -> Vec<Side> {
    let mut out = Vec::new();
    for protocol in [Protocol::Fast, Protocol::Slow] {
        for below in [true, false] {
            let pts: Vec<&SeedSpread> = spreads
                .iter()
                .filter(|s| {
                    s.protocol == protocol && (s.gamma < glass_gamma) == below && s.spread.is_some()
                })
                .collect();
            let v: Vec<f64> = pts.iter().filter_map(|s| s.spread).collect();
            let steady: Vec<f64> = pts
                .iter()
                .filter(|s| s.steady)
                .filter_map(|s| s.spread)
                .collect();
            out.push(Side {
                protocol,
                below,
                rms_spread: rms(&v),
                rms_spread_steady: rms(&steady),
                max_spread: v.iter().copied().reduce(f64::max),
                n: v.len(),
                unsteady: pts.iter().filter(|s| !s.steady).count(),
            });
        }
    }
    out
}
