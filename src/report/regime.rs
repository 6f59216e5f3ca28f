//! The regime of an operating point (`damper regime`) as a terminal table and as JSON.

use comfy_table::{presets::UTF8_FULL, ContentArrangement, Table};
use serde_json::{json, Value};

use crate::format::sig;
use crate::physics::regime::{Boundary, Calibration, Classification, Law, Regime};
use crate::report::charts::PlotLabel;

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "n/a (g = 0)".into(), |v| sig(v, digits))
}

/// The classification as a table.
pub fn table(c: &Classification) -> Table {
    let p = &c.point;
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_content_arrangement(ContentArrangement::Dynamic);
    t.set_header(vec!["quantity", "value", "unit", "note"]);
    let mut row = |q: &str, v: String, u: &str, n: String| {
        t.add_row(vec![q.to_string(), v, u.to_string(), n]);
    };
    row("frequency f", sig(p.frequency, 4), "Hz", String::new());
    row("amplitude A", sig(p.amplitude, 4), "m", String::new());
    row("box length L", sig(p.box_length, 4), "m", String::new());
    row("grain radius R", sig(p.radius, 4), "m", String::new());
    row("gravity g", sig(p.gravity, 4), "m/s²", String::new());
    row("Γ = Aω²/g", opt(p.gamma(), 3), "", String::new());
    row(
        "velocity amplitude Aω",
        sig(p.velocity_amplitude(), 3),
        "m/s",
        String::new(),
    );
    row(
        "sqrt(R g)",
        sig(p.sqrt_rg(), 3),
        "m/s",
        "grain velocity scale".into(),
    );
    row(
        "sqrt(L g)",
        sig(p.sqrt_lg(), 3),
        "m/s",
        "box velocity scale".into(),
    );
    row(
        "A/L",
        sig(p.dimensionless_amplitude(), 3),
        "",
        "dimensionless amplitude".into(),
    );
    row(
        "ω sqrt(L/g)",
        opt(p.dimensionless_frequency(), 3),
        "",
        "dimensionless frequency".into(),
    );
    row(
        "regime",
        c.regime.label().into(),
        "",
        c.regime.description().into(),
    );
    for m in &c.margins {
        let mut note = m.sentence();
        if m.borders_regime {
            note.push_str("; borders this regime");
        }
        if c.nearest.is_some_and(|n| n.boundary == m.boundary) {
            note.push_str(" (nearest)");
        }
        row(
            &format!("{} {}", m.boundary.label(), boundary_symbol(m.boundary)),
            format!(
                "{} ± {:.0} %",
                sig(m.boundary_value, 3),
                100.0 * m.boundary_rel_uncertainty
            ),
            m.boundary.unit(),
            note,
        );
    }
    match &c.prediction {
        Ok(b) => {
            let mut note = match b.law {
                Law::PocketSurrogate => b.law.formula().to_string(),
                _ => format!("{} ({} regime)", b.law.formula(), b.law.as_str()),
            };
            for n in &b.notes {
                note.push_str("; ");
                note.push_str(n);
            }
            row(
                "predicted b",
                match b.interval {
                    Some((lo, hi)) => format!("{} ({}–{})", sig(b.b, 3), sig(lo, 2), sig(hi, 2)),
                    None => format!("{} ± {}", sig(b.b, 3), sig(b.stderr, 2)),
                },
                "1/s",
                note,
            );
        }
        Err(why) => row("predicted b", "none".into(), "", why.reason.clone()),
    }
    if let Some(e) = &c.block {
        row(
            "predicted power / grain mass",
            format!(
                "{} ± {}",
                sig(e.power_per_mass, 3),
                sig(e.power_per_mass * e.rel_uncertainty, 2)
            ),
            "W/kg",
            format!(
                "inelastic block, Φ(G/A) A²ω³ with G/A = {}, Φ = {}",
                sig(e.gap_over_amplitude, 3),
                sig(e.phi, 3)
            ),
        );
    }
    t
}

fn boundary_symbol(b: Boundary) -> &'static str {
    match b {
        Boundary::GlassLine => "Γ_glass",
        Boundary::OnsetOfConvection => "(Aω)_cr",
        Boundary::FluidGas => "(Aω)_G",
        Boundary::TriplePoint => "A_t",
    }
}

/// The classification as one JSON object (SI units).
pub fn to_json(c: &Classification, cal: &Calibration) -> Value {
    let p = &c.point;
    let boundaries: Vec<Value> = c
        .margins
        .iter()
        .map(|m| {
            json!({
                "name": m.boundary.as_str(),
                "label": m.boundary.label(),
                "formula": m.boundary.formula(),
                "quantity": m.boundary.quantity(),
                "unit": m.boundary.unit(),
                "value": m.value,
                "boundary": m.boundary_value,
                "boundary_rel_uncertainty": m.boundary_rel_uncertainty,
                "margin": m.ratio,
                "log10_margin": m.log10_ratio,
                "borders_regime": m.borders_regime,
                "within_uncertainty": m.within_uncertainty(),
                "description": m.sentence(),
                "source": m.boundary.source(),
            })
        })
        .collect();
    let pred = c.predicted_b();
    let constants: serde_json::Map<String, Value> = cal
        .constants()
        .iter()
        .map(|(name, k)| {
            (
                name.to_string(),
                json!({"value": k.value, "rel_uncertainty": k.rel_uncertainty, "source": k.source}),
            )
        })
        .collect();
    json!({
        "regime": c.regime.as_str(),
        "regime_label": c.regime.label(),
        "regime_description": c.regime.description(),
        "frequency": p.frequency,
        "omega": p.omega(),
        "amplitude": p.amplitude,
        "box_length": p.box_length,
        "radius": p.radius,
        "gravity": p.gravity,
        "gamma": p.gamma(),
        "velocity_amplitude": p.velocity_amplitude(),
        "sqrt_rg": p.sqrt_rg(),
        "sqrt_lg": p.sqrt_lg(),
        "dimensionless_amplitude": p.dimensionless_amplitude(),
        "dimensionless_frequency": p.dimensionless_frequency(),
        "boundaries": boundaries,
        "nearest_boundary": c.nearest.map(|m| m.boundary.as_str()),
        "nearest_margin": c.nearest.map(|m| m.ratio),
        "predicted_b": pred.map(|b| b.b),
        "predicted_b_stderr": pred.map(|b| b.stderr),
        "predicted_b_law": pred.map(|b| b.law.as_str()),
        "predicted_b_interval_68": pred.and_then(|b| b.interval).map(|(lo, hi)| [lo, hi]),
        "predicted_b_notes": pred.map(|b| b.notes.clone()),
        "no_prediction_reason": c.prediction.as_ref().err().map(|e| e.reason.clone()),
        "block_gap_over_amplitude": c.block.map(|e| e.gap_over_amplitude),
        "predicted_power_per_mass": c.block.map(|e| e.power_per_mass),
        "predicted_power_per_mass_stderr": c.block.map(|e| e.power_per_mass * e.rel_uncertainty),
        "verdict": c.verdict(),
        "calibration_source": cal.source,
        "calibration": constants,
        "calibration_domain": cal.domain.as_ref().map(|d| json!({
            "source": d.source,
            "open_top": d.open_top,
            "length_over_radius": d.length_over_radius,
            "bed_layers": d.bed_layers,
        })),
    })
}

/// The name of each regime, placed on the cell of that regime nearest (in log–log) to the mean
/// of its cells, so that every label sits inside the region it names.
pub fn region_labels(cells: &[(f64, f64, Regime)]) -> Vec<PlotLabel> {
    [
        Regime::SolidGlassy,
        Regime::Solid,
        Regime::ConvectiveFluid,
        Regime::Gas,
    ]
    .into_iter()
    .filter_map(|regime| {
        let mine: Vec<(f64, f64)> = cells
            .iter()
            .filter(|c| c.2 == regime)
            .map(|c| (c.0.log10(), c.1.log10()))
            .collect();
        let n = mine.len() as f64;
        let (mx, my) = mine
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
        let (x, y) = mine.into_iter().min_by(|a, b| {
            let d = |p: &(f64, f64)| (p.0 - mx).powi(2) + (p.1 - my).powi(2);
            d(a).total_cmp(&d(b))
        })?;
        Some(PlotLabel {
            x: 10f64.powf(x),
            y: 10f64.powf(y),
            text: regime.label().to_string(),
        })
    })
    .collect()
}
