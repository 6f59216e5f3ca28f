//! Box-length tuning holds what the design gives (issue 14): a given `count` stays the count, a
//! given `fill_fraction` is followed, `[tune] hold` chooses explicitly, and the 2-D
//! (Nelder–Mead) path of `damper design` runs end to end.

use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::design::job::{self as sizing, Hooks, JobSettings};
use granular_damper::design::variants::design_at;
use granular_damper::report::design_report::{self, BedPictures};
use granular_damper::report::markdown;
use granular_damper::run as runner;

/// 150 grains (or a fill) in a closed 75 × 10 cm box at g = 0, 10 Hz, A = 5 cm: the issue's case.
fn closed(grains: &str, tune: &str) -> String {
    format!(
        r#"
name = "hold"
gravity = 0.0
[mechanism]
frequency = "10 Hz"
amplitude = "5 cm"
[damper]
box_length = "75 cm"
box_height = "10 cm"
[damper.grains]
{grains}
radius = "1 cm"
material = "paper"
[tune]
variable = "box_length"
box_length_bounds = ["60 cm", "90 cm"]
objective = "power"
{tune}
"#
    )
}

fn parse(text: &str) -> Result<Design, String> {
    parse_design(text, "hold", &Overrides::default()).map_err(|e| e.to_string())
}

#[test]
fn a_given_count_survives_box_length_tuning() {
    let d = parse(&closed("count = 150", "")).unwrap();
    for l in [0.6, 0.7, 0.75, 0.9] {
        assert_eq!(design_at(&d, &[l]).damper.grains, 150, "L = {l}");
        assert_eq!(design_at(&d, &[l]).damper.box_length, l);
    }
    // The resolved design file says what is held, and reads back to the same design.
    assert!(
        d.to_resolved_toml().contains("hold = \"count\""),
        "{}",
        d.to_resolved_toml()
    );
    assert_eq!(parse(&d.to_resolved_toml()).unwrap().tune, d.tune);
}

#[test]
fn holding_the_fill_fraction_is_explicit_and_moves_the_count() {
    let d = parse(&closed("count = 150", "hold = \"fill_fraction\"")).unwrap();
    let short = design_at(&d, &[0.6]).damper.grains;
    let long = design_at(&d, &[0.9]).damper.grains;
    // N ∝ L at a fixed fill: 150 · 0.6/0.75 = 120, 150 · 0.9/0.75 = 180 (± rounding).
    assert!((119..=121).contains(&short), "{short}");
    assert!((179..=181).contains(&long), "{long}");
    // A design given as a fill fraction holds the fill by default.
    let f = parse(&closed("fill_fraction = 0.5", "")).unwrap();
    assert!(design_at(&f, &[0.9]).damper.grains > design_at(&f, &[0.6]).damper.grains);
}

#[test]
fn hold_is_refused_where_it_means_nothing_or_cannot_be_met() {
    // hold with a tuned fill fraction.
    let text = closed("count = 150", "hold = \"count\"").replace(
        "variable = \"box_length\"\nbox_length_bounds = [\"60 cm\", \"90 cm\"]",
        "variable = \"fill_fraction\"\nfill_fraction_bounds = [0.2, 0.8]",
    );
    let e = parse(&text).unwrap_err();
    assert!(e.contains("tune.hold") && e.contains("box_length"), "{e}");
    // A held count that overfills the shortest box.
    let e = parse(&closed("count = 150", "").replace("\"60 cm\"", "\"40 cm\"")).unwrap_err();
    assert!(
        e.contains("tune.box_length_bounds") && e.contains("150 grains"),
        "{e}"
    );
    // Unknown values are refused by name.
    let e = parse(&closed("count = 150", "hold = \"mass\"")).unwrap_err();
    assert!(e.contains("hold") && e.contains("mass"), "{e}");
}

/// The 2-D path (fill fraction and box length, Nelder–Mead) of `damper design`, end to end on a
/// tiny closed box: it runs, stays inside the bounds, logs 2-D points and reports an optimum
/// that is its best evaluation.
#[test]
fn two_variable_design_job_runs_end_to_end() {
    let text = r#"
name = "tiny2d"
[mechanism]
frequency = "20 Hz"
velocity_amplitude = "1 m/s"
modal_mass = "2 kg"
[damper]
box_length = "10 cm"
box_height = "8 cm"
[damper.grains]
fill_fraction = 0.4
radius = "5 mm"
material = "paper"
[run]
cycles_skip = 4
cycles_avg = 6
# The job is under test, not the contact law: the paper's soft grains compress by ~0.3 R here.
max_overlap = 1.0
[tune]
variable = "both"
fill_fraction_bounds = [0.2, 0.6]
box_length_bounds = ["8 cm", "14 cm"]
objective = "power"
max_simulations = 8
"#;
    let design = parse(text).unwrap();
    let settings = JobSettings {
        seeds: 1,
        robustness_seeds: 1,
        ..JobSettings::default()
    };
    let mut log = |_: &str| {};
    let mut on_run = |_: &str, n: usize| -> Vec<Box<dyn runner::Progress + Send>> {
        (0..n)
            .map(|_| Box::new(()) as Box<dyn runner::Progress + Send>)
            .collect()
    };
    let outcome = sizing::run_job(
        &design,
        &settings,
        &mut Hooks {
            log: &mut log,
            on_run: &mut on_run,
        },
    )
    .expect("the 2-D job runs");
    let t = outcome.tuning.as_ref().expect("tuned");
    assert_eq!(t.variables, vec!["fill_fraction", "box_length"]);
    assert!(
        t.log.len() >= 3,
        "at least the initial simplex: {}",
        t.log.len()
    );
    assert!(t.simulations <= 8, "budget kept: {}", t.simulations);
    for e in &t.log {
        assert_eq!(e.x.len(), 2);
        assert!((0.2..=0.6).contains(&e.x[0]), "{:?}", e.x);
        assert!((0.08..=0.14).contains(&e.x[1]), "{:?}", e.x);
    }
    let best = t
        .log
        .iter()
        .filter(|e| e.feasible && e.failed.is_none())
        .map(|e| e.value)
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(t.best_value, best);
    assert!(outcome.optimum.is_some(), "the optimum was confirmed");
    let opt = outcome
        .optimum_toml
        .as_ref()
        .expect("optimum design written");
    assert!(opt.contains("box_length"), "{opt}");
    // The report says how the count moved, from the log: here it followed the fill fraction.
    let lo = t.log.iter().map(|e| e.grains).min().unwrap();
    let hi = t.log.iter().map(|e| e.grains).max().unwrap();
    assert!(lo < hi, "the fill fraction moved the count: {lo}..{hi}");
    let doc = design_report::document(&outcome, &design, &[], &[], &BedPictures::default());
    let md = markdown::render(&doc);
    assert!(
        md.contains(&format!("from {lo} to {hi} grains")),
        "{}",
        md.lines()
            .filter(|l| l.contains("grain count"))
            .collect::<Vec<_>>()
            .join("\n")
    );
}
