//! `damper response` (README "damper response"): the JSON keys and their errors, bad input
//! refused with exit 2 naming the field, the value and what is allowed, seed ensembles, and
//! grains riding a slow vertical mode adding their mass and no damping in 2D and 3D.

use std::process::Command;

use granular_damper::config::{load_design, parse_design, Overrides};
use granular_damper::report::provenance::Provenance;
use granular_damper::run::coupled::coupled_response;

fn damper(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(args)
        .output()
        .expect("damper runs")
}

fn design(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("mode.toml");
    std::fs::write(
        &path,
        format!(
            r#"
name = "mode"
[mechanism]
frequency = "10 Hz"
amplitude = "5 mm"
direction = "vertical"
modal_mass = "2 kg"
[damper]
box_length = "10 cm"
box_height = "10 cm"
[damper.grains]
count = 10
radius = "1 cm"
material = "paper"
[run]
initial_speed = "0.1 m/s"
[response]
frequencies = 3
settle_cycles = 2
measure_cycles = 2
ringdown_cycles = 4
{extra}
"#
        ),
    )
    .unwrap();
    path
}

#[test]
fn json_has_every_key_with_its_error_and_the_ringdown() {
    let dir = std::env::temp_dir().join(format!("damper-response-test-{}", std::process::id()));
    let path = design(&dir, "");
    let out_dir = dir.join("out");
    let o = damper(&[
        "response",
        path.to_str().unwrap(),
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "frequencies",
        "amplitude_with",
        "amplitude_without",
        "peak_reduction",
        "loss_factor",
        "added_mass",
        "amplitude_drift",
        "amplitude_predicted",
    ] {
        assert!(!j[key].is_null(), "{key} missing");
        if key == "frequencies" {
            continue; // set, not measured
        }
        let err = format!("{key}_stderr");
        assert!(!j[err.as_str()].is_null(), "{err} missing");
    }
    assert_eq!(j["frequencies"].as_array().unwrap().len(), 3);
    let rd = &j["ringdown"];
    assert!(rd["time"].as_array().unwrap().len() > 4 * 32 - 2);
    assert!(["linear", "exponential"].contains(&rd["better_fit"].as_str().unwrap()));
    // Without the damper the amplitude is the analytic one: F = 2 ζ_s k A drives it to A = 5 mm
    // at f_n (the middle frequency).
    let without = j["amplitude_without"][1].as_f64().unwrap();
    assert!((without / 0.005 - 1.0).abs() < 1e-9, "{without}");
    let pr = j["peak_reduction"].as_f64().unwrap();
    assert!(pr.is_finite() && pr > 0.0);
    // Two settling cycles, as given, leave exp(−2π · 0.02 · 2) = 78 % of a step's transient in
    // the bare mode, and the report says so.
    assert_eq!(j["settle_cycles"], 2);
    let left = j["transient_left"].as_f64().unwrap();
    assert!(
        (left - (-std::f64::consts::TAU * 0.02 * 2.0).exp()).abs() < 1e-12,
        "{left}"
    );
    let md = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(
        md.contains("Short settling: 2 cycles a frequency leave 78 %"),
        "{md}"
    );
    // The report names what made it, on a line of its own that reads back.
    let made_with = Provenance::find(&md).expect("report.md has a provenance line");
    let loaded = load_design(&path, &Overrides::default()).unwrap();
    assert_eq!(made_with, Provenance::of(&loaded.name, &loaded), "{md}");
    for f in [
        "frf.png",
        "frf.svg",
        "ringdown.png",
        "ringdown.svg",
        "report.md",
        "response.json",
    ] {
        assert!(out_dir.join(f).exists(), "{f} not written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_refused_with_exit_2() {
    let dir = std::env::temp_dir().join(format!("damper-response-bad-{}", std::process::id()));
    for (extra, field, allowed) in [
        ("modal_damping = 1.5", "response.modal_damping", "[0, 1)"),
        ("band = 0", "response.band", "(0, 0.9)"),
        ("force = \"2 kg\"", "response.force", "N"),
    ] {
        let path = design(&dir, extra);
        let o = damper(&["response", path.to_str().unwrap(), "--out", "/tmp/x-unused"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra}: {err}");
        assert!(
            err.contains(field) && err.contains(allowed),
            "{extra}: {err}"
        );
    }
    // frequencies = 1 is below the allowed 3.
    let path = design(&dir, "").with_file_name("mode.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("frequencies = 3", "frequencies = 1");
    std::fs::write(&path, text).unwrap();
    let o = damper(&["response", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("response.frequencies") && err.contains("3 to 101"),
        "{err}"
    );
    // Without a modal mass there is no mode.
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("modal_mass = \"2 kg\"", "")
        .replace("frequencies = 1", "frequencies = 3");
    std::fs::write(&path, text).unwrap();
    let o = damper(&["response", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("mechanism.modal_mass"), "{err}");
    // Zero threads.
    let path = design(&dir, "");
    let o = damper(&["response", path.to_str().unwrap(), "--threads", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("run.threads") && err.contains("--threads"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn seed_ensembles_state_the_seed_spread_in_every_error() {
    let dir = std::env::temp_dir().join(format!("damper-response-seeds-{}", std::process::id()));
    let path = design(&dir, "");
    let run = |seeds: &str| -> serde_json::Value {
        let out = dir.join(format!("out{seeds}"));
        let o = damper(&[
            "response",
            path.to_str().unwrap(),
            "--json",
            "--seeds",
            seeds,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let one = run("1");
    let three = run("3");
    assert_eq!(one["seeds"], serde_json::json!([1]));
    assert_eq!(three["seeds"], serde_json::json!([1, 2, 3]));
    let per: Vec<f64> = three["peak_reduction_per_seed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(per.len(), 3);
    // The same seed gives the same bed: the ensemble's first seed is the one-seed run.
    assert_eq!(per[0], one["peak_reduction"].as_f64().unwrap());
    // The mean is the seeds' mean; its error covers the seeds' spread, t-scaled (t(2) at 68 %
    // = 1.32), and is at least that part.
    let mean = per.iter().sum::<f64>() / 3.0;
    assert!((three["peak_reduction"].as_f64().unwrap() - mean).abs() < 1e-12);
    let s = (per.iter().map(|q| (q - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let seeds_part = three["peak_reduction_stderr_seeds"].as_f64().unwrap();
    assert!(
        (seeds_part / (s / 3f64.sqrt()) - 1.32).abs() < 0.01,
        "{seeds_part} vs s/√3 = {}",
        s / 3f64.sqrt()
    );
    assert!(three["peak_reduction_stderr"].as_f64().unwrap() >= seeds_part);
    // Every frequency's amplitude error is at least the within-run errors' combination and the
    // one-seed error is the cycles' only.
    for (k, e) in three["amplitude_with_stderr"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        assert!(e.as_f64().unwrap() > 0.0, "frequency {k}");
    }
    assert_eq!(one["error_source"], "the measured cycles of one bed");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A vertical 10 Hz mode of 2 kg with ζ_s = 0.05 (its transient dies within the 30 settling
/// cycles) driven to Γ = 0.3 (A = 0.75 mm: the floor never lifts the grains), holding 10 grains
/// of radius 1 cm resting on the floor of a 10 cm box (3D: 5 cm deep).
fn riding_design(dimension: u32) -> String {
    let depth = if dimension == 3 {
        "dimension = 3\nbox_width = \"5 cm\""
    } else {
        ""
    };
    format!(
        r#"
name = "riding"
[mechanism]
frequency = "10 Hz"
acceleration = 0.3
direction = "vertical"
modal_mass = "2 kg"
[damper]
box_length = "10 cm"
box_height = "10 cm"
{depth}
[damper.grains]
count = 10
radius = "1 cm"
material = "paper"
[run]
initial_speed = "0.01 m/s"
[response]
modal_damping = 0.05
frequencies = 3
band = 0.1
settle_cycles = 30
measure_cycles = 4
ringdown_cycles = 4
"#
    )
}

#[test]
fn grains_riding_a_slow_vertical_mode_add_their_mass_and_no_damping_in_2d_and_3d() {
    // Below Γ = 1 the bed rides the floor as a rigid mass: the first harmonic of the mode's
    // motion gives an apparent mass equal to the grain mass and the bare mode's loss factor
    // 2 ζ_s f/f_n (the grains dissipate nothing once settled). Measured (2026-12-25): apparent
    // mass / grain mass 1.016–1.022 in the sweep and 1.013–1.043 in the describing points in
    // 2D, 1.004–1.005 and 1.005 in 3D (the bed on its soft contacts is a little more than a
    // rigid mass); loss factor within 0.03 % of the bare one. Tolerances: 6 % and 1 %.
    for dimension in [2, 3] {
        let text = riding_design(dimension);
        let design = parse_design(&text, "riding", &Overrides::default()).unwrap();
        let r =
            coupled_response(&design, |_, _| {}).unwrap_or_else(|e| panic!("{dimension}D: {e}"));
        assert!(r.grain_mass > 0.0);
        let mass = |what: String, m_a: f64| {
            assert!(
                (m_a / r.grain_mass - 1.0).abs() < 0.06,
                "{dimension}D {what}: apparent mass {m_a} kg, grain mass {} kg",
                r.grain_mass
            )
        };
        for s in &r.steady_states {
            mass(format!("at {} Hz", s.frequency), s.added_mass);
            let bare = 2.0 * r.modal_damping * s.frequency / r.natural_frequency;
            assert!(
                (s.loss_factor / bare - 1.0).abs() < 0.01,
                "{dimension}D at {} Hz: loss factor {}, the bare mode's 2 ζ_s f/f_n = {bare}",
                s.frequency,
                s.loss_factor,
            );
        }
        for p in &r.describing {
            mass(
                format!("describing point at {} m", p.amplitude),
                p.added_mass,
            );
        }
    }
}

#[test]
fn the_peak_search_finds_the_peak_a_coarse_grid_misses() {
    // The riding bed on four frequencies 1.33 Hz apart (band 0.2) around a peak 1 Hz wide
    // (2 ζ_s f_n): no swept frequency lies near the loaded resonance. The mode with the grains
    // riding is linear, its peak analytic: F / |k − (M + m_a) ω² + i c ω| at its maximum, with
    // m_a the apparent mass measured at the peak. The search must measure that peak within 2 %
    // (it ends within 1 % of its parabola's vertex; the bed is a little more than a rigid
    // mass), where the grid's largest amplitude is more than 10 % below it. Measured
    // (2026-12-25): one state at 9.870 Hz, 0.002 % below the analytic peak; the grid's largest
    // 32 % below.
    let text = riding_design(2)
        .replace("frequencies = 3", "frequencies = 4")
        .replace("band = 0.1", "band = 0.2");
    let design = parse_design(&text, "riding", &Overrides::default()).unwrap();
    let r = coupled_response(&design, |_, _| {}).unwrap();
    let m = r.modal_mass;
    let w_n = std::f64::consts::TAU * r.natural_frequency;
    let (k, c) = (m * w_n * w_n, 2.0 * r.modal_damping * m * w_n);
    let m_total = m + r.peak.added_mass;
    let analytic = (0..=200_000)
        .map(|i| {
            let w = w_n * (0.8 + 0.4 * i as f64 / 200_000.0);
            r.force / ((k - m_total * w * w).powi(2) + (c * w).powi(2)).sqrt()
        })
        .fold(0.0, f64::max);
    let search = &r.peak_search[0];
    assert!(search.resolved && !search.at_band_edge, "{search:?}");
    // The riding bed is settled: its recheck, another 30 cycles at the peak, confirms it.
    assert!(search.settled, "{search:?}");
    assert!(search.recheck_change.unwrap().abs() < 0.01, "{search:?}");
    assert!(!search.refined.is_empty(), "{search:?}");
    assert!(
        (r.peak.amplitude / analytic - 1.0).abs() < 0.02,
        "searched peak {} m, analytic {analytic} m ({search:?})",
        r.peak.amplitude
    );
    let grid = r
        .steady_states
        .iter()
        .map(|s| s.amplitude)
        .fold(0.0, f64::max);
    assert!(
        grid < 0.9 * analytic,
        "grid {grid} m, analytic {analytic} m"
    );
    // The reduction factor is the analytic bare peak over the searched one.
    assert!((r.peak_reduction - r.peak_without / r.peak.amplitude).abs() < 1e-12);
}
