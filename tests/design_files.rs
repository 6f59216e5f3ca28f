//! Design files: the paper scene in SI, unit strings, bad inputs refused with messages that name
//! the field and what is allowed, command-line overrides, and the resolved-TOML round trip.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use granular_damper::config::design::TuneVariable;
use granular_damper::config::materials::{preset, reduced_modulus};
use granular_damper::config::units::{parse_cli_quantity, parse_quantity, Kind};
use granular_damper::config::{
    load_design, parse_design, Design, DesignError, FileError, Overrides,
};
use granular_damper::physics::objective::Objective;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn paper() -> Design {
    load_design(
        &root().join("designs/paper-spheres.toml"),
        &Overrides::default(),
    )
    .expect("paper.toml loads")
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// A small closed-box design for tests; `extra` is appended.
fn small(extra: &str) -> String {
    format!(
        r#"
[mechanism]
frequency = "20 Hz"
amplitude = "6 mm"
modal_mass = "2.5 kg"

[damper]
box_length = "20 cm"
box_height = "10 cm"

[damper.grains]
count = 100
radius = "2 mm"
material = "paper"
{extra}
"#
    )
}

#[test]
fn paper_scene_resolves_to_the_papers_si_values() {
    let d = paper();
    assert_eq!(d.name, "paper-spheres");
    assert_eq!(d.gravity, 9.81);
    assert_eq!(d.mechanism.frequency, 20.0);
    let a = 6.0 / (2.0 * PI * 20.0);
    assert!(
        rel(d.mechanism.amplitude, a) < 1e-12,
        "A = {}",
        d.mechanism.amplitude
    );
    assert_eq!(d.mechanism.modal_mass, None);
    assert_eq!(d.damper.box_length, 1.0);
    assert_eq!(d.damper.box_height, None);
    assert_eq!(d.damper.grains, 1000);
    assert_eq!(d.damper.radius, 0.01);
    assert_eq!(d.damper.radius_spread, 0.1);
    assert_eq!(d.damper.density, 1000.0);
    assert_eq!(d.damper.material_name, "paper");
    let law = d.damper.grain_law;
    assert!(rel(law.y_star, 7.5e6) < 1e-12);
    assert!(rel(law.a, 9.333e-6) < 1e-3, "a = {}", law.a);
    assert!(rel(law.a, 70.0 / 7.5e6) < 1e-12);
    assert_eq!(law.gamma_s, 30.0);
    assert_eq!(law.mu, 0.5);
    assert_eq!(
        d.damper.wall_law, law,
        "walls default to the grains' material"
    );
    assert_eq!(d.run.cycles_skip, 30);
    assert_eq!(d.run.cycles_avg, 30);
    assert_eq!(d.run.seed, 1);
    assert_eq!(d.run.steps_per_contact, 50.0);
    assert_eq!(d.run.dt, None);
    assert_eq!(d.run.initial_speed, 1.0);
    assert_eq!(d.run.velocity_field, None);
    assert_eq!(d.tune, None);
    assert_eq!(d.report.dir, Path::new("reports").join("paper-spheres"));
}

#[test]
fn paper_preset_equals_the_paper_file_material() {
    let text = std::fs::read_to_string(root().join("designs/paper-spheres.toml")).unwrap();
    let text = text.replace(
        r#"material = { name = "paper", y_star = 7.5e6, gamma_n = 70.0, gamma_s = 30.0, mu = 0.5 }"#,
        r#"material = "paper""#,
    );
    assert!(text.contains(r#"material = "paper""#));
    let d = parse_design(&text, "x", &Overrides::default()).unwrap();
    assert_eq!(d, paper());
}

#[test]
fn the_paper_material_in_cgs_unit_strings_gives_the_same_law() {
    let text = small("").replace(
        r#"material = "paper""#,
        r#"material = { y_star = "7.5e7 dyn/cm^2", gamma_n = "700 dyn s/cm^2", gamma_s = "30 s^-1", mu = 0.5, density = "1 g/cm^3" }"#,
    );
    let d = parse_design(&text, "cgs", &Overrides::default()).unwrap();
    let p = preset("paper").unwrap().contact_law(1.0, 1.0).unwrap();
    assert!(rel(d.damper.grain_law.y_star, p.y_star) < 1e-12);
    assert!(rel(d.damper.grain_law.a, p.a) < 1e-12);
    assert!(rel(d.damper.grain_law.gamma_s, p.gamma_s) < 1e-12);
    assert_eq!(d.damper.material_name, "custom");
    assert!(rel(d.damper.density, 1000.0) < 1e-12);
}

#[test]
fn unit_strings_convert_to_si() {
    let cases: &[(&str, Kind, f64)] = &[
        ("20 Hz", Kind::Frequency, 20.0),
        ("35 Hz", Kind::Frequency, 35.0),
        ("1.2 kHz", Kind::Frequency, 1200.0),
        ("600 rpm", Kind::Frequency, 10.0),
        ("30 1/s", Kind::Rate, 30.0),
        ("30 s^-1", Kind::Rate, 30.0),
        ("6 mm", Kind::Length, 6e-3),
        ("0.4 mm", Kind::Length, 4e-4),
        ("20 cm", Kind::Length, 0.2),
        ("20cm", Kind::Length, 0.2),
        ("500 um", Kind::Length, 5e-4),
        ("500 µm", Kind::Length, 5e-4),
        ("2 in", Kind::Length, 0.0508),
        ("1.5 km", Kind::Length, 1500.0),
        ("60 cm/s", Kind::Velocity, 0.6),
        ("9.81 m/s^2", Kind::Acceleration, 9.81),
        ("981 cm/s²", Kind::Acceleration, 9.81),
        ("7.5e7 dyn/cm^2", Kind::Pressure, 7.5e6),
        ("200 GPa", Kind::Pressure, 200e9),
        ("3 MPa", Kind::Pressure, 3e6),
        ("1 psi", Kind::Pressure, 6894.757293168361),
        ("1 N/m^2", Kind::Pressure, 1.0),
        ("1 kg m^-1 s^-2", Kind::Pressure, 1.0),
        ("1 g/cm^3", Kind::Density, 1000.0),
        ("7850 kg/m^3", Kind::Density, 7850.0),
        ("700 dyn s/cm^2", Kind::Viscosity, 70.0),
        ("70 Pa·s", Kind::Viscosity, 70.0),
        ("70 Pa*s", Kind::Viscosity, 70.0),
        ("2.5 kg", Kind::Mass, 2.5),
        ("300 g", Kind::Mass, 0.3),
        ("5 mg", Kind::Mass, 5e-6),
        ("2 min", Kind::Time, 120.0),
        ("9.33 us", Kind::Time, 9.33e-6),
        ("3 ms", Kind::Time, 3e-3),
        ("42", Kind::Frequency, 42.0),
        ("1 J/s", Kind::Frequency, f64::NAN), // wrong dimension: checked below
    ];
    for &(text, kind, si) in cases {
        if si.is_nan() {
            assert!(
                parse_quantity(text, kind).is_err(),
                "{text} should be refused as {kind:?}"
            );
            continue;
        }
        let got = parse_quantity(text, kind).unwrap_or_else(|e| panic!("{text}: {e}"));
        assert!(
            rel(got, si) < 1e-12,
            "{text} as {kind:?}: got {got}, want {si}"
        );
    }
    assert!(parse_quantity("1 erg/s", Kind::Frequency).is_err());
}

#[test]
fn the_reduced_modulus_is_y_over_one_minus_nu_squared() {
    assert!(rel(reduced_modulus(200e9, 0.3), 200e9 / 0.91) < 1e-15);
    assert_eq!(reduced_modulus(1.0, 0.0), 1.0);
}

/// Each bad fixture and the substrings its message must contain: the field, and what is allowed.
const BAD: &[(&str, &[&str])] = &[
    (
        "unknown_key.toml",
        &[
            "frequncy",
            "line 3",
            "frequency",
            "velocity_amplitude",
            "modal_mass",
        ],
    ),
    (
        "negative_frequency.toml",
        &["mechanism.frequency", "\"-20 Hz\"", "positive", "Hz, kHz"],
    ),
    (
        "zero_grains.toml",
        &["damper.grains.count", "= 0", "at least 1 grain"],
    ),
    (
        "grains_do_not_fit.toml",
        &[
            "damper.grains.count",
            "2000 grains of radius 0.002 m",
            "fill 1.5",
            "at most 1300 fit",
        ],
    ),
    (
        "unknown_unit.toml",
        &[
            "mechanism.frequency",
            "\"20furlongs\"",
            "unknown unit \"furlongs\"",
            "a frequency takes Hz, kHz, 1/s, rpm or a bare number in Hz",
        ],
    ),
    (
        "wrong_dimension.toml",
        &[
            "mechanism.frequency",
            "\"6 mm\"",
            "is a length",
            "a frequency takes",
        ],
    ),
    (
        "two_amplitude_forms.toml",
        &[
            "[mechanism]",
            "exactly one of amplitude",
            "velocity_amplitude",
            "acceleration",
            "found amplitude and velocity_amplitude",
        ],
    ),
    (
        "reversed_bounds.toml",
        &["tune.fill_fraction_bounds", "[0.9, 0.2]", "0 < lo < hi ≤ 1"],
    ),
    (
        "unknown_objective.toml",
        &["objective", "energy", "power", "`b`", "c_eq", "zeta"],
    ),
    (
        "fill_fraction_above_one.toml",
        &["damper.grains.fill_fraction", "1.3", "(0, 1]"],
    ),
    (
        "open_box_fill_fraction.toml",
        &["damper.grains.fill_fraction", "closed box", "count"],
    ),
    (
        "zeta_without_modal_mass.toml",
        &["tune.objective", "zeta", "modal_mass", "power, b or c_eq"],
    ),
    (
        "unknown_material.toml",
        &[
            "damper.grains.material",
            "unobtainium",
            "paper, steel, glass, lead, nylon",
        ],
    ),
    (
        "unknown_material_key.toml",
        &["muu", "y_star", "youngs_modulus", "restitution"],
    ),
];

#[test]
fn bad_design_files_are_refused_naming_the_field_and_the_allowed_values() {
    let dir = root().join("tests/fixtures/bad");
    let mut listed: Vec<&str> = BAD.iter().map(|(f, _)| *f).collect();
    listed.sort();
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    assert_eq!(
        listed, on_disk,
        "every fixture has its expected message here"
    );
    for (file, wanted) in BAD {
        let err = match load_design(&dir.join(file), &Overrides::default()) {
            Ok(_) => panic!("{file} should be refused"),
            Err(e) => e.to_string(),
        };
        for w in *wanted {
            assert!(err.contains(w), "{file}: message lacks {w:?}:\n{err}");
        }
    }
}

#[test]
fn missing_file_is_an_error_naming_the_path() {
    let err = load_design(Path::new("no/such/design.toml"), &Overrides::default()).unwrap_err();
    assert!(matches!(err, DesignError::File(FileError::Read { .. })));
    assert!(err.to_string().contains("no/such/design.toml"));
}

#[test]
fn out_of_range_values_are_refused() {
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"radius = "2 mm""#,
            r#"radius = "-2 mm""#,
            "damper.grains.radius",
        ),
        (
            r#"box_length = "20 cm""#,
            r#"box_length = "1 cm""#,
            "4 grain diameters",
        ),
        (
            r#"material = "paper""#,
            "material = \"paper\"\nradius_spread = 1.0",
            "radius_spread",
        ),
        (
            r#"material = "paper""#,
            "material = \"paper\"\ndensity = 0",
            "damper.grains.density",
        ),
        (
            r#"amplitude = "6 mm""#,
            r#"amplitude = "nan mm""#,
            "mechanism.amplitude",
        ),
        (
            r#"amplitude = "6 mm""#,
            r#"amplitude = inf"#,
            "mechanism.amplitude",
        ),
        (
            r#"material = "paper""#,
            r#"material = { youngs_modulus = "200 GPa", poisson_ratio = 0.5, restitution = 0.9, mu = 0.3, density = 7850 }"#,
            "poisson_ratio",
        ),
        (
            r#"material = "paper""#,
            r#"material = { youngs_modulus = "200 GPa", poisson_ratio = 0.3, restitution = 1.2, mu = 0.3, density = 7850 }"#,
            "(0, 1]",
        ),
        (
            r#"material = "paper""#,
            r#"material = { y_star = 7.5e6, a = 1e-5, gamma_s = 30, mu = -0.1 }"#,
            "μ must be ≥ 0",
        ),
        (
            r#"material = "paper""#,
            r#"material = { y_star = 7.5e6, a = 1e-5, restitution = 0.9, gamma_s = 30, mu = 0.1 }"#,
            "mixes the two forms",
        ),
    ];
    for (from, to, wanted) in cases {
        let text = small("").replace(from, to);
        assert_ne!(text, small(""), "{from} not found");
        let err = parse_design(&text, "t", &Overrides::default())
            .expect_err(to)
            .to_string();
        assert!(
            err.contains(wanted),
            "{to}: message lacks {wanted:?}:\n{err}"
        );
    }
    let text = small("[run]\ncycles_avg = 0");
    let err = parse_design(&text, "t", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("run.cycles_avg"), "{err}");
    let text = small("").replace(r#"amplitude = "6 mm""#, "acceleration = 2.0") + "\n";
    let text = format!("gravity = 0\n{text}");
    let err = parse_design(&text, "t", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("mechanism.acceleration") && err.contains("gravity = 0"),
        "{err}"
    );
}

#[test]
fn acceleration_and_fill_fraction_resolve() {
    let text = small("")
        .replace(r#"amplitude = "6 mm""#, "acceleration = 2.0")
        .replace("count = 100", "fill_fraction = 0.5");
    let d = parse_design(&text, "t", &Overrides::default()).unwrap();
    let omega = 2.0 * PI * 20.0;
    assert!(rel(d.mechanism.amplitude, 2.0 * 9.81 / (omega * omega)) < 1e-12);
    assert!(rel(d.damper.fill_fraction().unwrap(), 0.5) < 2e-3);
    let area = PI * 0.002f64.powi(2) * (1.0 + 0.01 / 3.0);
    let expected = (0.5 * 0.82 * 0.2 * 0.1 / area).round() as usize;
    assert_eq!(d.damper.grains, expected);
    assert_eq!(d.damper.radius_spread, 0.1, "default spread");
}

#[test]
fn overrides_replace_file_values() {
    let o = Overrides {
        frequency: Some("35 Hz".into()),
        velocity_amplitude: Some("60 cm/s".into()),
        cycles_skip: Some(5),
        cycles_avg: Some(7),
        seed: Some(42),
        grains: Some(200),
        ..Overrides::default()
    };
    let text = small("").replace("count = 100", "fill_fraction = 0.3");
    let d = parse_design(&text, "t", &o).unwrap();
    assert_eq!(d.mechanism.frequency, 35.0);
    assert!(rel(d.mechanism.amplitude, 0.6 / (2.0 * PI * 35.0)) < 1e-12);
    assert_eq!(d.run.cycles_skip, 5);
    assert_eq!(d.run.cycles_avg, 7);
    assert_eq!(d.run.seed, 42);
    assert_eq!(d.damper.grains, 200);

    let o = Overrides {
        amplitude: Some("0.4 mm".into()),
        ..Overrides::default()
    };
    let d = parse_design(&small(""), "t", &o).unwrap();
    assert!(rel(d.mechanism.amplitude, 4e-4) < 1e-12);

    let o = Overrides {
        frequency: Some("20furlongs".into()),
        ..Overrides::default()
    };
    let err = parse_design(&small(""), "t", &o).unwrap_err().to_string();
    assert!(err.starts_with("--frequency"), "{err}");
    assert!(
        err.contains("unknown unit \"furlongs\"") && err.contains("rpm"),
        "{err}"
    );

    let o = Overrides {
        frequency: Some("-3 Hz".into()),
        ..Overrides::default()
    };
    let err = parse_design(&small(""), "t", &o).unwrap_err().to_string();
    assert!(
        err.contains("mechanism.frequency (from --frequency)"),
        "{err}"
    );

    let o = Overrides {
        grains: Some(0),
        ..Overrides::default()
    };
    let err = parse_design(&small(""), "t", &o).unwrap_err().to_string();
    assert!(err.contains("--grains"), "{err}");

    let o = Overrides {
        amplitude: Some("1 mm".into()),
        velocity_amplitude: Some("1 m/s".into()),
        ..Overrides::default()
    };
    let err = parse_design(&small(""), "t", &o).unwrap_err().to_string();
    assert!(
        err.contains("--amplitude") && err.contains("--velocity-amplitude"),
        "{err}"
    );

    let err = parse_cli_quantity("--frequency", "6 mm", Kind::Frequency)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("--frequency = \"6 mm\""), "{err}");
}

#[test]
fn tune_section_resolves() {
    let text = small(
        r#"
[tune]
variable = "both"
fill_fraction_bounds = [0.2, 0.9]
box_length_bounds = ["5 cm", "30 cm"]
objective = "zeta"
max_added_mass_ratio = 0.1
max_wall_time = "2 min"
"#,
    );
    let d = parse_design(&text, "t", &Overrides::default()).unwrap();
    let t = d.tune.clone().unwrap();
    assert_eq!(t.variable, TuneVariable::Both);
    assert_eq!(t.objective, Objective::Zeta);
    assert_eq!(t.fill_fraction_bounds, Some((0.2, 0.9)));
    assert_eq!(t.box_length_bounds, Some((0.05, 0.3)));
    assert_eq!(t.max_added_mass_ratio, Some(0.1));
    assert_eq!(t.max_simulations, 20);
    assert_eq!(t.max_wall_time, Some(120.0));
    assert_round_trip(&d);
    let space = parse_design(
        &format!("gravity = 0\n{text}"),
        "space",
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(space.gravity, 0.0);
    assert_round_trip(&space);
}

fn assert_round_trip(d: &Design) {
    let text = d.to_resolved_toml();
    let back = parse_design(&text, "other", &Overrides::default())
        .unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&back, d, "\n{text}");
}

#[test]
fn resolved_toml_reads_back_to_the_same_design() {
    assert_round_trip(&paper());
    let text = format!(
        "name = \"with \\\"quotes\\\" and all\"\ngravity = \"981 cm/s^2\"\n{}",
        small(
            r#"
[run]
dt = "1 us"
threads = 2
velocity_field = [40, 30]
initial_speed = "30 cm/s"
steps_per_contact = 64.5

[tune]
variable = "box_length"
box_length_bounds = ["5 cm", "30 cm"]
objective = "c_eq"
max_simulations = 12

[report]
dir = "out/here"
"#
        )
        .replace(r#"material = "paper""#, "material = \"paper\"\nradius_spread = 0.0")
        .replace(r#"box_height = "10 cm""#, "box_height = \"10 cm\"\nwall_material = { y_star = \"1 GPa\", a = \"3 us\", gamma_s = 0, mu = 0.1 }")
    );
    let d = parse_design(&text, "t", &Overrides::default()).unwrap();
    assert_eq!(d.gravity, 9.81);
    assert_eq!(d.damper.wall_law.y_star, 1e9);
    assert_eq!(d.report.dir, Path::new("out/here"));
    assert_round_trip(&d);
}

#[test]
fn every_shipped_example_reads_back_from_its_resolved_file() {
    // The resolved file repeats the job: a vertical mode keeps its direction and a [response]
    // section its settings (both were once dropped).
    let dir = root().join("designs/examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    for f in &files {
        let d = load_design(f, &Overrides::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_round_trip(&d);
    }
    let vertical = load_design(&dir.join("vertical-mode.toml"), &Overrides::default()).unwrap();
    let text = vertical.to_resolved_toml();
    assert!(text.contains("direction = \"vertical\""), "{text}");
    assert!(text.contains("[response]"), "{text}");
}

#[test]
fn the_sweep_settles_until_the_bare_modes_transient_is_gone() {
    // Not given: the bed settles 20 cycles; the sweep ln(1000)/(2π ζ_s) cycles, 20 to 500.
    let settings = |extra: &str| {
        parse_design(
            &small(&format!("[response]\n{extra}")),
            "t",
            &Overrides::default(),
        )
        .unwrap()
        .response
    };
    for (zeta, sweep) in [(0.02, 55), (0.05, 22), (0.2, 20), (0.0, 500)] {
        let r = settings(&format!("modal_damping = {zeta}"));
        assert_eq!(r.bed_settle_cycles(), 20, "ζ_s = {zeta}");
        assert_eq!(r.sweep_settle_cycles(), sweep, "ζ_s = {zeta}");
    }
    let r = settings("modal_damping = 0.02");
    assert!(r.sweep_transient_left() <= 1e-3 && r.sweep_transient_left() > 0.9e-3);
    // Given: both, as given, and what the sweep leaves of a step is stated.
    let r = settings("modal_damping = 0.02\nsettle_cycles = 7");
    assert_eq!((r.bed_settle_cycles(), r.sweep_settle_cycles()), (7, 7));
    assert!((r.sweep_transient_left() - (-std::f64::consts::TAU * 0.02 * 7.0).exp()).abs() < 1e-15);
}

#[test]
fn engineering_presets_resolve_to_a_contact_law() {
    for name in ["steel", "glass", "lead", "nylon"] {
        let text = small("").replace(r#"material = "paper""#, &format!("material = \"{name}\""));
        let d = parse_design(&text, name, &Overrides::default()).unwrap_or_else(|e| panic!("{e}"));
        assert!(d.damper.grain_law.a > 0.0);
        assert_round_trip(&d);
    }
}

#[test]
fn engineering_form_without_a_solver_is_a_clear_error_or_a_law() {
    // With the stub solver this is an error naming the material; with the real one, a law with
    // Y* = Y/(1−ν²). Either way no panic.
    let text = small("").replace(r#"material = "paper""#, r#"material = "steel""#);
    match parse_design(&text, "s", &Overrides::default()) {
        Ok(d) => assert!(rel(d.damper.grain_law.y_star, 200e9 / (1.0 - 0.29f64.powi(2))) < 1e-12),
        Err(e) => {
            let e = e.to_string();
            assert!(
                e.contains("damper.grains.material") && e.contains("restitution"),
                "{e}"
            );
        }
    }
}

/// Issue 16: extreme numbers are refused against their physical range, naming the field, with
/// no inf, NaN or overflowed count in the message; the right field is blamed; g = 0 needs a lid.
#[test]
fn extreme_values_are_refused_against_their_range() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            r#"frequency = "20 Hz""#,
            "frequency = 1e308",
            &["mechanism.frequency = 1e308", "from 0.001 to 1e5 Hz"],
        ),
        (
            r#"frequency = "20 Hz""#,
            "frequency = 1e-300",
            &["mechanism.frequency = 1e-300", "from 0.001 to 1e5 Hz"],
        ),
        (
            r#"frequency = "20 Hz""#,
            r#"frequency = "1e300 MHz""#,
            &["mechanism.frequency"],
        ),
        (
            r#"amplitude = "6 mm""#,
            r#"amplitude = "1e-300 m""#,
            &["mechanism.amplitude", "a nanometre"],
        ),
        // 1 km/s at 20 Hz: Aω out of range though A (8 m) is within its own.
        (
            r#"amplitude = "6 mm""#,
            r#"amplitude = "8 m""#,
            &["mechanism.amplitude", "Aω = 1005 m/s", "1000 m/s"],
        ),
        (
            r#"material = "paper""#,
            r#"material = { y_star = 1e300, a = 1e-5, gamma_s = 30, mu = 0.1 }"#,
            &["y_star = 1e300"],
        ),
        // A 20 cm grain in a 20 cm box: the radius is blamed, the box named beside it.
        (
            r#"radius = "2 mm""#,
            r#"radius = "20 cm""#,
            &[
                "damper.grains.radius = \"20 cm\"",
                "damper.box_length = \"20 cm\"",
            ],
        ),
        (
            "[damper.grains]",
            "[run]\ncycles_avg = 1000000000\n[damper.grains]",
            &["run.cycles_avg"],
        ),
        (
            "[damper.grains]",
            "[run]\nmax_memory = \"5 furlong\"\n[damper.grains]",
            &["run.max_memory", "GiB"],
        ),
        (
            "[damper.grains]",
            "[run]\nmax_memory = 1e300\n[damper.grains]",
            &["run.max_memory", "1 TiB"],
        ),
    ];
    for (from, to, wanted) in cases {
        let text = small("").replace(from, to);
        assert_ne!(text, small(""), "{from} not found");
        let err = parse_design(&text, "t", &Overrides::default())
            .expect_err(to)
            .to_string();
        for w in *wanted {
            assert!(err.contains(w), "{to}: message lacks {w:?}:\n{err}");
        }
        for bad in ["inf", "NaN", "18446744073709551615"] {
            assert!(
                !err.split(|c: char| !c.is_alphanumeric()).any(|w| w == bad),
                "{to}: {bad} in {err}"
            );
        }
    }
    // g = 0 with an open top is refused; with a lid it loads.
    let open = format!("gravity = 0\n{}", small(""))
        .replace(r#"box_height = "10 cm""#, r#"box_height = "open""#);
    let err = parse_design(&open, "t", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("gravity = 0") && err.contains("box_height"),
        "{err}"
    );
    let lid = format!("gravity = 0\n{}", small(""));
    parse_design(&lid, "t", &Overrides::default()).expect("g = 0 in a closed box loads");
    // The memory budget comes through the resolved TOML.
    let d = parse_design(
        &small("[run]\nmax_memory = \"2 GiB\""),
        "t",
        &Overrides::default(),
    )
    .unwrap();
    assert_eq!(d.run.max_memory, 2.0 * 1024f64.powi(3));
    let again = parse_design(&d.to_resolved_toml(), "t", &Overrides::default()).unwrap();
    assert_eq!(again.run.max_memory, d.run.max_memory);
}
