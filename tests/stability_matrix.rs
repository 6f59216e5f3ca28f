//! The stability matrix (issue 3, part 2): stiff and extreme cases on small scenes. Each case
//! either runs with the energy balance closing (< 1 %), no non-finite value and the overlap
//! within its limit, or is refused before it starts with a reason and a suggestion, or is
//! stopped by a guard that names step, time, grain and cause (and then nothing is measured), or
//! (the extreme values, issue 16) is refused by validation naming the field, with no inf, NaN
//! or overflowed count in the message.
//! `cargo test --release --test stability_matrix -- --nocapture` prints the table.

// `!(x < y)` on purpose: it also catches NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::time::Instant;

use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::core::CoreError;
use granular_damper::run::{self as runner, RunError};

/// What happened to a case.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Outcome {
    /// Refused by validation (exit 2), before any plan.
    Invalid,
    Runs,
    Refused,
    Stopped,
}

struct Case {
    name: &'static str,
    /// Replacements applied to the base design text: (key line start, new line).
    edits: &'static [(&'static str, &'static str)],
    expect: Outcome,
}

/// 30 grains of radius 5 mm (the paper's material) in an open 10 cm box, 20 Hz, Aω = 1 m/s,
/// 2 cycles discarded and 3 averaged.
const BASE: &str = r#"
name = "matrix"
[mechanism]
frequency = 20.0
velocity_amplitude = 1.0
[damper]
box_length = 0.1
box_height = "open"
[damper.grains]
count = 30
radius = 0.005
radius_spread = 0.1
density = 1000.0
material = "paper"
[run]
cycles_skip = 2
cycles_avg = 3
initial_speed = 0.3
"#;

fn design(edits: &[(&str, &str)]) -> Result<Design, String> {
    let mut lines: Vec<String> = BASE.lines().map(str::to_string).collect();
    for (key, new) in edits {
        match lines.iter().position(|l| l.starts_with(key)) {
            Some(i) => lines[i] = new.to_string(),
            None => {
                // A new key: put it at the end of its section (by the section header in `key`).
                let (section, line) = new.split_once('|').expect("section|line for a new key");
                let at = lines
                    .iter()
                    .position(|l| l == section)
                    .unwrap_or_else(|| panic!("no section {section}"));
                lines.insert(at + 1, line.to_string());
                let _ = key;
            }
        }
    }
    parse_design(&lines.join("\n"), "matrix", &Overrides::default()).map_err(|e| e.to_string())
}

const CASES: &[Case] = &[
    Case {
        name: "Y* x1 (paper, 7.5e6 Pa)",
        edits: &[],
        expect: Outcome::Runs,
    },
    Case {
        name: "Y* x100 (7.5e8 Pa)",
        edits: &[(
            "material",
            r#"material = { y_star = 7.5e8, a = 9.333e-6, gamma_s = 30.0, mu = 0.5 }"#,
        )],
        expect: Outcome::Runs,
    },
    Case {
        name: "Y* x1e4 (7.5e10 Pa)",
        edits: &[(
            "material",
            r#"material = { y_star = 7.5e10, a = 9.333e-6, gamma_s = 30.0, mu = 0.5 }"#,
        )],
        expect: Outcome::Runs,
    },
    Case {
        name: "steel preset (Y* 2.2e11 Pa)",
        edits: &[
            ("material", r#"material = "steel""#),
            ("density", "density = 7850.0"),
        ],
        expect: Outcome::Runs,
    },
    Case {
        name: "glass preset (Y* 7.4e10 Pa)",
        edits: &[
            ("material", r#"material = "glass""#),
            ("density", "density = 2500.0"),
        ],
        expect: Outcome::Runs,
    },
    Case {
        name: "steel, softening = 100",
        edits: &[
            ("material", r#"material = "steel""#),
            ("density", "density = 7850.0"),
            ("softening", "[damper]|softening = 100"),
        ],
        expect: Outcome::Runs,
    },
    Case {
        name: "Γ = 0.1",
        edits: &[("velocity_amplitude", "acceleration = 0.1")],
        expect: Outcome::Runs,
    },
    Case {
        name: "Γ = 1",
        edits: &[("velocity_amplitude", "acceleration = 1.0")],
        expect: Outcome::Runs,
    },
    Case {
        name: "Γ = 10",
        edits: &[("velocity_amplitude", "acceleration = 10.0")],
        expect: Outcome::Runs,
    },
    Case {
        // Paper grains at Γ = 100 compress by about 0.6 R: beyond the default stop
        // (run.max_overlap = 0.3, the Hertz law's range), so refused before the start.
        name: "Γ = 100",
        edits: &[("velocity_amplitude", "acceleration = 100.0")],
        expect: Outcome::Refused,
    },
    Case {
        name: "Aω = 30 m/s, paper grains",
        edits: &[("velocity_amplitude", "velocity_amplitude = 30.0")],
        expect: Outcome::Refused,
    },
    Case {
        name: "Aω = 30 m/s, steel",
        edits: &[
            ("velocity_amplitude", "velocity_amplitude = 30.0"),
            ("material", r#"material = "steel""#),
            ("density", "density = 7850.0"),
        ],
        expect: Outcome::Runs,
    },
    Case {
        name: "f = 1 kHz, Aω = 1 m/s",
        edits: &[("frequency", "frequency = 1000.0")],
        expect: Outcome::Runs,
    },
    Case {
        name: "A = 1e-3 R (5 µm), 20 Hz",
        edits: &[("velocity_amplitude", "amplitude = 5e-6")],
        expect: Outcome::Runs,
    },
    Case {
        name: "single grain",
        edits: &[("count", "count = 1")],
        expect: Outcome::Runs,
    },
    Case {
        name: "closed box, fill 0.75 (the fullest the scattered start allows here)",
        edits: &[
            ("box_height", "box_height = 0.06"),
            ("count", "fill_fraction = 0.75"),
        ],
        expect: Outcome::Runs,
    },
    Case {
        name: "nearly full closed box (fill 0.95, poured)",
        edits: &[
            ("box_height", "box_height = 0.06"),
            ("count", "fill_fraction = 0.95"),
        ],
        expect: Outcome::Runs,
    },
    Case {
        name: "overfull closed box (fill 1.0)",
        edits: &[
            ("box_height", "box_height = 0.06"),
            ("count", "fill_fraction = 1.0"),
        ],
        expect: Outcome::Refused,
    },
    Case {
        name: "2:1 size ratio (spread 1/3)",
        edits: &[("radius_spread", "radius_spread = 0.3333333333333333")],
        expect: Outcome::Runs,
    },
    Case {
        name: "steel R = 0.5 mm at 1 Hz, 30+30 cycles",
        edits: &[
            ("material", r#"material = "steel""#),
            ("density", "density = 7850.0"),
            ("radius ", "radius = 0.0005"),
            ("box_length", "box_length = 0.01"),
            ("frequency", "frequency = 1.0"),
            ("velocity_amplitude", "velocity_amplitude = 0.3"),
            ("cycles_skip", "cycles_skip = 30"),
            ("cycles_avg", "cycles_avg = 30"),
        ],
        expect: Outcome::Refused,
    },
    Case {
        name: "paper grains, Aω = 6 m/s, max_overlap 0.5",
        edits: &[
            ("velocity_amplitude", "velocity_amplitude = 6.0"),
            ("max_overlap", "[run]|max_overlap = 0.5"),
            ("count", "count = 60"),
            ("cycles_avg", "cycles_avg = 10"),
        ],
        expect: Outcome::Stopped,
    },
    Case {
        name: "f = 1e308 Hz",
        edits: &[("frequency", "frequency = 1e308")],
        expect: Outcome::Invalid,
    },
    Case {
        name: "f = 1e-300 Hz",
        edits: &[("frequency", "frequency = 1e-300")],
        expect: Outcome::Invalid,
    },
    Case {
        name: "1e9 grains (open box)",
        edits: &[("count", "count = 1000000000")],
        expect: Outcome::Refused,
    },
    Case {
        name: "1e7 grains (open box)",
        edits: &[("count", "count = 10000000")],
        expect: Outcome::Refused,
    },
    Case {
        name: "g = 0, open box",
        edits: &[("name", "name = \"matrix\"\ngravity = 0")],
        expect: Outcome::Invalid,
    },
];

struct Row {
    name: &'static str,
    outcome: Outcome,
    detail: String,
    failures: Vec<String>,
}

fn run_case(c: &Case) -> Row {
    let mut failures = Vec::new();
    let d = match design(c.edits) {
        Ok(d) => d,
        Err(msg) => {
            if !msg.contains(" = ") || has_non_finite(&msg) {
                failures.push(format!(
                    "validation message without a field or with inf/NaN: {msg}"
                ));
            }
            if c.expect != Outcome::Invalid {
                failures.push(format!("expected {:?}, refused by validation", c.expect));
            }
            return Row {
                name: c.name,
                outcome: Outcome::Invalid,
                detail: msg,
                failures,
            };
        }
    };
    let t0 = Instant::now();
    let (outcome, detail) = match runner::plan_in::<Plane>(&d) {
        Err(e) if e.is_refusal() => {
            let msg = e.to_string();
            if !["raise", "soften", "lower", "use fewer"]
                .iter()
                .any(|w| msg.to_lowercase().contains(w))
            {
                failures.push(format!("refusal without a suggestion: {msg}"));
            }
            if has_non_finite(&msg) {
                failures.push(format!(
                    "refusal with inf, NaN or an overflowed count: {msg}"
                ));
            }
            (Outcome::Refused, msg)
        }
        Err(e) => {
            failures.push(format!("plan failed without a refusal: {e}"));
            (Outcome::Refused, e.to_string())
        }
        Ok(plan) => match runner::run(&plan, None, &mut ()) {
            Ok(out) => {
                let m = &out.measurement;
                let finite = [
                    m.b,
                    m.b_box_frame,
                    m.power_contacts,
                    m.power_walls,
                    m.energy_change_rate,
                    m.energy_balance_rel_error,
                    m.sum_mv2,
                    m.max_overlap_ratio,
                ]
                .iter()
                .all(|x| x.is_finite())
                    && m.b_stderr.is_none_or(f64::is_finite)
                    && out
                        .final_scene
                        .as_plane()
                        .unwrap()
                        .particles
                        .pos
                        .iter()
                        .all(|p| p.x.is_finite() && p.y.is_finite());
                if !finite {
                    failures.push("a non-finite value in the measurement or the state".into());
                }
                if !(m.energy_balance_rel_error < 0.01) {
                    failures.push(format!(
                        "energy balance {:.2e} ≥ 1 %",
                        m.energy_balance_rel_error
                    ));
                }
                if !(m.max_overlap_ratio <= d.run.max_overlap) {
                    failures.push(format!("overlap {} above its limit", m.max_overlap_ratio));
                }
                (
                    Outcome::Runs,
                    format!(
                        "balance {:.1e}, max overlap {:.3} R (pre-flight estimate {:.3}), b = {:.3} ± {} 1/s, dt {:.2e} s, {} steps, {:.2} s",
                        m.energy_balance_rel_error,
                        m.max_overlap_ratio,
                        plan.overlap_estimate,
                        m.b,
                        m.b_stderr.map_or("n/a".into(), |e| format!("{e:.3}")),
                        out.timestep.dt,
                        out.steps,
                        t0.elapsed().as_secs_f64()
                    ),
                )
            }
            Err(RunError::Stopped {
                core:
                    CoreError::Unstable {
                        step,
                        time,
                        grain,
                        cause,
                        ..
                    },
            }) => {
                let advice = cause.remedy().describe(plan.timestep.dt, d.run.max_overlap);
                if cause.to_string().is_empty()
                    || advice.is_empty()
                    || !(time > 0.0)
                    || step == 0
                    || grain >= d.damper.grains
                {
                    failures.push("guard stop without step, time, grain, cause and advice".into());
                }
                (
                    Outcome::Stopped,
                    format!("guard at step {step} (t = {time:.4} s), grain {grain}: {cause} (pre-flight estimate {:.3} R)", plan.overlap_estimate),
                )
            }
            // The pour of a full box is part of the start: a bed that does not fit is refused
            // there, before any measured step.
            Err(e @ RunError::BedTooHigh { .. }) => (Outcome::Refused, format!("at the pour: {e}")),
            Err(e) => {
                failures.push(format!("refused only after running: {e}"));
                (Outcome::Refused, e.to_string())
            }
        },
    };
    if outcome != c.expect {
        failures.push(format!("expected {:?}, got {outcome:?}", c.expect));
    }
    Row {
        name: c.name,
        outcome,
        detail,
        failures,
    }
}

/// Whether a message shows an infinity, a NaN or a count that overflowed.
fn has_non_finite(msg: &str) -> bool {
    msg.split(|c: char| !c.is_alphanumeric())
        .any(|w| matches!(w, "inf" | "NaN" | "nan" | "18446744073709551615"))
}

#[test]
fn stability_matrix() {
    let t0 = Instant::now();
    let rows: Vec<Row> = CASES.iter().map(run_case).collect();
    println!("\n| case | outcome | reason / measured |\n|---|---|---|");
    for r in &rows {
        let outcome = match r.outcome {
            Outcome::Invalid => "refused by validation (exit 2)",
            Outcome::Runs => "runs",
            Outcome::Refused => "refused before the start",
            Outcome::Stopped => "stopped by a guard",
        };
        println!("| {} | {outcome} | {} |", r.name, r.detail);
    }
    println!(
        "matrix: {} cases in {:.1} s",
        rows.len(),
        t0.elapsed().as_secs_f64()
    );
    let bad: Vec<String> = rows
        .iter()
        .flat_map(|r| r.failures.iter().map(move |f| format!("{}: {f}", r.name)))
        .collect();
    assert!(bad.is_empty(), "\n{}", bad.join("\n"));
}
