//! The regime map's domain (issue 12, honest placement): a bed unlike the calibration's gets no
//! scaling-law b and the reason; a bed like it keeps the prediction. (A bed given without its
//! material, as here, gets no pocket surrogate either; the issue's pocket placed from its design
//! file, with the surrogate, is in tests/pocket_regime.rs.)

use granular_damper::physics::domain::Bed;
use granular_damper::physics::operating::OperatingPoint;
use granular_damper::physics::regime::{classify_with, place, Calibration, OUTSIDE_DOMAIN};

/// The closed steel pocket of issue 12: 10 cm long, 8 cm high, R = 2 mm, fill 0.5 (N from
/// fill · 0.82 L H / (π R²)), 30 Hz.
fn pocket(velocity_amplitude: f64) -> (OperatingPoint, Bed) {
    let (l, h, r, f) = (0.10, 0.08, 0.002, 30.0);
    let grains = (0.5 * 0.82 * l * h / (std::f64::consts::PI * r * r)).round() as usize;
    let omega = 2.0 * std::f64::consts::PI * f;
    let point = OperatingPoint::new(f, velocity_amplitude / omega, l, r, 9.81).unwrap();
    (point, Bed::new(l, Some(h), grains, r))
}

#[test]
fn the_five_pocket_points_of_issue_12_are_declared_outside_with_the_reason() {
    let cal = Calibration::embedded();
    for v in [0.15, 0.3, 0.6, 1.2, 2.4] {
        let (p, bed) = pocket(v);
        let c = place(&p, Some(&bed), cal);
        let why = c
            .prediction
            .as_ref()
            .expect_err("no law outside the domain");
        assert!(why.reason.starts_with(OUTSIDE_DOMAIN), "{}", why.reason);
        assert!(why.reason.contains("closed box"), "{}", why.reason);
        assert!(
            c.verdict().contains("outside the calibrated domain"),
            "{}",
            c.verdict()
        );
        // The regime itself is still named, as the map without the domain names it.
        assert_eq!(c.regime, classify_with(&p, cal).regime);
    }
}

#[test]
fn the_paper_scene_is_inside_and_keeps_its_prediction() {
    // designs/paper.toml (the scene of the shipped calibration): open 1 m box, 400 disks of
    // R = 3.7 cm: L/R = 27, 400 π R² / (0.82 L) / 2R = 28.4 layers.
    let bed = Bed::new(1.0, None, 400, 0.037);
    assert!((bed.length_over_radius - 27.03).abs() < 0.01);
    assert!((bed.bed_layers - 28.35).abs() < 0.05, "{}", bed.bed_layers);
    let p = OperatingPoint::new(
        20.0,
        1.0 / (2.0 * std::f64::consts::PI * 20.0),
        1.0,
        0.037,
        9.81,
    )
    .unwrap();
    let c = place(&p, Some(&bed), Calibration::embedded());
    let free = classify_with(&p, Calibration::embedded());
    assert_eq!(
        c.predicted_b().map(|p| p.b),
        free.predicted_b().map(|p| p.b)
    );
    assert!(c.predicted_b().is_some());
}

#[test]
fn zero_gravity_and_a_shallow_open_bed_are_outside() {
    let cal = Calibration::embedded();
    let p0 = OperatingPoint::new(10.0, 0.05, 0.75, 0.01, 0.0).unwrap();
    let bed = Bed::new(0.75, None, 1000, 0.01);
    let c = place(&p0, Some(&bed), cal);
    assert!(c.prediction.as_ref().unwrap_err().reason.contains("g = 0"));
    // 50 disks of 3.7 cm in a 1 m open box: 3.5 layers deep (L/R = 27 is inside).
    let p = OperatingPoint::new(20.0, 0.008, 1.0, 0.037, 9.81).unwrap();
    let c = place(&p, Some(&Bed::new(1.0, None, 50, 0.037)), cal);
    assert!(c
        .prediction
        .as_ref()
        .unwrap_err()
        .reason
        .contains("bed depth"));
}

#[test]
fn a_quick_point_without_a_bed_says_what_it_assumes() {
    let p = OperatingPoint::new(
        30.0,
        0.6 / (2.0 * std::f64::consts::PI * 30.0),
        0.1,
        0.002,
        9.81,
    )
    .unwrap();
    let c = place(&p, None, Calibration::embedded());
    let pred = c.predicted_b().expect("a quick point keeps the law");
    assert!(
        pred.notes.iter().any(|n| n.contains("no bed given")),
        "{:?}",
        pred.notes
    );
}

#[test]
fn a_calibration_with_a_bad_domain_is_refused_naming_it() {
    let text = granular_damper::physics::regime::CALIBRATION_TOML
        .replace("bed_layers = [14.0, 57.0]", "bed_layers = [57.0, 14.0]");
    assert_ne!(
        text,
        granular_damper::physics::regime::CALIBRATION_TOML,
        "the edit applied"
    );
    let err = Calibration::parse(&text).unwrap_err().to_string();
    assert!(err.contains("domain"), "{err}");
}
