//! `damper design`: the tuner on a tiny real design against a brute-force scan, the report's
//! files, the added-mass budget, and bad design files refused before any simulation.

use std::path::{Path, PathBuf};
use std::process::Command;

use granular_damper::config::{parse_design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::design::job::{self as sizing, Hooks, JobSettings};
use granular_damper::design::outcome::{self, RunRecord};
use granular_damper::design::variants::{apply_mass_budget, design_at};
use granular_damper::report::provenance::Provenance;
use granular_damper::run as runner;

/// 20 Hz, Aω = 1 m/s (convective fluid), paper grains of 5 mm in a closed 10 × 8 cm box, 6 + 8
/// cycles: about 0.1–0.2 s per run here.
fn tiny(tune: &str) -> String {
    format!(
        r#"
name = "tiny"
[mechanism]
frequency = "20 Hz"
velocity_amplitude = "1 m/s"
modal_mass = "2 kg"
[damper]
box_length = "10 cm"
box_height = "8 cm"
[damper.grains]
fill_fraction = 0.4
radius = "5 mm"
radius_spread = 0.1
material = "paper"
[run]
cycles_skip = 6
cycles_avg = 8
# The job is under test, not the contact law: the paper's soft grains compress by ~0.3 R here.
max_overlap = 1.0
{tune}
"#
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("damper-design-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn write_design(dir: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("tiny.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn quiet_hooks_run(
    design: &granular_damper::config::Design,
    settings: &JobSettings,
) -> outcome::DesignOutcome {
    let mut log = |_: &str| {};
    let mut on_run = |_: &str, n: usize| -> Vec<Box<dyn runner::Progress + Send>> {
        (0..n)
            .map(|_| Box::new(()) as Box<dyn runner::Progress + Send>)
            .collect()
    };
    sizing::run_job(
        design,
        settings,
        &mut Hooks {
            log: &mut log,
            on_run: &mut on_run,
        },
    )
    .expect("the tiny job runs")
}

/// The tuner's optimum of the fill fraction agrees with a brute-force scan (step 0.05, same seed)
/// within the scan's step — or, where the objective is flat, the tuner's value is within two
/// standard errors of the scan's best.
#[test]
fn tuner_agrees_with_brute_force_scan() {
    let text = tiny(
        r#"[tune]
variable = "fill_fraction"
fill_fraction_bounds = [0.2, 0.7]
objective = "b"
max_simulations = 10"#,
    );
    let design = parse_design(&text, "tiny", &Overrides::default()).unwrap();
    let settings = JobSettings {
        seeds: 1,
        robustness_seeds: 1,
        ..JobSettings::default()
    };
    let outcome = quiet_hooks_run(&design, &settings);
    let t = outcome.tuning.as_ref().expect("tuned");
    let x_tuned = t.best_x[0];

    let step = 0.05;
    let mut scan = vec![];
    for k in 0..=10 {
        let fill = 0.2 + step * k as f64;
        let d = design_at(&design, &[fill]);
        let plan = runner::plan_in::<Plane>(&d).unwrap();
        let out = runner::run(&plan, None, &mut ()).unwrap();
        let rec = RunRecord::new("scan", &d, &out);
        scan.push((fill, rec.b(), rec.b_stderr().unwrap_or(0.0)));
    }
    let best = scan
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    eprintln!("scan (fill, b, ±): {scan:?}");
    eprintln!(
        "tuner: fill {x_tuned:.4} b {:.4} ± {:.4}; scan best fill {:.2} b {:.4} ± {:.4}",
        t.best_value, t.best_stderr, best.0, best.1, best.2
    );
    let close = (x_tuned - best.0).abs() <= step + 1e-12;
    let as_good = t.best_value >= best.1 - 2.0 * (best.2.powi(2) + t.best_stderr.powi(2)).sqrt();
    assert!(
        close || as_good,
        "tuner at fill {x_tuned} ({} ± {}), scan best at {} ({} ± {})",
        t.best_value,
        t.best_stderr,
        best.0,
        best.1,
        best.2
    );
    // Common random numbers: every evaluation used the design's seed.
    assert!(t
        .log
        .iter()
        .all(|e| e.runs.iter().map(|r| r.seed).collect::<Vec<_>>() == vec![1]));
    // The job ran what it says: 1 + evaluations (minus reused) + 1 + 4.
    let simulated = t
        .log
        .iter()
        .filter(|e| e.feasible && e.reused_from.is_none())
        .count();
    assert_eq!(outcome.simulations, 1 + simulated + 1 + 4);
}

fn is_png(p: &Path) -> bool {
    let bytes = std::fs::read(p).unwrap();
    bytes.len() > 2000 && bytes.starts_with(b"\x89PNG\r\n\x1a\n")
}

/// `damper design` on a tiny design writes every file of the report; charts are PNG + SVG.
#[test]
fn design_command_writes_every_report_file() {
    let dir = tmp("report");
    let design = write_design(
        &dir,
        &tiny(
            r#"[tune]
variable = "fill_fraction"
fill_fraction_bounds = [0.2, 0.6]
objective = "zeta"
max_simulations = 5"#,
        ),
    );
    let out = dir.join("report");
    let st = Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(["design", design.to_str().unwrap(), "--seeds", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(stdout.contains("regime (phase diagram)"), "{stdout}");
    for f in [
        "report.md",
        "result.json",
        "design.resolved.toml",
        "optimum.toml",
        "job.log",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    for stem in [
        "phase_diagram",
        "tuning_fill_fraction",
        "tuning_history",
        "robustness",
        "error_vs_time",
    ] {
        assert!(is_png(&out.join(format!("{stem}.png"))), "{stem}.png");
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{stem}.svg");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for s in [
        "## Summary",
        "## Warnings",
        "## 1. The operating point on the phase diagram",
        "## 3. Tuning",
        "## 5. Robustness",
        "## Inputs as resolved",
        "![",
        "phase_diagram.png",
    ] {
        assert!(md.contains(s), "report.md lacks {s:?}");
    }
    // Every run's row carries the map's prediction for its point beside its simulated b (issue
    // 12): a value with its source, or why there is none.
    let header = "| run | grains | b [1/s] | b predicted by the map |";
    assert!(md.contains(header), "report.md lacks the prediction column");
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| operating point, seed") || l.starts_with("| optimum, seed"))
        .collect();
    assert!(!rows.is_empty(), "no run rows");
    for row in rows {
        assert_prediction(row.split(" | ").nth(3).unwrap_or(""), row);
    }
    // So does every tuning evaluation: the ensemble's b beside the map's b at its x.
    let tuning =
        "| zeta [-] | error set by | b [1/s] | b predicted by the map | why this evaluation |";
    assert!(
        md.contains(tuning),
        "the tuning log lacks b and its prediction"
    );
    let evaluations: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| 1 | scan |") || l.starts_with("| 2 | scan |"))
        .collect();
    assert!(!evaluations.is_empty(), "no tuning rows");
    for row in evaluations {
        let cells: Vec<&str> = row.split(" | ").collect();
        assert!(cells[7].contains(" ± "), "b of the ensemble: {row}");
        assert_prediction(cells[8], row);
    }
    // The summary's prediction row names where its value (or its absence) comes from.
    let summary_row = md
        .lines()
        .find(|l| l.starts_with("| b predicted |"))
        .expect("summary row 'b predicted'");
    let source = summary_row
        .trim_end_matches(" |")
        .rsplit(" | ")
        .next()
        .unwrap_or("");
    let expected = if summary_row.contains("none: outside") {
        "the calibrated domains' ranges, instant"
    } else if summary_row.contains("(pocket surrogate)") {
        "pocket surrogate (an interpolating fit, ± half its 68 % interval), instant"
    } else {
        "scaling laws, instant"
    };
    assert_eq!(source, expected, "{summary_row}");
    // The report names what made it (issue 16): this build, this design, this calibration.
    let made_with = Provenance::find(&md).expect("report.md has a provenance line");
    let loaded = granular_damper::config::load_design(&design, &Overrides::default()).unwrap();
    assert_eq!(made_with, Provenance::of(&loaded.name, &loaded), "{md}");
    // No internal names, the objective once, the 2D caveat beside ζ, links to committed files.
    assert!(
        !md.contains("BudgetEvaluations") && !md.contains("; zeta ="),
        "{md}"
    );
    assert!(md.contains("one grain layer deep"), "{md}");
    assert!(
        !md.contains(".svg"),
        "report.md links SVGs, which .gitignore keeps out"
    );
    // The resolved inputs repeat the job: they load back to the same design.
    let resolved = std::fs::read_to_string(out.join("design.resolved.toml")).unwrap();
    let a = parse_design(&resolved, "tiny", &Overrides::default()).unwrap();
    let b = granular_damper::config::load_design(&design, &Overrides::default()).unwrap();
    assert_eq!(a.damper.grains, b.damper.grains);
    assert_eq!(a.tune, b.tune);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(json["operating"]["runs"].as_array().unwrap().len(), 2);
    assert!(json["operating"]["b"]["err"].as_f64().unwrap() > 0.0);

    // Without [tune]: no tuning charts, and the report says why in one line.
    let plain = write_design(&dir.join("plain"), &tiny(""));
    let out2 = dir.join("plain-report");
    let st = Command::new(env!("CARGO_BIN_EXE_damper"))
        .args([
            "design",
            plain.to_str().unwrap(),
            "--seeds",
            "2",
            "--json",
            "--out",
        ])
        .arg(&out2)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert!(v["tuning"].is_null());
    assert_eq!(v["objective"], "zeta");
    assert!(!out2.join("tuning_history.png").exists());
    assert!(is_png(&out2.join("phase_diagram.png")));
    let md = std::fs::read_to_string(out2.join("report.md")).unwrap();
    assert!(md.contains("Not tuned: the design has no `[tune]` section"));
    assert!(md.contains("tuning charts: the design has no [tune] section"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The added-mass budget: 1-D clamps the upper bound (no infeasible point is simulated), a budget
/// below the lower bound is refused before any simulation (exit 2, nothing written), 2-D is
/// penalised.
#[test]
fn added_mass_budget_is_clamped_refused_or_penalised() {
    let tune = |ratio: f64, var: &str| {
        let bounds = match var {
            "fill_fraction" => "fill_fraction_bounds = [0.2, 0.7]".to_string(),
            _ => "fill_fraction_bounds = [0.2, 0.7]\nbox_length_bounds = [\"8 cm\", \"12 cm\"]"
                .into(),
        };
        tiny(&format!(
            "[tune]\nvariable = \"{var}\"\n{bounds}\nobjective = \"c_eq\"\nmax_added_mass_ratio = {ratio}\nmax_simulations = 4"
        ))
    };
    // A grain weighs ≈ 5.3e-4 kg; 2 kg × 0.01 = 0.02 kg allows 37 grains, fill ≈ 0.44.
    let d = parse_design(&tune(0.01, "fill_fraction"), "tiny", &Overrides::default()).unwrap();
    let (vars, c) = apply_mass_budget(&d).unwrap();
    let c = c.unwrap();
    assert_eq!(c.handling, "clamped");
    assert!(vars[0].upper < 0.7 && vars[0].upper > 0.2, "{:?}", vars);
    let n_at_upper = design_at(&d, &[vars[0].upper]).damper.grains;
    assert_eq!(n_at_upper, c.max_grains);
    assert!(design_at(&d, &[vars[0].upper]).damper.total_grain_mass() <= 0.01 * 2.0);

    // The whole job with the clamp: every evaluation is feasible and within the budget.
    let outcome = quiet_hooks_run(
        &d,
        &JobSettings {
            seeds: 1,
            robustness_seeds: 1,
            ..JobSettings::default()
        },
    );
    let t = outcome.tuning.unwrap();
    assert!(t
        .log
        .iter()
        .all(|e| e.feasible && e.added_mass_ratio.unwrap() <= 0.01));

    // Two variables: penalised.
    let d2 = parse_design(&tune(0.01, "both"), "tiny", &Overrides::default()).unwrap();
    assert_eq!(
        apply_mass_budget(&d2).unwrap().1.unwrap().handling,
        "penalised"
    );

    // A budget below the lower bound: refused, exit 2, nothing written.
    let dir = tmp("mass");
    let p = write_design(&dir, &tune(0.002, "fill_fraction"));
    let out = dir.join("report");
    let st = Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(["design", p.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("max_added_mass_ratio"), "{err}");
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad design files (validated in load.rs) fail before any simulation: exit 2, nothing written.
#[test]
fn bad_design_files_fail_before_simulating() {
    let dir = tmp("bad");
    for f in [
        "reversed_bounds.toml",
        "unknown_objective.toml",
        "fill_fraction_above_one.toml",
        "zeta_without_modal_mass.toml",
    ] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/bad")
            .join(f);
        let out = dir.join(f);
        let st = Command::new(env!("CARGO_BIN_EXE_damper"))
            .args(["design", path.to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(
            st.status.code(),
            Some(2),
            "{f}: {}",
            String::from_utf8_lossy(&st.stderr)
        );
        assert!(!String::from_utf8_lossy(&st.stderr).is_empty());
        assert!(!out.exists(), "{f}: something was written");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A "b predicted by the map" cell of `row`: a value with its source, or why there is none.
fn assert_prediction(cell: &str, row: &str) {
    assert!(
        cell.ends_with("(scaling law)")
            || cell.ends_with("(pocket surrogate)")
            || cell.starts_with("none: outside")
            || cell == "no law in this regime",
        "{row}"
    );
}
