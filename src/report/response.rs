//! The report of `damper response` (README "damper response"): the frequency response with and
//! without the damper, the ring-down with its envelope and fits, as a [`Document`] with its
//! charts (PNG + SVG) and the JSON object of `--json`.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::charts::{save, ChartError, Curve, Marker, RefLine, Series, XyChart};
use super::document::{Document, Figure};
use super::provenance::Provenance;
use crate::config::design::{settles_short, Design, Dimension};
use crate::core::measure::noise_words;
use crate::format::sig;
use crate::run::coupled::{
    CoupledResponse, SteadyState, MAX_PEAK_REFINEMENTS, PEAK_RESOLVED, PEAK_SETTLED_ERRORS,
    RINGDOWN_SAMPLES_PER_PERIOD,
};

/// The JSON object of `damper response --json` (SI units).
pub fn to_json(r: &CoupledResponse) -> Value {
    let s = &r.steady_states;
    let col = |f: &dyn Fn(&crate::run::coupled::SteadyState) -> Value| -> Vec<Value> {
        s.iter().map(f).collect()
    };
    let p = &r.peak;
    let rd = &r.ringdown;
    let mut j = json!({
        "dimension": r.dimension.number(),
        "direction": r.direction.as_str(),
        "natural_frequency": r.natural_frequency,
        "modal_mass": r.modal_mass,
        "modal_damping": r.modal_damping,
        "force": r.force,
        "grain_mass": r.grain_mass,
        "frequencies": col(&|x| json!(x.frequency)),
        "amplitude_with": col(&|x| json!(x.amplitude)),
        "amplitude_with_stderr": col(&|x| json!(x.amplitude_stderr)),
        "amplitude_without": col(&|x| json!(x.amplitude_without)),
        "amplitude_without_stderr": col(&|_| json!(0.0)),
        "amplitude_without_source": "analytic (linear single-degree-of-freedom mode)",
        "steady": col(&|x| json!(x.steady)),
        "amplitude_drift": col(&|x| json!(x.amplitude_drift)),
        "added_mass_by_frequency": col(&|x| json!(x.added_mass)),
        "added_mass_by_frequency_stderr": col(&|x| json!(x.added_mass_stderr)),
        "loss_factor_by_frequency": col(&|x| json!(x.loss_factor)),
        "loss_factor_by_frequency_stderr": col(&|x| json!(x.loss_factor_stderr)),
        "peak_without": r.peak_without,
        "peak_with": r.peak.amplitude,
        "peak_with_stderr": r.peak.amplitude_stderr,
        "peak_frequency": r.peak.frequency,
        "peak_reduction": r.peak_reduction,
        "peak_reduction_stderr": r.peak_reduction_stderr,
        "loss_factor": p.loss_factor,
        "loss_factor_stderr": p.loss_factor_stderr,
        "added_mass": p.added_mass,
        "added_mass_stderr": p.added_mass_stderr,
        "peak_steady": p.steady,
        "ringdown": {
            "initial_amplitude": rd.initial_amplitude,
            "time": rd.time,
            "displacement": rd.displacement,
            "envelope_time": rd.envelope_time,
            "envelope": rd.envelope,
            "linear_fit": {"initial": rd.linear_fit.0, "rate": rd.linear_fit.1, "rms_residual": rd.linear_fit.2},
            "exponential_fit": {"initial": rd.exponential_fit.0, "rate": rd.exponential_fit.1, "rms_residual": rd.exponential_fit.2},
            "better_fit": rd.better_fit,
            "samples_per_period": RINGDOWN_SAMPLES_PER_PERIOD,
        },
        "dt": r.dt,
        "steps": r.steps,
        "wall_time": r.wall_time,
    });
    j["amplitude_predicted"] = json!(col(&|x| json!(x.amplitude_predicted)));
    j["amplitude_drift_stderr"] = json!(col(&|x| json!(x.amplitude_drift_stderr)));
    j["describing_function"] = json!(r.describing);
    j["prediction_max_rel_error"] = json!(r.prediction_max_rel_error);
    j["amplitude_predicted_stderr"] = json!(col(&|x| json!(x.amplitude_predicted_stderr)));
    j["prediction_max_difference_in_errors"] = json!(r.prediction_max_difference_in_errors);
    j["peak_reduction_per_seed"] = json!(r.peak_reduction_per_seed);
    j["peak_reduction_stderr_seeds"] = json!(r.peak_reduction_stderr_seeds);
    j["seeds"] = json!(r.seeds);
    j["settle_cycles"] = json!(r.settle_cycles);
    j["transient_left"] = json!(r.transient_left);
    j["error_source"] = json!(error_source(r));
    j["peak_search"] = json!(r.peak_search);
    j
}

/// How the peak was found between the swept frequencies (README "damper response", the peak),
/// in words: per seed, the states run at the `1/X²` parabola's vertex and whether it ended
/// within 1 % of the largest measured amplitude.
fn peak_found(r: &CoupledResponse) -> String {
    let spacing = sig(
        r.steady_states[1].frequency - r.steady_states[0].frequency,
        3,
    );
    let n = r.steady_states.len();
    let runs: Vec<String> = r
        .peak_search
        .iter()
        .map(|s| s.refined.len().to_string())
        .collect();
    let mut text = format!(
        "The peak with the damper is the largest amplitude measured: at the {n} swept \
         frequencies (spacing {spacing} Hz) and where the 1/X² parabola through the three highest \
         puts the peak between them, the stepped sine run on there from the state below, until \
         the parabola's vertex lies within {} % of the largest measured (at most {} states; \
         states run{}: {}).",
        sig(100.0 * PEAK_RESOLVED, 2),
        MAX_PEAK_REFINEMENTS,
        if r.peak_search.len() > 1 {
            " by seed"
        } else {
            ""
        },
        runs.join(", "),
    );
    if r.peak_search.iter().all(|s| s.resolved && !s.at_band_edge) {
        text.push_str(" The peak is resolved.");
    }
    let changes: Vec<String> = r
        .peak_search
        .iter()
        .filter_map(|s| s.recheck_change)
        .map(|c| format!("{:+.2} %", 100.0 * c))
        .collect();
    if !changes.is_empty() {
        text.push_str(&format!(
            " Recheck: the peak's state continued at its frequency for another {} cycles and \
             measured again changed its amplitude by {}{}; {}.",
            r.settle_cycles,
            changes.join(", "),
            if changes.len() > 1 { " (by seed)" } else { "" },
            if r.peak_search.iter().all(|s| s.settled) {
                format!("within {PEAK_SETTLED_ERRORS} combined errors or 1 %: the peak is settled")
            } else {
                "beyond that: the peak is not settled".to_string()
            }
        ));
    }
    text
}

/// Where the peak search did not end resolved, in words, with what to change; `None` where it
/// did for every seed.
fn peak_unresolved(r: &CoupledResponse) -> Option<String> {
    let mut why = Vec::new();
    for s in &r.peak_search {
        if s.at_band_edge {
            why.push(format!(
                "seed {}: the largest amplitude is at an end of the band, where the peak may lie \
                 beyond it (widen response.band)",
                s.seed
            ));
        } else if !s.resolved {
            why.push(match s.vertex {
                Some((f, a)) => format!(
                    "seed {}: the parabola's vertex (at {} Hz) is still {} above the largest \
                     amplitude measured (raise response.frequencies)",
                    s.seed,
                    sig(f, 4),
                    match s.vertex_excess {
                        Some(e) if a.is_finite() && e.is_finite() => {
                            format!("{} %", sig(100.0 * e, 2))
                        }
                        _ => "without bound".to_string(),
                    }
                ),
                None => format!(
                    "seed {}: the three highest states do not curve like a peak (the 1/X² \
                     parabola has no minimum between them; raise response.frequencies)",
                    s.seed
                ),
            });
        }
    }
    for s in &r.peak_search {
        if let (false, Some(again), Some(change)) = (s.settled, &s.recheck, s.recheck_change) {
            why.push(format!(
                "seed {}: the peak's state, continued at {} Hz for another {} cycles, changed \
                 its amplitude by {:+.1} % (the bed was still moving; raise \
                 response.settle_cycles)",
                s.seed,
                sig(again.frequency, 4),
                r.settle_cycles,
                100.0 * change
            ));
        }
    }
    (!why.is_empty()).then(|| {
        format!(
            "Peak not resolved or not settled: {}. The reduction factor is not a result.",
            why.join("; ")
        )
    })
}

/// What the stated errors are made of: one bed's measured cycles, or over several seeds the
/// larger of their spread and those errors (README "damper response", seed ensembles).
fn error_source(r: &CoupledResponse) -> &'static str {
    if r.seeds.len() > 1 {
        "the larger of the seeds' spread (t-scaled) and the errors over the measured cycles"
    } else {
        "the measured cycles of one bed"
    }
}

/// The frequency-response chart: amplitude with (measured, error bars) and without (analytic).
pub fn frf_chart(r: &CoupledResponse) -> XyChart {
    let mut c = XyChart::new(
        "Frequency response of the mode",
        "drive frequency f (Hz)",
        "amplitude X (mm)",
    );
    c.curves.push(Curve::solid(
        "without damper (analytic)",
        r.bare_curve.iter().map(|(f, a)| (*f, a * 1e3)).collect(),
    ));
    c.curves.push(Curve::dashed(
        "with damper (describing function)",
        r.predicted_curve
            .iter()
            .filter(|(_, a)| a.is_finite())
            .map(|(f, a)| (*f, a * 1e3))
            .collect(),
    ));
    c.series.push(
        amplitudes("with damper (coupled simulation)", r.steady_states.iter())
            .marker(Marker::Circle)
            .with_line(),
    );
    let refined = r.peak_search.iter().flat_map(|s| &s.refined);
    let rechecks = r.peak_search.iter().filter_map(|s| s.recheck.as_ref());
    for (series, marker) in [
        (
            amplitudes("with damper, peak search", refined),
            Marker::Diamond,
        ),
        (
            amplitudes("with damper, recheck", rechecks),
            Marker::TriangleUp,
        ),
    ] {
        if !series.points.is_empty() {
            c.series.push(series.marker(marker));
        }
    }
    c.ref_lines
        .push(RefLine::vertical(r.natural_frequency, "f_n"));
    c
}

/// The amplitudes of `states` with their errors [mm], against frequency [Hz].
fn amplitudes<'a>(name: &str, states: impl Iterator<Item = &'a SteadyState>) -> Series {
    let (points, errors): (Vec<(f64, f64)>, Vec<f64>) = states
        .map(|s| ((s.frequency, s.amplitude * 1e3), s.amplitude_stderr * 1e3))
        .unzip();
    Series::new(name, points).with_errors(errors)
}

/// The ring-down chart: `X(t)`, its positive peaks and both fits.
pub fn ringdown_chart(r: &CoupledResponse) -> XyChart {
    let rd = &r.ringdown;
    let mut c = XyChart::new(
        "Ring-down with the damper",
        "time t (s)",
        "box offset X (mm)",
    );
    c.curves.push(Curve::solid(
        "X(t)",
        rd.time
            .iter()
            .zip(&rd.displacement)
            .map(|(t, x)| (*t, x * 1e3))
            .collect(),
    ));
    let t_end = rd.time.last().copied().unwrap_or(0.0);
    let n = 100;
    let grid: Vec<f64> = (0..=n).map(|k| t_end * k as f64 / n as f64).collect();
    let (a, s, _) = rd.linear_fit;
    c.curves.push(Curve::dashed(
        "linear fit of the envelope",
        grid.iter()
            .map(|t| (*t, (a - s * t).max(0.0) * 1e3))
            .collect(),
    ));
    let (a, s, _) = rd.exponential_fit;
    c.curves.push(Curve::dashed(
        "exponential fit of the envelope",
        grid.iter()
            .map(|t| (*t, a * (-s * t).exp() * 1e3))
            .collect(),
    ));
    c.series.push(
        Series::new(
            "positive peaks",
            rd.envelope_time
                .iter()
                .zip(&rd.envelope)
                .map(|(t, x)| (*t, x * 1e3))
                .collect(),
        )
        .marker(Marker::Circle),
    );
    c
}

/// The files `write` leaves.
#[derive(Debug, Clone)]
pub struct ResponseFiles {
    /// `report.md`.
    pub markdown: PathBuf,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Writes `report.md`, `response.json` and the two charts into `dir`.
pub fn write(
    r: &CoupledResponse,
    design: &Design,
    command: &str,
    dir: &Path,
) -> Result<ResponseFiles, ChartError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| ChartError::Invalid(format!("{}: {e}", dir.display())))?;
    let mut files = vec![];
    for (stem, chart) in [("frf", frf_chart(r)), ("ringdown", ringdown_chart(r))] {
        let f = save(&chart, dir, stem)?;
        files.push(f.png);
        files.push(f.svg);
    }
    let io = |p: &Path, e: std::io::Error| ChartError::Invalid(format!("{}: {e}", p.display()));
    let json_path = dir.join("response.json");
    std::fs::write(&json_path, format!("{:#}\n", to_json(r))).map_err(|e| io(&json_path, e))?;
    files.push(json_path);
    let md = dir.join("report.md");
    let text = super::markdown::render(&document(r, design, command));
    std::fs::write(&md, text).map_err(|e| io(&md, e))?;
    files.push(md.clone());
    Ok(ResponseFiles {
        markdown: md,
        files,
    })
}

/// The report as a document.
pub fn document(r: &CoupledResponse, design: &Design, command: &str) -> Document {
    let mut d = Document::new(format!("{}: the damper on its mode", design.name));
    intro(&mut d, r, design, command);
    result(&mut d, r);
    frequency_response(&mut d, r);
    describing(&mut d, r);
    ring_down(&mut d, r);
    run_notes(&mut d, r, design);
    d
}

/// What the mode and the damper are, and how the report was made.
fn intro(d: &mut Document, r: &CoupledResponse, design: &Design, command: &str) {
    d.paragraph(format!(
        "A {} mode at f_n = {} Hz with modal mass M = {} kg and modal damping ζ_s = {}, driven \
         by F = {} N; {} grains of {} kg in the box. Made by `{command}`.",
        r.direction.as_str(),
        sig(r.natural_frequency, 4),
        sig(r.modal_mass, 4),
        sig(r.modal_damping, 3),
        sig(r.force, 3),
        design.damper.grains,
        sig(r.grain_mass, 3),
    ));
    d.paragraph(match r.dimension {
        Dimension::Three => {
            "The simulation is 3D (spheres in the box L × W × H): the grain mass and the grains' \
             force on the box are those of the whole box."
        }
        Dimension::Two => {
            "The simulation is 2D (grains move in a plane, one layer deep): the grain mass and \
             the grains' force on the box are those of that one layer."
        }
    });
    if r.direction == crate::core::drive::Direction::Vertical {
        d.paragraph(
            "Vertical mode: the regime map is for horizontal shaking and does not apply; every \
             number here comes from the coupled simulation.",
        );
    }
}

/// The result table: the peak reduction, the peaks, η and m_a at the peak, and what the errors mean.
fn result(d: &mut Document, r: &CoupledResponse) {
    let p = &r.peak;
    d.section("Result");
    d.table(
        ["quantity", "value", "error", "unit"],
        vec![
            row(
                "peak reduction factor",
                r.peak_reduction,
                r.peak_reduction_stderr,
                "",
            ),
            row(
                "peak amplitude without damper (analytic)",
                r.peak_without * 1e3,
                0.0,
                "mm",
            ),
            row(
                "peak amplitude with damper",
                r.peak.amplitude * 1e3,
                r.peak.amplitude_stderr * 1e3,
                "mm",
            ),
            row("frequency of that peak", r.peak.frequency, 0.0, "Hz"),
            row(
                "loss factor η at the peak",
                p.loss_factor,
                p.loss_factor_stderr,
                "",
            ),
            row(
                "apparent (added) mass at the peak",
                p.added_mass,
                p.added_mass_stderr,
                "kg",
            ),
            row("grain mass", r.grain_mass, 0.0, "kg"),
        ],
    );
    d.bullets([
        peak_found(r),
        if r.seeds.len() > 1 {
            format!(
                "Errors: {} initial beds (seeds {}); each error is {} (to 68 %). The peak \
                 reductions of the seeds: {}.",
                r.seeds.len(),
                r.seeds
                    .iter()
                    .map(u64::to_string)
                    .collect::<Vec<_>>()
                    .join(", "),
                error_source(r),
                r.peak_reduction_per_seed
                    .iter()
                    .map(|q| sig(*q, 4))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        } else {
            "Errors: standard errors over the measured cycles of one run (one initial bed); the \
             spread between initial beds is not in them (`--seeds` adds beds)."
                .to_string()
        },
        "The peak amplitude's error, and through it the reduction factor's, also holds each \
         seed's recheck (the peak's state measured again after another settling), its change \
         added in quadrature."
            .to_string(),
        "Loss factor η = (c + c_d) ω / k of mode and damper (2 ζ for viscous damping) and the \
         apparent mass m_a, from the first harmonic of X against the force."
            .to_string(),
    ]);
    let unsteady: Vec<String> = r
        .steady_states
        .iter()
        .filter(|s| !s.steady)
        .map(|s| {
            format!(
                "{} Hz (drift {} %{})",
                sig(s.frequency, 4),
                sig(100.0 * s.amplitude_drift, 2),
                noise_words(s.amplitude_drift_stderr)
            )
        })
        .collect();
    if settles_short(r.transient_left) {
        d.paragraph(format!(
            "Short settling: {} cycles a frequency leave {} % of each step's transient in the \
             bare mode (exp(−2π ζ_s n)); near the peak the amplitudes can still be rising, and \
             the drift rule may not see it. Leave response.settle_cycles out (the sweep then \
             settles until 0.1 % is left) or raise it.",
            r.settle_cycles,
            sig(100.0 * r.transient_left, 2)
        ));
    }
    if let Some(text) = peak_unresolved(r) {
        d.paragraph(text);
    }
    if !unsteady.is_empty() {
        d.paragraph(format!(
            "Not steady (amplitude drift between the halves of the measured cycles above 3 % and \
             above 2 of its errors): {}. \
             Raise response.settle_cycles; numbers at these frequencies are not results.",
            unsteady.join(", ")
        ));
    }
}

/// The stepped sine: its chart and its table.
fn frequency_response(d: &mut Document, r: &CoupledResponse) {
    d.section("Frequency response");
    d.figure(Figure {
        stem: "frf".into(),
        alt: "amplitude against frequency with and without the damper".into(),
        caption: format!(
            "Stepped sine: steady amplitude with the damper (coupled simulation, error bars: {}) \
             and without (analytic). Diamonds (peak search): the states run between the swept \
             frequencies; triangles (recheck): the peak's state measured again after another \
             settling; dashed: the describing function's prediction.",
            error_source(r)
        ),
    });
    d.table(
        STATE_COLUMNS,
        r.steady_states.iter().map(state_row).collect(),
    );
    let refined: Vec<Vec<String>> = r
        .peak_search
        .iter()
        .flat_map(|p| {
            p.refined.iter().map(move |s| {
                let mut row = vec![p.seed.to_string()];
                row.extend(state_row(s));
                row
            })
        })
        .collect();
    if !refined.is_empty() {
        d.paragraph(
            "Between the swept frequencies, where the 1/X² parabola through the three highest \
             put the peak (the peak search, in the order run):",
        );
        d.table(std::iter::once("seed").chain(STATE_COLUMNS), refined);
    }
}

/// The columns of [`state_row`].
const STATE_COLUMNS: [&str; 6] = [
    "f (Hz)",
    "X with (mm)",
    "X without (mm)",
    "η",
    "m_a (kg)",
    "steady",
];

/// `v ± e`: the value to three significant digits, the error to two (the tables' style).
fn value_pm(v: f64, e: f64) -> String {
    format!("{} ± {}", sig(v, 3), sig(e, 2))
}

/// One state's row of the frequency-response tables.
fn state_row(s: &SteadyState) -> Vec<String> {
    vec![
        sig(s.frequency, 4),
        value_pm(s.amplitude * 1e3, s.amplitude_stderr * 1e3),
        sig(s.amplitude_without * 1e3, 3),
        value_pm(s.loss_factor, s.loss_factor_stderr),
        value_pm(s.added_mass, s.added_mass_stderr),
        if s.steady { "yes" } else { "no" }.to_string(),
    ]
}

/// The describing function, its points and its prediction against the coupled sweep.
fn describing(d: &mut Document, r: &CoupledResponse) {
    d.section("Describing function");
    d.paragraph(format!(
        "Prescribed-motion runs at f_n ({} amplitudes, the box moved as A sin ωt) give the damper's apparent mass m_a(A) and damping c_d(A) from the first harmonic of the grains' force on the box; the response they predict solves X |k − (M + m_a(X)) ω² + i (c + c_d(X)) ω| = F (dashed in the chart above; the upper branch where several X solve it). {}",
        r.describing.len(),
        match r.prediction_max_rel_error {
            Some(e) => format!(
                "Where both apply (steady states with amplitudes inside the runs' range) the prediction and the coupled simulation differ by at most {} %, and by at most {} combined errors (the prediction's error from the runs' errors of m_a and c_d, each shifted by its error, with the state's; the table below has each).",
                sig(100.0 * e, 2),
                r.prediction_max_difference_in_errors.map_or("—".into(), |z| sig(z, 2)),
            ),
            None => "No steady state lies inside the runs' amplitude range: no comparison."
                .to_string(),
        }
    ));
    d.table(
        ["A (mm)", "m_a (kg)", "c_d (N s/m)", "ζ(A)"],
        r.describing
            .iter()
            .map(|p| {
                vec![
                    sig(p.amplitude * 1e3, 3),
                    value_pm(p.added_mass, p.added_mass_stderr),
                    value_pm(p.damping, p.damping_stderr),
                    sig(p.zeta, 3),
                ]
            })
            .collect(),
    );
    d.table(
        [
            "f (Hz)",
            "X simulated (mm)",
            "X predicted (mm)",
            "difference",
            "in combined errors",
        ],
        r.steady_states
            .iter()
            .map(|s| {
                vec![
                    sig(s.frequency, 4),
                    value_pm(s.amplitude * 1e3, s.amplitude_stderr * 1e3),
                    value_pm(
                        s.amplitude_predicted * 1e3,
                        s.amplitude_predicted_stderr * 1e3,
                    ),
                    format!(
                        "{} %",
                        sig(100.0 * (s.amplitude_predicted / s.amplitude - 1.0), 2)
                    ),
                    sig(
                        (s.amplitude_predicted - s.amplitude)
                            / s.amplitude_predicted_stderr.hypot(s.amplitude_stderr),
                        2,
                    ),
                ]
            })
            .collect(),
    );
}

/// The ring-down: its chart and the two fits of the envelope.
fn ring_down(d: &mut Document, r: &CoupledResponse) {
    let rd = &r.ringdown;
    d.section("Ring-down");
    d.figure(Figure {
        stem: "ringdown".into(),
        alt: "free decay of the mode with the damper".into(),
        caption: format!(
            "Free decay from A₀ = {} mm (released at X = 0 with 2π f_n A₀), its positive peaks \
             and the two fits of the envelope.",
            sig(rd.initial_amplitude * 1e3, 3)
        ),
    });
    d.table(
        [
            "fit of the envelope (its peaks above 5 % of the largest)",
            "initial (mm)",
            "rate",
            "RMS residual (mm)",
        ],
        vec![
            vec![
                "linear A₀ − r t".into(),
                sig(rd.linear_fit.0 * 1e3, 3),
                format!("r = {} mm/s", sig(rd.linear_fit.1 * 1e3, 3)),
                sig(rd.linear_fit.2 * 1e3, 3),
            ],
            vec![
                "exponential A₀ e^(−σ t)".into(),
                sig(rd.exponential_fit.0 * 1e3, 3),
                format!(
                    "σ = {} 1/s (ζ = σ/ω_n = {})",
                    sig(rd.exponential_fit.1, 3),
                    sig(
                        rd.exponential_fit.1 / (std::f64::consts::TAU * r.natural_frequency),
                        3
                    )
                ),
                sig(rd.exponential_fit.2 * 1e3, 3),
            ],
        ],
    );
    d.paragraph(format!(
        "The {} fit has the smaller residual over {} peaks.",
        rd.better_fit,
        rd.envelope.len()
    ));
}

/// The seeds, the step and the provenance.
fn run_notes(d: &mut Document, r: &CoupledResponse, design: &Design) {
    d.section("Run");
    d.paragraph(format!(
        "Seeds {:?} (independent initial beds, run in parallel): {}; the ring-down is the first \
         seed's. Each seed's peak reduction: {}.",
        r.seeds,
        if r.seeds.len() > 1 {
            "every error is the larger of the seeds' spread (t-scaled) and the errors over the \
             measured cycles"
        } else {
            "one bed: the errors are over its measured cycles only (`--seeds` for more)"
        },
        r.peak_reduction_per_seed
            .iter()
            .map(|q| sig(*q, 4))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    d.paragraph(format!(
        "dt = {} s, {} steps, {} s wall time.",
        sig(r.dt, 3),
        r.steps,
        sig(r.wall_time, 3),
    ));
    // A line of its own, so that `Provenance::find` reads it back (tests/provenance.rs).
    d.paragraph(Provenance::of(&design.name, design).line());
}

fn row(name: &str, v: f64, e: f64, unit: &str) -> Vec<String> {
    vec![
        name.to_string(),
        sig(v, 4),
        if e > 0.0 { sig(e, 2) } else { "—".into() },
        unit.to_string(),
    ]
}
