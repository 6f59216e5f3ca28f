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
