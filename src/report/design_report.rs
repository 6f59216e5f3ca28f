//! The report of `damper design`: `report.md` (inputs as resolved, summary, warnings, every
//! simulated number with its error and run time), `result.json`, `design.resolved.toml`
//! (`optimum.toml` when tuned), `job.log`, and charts as PNG + SVG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use comfy_table::{presets::UTF8_FULL, Table};

use super::charts::{
    self, edges_from_centers, Axis, ChartError, Curve, Heatmap, MarkedPoint, Marker, RefLine,
    Scale, Series, XyChart,
};
use crate::config::design::Design;
use crate::design::outcome::{DesignOutcome, Estimate, PointResult, RunRecord, TuningOutcome};
use crate::format::{measured as fmt, percent as pct, seconds as secs, sig};
use crate::physics::operating::{self, OperatingPoint};
use crate::physics::regime::{classify, Calibration};

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A chart failed.
    #[error(transparent)]
    Chart(#[from] ChartError),
}

/// A chart of the report.
#[derive(Debug, Clone)]
pub struct ReportChart {
    /// File stem (`phase_diagram`).
    pub stem: String,
    /// Caption in the report.
    pub caption: String,
    /// `stem.png`.
    pub png: PathBuf,
    /// `stem.svg`.
    pub svg: PathBuf,
}

/// What was written.
#[derive(Debug, Clone)]
pub struct ReportFiles {
    /// The folder.
    pub dir: PathBuf,
    /// `report.md`.
    pub markdown: PathBuf,
    /// Every file written, the charts' PNG and SVG included.
    pub files: Vec<PathBuf>,
    /// The charts.
    pub charts: Vec<ReportChart>,
}

fn fmt_est(e: &Estimate) -> String {
    fmt(e.mean, e.err)
}

fn unit(o: &DesignOutcome) -> String {
    if o.objective_unit == "-" {
        String::new()
    } else {
        format!(" {}", o.objective_unit)
    }
}

fn fmt_bounds(b: &[(f64, f64)]) -> String {
    b.iter()
        .map(|(lo, hi)| format!("[{}, {}]", sig(*lo, 4), sig(*hi, 4)))
        .collect::<Vec<_>>()
        .join(" × ")
}

/// The summary as rows (quantity, value, how it was obtained and what it cost), for the terminal
/// table and the Markdown table alike.
pub fn summary_rows(o: &DesignOutcome) -> Vec<[String; 3]> {
    let op = &o.operating;
    let k = op.runs.len();
    let mut rows = vec![
        [
            "regime (phase diagram)".to_string(),
            op.regime.label.clone(),
            "scaling laws, instant".into(),
        ],
        [
            "b predicted".into(),
            match (op.regime.predicted_b, op.regime.predicted_b_stderr) {
                (Some(b), e) => format!("{} 1/s", fmt(b, e)),
                _ => "no law in this regime".into(),
            },
            "scaling laws, instant".into(),
        ],
        [
            "b at the operating point".into(),
            format!("{} 1/s", fmt_est(&op.b)),
            format!("{k} seeds, {}", secs(op.wall_seconds)),
        ],
        [
            "dissipated power".into(),
            format!("{} W", fmt_est(&op.power)),
            "same runs".into(),
        ],
        [
            "c_eq = P/⟨v_box²⟩".into(),
            format!("{} kg/s", fmt_est(&op.c_eq)),
            "same runs".into(),
        ],
    ];
    if let Some(z) = &op.zeta {
        rows.push([
            "ζ = c_eq/(2Mω)".into(),
            fmt_est(z),
            format!(
                "same runs, M = {} kg",
                sig(o.modal_mass.unwrap_or(f64::NAN), 4)
            ),
        ]);
    }
    rows.push([
        "grains, grain mass".into(),
        format!(
            "{}, {} kg{}",
            op.grains,
            sig(op.grain_mass, 3),
            op.added_mass_ratio
                .map(|r| format!(" ({} of M)", pct(r)))
                .unwrap_or_default()
        ),
        op.fill_fraction
            .map(|f| format!("fill fraction {f:.3}"))
            .unwrap_or_else(|| "open box".into()),
    ]);
    if let (Some(t), Some(p)) = (&o.tuning, &o.optimum) {
        rows.push([
            format!("tuned {}", t.variables.join(" + ")),
            fmt_xs(t, &t.best_x),
            format!(
                "{} evaluations ({} simulated), {}, stopped: {}",
                t.log.len(),
                t.simulations,
                secs(t.wall_seconds),
                t.stopped
            ),
        ]);
        rows.push([
            format!("{} at the optimum", o.objective),
            format!("{}{}", fmt_est(&p.objective), unit(o)),
            format!("{} seeds, {}", p.runs.len(), secs(p.wall_seconds)),
        ]);
        rows.push([
            format!("{} at the operating point", o.objective),
            format!("{}{}", fmt_est(&op.objective), unit(o)),
            "for comparison".into(),
        ]);
        rows.push([
            "grains at the optimum".into(),
            format!(
                "{}, {} kg{}",
                p.grains,
                sig(p.grain_mass, 3),
                p.added_mass_ratio
                    .map(|r| format!(" ({} of M)", pct(r)))
                    .unwrap_or_default()
            ),
            p.fill_fraction
                .map(|f| format!("fill fraction {f:.3}, L = {} m", sig(p.box_length, 4)))
                .unwrap_or_else(|| format!("L = {} m", sig(p.box_length, 4))),
        ]);
    } else {
        rows.push([
            format!("{} (reported objective)", o.objective),
            format!("{}{}", fmt_est(&op.objective), unit(o)),
            "not tuned (no [tune])".into(),
        ]);
    }
    if !o.robustness.is_empty() {
        let worst = o.robustness.iter().max_by(|a, b| {
            a.objective_change
                .abs()
                .total_cmp(&b.objective_change.abs())
        });
        let kept = o.robustness.iter().all(|c| c.same_regime);
        let t: f64 = o
            .robustness
            .iter()
            .flat_map(|c| c.runs.iter())
            .map(|r| r.wall_seconds)
            .sum();
        if let Some(w) = worst {
            rows.push([
                "robustness (±10 % A, ±10 % f)".into(),
                format!(
                    "{}; largest change of {} {} at {} {:+.0} %",
                    if kept {
                        "stays in its regime".to_string()
                    } else {
                        "LEAVES its regime".to_string()
                    },
                    o.objective,
                    fmt(
                        100.0 * w.objective_change,
                        w.objective_change_err.map(|e| 100.0 * e)
                    ) + " %",
                    w.parameter,
                    100.0 * w.rel_change
                ),
                format!("{} runs, {}", o.robustness.len(), secs(t)),
            ]);
        }
    }
    rows.push([
        "warnings".into(),
        o.warnings.len().to_string(),
        "listed in the report".into(),
    ]);
    rows.push([
        "total".into(),
        format!("{} simulations", o.simulations),
        secs(o.wall_seconds),
    ]);
    rows
}

/// The summary as a terminal table.
pub fn summary_table(o: &DesignOutcome) -> Table {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec!["quantity", "value", "from / cost"]);
    for r in summary_rows(o) {
        t.add_row(r.to_vec());
    }
    t
}

fn md_table(out: &mut String, header: &[&str], rows: &[Vec<String>]) {
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(
        out,
        "|{}|",
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for r in rows {
        let cells: Vec<String> = r.iter().map(|c| c.replace('|', "\\|")).collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    let _ = writeln!(out);
}

fn fmt_xs(t: &TuningOutcome, x: &[f64]) -> String {
    t.variables
        .iter()
        .zip(x)
        .map(|(n, v)| {
            if n == "box_length" {
                format!("L = {} cm", sig(100.0 * v, 4))
            } else {
                format!("fill = {v:.3}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn run_rows(runs: &[&RunRecord], zeta: bool) -> Vec<Vec<String>> {
    runs.iter()
        .map(|r| {
            let mut row = vec![
                r.label.clone(),
                r.grains.to_string(),
                fmt(r.b(), r.b_stderr()),
                fmt(r.power, r.power_stderr),
                fmt(r.c_eq, r.c_eq_stderr),
            ];
            if zeta {
                row.push(fmt(r.zeta.unwrap_or(f64::NAN), r.zeta_stderr));
            }
            row.extend([
                format!("{:.1e}", r.energy_balance_rel_error()),
                format!("{:.3}", r.max_overlap_ratio()),
                if r.steady() {
                    "yes".into()
                } else {
                    "no".into()
                },
                format!("{:.2e}", r.dt),
                r.steps.to_string(),
                secs(r.wall_seconds),
            ]);
            row
        })
        .collect()
}

fn run_header(zeta: bool) -> Vec<&'static str> {
    let mut h = vec!["run", "grains", "b [1/s]", "P [W]", "c_eq [kg/s]"];
    if zeta {
        h.push("ζ");
    }
    h.extend([
        "energy balance",
        "max overlap / R",
        "steady",
        "dt [s]",
        "steps",
        "wall time",
    ]);
    h
}

fn point_section(out: &mut String, p: &PointResult, o: &DesignOutcome) {
    let zeta = p.zeta.is_some();
    let runs: Vec<&RunRecord> = p.runs.iter().collect();
    md_table(out, &run_header(zeta), &run_rows(&runs, zeta));
    let _ = writeln!(
        out,
        "Over the {} seeds (mean; error the larger of the seeds' scatter and the propagated run \
         errors): b = {} 1/s, P = {} W, c_eq = {} kg/s{}; {} = {}{}. Run time {}.\n",
        p.runs.len(),
        fmt_est(&p.b),
        fmt_est(&p.power),
        fmt_est(&p.c_eq),
        p.zeta
            .as_ref()
            .map(|z| format!(", ζ = {}", fmt_est(z)))
            .unwrap_or_default(),
        o.objective,
        fmt_est(&p.objective),
        unit(o),
        secs(p.wall_seconds)
    );
}

/// The report as Markdown.
pub fn markdown(
    o: &DesignOutcome,
    design: &Design,
    charts: &[ReportChart],
    skipped: &[String],
) -> String {
    let mut s = String::new();
    let m = &design.mechanism;
    let d = &design.damper;
    let op = &o.operating;
    let _ = writeln!(s, "# Granular damper design: {}\n", o.name);
    let _ = writeln!(
        s,
        "Mode at f = {} Hz, amplitude A = {} mm (Aω = {} cm/s{}){}. Damper: box L = {} cm × {}, {} \
         {} grains of radius {} mm (spread {}), density {} kg/m³, g = {} m/s². Objective: **{}** [{}]. \
         Written by `damper design` ({} v{}).\n",
        sig(m.frequency, 4),
        sig(1e3 * m.amplitude, 4),
        sig(100.0 * op.regime.velocity_amplitude, 4),
        op.regime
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
        o.objective,
        o.objective_unit,
        env!("CARGO_PKG_NAME"),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(s, "## Summary\n");
    let rows: Vec<Vec<String>> = summary_rows(o).into_iter().map(|r| r.to_vec()).collect();
    md_table(&mut s, &["quantity", "value", "from / cost"], &rows);

    let _ = writeln!(s, "## Warnings\n");
    if o.warnings.is_empty() {
        let _ = writeln!(
            s,
            "None: every run kept overlaps below 0.1 radius, looked steady and balanced its energy within 1 %.\n"
        );
    } else {
        for w in &o.warnings {
            let _ = writeln!(s, "- ⚠ {w}");
        }
        let _ = writeln!(s);
    }

    let chart = |s: &mut String, stem: &str| {
        if let Some(c) = charts.iter().find(|c| c.stem == stem) {
            let _ = writeln!(
                s,
                "![{}]({}.png)\n\n*{}* ([SVG]({}.svg))\n",
                c.stem.replace('_', " "),
                c.stem,
                c.caption,
                c.stem
            );
        }
    };

    let _ = writeln!(s, "## 1. The operating point on the phase diagram\n");
    let _ = writeln!(s, "{}.\n", op.regime.verdict);
    let margin_rows: Vec<Vec<String>> = op
        .regime
        .margins
        .iter()
        .map(|m| {
            vec![
                m.label.clone(),
                format!("{}×", sig(m.ratio, 3)),
                if m.borders_regime { "yes" } else { "no" }.into(),
                if m.within_uncertainty { "yes" } else { "no" }.into(),
            ]
        })
        .collect();
    if margin_rows.is_empty() {
        let _ = writeln!(
            s,
            "No gravity: the gravity-based boundaries do not apply.\n"
        );
    } else {
        md_table(
            &mut s,
            &[
                "boundary",
                "point / boundary",
                "borders this regime",
                "within its uncertainty",
            ],
            &margin_rows,
        );
    }
    if let Some(r) = &op.regime.no_prediction {
        let _ = writeln!(s, "No scaling-law b: {r}.\n");
    }
    chart(&mut s, "phase_diagram");

    let _ = writeln!(s, "## 2. Confirmatory simulations at the operating point\n");
    point_section(&mut s, op, o);

    let _ = writeln!(s, "## 3. Tuning\n");
    match &o.tuning {
        None => {
            let _ = writeln!(
                s,
                "Not tuned: the design has no `[tune]` section (add one to tune fill_fraction and/or box_length).\n"
            );
        }
        Some(t) => {
            let _ = writeln!(
                s,
                "Maximised **{}** over {} with argmin ({}), every evaluation with seed {} (common random \
                 numbers). Bounds given {}, used {}. Stopped: {}. {} evaluations, {} simulated, {}.\n",
                t.objective,
                t.variables.join(" and "),
                if t.variables.len() == 1 {
                    "coarse scan, then Brent on the bracket"
                } else {
                    "Nelder–Mead"
                },
                t.seed,
                fmt_bounds(&t.bounds_given),
                fmt_bounds(&t.bounds_used),
                t.stopped,
                t.log.len(),
                t.simulations,
                secs(t.wall_seconds)
            );
            let _ = writeln!(
                s,
                "How the grain count follows: a fill fraction sets N = round(fill · 0.82 L H/⟨πR²⟩); \
                 tuning the box length of a closed box keeps the fill fraction, so N grows with L \
                 (an open box keeps N).\n"
            );
            if let Some(c) = &t.constraint {
                let _ = writeln!(s, "Added-mass budget ({}): {}.\n", c.handling, c.note);
            }
            for n in &t.notes {
                let _ = writeln!(s, "- tuner: {n}");
            }
            if !t.notes.is_empty() {
                let _ = writeln!(s);
            }
            let rows: Vec<Vec<String>> = t
                .log
                .iter()
                .map(|e| {
                    vec![
                        (e.index + 1).to_string(),
                        e.stage.clone(),
                        fmt_xs(t, &e.x),
                        e.grains.to_string(),
                        e.added_mass_ratio.map(pct).unwrap_or_else(|| "–".into()),
                        if e.feasible {
                            fmt(e.value, Some(e.stderr))
                        } else {
                            format!("{:.3} (infeasible, penalised, not simulated)", e.value)
                        },
                        match e.reused_from {
                            Some(i) => format!("0 (same grains as #{})", i + 1),
                            None => secs(e.wall_seconds),
                        },
                    ]
                })
                .collect();
            md_table(
                &mut s,
                &[
                    "#",
                    "stage",
                    "x",
                    "grains",
                    "added mass",
                    &format!("{} [{}]", t.objective, o.objective_unit),
                    "wall time",
                ],
                &rows,
            );
            for v in &t.variables {
                chart(&mut s, &format!("tuning_{v}"));
            }
            chart(&mut s, "tuning_history");
        }
    }

    let _ = writeln!(s, "## 4. Confirmatory simulations at the optimum\n");
    match &o.optimum {
        None => {
            let _ = writeln!(s, "No optimum to confirm: the design was not tuned.\n");
        }
        Some(p) => {
            if let Some(t) = &o.tuning {
                let _ = writeln!(s, "At {} ({}).\n", fmt_xs(t, &t.best_x), p.regime.verdict);
            }
            point_section(&mut s, p, o);
        }
    }

    let _ = writeln!(s, "## 5. Robustness\n");
    let _ = writeln!(
        s,
        "The {} at ±10 % of the mode's amplitude (frequency fixed) and ±10 % of its frequency \
         (amplitude fixed); each change is against the nominal run of the same seed.\n",
        o.robustness_of
    );
    let rows: Vec<Vec<String>> = o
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
    md_table(
        &mut s,
        &[
            "case",
            "f [Hz]",
            "A [mm]",
            "regime",
            "same regime",
            &format!("{} [{}]", o.objective, o.objective_unit),
            "change",
            "wall time",
        ],
        &rows,
    );
    let rob_runs: Vec<&RunRecord> = o.robustness.iter().flat_map(|c| c.runs.iter()).collect();
    md_table(
        &mut s,
        &run_header(o.modal_mass.is_some()),
        &run_rows(&rob_runs, o.modal_mass.is_some()),
    );
    chart(&mut s, "robustness");

    let _ = writeln!(s, "## 6. Error against run time (confirmatory runs)\n");
    let _ = writeln!(
        s,
        "Relative statistical error of b against the wall time of the averaged cycles, from each \
         run's own cycles (autocorrelation-corrected); the mean of several seeds against their \
         summed wall time. Halving the error costs four times the run time.\n"
    );
    chart(&mut s, "error_vs_time");

    if !skipped.is_empty() {
        let _ = writeln!(s, "## Charts left out\n");
        for k in skipped {
            let _ = writeln!(s, "- {k}");
        }
        let _ = writeln!(s);
    }

    let _ = writeln!(s, "## Objectives\n");
    let _ = writeln!(
        s,
        "- `power`: mean power dissipated in the grain contacts over the measured cycles [W].\n\
         - `b`: the paper's damping parameter ⟨W_diss⟩/(2⟨Σ m v²⟩) [1/s].\n\
         - `c_eq`: the equivalent viscous coefficient P/⟨v_box²⟩ [kg/s]: a dashpot of this \
           coefficient on the mode dissipates the same power.\n\
         - `zeta`: the added damping ratio c_eq/(2 M ω) of a mode of modal mass M.\n\
         The simulation is 2D (grains move in a plane, one layer deep): grain mass, power and c_eq \
         are those of that one layer.\n"
    );

    let _ = writeln!(s, "## Inputs as resolved\n");
    let _ = writeln!(
        s,
        "`design.resolved.toml` (repeat with `damper design design.resolved.toml`):\n\n```toml\n{}```\n",
        o.resolved_toml
    );
    if let Some(t) = &o.optimum_toml {
        let _ = writeln!(s, "The optimum, `optimum.toml`:\n\n```toml\n{t}```\n");
    }
    s
}

// ---------------------------------------------------------------------------------------------
// Charts
// ---------------------------------------------------------------------------------------------

fn log_space(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64))
        .collect()
}

/// The phase diagram: A/L against ω sqrt(L/g), log–log, grey scale of the predicted b for the
/// design's L and R, the boundary lines, the operating point, optimum and robustness points.
/// `None` without gravity (the map does not apply).
pub fn phase_diagram(o: &DesignOutcome, design: &Design) -> Option<Heatmap> {
    let g = design.gravity;
    if g <= 0.0 {
        return None;
    }
    let l = design.damper.box_length;
    let r = design.damper.radius;
    let cal = Calibration::embedded();
    let mut pts: Vec<(String, Marker, f64, f64)> = vec![];
    let coord = |f: f64, a: f64, l: f64| {
        let w = operating::omega(f);
        (w * (l / g).sqrt(), a / l)
    };
    let m = &design.mechanism;
    let (x0, y0) = coord(m.frequency, m.amplitude, l);
    let shapes = [
        Marker::TriangleDown,
        Marker::TriangleUp,
        Marker::TriangleLeft,
        Marker::TriangleRight,
    ];
    for (i, c) in o.robustness.iter().enumerate() {
        let run = &c.runs[0];
        let (x, y) = coord(run.frequency, run.amplitude, run.box_length);
        pts.push((
            format!(
                "{} {:+.0} %",
                if c.parameter == "amplitude" { "A" } else { "f" },
                100.0 * c.rel_change
            ),
            shapes[i % 4],
            x,
            y,
        ));
    }
    // Drawn in order: the operating point last, on top.
    if let Some(p) = &o.optimum {
        let (x, y) = coord(m.frequency, m.amplitude, p.box_length);
        if (x - x0).abs() > 1e-9 * x0 || (y - y0).abs() > 1e-9 * y0 {
            pts.push(("optimum".into(), Marker::Diamond, x, y));
        }
    }
    pts.push(("operating point".into(), Marker::Circle, x0, y0));
    let xmin = pts.iter().map(|p| p.2).fold(f64::INFINITY, f64::min);
    let xmax = pts.iter().map(|p| p.2).fold(0.0, f64::max);
    let ymin = pts.iter().map(|p| p.3).fold(f64::INFINITY, f64::min);
    let ymax = pts.iter().map(|p| p.3).fold(0.0, f64::max);
    let (xlo, xhi) = ((xmin / 3.0).min(0.3), (xmax * 3.0).max(30.0));
    let (ylo, yhi) = ((ymin / 3.0).min(1e-3), (ymax * 3.0).max(3.0));
    let (nx, ny) = (72, 56);
    let xc = log_space(xlo, xhi, nx);
    let yc = log_space(ylo, yhi, ny);
    let mut values = Vec::with_capacity(nx * ny);
    for &y in &yc {
        for &x in &xc {
            let omega = x * (g / l).sqrt();
            let p = OperatingPoint {
                frequency: omega / std::f64::consts::TAU,
                amplitude: y * l,
                box_length: l,
                radius: r,
                gravity: g,
            };
            values.push(classify(&p).predicted_b().map(|p| p.b));
        }
    }
    let mut h = Heatmap::new(
        format!("{}: operating point on the phase diagram", o.name),
        "ω √(L/g)",
        "A / L",
        edges_from_centers(&xc, Scale::Log10),
        edges_from_centers(&yc, Scale::Log10),
        values,
    );
    h.x_scale = Scale::Log10;
    h.y_scale = Scale::Log10;
    h.color_scale = Scale::Log10;
    h.color_label = format!(
        "predicted b [1/s] (L = {} cm, R = {} mm)",
        sig(100.0 * l, 3),
        sig(1e3 * r, 3)
    );
    let (fg, _) = cal.fluid_gas_factor();
    let k = cal.k_cr.value * (r / l).sqrt();
    let ends = [xlo * 0.5, xhi * 2.0];
    h.overlays.push(Curve::solid(
        format!("Γ = {}", sig(cal.glass_gamma.value, 2)),
        ends.iter()
            .map(|&x| (x, cal.glass_gamma.value / (x * x)))
            .collect(),
    ));
    h.overlays.push(Curve::dashed(
        "Aω = (Aω)_cr (onset of convection)",
        ends.iter().map(|&x| (x, k / x)).collect(),
    ));
    h.overlays.push(Curve::dashed(
        "Aω = (Aω)_G (fluid–gas)",
        ends.iter().map(|&x| (x, fg / x)).collect(),
    ));
    h.overlays.push(Curve::solid(
        "A = L (triple point)",
        ends.iter()
            .map(|&x| (x, cal.triple_amplitude.value))
            .collect(),
    ));
    h.points = pts
        .into_iter()
        .map(|(label, marker, x, y)| MarkedPoint {
            x,
            y,
            label,
            marker,
        })
        .collect();
    h.width = 1000;
    h.height = 760;
    Some(h)
}

fn tuning_chart(o: &DesignOutcome, t: &TuningOutcome, var: usize) -> XyChart {
    let name = &t.variables[var];
    let is_len = name == "box_length";
    let conv = |x: f64| if is_len { 100.0 * x } else { x };
    let label = if is_len {
        "box length L [cm]".to_string()
    } else {
        "fill fraction".to_string()
    };
    let mut c = XyChart::new(
        format!("{}: {} against {}", o.name, o.objective, name),
        label,
        format!("{} [{}]", o.objective, o.objective_unit),
    );
    let feasible: Vec<_> = t.log.iter().filter(|e| e.feasible).collect();
    c.series.push(
        Series::new(
            format!("evaluations (seed {}, one run each)", t.seed),
            feasible.iter().map(|e| (conv(e.x[var]), e.value)).collect(),
        )
        .with_errors(feasible.iter().map(|e| e.stderr).collect())
        .marker(Marker::Circle)
        .open(),
    );
    let xv = |p: &PointResult| -> f64 {
        if is_len {
            p.box_length
        } else {
            p.fill_fraction.unwrap_or(f64::NAN)
        }
    };
    let op = &o.operating;
    c.series.push(
        Series::new(
            format!("operating point ({} seeds)", op.runs.len()),
            vec![(conv(xv(op)), op.objective.mean)],
        )
        .with_errors(vec![op.objective.err.unwrap_or(0.0)])
        .marker(Marker::Square),
    );
    if let Some(p) = &o.optimum {
        c.series.push(
            Series::new(
                format!("optimum confirmed ({} seeds)", p.runs.len()),
                vec![(conv(xv(p)), p.objective.mean)],
            )
            .with_errors(vec![p.objective.err.unwrap_or(0.0)])
            .marker(Marker::Diamond),
        );
    }
    let (glo, ghi) = t.bounds_given[var];
    let (_, uhi) = t.bounds_used[var];
    c.ref_lines
        .push(RefLine::vertical(conv(glo), "lower bound"));
    if uhi < ghi {
        c.ref_lines
            .push(RefLine::vertical(conv(uhi), "added-mass limit"));
    } else {
        c.ref_lines
            .push(RefLine::vertical(conv(ghi), "upper bound"));
    }
    c
}

fn history_chart(o: &DesignOutcome, t: &TuningOutcome) -> XyChart {
    let mut c = XyChart::new(
        format!("{}: the optimizer's evaluations in order", o.name),
        "evaluation",
        format!("{} [{}]", o.objective, o.objective_unit),
    );
    for (stage, marker, name) in [
        ("scan", Marker::Circle, "coarse scan / initial simplex"),
        ("optimizer", Marker::Square, "optimizer"),
        ("final", Marker::Diamond, "final"),
    ] {
        let e: Vec<_> = t
            .log
            .iter()
            .filter(|e| e.stage == stage && e.feasible)
            .collect();
        if e.is_empty() {
            continue;
        }
        c.series.push(
            Series::new(
                name,
                e.iter().map(|e| ((e.index + 1) as f64, e.value)).collect(),
            )
            .with_errors(e.iter().map(|e| e.stderr).collect())
            .marker(marker),
        );
    }
    let inf: Vec<_> = t.log.iter().filter(|e| !e.feasible).collect();
    if !inf.is_empty() {
        c.series.push(
            Series::new(
                "infeasible (penalised, not simulated)",
                inf.iter()
                    .map(|e| ((e.index + 1) as f64, e.value))
                    .collect(),
            )
            .marker(Marker::TriangleDown)
            .open(),
        );
    }
    let mut best = f64::NEG_INFINITY;
    let steps: Vec<(f64, f64)> = t
        .log
        .iter()
        .filter(|e| e.feasible)
        .map(|e| {
            best = best.max(e.value);
            ((e.index + 1) as f64, best)
        })
        .collect();
    c.curves.push(Curve::dashed("best so far", steps));
    c.x_axis = Axis::linear().with_range(0.0, t.log.len() as f64 + 1.0);
    c
}

fn robustness_chart(o: &DesignOutcome) -> XyChart {
    let mut c = XyChart::new(
        format!("{}: robustness of the {}", o.name, o.robustness_of),
        "change of the mode's amplitude or frequency [%]",
        format!("{} [{}]", o.objective, o.objective_unit),
    );
    let nominal = o.recommended();
    let n = o.robustness.first().map(|c| c.runs.len()).unwrap_or(1);
    let base: Vec<(f64, Option<f64>)> = nominal
        .runs
        .iter()
        .take(n)
        .map(|r| r.objective(o.objective))
        .collect();
    let b0 = base.iter().map(|x| x.0).sum::<f64>() / base.len().max(1) as f64;
    let e0 = if base.iter().all(|x| x.1.is_some()) {
        base.iter()
            .map(|x| x.1.unwrap_or(0.0).powi(2))
            .sum::<f64>()
            .sqrt()
            / base.len().max(1) as f64
    } else {
        0.0
    };
    for (k, (param, marker)) in [
        ("amplitude", Marker::TriangleUp),
        ("frequency", Marker::Square),
    ]
    .into_iter()
    .enumerate()
    {
        let cases: Vec<_> = o
            .robustness
            .iter()
            .filter(|c| c.parameter == param)
            .collect();
        if cases.is_empty() {
            continue;
        }
        // A small sideways offset keeps the two series' error bars apart.
        let dx = if k == 0 { -0.4 } else { 0.4 };
        let mut pts = vec![];
        let mut errs = vec![];
        for cs in &cases {
            if cs.rel_change < 0.0 {
                pts.push((100.0 * cs.rel_change + dx, cs.objective.mean));
                errs.push(cs.objective.err.unwrap_or(0.0));
            }
        }
        pts.push((dx, b0));
        errs.push(e0);
        for cs in &cases {
            if cs.rel_change > 0.0 {
                pts.push((100.0 * cs.rel_change + dx, cs.objective.mean));
                errs.push(cs.objective.err.unwrap_or(0.0));
            }
        }
        let left: Vec<String> = cases
            .iter()
            .filter(|c| !c.same_regime)
            .map(|c| format!("{:+.0} % → {}", 100.0 * c.rel_change, c.regime.label))
            .collect();
        let name = format!(
            "{} ({} fixed){}",
            param,
            if param == "amplitude" { "f" } else { "A" },
            if left.is_empty() {
                ", regime kept".to_string()
            } else {
                format!(", leaves regime: {}", left.join(", "))
            }
        );
        c.series.push(
            Series::new(name, pts)
                .with_errors(errs)
                .marker(marker)
                .with_line(),
        );
    }
    c.x_axis = Axis::linear().with_range(-15.0, 15.0);
    c
}

fn error_chart(o: &DesignOutcome) -> XyChart {
    let mut c = XyChart::new(
        format!(
            "{}: error of b against run time (confirmatory runs)",
            o.name
        ),
        "wall time of the averaged cycles [s]",
        "relative standard error of b",
    );
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    let mut points: Vec<&PointResult> = vec![&o.operating];
    if let Some(p) = &o.optimum {
        points.push(p);
    }
    let mut ref_pt = None;
    for p in points {
        for r in &p.runs {
            let pts: Vec<(f64, f64)> = r
                .error_curve
                .iter()
                .map(|e| (e.run_seconds, e.rel_error))
                .collect();
            if ref_pt.is_none() {
                ref_pt = pts.last().copied();
            }
            c.series.push(Series::new(r.label.clone(), pts).with_line());
        }
        // The mean of the first k seeds against their summed run time of the averaged cycles.
        let mut mean_pts = vec![];
        for k in 2..=p.runs.len() {
            let runs = &p.runs[..k];
            let (v, e): (Vec<f64>, Vec<Option<f64>>) =
                runs.iter().map(|r| (r.b(), r.b_stderr())).unzip();
            if let Some(est) = Estimate::combine(&v, &e) {
                if let Some(err) = est.err {
                    let t: f64 = runs
                        .iter()
                        .filter_map(|r| r.error_curve.last().map(|x| x.run_seconds))
                        .sum();
                    mean_pts.push((t, err / est.mean.abs()));
                }
            }
        }
        if !mean_pts.is_empty() {
            c.series.push(
                Series::new(
                    format!("{}: mean of 2…{} seeds", p.label, p.runs.len()),
                    mean_pts,
                )
                .marker(Marker::Diamond),
            );
        }
    }
    if let Some((t, e)) = ref_pt {
        let ts = [t / 8.0, t * 8.0];
        c.curves.push(
            Curve::dashed(
                "∝ (run time)^−½",
                ts.iter().map(|&x| (x, e * (t / x).sqrt())).collect(),
            )
            .color(charts::Rgb(120, 120, 120)),
        );
    }
    c
}

/// Writes the report into `dir`: `report.md`, `result.json`, `design.resolved.toml`,
/// `optimum.toml` (when tuned), `job.log` (the lines in `log`) and the charts.
pub fn write(
    o: &DesignOutcome,
    design: &Design,
    dir: &Path,
    log: &[String],
) -> Result<ReportFiles, ReportError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ReportError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut files = vec![];
    let mut charts_out = vec![];
    let mut skipped = vec![];
    let mut save = |chart: &dyn Fn(&Path, &str) -> Result<charts::ChartFiles, ChartError>,
                    stem: &str,
                    caption: String|
     -> Result<(), ReportError> {
        let f = chart(dir, stem)?;
        charts_out.push(ReportChart {
            stem: stem.into(),
            caption,
            png: f.png,
            svg: f.svg,
        });
        Ok(())
    };
    match phase_diagram(o, design) {
        Some(h) => save(
            &|d, s| charts::save(&h, d, s),
            "phase_diagram",
            "The operating point (●), the optimum when the box length moved it, and the robustness \
             points on the phase diagram; grey: b predicted by the scaling laws for this box and \
             grain size; hatched: the solid regimes, where no law exists"
                .into(),
        )?,
        None => skipped.push(
            "phase diagram: g = 0, the gravity-based boundaries do not apply".to_string(),
        ),
    }
    match &o.tuning {
        Some(t) => {
            for (i, v) in t.variables.iter().enumerate() {
                let c = tuning_chart(o, t, i);
                save(
                    &|d, s| charts::save(&c, d, s),
                    &format!("tuning_{v}"),
                    format!(
                        "{} against {v}: every evaluation of the tuner (one seed each, error bars \
                         from the run's cycles) and the confirmatory runs",
                        o.objective
                    ),
                )?;
            }
            let c = history_chart(o, t);
            save(
                &|d, s| charts::save(&c, d, s),
                "tuning_history",
                "The tuner's evaluations in the order it made them, and the best value so far"
                    .into(),
            )?;
        }
        None => skipped
            .push("tuning charts: the design has no [tune] section, nothing was tuned".to_string()),
    }
    if !o.robustness.is_empty() {
        let c = robustness_chart(o);
        save(
            &|d, s| charts::save(&c, d, s),
            "robustness",
            format!(
                "The objective at ±10 % of the amplitude and of the frequency, with the {} at 0 \
                 (same seed); the legend says whether the regime changes",
                o.robustness_of
            ),
        )?;
    }
    let c = error_chart(o);
    save(
        &|d, s| charts::save(&c, d, s),
        "error_vs_time",
        "Relative error of b against the run time it cost: each confirmatory run, the mean over seeds, and the 1/√t law"
            .into(),
    )?;
    for c in &charts_out {
        files.push(c.png.clone());
        files.push(c.svg.clone());
    }
    let mut put = |name: &str, text: &str| -> Result<PathBuf, ReportError> {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(io(&p))?;
        files.push(p.clone());
        Ok(p)
    };
    put("design.resolved.toml", &o.resolved_toml)?;
    if let Some(t) = &o.optimum_toml {
        put("optimum.toml", t)?;
    }
    let json =
        serde_json::to_string_pretty(o).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    put("result.json", &json)?;
    put("job.log", &(log.join("\n") + "\n"))?;
    let md = markdown(o, design, &charts_out, &skipped);
    let markdown = put("report.md", &md)?;
    Ok(ReportFiles {
        dir: dir.to_path_buf(),
        markdown,
        files,
        charts: charts_out,
    })
}
