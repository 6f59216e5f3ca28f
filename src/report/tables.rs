//! Terminal tables (comfy-table) and JSON of simulation results.

use comfy_table::{presets::UTF8_FULL, Table};
use serde_json::json;

use crate::config::design::Design;
use crate::run::bench::{BenchResult, BenchScene};
use crate::run::{Figures, RunOutput};

/// Warnings a run's numbers deserve, in words (see [`RunOutput::warnings`]).
pub fn warnings(out: &RunOutput) -> Vec<String> {
    out.warnings()
}

/// The measurement of a run as a table (SI units, errors beside values).
pub fn simulation_table(design: &Design, out: &RunOutput) -> Table {
    let m = &out.measurement;
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec!["quantity", "value", "±", "unit"]);
    let mech = &design.mechanism;
    let point = design.operating_point();
    let rows: Vec<(&str, String, String, &str)> = vec![
        (
            "frequency f",
            format!("{:.4}", mech.frequency),
            String::new(),
            "Hz",
        ),
        (
            "velocity amplitude Aω",
            format!("{:.4}", point.velocity_amplitude()),
            String::new(),
            "m/s",
        ),
        (
            "Γ = Aω²/g",
            format!("{:.3}", gamma(design)),
            String::new(),
            "",
        ),
        (
            "damping parameter b",
            format!("{:.4}", m.b),
            opt(m.b_stderr),
            "1/s",
        ),
        (
            "b (box frame)",
            format!("{:.4}", m.b_box_frame),
            String::new(),
            "1/s",
        ),
        (
            "dissipated power (contacts)",
            format!("{:.4}", m.power_contacts),
            opt(m.power_contacts_stderr),
            "W",
        ),
        (
            "  normal damping, grain–grain",
            format!("{:.4}", m.channels.normal_grain),
            String::new(),
            "W",
        ),
        (
            "  shear, grain–grain",
            format!("{:.4}", m.channels.shear_grain),
            String::new(),
            "W",
        ),
        (
            "  normal damping, grain–wall",
            format!("{:.4}", m.channels.normal_wall),
            String::new(),
            "W",
        ),
        (
            "  shear, grain–wall",
            format!("{:.4}", m.channels.shear_wall),
            String::new(),
            "W",
        ),
        (
            "power injected by walls",
            format!("{:.4}", m.power_walls),
            String::new(),
            "W",
        ),
        (
            "change of grain energy",
            format!("{:.4}", m.energy_change_rate),
            String::new(),
            "W",
        ),
        (
            "energy balance error",
            format!("{:.2e}", m.energy_balance_rel_error),
            String::new(),
            "",
        ),
        ("Σ m v²", format!("{:.4}", m.sum_mv2), String::new(), "J"),
        (
            "Σ m v² drift (2nd vs 1st half)",
            format!("{:+.3}", m.sum_mv2_drift),
            String::new(),
            "",
        ),
        ("steady", m.steady.to_string(), String::new(), ""),
        (
            "max overlap / radius",
            format!("{:.3}", m.max_overlap_ratio),
            String::new(),
            "",
        ),
        ("grains", out.grains.to_string(), String::new(), ""),
        ("cycles averaged", m.cycles.to_string(), String::new(), ""),
        (
            "averaging stopped",
            match out.tolerance {
                Some(t) => format!(
                    "{} (tolerance {:.1} %)",
                    out.stopped_because.describe(),
                    100.0 * t
                ),
                None => out.stopped_because.describe().to_string(),
            },
            String::new(),
            "",
        ),
        (
            "softening of Y*",
            if design.damper.softening == 1.0 {
                "none".to_string()
            } else {
                format!(
                    "÷{} (Y* {:.3e} → {:.3e} Pa, same restitution)",
                    design.damper.softening,
                    design.damper.grain_law_unsoftened.y_star,
                    design.damper.grain_law.y_star
                )
            },
            String::new(),
            "",
        ),
        (
            "time step dt",
            format!("{:.3e}", out.timestep.dt),
            String::new(),
            "s",
        ),
        (
            "steps per contact",
            format!("{:.1}", out.timestep.steps_per_contact),
            String::new(),
            "",
        ),
        ("steps", out.steps.to_string(), String::new(), ""),
        (
            "wall time",
            format!("{:.2}", out.wall_seconds),
            String::new(),
            "s",
        ),
        (
            "particle-steps per second",
            format!("{:.3e}", out.particle_steps_per_second),
            String::new(),
            "1/s",
        ),
    ];
    for (q, v, e, u) in rows {
        t.add_row(vec![q.to_string(), v, e, u.to_string()]);
    }
    if let Some(f) = &out.field {
        t.add_row(vec![
            "max convective speed V".into(),
            format!("{:.4}", f.max_speed()),
            String::new(),
            "m/s".into(),
        ]);
    }
    t
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "n/a".into(), |v| format!("{v:.4}"))
}

/// `Γ`, infinite without gravity.
fn gamma(design: &Design) -> f64 {
    design.operating_point().gamma().unwrap_or(f64::INFINITY)
}

/// One JSON object with SI values (keys named as in the README).
pub fn simulation_json(design: &Design, out: &RunOutput) -> serde_json::Value {
    let m = &out.measurement;
    let g = gamma(design);
    let mut v = json!({
        "design": design.name,
        "frequency": design.mechanism.frequency,
        "amplitude": design.mechanism.amplitude,
        "velocity_amplitude": design.operating_point().velocity_amplitude(),
        "gamma": if g.is_finite() { json!(g) } else { json!(null) },
        "power_channels": m.channels,
        "energy_change_rate": m.energy_change_rate,
        "sum_mv2": m.sum_mv2,
        "sum_mv2_drift": m.sum_mv2_drift,
        "warnings": warnings(out),
        "cycles_avg": m.cycles,
        "dt": out.timestep.dt,
        "steps_per_contact": out.timestep.steps_per_contact,
        "steps": out.steps,
        "grains": out.grains,
        "seed": design.run.seed,
        "wall_seconds": out.wall_seconds,
        "particle_steps_per_second": out.particle_steps_per_second,
        "fidelity": design.run.fidelity.map(|f| f.as_str()),
        "tolerance": out.tolerance,
        "tolerance_met": out.tolerance_met,
        "stopped_because": out.stopped_because.as_str(),
        "softening": design.damper.softening,
        "y_star": design.damper.grain_law.y_star,
        "y_star_unsoftened": design.damper.grain_law_unsoftened.y_star,
    });
    // The measured figures, with the keys of every run record (`b`, `b_stderr`, …).
    if let (Some(obj), Ok(serde_json::Value::Object(figures))) =
        (v.as_object_mut(), serde_json::to_value(Figures::of(out)))
    {
        obj.extend(figures);
    }
    v
}

/// The benchmark table.
pub fn bench_table(scenes: &[BenchScene], results: &[BenchResult]) -> Table {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec![
        "scene",
        "what",
        "N",
        "threads",
        "particle-steps/s",
        "contacts/grain",
        "rebuilds/100 steps",
        "memory",
    ]);
    for (s, r) in scenes.iter().zip(results) {
        t.add_row(vec![
            r.scene.clone(),
            s.description.clone(),
            r.grains.to_string(),
            r.threads.to_string(),
            format!("{:.3e}", r.particle_steps_per_second),
            format!("{:.2}", r.contacts_per_grain),
            format!("{:.1}", r.rebuilds_per_100_steps),
            format!("{:.2} MiB", r.memory_bytes as f64 / 1048576.0),
        ]);
    }
    t
}
