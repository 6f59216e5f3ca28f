//! The paper reproduction's pipeline on small scenes (README "The paper's figures: `damper
//! figures`"): disk grains, discarding and averaging by time, the dissipation share of deep
//! contacts, the bulk convection metric with its split-half noise, and the constants pooled over
//! frequencies with the error of their scatter.

use granular_damper::config::{parse_design, Overrides};
use granular_damper::core::particles::GrainShape;
use granular_damper::studies::paper::{Branch, LawFits, PaperPoint, Quality};
use granular_damper::studies::paper_checks::{bulk, pooled, Checks};
use granular_damper::studies::sweep::{FieldRecord, PointRecord, Protocol};

/// A small open box of 60 soft disks (the paper's material), shaken at 20 Hz.
fn small(extra_grains: &str, extra_run: &str) -> String {
    format!(
        r#"
[mechanism]
frequency = "20 Hz"
velocity_amplitude = "60 cm/s"
[damper]
box_length = "20 cm"
box_height = "open"
[damper.grains]
count = 60
radius = "1 cm"
density = 1000
material = "paper"
{extra_grains}
[run]
cycles_skip = 10
cycles_avg = 10
{extra_run}
"#
    )
}

#[test]
fn disks_have_the_mass_of_their_thickness() {
    let d = parse_design(
        &small("thickness = \"1 cm\"", ""),
        "t",
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(d.damper.shape, GrainShape::Disk { thickness: 0.01 });
    // ⟨m⟩ = ρ t ⟨π R²⟩ = ρ t π R² (1 + s²/3), s = 0.1 by default.
    let expected = 1000.0 * 0.01 * std::f64::consts::PI * 1e-4 * (1.0 + 0.01 / 3.0);
    let m = d.damper.mean_grain_mass();
    assert!((m / expected - 1.0).abs() < 1e-12, "{m} vs {expected}");
    // Spheres of the same radius and density: (4/3) π R³ ρ (1 + s²).
    let s = parse_design(&small("", ""), "s", &Overrides::default()).unwrap();
    let sphere = 4.0 / 3.0 * std::f64::consts::PI * 1e-6 * 1000.0 * 1.01;
    assert!((s.damper.mean_grain_mass() / sphere - 1.0).abs() < 1e-12);
}

#[test]
fn a_bad_thickness_is_refused_by_name() {
    let e = parse_design(
        &small("thickness = \"-1 cm\"", ""),
        "t",
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("thickness"), "{e}");
}

#[test]
fn skip_and_average_times_set_the_cycles_at_each_frequency() {
    // 2 s at 20 Hz is 40 cycles (more than cycles_skip = 10); 0.2 s is 4 (fewer than 10).
    let d = parse_design(
        &small("", "skip_time = \"2 s\"\navg_time = \"0.2 s\""),
        "t",
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(d.run.cycles_skip, 40);
    assert_eq!(d.run.cycles_avg, 10);
    let e = parse_design(
        &small("", "skip_time = \"0 s\""),
        "t",
        &Overrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("skip_time"), "{e}");
}

#[test]
fn deep_contact_shares_are_ordered_and_vanish_for_stiff_grains() {
    use granular_damper::run::plan;
    // The paper's soft disks at 60 cm/s: the bed's weight presses the floor contacts past 0.1 R.
    let soft = parse_design(
        &small("thickness = \"1 cm\"", ""),
        "soft",
        &Overrides::default(),
    )
    .unwrap();
    let out = plan(&soft).unwrap().run(None, &mut ()).unwrap();
    let f = granular_damper::run::Figures::of(&out);
    let (a, b) = (
        f.dissipation_share_beyond_0_1r.unwrap(),
        f.dissipation_share_beyond_0_3r.unwrap(),
    );
    println!("soft: ξ/R = {:?}, shares {a} {b}", f.max_overlap_ratio);
    assert!((0.0..=1.0).contains(&a) && b <= a, "{a} {b}");
    // The deep tally sees contacts beyond 0.1 R only: with none, it is zero.
    if f.max_overlap_ratio.unwrap() < 0.1 {
        assert_eq!(a, 0.0);
    } else {
        assert!(a > 0.0);
    }
    // Glass grains compress by far less than 0.1 R here: nothing is deep.
    let stiff = parse_design(
        &small("thickness = \"1 cm\"", "").replace("material = \"paper\"", "material = \"glass\""),
        "stiff",
        &Overrides::default(),
    )
    .unwrap();
    let out = plan(&stiff).unwrap().run(None, &mut ()).unwrap();
    let f = granular_damper::run::Figures::of(&out);
    assert!(f.max_overlap_ratio.unwrap() < 0.1);
    assert_eq!(f.dissipation_share_beyond_0_1r, Some(0.0));
    assert_eq!(f.dissipation_share_beyond_0_3r, Some(0.0));
}

/// A results line holding only what the bulk metric reads.
fn line_with_field(field: FieldRecord, grains: usize, radius: f64) -> PointRecord {
    let mut v: serde_json::Value = serde_json::json!({
        "sweep": "t", "protocol": "fast", "frequency": 20.0, "velocity_amplitude": 1.0,
        "seed": 1, "amplitude": 0.008, "gamma": 12.8, "status": "ok", "error": null,
        "b": 1.0, "b_stderr": null, "b_box_frame": null, "power_contacts": null,
        "power_contacts_stderr": null, "power_walls": null, "energy_balance_rel_error": null,
        "steady": true, "max_overlap_ratio": 0.1, "max_convective_speed": null,
        "grains": grains, "dt": null, "steps": null, "cycles_skip": 1, "cycles_avg": 1,
        "started_from": null, "wall_seconds": 0.0, "design_hash": "x", "version": "x",
        "radius": radius, "box_length": 1.0
    });
    v["velocity_field"] = serde_json::to_value(field).unwrap();
    serde_json::from_value(v).unwrap()
}

#[test]
fn the_bulk_metric_reads_two_mirror_rolls_and_their_noise() {
    // 10 columns × 10 rows over 1 m × 1 m; the resting bed of 200 grains of R = 5 cm is
    // N π R² / (0.82 L) = 1.92 m, so every row lies in the bulk (below 0.8 h0 = 1.53 m).
    // Up at 4 cm/s in the wall columns, down at 2 cm/s in the four centre columns: roll speed
    // ½ (4 − (−2)) = 3 cm/s on both sides, mirror asymmetry 0.
    let (c, rows) = (10, 10);
    let vy_of = |col: usize, up: f64| match col {
        0 | 9 => up,
        3..=6 => -2.0e-2,
        _ => 0.0,
    };
    let field = |up: f64| -> Vec<Option<f64>> {
        (0..rows)
            .flat_map(|_| (0..c).map(move |col| Some(vy_of(col, up))))
            .collect()
    };
    let zeros = vec![Some(0.0); c * rows];
    let f = FieldRecord {
        columns: c,
        rows,
        length: 1.0,
        height: 1.0,
        vx: zeros.clone(),
        vy: field(4.0e-2),
        // The halves: 5 and 3 cm/s up at the walls, whose difference is the noise.
        halves: Some([[zeros.clone(), field(5.0e-2)], [zeros, field(3.0e-2)]]),
    };
    let b = bulk(&line_with_field(f, 200, 0.05)).unwrap();
    assert!((b.roll - 0.03).abs() < 1e-12, "{}", b.roll);
    assert!(b.symmetry.unwrap().abs() < 1e-12);
    // Halves: rolls of 3.5 and 2.5 cm/s, noise ½ |3.5 − 2.5| = 0.5 cm/s.
    assert!((b.roll_noise.unwrap() - 0.005).abs() < 1e-12);
    assert_eq!(b.cells, c * rows);
}

fn point(f: f64, v: f64, b: f64) -> PaperPoint {
    PaperPoint {
        index: 0,
        protocol: Protocol::Fast,
        frequency: f,
        velocity_amplitude: v,
        amplitude: v / (std::f64::consts::TAU * f),
        gamma: v * std::f64::consts::TAU * f / 9.81,
        gravity: 9.81,
        box_length: 1.0,
        radius: 0.037,
        b: Some(b),
        b_stderr: None,
        v_max: None,
        quality: Quality::Good,
    }
}

#[test]
fn pooled_constants_carry_the_scatter_between_frequencies() {
    // b = C g/(Aω) exactly at each frequency, C = 0.3 at 10 Hz and 0.6 at 40 Hz: per frequency
    // the constants and slopes −1; pooled the geometric mean √(0.18) with the standard error
    // of the mean of ln C over two frequencies: sd(ln 0.3, ln 0.6)/√2 = ln 2 /2 (relative).
    let mut pts = Vec::new();
    for (f, c) in [(10.0, 0.3), (40.0, 0.6)] {
        for v in [1.0, 2.0, 4.0] {
            pts.push(point(f, v, c * 9.81 / v));
        }
    }
    let laws = LawFits {
        c_l: None,
        c_g: None,
        split_u: None,
        branch: vec![Branch::Fluid; pts.len()],
        onset_used: (0.0, "test"),
    };
    let p = pooled(&pts, &laws, Branch::Fluid).unwrap();
    assert_eq!(p.per_frequency.len(), 2);
    assert!((p.per_frequency[0].value - 0.3).abs() < 1e-12);
    assert!((p.per_frequency[1].slope.unwrap() + 1.0).abs() < 1e-12);
    let gm = (0.3f64 * 0.6).sqrt();
    assert!((p.value - gm).abs() < 1e-12);
    let rel = 2f64.ln() / 2.0;
    assert!((p.stderr.unwrap() / p.value - rel).abs() < 1e-12);
    // No gas points: nothing pooled.
    assert!(pooled(&pts, &laws, Branch::Gas).is_none());
    let _: Option<Checks> = None;
}

/// A results line with `b` at `(f, Aω)` (fast cooling, Γ from `g` = 9.81), and `seeds` per-seed
/// `b` where given.
fn line(sweep: &str, f: f64, v: f64, b: Option<f64>, steady: bool, seeds: &[f64]) -> PointRecord {
    let w = std::f64::consts::TAU * f;
    let mut j = serde_json::json!({
        "sweep": sweep, "protocol": "fast", "frequency": f, "velocity_amplitude": v,
        "seed": 1, "amplitude": v / w, "gamma": v * w / 9.81,
        "status": if b.is_some() { "ok" } else { "failed" },
        "error": if b.is_some() { None } else { Some("overlap above 1.9 R. Stiffer grains") },
        "b": b, "b_stderr": null, "b_box_frame": null, "power_contacts": null,
        "power_contacts_stderr": null, "power_walls": null, "energy_balance_rel_error": null,
        "steady": b.map(|_| steady), "max_overlap_ratio": 0.2, "max_convective_speed": null,
        "grains": 100, "dt": null, "steps": null, "cycles_skip": 1, "cycles_avg": 1,
        "started_from": null, "wall_seconds": 0.0, "design_hash": "x", "version": "x",
        "radius": 0.037, "box_length": 1.0
    });
    if !seeds.is_empty() {
        j["seeds"] = seeds.len().into();
        j["b_per_seed"] = serde_json::to_value(seeds).unwrap();
    }
    serde_json::from_value(j).unwrap()
}

#[test]
fn a_candidate_on_the_papers_laws_has_no_misfit_and_failures_are_counted() {
    use granular_damper::studies::paper_scenes::{candidates, PAPER_B_MIN, PAPER_C_G, PAPER_C_L};
    // On the grid 1, 2 (fluid), 6.6 (the minimum), 15, 30 m/s (gas) at 20 Hz: b on the paper's
    // laws, with the minimum point at the paper's 0.67 1/s: C_l, C_g, the lowest b and its Aω
    // all as the paper's, misfit 0 (of 4). A second candidate with b twice the first's
    // everywhere and its gas points failed: C_l 0.9 (ln 2), the lowest b 1.34 at 6.6 (ln 2, 0):
    // misfit sqrt((2 ln²2)/3), of 3 terms; 2 failures, 0 up to the minimum.
    let g = 9.81;
    let law = |v: f64| {
        if v < 6.0 {
            PAPER_C_L * g / v
        } else if v < 7.0 {
            PAPER_B_MIN
        } else {
            PAPER_C_G * v / 1.0
        }
    };
    let grid = [1.0, 2.0, 6.6, 15.0, 30.0];
    let mut recs = Vec::new();
    for v in grid {
        recs.push(line("exact", 20.0, v, Some(law(v)), true, &[]));
        let b2 = (v < 7.0).then(|| 2.0 * law(v));
        recs.push(line("double", 20.0, v, b2, true, &[]));
    }
    let c = candidates(&recs, &[], "chosen", g);
    assert_eq!(c.len(), 2);
    assert_eq!(c[0].name, "exact");
    let (m, n) = c[0].misfit.unwrap();
    assert!(m < 1e-12 && n == 4, "{m} {n}");
    assert!((c[0].c_l.unwrap().value - PAPER_C_L).abs() < 1e-12);
    assert!(c[0].lowest.unwrap().bracketed);
    assert_eq!(c[1].name, "double");
    assert_eq!(c[1].failed, (2, 0));
    assert!(c[1].c_g.is_none());
    let (m, n) = c[1].misfit.unwrap();
    let want = (2.0 * 2f64.ln().powi(2) / 3.0).sqrt();
    assert!((m - want).abs() < 1e-12 && n == 3, "{m} {n}");
    assert!(
        !c[1].lowest.unwrap().bracketed,
        "the last point that ran is the grid's end"
    );
    // The main results' points on the same grid enter as the chosen scene.
    let main = vec![line("paper-fast", 20.0, 2.0, Some(law(2.0)), true, &[])];
    let c = candidates(&recs, &main, "chosen", g);
    assert!(c.iter().any(|c| c.name == "chosen" && c.ran == 1));
}

#[test]
fn the_glassy_scatter_is_the_seed_spread_on_each_side_of_the_glass_line() {
    use granular_damper::studies::paper_glass::{seed_spreads, sides};
    // Fast points with four seeds: at 5 Hz, Aω = 0.2 m/s is Γ = 0.64 (below), 0.5 m/s Γ = 1.6.
    // Below, b = 1, e, 1, e: sd of ln b = sd(0, 1, 0, 1) = sqrt(1/3); above, all 2: spread 0.
    // Slow chains, one line per seed (the same key twice): b 3 and 3 below: spread 0.
    let e = 1f64.exp();
    let mut recs = vec![
        line("glass-fast", 5.0, 0.2, Some(1.8), true, &[1.0, e, 1.0, e]),
        line("glass-fast", 5.0, 0.5, Some(2.0), true, &[2.0; 4]),
    ];
    for s in 0..2 {
        let mut r = line("glass-slow", 5.0, 0.2, Some(3.0), s == 0, &[]);
        r.protocol = Protocol::Slow;
        recs.push(r);
    }
    let sp = seed_spreads(&recs);
    assert_eq!(sp.len(), 3);
    let s = sides(&sp, 1.0);
    // Order: fast below, fast above, slow below, slow above.
    assert!((s[0].rms_spread.unwrap() - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
    assert!(s[1].rms_spread.unwrap().abs() < 1e-12);
    assert_eq!((s[2].n, s[2].unsteady), (1, 1));
    assert!(s[2].rms_spread.unwrap().abs() < 1e-12);
    // One slow line was not steady: no steady point below on the slow side.
    assert!(s[2].rms_spread_steady.is_none());
    assert_eq!(s[0].rms_spread_steady, s[0].rms_spread);
    assert_eq!(s[3].n, 0);
    assert!(s[3].rms_spread.is_none());
}
