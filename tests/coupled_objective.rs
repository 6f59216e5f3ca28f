//! The coupled objective of `damper design` (`[tune] objective = "peak_reduction"`, README
//! "damper design with the coupled objective"): refused where it cannot apply; the tuner's pick
//! agrees with a brute-force scan of the describing function's peak; the confirmed peak lies
//! within its stated errors of the prediction, or the report says it does not.

use std::process::Command;

use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::design::coupled::{self, AGREEMENT_ERRORS};
use granular_damper::design::job::{self as sizing, Hooks, JobSettings};
use granular_damper::design::variants::design_at;
use granular_damper::run as runner;

/// A 10 Hz horizontal mode of 1 kg (ζ_s = 0.02) with 10 soft 1 cm grains in a 10 × 10 cm box;
/// the box length tuned over 8–16 cm (count held); short runs (a cheap scene, not a result).
fn text(force: &str, extra: &str) -> String {
    format!(
        r#"
name = "coupled-objective"
[mechanism]
frequency = "10 Hz"
amplitude = "5 mm"
direction = "horizontal"
{extra}
[damper]
box_length = "10 cm"
box_height = "10 cm"
[damper.grains]
count = 10
radius = "1 cm"
material = "paper"
[run]
initial_speed = "0.1 m/s"
cycles_skip = 5
cycles_avg = 5
[response]
{force}
frequencies = 5
band = 0.1
settle_cycles = 4
measure_cycles = 4
[tune]
variable = "box_length"
box_length_bounds = ["8 cm", "16 cm"]
objective = "peak_reduction"
max_simulations = 5
"#
    )
}

const MODAL_MASS: &str = "modal_mass = \"1 kg\"";

fn damper(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(args)
        .output()
        .expect("damper runs")
}

fn write(name: &str, body: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("damper-coupled-obj-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn the_objective_is_refused_without_a_force_or_a_modal_mass() {
    for (name, body, words) in [
        (
            "no-force",
            text("", MODAL_MASS),
            &["tune.objective", "peak_reduction", "[response] force"][..],
        ),
        (
            "no-mass",
            text("force = \"0.8 N\"", ""),
            &["tune.objective", "peak_reduction", "mechanism.modal_mass"][..],
        ),
    ] {
        let p = write(name, &body);
        let o = damper(&["design", p.to_str().unwrap(), "--out", "/tmp/never-written"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        for w in words {
            assert!(err.contains(w), "{name}: {w:?} not in {err}");
        }
    }
}

fn parse(body: &str) -> Design {
    parse_design(body, "coupled-objective", &Overrides::default()).unwrap()
}

fn job(design: &Design, seeds: usize) -> granular_damper::design::outcome::DesignOutcome {
    let settings = JobSettings {
        seeds,
        robustness_seeds: 1,
        ..JobSettings::default()
    };
    let mut log = |_: &str| {};
    let mut on_run = |_: &str, n: usize| -> Vec<Box<dyn runner::Progress + Send>> {
        (0..n)
            .map(|_| Box::new(()) as Box<dyn runner::Progress + Send>)
            .collect()
    };
    sizing::run_job(
        design,
        &settings,
        &mut Hooks {
            log: &mut log,
            on_run: &mut on_run,
        },
    )
    .expect("the coupled job runs")
}

#[test]
fn the_tuners_pick_agrees_with_a_brute_force_scan_of_the_predicted_peak() {
    let design = parse(&text("force = \"0.8 N\"", MODAL_MASS));
    let seeds = 2;
    let outcome = job(&design, seeds);
    let t = outcome.tuning.as_ref().expect("tuned");
    assert_eq!(t.objective.as_str(), "peak_reduction");
    // Brute force: the describing function's prediction on a grid twice as fine as the tuner's
    // scan, on the tuning's seeds (the same beds: the same numbers where the grids meet).
    let grid: Vec<f64> = (0..9).map(|k| 0.08 + 0.01 * k as f64).collect();
    let scan: Vec<(f64, f64, f64)> = grid
        .iter()
        .map(|&l| {
            let p = coupled::predicted(&design_at(&design, &[l]), seeds).unwrap();
            (l, p.reduction.mean, p.reduction.err.unwrap_or(0.0))
        })
        .collect();
    for e in &t.log {
        if let Some(s) = scan.iter().find(|s| (s.0 - e.x[0]).abs() < 1e-12) {
            assert_eq!(
                s.1, e.value,
                "the same beds give the same prediction at {}",
                s.0
            );
        }
    }
    let best = scan
        .iter()
        .copied()
        .fold((0.0, f64::MIN, 0.0), |m, s| if s.1 > m.1 { s } else { m });
    let tol = AGREEMENT_ERRORS * best.2.hypot(t.best_stderr);
    assert!(
        t.best_value >= best.1 - tol,
        "tuner: {} at L = {} m; scan: {} ± {} at L = {} m (tolerance {tol}); scan {scan:?}",
        t.best_value,
        t.best_x[0],
        best.1,
        best.2,
        best.0
    );
    // Every point of the scan lies below the tuner's best within the same tolerance.
    for s in &scan {
        assert!(
            s.1 <= t.best_value + AGREEMENT_ERRORS * s.2.hypot(t.best_stderr),
            "{s:?} above the pick"
        );
    }
    // The prediction carried to the optimum is the tuning's at the best x.
    let c = outcome.coupled.as_ref().expect("coupled outcome");
    assert_eq!(c.predicted.reduction.mean, t.best_value);
    // Each evaluation ran six prescribed-motion runs per seed.
    assert_eq!(t.simulations, t.log.len() * seeds * 6);
    // The untreated mode simulated equals its analytic peak (a linear SDOF) within 1 %.
    assert!(c.untreated.rel_error.abs() < 0.01, "{:?}", c.untreated);
}

#[test]
fn the_confirmed_peak_agrees_with_the_prediction_or_the_report_says_it_does_not() {
    // 0.8 N drives the bare mode to 5 mm, 4 N to 25 mm (the describing function's amplitudes
    // reach the bare peak). Measured (2026-12-25, the prediction over the fine grid, the
    // confirmation with the peak search, the per-cycle errors corrected for correlation): +0.04
    // and +0.84 combined errors (−0.8 and +0.6 when both were read at the swept frequencies,
    // +0.86 with the per-cycle errors as if independent); the branch where they disagree is the
    // synthetic test below.
    for force in ["0.8 N", "4 N"] {
        let body = text(&format!("force = \"{force}\""), MODAL_MASS);
        let p = write(&format!("f{}", force.replace(' ', "")), &body);
        let out = std::env::temp_dir().join(format!(
            "damper-coupled-obj-out-{}-{}",
            std::process::id(),
            force.replace(' ', "")
        ));
        let o = damper(&[
            "design",
            p.to_str().unwrap(),
            "--json",
            "--seeds",
            "2",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let c = &j["coupled"];
        let (pa, pe) = (
            c["predicted"]["amplitude"]["mean"].as_f64().unwrap(),
            c["predicted"]["amplitude"]["err"].as_f64().unwrap(),
        );
        let (ca, ce) = (
            c["confirmed"]["amplitude"]["mean"].as_f64().unwrap(),
            c["confirmed"]["amplitude"]["err"].as_f64().unwrap(),
        );
        assert!(pa > 0.0 && ca > 0.0 && pe > 0.0 && ce > 0.0, "{c}");
        let z = (pa - ca) / pe.hypot(ce);
        let agree = z.abs() <= AGREEMENT_ERRORS;
        assert_eq!(c["agree"].as_bool(), Some(agree), "{force}: z = {z}");
        assert!((c["difference_in_errors"].as_f64().unwrap() - z).abs() < 1e-9);
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        let warnings = j["warnings"].to_string();
        if agree {
            assert!(report.contains("They agree"), "{force}");
        } else {
            assert!(report.contains("They disagree"), "{force}");
            assert!(warnings.contains("DISAGREE"), "{force}: {warnings}");
        }
        // The peak without the damper and the reductions are carried with their errors.
        let without = c["confirmed"]["amplitude_without"].as_f64().unwrap();
        let q = c["confirmed"]["reduction"]["mean"].as_f64().unwrap();
        assert!(
            (q - without / ca).abs() < 0.05 * q,
            "{force}: {q} vs {}",
            without / ca
        );
        assert!(c["confirmed"]["reduction"]["err"].as_f64().unwrap() > 0.0);
        if force == "0.8 N" {
            assert!(
                agree,
                "the cheap scene at 5 mm agrees (measured 0.8 errors): z = {z}"
            );
        }
    }
}

fn peaks(amplitudes: &[(f64, f64)], without: f64) -> coupled::PeakEstimate {
    let per_seed = amplitudes
        .iter()
        .map(|&(a, e)| granular_damper::run::coupled::Peak {
            amplitude: a,
            amplitude_stderr: e,
            frequency: 10.0,
            amplitude_without: without,
            steady: true,
            resolved: true,
            settled: true,
            wall_time: 0.0,
        })
        .collect();
    coupled::PeakEstimate::of(vec![1, 2], per_seed, 0.0).unwrap()
}

#[test]
fn a_confirmation_beyond_two_combined_errors_is_called_a_disagreement() {
    let predicted = peaks(&[(2.0e-3, 0.1e-3), (2.1e-3, 0.1e-3)], 5e-3);
    let near = peaks(&[(2.1e-3, 0.1e-3), (2.2e-3, 0.1e-3)], 5e-3);
    let far = peaks(&[(3.0e-3, 0.05e-3), (3.05e-3, 0.05e-3)], 5e-3);
    let j = coupled::judge(&predicted, &near, 5e-3);
    assert!(j.agree && j.verdict.contains("they agree"), "{}", j.verdict);
    let j = coupled::judge(&predicted, &far, 5e-3);
    let z = j.difference_in_errors.unwrap();
    assert!(z < -AGREEMENT_ERRORS && !j.agree, "{z}");
    assert!(j.verdict.contains("DISAGREE"), "{}", j.verdict);
    assert!((j.rel_difference - (3.025 / 2.05 - 1.0)).abs() < 1e-9);
    // Above the describing function's top amplitude the verdict says the prediction is held.
    let j = coupled::judge(&predicted, &far, 2.5e-3);
    assert!(j.verdict.contains("largest amplitude"), "{}", j.verdict);
}

/// The coupled objective with two tuned variables (`variable = "both"`: fill fraction and box
/// length, the Nelder–Mead path) end to end on the 10-grain scene: the pick lies inside both
/// bounds, its predicted peak reduction is no worse than the starting design's beyond 2
/// combined errors (the tuner starts there), the log holds the starting design, and the coupled
/// confirmation ran at the pick with the grain count the fill fraction gives there.
#[test]
fn the_coupled_objective_tunes_fill_fraction_and_box_length_together() {
    let body = text("force = \"0.8 N\"", MODAL_MASS)
        .replace("count = 10", "fill_fraction = 0.4")
        .replace("variable = \"box_length\"", "variable = \"both\"")
        .replace(
            "box_length_bounds = [\"8 cm\", \"16 cm\"]",
            "box_length_bounds = [\"8 cm\", \"16 cm\"]\nfill_fraction_bounds = [0.25, 0.55]",
        )
        .replace("max_simulations = 5", "max_simulations = 7");
    let design = parse(&body);
    let seeds = 1;
    let outcome = job(&design, seeds);
    let t = outcome.tuning.as_ref().expect("tuned");
    assert_eq!(t.objective.as_str(), "peak_reduction");
    assert_eq!(t.variables, ["fill_fraction", "box_length"]);
    assert!(
        t.log.len() >= 3,
        "a 2-D simplex needs 3 points: {}",
        t.log.len()
    );
    for (x, (lo, hi)) in t.best_x.iter().zip(&t.bounds_used) {
        assert!(
            (lo - 1e-12..=hi + 1e-12).contains(x),
            "{x} outside [{lo}, {hi}]"
        );
    }
    // The starting design (fill 0.4, 10 cm) predicted on the same beds.
    let start = coupled::predicted(&design_at(&design, &[0.4, 0.10]), seeds).unwrap();
    let (s, se) = (start.reduction.mean, start.reduction.err.unwrap_or(0.0));
    assert!(
        t.best_value >= s - AGREEMENT_ERRORS * se.hypot(t.best_stderr),
        "pick {} ± {} at {:?} below the start {s} ± {se}",
        t.best_value,
        t.best_stderr,
        t.best_x
    );
    assert!(
        t.best_value > 1.0,
        "the damper lowers the peak: {}",
        t.best_value
    );
    assert_eq!(t.simulations, t.log.len() * seeds * 6);
    let c = outcome.coupled.as_ref().expect("coupled outcome");
    assert_eq!(c.predicted.reduction.mean, t.best_value);
    assert!(
        c.confirmed.reduction.mean > 1.0,
        "{:?}",
        c.confirmed.reduction
    );
}

#[test]
fn the_coupled_objective_tunes_a_3d_box() {
    // The same scene as a 3D box 5 cm deep (the 10 grains now spheres of the whole box): the
    // search, the confirmation and the untreated check run in 3D, end to end.
    let body = text("force = \"0.8 N\"", MODAL_MASS).replace(
        "box_height = \"10 cm\"",
        "box_height = \"10 cm\"\ndimension = 3\nbox_width = \"5 cm\"",
    );
    let design = parse(&body);
    let outcome = job(&design, 1);
    assert!(outcome.operating.runs.iter().all(|r| r.dimension == 3));
    let t = outcome.tuning.as_ref().expect("tuned");
    assert_eq!(t.objective.as_str(), "peak_reduction");
    let x = t.best_x[0];
    assert!((0.08..=0.16).contains(&x), "pick {x} m outside the bounds");
    let c = outcome.coupled.as_ref().expect("coupled outcome");
    for (what, q) in [("predicted", &c.predicted), ("confirmed", &c.confirmed)] {
        assert!(
            q.reduction.mean.is_finite() && q.reduction.mean > 1.0,
            "{what} peak reduction {}",
            q.reduction.mean
        );
    }
    // The verdict follows the numbers (measured on this cheap scene, one seed, 2026-12-25:
    // reduction 1.58 ± 0.15 predicted over the fine grid, 1.91 ± 0.22 confirmed with the peak
    // search, whose error holds its recheck's change at 4 settling cycles; 1.3 combined errors
    // apart in amplitude, so `agree` is true here; 2.1 and false before the recheck, 1.4 with
    // the per-cycle errors as if independent).
    let (p, q) = (&c.predicted.amplitude, &c.confirmed.amplitude);
    let z = (p.mean - q.mean) / p.err.unwrap().hypot(q.err.unwrap());
    assert_eq!(c.agree, z.abs() <= AGREEMENT_ERRORS, "z = {z}");
    assert!(c.untreated.rel_error.abs() < 0.01, "{:?}", c.untreated);
}
