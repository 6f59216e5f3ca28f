//! `damper convergence`: the statistical and discretisation curves on tiny scenes, the selection
//! of the cheapest passing settings on made-up curves, and the files the command writes.

mod common;

use std::path::PathBuf;
use std::process::Command;

use granular_damper::config::Design;
use granular_damper::run::Progress;
use granular_damper::studies::convergence::{
    cycle_counts, disc_curve, log_log_slope, measure, recommend, ConvergenceSettings, DiscCurve,
    ShortRun, StatCurve, StatPoint, Verdict,
};

/// The paper scene at 30 Hz, 3 m/s with 100 grains in a box shortened in proportion (0.1 m for
/// 100 of the preset's 1000 grains per metre).
fn tiny(cycles_skip: usize, cycles_avg: usize) -> Design {
    let mut d = common::paper_design(30.0, 3.0, 100);
    d.damper.box_length = 0.1;
    d.run.cycles_skip = cycles_skip;
    d.run.cycles_avg = cycles_avg;
    d
}

fn quiet(_: &str) -> Box<dyn Progress> {
    Box::new(())
}

#[test]
fn curves_on_a_tiny_scene() {
    let design = tiny(10, 16);
    let settings = ConvergenceSettings {
        steps_per_contact: vec![20.0, 50.0, 100.0],
        short_cycles: Some(8),
        ..ConvergenceSettings::default()
    };
    let c = measure(&design, &settings, &mut quiet).expect("tiny scene runs");
    // (a) one long run of 10 + 4×16 cycles, points at 4, 8, 16, 32, 64.
    let s = &c.statistical;
    assert_eq!(s.cycles_measured, 64);
    assert_eq!(
        s.points.iter().map(|p| p.cycles).collect::<Vec<_>>(),
        vec![4, 8, 16, 32, 64]
    );
    for p in &s.points {
        assert!(p.rel_error.is_finite() && p.rel_error > 0.0, "{p:?}");
        assert!(p.run_seconds > 0.0);
    }
    // One trajectory's error estimates are themselves noisy (its slope scatters by ±0.5), so the
    // 1/sqrt(n) law is checked on the geometric mean of the errors over four seeds, from 8 cycles
    // on: with 4 cycles the correlation time cannot be estimated and the error comes out low
    // (seen: 1.9 % at 4 cycles against 3.0 % at 8 on this scene).
    let mut log_mean = vec![0.0; s.points.len()];
    let seeds = [1u64, 2, 3, 4];
    for &seed in &seeds {
        let mut d = design.clone();
        d.run.seed = seed;
        let stat_only = ConvergenceSettings {
            steps_per_contact: vec![20.0, 50.0],
            ..settings.clone()
        };
        let curve = measure(&d, &stat_only, &mut quiet)
            .expect("tiny scene runs")
            .statistical;
        for (acc, p) in log_mean.iter_mut().zip(&curve.points) {
            *acc += p.rel_error.ln() / seeds.len() as f64;
        }
    }
    let errors: Vec<(f64, f64)> = s
        .points
        .iter()
        .zip(&log_mean)
        .filter(|(p, _)| p.cycles >= 8)
        .map(|(p, l)| (p.cycles as f64, l.exp()))
        .collect();
    let slope = log_log_slope(&errors).expect("slope from 5 points");
    eprintln!(
        "statistical slope over {} seeds {slope:.3}: {errors:?}",
        seeds.len()
    );
    assert!(
        (-0.8..=-0.2).contains(&slope),
        "error against cycles: log–log slope {slope}"
    );
    // (b) the finest run is the reference, with zero error; the others are finite.
    let d = &c.discretisation;
    assert_eq!(d.points.len(), 3);
    let last = d.points.last().unwrap();
    assert!(last.reference && last.steps_per_contact == 100.0);
    assert_eq!(last.rel_diff, 0.0);
    for p in &d.points[..2] {
        assert!(!p.reference);
        assert!(
            p.rel_diff.is_finite() && p.rel_noise.is_finite() && p.rel_noise > 0.0,
            "{p:?}"
        );
        assert!(p.energy_balance_rel_error.is_finite());
        assert!(p.wall_seconds > 0.0);
    }
    // The energy balance closes better at finer steps.
    assert!(d.points[0].energy_balance_rel_error > d.points[2].energy_balance_rel_error);
    // The recommendation is consistent with the curves.
    if let Verdict::Found(r) = &c.recommendation {
        assert!(r.stat_error < c.tolerance && r.disc_error < c.tolerance);
    }
}

fn stat(errors: &[(usize, f64)]) -> StatCurve {
    StatCurve {
        steps_per_contact: 50.0,
        cycles_skip: 10,
        cycles_measured: errors.last().map_or(0, |e| e.0),
        wall_seconds: 1.0,
        seconds_per_cycle: 0.01,
        points: errors
            .iter()
            .map(|&(n, e)| StatPoint {
                cycles: n,
                b: 1.0,
                b_stderr: e,
                rel_error: e,
                run_seconds: 0.01 * n as f64,
            })
            .collect(),
        slope: None,
        unsteady_reasons: vec![],
    }
}

/// Short runs of 10 + 10 cycles: (steps per contact, b, seconds per cycle).
fn disc(runs: &[(f64, f64, f64)]) -> DiscCurve {
    let runs = runs
        .iter()
        .map(|&(spc, b, spcyc)| ShortRun {
            steps_per_contact: spc,
            dt: 1e-3 / spc,
            b,
            b_stderr: Some(0.001),
            energy_balance_rel_error: 1.0 / spc,
            wall_seconds: 20.0 * spcyc,
            cycles: 20,
        })
        .collect();
    disc_curve(runs, 10, 10)
}

#[test]
fn recommendation_picks_the_cheapest_passing_setting() {
    // Statistical: 4 → 20 %, 8 → 12 %, 16 → 4 % (passes), 32 → 6 % (fails again), 64 → 3 %.
    // From 16 on not every count passes, so 64 is the smallest count from which on all pass.
    let s = stat(&[(4, 0.2), (8, 0.12), (16, 0.04), (32, 0.06), (64, 0.03)]);
    // Given in shuffled order; b_ref = 1.0 at 200. 20 → 10 % (fails), 35 → 4 %, 50 → 1 %, 100 → 0.5 %.
    let d = disc(&[
        (50.0, 0.99, 0.05),
        (200.0, 1.0, 0.2),
        (20.0, 0.9, 0.02),
        (100.0, 1.005, 0.1),
        (35.0, 1.04, 0.035),
    ]);
    assert_eq!(
        d.points
            .iter()
            .map(|p| p.steps_per_contact)
            .collect::<Vec<_>>(),
        vec![20.0, 35.0, 50.0, 100.0, 200.0]
    );
    assert!(d.points[4].reference && d.points[4].rel_diff == 0.0);
    assert!((d.points[0].rel_diff - 0.1).abs() < 1e-12);
    match recommend(&s, &d, 0.05) {
        Verdict::Found(r) => {
            assert_eq!(r.cycles_avg, 64);
            assert_eq!(r.steps_per_contact, 35.0);
            assert!((r.predicted_seconds - (10.0 + 64.0) * 0.035).abs() < 1e-12);
            assert!((r.disc_error - 0.04).abs() < 1e-12);
        }
        v => panic!("expected a recommendation, got {v:?}"),
    }
    // A looser tolerance lets the coarsest setting and fewer cycles pass.
    match recommend(&s, &d, 0.15) {
        Verdict::Found(r) => {
            assert_eq!((r.cycles_avg, r.steps_per_contact), (8, 20.0));
        }
        v => panic!("expected a recommendation, got {v:?}"),
    }
    // Too tight for the statistics: none, with an extrapolated cycle count.
    match recommend(&s, &d, 0.01) {
        Verdict::NoneTested { reason } => assert!(reason.contains("576"), "{reason}"),
        v => panic!("expected none, got {v:?}"),
    }
    // Statistics pass, but only the reference is within 0.1 %: none (the reference is no candidate).
    let s_ok = stat(&[(4, 0.0005), (8, 0.0004)]);
    assert!(matches!(
        recommend(&s_ok, &d, 0.001),
        Verdict::NoneTested { .. }
    ));
    // A difference below the tolerance that is within a large noise is no pass: the bound
    // max(|Δb|/b_ref, 2 × noise) is what counts.
    let noisy = disc_curve(
        [(20.0, 1.01, 0.1), (200.0, 1.0, 0.1)]
            .iter()
            .map(|&(spc, b, se)| ShortRun {
                steps_per_contact: spc,
                dt: 1e-3 / spc,
                b,
                b_stderr: Some(se),
                energy_balance_rel_error: 1e-3,
                wall_seconds: 1.0,
                cycles: 20,
            })
            .collect(),
        10,
        10,
    );
    assert!(noisy.points[0].within_noise);
    assert!((noisy.points[0].error_bound - 2.0 * 0.1 * 2f64.sqrt()).abs() < 1e-12);
    match recommend(&s, &noisy, 0.05) {
        Verdict::NoneTested { reason } => assert!(reason.contains("too noisy"), "{reason}"),
        v => panic!("expected none, got {v:?}"),
    }
}

#[test]
fn cycle_counts_and_slope() {
    assert_eq!(cycle_counts(120), vec![4, 8, 16, 32, 64, 120]);
    assert_eq!(cycle_counts(64), vec![4, 8, 16, 32, 64]);
    assert!(cycle_counts(3).is_empty());
    let pts: Vec<(f64, f64)> = [4.0, 8.0, 16.0, 32.0]
        .iter()
        .map(|&n: &f64| (n, 0.3 / n.sqrt()))
        .collect();
    assert!((log_log_slope(&pts).unwrap() + 0.5).abs() < 1e-12);
    assert_eq!(log_log_slope(&pts[..1]), None);
}

fn out_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("convergence")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn command_writes_chart_table_and_json() {
    let dir = out_dir("cli");
    let toml = common::PAPER_TOML
        .replace("box_length = 1.0 ", "box_length = 0.1 ")
        .replace("count = 1000 ", "count = 60 ");
    assert_ne!(toml, common::PAPER_TOML);
    let design = dir.join("tiny.toml");
    std::fs::write(&design, toml).unwrap();
    let chart_dir = dir.join("chart");
    let args = |json: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_damper"));
        c.arg("convergence").arg(&design);
        c.args([
            "--frequency",
            "30",
            "--velocity-amplitude",
            "3",
            "--cycles-skip",
            "4",
            "--cycles-avg",
            "4",
        ]);
        c.args([
            "--steps-per-contact",
            "20,40",
            "--tolerance",
            "10%",
            "--out",
        ])
        .arg(&chart_dir);
        if json {
            c.arg("--json");
        }
        c.output().unwrap()
    };
    let out = args(false);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("Recommendation:"), "{text}");
    assert!(text.contains("reference"), "{text}");
    for ext in ["png", "svg"] {
        let f = chart_dir.join(format!("convergence.{ext}"));
        let len = std::fs::metadata(&f)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()))
            .len();
        assert!(len > 1000, "{} is {len} bytes", f.display());
    }
    let out = args(true);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["tolerance"], 0.1);
    assert_eq!(v["statistical"]["points"].as_array().unwrap().len(), 3); // 4, 8, 16
    assert_eq!(v["discretisation"]["points"].as_array().unwrap().len(), 2);
    assert!(v["recommendation"]["status"].is_string());
    // A bad tolerance is refused as bad input.
    let bad = Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(["convergence"])
        .arg(&design)
        .args(["--tolerance", "150%"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}
