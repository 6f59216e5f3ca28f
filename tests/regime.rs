//! `damper regime`: the operating numbers, the regime map on both sides of each boundary, the
//! scaling-law prediction of b against hand-computed values, the embedded calibration, and the
//! command line (JSON keys, refused input).
//!
//! Unless a test says otherwise the points use the paper's scene: L = 1 m, R = 1 cm,
//! g = 9.81 m/s². With the shipped calibration its boundaries are
//! (Aω)_cr = 1.9 sqrt(0.01·9.81) = 0.595 m/s, (Aω)_G = sqrt(0.45/0.1) sqrt(9.81) = 6.64 m/s,
//! Γ = 1 and A_t = L = 1 m.

use std::f64::consts::TAU;
use std::path::PathBuf;
use std::process::Command;

use approx::assert_relative_eq;
use granular_damper::physics::operating::{self, OperatingPoint};
use granular_damper::physics::regime::{
    classify_with, fluid_b, fluid_gas_velocity, gas_b, Boundary, Calibration, Law, Regime,
    CALIBRATION_TOML, PAPER_CALIBRATION_TOML,
};

const G: f64 = 9.81;
const L: f64 = 1.0;
const R: f64 = 0.01;

/// A point of the paper scene at `f` [Hz] and amplitude `a` [m].
fn at(f: f64, a: f64) -> OperatingPoint {
    OperatingPoint::new(f, a, L, R, G).unwrap()
}

/// A point of the paper scene at `f` [Hz] and velocity amplitude `v` [m/s].
fn at_v(f: f64, v: f64) -> OperatingPoint {
    at(f, v / (TAU * f))
}

fn regime(p: OperatingPoint) -> Regime {
    classify_with(&p, Calibration::paper()).regime
}

#[test]
fn operating_numbers_by_hand() {
    let w = operating::omega(20.0);
    assert_relative_eq!(w, 125.663_706_14, max_relative = 1e-10);
    // A = 4 mm at 20 Hz: Γ = 0.004·15791.4/9.81 = 6.4389, Aω = 0.5027 m/s.
    assert_relative_eq!(
        operating::gamma(0.004, w, G),
        6.438_886,
        max_relative = 1e-5
    );
    assert_relative_eq!(
        operating::velocity_amplitude(0.004, w),
        0.502_655,
        max_relative = 1e-5
    );
    assert_relative_eq!(operating::sqrt_rg(0.01, G), 0.313_209, max_relative = 1e-5);
    assert_relative_eq!(operating::sqrt_lg(1.0, G), 3.132_092, max_relative = 1e-6);
    assert_relative_eq!(operating::dimensionless_amplitude(0.004, 0.2), 0.02);
    // ω sqrt(L/g) = 125.66 · sqrt(1/9.81) = 40.12.
    assert_relative_eq!(
        operating::dimensionless_frequency(w, 1.0, G),
        40.121_33,
        max_relative = 1e-5
    );
    let p = at(20.0, 0.004);
    assert_relative_eq!(p.gamma().unwrap(), 6.438_886, max_relative = 1e-5);
    assert_relative_eq!(
        p.dimensionless_frequency().unwrap(),
        40.121_33,
        max_relative = 1e-5
    );
    // Without gravity Γ and ω sqrt(L/g) do not exist.
    let p0 = OperatingPoint::new(20.0, 0.004, L, R, 0.0).unwrap();
    assert_eq!(p0.gamma(), None);
    assert_eq!(p0.dimensionless_frequency(), None);
}

#[test]
fn operating_point_refuses_bad_numbers() {
    assert!(OperatingPoint::new(-1.0, 0.001, L, R, G).is_err());
    assert!(OperatingPoint::new(10.0, 0.0, L, R, G).is_err());
    assert!(OperatingPoint::new(10.0, 0.001, L, R, -9.81).is_err());
    assert!(OperatingPoint::new(10.0, f64::NAN, L, R, G).is_err());
    // A box shorter than a grain diameter holds no grain.
    assert!(OperatingPoint::new(10.0, 0.001, 0.015, R, G).is_err());
}

/// Glass line Γ = 1 at 2 Hz: A = 5 cm gives Γ = 0.80 (glassy, Aω = 0.63 m/s would be enough for
/// convection); A = 7 cm gives Γ = 1.13 and Aω = 0.88 m/s (convective fluid).
#[test]
fn glass_line_both_sides() {
    let below = classify_with(&at(2.0, 0.05), Calibration::paper());
    assert_relative_eq!(below.point.gamma().unwrap(), 0.8048, max_relative = 1e-3);
    assert_eq!(below.regime, Regime::SolidGlassy);
    assert_eq!(below.nearest.unwrap().boundary, Boundary::GlassLine);
    assert!(below.predicted_b().is_none());
    assert!(below
        .prediction
        .as_ref()
        .unwrap_err()
        .reason
        .contains("history"));
    assert_eq!(regime(at(2.0, 0.07)), Regime::ConvectiveFluid);
}

/// Onset of convection at 20 Hz: Aω = 0.4 m/s (Γ = 5.1 > 1) is a non-glassy solid, 0.8 m/s
/// (Γ = 10) a convective fluid.
#[test]
fn onset_of_convection_both_sides() {
    let solid = classify_with(&at_v(20.0, 0.4), Calibration::paper());
    assert!(solid.point.gamma().unwrap() > 1.0);
    assert_eq!(solid.regime, Regime::Solid);
    assert!(solid.predicted_b().is_none());
    let m = solid.margin(Boundary::OnsetOfConvection).unwrap();
    assert_relative_eq!(m.boundary_value, 1.9 * (R * G).sqrt(), max_relative = 1e-12);
    assert_relative_eq!(m.ratio, 0.4 / 0.595_097, max_relative = 1e-5);
    assert!(m.borders_regime);
    assert_eq!(regime(at_v(20.0, 0.8)), Regime::ConvectiveFluid);
}

/// Fluid–gas boundary at 20 Hz: Aω = 5 m/s is fluid, 9 m/s gas (both A < L).
#[test]
fn fluid_gas_boundary_both_sides() {
    assert_eq!(regime(at_v(20.0, 5.0)), Regime::ConvectiveFluid);
    let gas = classify_with(&at_v(20.0, 9.0), Calibration::paper());
    assert_eq!(gas.regime, Regime::Gas);
    assert_eq!(gas.nearest.unwrap().boundary, Boundary::FluidGas);
    assert_relative_eq!(
        gas.nearest.unwrap().ratio,
        9.0 / 6.644_17,
        max_relative = 1e-5
    );
}

/// Triple point: above it (A > L) the bed sublimates at Γ ≈ 1, with no fluid in between.
/// At 0.6 Hz, A = 0.9 m (Γ = 1.30, Aω = 3.4 m/s < (Aω)_G) is a convective fluid, A = 1.2 m
/// (Γ = 1.74, Aω = 4.5 m/s, still below (Aω)_G) a gas. At 0.4 Hz, A = 1.5 m has Γ = 0.97 (glassy)
/// and A = 1.7 m has Γ = 1.10 (gas): solid straight to gas.
#[test]
fn triple_point_sublimation() {
    let fluid = classify_with(&at(0.6, 0.9), Calibration::paper());
    assert_eq!(fluid.regime, Regime::ConvectiveFluid);
    assert!(fluid.margin(Boundary::TriplePoint).unwrap().borders_regime);
    let gas = classify_with(&at(0.6, 1.2), Calibration::paper());
    assert!(gas.point.velocity_amplitude() < 6.64);
    assert_eq!(gas.regime, Regime::Gas);
    assert_eq!(gas.predicted_b().unwrap().law, Law::Gas);

    let solid = classify_with(&at(0.4, 1.5), Calibration::paper());
    assert!(solid.point.gamma().unwrap() < 1.0);
    assert_eq!(solid.regime, Regime::SolidGlassy);
    let sublimated = classify_with(&at(0.4, 1.7), Calibration::paper());
    assert!(sublimated.point.gamma().unwrap() > 1.0);
    assert_eq!(sublimated.regime, Regime::Gas);
    assert_eq!(sublimated.nearest.unwrap().boundary, Boundary::GlassLine);
}

/// g = 0: no boundaries, and without the bed no law for b (a dilute bed would be a gas, a dense
/// closed one collects and collides, tests/microgravity.rs); the reason names the gas law's value.
#[test]
fn no_gravity_without_a_bed_has_no_law() {
    let p = OperatingPoint::new(20.0, 0.002, 0.2, 0.002, 0.0).unwrap();
    let c = classify_with(&p, Calibration::paper());
    assert_eq!(c.regime, Regime::NoGravity);
    assert!(c.margins.is_empty());
    assert!(c.nearest.is_none());
    assert!(c.predicted_b().is_none());
    // b = 0.1 · (0.002 · 2π·20) / 0.2 = 0.126 1/s, named but not predicted.
    let why = &c.prediction.as_ref().unwrap_err().reason;
    assert!(
        why.contains("0.13 1/s") && why.contains("collects and collides"),
        "{why}"
    );
}

/// The paper scene at 20 Hz and 1 m/s: b = 0.45 · 9.81 / 1 = 4.4145 1/s ± 30 %; the onset of
/// convection is the nearest boundary, 1/0.595 = 1.68× below.
#[test]
fn fluid_prediction_by_hand() {
    let c = classify_with(&at_v(20.0, 1.0), Calibration::paper());
    assert_eq!(c.regime, Regime::ConvectiveFluid);
    let b = c.predicted_b().unwrap();
    assert_eq!(b.law, Law::Fluid);
    assert_relative_eq!(b.b, 4.4145, max_relative = 1e-12);
    assert_relative_eq!(b.stderr, 0.3 * 4.4145, max_relative = 1e-12);
    let n = c.nearest.unwrap();
    assert_eq!(n.boundary, Boundary::OnsetOfConvection);
    assert_relative_eq!(n.ratio, 1.680_397, max_relative = 1e-5);
    assert!(
        n.sentence().contains("1.7× above the onset of convection"),
        "{}",
        n.sentence()
    );
    let v = c.verdict();
    assert!(
        v.starts_with("convective fluid, 1.7× above the onset of convection"),
        "{v}"
    );
    assert!(v.contains("expect b ≈ 4.4 ± 1.3 1/s"), "{v}");
}

/// Gas at 20 Hz and 9 m/s: b = 0.1 · 9 / 1 = 0.9 1/s ± 30 %.
#[test]
fn gas_prediction_by_hand() {
    let b = classify_with(&at_v(20.0, 9.0), Calibration::paper())
        .prediction
        .unwrap();
    assert_eq!(b.law, Law::Gas);
    assert_relative_eq!(b.b, 0.9, max_relative = 1e-12);
    assert_relative_eq!(b.stderr, 0.27, max_relative = 1e-12);
}

/// The two laws meet, and their sum has its minimum, at sqrt(C_l/C_g) sqrt(L g) = 2.12 sqrt(L g).
#[test]
fn minimum_of_the_two_laws() {
    let (cl, cg) = (0.45, 0.1);
    for (l, g) in [(1.0, 9.81), (0.2, 9.81), (0.05, 1.62)] {
        let v_g = fluid_gas_velocity(cl, cg, l, g);
        assert_relative_eq!(v_g / (l * g).sqrt(), 2.121_32, max_relative = 1e-5);
        assert_relative_eq!(fluid_b(cl, g, v_g), gas_b(cg, v_g, l), max_relative = 1e-12);
        // Scan the sum on a fine log grid: its minimum is at v_G.
        let sum = |v: f64| fluid_b(cl, g, v) + gas_b(cg, v, l);
        let best = (0..=20_000)
            .map(|i| v_g * 10f64.powf(-1.0 + 2.0 * i as f64 / 20_000.0))
            .min_by(|a, b| sum(*a).total_cmp(&sum(*b)))
            .unwrap();
        assert_relative_eq!(best, v_g, max_relative = 1e-3);
    }
    // And the classifier uses the same boundary.
    let c = classify_with(&at_v(20.0, 5.0), Calibration::paper());
    assert_relative_eq!(
        c.margin(Boundary::FluidGas).unwrap().boundary_value,
        2.121_32 * (L * G).sqrt(),
        max_relative = 1e-5
    );
}

#[test]
fn paper_calibration_is_the_papers() {
    let cal = Calibration::paper();
    assert_eq!(cal.c_l.value, 0.45);
    assert_eq!(cal.c_g.value, 0.1);
    assert_eq!(cal.k_cr.value, 1.9);
    assert_eq!(cal.glass_gamma.value, 1.0);
    assert_eq!(cal.triple_amplitude.value, 1.0);
    assert!(cal.source.contains("Salueña"));
    for (_, c) in cal.constants() {
        assert!(c.rel_uncertainty > 0.0 && !c.source.is_empty());
    }
    // k_cr reproduces the paper's (Aω)_cr ≈ 60 cm/s at R = 1 cm within a few percent.
    assert_relative_eq!(cal.k_cr.value * (0.01 * G).sqrt(), 0.6, max_relative = 0.01);
    // √(C_l/C_g) has ½√(0.3² + 0.3²) = 21 % uncertainty.
    let (f, u) = cal.fluid_gas_factor();
    assert_relative_eq!(f, 2.121_32, max_relative = 1e-5);
    assert_relative_eq!(u, 0.212_132, max_relative = 1e-5);
}

#[test]
fn calibration_refuses_unknown_keys_and_bad_values() {
    assert!(
        Calibration::parse(CALIBRATION_TOML).is_ok(),
        "the shipped calibration parses"
    );
    let extra = format!("{PAPER_CALIBRATION_TOML}\nbogus = 1\n");
    assert!(Calibration::parse(&extra).is_err());
    let negative = PAPER_CALIBRATION_TOML.replacen("value = 0.45", "value = -0.45", 1);
    assert_ne!(negative, PAPER_CALIBRATION_TOML);
    assert!(Calibration::parse(&negative).is_err());
}

// ---- The command line -------------------------------------------------------------------

fn damper(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(args)
        .output()
        .expect("the damper binary runs")
}

fn paper_toml() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("designs/paper-spheres.toml")
        .to_string_lossy()
        .into_owned()
}

/// `damper ARGS --calibration designs/calibration-paper.toml`: the hand values below are the
/// paper's constants, whatever the shipped calibration holds.
fn json(args: &[&str]) -> serde_json::Value {
    let paper_cal =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("designs/calibration-paper.toml");
    let paper_cal = paper_cal.to_string_lossy().into_owned();
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--calibration", &paper_cal]);
    let out = damper(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn cli_json_has_the_keys() {
    let paper = paper_toml();
    let j = json(&[
        "regime",
        &paper,
        "--velocity-amplitude",
        "100 cm/s",
        "--json",
    ]);
    for key in [
        "regime",
        "gamma",
        "velocity_amplitude",
        "predicted_b",
        "predicted_b_stderr",
        "boundaries",
        "sqrt_rg",
        "sqrt_lg",
        "calibration_source",
    ] {
        assert!(j.get(key).is_some(), "missing key {key}: {j}");
    }
    assert_eq!(j["regime"], "convective_fluid");
    assert_relative_eq!(
        j["predicted_b"].as_f64().unwrap(),
        4.4145,
        max_relative = 1e-9
    );
    assert_relative_eq!(
        j["velocity_amplitude"].as_f64().unwrap(),
        1.0,
        max_relative = 1e-12
    );
    let boundaries = j["boundaries"].as_array().unwrap();
    assert_eq!(boundaries.len(), 4);
    for b in boundaries {
        for key in ["name", "quantity", "value", "boundary", "margin"] {
            assert!(b.get(key).is_some(), "boundary without {key}: {b}");
        }
    }
    assert!(j["calibration_source"]
        .as_str()
        .unwrap()
        .contains("Salueña"));
}

#[test]
fn cli_quick_point_without_a_file() {
    // f = 35 Hz, A = 0.4 mm: Γ = 1.97, Aω = 0.088 m/s < (Aω)_cr = 1.9 sqrt(0.002 · 9.81) = 0.266.
    let args = [
        "regime",
        "--frequency",
        "35",
        "--amplitude",
        "0.4 mm",
        "--box-length",
        "20 cm",
        "--radius",
        "2 mm",
    ];
    let out = damper(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("non-glassy solid"), "{text}");
    assert!(text.contains("no scaling law"), "{text}");
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let j = json(&with_json);
    assert_eq!(j["regime"], "solid");
    assert!(j["predicted_b"].is_null());
    assert!(j["predicted_b_stderr"].is_null());
    assert_relative_eq!(j["gamma"].as_f64().unwrap(), 1.9727, max_relative = 1e-3);
}

#[test]
fn cli_without_gravity() {
    let j = json(&[
        "regime",
        "--frequency",
        "20",
        "--velocity-amplitude",
        "1",
        "--box-length",
        "0.5",
        "--radius",
        "1 mm",
        "--gravity",
        "0",
        "--json",
    ]);
    assert_eq!(j["regime"], "no_gravity");
    assert!(j["gamma"].is_null());
    assert_eq!(j["boundaries"].as_array().unwrap().len(), 0);
    assert!(j["predicted_b"].is_null());
    assert!(j["no_prediction_reason"]
        .as_str()
        .unwrap()
        .contains("place the damper"));
}

#[test]
fn cli_refuses_a_negative_frequency() {
    let quick = damper(&[
        "regime",
        "--frequency",
        "-5",
        "--amplitude",
        "1 mm",
        "--box-length",
        "20 cm",
        "--radius",
        "2 mm",
    ]);
    assert_eq!(quick.status.code(), Some(2));
    let err = String::from_utf8_lossy(&quick.stderr);
    assert!(
        err.contains("--frequency") && err.contains("positive"),
        "{err}"
    );
    assert!(quick.stdout.is_empty());

    let paper = paper_toml();
    let file = damper(&["regime", &paper, "--frequency", "-5 Hz"]);
    assert_eq!(file.status.code(), Some(2));
    let err = String::from_utf8_lossy(&file.stderr);
    assert!(
        err.contains("--frequency") && err.contains("positive"),
        "{err}"
    );
}

#[test]
fn cli_refuses_incomplete_or_mixed_input() {
    let missing = damper(&["regime", "--frequency", "20"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("--box-length"));
    // Box and grain come from the file when one is given.
    let paper = paper_toml();
    let mixed = damper(&["regime", &paper, "--box-length", "20 cm"]);
    assert_eq!(mixed.status.code(), Some(2));
    let wrong_unit = damper(&[
        "regime",
        "--frequency",
        "20",
        "--amplitude",
        "3 Hz",
        "--box-length",
        "20 cm",
        "--radius",
        "2 mm",
    ]);
    assert_eq!(wrong_unit.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&wrong_unit.stderr).contains("--amplitude"));
}
