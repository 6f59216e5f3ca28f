//! The paper's figures as chart descriptions (plain data): fields, V, b against Aω and Γ, the
//! phase diagram and the regime map.

use std::collections::BTreeMap;

use super::{FIELD_FREQUENCY, FIELD_VELOCITIES, FLAGGED};
use crate::format::{plus_minus as pm, sig, sig_trimmed};
use crate::physics::operating::OperatingPoint;
use crate::physics::regime::{classify_with, Calibration, Regime};
use crate::report::charts::{
    edges_from_centers, palette, panel, Arrow, Axis, Curve, Heatmap, Marker, Panel, RefLine, Rgb,
    Scale, Series, VectorField, XyChart,
};
use crate::studies::paper::{
    published, Branch, Counts, FitPoints, PaperNumbers, PaperPoint, Quality, ONSET_FRACTION,
    OVERLAP_LIMIT,
};
use crate::studies::sweep::{PointRecord, Protocol, Status};

/// The paper's marker of a frequency (its Figs. 2–3), else a shape by order.
pub fn frequency_marker(f: f64, order: usize) -> Marker {
    let table = [
        (2.5, Marker::TriangleLeft),
        (5.0, Marker::Diamond),
        (10.0, Marker::Square),
        (20.0, Marker::Circle),
        (40.0, Marker::TriangleRight),
        (80.0, Marker::TriangleUp),
    ];
    table
        .iter()
        .find(|(g, _)| (g - f).abs() < 1e-6 * f.max(1.0))
        .map(|t| t.1)
        .unwrap_or(Marker::ALL[(order + 4) % Marker::ALL.len()])
}

fn freq_key(f: f64) -> u64 {
    (f * 1e6).round() as u64
}

/// Distinct frequencies of the points, ascending.
fn frequencies(points: &[PaperPoint]) -> Vec<f64> {
    let mut m = BTreeMap::new();
    for p in points {
        m.insert(freq_key(p.frequency), p.frequency);
    }
    m.into_values().collect()
}

fn flag_note(c: &Counts) -> String {
    let mut parts = vec![];
    if c.flagged > 0 {
        parts.push(format!("{} flagged (grey)", c.flagged));
    }
    if c.failed > 0 {
        parts.push(format!("{} failed (no b, not drawn)", c.failed));
    }
    if parts.is_empty() {
        String::new()
    } else {
        format!(" — {}", parts.join(", "))
    }
}

/// Series of `b` (or `V`) per frequency and protocol; flagged points in one grey series.
fn series_by_frequency(
    points: &[PaperPoint],
    value: impl Fn(&PaperPoint) -> Option<(f64, f64, Option<f64>)>,
    flagged_drawn: bool,
) -> Vec<Series> {
    let freqs = frequencies(points);
    let mut out = vec![];
    for (i, &f) in freqs.iter().enumerate() {
        for protocol in [Protocol::Fast, Protocol::Slow] {
            let sel: Vec<_> = points
                .iter()
                .filter(|p| freq_key(p.frequency) == freq_key(f) && p.protocol == protocol)
                .filter(|p| p.good() || !flagged_drawn && !matches!(p.quality, Quality::Failed(_)))
                .filter_map(&value)
                .collect();
            if sel.is_empty() {
                continue;
            }
            let pts = sel.iter().map(|(x, y, _)| (*x, *y)).collect();
            let errs = sel.iter().map(|(_, _, e)| e.unwrap_or(f64::NAN)).collect();
            let mut s = Series::new(
                format!("{} Hz, {}", sig_trimmed3(f), protocol.as_str()),
                pts,
            )
            .with_errors(errs)
            .marker(frequency_marker(f, i))
            .color(palette(i));
            if protocol == Protocol::Fast {
                s = s.open();
            }
            out.push(s);
        }
    }
    if flagged_drawn {
        let unsteady =
            |p: &PaperPoint| matches!(p.quality, Quality::Flagged { unsteady: true, .. });
        let overlap = |p: &PaperPoint| {
            matches!(
                p.quality,
                Quality::Flagged {
                    unsteady: false,
                    overlap: Some(_)
                }
            )
        };
        for (name, marker, pick) in [
            (
                format!("overlap > {OVERLAP_LIMIT} R, steady"),
                Marker::Circle,
                &overlap as &dyn Fn(&PaperPoint) -> bool,
            ),
            ("not steady".to_string(), Marker::Square, &unsteady),
        ] {
            let sel: Vec<_> = points
                .iter()
                .filter(|p| pick(p))
                .filter_map(&value)
                .collect();
            if !sel.is_empty() {
                out.push(
                    Series::new(
                        format!("{name} ({})", sel.len()),
                        sel.iter().map(|(x, y, _)| (*x, *y)).collect(),
                    )
                    .marker(marker)
                    .open()
                    .color(FLAGGED),
                );
            }
        }
    }
    out
}

fn geomspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1).max(1) as f64))
        .collect()
}

/// The paper figures' log–log chart, 1000 × 720 px.
fn log_log(title: impl Into<String>, x_label: &str, y_label: &str) -> XyChart {
    let mut c = XyChart::new(title, x_label, y_label);
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    c.height = 720;
    c.width = 1000;
    c
}

/// Fig. 3a: `b` against `Aω` [cm/s] with the fitted and the paper's laws.
pub fn b_vs_velocity(points: &[PaperPoint], numbers: &PaperNumbers) -> XyChart {
    let mut c = log_log(
        format!("b vs Aω{}", flag_note(&numbers.counts)),
        "Aω [cm/s]",
        "b [1/s]",
    );
    c.series = series_by_frequency(
        points,
        |p| Some((100.0 * p.velocity_amplitude, p.b?, p.b_stderr)),
        true,
    );
    let laws = &numbers.laws;
    let branch_range = |want: Branch| -> Option<(f64, f64, &PaperPoint)> {
        let sel: Vec<&PaperPoint> = points
            .iter()
            .zip(&laws.branch)
            .filter(|(_, b)| **b == want)
            .map(|(p, _)| p)
            .collect();
        let lo = sel
            .iter()
            .map(|p| p.velocity_amplitude)
            .fold(f64::INFINITY, f64::min);
        let hi = sel.iter().map(|p| p.velocity_amplitude).fold(0.0, f64::max);
        sel.first().map(|p| (lo, hi, *p))
    };
    // Each law on the Aω range of its branch's points: `C_l g/(Aω)` (fluid), `C_g Aω/L` (gas).
    type Law = fn(f64, f64, &PaperPoint) -> f64;
    let fluid: Law = |k, v, p| k * p.gravity / v;
    let gas: Law = |k, v, p| k * v / p.box_length;
    let fits = [
        (
            laws.c_l,
            Branch::Fluid,
            ("C_l g/(Aω)", "C_l"),
            published::C_L,
            fluid,
        ),
        (
            laws.c_g,
            Branch::Gas,
            ("C_g Aω/L", "C_g"),
            published::C_G,
            gas,
        ),
    ];
    for (fit, branch, names, paper, law) in fits {
        if let (Some(k), Some((lo, hi, p))) = (fit, branch_range(branch)) {
            push_law(
                &mut c,
                names,
                (k.value, k.stderr),
                paper,
                (lo, hi),
                |k, v| law(k, v, p),
            );
        }
    }
    c
}

/// Fig. 3b: `b` against `Γ` with the glass line.
pub fn b_vs_gamma(points: &[PaperPoint], numbers: &PaperNumbers, glass: f64) -> XyChart {
    let mut c = log_log(
        format!("b vs Γ{}", flag_note(&numbers.counts)),
        "Γ = Aω²/g",
        "b [1/s]",
    );
    c.series = series_by_frequency(points, |p| Some((p.gamma, p.b?, p.b_stderr)), true);
    c.ref_lines
        .push(RefLine::vertical(glass, format!("Γ = {glass}")));
    c
}

/// Fig. 2: `V` [cm/s] against `Aω` [cm/s], with the onset criterion and the onsets.
pub fn convective_speed(points: &[PaperPoint], numbers: &PaperNumbers) -> XyChart {
    let with_v: Vec<PaperPoint> = points
        .iter()
        .filter(|p| p.v_max.is_some_and(|v| v > 0.0))
        .cloned()
        .collect();
    let mut c = log_log("Maximum convective speed V vs Aω", "Aω [cm/s]", "V [cm/s]");
    // V needs no steady b: flagged points that ran are drawn normally here.
    c.series = series_by_frequency(
        &with_v
            .iter()
            .map(|p| PaperPoint {
                quality: if matches!(p.quality, Quality::Failed(_)) {
                    p.quality.clone()
                } else {
                    Quality::Good
                },
                ..p.clone()
            })
            .collect::<Vec<_>>(),
        |p| Some((100.0 * p.velocity_amplitude, 100.0 * p.v_max?, None)),
        false,
    );
    if !with_v.is_empty() {
        let lo = with_v
            .iter()
            .map(|p| p.velocity_amplitude)
            .fold(f64::INFINITY, f64::min);
        let hi = with_v
            .iter()
            .map(|p| p.velocity_amplitude)
            .fold(0.0, f64::max);
        c.curves.push(
            Curve::dashed(
                format!("V = {ONSET_FRACTION} Aω (onset criterion)"),
                vec![
                    (100.0 * lo, 100.0 * ONSET_FRACTION * lo),
                    (100.0 * hi, 100.0 * ONSET_FRACTION * hi),
                ],
            )
            .color(Rgb(120, 120, 120)),
        );
    }
    if let Some(o) = &numbers.onset {
        c.ref_lines.push(RefLine::vertical(
            100.0 * o.value,
            format!("ours (Aω)_cr = {} cm/s", sig(100.0 * o.value, 2)),
        ));
    }
    c.ref_lines
        .push(RefLine::vertical(100.0 * published::ONSET, "paper 60 cm/s"));
    c
}

fn short(s: &str, n: usize) -> String {
    let first = s.lines().next().unwrap_or("");
    if first.chars().count() <= n {
        first.to_string()
    } else {
        format!("{}…", first.chars().take(n).collect::<String>())
    }
}

/// What Fig. 1 shows for each target `Aω`: the record used, or why there is none.
pub fn field_sources(records: &[PointRecord]) -> Vec<(f64, Result<&PointRecord, String>)> {
    FIELD_VELOCITIES
        .iter()
        .map(|&v| {
            let near = |r: &&PointRecord| {
                (r.frequency - FIELD_FREQUENCY).abs() < 1e-6
                    && (r.velocity_amplitude / v - 1.0).abs() < 0.03
            };
            let cands: Vec<&PointRecord> = records.iter().filter(near).collect();
            let with = cands
                .iter()
                .filter(|r| r.status == Status::Ok && r.velocity_field.is_some())
                .min_by_key(|r| r.protocol != Protocol::Fast);
            let out = match (with, cands.first()) {
                (Some(r), _) => Ok(*r),
                (None, None) => Err("not in the results".to_string()),
                (None, Some(_)) => Err(cands
                    .iter()
                    .find(|r| r.status == Status::Failed)
                    .map(|r| r.error.clone().unwrap_or_else(|| "failed".into()))
                    .unwrap_or_else(|| "the field was not sampled (set velocity_field)".into())),
            };
            (v, out)
        })
        .collect()
}

/// Fig. 1: the five velocity fields (positions in cm, velocities in cm/s, box frame).
pub fn velocity_fields(records: &[PointRecord]) -> Panel {
    let mut fields = vec![];
    for (i, (v, src)) in field_sources(records).into_iter().enumerate() {
        let letter = (b'a' + i as u8) as char;
        let f = match src {
            Ok(r) => {
                let fr = r.velocity_field.as_ref().expect("chosen with a field");
                let (dx, dy) = (fr.length / fr.columns as f64, fr.height / fr.rows as f64);
                let mut arrows = vec![];
                for row in 0..fr.rows {
                    for col in 0..fr.columns {
                        let k = row * fr.columns + col;
                        if let (Some(vx), Some(vy)) = (fr.vx[k], fr.vy[k]) {
                            arrows.push(Arrow {
                                x: 100.0 * (col as f64 + 0.5) * dx,
                                y: 100.0 * (row as f64 + 0.5) * dy,
                                vx: 100.0 * vx,
                                vy: 100.0 * vy,
                            });
                        }
                    }
                }
                let mut f = VectorField::new(
                    format!(
                        "{letter}) Aω = {} cm/s{}",
                        sig(100.0 * v, 3),
                        if r.figures.steady == Some(false) {
                            " (unsteady)"
                        } else {
                            ""
                        }
                    ),
                    "x [cm]",
                    "y [cm]",
                    arrows,
                    "cm/s",
                );
                f.bounds = Some((0.0, 100.0 * fr.length, 0.0, 100.0 * fr.height));
                f.cell = Some(100.0 * dx.min(dy));
                f
            }
            Err(why) => VectorField::new(
                format!(
                    "{letter}) Aω = {} cm/s: not available, {}",
                    sig(100.0 * v, 3),
                    failure_cause(&why)
                ),
                "x [cm]",
                "y [cm]",
                vec![],
                "cm/s",
            ),
        };
        fields.push(f);
    }
    // Empty panels (failed points) get the others' frame, so their axes read in cm as well.
    let frame = fields.iter().find_map(|f| f.bounds.zip(f.cell));
    for f in fields.iter_mut().filter(|f| f.arrows.is_empty()) {
        if let Some((b, c)) = frame {
            f.bounds = Some(b);
            f.cell = Some(c);
        }
    }
    let mut p = panel(fields, 3);
    // Each panel its own arrow scale (stated under it): the slow bulk flows of the dense
    // panels are invisible on the scale of a fast gas.
    p.common_scale = false;
    p.title = format!(
        "Cycle-averaged velocity fields at f = {} Hz (box frame)",
        sig_trimmed3(FIELD_FREQUENCY)
    );
    p.width = 1500;
    p.height = 2 * 470 + 60;
    p
}

/// The geometry the dimensionless planes are drawn in: `(L, g, R)` of the first point.
fn geometry(points: &[PaperPoint]) -> Option<(f64, f64, f64)> {
    points.first().map(|p| (p.box_length, p.gravity, p.radius))
}

/// Interpolates `ln b` over `ln A` within one frequency's sorted good points.
fn interp_column(col: &[(f64, f64)], a: f64) -> Option<f64> {
    let la = a.ln();
    if col.len() == 1 {
        return ((col[0].0 - la).abs() < 0.05).then_some(col[0].1.exp());
    }
    for w in col.windows(2) {
        if w[0].0 <= la && la <= w[1].0 {
            let t = if w[1].0 > w[0].0 {
                (la - w[0].0) / (w[1].0 - w[0].0)
            } else {
                0.0
            };
            return Some(((1.0 - t) * w[0].1 + t * w[1].1).exp());
        }
    }
    None
}

/// The boundaries drawn on both maps over `x_lo ≤ ω √(L/g) ≤ x_hi`: the glass line and the
/// triple point of the prior, the onset of convection (ours, else the prior's), the paper's
/// and our fluid–gas split.
fn boundary_overlays(
    (x_lo, x_hi): (f64, f64),
    geo: (f64, f64, f64),
    numbers: &PaperNumbers,
    prior: &Calibration,
) -> Vec<Curve> {
    let onset = onset_for_maps(numbers, prior, geo);
    let fluid_gas_ours = numbers.laws.minimum().map(|m| m.0);
    let glass = prior.glass_gamma.value;
    let triple = prior.triple_amplitude.value;
    let (l, g, _) = geo;
    let xs = geomspace(x_lo, x_hi, 40);
    let line = |k: f64, pow: i32| xs.iter().map(|x| (*x, k / x.powi(pow))).collect::<Vec<_>>();
    let slg = (l * g).sqrt();
    let mut v = vec![
        Curve::solid(format!("Γ = {glass}"), line(glass, 2)).color(Rgb(213, 94, 0)),
        Curve::dashed(
            format!("Aω = (Aω)_cr = {} cm/s", sig(100.0 * onset, 2)),
            line(onset / slg, 1),
        )
        .color(Rgb(0, 90, 170)),
        Curve::solid(
            "Aω = 2.1 √(Lg) (paper)",
            line(published::MINIMUM_IN_SQRT_LG, 1),
        )
        .color(Rgb(0, 150, 110)),
    ];
    if let Some(m) = fluid_gas_ours {
        v.push(
            Curve::dashed(format!("Aω = {} √(Lg) (ours)", sig(m, 2)), line(m, 1))
                .color(Rgb(0, 150, 110)),
        );
    }
    v.push(
        Curve::dashed(
            format!("A = {triple} L (triple point)"),
            xs.iter().map(|x| (*x, triple)).collect(),
        )
        .color(Rgb(204, 121, 167)),
    );
    v
}

/// The onset used on the maps: ours, else the prior's.
fn onset_for_maps(numbers: &PaperNumbers, prior: &Calibration, geo: (f64, f64, f64)) -> f64 {
    numbers
        .onset
        .as_ref()
        .map(|o| o.value)
        .unwrap_or(prior.k_cr.value * (geo.2 * geo.1).sqrt())
}

/// Fig. 4a: `b` as grey scale over `ω sqrt(L/g)` (columns: the frequencies) and `A/L` (rows:
/// log-spaced), good points only, interpolated in `ln b` over `ln A` within each frequency (both
/// protocols pooled; steady points, overlap-flagged ones included, as in the fits); cells outside a frequency's measured amplitudes have no value.
pub fn phase_diagram(
    points: &[PaperPoint],
    numbers: &PaperNumbers,
    prior: &Calibration,
) -> Heatmap {
    let good: Vec<&PaperPoint> = points
        .iter()
        .filter(|p| FitPoints::Steady.admits(p) && p.b.is_some())
        .collect();
    // Short enough for the 1000 px width; the flagged and failed counts are those of Figs. 3.
    let title = format!(
        "b over (ω, A), steady points, white highest ({} flagged, {} failed)",
        numbers.counts.flagged, numbers.counts.failed
    );
    let (Some(geo), false) = (geometry(points), good.is_empty()) else {
        return empty_plane(title);
    };
    let mut cols: BTreeMap<u64, (f64, Vec<(f64, f64)>)> = BTreeMap::new();
    for p in &good {
        let e = cols
            .entry(freq_key(p.frequency))
            .or_insert((p.dimensionless_frequency(), vec![]));
        e.1.push((p.dimensionless_amplitude().ln(), p.b.unwrap().ln()));
    }
    for (_, c) in cols.values_mut() {
        c.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let xc: Vec<f64> = cols.values().map(|c| c.0).collect();
    let x_edges = edges_from_centers(&xc, Scale::Log10);
    let a_lo = good
        .iter()
        .map(|p| p.dimensionless_amplitude())
        .fold(f64::INFINITY, f64::min);
    let a_hi = good
        .iter()
        .map(|p| p.dimensionless_amplitude())
        .fold(0.0, f64::max);
    let (a_lo, a_hi) = if a_hi > a_lo * 1.01 {
        (a_lo, a_hi)
    } else {
        (a_lo / 2.0, a_lo * 2.0)
    };
    let rows = 40;
    let y_edges = geomspace(a_lo, a_hi, rows + 1);
    let mut values = vec![];
    for j in 0..rows {
        let a = (y_edges[j] * y_edges[j + 1]).sqrt();
        for (_, col) in cols.values() {
            values.push(interp_column(col, a));
        }
    }
    // The regimes of our calibration at the same cells, to name the regions.
    let (l, g, r) = geo;
    let cal = our_calibration(numbers, prior);
    let mut cells = vec![];
    for j in 0..rows {
        let y = (y_edges[j] * y_edges[j + 1]).sqrt();
        for &x in &xc {
            let f = x * (g / l).sqrt() / std::f64::consts::TAU;
            if let Ok(op) = OperatingPoint::new(f, y * l, l, r, g) {
                cells.push((x, y, classify_with(&op, &cal).regime));
            }
        }
    }
    let mut h = Heatmap::new(title, "ω √(L/g)", "A / L", x_edges.clone(), y_edges, values);
    h.x_scale = Scale::Log10;
    h.y_scale = Scale::Log10;
    h.color_scale = Scale::Log10;
    h.color_label = "b [1/s]".into();
    h.width = 1000;
    h.height = 800;
    let x_range = (x_edges[0], x_edges[x_edges.len() - 1]);
    h.overlays = boundary_overlays(x_range, geo, numbers, prior);
    h.labels = crate::report::regime::region_labels(&cells);
    h
}

/// Our calibration: the prior with the fitted constants in place (values only).
pub fn our_calibration(numbers: &PaperNumbers, prior: &Calibration) -> Calibration {
    let mut c = prior.clone();
    if let Some(f) = numbers.laws.c_l {
        c.c_l.value = f.value;
    }
    if let Some(f) = numbers.laws.c_g {
        c.c_g.value = f.value;
    }
    if let Some(o) = &numbers.onset {
        c.k_cr.value = o.k_cr;
    }
    c
}

/// The (ω, A) plane of Figs. 4 with no data (no geometry or no usable point).
fn empty_plane(title: impl Into<String>) -> Heatmap {
    Heatmap::new(
        title,
        "ω √(L/g)",
        "A / L",
        vec![0.1, 1.0],
        vec![0.1, 1.0],
        vec![None],
    )
}

/// Fig. 4b: the regime of each cell of a fine grid over the same plane, from our calibration
/// (`1` glassy solid, `2` non-glassy solid, `3` convective fluid, `4` gas).
pub fn regime_map(points: &[PaperPoint], numbers: &PaperNumbers, prior: &Calibration) -> Heatmap {
    let title = "Regimes (our calibration): 1 glassy solid · 2 solid · 3 convective fluid · 4 gas";
    let Some(geo) = geometry(points) else {
        return empty_plane(title);
    };
    let (l, g, r) = geo;
    let cal = our_calibration(numbers, prior);
    let xs: Vec<f64> = points.iter().map(|p| p.dimensionless_frequency()).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.dimensionless_amplitude()).collect();
    let (x_lo, x_hi) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min) / 2.0,
        xs.iter().copied().fold(0.0, f64::max) * 2.0,
    );
    let (y_lo, y_hi) = (
        ys.iter().copied().fold(f64::INFINITY, f64::min) / 2.0,
        ys.iter().copied().fold(0.0, f64::max) * 2.0,
    );
    let (nx, ny) = (80, 80);
    let x_edges = geomspace(x_lo, x_hi, nx + 1);
    let y_edges = geomspace(y_lo, y_hi, ny + 1);
    let mut values = vec![];
    let mut cells = vec![];
    for j in 0..ny {
        let y = (y_edges[j] * y_edges[j + 1]).sqrt();
        for i in 0..nx {
            let x = (x_edges[i] * x_edges[i + 1]).sqrt();
            let f = x * (g / l).sqrt() / std::f64::consts::TAU;
            let regime = OperatingPoint::new(f, y * l, l, r, g)
                .ok()
                .map(|op| classify_with(&op, &cal).regime);
            if let Some(rg) = regime {
                cells.push((x, y, rg));
            }
            values.push(regime.map(|rg| match rg {
                Regime::SolidGlassy => 1.0,
                Regime::Solid => 2.0,
                Regime::ConvectiveFluid => 3.0,
                Regime::Gas | Regime::NoGravity | Regime::CollectAndCollide => 4.0,
            }));
        }
    }
    let mut h = Heatmap::new(title, "ω √(L/g)", "A / L", x_edges, y_edges, values);
    h.x_scale = Scale::Log10;
    h.y_scale = Scale::Log10;
    h.color_label = "regime".into();
    h.value_range = Some((0.5, 4.5));
    h.width = 1000;
    h.height = 800;
    h.overlays = boundary_overlays((x_lo, x_hi), geo, numbers, prior);
    h.labels = crate::report::regime::region_labels(&cells);
    h
}

/// A few words on why a run failed, short enough for a panel title.
fn failure_cause(why: &str) -> String {
    if why.contains("compress") {
        "overlap".into()
    } else if why.contains("left the box") {
        "left box".into()
    } else if why.contains("not in the results") {
        "not in the results".into()
    } else {
        short(why, 16)
    }
}

/// Adds a fitted law `b = law(C, Aω)` (solid) and the paper's (dashed) over `range` of `Aω` [m/s].
fn push_law(
    c: &mut XyChart,
    (formula, symbol): (&str, &str),
    (value, stderr): (f64, Option<f64>),
    paper: f64,
    (lo, hi): (f64, f64),
    law: impl Fn(f64, f64) -> f64,
) {
    let xs = geomspace(lo / 1.3, hi * 1.3, 20);
    let curve = |k: f64| {
        xs.iter()
            .map(|&v| (100.0 * v, law(k, v)))
            .collect::<Vec<_>>()
    };
    c.curves.push(
        Curve::solid(
            format!("fit {formula}, {symbol} = {}", pm(value, stderr)),
            curve(value),
        )
        .color(Rgb(0, 0, 0)),
    );
    c.curves.push(
        Curve::dashed(format!("paper {symbol} = {paper}"), curve(paper)).color(Rgb(120, 120, 120)),
    );
}

/// A frequency in a sentence: three significant digits, trailing zeros dropped (`2.5`, `20`).
pub(super) fn sig_trimmed3(f: f64) -> String {
    sig_trimmed(f, 3)
}
