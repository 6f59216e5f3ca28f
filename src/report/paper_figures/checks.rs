//! The README's sections on the cross-frequency checks of one scene
//! ([`crate::studies::paper_checks`]) and on the comparison with its stiffened twin.

use crate::format::{plus_minus as pm, sig};
use crate::report::document::Document;
use crate::studies::paper::PaperNumbers;
use crate::studies::paper_checks::{
    Checks, Paired, Pooled, BULK_DEPTH, BULK_ONSET_FRACTION, COLLAPSE_GRID, COLLAPSE_MIN_GAMMA,
    PAPER_MINIMUM_SPEED,
};
use crate::studies::sweep::Protocol;

/// The stiffened twin as the README shows it.
#[derive(Debug, Clone)]
pub struct TwinSummary {
    /// Its results files.
    pub inputs: Vec<String>,
    /// Its derived numbers.
    pub numbers: PaperNumbers,
    /// Its checks.
    pub checks: Checks,
    /// Grid points run by both scenes.
    pub paired: Vec<Paired>,
    /// Largest compression over the smaller radius among its points that ran.
    pub max_overlap: f64,
    /// Its fastest `Aω` that ran [m/s].
    pub top_speed: f64,
    /// Its lines (for the run time of the whole regeneration).
    pub records: Vec<crate::studies::sweep::PointRecord>,
}

fn pooled_rows(name: &str, p: &Option<Pooled>) -> Vec<Vec<String>> {
    let Some(p) = p else {
        return vec![vec![
            name.into(),
            "not measured".into(),
            String::new(),
            String::new(),
        ]];
    };
    let mut rows: Vec<Vec<String>> = p
        .per_frequency
        .iter()
        .map(|c| {
            vec![
                format!("{name}, {} Hz", sig(c.frequency, 3)),
                sig(c.value, 3),
                c.slope.map_or("–".into(), |s| format!("{s:+.2}")),
                c.n.to_string(),
            ]
        })
        .collect();
    rows.push(vec![
        format!("**{name}, pooled**"),
        format!(
            "**{}** (spread between frequencies {})",
            pm(p.value, p.stderr),
            p.spread
                .map_or("–".into(), |s| format!("{:.0} %", 100.0 * s))
        ),
        String::new(),
        p.per_frequency
            .iter()
            .map(|c| c.n)
            .sum::<usize>()
            .to_string(),
    ]);
    rows
}

fn protocol(p: Protocol) -> &'static str {
    match p {
        Protocol::Fast => "fast",
        Protocol::Slow => "slow",
    }
}

/// The checks of one scene, under `title`. Longer than 150 lines on purpose: one short block of
/// rows per table in the README's order, which read best in sequence.
pub fn checks_section(d: &mut Document, title: &str, c: &Checks) {
    d.section(title);
    d.paragraph(format!(
        "{} of the {} points that ran are steady (power balance within 2 %, Σ m v² and the \
         centre of mass within 3 % and 5 % between the halves of the window, start-up transient \
         passed); only those are fitted.",
        c.steady.0, c.steady.1
    ));
    d.subsection("The laws fitted per frequency and pooled");
    let mut rows = pooled_rows("C_l", &c.c_l);
    rows.extend(pooled_rows("C_g", &c.c_g));
    d.table(
        ["constant", "value", "log slope of b on Aω", "points"],
        rows,
    );
    d.paragraph(
        "Per frequency: the geometric mean of b Aω/g (fluid) or b L/(Aω) (gas) over the points \
         the fit put on that branch, and the log–log slope of b over the same points (the laws \
         say −1 and +1). Pooled: the geometric mean of the frequencies' constants; its error is \
         the standard error of that mean from their scatter, not the points' statistical errors.",
    );
    d.subsection("The measured minimum of b");
    let rows = c
        .minima
        .iter()
        .map(|m| {
            vec![
                format!("{} Hz", sig(m.frequency, 3)),
                protocol(m.protocol).into(),
                format!("{} cm/s", sig(100.0 * m.velocity_amplitude, 3)),
                format!("{:.2}", m.u),
                sig(m.b, 3),
                if m.bracketed {
                    "yes"
                } else {
                    "no: at the end of the steady points"
                }
                .into(),
            ]
        })
        .collect();
    d.table(
        [
            "f",
            "protocol",
            "Aω of lowest b",
            "Aω/√(Lg)",
            "b [1/s]",
            "bracketed",
        ],
        rows,
    );
    d.subsection("The Aω collapse");
    let rows = c
        .collapse
        .iter()
        .zip(["fast", "slow"])
        .map(|(k, name)| {
            vec![
                name.to_string(),
                k.rms.map_or("not measured".into(), |r| format!("{r:.3}")),
                k.n.to_string(),
                k.at.iter()
                    .map(|(v, n, r)| format!("{} m/s: {r:.2} ({n} f)", sig(*v, 3)))
                    .collect::<Vec<_>>()
                    .join("; "),
            ]
        })
        .collect();
    d.table(["protocol", "rms of ln b", "values", "per Aω"], rows);
    d.paragraph(format!(
        "Steady points at Γ ≥ {COLLAPSE_MIN_GAMMA} and 5–80 Hz; ln b of each frequency is \
         interpolated over ln Aω at Aω = {} m/s where its points bracket it, and the rms is taken \
         about the frequencies' mean at each Aω. A perfect collapse on Aω gives 0; b ∝ 1/Γ at a \
         fixed Aω would give about 0.5 across 5–80 Hz.",
        COLLAPSE_GRID.map(|v| sig(v, 3)).join(", ")
    ));
    if !c.bulk.is_empty() {
        d.subsection("Bulk convection");
        let rows = c
            .bulk
            .iter()
            .map(|(f, v, b)| {
                let cm = |x: f64| sig(100.0 * x, 2);
                vec![
                    format!("{} Hz", sig(*f, 3)),
                    format!("{} cm/s", sig(100.0 * v, 3)),
                    format!("{} ± {}", cm(b.roll), b.roll_noise.map_or("–".into(), cm)),
                    format!("{} ± {}", cm(b.rms), b.rms_noise.map_or("–".into(), cm)),
                    b.symmetry.map_or("–".into(), |s| format!("{s:+.2}")),
                    b.cells.to_string(),
                ]
            })
            .collect();
        d.table(
            [
                "f",
                "Aω",
                "roll speed [cm/s]",
                "bulk rms speed [cm/s]",
                "mirror asymmetry",
                "cells",
            ],
            rows,
        );
        let onsets = c
            .bulk_onsets
            .iter()
            .map(|(f, o)| {
                format!(
                    "{} Hz: {}",
                    sig(*f, 3),
                    o.map_or("not bracketed".into(), |v| format!(
                        "{} cm/s",
                        sig(100.0 * v, 2)
                    ))
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        d.paragraph(format!(
            "The bulk is the cells of rows below {BULK_DEPTH} of the resting bed height. Roll \
             speed: half the difference of the mean upward velocity in the wall columns and in \
             the centre columns (positive: up at the walls, down in the centre, the paper's two \
             rolls); its noise is half the difference between the two halves of the averaging \
             window. (Aω)_cr from the bulk rms speed, where it first exceeds {} % of Aω and three \
             times its noise: {onsets}.",
            100.0 * BULK_ONSET_FRACTION
        ));
    }
    d.subsection(format!(
        "Compressions up to the minimum of b (Aω ≤ {PAPER_MINIMUM_SPEED} m/s)"
    ));
    let rows = c
        .deep
        .iter()
        .map(|s| {
            vec![
                format!("{} Hz", sig(s.frequency, 3)),
                s.n.to_string(),
                format!("{:.2}", s.max_overlap),
                format!("{:.0} %", 100.0 * s.beyond_0_1r),
                format!("{:.1} %", 100.0 * s.beyond_0_3r),
            ]
        })
        .collect();
    d.table(
        [
            "f",
            "points run",
            "largest ξ/R",
            "largest share of dissipation beyond 0.1 R",
            "beyond 0.3 R",
        ],
        rows,
    );
    d.subsection("Failed points");
    if c.failures.is_empty() {
        d.paragraph("None.");
    } else {
        d.bullets(c.failures.iter().map(|f| {
            format!(
                "{} cooling, {} Hz, {} cm/s: {}",
                protocol(f.protocol),
                sig(f.frequency, 3),
                sig(100.0 * f.velocity_amplitude, 3),
                f.cause
            )
        }));
    }
}

/// The comparison of the paper's material with its stiffened twin.
pub fn twin_section(d: &mut Document, main: &PaperNumbers, twin: &TwinSummary) {
    d.section("The paper's material against its stiffened twin");
    d.paragraph(format!(
        "The twin (`designs/paper-twin.toml`) is the same scene with Y* × 2000 and a × 2000^(−2/5): \
         a binary impact has the same restitution at every speed and 2000^(2/5) = 21 times smaller \
         compressions. Its largest compression on its grid is {:.3} R; its fastest point that ran \
         is {} m/s; {} of its points failed. Inputs: {}.",
        twin.max_overlap,
        sig(twin.top_speed, 3),
        twin.checks.failures.len(),
        twin.inputs.join(", ")
    ));
    let fit = |n: &PaperNumbers, gas: bool| {
        let f = if gas { n.laws.c_g } else { n.laws.c_l };
        f.map_or("not measured".into(), |f| {
            format!("{} ({} points)", pm(f.value, f.stderr), f.n)
        })
    };
    let pooled = |p: &Option<Pooled>| p.as_ref().map_or("–".into(), |p| pm(p.value, p.stderr));
    d.table(
        ["constant", "paper", "paper's material", "twin"],
        vec![
            vec![
                "C_l (headline fit; pooled over frequencies)".into(),
                "0.45".into(),
                format!("{}; {}", fit(main, false), "see above"),
                format!(
                    "{}; {}",
                    fit(&twin.numbers, false),
                    pooled(&twin.checks.c_l)
                ),
            ],
            vec![
                "C_g (headline fit; pooled over frequencies)".into(),
                "0.1".into(),
                format!("{}; {}", fit(main, true), "see above"),
                format!("{}; {}", fit(&twin.numbers, true), pooled(&twin.checks.c_g)),
            ],
        ],
    );
    let rows = twin
        .paired
        .iter()
        .map(|p| {
            vec![
                protocol(p.protocol).into(),
                format!("{} Hz", sig(p.frequency, 3)),
                format!("{} cm/s", sig(100.0 * p.velocity_amplitude, 3)),
                sig(p.b_a, 3),
                sig(p.b_b, 3),
                format!("{:.2}", p.b_b / p.b_a),
                if p.both_steady { "yes" } else { "no" }.into(),
            ]
        })
        .collect();
    d.subsection("b of the twin against the paper's material");
    d.paragraph(
        "At each twin point that ran, the paper's material at the same protocol and frequency: \
         its b at the same Aω or interpolated in ln b over ln Aω between its two points around \
         it (the grids differ); twin points outside the soft runs' range are left out. \
         \"Both steady\": the twin point and the soft points used.",
    );
    d.table(
        [
            "protocol",
            "f",
            "Aω",
            "b, paper's material [1/s] (interpolated)",
            "b, twin [1/s]",
            "twin / paper's",
            "both steady",
        ],
        rows,
    );
}
