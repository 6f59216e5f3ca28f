//! The charts of the design report: the phase diagram with the operating point, the tuner's
//! evaluations and history, robustness, and error against run time.

use super::super::charts::{
    edges_from_centers, Axis, Curve, Heatmap, MarkedPoint, Marker, RefLine, Rgb, Scale, Series,
    XyChart,
};
use crate::config::design::Design;
use crate::design::outcome::{DesignOutcome, Estimate, PointResult, TuningOutcome};
use crate::format::sig;
use crate::physics::operating::{self, OperatingPoint};
use crate::physics::regime::{classify, Calibration};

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
    let mut regimes = Vec::with_capacity(nx * ny);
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
            let c = classify(&p);
            values.push(c.predicted_b().map(|p| p.b));
            regimes.push((x, y, c.regime));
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
    h.labels = crate::report::regime::region_labels(&regimes);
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

/// One confirmed point `(x, y)` with its error bar (none without an error).
fn one_point(label: String, at: (f64, f64), err: Option<f64>, marker: Marker) -> Series {
    Series::new(label, vec![at])
        .with_errors(vec![err.unwrap_or(0.0)])
        .marker(marker)
}

pub(super) fn tuning_chart(o: &DesignOutcome, t: &TuningOutcome, var: usize) -> XyChart {
    let name = &t.variables[var];
    let is_len = name == "box_length";
    let conv = |x: f64| if is_len { 100.0 * x } else { x };
    let label = if is_len {
        "box length L [cm]".to_string()
    } else {
        "fill fraction".to_string()
    };
    let mut c = XyChart::new(
        format!("{}: {} against {}", o.name, t.objective, name),
        label,
        format!("{} [{}]", t.objective, t.objective.unit()),
    );
    let feasible: Vec<_> = t
        .log
        .iter()
        .filter(|e| e.feasible && e.failed.is_none())
        .collect();
    c.series.push(
        Series::new(
            format!("evaluations ({} seeds each)", t.seeds),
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
    if let (Some(cp), Some(p)) = (&o.coupled, &o.optimum) {
        // The coupled objective: the tuning's values are predictions; the optimum's confirmed
        // peak reduction (coupled sweeps) beside them. The points' ζ is another objective.
        let q = &cp.confirmed.reduction;
        c.series.push(one_point(
            format!("optimum confirmed, coupled sweeps ({} seeds)", q.n),
            (conv(xv(p)), q.mean),
            q.err,
            Marker::Diamond,
        ));
    } else if !t.objective.is_coupled() {
        c.series.push(one_point(
            format!("operating point ({} seeds)", op.runs.len()),
            (conv(xv(op)), op.objective.mean),
            op.objective.err,
            Marker::Square,
        ));
    }
    if let Some(p) = o.optimum.as_ref().filter(|_| !t.objective.is_coupled()) {
        c.series.push(one_point(
            format!("optimum confirmed ({} seeds)", p.runs.len()),
            (conv(xv(p)), p.objective.mean),
            p.objective.err,
            Marker::Diamond,
        ));
    }
    // The interval within the noise of the best: solid, unlabelled (the caption says so; it
    // often ends at a bound, whose label would collide).
    if let Some(&(lo, hi)) = t.interval.get(var) {
        for x in [lo, hi] {
            let mut l = RefLine::vertical(conv(x), "");
            l.dashed = false;
            c.ref_lines.push(l);
        }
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

pub(super) fn history_chart(o: &DesignOutcome, t: &TuningOutcome) -> XyChart {
    let mut c = XyChart::new(
        format!("{}: the optimizer's evaluations in order", o.name),
        "evaluation",
        format!("{} [{}]", t.objective, t.objective.unit()),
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

pub(super) fn robustness_chart(o: &DesignOutcome) -> XyChart {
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
    // The nominal point over the same seeds, with the ensemble's stated error (the larger of
    // the seeds' spread and the runs' own errors).
    let (v, e): (Vec<f64>, Vec<Option<f64>>) = base.into_iter().unzip();
    let (b0, e0) =
        Estimate::combine(&v, &e).map_or((f64::NAN, 0.0), |est| (est.mean, est.err.unwrap_or(0.0)));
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

pub(super) fn error_chart(o: &DesignOutcome) -> XyChart {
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
            .color(Rgb(120, 120, 120)),
        );
    }
    c
}
