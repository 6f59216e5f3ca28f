//! The README's sections on the candidate scenes ([`crate::studies::paper_scenes`]) and on the
//! glassy scatter measured seed by seed ([`crate::studies::paper_glass`]).

use crate::format::sig;
use crate::report::document::Document;
use crate::studies::paper_checks::PAPER_MINIMUM_SPEED;
use crate::studies::paper_glass::{SeedSpread, Side};
use crate::studies::paper_scenes::{
    Candidate, Estimate, FLUID_WINDOW, GAS_FROM, PAPER_B_MIN, PAPER_C_G, PAPER_C_L,
};
use crate::studies::sweep::{PointRecord, Protocol};

/// The candidate scenes as the README shows them.
#[derive(Debug, Clone)]
pub struct CandidatesSummary {
    /// Their results files.
    pub inputs: Vec<String>,
    /// Scored, best first (the chosen scene among them).
    pub candidates: Vec<Candidate>,
    /// Their lines (for the run time of the whole regeneration).
    pub records: Vec<PointRecord>,
}

/// The glass study as the README shows it.
#[derive(Debug, Clone)]
pub struct GlassSummary {
    /// Its results files.
    pub inputs: Vec<String>,
    /// The glass line `Γ_glass`.
    pub glass_gamma: f64,
    /// Every point with its seeds.
    pub spreads: Vec<SeedSpread>,
    /// Fast and slow, below and above the glass line.
    pub sides: Vec<Side>,
    /// Its lines (for the run time).
    pub records: Vec<PointRecord>,
}

fn estimate(e: &Option<Estimate>) -> String {
    e.map_or("not measured".into(), |e| {
        let unsteady = if e.unsteady == 0 {
            String::new()
        } else {
            format!(", {} not steady", e.unsteady)
        };
        format!("{} ({} pts{unsteady})", sig(e.value, 2), e.n)
    })
}

/// The candidate scenes and their misfits.
pub fn candidates_section(d: &mut Document, s: &CandidatesSummary) {
    d.section("Candidate scenes");
    let f = s.candidates.first().map_or(f64::NAN, |c| c.frequency);
    d.paragraph(format!(
        "The paper does not give its grain count, radii or top boundary. Each candidate ran the \
         same reduced grid (fast cooling at {} Hz, one seed, the chosen scene's protocol) and is \
         scored against what the paper states: C_l = {PAPER_C_L} (b Aω/g at {}–{} m/s, Γ ≥ 1), \
         C_g = {PAPER_C_G} (b L/(Aω) from {} m/s), and the minimum of b, {PAPER_B_MIN} 1/s at \
         {PAPER_MINIMUM_SPEED} m/s (where the paper's two laws meet). The misfit is the rms of the \
         natural logs of ours over the paper's for those four (a misfit of 0.69 is a factor 2). \
         This is a screening on a few points: values rest on points that are not steady where \
         the table says so, and the grid's factor 2.25 limits the position of the minimum to \
         ± 0.4 in ln Aω. Inputs: {}.",
        sig(f, 3),
        FLUID_WINDOW.0,
        sig(FLUID_WINDOW.1, 2),
        sig(GAS_FROM, 3),
        s.inputs.join(", ")
    ));
    let rows = s
        .candidates
        .iter()
        .map(|c| {
            vec![
                format!("`{}`", c.name),
                c.grains.to_string(),
                c.radius
                    .map_or("–".into(), |r| format!("{} cm", sig(100.0 * r, 2))),
                format!("{} of {}", c.steady, c.ran),
                format!("{} ({} up to the minimum)", c.failed.0, c.failed.1),
                format!("{:.2} R", c.max_overlap),
                estimate(&c.c_l),
                estimate(&c.c_g),
                c.lowest.map_or("–".into(), |l| {
                    format!(
                        "{} at {} m/s{}{}",
                        sig(l.b, 2),
                        sig(l.velocity_amplitude, 2),
                        if l.bracketed { "" } else { " (grid end)" },
                        if l.steady { "" } else { ", not steady" }
                    )
                }),
                c.misfit
                    .map_or("–".into(), |(m, n)| format!("{m:.2} (of {n})")),
            ]
        })
        .collect();
    d.table(
        [
            "scene",
            "grains",
            "R",
            "steady",
            "failed",
            "ξ_max up to the minimum",
            "C_l",
            "C_g",
            "lowest b [1/s]",
            "misfit",
        ],
        rows,
    );
}

fn side_label(s: &Side, glass: f64) -> String {
    format!(
        "{} cooling, Γ {} {}",
        match s.protocol {
            Protocol::Fast => "fast",
            Protocol::Slow => "slow",
        },
        if s.below { "<" } else { "≥" },
        sig(glass, 2)
    )
}

/// The seed-to-seed spread of `b`, below and above the glass line.
pub fn glass_section(d: &mut Document, g: &GlassSummary) {
    d.section("Glassy scatter, seed by seed");
    d.paragraph(format!(
        "The same points run from independent random initial beds (seeds): fast cooling, each \
         point from its seed's random bed; slow cooling, one chain per seed, each point from the \
         chain's previous state. The spread is the standard deviation of ln b between the seeds \
         at a point (0.1 is 10 %); the rms over the points of each side of the glass line \
         Γ = {} is the measured glassy scatter, on the points steady in every seed (a point whose \
         window drifts in one seed carries that drift into its spread; every point is shown \
         beside it). Inputs: {}.",
        sig(g.glass_gamma, 2),
        g.inputs.join(", ")
    ));
    let rows = g
        .sides
        .iter()
        .map(|s| {
            vec![
                side_label(s, g.glass_gamma),
                s.rms_spread_steady
                    .map_or("not measured (no steady point)".into(), |v| {
                        format!("{v:.3}")
                    }),
                s.rms_spread
                    .map_or("not measured".into(), |v| format!("{v:.3}")),
                s.max_spread.map_or("–".into(), |v| format!("{v:.3}")),
                s.n.to_string(),
                s.unsteady.to_string(),
            ]
        })
        .collect();
    d.table(
        [
            "protocol and side",
            "rms spread of ln b, steady points",
            "the same, every point",
            "largest",
            "points",
            "of which not steady in a seed",
        ],
        rows,
    );
    let rows = g
        .spreads
        .iter()
        .map(|s| {
            vec![
                match s.protocol {
                    Protocol::Fast => "fast".into(),
                    Protocol::Slow => "slow".into(),
                },
                format!("{} Hz", sig(s.frequency, 3)),
                format!("{} cm/s", sig(100.0 * s.velocity_amplitude, 3)),
                format!("{:.2}", s.gamma),
                s.b.iter()
                    .map(|b| sig(*b, 3))
                    .collect::<Vec<_>>()
                    .join(", "),
                s.spread.map_or("–".into(), |v| format!("{v:.3}")),
                if s.steady { "yes" } else { "no" }.into(),
            ]
        })
        .collect();
    d.subsection("Every point");
    d.table(
        [
            "protocol",
            "f",
            "Aω",
            "Γ",
            "b of each seed [1/s]",
            "spread of ln b",
            "steady in every seed",
        ],
        rows,
    );
}
