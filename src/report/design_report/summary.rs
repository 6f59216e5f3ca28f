//! The summary of the design report, as rows shared by the terminal table and the Markdown, and
//! the small formatters of the report's numbers.

use comfy_table::{presets::UTF8_FULL, Table};

use crate::design::outcome::{
    DesignOutcome, Estimate, PointResult, RegimeSummary, RunRecord, TuningOutcome,
};
use crate::format::{measured as fmt, percent as pct, seconds as secs, sig};
use crate::physics::objective::Objective;

/// Beside every headline ζ of a 2D design: the model is two-dimensional (README "The model").
pub(super) const TWO_D_CAVEAT: &str = "2D model: one grain layer deep";
/// Beside every headline ζ of a 3D design (README "3D boxes").
pub(super) const THREE_D_NOTE: &str = "3D model: the whole box L × W × H";

/// What the headline numbers of `o` are of: one grain layer (2D) or the whole box (3D).
pub(super) fn caveat(o: &DesignOutcome) -> &'static str {
    if o.dimension() == 3 {
        THREE_D_NOTE
    } else {
        TWO_D_CAVEAT
    }
}

pub(super) fn fmt_est(e: &Estimate) -> String {
    fmt(e.mean, e.err)
}

/// What sets an ensemble's stated error, and the seeds' spread over the runs' own errors.
pub(super) fn fmt_origin(e: &Estimate) -> String {
    let ratio = e
        .ratio
        .map(|r| format!(" (spread/run error {})", sig(r, 2)))
        .unwrap_or_default();
    match e.dominated_by {
        Some("seeds") => format!("error set by the seeds' spread{ratio}"),
        Some(_) if e.n > 1 => format!("error set by the runs' own errors{ratio}"),
        Some(_) => "error from the run's own cycles".into(),
        None => "no error (one seed, one cycle)".into(),
    }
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
            predicted_b(&op.regime),
            match Source::of(&op.regime) {
                Source::PocketSurrogate(_) => {
                    "pocket surrogate (an interpolating fit, ± half its 68 % interval), instant"
                }
                Source::OutsideDomains => "the calibrated domains' ranges, instant",
                Source::ScalingLaw(_) | Source::NoLaw => "scaling laws, instant",
            }
            .into(),
        ],
    ];
    if let Some((w, e)) = op.regime.predicted_power_per_mass {
        let mass = op.grains as f64 * op.grain_mass;
        rows.push([
            "power predicted (inelastic block)".into(),
            format!("{} W", fmt(w * mass, Some(e * mass))),
            "collect and collide at g = 0, P = Φ(G/A) m A²ω³, instant".into(),
        ]);
    }
    rows.extend([
        [
            "b at the operating point".into(),
            format!("{} 1/s", fmt_est(&op.b)),
            format!(
                "{k} seeds, {}; {}",
                secs(op.wall_seconds),
                fmt_origin(&op.b)
            ),
        ],
        [
            "dissipated power".into(),
            format!("{} W", fmt_est(&op.power)),
            format!("same runs; {}", fmt_origin(&op.power)),
        ],
        [
            "c_eq = P/⟨v_box²⟩".into(),
            format!("{} kg/s", fmt_est(&op.c_eq)),
            format!("same runs; {}", fmt_origin(&op.c_eq)),
        ],
    ]);
    if let Some(z) = &op.zeta {
        rows.push([
            "ζ = c_eq/(2Mω)".into(),
            fmt_est(z),
            format!(
                "same runs, M = {} kg; {}; {}",
                o.modal_mass.map_or("–".into(), |m| sig(m, 4)),
                fmt_origin(z),
                caveat(o)
            ),
        ]);
    }
    rows.push([
        "grains, grain mass".into(),
        grains(op),
        op.fill_fraction
            .map(|f| format!("fill fraction {f:.3}"))
            .unwrap_or_else(|| "open box".into()),
    ]);
    if let (Some(t), Some(p)) = (&o.tuning, &o.optimum) {
        rows.extend(tuned_rows(o, t, p));
    } else {
        rows.push([
            format!("{} (reported objective)", o.objective.symbol()),
            format!("{}{}", fmt_est(&op.objective), unit(o)),
            "not tuned (no [tune])".into(),
        ]);
    }
    rows.extend(robustness_row(o));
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

/// The rows of a tuned design: the tuning, the objective at the optimum, its coupled peak and
/// rerun check when there are, the operating point for comparison, the grains at the optimum.
fn tuned_rows(o: &DesignOutcome, t: &TuningOutcome, p: &PointResult) -> Vec<[String; 3]> {
    let op = &o.operating;
    let mut rows = Vec::with_capacity(8);
    rows.push([
        format!("tuned {}", t.variables.join(" + ")),
        format!(
            "best {}; within the noise of the best: {}",
            fmt_xs(t, &t.best_x),
            fmt_interval(t)
        ),
        format!(
            "{} evaluations of {} seeds ({} simulated), {}; {}",
            t.log.len(),
            t.seeds,
            t.simulations,
            secs(t.wall_seconds),
            refinements(t)
        ),
    ]);
    rows.push([
        format!("{} at the optimum", o.objective.symbol()),
        format!("{}{}", fmt_est(&p.objective), unit(o)),
        format!(
            "{} fresh seeds, {}; {}{}",
            p.runs.len(),
            secs(p.wall_seconds),
            fmt_origin(&p.objective),
            if o.objective == Objective::Zeta {
                format!("; {}", caveat(o))
            } else {
                String::new()
            }
        ),
    ]);
    if let Some(c) = &o.coupled {
        let mm = |e: &Estimate| fmt(1e3 * e.mean, e.err.map(|x| 1e3 * x));
        rows.push([
            "peak at the optimum under the force".into(),
            format!(
                "predicted {} mm, confirmed {} mm (without damper {} mm): {}",
                mm(&c.predicted.amplitude),
                mm(&c.confirmed.amplitude),
                sig(1e3 * c.confirmed.amplitude_without, 4),
                if c.agree { "agree" } else { "DISAGREE" }
            ),
            format!(
                "describing function ({} seeds), coupled sweeps ({} fresh seeds); {}",
                c.predicted.seeds.len(),
                c.confirmed.seeds.len(),
                c.difference_in_errors
                    .map_or("not judged".into(), |z| format!("{z:+.2} combined errors"))
            ),
        ]);
        rows.push([
            "peak reduction at the optimum".into(),
            format!(
                "predicted {}, confirmed {}",
                fmt_est(&c.predicted.reduction),
                fmt_est(&c.confirmed.reduction)
            ),
            "bare analytic peak over the peak with the damper".into(),
        ]);
    }
    if let Some(c) = &o.rerun {
        rows.push([
            "rerun check at the optimum".into(),
            format!(
                "fresh seeds {} against the tuning's {}: {} combined errors apart",
                fmt_est(&c.fresh),
                fmt_est(&c.tuning),
                c.difference_in_errors
                    .map_or("–".into(), |z| format!("{z:+.2}"))
            ),
            format!(
                "the fresh seeds' spread s/√N is {} of the stated error",
                c.spread_over_stated.map_or("–".into(), |r| sig(r, 2))
            ),
        ]);
    }
    rows.push([
        format!("{} at the operating point", o.objective.symbol()),
        format!("{}{}", fmt_est(&op.objective), unit(o)),
        "for comparison".into(),
    ]);
    rows.push([
        "grains at the optimum".into(),
        grains(p),
        p.fill_fraction
            .map(|f| format!("fill fraction {f:.3}, L = {} m", sig(p.box_length, 4)))
            .unwrap_or_else(|| format!("L = {} m", sig(p.box_length, 4))),
    ]);
    rows
}

/// The robustness row: the largest change of the objective over the `±10 %` cases, if any.
fn robustness_row(o: &DesignOutcome) -> Option<[String; 3]> {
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
    worst.map(|w| {
        [
            "robustness (±10 % A, ±10 % f)".into(),
            format!(
                "{}; largest change of {} {} at {} {:+.0} %",
                if kept {
                    "stays in its regime".to_string()
                } else {
                    "LEAVES its regime".to_string()
                },
                o.objective.symbol(),
                fmt(
                    100.0 * w.objective_change,
                    w.objective_change_err.map(|e| 100.0 * e)
                ) + " %",
                w.parameter,
                100.0 * w.rel_change
            ),
            format!(
                "{} ensembles of {} seeds, {} of runs",
                o.robustness.len(),
                o.robustness.first().map_or(0, |c| c.runs.len()),
                secs(t)
            ),
        ]
    })
}

/// The grains of a point: count, grain mass and their share of the modal mass.
fn grains(p: &PointResult) -> String {
    format!(
        "{}, {} kg{}",
        p.grains,
        sig(p.grain_mass, 3),
        p.added_mass_ratio
            .map(|r| format!(" ({} of M)", pct(r)))
            .unwrap_or_default()
    )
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
/// The interval of each variable within the noise of the best.
pub(super) fn fmt_interval(t: &TuningOutcome) -> String {
    t.variables
        .iter()
        .zip(&t.interval)
        .map(|(n, (lo, hi))| {
            if n == "box_length" {
                format!("L in [{}, {}] cm", sig(100.0 * lo, 4), sig(100.0 * hi, 4))
            } else {
                format!("fill in [{lo:.3}, {hi:.3}]")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The evaluations after the scan and how far above the noise the least justified one was.
pub(super) fn refinements(t: &TuningOutcome) -> String {
    let r: Vec<f64> = t
        .log
        .iter()
        .filter(|e| e.stage == "optimizer")
        .filter_map(|e| e.above_noise)
        .collect();
    if t.variables.len() > 1 {
        return "Nelder–Mead after the initial simplex".into();
    }
    match r.iter().copied().reduce(f64::min) {
        None => "no refinement: nothing beside the best differed beyond the noise".into(),
        Some(m) => format!(
            "{} refinements, each on a difference at least {}× the noise",
            r.len(),
            sig(m, 2)
        ),
    }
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

/// What the map predicts for `b` at a point: the value with its error and where it comes from,
/// or why there is none (issue 12: predicted beside simulated, so a reader sees how far the map
/// holds for the case at hand).
pub(super) fn predicted_b(r: &RegimeSummary) -> String {
    match Source::of(r) {
        Source::PocketSurrogate(b) => {
            format!("{} 1/s (pocket surrogate)", fmt(b, r.predicted_b_stderr))
        }
        Source::ScalingLaw(b) => format!("{} 1/s (scaling law)", fmt(b, r.predicted_b_stderr)),
        Source::OutsideDomains => {
            "none: outside the calibrated domains (see the regime section)".into()
        }
        Source::NoLaw => "no law in this regime".into(),
    }
}

/// Where the map's `b` [1/s] for a point comes from, or why it has none.
enum Source {
    PocketSurrogate(f64),
    ScalingLaw(f64),
    /// No value: the point is outside every calibrated domain (`no_prediction` says why).
    OutsideDomains,
    /// No value: no law covers the regime.
    NoLaw,
}

impl Source {
    fn of(r: &RegimeSummary) -> Source {
        match r.predicted_b {
            Some(b) if r.predicted_b_law == Some("pocket_surrogate") => Source::PocketSurrogate(b),
            Some(b) => Source::ScalingLaw(b),
            None if r.no_prediction.is_some() => Source::OutsideDomains,
            None => Source::NoLaw,
        }
    }
}

/// One row a run, each beside the map's prediction for its point.
pub(super) fn run_rows(runs: &[(&RunRecord, &RegimeSummary)], zeta: bool) -> Vec<Vec<String>> {
    runs.iter()
        .map(|(r, regime)| {
            let mut row = vec![
                r.label.clone(),
                r.grains.to_string(),
                fmt(r.b(), r.b_stderr()),
                predicted_b(regime),
                fmt(r.power, r.power_stderr),
                fmt(r.c_eq, r.c_eq_stderr),
            ];
            if zeta {
                row.push(fmt(r.zeta.unwrap_or(f64::NAN), r.zeta_stderr));
            }
            row.extend([
                format!("{:.1e}", r.energy_balance_rel_error()),
                sig(r.max_overlap_ratio(), 2),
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
    let mut h = vec![
        "run",
        "grains",
        "b [1/s]",
        "b predicted by the map",
        "P [W]",
        "c_eq [kg/s]",
    ];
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
