//! The pocket study's report (reports/pockets): the README with the fit, the held-out coverage,
//! the worst misses, the issue's five points and the cost, and its charts (predicted against
//! simulated, the domain in the groups). Plain inputs, computed by `damper pockets`.

use std::fmt::Write as _;
use std::path::Path;

use crate::format::sig;
use crate::physics::pocket::{PocketDomain, PocketGroups, FEATURES, KRIGING_FEATURES};
use crate::report::charts::{
    save, Axis, ChartError, Curve, LegendPlace, Marker, Rgb, Series, XyChart,
};
use crate::studies::pockets::{ConditionCounts, HeldOut, PocketFit, PocketPoint};

/// Where a marker for the box `(lr, hl)` goes on the box-groups chart beside the markers
/// `placed` (drawn L/R first): boxes at the same H/L within 4 in L/R are spread along L/R by
/// 1.2 each, alternating right and left, so that none hides another.
fn spread(placed: &[(f64, f64, f64, bool, f64)], lr: f64, hl: f64) -> f64 {
    let twins = placed
        .iter()
        .filter(|p| (p.1 - hl).abs() < 1e-6 && (p.0 - lr).abs() < 4.0)
        .count();
    lr + 1.2 * twins as f64 * if twins % 2 == 1 { 1.0 } else { -1.0 }
}

/// One condition (a sweep) of the study, as the README lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition {
    /// The sweep's name.
    pub name: String,
    /// Material and softening, in words ("steel, softening 300").
    pub material: String,
    /// Its groups that do not change with the operating point: `L/R`, `H/L`, fill.
    pub box_groups: Option<(f64, f64, f64)>,
    /// Points used and dropped.
    pub counts: ConditionCounts,
}

/// One point of the held-out check (the issue's pocket), as the map now places it.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    /// `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// Simulated `b` and its error [1/s] (`None`: failed).
    pub simulated: Option<(f64, f64)>,
    /// Whether the simulated point was steady (and within the overlap limit).
    pub good: bool,
    /// The groups.
    pub groups: Option<PocketGroups>,
    /// Gravity [m/s²].
    pub gravity: f64,
    /// Predicted `b` and its 68 % interval [1/s], or why none.
    pub predicted: Result<(f64, f64, f64), String>,
}

/// What the report shows.
#[derive(Debug, Clone)]
pub struct PocketReport {
    /// The sweep files read.
    pub inputs: Vec<String>,
    /// The conditions of the fit.
    pub conditions: Vec<Condition>,
    /// The points fitted.
    pub points: Vec<PocketPoint>,
    /// The fit on all of them.
    pub fit: PocketFit,
    /// The domain of the fit.
    pub domain: PocketDomain,
    /// Leave-one-box-out predictions (a box's softening twins leave with it): the held-out
    /// test the tables, the chart and the recorded coverage use.
    pub held: Vec<HeldOut>,
    /// Leave-one-condition-out predictions (a softening twin stays in the fit): the laxer test.
    pub held_by_condition: Vec<HeldOut>,
    /// The issue's pocket (held out, not fitted).
    pub check: Vec<CheckRow>,
    /// Name of the check's sweep.
    pub check_name: String,
    /// Points run (study and check), their summed wall time [s] and particle-steps.
    pub cost: (usize, f64, f64),
    /// The `[pocket]` table written.
    pub calibration_table: String,
    /// Where the table was written (for the README).
    pub calibration_path: String,
}

fn beta_err(ln_beta: f64, sigma: f64) -> f64 {
    ln_beta.exp() * sigma.sinh()
}

/// Writes the charts and README.md into `dir`.
pub fn write(r: &PocketReport, dir: &Path) -> Result<(), ChartError> {
    predicted_chart(r, dir)?;
    domain_charts(r, dir)?;
    let text = readme(r);
    std::fs::write(dir.join("README.md"), text).map_err(|source| ChartError::Io {
        path: dir.join("README.md"),
        source,
    })
}

fn predicted_chart(r: &PocketReport, dir: &Path) -> Result<(), ChartError> {
    let mut c = XyChart::new(
        "Pocket surrogate: held-out β (each box predicted by the fit of the other boxes)",
        "β = b sqrt(L/g), simulated",
        "β predicted (68 % interval)",
    );
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    let pick = |steel: bool, covered: bool| -> (Vec<(f64, f64)>, Vec<f64>) {
        r.held
            .iter()
            .filter(|h| (h.point.groups.restitution > 0.7) == steel && h.covered() == covered)
            .map(|h| {
                (
                    (h.point.ln_beta.exp(), h.predicted.exp()),
                    beta_err(h.predicted, h.sigma),
                )
            })
            .unzip()
    };
    for (steel, name, color, marker) in [
        (true, "steel", Rgb(0, 90, 170), Marker::Circle),
        (false, "lead", Rgb(213, 94, 0), Marker::Square),
    ] {
        let (p, e) = pick(steel, true);
        c.series.push(
            Series::new(format!("{name}, held out, inside its interval"), p)
                .with_errors(e)
                .color(color)
                .marker(marker),
        );
        let (p, e) = pick(steel, false);
        c.series.push(
            Series::new(format!("{name}, held out, missed"), p)
                .with_errors(e)
                .color(color)
                .marker(marker)
                .open(),
        );
    }
    let (p, e): (Vec<(f64, f64)>, Vec<f64>) = r
        .check
        .iter()
        .filter_map(|row| {
            let (b, _) = row.simulated?;
            let g = row.groups?;
            let (bp, lo, hi) = row.predicted.as_ref().ok()?;
            // sqrt(L/g) = Aω/(u g), with u = Aω/sqrt(g L).
            let s = row.velocity_amplitude / (g.u * row.gravity);
            Some(((b * s, bp * s), 0.5 * (hi - lo) * s))
        })
        .unzip();
    c.series.push(
        Series::new(format!("{} (issue 12, never fitted)", r.check_name), p)
            .with_errors(e)
            .color(Rgb(0, 0, 0))
            .marker(Marker::Diamond),
    );
    let all: Vec<f64> = r
        .held
        .iter()
        .flat_map(|h| [h.point.ln_beta.exp(), h.predicted.exp()])
        .collect();
    let lo = all.iter().copied().fold(f64::INFINITY, f64::min) * 0.7;
    let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max) * 1.4;
    if lo.is_finite() && hi.is_finite() {
        c.curves.push(Curve::solid(
            "predicted = simulated",
            vec![(lo, lo), (hi, hi)],
        ));
        // Both bands in one style (grey, dashed), named once.
        let s = r.fit.residual_sigma.exp();
        let band = Rgb(110, 110, 110);
        c.curves.push(
            Curve::dashed(
                format!(
                    "× e^±s (the trend's scatter, s = {})",
                    sig(r.fit.residual_sigma, 2)
                ),
                vec![(lo, lo * s), (hi, hi * s)],
            )
            .color(band),
        );
        c.curves
            .push(Curve::dashed("", vec![(lo, lo / s), (hi, hi / s)]).color(band));
    }
    save(&c, dir, "predicted-vs-simulated")?;
    Ok(())
}

fn rectangle([x0, x1]: [f64; 2], [y0, y1]: [f64; 2]) -> Vec<(f64, f64)> {
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

fn domain_charts(r: &PocketReport, dir: &Path) -> Result<(), ChartError> {
    let d = &r.domain;
    let mut c = XyChart::new(
        "Pocket surrogate's domain in (u, Γ): fitted points, the issue's pocket",
        "u = Aω / sqrt(g L)",
        "Γ = A ω² / g",
    );
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    for (steel, name, color, marker) in [
        (true, "steel (fitted)", Rgb(0, 90, 170), Marker::Circle),
        (false, "lead (fitted)", Rgb(213, 94, 0), Marker::Square),
    ] {
        c.series.push(
            Series::new(
                name,
                r.points
                    .iter()
                    .filter(|p| (p.groups.restitution > 0.7) == steel)
                    .map(|p| (p.groups.u, p.groups.gamma))
                    .collect(),
            )
            .color(color)
            .marker(marker),
        );
    }
    c.series.push(
        Series::new(
            format!("{} (issue 12)", r.check_name),
            r.check
                .iter()
                .filter_map(|row| row.groups.map(|g| (g.u, g.gamma)))
                .collect(),
        )
        .color(Rgb(0, 0, 0))
        .marker(Marker::Diamond),
    );
    // The domain: the (u, Γ) box cut by the band of ω sqrt(L/g) = Γ/u.
    let [k0, k1] = d.box_frequency;
    let clip = |k: f64| {
        let u0 = d.u[0].max(d.gamma[0] / k);
        let u1 = d.u[1].min(d.gamma[1] / k);
        vec![(u0, k * u0), (u1, k * u1)]
    };
    let mut outline = vec![];
    let lo = clip(k0);
    let hi = clip(k1);
    outline.extend([hi[0], hi[1]]);
    if hi[1].0 < d.u[1] {
        outline.push((d.u[1], d.gamma[1]));
    }
    outline.extend([lo[1], lo[0]]);
    if lo[0].0 > d.u[0] {
        outline.push((d.u[0], d.gamma[0]));
    }
    outline.push(hi[0]);
    c.curves.push(Curve::dashed(
        format!(
            "domain: sampled u, Γ and ω sqrt(L/g) = Γ/u ({})",
            range(d.box_frequency)
        ),
        outline,
    ));
    save(&c, dir, "domain-u-gamma")?;

    let mut c = XyChart::new(
        "Domain in the box groups: one marker per box, any softening",
        "L/R",
        "H/L",
    );
    let round = |f: f64| (f * 10.0).round() / 10.0;
    // Conditions at the same (L/R, H/L) are spread along L/R ([`spread`]), for legibility.
    let mut placed: Vec<(f64, f64, f64, bool, f64)> = vec![];
    for k in &r.conditions {
        let Some((lr, hl, fill)) = k.box_groups else {
            continue;
        };
        // The same box at another softening shares its marker.
        let steel = k.material.starts_with("steel");
        if placed.iter().any(|p| {
            (p.1 - hl).abs() < 1e-6 && (p.4 - lr).abs() < 1e-6 && p.2 == round(fill) && p.3 == steel
        }) {
            continue;
        }
        let x = spread(&placed, lr, hl);
        placed.push((x, hl, round(fill), steel, lr));
    }
    let mut fills: Vec<f64> = placed.iter().map(|p| p.2).collect();
    fills.sort_by(f64::total_cmp);
    fills.dedup();
    for (i, f) in fills.iter().enumerate() {
        for (steel, name) in [(true, "steel"), (false, "lead")] {
            let s = Series::new(
                format!("{name}, fill {f}"),
                placed
                    .iter()
                    .filter(|p| (p.2 - f).abs() < 1e-9 && p.3 == steel)
                    .map(|p| (p.0, p.1))
                    .collect(),
            )
            .marker(Marker::ALL[(i + 1) % Marker::ALL.len()])
            .color(crate::report::charts::palette(i + 1));
            c.series.push(if steel { s } else { s.open() });
        }
    }
    if let Some(g) = r.check.iter().find_map(|row| row.groups) {
        // Spread like a twin when a sampled box sits at the same place (it would hide it).
        let hl = g.height_over_length;
        c.series.push(
            Series::new(
                format!("{} (issue 12, fill {})", r.check_name, sig(g.fill, 2)),
                vec![(spread(&placed, g.length_over_radius, hl), hl)],
            )
            .color(Rgb(0, 0, 0))
            .marker(Marker::Diamond)
            .open(),
        );
    }
    c.curves.push(Curve::dashed(
        "domain",
        rectangle(d.length_over_radius, d.height_over_length),
    ));
    c.x_axis = Axis::linear().with_range(0.0, d.length_over_radius[1] * 1.15);
    // Room above the boxes for the legend, which would cover the domain's corner below.
    c.y_axis = Axis::linear().with_range(0.0, d.height_over_length[1] * 1.75);
    c.legend = LegendPlace::UpperLeft;
    save(&c, dir, "domain-box")?;
    Ok(())
}

fn range(v: [f64; 2]) -> String {
    format!("{}–{}", sig(v[0], 3), sig(v[1], 3))
}

/// The README text.
pub fn readme(r: &PocketReport) -> String {
    let mut s = String::new();
    let n_held = r.held.len();
    let covered = r.held.iter().filter(|h| h.covered()).count();
    let condition_covered = r.held_by_condition.iter().filter(|h| h.covered()).count();
    let used: usize = r.conditions.iter().map(|c| c.counts.used).sum();
    let total: usize = r.conditions.iter().map(|c| c.counts.total).sum();
    let unsteady: usize = r.conditions.iter().map(|c| c.counts.unsteady).sum();
    let overlapping: usize = r.conditions.iter().map(|c| c.counts.overlapping).sum();
    let failed: usize = r.conditions.iter().map(|c| c.counts.failed).sum();
    let _ = writeln!(
        s,
        "# Pocket study: b of closed 2D pockets, fitted and tested on held-out points\n\n\
         Written by `damper pockets` (regenerate: `bash reports/pockets/regenerate.sh`). Issue 12: \
         the paper's laws, calibrated on an open deep bed, miss a closed half-full pocket by \
         1.5–30×. This study simulates closed 2D pockets (shaken horizontally, under gravity), fits \
         an interpolating surrogate of their `b` over dimensionless groups, tests it on conditions \
         it has not seen, and writes it to `{}` (the `[pocket]` table `damper regime` and `damper \
         design` use inside its domain).\n",
        r.calibration_path
    );
    let _ = writeln!(
        s,
        "## Groups\n\n\
         `u = Aω/sqrt(g L)`, `Γ = A ω²/g`, fill fraction `N π R²/(0.82 L H)`, `H/L`, `L/R`, the \
         grain–wall restitution `e` at the impact speed `Aω` (the material's: softening keeps it), \
         the contact stiffness `ω t_c` and `μ`. \
         `b` is reported as `β = b sqrt(L/g)`: `b` is a rate [1/s], `sqrt(L/g)` is the box's own \
         time, so `β` compares boxes of any size (the paper's laws read `β = C_l/u` and \
         `β = C_g u`).\n\n\
         The surrogate: a trend `c · x`, `x = ({})`: quadratic in `ln u` (b of a pocket is not \
         monotonic in Aω), log-linear in the rest; plus the kriging of its residuals over the \
         log-groups (below), which carries a box's shared offset from the trend to points near \
         it. It is an interpolating surrogate, not a law. `μ` is not a feature: with the two \
         materials sampled it moves with `e`; its range bounds the domain.\n\n\
         The stiffness group `ω t_c`: `t_c = 3.2181 (m/ρ)^(2/5) (Aω)^(−1/5)`, \
         `ρ = (2/3) (Y*/k) sqrt(R)`, is the elastic Hertz duration of a grain–wall impact at `Aω` \
         with the softened modulus (README \"Restitution, contact time\", \"Softening\"; `k` the \
         design's softening, `m` the grain's mass). Softening keeps `e` at every speed, so `e` \
         cannot see it; it lengthens `t_c` by `k^(2/5)`. In this log-linear fit `ln(ξ_max/R)` \
         (the largest compression at `Aω`) would be the same feature up to `ln Γ`, `ln u` and \
         `ln(L/R)`, so it would give the same `b`; `ω t_c` is the one whose range bounds the \
         domain, because it moves 1.9× across the sampled speeds (`ξ_max`: 13×) and so mostly \
         measures the stiffness: an unsoftened steel pocket (`ω t_c` 2.5–10× below the \
         sampled) is declared outside.\n",
        FEATURES.join(", ")
    );
    let _ = writeln!(
        s,
        "## The study\n\n\
         {} conditions (one sweep each: `designs/sweeps/pocket-*.toml`, base designs \
         `designs/pockets/`), R = 2 mm ± 10 %, at 25 and 50 Hz, Aω = 0.05–1.2 m/s, fast cooling, \
         40 + 30 cycles. {total} points ran; **{used} are used** (steady, overlap ≤ 0.1 R); \
         dropped: {unsteady} not steady, {overlapping} with overlap > 0.1 R, {failed} failed \
         (a point may be both unsteady and overlapping).\n\n\
         | condition | material | L/R | H/L | fill | points | used | unsteady | overlap > 0.1 R |\n\
         |---|---|---|---|---|---|---|---|---|",
        r.conditions.len()
    );
    for c in &r.conditions {
        let (lr, hl, fill) = c
            .box_groups
            .map(|(a, b, f)| (sig(a, 3), sig(b, 2), sig(f, 2)))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "| {} | {} | {lr} | {hl} | {fill} | {} | {} | {} | {} |",
            c.name,
            c.material,
            c.counts.total,
            c.counts.used,
            c.counts.unsteady,
            c.counts.overlapping
        );
    }
    let (n, wall, steps) = r.cost;
    let _ = writeln!(
        s,
        "\n**Cost**: {n} points (study and check), {} s of wall time summed over points \
         ({} min; two sweeps ran at once on 2 cores shared with other jobs: wall time, not CPU \
         time), {} particle-steps (grains × steps).\n",
        sig(wall, 3),
        sig(wall / 60.0, 3),
        sig(steps, 3)
    );
    let _ = writeln!(
        s,
        "## The fit\n\n\
         Least squares of `ln β` on `x` over the {} used points (unweighted: their own errors, \
         1–5 %, are far below the scatter across conditions). Residual scatter across conditions \
         **s = {}** in `ln β` (a factor {} on `b`).\n\n\
         | feature | coefficient | ± |\n|---|---|---|",
        r.fit.n,
        sig(r.fit.residual_sigma, 3),
        sig(r.fit.residual_sigma.exp(), 3)
    );
    for (i, f) in FEATURES.iter().enumerate() {
        let _ = writeln!(
            s,
            "| {f} | {} | {} |",
            sig(r.fit.coefficients[i], 4),
            sig(r.fit.covariance[i][i].sqrt(), 2)
        );
    }
    if let Some(k) = &r.fit.kriging {
        let lengths: Vec<String> = KRIGING_FEATURES
            .iter()
            .zip(&k.lengths)
            .map(|(&i, l)| format!("{} {}", FEATURES[i], sig(*l, 2)))
            .collect();
        let share = k.signal_variance / (k.signal_variance + k.noise_variance);
        let _ = writeln!(
            s,
            "\n**Kriging of the residuals** (Gaussian-process regression, squared-exponential \
             kernel with one length per input, chosen by the log marginal likelihood; \
             `src/physics/pocket.rs`): lengths in the inputs' own units {}. A length far above \
             the input's sampled range (100 × its spread is the longest tried) means the \
             residuals do not depend on it. Of the residual variance {:.0} % is correlated \
             (`τ² = {}`) and {:.0} % independent (`σ_n² = {}`). The prediction is \
             `ln β = c · x + k*ᵀ K_y⁻¹ r`, its variance `xᵀCx + τ² − k*ᵀ K_y⁻¹ k* + σ_n²`: near \
             sampled boxes it follows them, far from all of them it is the trend's \
             `≈ xᵀCx + s²`.",
            lengths.join(", "),
            100.0 * share,
            sig(k.signal_variance, 3),
            100.0 * (1.0 - share),
            sig(k.noise_variance, 3)
        );
    }
    let d = &r.domain;
    let _ = writeln!(
        s,
        "\n**Domain** (the sampled ranges; outside them the map gives no pocket prediction): \
         u {}, Γ {}, ω sqrt(L/g) {}, fill {}, H/L {}, L/R {}, e {}, ω t_c {}, μ {}. The groups are \
         checked one by one: inside the box of ranges, a combination far from every sampled \
         condition is an extrapolation (the box-groups chart shows which were run).\n\n\
         ![domain in u and Γ](domain-u-gamma.png)\n\n![domain in the box groups](domain-box.png)\n\n\
         *Boxes at the same H/L and within 4 of each other in L/R (the issue pocket among them) \
         are spread along L/R by 1.2 each, so that none hides another.*\n",
        range(d.u),
        range(d.gamma),
        range(d.box_frequency),
        range(d.fill),
        range(d.height_over_length),
        range(d.length_over_radius),
        range(d.restitution),
        range(d.omega_contact_time),
        range(d.friction)
    );
    let _ = writeln!(
        s,
        "## Held-out test\n\n\
         Rule: leave one box out. Each box (one `L/R`, `H/L`, fill and grains, with all its \
         softenings: a softening twin is the same pocket, and kriging would read the held-out \
         box off it) is predicted by the trend and kriging refitted, kernel included, on the \
         other boxes' points; a point is inside its 68 % interval when \
         `|ln β_sim − ln β_pred| ≤ σ`, `σ² = xᵀCx + v(z) + (b_stderr/b)²` (the parameter \
         uncertainty, the kriging variance and the point's own error).\n\n\
         **Coverage: {covered} of {n_held} = {:.0} %** (the issue asks 55–80 %). Laxer, leaving \
         out one condition at a time (its softening twins stay in the fit): **{} of {} = {:.0} \
         %**.\n\n\
         ![predicted against simulated](predicted-vs-simulated.png)\n\n\
         | condition | held-out points | inside | coverage |\n|---|---|---|---|",
        100.0 * covered as f64 / n_held.max(1) as f64,
        condition_covered,
        r.held_by_condition.len(),
        100.0 * condition_covered as f64 / r.held_by_condition.len().max(1) as f64
    );
    for c in &r.conditions {
        let h: Vec<&HeldOut> = r
            .held
            .iter()
            .filter(|h| h.point.condition == c.name)
            .collect();
        let k = h.iter().filter(|h| h.covered()).count();
        let _ = writeln!(
            s,
            "| {} | {} | {k} | {} |",
            c.name,
            h.len(),
            if h.is_empty() {
                "–".into()
            } else {
                format!("{:.0} %", 100.0 * k as f64 / h.len() as f64)
            }
        );
    }
    let _ = writeln!(
        s,
        "\nThe worst misses (largest |z| = |ln β_sim − ln β_pred|/σ):\n\n\
         | condition | f [Hz] | Aω [m/s] | u | Γ | β simulated | β predicted | z | why (the \
         condition's mean z: a shared bias of the whole box) |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for h in crate::studies::pockets::worst(&r.held, 6) {
        let same: Vec<f64> = r
            .held
            .iter()
            .filter(|o| o.point.condition == h.point.condition)
            .map(|o| o.z())
            .collect();
        let mean = same.iter().sum::<f64>() / same.len() as f64;
        let why = if h.point.groups.gamma < 1.0 {
            format!("below the glass line (Γ < 1): b depends on the bed's history; condition mean z {mean:+.2}")
        } else {
            format!("condition mean z {mean:+.2}")
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:+.2} | {why} |",
            h.point.condition,
            h.point.frequency,
            h.point.velocity_amplitude,
            sig(h.point.groups.u, 3),
            sig(h.point.groups.gamma, 3),
            sig(h.point.ln_beta.exp(), 3),
            sig(h.predicted.exp(), 3),
            h.z()
        );
    }
    let _ = writeln!(
        s,
        "\n## The issue's pocket (held out, never fitted)\n\n\
         `{}`: the closed steel pocket of issue 12 (10 × 8 cm, R = 2 mm, fill 0.5, 30 Hz, \
         softening 10, 20 + 20 cycles), placed by the map with this calibration:\n\n\
         | Aω [m/s] | b simulated [1/s] | steady | b predicted [1/s] (68 %) | inside? |\n\
         |---|---|---|---|---|",
        r.check_name
    );
    for row in &r.check {
        let sim = row.simulated.map_or("failed".into(), |(b, e)| {
            format!("{} ± {}", sig(b, 3), sig(e, 2))
        });
        let (pred, inside) = match (&row.predicted, row.simulated) {
            (Ok((b, lo, hi)), Some((bs, _))) => (
                format!("{} ({}–{})", sig(*b, 3), sig(*lo, 3), sig(*hi, 3)),
                if (*lo..=*hi).contains(&bs) {
                    "yes"
                } else {
                    "no"
                }
                .to_string(),
            ),
            (Ok((b, lo, hi)), None) => (
                format!("{} ({}–{})", sig(*b, 3), sig(*lo, 3), sig(*hi, 3)),
                "–".into(),
            ),
            (Err(why), _) => (format!("none: {why}"), "declared outside".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {sim} | {} | {pred} | {inside} |",
            row.velocity_amplitude,
            if row.good { "yes" } else { "no (flagged)" }
        );
    }
    let _ = writeln!(
        s,
        "\nThe issue's pocket runs at softening 10; the study's steel pockets at 300, 30 and 10, \
         its lead pockets at 100, 30 and 10 (the softening enters through `ω t_c`).\n\n\
         ## Not covered\n\n\
         3D pockets, vertical shaking and g = 0 pockets are outside this study (the map says so \
         for each). Two materials only: `e` and `μ` are not separated.\n\n\
         ## Inputs\n\n{}\n\n\
         ## The calibration table\n\n```toml\n{}```",
        r.inputs
            .iter()
            .map(|i| format!("`{i}`"))
            .collect::<Vec<_>>()
            .join(", "),
        r.calibration_table
    );
    s
}
