//! Terminal tables (comfy-table) and JSON of simulation results.

use comfy_table::{presets::UTF8_FULL, Table};
use serde_json::json;

use crate::config::design::Design;
use crate::format::shortest;
use crate::run::bench::{BenchResult, BenchScene};
use crate::run::{Figures, RunOutput};

/// Warnings a run's numbers deserve, in words (see [`RunOutput::warnings`]).
pub fn warnings(out: &RunOutput) -> Vec<String> {
    out.warnings()
}

/// A row of the simulation table: quantity, value, its error (or empty), unit.
type Row = (&'static str, String, String, &'static str);

fn row(q: &'static str, v: String, unit: &'static str) -> Row {
    (q, v, String::new(), unit)
}

/// The measurement of a run as a table (SI units, errors beside values): the drive, the
/// dissipation and its channels, the energy ledger, the run.
pub fn simulation_table(design: &Design, out: &RunOutput) -> Table {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec!["quantity", "value", "±", "unit"]);
    let rows = drive_rows(design)
        .into_iter()
        .chain(dissipation_rows(out))
        .chain(run_rows(design, out));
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

fn drive_rows(design: &Design) -> Vec<Row> {
    let point = design.operating_point();
    vec![
        row(
            "frequency f",
            format!("{:.4}", design.mechanism.frequency),
            "Hz",
        ),
        row(
            "velocity amplitude Aω",
            format!("{:.4}", point.velocity_amplitude()),
            "m/s",
        ),
        row("Γ = Aω²/g", format!("{:.3}", gamma(design)), ""),
    ]
}

fn dissipation_rows(out: &RunOutput) -> Vec<Row> {
    let m = &out.measurement;
    let c = &m.channels;
    let w = |v: f64| format!("{v:.4}");
    vec![
        ("damping parameter b", w(m.b), opt(m.b_stderr), "1/s"),
        row("b (box frame)", w(m.b_box_frame), "1/s"),
        (
            "dissipated power (contacts)",
            w(m.power_contacts),
            opt(m.power_contacts_stderr),
            "W",
        ),
        row("  normal damping, grain–grain", w(c.normal_grain), "W"),
        row("  shear, grain–grain", w(c.shear_grain), "W"),
        row("  normal damping, grain–wall", w(c.normal_wall), "W"),
        row("  shear, grain–wall", w(c.shear_wall), "W"),
        row("power injected by walls", w(m.power_walls), "W"),
        row("change of grain energy", w(m.energy_change_rate), "W"),
        row(
            "energy balance error",
            format!("{:.2e}", m.energy_balance_rel_error),
            "",
        ),
        row("Σ m v²", w(m.sum_mv2), "J"),
        row(
            "Σ m v² drift (2nd vs 1st half)",
            format!("{:+.3}", m.sum_mv2_drift),
            "",
        ),
        row("steady", m.steady.to_string(), ""),
        row(
            "max overlap / radius",
            format!("{:.3}", m.max_overlap_ratio),
            "",
        ),
    ]
}

fn run_rows(design: &Design, out: &RunOutput) -> Vec<Row> {
    let d = &design.damper;
    let stopped = match out.tolerance {
        Some(t) => format!(
            "{} (tolerance {:.1} %)",
            out.stopped_because.describe(),
            100.0 * t
        ),
        None => out.stopped_because.describe().to_string(),
    };
    let softening = if d.softening == 1.0 {
        "none".to_string()
    } else {
        format!(
            "÷{} (Y* {:.3e} → {:.3e} Pa, same restitution)",
            d.softening, d.grain_law_unsoftened.y_star, d.grain_law.y_star
        )
    };
    let dimension = match d.box_width {
        None => "2D: one grain layer deep (powers and masses of that layer)".to_string(),
        Some(w) => format!(
            "3D: {} × {} × {} m box (powers and masses of the whole box)",
            shortest(d.box_length),
            shortest(w),
            d.box_height.map_or("open".to_string(), shortest)
        ),
    };
    vec![
        row("dimension", dimension, ""),
        row("grains", out.grains.to_string(), ""),
        row("cycles averaged", out.measurement.cycles.to_string(), ""),
        row("averaging stopped", stopped, ""),
        row("softening of Y*", softening, ""),
        row("time step dt", format!("{:.3e}", out.timestep.dt), "s"),
        row(
            "steps per contact",
            format!("{:.1}", out.timestep.steps_per_contact),
            "",
        ),
        row("steps", out.steps.to_string(), ""),
        row("wall time", format!("{:.2}", out.wall_seconds), "s"),
        row(
            "particle-steps per second",
            format!("{:.3e}", out.particle_steps_per_second),
            "1/s",
        ),
    ]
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
        "dimension": design.damper.dimension().number(),
        "fill_fraction": design.damper.fill_fraction(),
        "box_width": design.damper.box_width,
        "grain_mass": design.damper.total_grain_mass(),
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
        "speed-up",
        "contacts/grain",
        "rebuilds/100 steps",
        "memory",
        "host steal",
    ]);
    for (s, r) in scenes.iter().zip(results) {
        t.add_row(vec![
            r.scene.clone(),
            s.description.clone(),
            r.grains.to_string(),
            r.threads.to_string(),
            format!("{:.3e}", r.particle_steps_per_second),
            r.speedup.map_or("–".into(), |x| format!("{x:.2}×")),
            format!("{:.2}", r.contacts_per_grain),
            format!("{:.1}", r.rebuilds_per_100_steps),
            format!("{:.2} MiB", r.memory_bytes as f64 / 1048576.0),
            r.host_steal
                .map_or("–".into(), |x| format!("{:.1} %", 100.0 * x)),
        ]);
    }
    t
}

/// Each part of the step on one thread and on more, for the results timed both ways: which
/// parts gain from the threads and which the memory's bandwidth holds back (README
/// "Benchmark"). `None` if no result has a speed-up.
pub fn step_part_table(results: &[BenchResult]) -> Option<Table> {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec![
        "scene",
        "part of the step",
        "share on 1 thread",
        "seconds on 1 thread",
        "seconds on more",
        "speed-up",
    ]);
    let mut any = false;
    for r in results {
        let (Some(many), Some(one)) = (r.step_part_seconds, r.step_part_seconds_one_thread) else {
            continue;
        };
        any = true;
        let total = one.total();
        for ((part, s1), (_, sn)) in one.named().into_iter().zip(many.named()) {
            t.add_row(vec![
                r.scene.clone(),
                part.replace('_', " "),
                format!("{:.0} %", 100.0 * s1 / total.max(1e-12)),
                format!("{s1:.3}"),
                format!("{sn:.3} ({})", r.threads),
                if sn > 0.0 {
                    format!("{:.2}×", s1 / sn)
                } else {
                    "–".into()
                },
            ]);
        }
    }
    any.then_some(t)
}
