//! The paper's fits, figures and report: synthetic results lines with known constants are fitted
//! back, `damper figures` writes every figure and the README, flagged and failed points are
//! counted and not drawn as normal, the calibration file round-trips through
//! `regime::Calibration::parse`, and the quick preset runs end to end (sweep → figures) at
//! reduced size.

mod common;
use common::damper;

use std::path::{Path, PathBuf};

use granular_damper::config::{load_design, Overrides};
use granular_damper::physics::regime::Calibration;
use granular_damper::report::paper_figures::{self, STEMS};
use granular_damper::report::provenance::Provenance;
use granular_damper::studies::paper::{self, Fallback, FitPoints};
use granular_damper::studies::sweep::{read_results, PointRecord};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("damper-figures-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const G: f64 = 9.81;
const L: f64 = 1.0;
const R: f64 = 0.01;
const C_L: f64 = 0.45;
const C_G: f64 = 0.1;

struct Line {
    protocol: &'static str,
    f: f64,
    v: f64,
    b: Option<f64>,
    steady: bool,
    overlap: f64,
    v_max: Option<f64>,
    error: Option<&'static str>,
    field: bool,
}

fn line(l: &Line) -> String {
    let omega = std::f64::consts::TAU * l.f;
    let a = l.v / omega;
    let mut j = serde_json::json!({
        "sweep": "synthetic", "protocol": l.protocol, "frequency": l.f,
        "velocity_amplitude": l.v, "seed": 1, "amplitude": a, "gamma": a * omega * omega / G,
        "status": if l.error.is_some() { "failed" } else { "ok" }, "error": l.error,
        "b": l.b, "b_stderr": l.b.map(|b| 0.01 * b), "steady": l.error.is_none().then_some(l.steady),
        "unsteady_reasons": [], "max_overlap_ratio": l.error.is_none().then_some(l.overlap),
        "max_convective_speed": l.v_max, "grains": 1000, "dt": 1e-5, "steps": 100000,
        "cycles_skip": 30, "cycles_avg": 30, "started_from": null, "wall_seconds": 2.5,
        "design_hash": "0", "version": "test", "box_length": L, "radius": R,
    });
    if l.field {
        let (c, r) = (4, 3);
        j["velocity_field"] = serde_json::json!({
            "columns": c, "rows": r, "length": L, "height": 0.6,
            "vx": (0..c * r).map(|k| if k == 5 { None } else { Some(0.1 * (k as f64 - 5.0)) }).collect::<Vec<_>>(),
            "vy": (0..c * r).map(|k| if k == 5 { None } else { Some(0.05) }).collect::<Vec<_>>(),
        });
    }
    serde_json::to_string(&j).unwrap()
}

fn ok(protocol: &'static str, f: f64, v: f64, b: f64) -> Line {
    Line {
        protocol,
        f,
        v,
        b: Some(b),
        steady: true,
        overlap: 0.05,
        v_max: Some(if v < 0.6 { 0.02 * v } else { 0.5 * v }),
        error: None,
        field: false,
    }
}

/// The law with ±3 % alternating "noise".
fn law(v: f64, k: usize) -> f64 {
    let noise = if k.is_multiple_of(2) { 1.03 } else { 0.97 };
    noise
        * if v < 2.1 * (L * G).sqrt() {
            C_L * G / v
        } else {
            C_G * v / L
        }
}

/// Synthetic results: fluid and gas branches at 10 and 20 Hz (fast) and 20 Hz (slow), solid
/// points below the onset, a glassy point, an unsteady outlier, an overlapping one, a failed one,
/// and the 20 Hz fields of Fig. 1 (one point failed).
fn synthetic() -> Vec<String> {
    let mut out = vec![];
    let mut k = 0;
    for (protocol, f) in [("fast", 10.0), ("fast", 20.0), ("slow", 20.0)] {
        for v in [0.3, 0.4, 0.8, 1.2, 1.8, 2.7, 4.0, 9.0, 13.0, 20.0, 30.0] {
            k += 1;
            let b = if v < 0.6 { 30.0 } else { law(v, k) };
            out.push(line(&ok(protocol, f, v, b)));
        }
    }
    // Glassy: Γ < 1 above the onset, b off the law (must not be fitted).
    out.push(line(&ok("fast", 1.0, 1.0, 40.0)));
    // Unsteady outlier in the fluid range.
    out.push(line(&Line {
        steady: false,
        ..ok("fast", 40.0, 1.5, 50.0)
    }));
    // Steady but overlapping: fitted in the headline fit, not in the strict one.
    out.push(line(&Line {
        overlap: 0.5,
        ..ok("fast", 40.0, 2.0, law(2.0, 0))
    }));
    // Failed.
    out.push(line(&Line {
        b: None,
        error: Some("unstable: compression 1.2 R of grain 17 at step 900 (soft grains)"),
        ..ok("fast", 20.0, 19.0, 0.0)
    }));
    // Fields of Fig. 1 at 20 Hz (6, 1, 0.15 m/s; 12.5 m/s absent).
    for v in [6.0, 1.0, 0.15] {
        out.push(line(&Line {
            field: true,
            ..ok("fast", 20.0, v, law(v.max(0.6), 1))
        }));
    }
    out
}

fn records(lines: &[String]) -> Vec<PointRecord> {
    lines
        .iter()
        .map(|l| serde_json::from_str(l).expect("a results line"))
        .collect()
}

#[test]
fn fits_recover_the_constants_of_synthetic_results() {
    let recs = records(&synthetic());
    let pts = paper::paper_points(&recs, Fallback::default()).unwrap();
    let prior = Calibration::embedded();
    let n = paper::derive(&recs, &pts, prior);
    let cl = n.laws.c_l.expect("C_l fitted");
    let cg = n.laws.c_g.expect("C_g fitted");
    assert!((cl.value / C_L - 1.0).abs() < 0.02, "C_l = {cl:?}");
    assert!((cg.value / C_G - 1.0).abs() < 0.02, "C_g = {cg:?}");
    let (e_l, e_g) = (cl.stderr.unwrap(), cg.stderr.unwrap());
    assert!(e_l > 0.0 && e_l < 0.05 * C_L, "{e_l}");
    assert!(e_g > 0.0 && e_g < 0.05 * C_G, "{e_g}");
    // Fluid: 5 per series × 3 series + the overlapping 40 Hz point (the 20 Hz field points at
    // 1 and 6 m/s too) — the glassy, unsteady and solid ones are out.
    assert_eq!(cl.n, 15 + 1 + 1 + 1, "{cl:?}");
    assert_eq!(cg.n, 12, "{cg:?}");
    let (m, me) = n.laws.minimum().unwrap();
    assert!((m - (C_L / C_G).sqrt()).abs() < 0.05, "minimum {m}");
    assert!(me.unwrap() > 0.0);
    let split = n.laws.split_u.unwrap();
    assert!(
        split > 4.0 / (L * G).sqrt() && split < 9.0 / (L * G).sqrt(),
        "{split}"
    );
    // The strict fit leaves the overlapping point out.
    assert_eq!(n.laws_strict.c_l.unwrap().n, cl.n - 1);
    // Onset: bracketed between 0.4 and 0.8 m/s at every frequency with V.
    let o = n.onset.as_ref().expect("onset");
    assert!((o.value - (0.4f64 * 0.8).sqrt()).abs() < 1e-9, "{o:?}");
    assert!(o.stderr > 0.0);
    assert!((o.k_cr - o.value / (R * G).sqrt()).abs() < 1e-9);
    // Fast and slow at 20 Hz agree exactly on the same grid except for the noise pattern.
    let sc = n.scatter;
    assert!(sc.fast_vs_slow_above.is_some());
    assert_eq!(n.counts.failed, 1);
    assert_eq!(n.counts.unsteady, 1);
    assert_eq!(n.counts.overlapping, 1);
    // Policy: unsteady never admitted.
    let unsteady = pts
        .iter()
        .find(|p| p.frequency == 40.0 && p.velocity_amplitude == 1.5)
        .unwrap();
    assert!(!FitPoints::Steady.admits(unsteady));
}

#[test]
fn one_branch_only_gives_the_other_constant_as_not_measured() {
    let lines: Vec<String> = [0.8, 1.2, 1.8, 2.7, 4.0]
        .iter()
        .enumerate()
        .map(|(k, &v)| line(&ok("fast", 20.0, v, law(v, k))))
        .collect();
    let recs = records(&lines);
    let pts = paper::paper_points(&recs, Fallback::default()).unwrap();
    let n = paper::derive(&recs, &pts, Calibration::embedded());
    assert!((n.laws.c_l.unwrap().value / C_L - 1.0).abs() < 0.03);
    assert!(n.laws.c_g.is_none());
    assert!(n.laws.minimum().is_none());
}

#[test]
fn lines_without_geometry_need_the_fallback() {
    let mut v: serde_json::Value =
        serde_json::from_str(&line(&ok("fast", 20.0, 1.0, 1.0))).unwrap();
    v.as_object_mut().unwrap().remove("box_length");
    let r: PointRecord = serde_json::from_value(v).unwrap();
    let err = paper::paper_points(std::slice::from_ref(&r), Fallback::default()).unwrap_err();
    assert!(err.to_string().contains("--box-length"), "{err}");
    let p = paper::paper_points(
        &[r],
        Fallback {
            box_length: Some(1.0),
            radius: None,
        },
    )
    .unwrap();
    assert_eq!(p[0].box_length, 1.0);
}

#[test]
fn flagged_and_failed_points_are_counted_not_drawn_as_normal() {
    let recs = records(&synthetic());
    let pts = paper::paper_points(&recs, Fallback::default()).unwrap();
    let n = paper::derive(&recs, &pts, Calibration::embedded());
    let c = paper_figures::b_vs_velocity(&pts, &n);
    assert!(
        c.title.contains("2 flagged") && c.title.contains("1 failed"),
        "{}",
        c.title
    );
    let normal: usize = c
        .series
        .iter()
        .filter(|s| s.name.contains("Hz"))
        .map(|s| s.points.len())
        .sum();
    let good = pts.iter().filter(|p| p.good()).count();
    assert_eq!(normal, good);
    let grey: Vec<_> = c
        .series
        .iter()
        .filter(|s| s.color == Some(paper_figures::FLAGGED))
        .collect();
    assert_eq!(grey.len(), 2);
    assert!(grey.iter().any(|s| s.name.contains("not steady (1)")));
    assert!(grey
        .iter()
        .any(|s| s.name.contains("overlap") && s.name.contains("(1)")));
    assert!(grey.iter().all(|s| !s.filled));
    // Fig. 1: the failed point and the missing one say why.
    let p = paper_figures::velocity_fields(&recs);
    assert_eq!(p.fields.len(), 5);
    assert!(
        p.fields[0].title.contains("not available, overlap"),
        "{}",
        p.fields[0].title
    );
    assert!(
        p.fields[1]
            .title
            .contains("not available, not in the results"),
        "{}",
        p.fields[1].title
    );
    assert_eq!(p.fields[2].arrows.len(), 11, "one empty cell left out");
}

fn assert_figures(out: &Path) -> String {
    for stem in STEMS {
        for ext in ["png", "svg"] {
            let p = out.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} missing or empty", p.display());
        }
    }
    std::fs::read_to_string(out.join("README.md")).expect("README written")
}

#[test]
fn figures_command_writes_every_figure_the_readme_and_a_calibration_that_parses() {
    let dir = scratch("cli");
    let results = dir.join("synthetic.jsonl");
    std::fs::write(&results, synthetic().join("\n") + "\n").unwrap();
    let out = dir.join("report");
    let cal = dir.join("cal/calibration.toml");
    let (code, stdout, stderr) = damper(&[
        "figures",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--calibration",
        cal.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("C_l = 0.4"), "{stdout}");
    let readme = assert_figures(&out);
    // The README names what made it: this build, the base design, the calibration (issue 16).
    let paper = load_design(&root().join("designs/paper.toml"), &Overrides::default()).unwrap();
    assert_eq!(
        Provenance::find(&readme),
        Some(Provenance::of("designs/paper.toml", &paper)),
        "{readme}"
    );
    for needle in [
        "| quantity | paper | ours |",
        "| C_l in b = C_l g/(Aω)",
        "| C_g in b = C_g Aω/L",
        "in units of √(L g) | 2.1 |",
        "onset of convection",
        "rms ln(b_fast / b_slow), Γ < 1",
        "1 failed",
        "1 not steady",
        "damper figures",
        "## Discussion",
        "our choice",
        "Σ wall_seconds",
        "not available: not in the results",
    ] {
        assert!(
            readme.contains(needle),
            "README lacks {needle:?}:\n{readme}"
        );
    }
    // Fast-vs-slow below Γ = 1 has no slow data here: "not measured", not a number.
    assert!(readme.contains("| rms ln(b_fast / b_slow), Γ < 1 | large: fast-cooling b scatters strongly (glass) | not measured |"), "{readme}");
    // The calibration round-trips through the parser regime.rs uses.
    let text = std::fs::read_to_string(&cal).unwrap();
    let c = Calibration::parse(&text).expect("our calibration parses");
    assert!((c.c_l.value / C_L - 1.0).abs() < 0.02, "{text}");
    assert!((c.c_g.value / C_G - 1.0).abs() < 0.02, "{text}");
    assert!(c.c_l.rel_uncertainty > 0.0 && c.c_l.rel_uncertainty < 0.05);
    assert!(c.source.starts_with("our sweeps: "), "{}", c.source);
    assert!(c.source.contains("synthetic.jsonl"));
    assert!(c.k_cr.source.contains("onset of V"));
    assert_eq!(
        c.glass_gamma.value,
        Calibration::embedded().glass_gamma.value
    );
    assert!(c
        .glass_gamma
        .source
        .starts_with("not measured in our sweeps; kept: "));
    // The pure function gives the same text's values.
    let recs = records(&synthetic());
    let pts = paper::paper_points(&recs, Fallback::default()).unwrap();
    let n = paper::derive(&recs, &pts, Calibration::embedded());
    // The constants pooled over frequencies, their error from the scatter between them, as the
    // command writes them (the headline fit where a branch has fewer than 2 frequencies).
    let checks = granular_damper::studies::paper_checks::checks(&recs, &pts, &n.laws);
    let pc = [
        checks.c_l.as_ref().and_then(|p| p.constant()),
        checks.c_g.as_ref().and_then(|p| p.constant()),
    ];
    let again = Calibration::parse(&paper::calibration_toml(
        &n,
        pc,
        Calibration::embedded(),
        &["x".into()],
    ))
    .unwrap();
    assert!((again.c_g.value - c.c_g.value).abs() < 1e-6);
    assert!((again.c_l.value - c.c_l.value).abs() < 1e-6);
    if let Some(p) = pc[0] {
        assert!((again.c_l.rel_uncertainty - p.rel).abs() < 1e-6);
        assert!(
            again.c_l.source.contains("pooled over"),
            "{}",
            again.c_l.source
        );
    }
    // A missing results file is bad input.
    let (code, _, stderr) = damper(&[
        "figures",
        dir.join("nope.jsonl").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn quick_preset_runs_end_to_end_and_b_falls_then_rises() {
    let dir = scratch("quick");
    // The quick preset (designs/sweeps/quick.toml) at reduced size: 5 amplitudes, 20 + 20 cycles,
    // with the velocity field sampled.
    let sweep = dir.join("quick-small.toml");
    std::fs::write(
        &sweep,
        format!(
            r#"base = "{}"
protocol = "fast"
frequencies = [20]
velocity_amplitudes = ["25 cm/s", "40 cm/s", "100 cm/s", "160 cm/s", "250 cm/s"]
output = "quick-small.jsonl"
[overrides]
grains = 150
box_length = "30 cm"
box_height = "40 cm"
cycles_skip = 20
cycles_avg = 20
velocity_field = [6, 8]
"#,
            root().join("designs/paper-spheres.toml").display()
        ),
    )
    .unwrap();
    let (code, _, stderr) = damper(&["sweep", sweep.to_str().unwrap(), "--jobs", "2"]);
    assert_eq!(code, 0, "{stderr}");
    let results = dir.join("quick-small.jsonl");
    let recs = read_results(&results).unwrap().records;
    assert_eq!(recs.len(), 5);
    assert!(recs
        .iter()
        .all(|r| r.velocity_field.is_some() && r.box_length == Some(0.3)));
    let b = |v: f64| {
        recs.iter()
            .find(|r| (r.velocity_amplitude - v).abs() < 1e-9)
            .and_then(|r| r.figures.b)
            .expect("point measured")
    };
    let table: Vec<String> = recs
        .iter()
        .map(|r| format!("{}: {:?}", r.velocity_amplitude, r.figures.b))
        .collect();
    assert!(
        b(0.25) > b(0.4) && b(0.4) > b(1.0),
        "fluid: b falls with Aω: {table:?}"
    );
    assert!(
        b(2.5) > b(1.6) && b(1.6) > b(1.0),
        "gas: b rises with Aω: {table:?}"
    );
    let out = dir.join("report");
    let (code, stdout, stderr) = damper(&[
        "figures",
        results.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("5 points"), "{stdout}");
    let readme = assert_figures(&out);
    assert!(readme.contains("quick-small"), "{readme}");
}
