//! 3D design files (README "3D boxes"): `damper.dimension` and `damper.box_width` resolve to a
//! 3D damper whose fill fraction uses the random close packing of spheres, checked against its
//! formula; bad 3D input is refused naming the field, the value and what is allowed; a 2D
//! design's resolved file (and so its hash) does not mention the dimension.

use std::f64::consts::PI;

use granular_damper::config::design::{Dimension, RANDOM_CLOSE_PACKING_3D};
use granular_damper::config::{parse_design, Design, DesignError, Overrides};

/// A small closed 3D box; `damper` lines replace the default `dimension`/`box_width`, `grains`
/// the default count.
fn text(damper: &str, grains: &str) -> String {
    format!(
        r#"
[mechanism]
frequency = "20 Hz"
velocity_amplitude = "1 m/s"
modal_mass = "1 kg"

[damper]
box_length = "10 cm"
box_height = "4 cm"
{damper}

[damper.grains]
{grains}
radius = "3 mm"
radius_spread = 0.1
density = "1 g/cm^3"
material = "paper"
"#
    )
}

fn load(damper: &str, grains: &str) -> Result<Design, DesignError> {
    parse_design(&text(damper, grains), "small3d", &Overrides::default())
}

const THREE_D: &str = "dimension = 3\nbox_width = \"3 cm\"";

#[test]
fn a_3d_box_resolves_with_the_sphere_packing() {
    let d = load(THREE_D, "fill_fraction = 0.4").expect("3D design loads");
    assert_eq!(d.damper.dimension(), Dimension::Three);
    assert_eq!(d.damper.box_width, Some(0.03));
    assert_eq!(RANDOM_CLOSE_PACKING_3D, 0.64);
    // fill = N ⟨(4/3)πR³⟩ / (0.64 L W H), ⟨R³⟩ = R³ (1 + s²) for radii uniform in R(1 ± s).
    let volume = 4.0 / 3.0 * PI * 0.003f64.powi(3) * (1.0 + 0.01);
    let capacity = 0.64 * 0.1 * 0.03 * 0.04 / volume;
    assert_eq!(d.damper.grains, (0.4 * capacity).round() as usize);
    let fill = d.damper.fill_fraction().expect("closed box");
    let expected = d.damper.grains as f64 * volume / (0.64 * 0.1 * 0.03 * 0.04);
    assert!((fill - expected).abs() < 1e-12, "{fill} vs {expected}");
    assert!((fill - 0.4).abs() < 0.5 / capacity + 1e-12, "fill {fill}");
    // The bed height is the fill times the box height.
    assert!((d.damper.bed_height() - fill * 0.04).abs() < 1e-15);
    // The resolved file reads back to the same design.
    let back = parse_design(&d.to_resolved_toml(), "small3d", &Overrides::default())
        .expect("resolved file loads");
    assert_eq!(back.damper, d.damper);
    // The regime map's domain check says the box is 3D.
    assert!(d.bed().three_d);
}

#[test]
fn a_count_gives_the_same_fill_and_2d_is_the_default() {
    let d = load(THREE_D, "count = 200").expect("loads");
    let volume = 4.0 / 3.0 * PI * 0.003f64.powi(3) * 1.01;
    let fill = d.damper.fill_fraction().unwrap();
    assert!((fill - 200.0 * volume / (0.64 * 0.1 * 0.03 * 0.04)).abs() < 1e-12);
    for two in ["", "dimension = 2"] {
        // 200 grains overfill the 2D layer (1.73): the dimension decides.
        assert!(load(two, "count = 200").is_err());
        let d2 = load(two, "count = 100").expect("2D loads");
        assert_eq!(d2.damper.dimension(), Dimension::Two);
        assert_eq!(d2.damper.box_width, None);
        // 2D: N ⟨πR²⟩ / (0.82 L H) with ⟨R²⟩ = R² (1 + s²/3).
        let area = PI * 0.003f64.powi(2) * (1.0 + 0.01 / 3.0);
        let f2 = d2.damper.fill_fraction().unwrap();
        assert!((f2 - 100.0 * area / (0.82 * 0.1 * 0.04)).abs() < 1e-12);
        let resolved = d2.to_resolved_toml();
        assert!(!resolved.contains("dimension") && !resolved.contains("box_width"));
    }
}

/// The error's text must name `field`, echo `value` and contain `allowed`.
fn refused(damper: &str, grains: &str, field: &str, value: &str, allowed: &str) {
    let e = load(damper, grains).expect_err("must be refused");
    let msg = e.to_string();
    for part in [field, value, allowed] {
        assert!(msg.contains(part), "{msg:?} lacks {part:?}");
    }
}

#[test]
fn bad_3d_input_is_refused_naming_field_value_and_what_is_allowed() {
    refused(
        "dimension = 4\nbox_width = \"3 cm\"",
        "count = 10",
        "damper.dimension",
        "4",
        "give 2",
    );
    refused(
        "dimension = -3",
        "count = 10",
        "damper.dimension",
        "-3",
        "or 3",
    );
    refused(
        "dimension = 3",
        "count = 10",
        "[damper]",
        "dimension = 3",
        "needs box_width",
    );
    refused(
        "box_width = \"3 cm\"",
        "count = 10",
        "damper.box_width",
        "3 cm",
        "dimension = 3",
    );
    refused(
        "dimension = 2\nbox_width = \"3 cm\"",
        "count = 10",
        "damper.box_width",
        "3 cm",
        "remove box_width",
    );
    refused(
        "dimension = 3\nbox_width = \"5 mm\"",
        "count = 10",
        "damper.box_width",
        "5 mm",
        "narrower than the largest grain diameter",
    );
    refused(
        "dimension = 3\nbox_width = \"-3 cm\"",
        "count = 10",
        "damper.box_width",
        "-3 cm",
        "positive",
    );
    refused(
        "dimension = 3\nbox_width = \"1e9 m\"",
        "count = 10",
        "damper.box_width",
        "1e9 m",
        "m",
    );
    refused(
        THREE_D,
        "count = 10000",
        "damper.grains.count",
        "10000",
        "packing 0.64",
    );
    refused(
        THREE_D,
        "fill_fraction = 1.5",
        "damper.grains.fill_fraction",
        "1.5",
        "(0, 1]",
    );
}

/// A tiny 3D design file in a fresh temporary folder (its report folder inside it).
fn tiny_3d_file(tag: &str) -> (std::path::PathBuf, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("damper-design3d-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("tiny3d.toml");
    let report = dir.join("report");
    std::fs::write(
        &file,
        format!(
            "{}\n[run]\ncycles_skip = 2\ncycles_avg = 2\ninitial_speed = \"0.3 m/s\"\n\n[report]\ndir = {:?}\n",
            text(THREE_D, "fill_fraction = 0.3").replace("1 m/s", "0.5 m/s"),
            report.to_string_lossy()
        ),
    )
    .unwrap();
    (file, report)
}

fn damper(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(args)
        .output()
        .expect("damper runs")
}

/// The fill fraction of the tiny design by the 3D formula, and its grain count.
fn tiny_fill() -> (f64, usize) {
    let volume = 4.0 / 3.0 * PI * 0.003f64.powi(3) * 1.01;
    let capacity = 0.64 * 0.1 * 0.03 * 0.04 / volume;
    let n = (0.3 * capacity).round() as usize;
    (n as f64 * volume / (0.64 * 0.1 * 0.03 * 0.04), n)
}

#[test]
fn simulate_json_runs_a_3d_design_and_says_so() {
    let (file, _) = tiny_3d_file("simulate");
    let out = damper(&["simulate", file.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let (fill, n) = tiny_fill();
    assert_eq!(v["dimension"], 3);
    assert_eq!(v["box_width"], 0.03);
    assert_eq!(v["grains"], n);
    assert!((v["fill_fraction"].as_f64().unwrap() - fill).abs() < 1e-12);
    for key in [
        "b",
        "b_stderr",
        "power_contacts",
        "power_walls",
        "energy_balance_rel_error",
        "max_overlap_ratio",
        "c_eq",
        "zeta",
        "grain_mass",
        "dt",
    ] {
        let x = v[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} missing: {v}"));
        assert!(x.is_finite(), "{key} = {x}");
    }
    assert!(v["b"].as_f64().unwrap() > 0.0);
    // The energy ledger closes in 3D as in 2D.
    assert!(v["energy_balance_rel_error"].as_f64().unwrap() < 0.01);
    // The mass is that of the whole box: N spheres.
    let mass = n as f64 * 4.0 / 3.0 * PI * 0.003f64.powi(3) * 1.01 * 1000.0;
    assert!((v["grain_mass"].as_f64().unwrap() / mass - 1.0).abs() < 1e-12);
    // The table names the dimension; the trajectory holds the spheres inside the box's depth.
    let traj = file.parent().unwrap().join("traj");
    let table = damper(&[
        "simulate",
        file.to_str().unwrap(),
        "--trajectory",
        traj.to_str().unwrap(),
        "--format",
        "xyz",
    ]);
    assert!(
        table.status.success(),
        "{}",
        String::from_utf8_lossy(&table.stderr)
    );
    assert!(String::from_utf8_lossy(&table.stdout).contains("3D: 0.1 × 0.03 × 0.04 m box"));
    let xyz = std::fs::read_to_string(traj.join("trajectory.xyz")).unwrap();
    let mut lines = xyz.lines();
    assert_eq!(lines.next().unwrap().trim(), n.to_string());
    assert!(lines.next().unwrap().contains("dimension=3"));
    let z: Vec<f64> = lines
        .take(n)
        .map(|l| l.split_whitespace().nth(3).unwrap().parse().unwrap())
        .collect();
    assert!(
        z.iter().all(|z| (0.0..=0.03).contains(z)),
        "z within [0, W]"
    );
    assert!(
        z.iter().any(|z| (z - 0.015).abs() > 0.005),
        "the grains fill the depth"
    );
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

#[test]
fn design_runs_a_3d_design_and_reports_the_whole_box() {
    let (file, report) = tiny_3d_file("design");
    let out = damper(&["design", file.to_str().unwrap(), "--seeds", "2"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("result.json")).unwrap())
            .unwrap();
    let (fill, n) = tiny_fill();
    let op = &v["operating"];
    assert_eq!(op["grains"], n);
    assert!((op["fill_fraction"].as_f64().unwrap() - fill).abs() < 1e-12);
    let runs = op["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for r in runs {
        assert_eq!(r["dimension"], 3);
        for key in ["b", "zeta", "c_eq", "power", "grain_mass"] {
            let x = r[key].as_f64().unwrap_or_else(|| panic!("{key} missing"));
            assert!(x.is_finite() && x > 0.0, "{key} = {x}");
        }
    }
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.contains("3D model: the whole box"), "ζ's note");
    assert!(md.contains("a 3D box: the map and every calibration are of the 2D scene"));
    assert!(md.contains("dimension = 3") && md.contains("box_width = 0.03"));
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

#[test]
fn the_coupled_response_runs_a_3d_design_with_the_whole_box_on_the_mode() {
    // `damper response` on the tiny 3D box (a short sweep of one seed): it runs in 3D, the mass
    // on the mode is the whole box's spheres (N spheres of radius 3 mm ± 10 %, 1 g/cm³), and the
    // report says which model it is.
    let (file, _) = tiny_3d_file("response");
    let text = std::fs::read_to_string(&file).unwrap()
        + "\n[response]\nfrequencies = 3\nsettle_cycles = 2\nmeasure_cycles = 2\nringdown_cycles = 4\n";
    std::fs::write(&file, text).unwrap();
    let out_dir = file.parent().unwrap().join("response");
    let out = damper(&[
        "response",
        file.to_str().unwrap(),
        "--seeds",
        "1",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["dimension"], 3);
    let (_, n) = tiny_fill();
    let sphere = 4.0 / 3.0 * PI * 0.003f64.powi(3) * 1000.0;
    let m = j["grain_mass"].as_f64().unwrap();
    let (lo, hi) = (
        n as f64 * sphere * 0.9f64.powi(3),
        n as f64 * sphere * 1.1f64.powi(3),
    );
    assert!(
        m > lo && m < hi,
        "grain mass {m} kg outside [{lo}, {hi}] for {n} spheres"
    );
    assert!(j["peak_reduction"].as_f64().unwrap().is_finite());
    let md = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(md.contains("The simulation is 3D"), "{md}");
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

/// 10⁴ paper spheres of 3 mm in a closed 20 × 10 × 18 cm box at 40 Hz, 1 + 1 cycles: the
/// smallest scene that steps in parallel (`PARALLEL_MIN_GRAINS`).
const LARGE_3D: &str = r#"
name = "large3d"
[mechanism]
frequency = "40 Hz"
velocity_amplitude = "0.5 m/s"
[damper]
dimension = 3
box_length = "20 cm"
box_width = "10 cm"
box_height = "18 cm"
[damper.grains]
count = 10000
radius = "3 mm"
radius_spread = 0.1
density = "1 g/cm^3"
material = "paper"
[run]
cycles_skip = 1
cycles_avg = 1
initial_speed = "0.3 m/s"
"#;

#[test]
fn threads_step_a_large_run_in_parallel_reproducibly() {
    // `--threads 2` reaches the core: the bits differ from one thread's (other chunk sums), the
    // same on a rerun, and `run.threads = 2` in the file is the same run. Below 10⁴ grains the
    // count changes nothing. Zero threads are refused naming the field and the flag.
    let dir = std::env::temp_dir().join(format!("damper-threads-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("large3d.toml");
    std::fs::write(&file, LARGE_3D).unwrap();
    let in_file = dir.join("large3d-threads.toml");
    std::fs::write(
        &in_file,
        LARGE_3D.replace("cycles_avg = 1", "cycles_avg = 1\nthreads = 2"),
    )
    .unwrap();
    let b = |path: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["simulate", path.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let out = damper(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["b"].as_f64().unwrap()
    };
    let one = b(&file, &[]);
    let two = b(&file, &["--threads", "2"]);
    assert_ne!(
        one.to_bits(),
        two.to_bits(),
        "two threads must step in parallel"
    );
    assert!(
        (two / one - 1.0).abs() < 0.05,
        "b {one} and {two} 1/s: the same physics"
    );
    assert_eq!(two.to_bits(), b(&file, &["--threads", "2"]).to_bits());
    assert_eq!(two.to_bits(), b(&in_file, &[]).to_bits());
    let (small, _) = tiny_3d_file("threads");
    assert_eq!(
        b(&small, &[]).to_bits(),
        b(&small, &["--threads", "2"]).to_bits()
    );
    let out = damper(&["simulate", file.to_str().unwrap(), "--threads", "0"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("run.threads") && err.contains("--threads"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(small.parent().unwrap());
}
