//! The summary of the design report, as rows shared by the terminal table and the Markdown, and
//! the small formatters of the report's numbers.

use comfy_table::{presets::UTF8_FULL, Table};

use crate::design::outcome::{DesignOutcome, Estimate, RunRecord, TuningOutcome};
use crate::format::{measured as fmt, percent as pct, seconds as secs, sig};

pub(super) fn fmt_est(e: &Estimate) -> String {
    fmt(e.mean, e.err)
}

pub(super) fn unit(o: &DesignOutcome) -> String {
    if o.objective_unit == "-" {
        String::new()
    } else {
        format!(" {}", o.objective_unit)
    }
}

pub(super) fn fmt_bounds(b: &[(f64, f64)]) -> String {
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
pub(super) fn fmt_xs(t: &TuningOutcome, x: &[f64]) -> String {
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

pub(super) fn run_rows(runs: &[&RunRecord], zeta: bool) -> Vec<Vec<String>> {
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

pub(super) fn run_header(zeta: bool) -> Vec<&'static str> {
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
