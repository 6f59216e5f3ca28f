//! The report of `damper convergence`: the statistical and discretisation curves as tables, the
//! text report with its recommendation, the log–log chart, and the table of the softening check.

use std::path::Path;

use comfy_table::{presets::UTF8_FULL, Table};

use crate::format::percent_adaptive as pct;
use crate::report::charts::{self, Axis, ChartFiles, Marker, RefLine, Series, XyChart};
use crate::studies::convergence::{Convergence, Verdict};
use crate::studies::softening::SofteningPoint;

/// The statistical curve as a table.
pub fn stat_table(c: &Convergence) -> Table {
    let s = &c.statistical;
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec![
        "cycles averaged",
        "b [1/s]",
        "± [1/s]",
        "relative error",
        "run time of the cycles [s]",
        "below tolerance",
    ]);
    for p in &s.points {
        t.add_row(vec![
            p.cycles.to_string(),
            format!("{:.4}", p.b),
            format!("{:.4}", p.b_stderr),
            pct(p.rel_error),
            format!("{:.3}", p.run_seconds),
            yes_no(p.rel_error < c.tolerance),
        ]);
    }
    t
}

/// The discretisation curve as a table.
pub fn disc_table(c: &Convergence) -> Table {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec![
        "steps per contact",
        "dt [s]",
        "b [1/s]",
        "± [1/s]",
        "|b − b_ref| / b_ref",
        "noise of the difference",
        "error bound",
        "energy balance error",
        "wall time [s]",
        "note",
    ]);
    for p in &c.discretisation.points {
        let note = if p.reference {
            "reference".to_string()
        } else if p.within_noise {
            "within the noise".to_string()
        } else {
            "resolved".to_string()
        };
        t.add_row(vec![
            format!("{}", p.steps_per_contact),
            format!("{:.3e}", p.dt),
            format!("{:.4}", p.b),
            p.b_stderr
                .map_or_else(|| "n/a".into(), |e| format!("{e:.4}")),
            if p.reference {
                "0 (reference)".into()
            } else {
                pct(p.rel_diff)
            },
            if p.reference {
                String::new()
            } else {
                pct(p.rel_noise)
            },
            if p.reference {
                String::new()
            } else {
                pct(p.error_bound)
            },
            format!("{:.2e}", p.energy_balance_rel_error),
            format!("{:.3}", p.wall_seconds),
            note,
        ]);
    }
    t
}

/// The whole text report: both tables, notes, the recommendation.
pub fn text_report(c: &Convergence) -> String {
    let s = &c.statistical;
    let d = &c.discretisation;
    let mut out = String::new();
    out += &format!(
        "Convergence of b for design \"{}\" ({} grains), tolerance {}\n\n",
        c.design,
        c.grains,
        pct(c.tolerance)
    );
    out += &format!(
        "(a) Statistical error against averaged cycles: one run of {} + {} cycles at {:.1} steps per contact, {:.2} s wall ({:.3} s per cycle)\n",
        s.cycles_skip, s.cycles_measured, s.steps_per_contact, s.wall_seconds, s.seconds_per_cycle
    );
    out += &format!("{}\n", stat_table(c));
    for r in &s.unsteady_reasons {
        out += &format!(
            "warning: the long run is not steady ({r}); discard more cycles (--cycles-skip)\n"
        );
    }
    if let Some(k) = s.slope {
        let shape = if (-0.8..=-0.2).contains(&k) {
            "close to 1/sqrt(n)"
        } else if k > -0.2 {
            "flatter than 1/sqrt(n): the error estimate is still noisy or the run is not yet steady"
        } else {
            "steeper than 1/sqrt(n): short windows underestimate the correlations"
        };
        out += &format!("log–log slope of the error against cycles: {k:.2} ({shape})\n");
    }
    out += &format!(
        "\n(b) Discretisation error against steps per contact: runs of {} + {} cycles, same seed, the finest as the reference\n",
        d.cycles_skip, d.cycles_avg
    );
    out += &format!("{}\n", disc_table(c));
    let noisy: Vec<String> = d
        .points
        .iter()
        .filter(|p| p.within_noise)
        .map(|p| format!("{}", p.steps_per_contact))
        .collect();
    out += "Trajectories at different dt decorrelate (the dynamics is chaotic), so each difference also holds statistical noise \
            (column \"noise of the difference\" = combined error of both runs); \
            the error bound max(difference, 2 × noise) is what the recommendation uses. The energy balance error has no such noise.\n";
    if !noisy.is_empty() {
        out += &format!(
            "Within the noise (difference ≤ 2 × noise, not resolved): {} steps per contact.\n",
            noisy.join(", ")
        );
    }
    out += "\nRecommendation: ";
    match &c.recommendation {
        Verdict::Found(r) => {
            out += &format!(
                "cycles_avg = {}, steps_per_contact = {} (statistical error {}, discretisation error {}); \
                 predicted run time {:.2} s for {} + {} cycles.\n",
                r.cycles_avg,
                r.steps_per_contact,
                pct(r.stat_error),
                pct(r.disc_error),
                r.predicted_seconds,
                s.cycles_skip,
                r.cycles_avg
            );
        }
        Verdict::NoneTested { reason } => {
            out += &format!(
                "none of the tested settings reaches {}: {reason}.\n",
                pct(c.tolerance)
            );
        }
    }
    out
}

/// Writes `convergence.png` and `convergence.svg` into `dir`.
pub fn write_chart(c: &Convergence, dir: &Path) -> Result<ChartFiles, charts::ChartError> {
    let mut chart = XyChart::new(
        format!(
            "Error of b against run time — {} ({} grains)",
            c.design, c.grains
        ),
        "run time [s]",
        "relative error of b",
    );
    chart.x_axis = Axis::log();
    chart.y_axis = Axis::log();
    let stat: Vec<(f64, f64)> = c
        .statistical
        .points
        .iter()
        .map(|p| (p.run_seconds, p.rel_error))
        .collect();
    chart.series.push(
        Series::new(
            format!("statistical (averaged cycles {}…{})", first_n(c), last_n(c)),
            stat,
        )
        .marker(Marker::Circle)
        .with_line(),
    );
    // The discretisation's runs other than the reference.
    let compared = || c.discretisation.points.iter().filter(|p| !p.reference);
    let disc: Vec<(f64, f64)> = compared().map(|p| (p.wall_seconds, p.rel_diff)).collect();
    let spcs: Vec<String> = compared()
        .map(|p| format!("{}", p.steps_per_contact))
        .collect();
    let reference = c
        .discretisation
        .points
        .iter()
        .find(|p| p.reference)
        .map(|p| p.steps_per_contact)
        .unwrap_or(f64::NAN);
    chart.series.push(
        Series::new(
            format!(
                "discretisation |Δb|/b_ref ({} steps/contact; ref {reference})",
                spcs.join(", ")
            ),
            disc,
        )
        .marker(Marker::Square)
        .with_line(),
    );
    let noise: Vec<(f64, f64)> = compared().map(|p| (p.wall_seconds, p.rel_noise)).collect();
    chart.series.push(
        Series::new("statistical noise of each difference", noise)
            .marker(Marker::Square)
            .open()
            .color(charts::palette(1)),
    );
    chart.ref_lines.push(RefLine::horizontal(
        c.tolerance,
        format!("tolerance {}", pct(c.tolerance)),
    ));
    charts::save(&chart, dir, "convergence")
}

fn first_n(c: &Convergence) -> usize {
    c.statistical.points.first().map_or(0, |p| p.cycles)
}

fn last_n(c: &Convergence) -> usize {
    c.statistical.points.last().map_or(0, |p| p.cycles)
}

fn yes_no(b: bool) -> String {
    if b { "yes" } else { "no" }.into()
}

/// The softening check as a table: one row per factor.
pub fn softening_table(points: &[SofteningPoint]) -> Table {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec![
        "softening",
        "Y* [Pa]",
        "dt [s]",
        "steps",
        "b [1/s]",
        "± [1/s]",
        "change of b",
        "noise of the change",
        "max overlap / R",
        "balance",
        "wall time [s]",
    ]);
    let f = |x: Option<f64>, p: &dyn Fn(f64) -> String| x.map_or_else(|| "–".to_string(), p);
    for p in points {
        t.add_row(vec![
            format!("{}", p.factor),
            format!("{:.3e}", p.y_star),
            f(p.dt, &|x| format!("{x:.3e}")),
            p.steps.map_or_else(|| "–".into(), |n| n.to_string()),
            match &p.error {
                Some(e) => format!("refused/stopped: {e}"),
                None => f(p.b, &|x| format!("{x:.4}")),
            },
            f(p.b_stderr, &|x| format!("{x:.4}")),
            f(p.rel_change, &|x| format!("{:+.1} %", 100.0 * x)),
            f(p.rel_noise, &|x| format!("{:.1} %", 100.0 * x)),
            f(p.max_overlap_ratio, &|x| format!("{x:.3}")),
            f(p.energy_balance_rel_error, &|x| format!("{x:.1e}")),
            format!("{:.2}", p.wall_seconds),
        ]);
    }
    t
}
