//! The design report as a [`Document`]: one function per section, in the order of the report.

use super::summary::{
    fmt_bounds, fmt_est, fmt_interval, fmt_xs, predicted_b, refinements, run_header, run_rows,
    summary_rows, unit, THREE_D_NOTE, TWO_D_CAVEAT,
};
use super::{BedPictures, ReportChart};
use crate::config::design::Design;
use crate::design::outcome::{
    DesignOutcome, Estimate, PointResult, RegimeSummary, RunRecord, TuningOutcome,
};
use crate::format::{measured as fmt, percent as pct, seconds as secs, sig};
use crate::report::document::{Document, Figure};
use crate::report::provenance::Provenance;

/// The report as a document: inputs, summary, warnings, the operating point, the confirmatory
/// runs, tuning, the optimum, robustness, error against run time, the bed, and the inputs as
/// resolved.
pub fn document(
    o: &DesignOutcome,
    design: &Design,
    charts: &[ReportChart],
    skipped: &[String],
    bed: &BedPictures,
) -> Document {
    let mut d = Document::new(format!("Granular damper design: {}", o.name));
    let figure = |d: &mut Document, stem: &str| {
        if let Some(c) = charts.iter().find(|c| c.stem == stem) {
            d.figure(Figure {
                stem: c.stem.clone(),
                alt: c.stem.replace('_', " "),
                caption: c.caption.clone(),
            });
        }
    };
    d.paragraph(introduction(o, design));
    d.paragraph(Provenance::of(&design.name, design).line());
    d.section("Summary");
    let rows = summary_rows(o).into_iter().map(|r| r.to_vec()).collect();
    d.table(["quantity", "value", "from / cost"], rows);
    warnings(&mut d, o);

    d.section("1. The operating point on the phase diagram");
    operating_point(&mut d, o);
    figure(&mut d, "phase_diagram");

    d.section("2. Confirmatory simulations at the operating point");
    point(&mut d, &o.operating);

    d.section("3. Tuning");
    match &o.tuning {
        None => {
            d.paragraph(
                "Not tuned: the design has no `[tune]` section (add one to tune fill_fraction \
                 and/or box_length).",
            );
        }
        Some(t) => {
            tuning(&mut d, o, t);
            for v in &t.variables {
                figure(&mut d, &format!("tuning_{v}"));
            }
            figure(&mut d, "tuning_history");
        }
    }

    d.section("4. Confirmatory simulations at the optimum");
    match (&o.optimum, &o.tuning) {
        (Some(p), Some(t)) => {
            d.paragraph(format!(
                "At {} ({}).",
                fmt_xs(t, &t.best_x),
                p.regime.verdict
            ));
            point(&mut d, p);
        }
        (Some(p), None) => point(&mut d, p),
        (None, _) => {
            d.paragraph("No optimum to confirm: the design was not tuned.");
        }
    }

    if let Some(c) = &o.coupled {
        d.subsection("The coupled objective: predicted and confirmed peak");
        coupled(&mut d, c);
    }

    d.section("5. Robustness");
    robustness(&mut d, o);
    figure(&mut d, "robustness");

    d.section("6. Error against run time (confirmatory runs)");
    d.paragraph(
        "Relative statistical error of b against the wall time of the averaged cycles, from each \
         run's own cycles (autocorrelation-corrected); the mean of several seeds against their \
         summed wall time. Halving the error costs four times the run time.",
    );
    figure(&mut d, "error_vs_time");

    if !bed.snapshots.is_empty() || bed.animation.is_some() {
        d.section("7. The bed");
        d.paragraph(
            "What the grains do at the design's points: the first seed's confirmatory run, run \
             once more with frame samplers plugged in (same design and seed, so the same run).",
        );
        for (c, _) in &bed.snapshots {
            d.figure(Figure {
                stem: c.stem.clone(),
                alt: c.stem.replace('_', " "),
                caption: c.caption.clone(),
            });
        }
        if let Some(a) = &bed.animation {
            d.animation(a.clone());
        }
    }

    if !skipped.is_empty() {
        d.section("Charts left out");
        d.bullets(skipped.iter().cloned());
    }
    objectives(&mut d, o.dimension());
    inputs(&mut d, o);
    d
}

/// The opening paragraph: the mode, the damper, the objective, the tool.
fn introduction(o: &DesignOutcome, design: &Design) -> String {
    let m = &design.mechanism;
    let d = &design.damper;
    let regime = &o.operating.regime;
    format!(
        "Mode at f = {} Hz, amplitude A = {} mm (Aω = {} cm/s{}){}. Damper: box L = {} cm × {}, {} \
         {} grains of radius {} mm (spread {}), density {} kg/m³, g = {} m/s². Objective: **{}** \
         (`{}`) [{}]. Written by `damper design` ({} v{}).",
        sig(m.frequency, 4),
        sig(1e3 * m.amplitude, 4),
        sig(100.0 * regime.velocity_amplitude, 4),
        regime
            .gamma
            .map(|g| format!(", Γ = {}", sig(g, 3)))
            .unwrap_or_default(),
        m.modal_mass
            .map(|mm| format!(", modal mass M = {} kg", sig(mm, 4)))
            .unwrap_or_default(),
        sig(100.0 * d.box_length, 4),
        d.box_height
            .map(|h| format!("H = {} cm (closed)", sig(100.0 * h, 4)))
            .unwrap_or_else(|| "open top".into()),
        d.grains,
        d.material_name,
        sig(1e3 * d.radius, 4),
        d.radius_spread,
        sig(d.density, 4),
        design.gravity,
        o.objective.symbol(),
        o.objective,
        o.objective_unit,
        env!("CARGO_PKG_NAME"),
        env!("CARGO_PKG_VERSION"),
    )
}

fn warnings(d: &mut Document, o: &DesignOutcome) {
    d.section("Warnings");
    if o.warnings.is_empty() {
        d.paragraph(
            "None: every run kept overlaps below 0.1 radius, looked steady and balanced its \
             energy within 1 %.",
        );
    } else {
        d.bullets(o.warnings.iter().map(|w| format!("⚠ {w}")));
    }
}

/// The verdict of the phase diagram and the margins to its boundaries.
fn operating_point(d: &mut Document, o: &DesignOutcome) {
    let regime = &o.operating.regime;
    d.paragraph(format!("{}.", regime.verdict));
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_string();
    let rows: Vec<Vec<String>> = regime
        .margins
        .iter()
        .map(|m| {
            vec![
                m.label.clone(),
                format!("{}×", sig(m.ratio, 3)),
                yes_no(m.borders_regime),
                yes_no(m.within_uncertainty),
            ]
        })
        .collect();
    if rows.is_empty() {
        d.paragraph("No gravity: the gravity-based boundaries do not apply.");
    } else {
        d.table(
            [
                "boundary",
                "point / boundary",
                "borders this regime",
                "within its uncertainty",
            ],
            rows,
        );
    }
    if let Some(r) = &regime.no_prediction {
        d.paragraph(format!("No scaling-law b: {r}."));
    }
}

/// The runs of one point and their mean over seeds.
fn point(d: &mut Document, p: &PointResult) {
    let zeta = p.zeta.is_some();
    let runs: Vec<(&RunRecord, &RegimeSummary)> = p.runs.iter().map(|r| (r, &p.regime)).collect();
    d.table(run_header(zeta), run_rows(&runs, zeta));
    // Every objective is among these numbers: the objective is named, not repeated.
    d.paragraph(format!(
        "Over the {} seeds: the mean, its stated error the larger of two parts — between seeds \
         t(N−1)·s/√N (Student's t for a 68 % interval with few seeds) and within runs √Σσ²/N — \
         and their ratio s/√N over the within-run part (≈ 1 when the runs' errors explain the \
         spread, ≫ 1 when the state depends on the initial bed). Wall time {} (the seeds ran \
         in parallel; {} of runs in all).",
        p.runs.len(),
        secs(p.wall_seconds),
        secs(p.runs.iter().map(|r| r.wall_seconds).sum())
    ));
    let mut rows = vec![
        parts_row("b [1/s]", &p.b),
        parts_row("P [W]", &p.power),
        parts_row("c_eq [kg/s]", &p.c_eq),
    ];
    if let Some(z) = &p.zeta {
        rows.push(parts_row("ζ", z));
    }
    d.table(
        [
            "output",
            "mean ± error",
            "between seeds",
            "within runs",
            "spread/run error",
            "error set by",
        ],
        rows,
    );
    if zeta {
        let note = match p.runs.first().map_or(2, |r| r.dimension) {
            3 => THREE_D_NOTE,
            _ => TWO_D_CAVEAT,
        };
        d.paragraph(format!("ζ: {note}."));
    }
}

/// One output of an ensemble: mean ± error, both parts, their ratio and which one sets it.
fn parts_row(name: &str, e: &Estimate) -> Vec<String> {
    let g = |x: Option<f64>| x.map_or("–".into(), |x| sig(x, 2));
    vec![
        name.to_string(),
        fmt_est(e),
        g(e.seeds_err),
        g(e.propagated_err),
        g(e.ratio),
        match e.dominated_by {
            Some("seeds") => "the seeds".into(),
            Some(_) => "the runs".into(),
            None => "–".into(),
        },
    ]
}

/// How the grain count moved over the evaluations, read from the log (a tuned fill fraction
/// sets the count; a tuned box length keeps it or follows it by `[tune] hold`).
fn count_rule(t: &TuningOutcome) -> String {
    let lo = t.log.iter().map(|e| e.grains).min();
    let hi = t.log.iter().map(|e| e.grains).max();
    match (lo, hi) {
        (Some(lo), Some(hi)) if lo == hi => format!(
            "The grain count stayed {lo} at every evaluation (a count given and held while the \
             box length moved, `[tune] hold = \"count\"`)."
        ),
        (Some(lo), Some(hi)) => format!(
            "The grain count followed the tuned variables, from {lo} to {hi} grains: a fill \
             fraction sets N = round(fill · capacity), the capacity 0.82 L H/⟨πR²⟩ in 2D and \
             0.64 L W H/⟨(4/3)πR³⟩ in 3D (a tuned fill fraction, or a box length tuned with \
             `[tune] hold = \"fill_fraction\"`)."
        ),
        _ => "No evaluation ran, so no grain count was set.".into(),
    }
}

/// How the tuner ran and every evaluation it made.
fn tuning(d: &mut Document, o: &DesignOutcome, t: &TuningOutcome) {
    d.paragraph(format!(
        "Maximised **{}** over {} ({}). Every evaluation is an ensemble of {} seeds, {}…{}, the \
         same for all (common random numbers), its value the mean and its error the ensemble's. \
         Bounds given {}, used {}. Stopped: {}. {} evaluations, {} simulated, {}; {}.",
        t.objective.symbol(),
        t.variables.join(" and "),
        if t.variables.len() == 1 {
            "a coarse scan, then a refinement that spends an evaluation only where a difference \
             lies above the noise: the vertex of the parabola through the best and its \
             neighbours when it promises more than the best's error, else the middle between the \
             best and a neighbour that differs from it by more than 2 combined errors"
        } else {
            "argmin's Nelder–Mead in the unit square"
        },
        t.seeds,
        t.seed,
        t.seed + t.seeds as u64 - 1,
        fmt_bounds(&t.bounds_given),
        fmt_bounds(&t.bounds_used),
        t.stopped,
        t.log.len(),
        t.simulations,
        secs(t.wall_seconds),
        refinements(t)
    ));
    d.paragraph(format!(
        "The optimum: best {} with {} = {}{}; within the noise of the best (the x whose {} lies \
         within 2 combined errors of it): **{}**. The optimum is confirmed below on fresh seeds.",
        fmt_xs(t, &t.best_x),
        t.objective,
        fmt(t.best_value, Some(t.best_stderr)),
        unit(o),
        t.objective,
        fmt_interval(t)
    ));
    d.paragraph(count_rule(t));
    if let Some(c) = &t.constraint {
        d.paragraph(format!("Added-mass budget ({}): {}.", c.handling, c.note));
    }
    d.bullets(t.notes.iter().map(|n| format!("tuner: {n}")));
    let rows = t
        .log
        .iter()
        .map(|e| {
            vec![
                (e.index + 1).to_string(),
                e.stage.clone(),
                fmt_xs(t, &e.x),
                e.grains.to_string(),
                e.added_mass_ratio.map(pct).unwrap_or_else(|| "–".into()),
                match (&e.failed, e.feasible) {
                    (Some(why), _) => format!("failed ({why}): penalised, the tuning went on"),
                    (None, true) => fmt(e.value, Some(e.stderr)),
                    (None, false) => {
                        format!("{:.3} (infeasible, penalised, not simulated)", e.value)
                    }
                },
                e.objective.as_ref().map_or("–".into(), |est| {
                    let r = est
                        .ratio
                        .map_or(String::new(), |r| format!(" (spread/run {})", sig(r, 2)));
                    match est.dominated_by {
                        Some("seeds") => format!("the seeds{r}"),
                        Some(_) => format!("the runs{r}"),
                        None => "–".into(),
                    }
                }),
                if e.runs.is_empty() {
                    "–".into()
                } else {
                    let (b, err): (Vec<f64>, Vec<Option<f64>>) =
                        e.runs.iter().map(|r| (r.b(), r.b_stderr())).unzip();
                    Estimate::combine(&b, &err).map_or("–".into(), |est| fmt_est(&est))
                },
                predicted_b(&e.regime),
                if e.stage == "scan" || e.reason.is_empty() {
                    e.stage.clone()
                } else {
                    e.reason.clone()
                },
                e.above_noise
                    .map_or("–".into(), |a| format!("{}×", sig(a, 2))),
                match e.reused_from {
                    Some(i) => format!("0 (same grains as #{})", i + 1),
                    None => secs(e.wall_seconds),
                },
            ]
        })
        .collect();
    d.table(
        [
            "#".to_string(),
            "stage".into(),
            "x".into(),
            "grains".into(),
            "added mass".into(),
            format!("{} [{}]", t.objective, o.objective_unit),
            "error set by".into(),
            "b [1/s]".into(),
            "b predicted by the map".into(),
            "why this evaluation".into(),
            "above the noise".into(),
            "wall time".into(),
        ],
        rows,
    );
}

/// The objective at ±10 % of amplitude and frequency, and the runs behind it.
fn robustness(d: &mut Document, o: &DesignOutcome) {
    d.paragraph(format!(
        "The {} at ±10 % of the mode's amplitude (frequency fixed) and ±10 % of its frequency \
         (amplitude fixed). Each change is the mean over the seeds of the change against the \
         nominal run of the same seed (paired: common random numbers); its error is the larger of \
         the paired changes' spread between seeds (t-scaled) and their runs' own errors.",
        o.robustness_of
    ));
    let rows = o
        .robustness
        .iter()
        .map(|c| {
            let r = &c.runs[0];
            vec![
                format!("{} {:+.0} %", c.parameter, 100.0 * c.rel_change),
                sig(r.frequency, 4),
                sig(1e3 * r.amplitude, 4),
                c.regime.label.clone(),
                if c.same_regime { "yes" } else { "**no**" }.into(),
                fmt_est(&c.objective),
                fmt(
                    100.0 * c.objective_change,
                    c.objective_change_err.map(|e| 100.0 * e),
                ) + " %",
                secs(c.runs.iter().map(|r| r.wall_seconds).sum()),
            ]
        })
        .collect();
    d.table(
        [
            "case".to_string(),
            "f [Hz]".into(),
            "A [mm]".into(),
            "regime".into(),
            "same regime".into(),
            format!("{} [{}]", o.objective, o.objective_unit),
            "change".into(),
            "wall time".into(),
        ],
        rows,
    );
    let runs: Vec<(&RunRecord, &RegimeSummary)> = o
        .robustness
        .iter()
        .flat_map(|c| c.runs.iter().map(move |r| (r, &c.regime)))
        .collect();
    let zeta = o.modal_mass.is_some();
    d.table(run_header(zeta), run_rows(&runs, zeta));
}

/// The describing function's peak at the optimum against the coupled sweeps', and the untreated
/// mode simulated against its analytic peak.
fn coupled(d: &mut Document, c: &crate::design::coupled::CoupledOutcome) {
    let mm = |e: &Estimate| fmt(1e3 * e.mean, e.err.map(|x| 1e3 * x));
    d.paragraph(format!(
        "Under the force F = {} N over {} swept frequencies ({:.2}–{:.2} Hz): the tuning searched          the peak the describing function predicts (prescribed-motion runs at six amplitudes per          seed, the tuning's seeds); the optimum is confirmed by coupled stepped-sine sweeps on          fresh seeds. Errors: the seeds' spread (t-scaled) or the within-seed error (the          describing points' errors for the prediction, the measured cycles for the sweeps), the          larger.",
        sig(c.force, 4),
        c.frequencies.len(),
        c.frequencies.first().copied().unwrap_or(f64::NAN),
        c.frequencies.last().copied().unwrap_or(f64::NAN),
    ));
    let row = |name: &str, p: &crate::design::coupled::PeakEstimate| {
        vec![
            name.to_string(),
            mm(&p.amplitude),
            fmt(p.reduction.mean, p.reduction.err),
            p.per_seed
                .iter()
                .map(|x| format!("{:.2}", x.frequency))
                .collect::<Vec<_>>()
                .join(", "),
            format!("{:?}", p.seeds),
            if p.steady { "yes" } else { "no" }.to_string(),
        ]
    };
    d.table(
        [
            "",
            "peak with damper [mm]",
            "peak reduction",
            "at [Hz]",
            "seeds",
            "steady",
        ],
        vec![
            row("predicted (describing function)", &c.predicted),
            row("confirmed (coupled sweeps)", &c.confirmed),
        ],
    );
    d.paragraph(format!(
        "**{}.** {}",
        if c.agree {
            "They agree"
        } else {
            "They disagree"
        },
        c.verdict
    ));
    d.paragraph(format!(
        "The untreated mode: {:.4} mm analytic at {:.3} Hz; simulated (the empty box on the mode)          {:.4} mm ({:+.2} %).",
        1e3 * c.untreated.analytic,
        c.untreated.frequency,
        1e3 * c.untreated.simulated,
        100.0 * c.untreated.rel_error
    ));
}

fn objectives(d: &mut Document, dimension: u8) {
    d.section("Objectives");
    d.bullets([
        "`power`: mean power dissipated in the grain contacts over the measured cycles [W].",
        "`b`: the paper's damping parameter ⟨W_diss⟩/(2⟨Σ m v²⟩) [1/s].",
        "`c_eq`: the equivalent viscous coefficient P/⟨v_box²⟩ [kg/s]: a dashpot of this \
         coefficient on the mode dissipates the same power.",
        "`zeta`: the added damping ratio c_eq/(2 M ω) of a mode of modal mass M.",
        "`peak_reduction`: the bare mode's resonance peak over the peak with the damper under \
         [response] force, searched with the describing function, confirmed by coupled sweeps; \
         every point also reports ζ.",
    ]);
    d.paragraph(if dimension == 3 {
        "The simulation is 3D (spheres in the box L × W × H): grain mass, power and c_eq are \
         those of the whole box. The regime map is a calibration of the 2D scene: it places the \
         point by Γ and Aω only, and the simulation decides."
    } else {
        "The simulation is 2D (grains move in a plane, one layer deep): grain mass, power and \
         c_eq are those of that one layer."
    });
}

fn inputs(d: &mut Document, o: &DesignOutcome) {
    d.section("Inputs as resolved");
    d.paragraph("`design.resolved.toml` (repeat with `damper design design.resolved.toml`):");
    d.code("toml", o.resolved_toml.clone());
    if let Some(t) = &o.optimum_toml {
        d.paragraph("The optimum, `optimum.toml`:");
        d.code("toml", t.clone());
    }
}
