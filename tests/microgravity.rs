//! A dense bed at g = 0 (issue 14): the map knows the collect-and-collide regime and predicts
//! its dissipated power with the inelastic-block model (src/physics/block.rs), checked here
//! against the model's analytic optimum and against a simulation of a dense closed box.

use std::f64::consts::PI;

use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::physics::block::{self, inelastic_block};
use granular_damper::physics::operating::OperatingPoint;
use granular_damper::physics::regime::{classify_with, place, Calibration, Regime};
use granular_damper::run as runner;

/// At `G = πA` the block leaves each wall at `±Aω` and meets the other moving at `∓Aω`: two
/// impacts of `2 m (Aω)²` per cycle, so `Φ = 2/π`, and it always moves at `Aω`: `⟨v²⟩ = (Aω)²`.
#[test]
fn the_block_model_has_its_analytic_optimum() {
    let s = inelastic_block(PI);
    assert!(
        (s.power - block::OPTIMAL_POWER).abs() < 0.01 * block::OPTIMAL_POWER,
        "{s:?}"
    );
    assert!((s.mean_v2 - 1.0).abs() < 0.01, "{s:?}");
    // Rising towards the optimum over the range the model is used in.
    let phi: Vec<f64> = [2.0, 2.4, 2.8, 3.1]
        .iter()
        .map(|&g| inelastic_block(g).power)
        .collect();
    assert!(phi.windows(2).all(|w| w[0] < w[1]), "{phi:?}");
}

/// Steel grains (softened 100×) of 5 mm, 129 in a closed 30 × 5 cm box at 10 Hz, A = 2 cm,
/// g = 0: packed against a wall they leave G = 5.2 cm free, G/A = 2.6.
fn dense_closed() -> Design {
    let text = r#"
name = "dense-g0"
gravity = 0.0
[mechanism]
frequency = "10 Hz"
amplitude = "2 cm"
[damper]
box_length = "30 cm"
box_height = "5 cm"
softening = 100
[damper.grains]
count = 129
radius = "5 mm"
radius_spread = 0.1
material = "steel"
[run]
cycles_skip = 8
cycles_avg = 8
"#;
    parse_design(text, "dense-g0", &Overrides::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_g0_placement_agrees_with_a_simulation_of_a_dense_closed_box() {
    let d = dense_closed();
    let c = place(
        &d.operating_point(),
        Some(&d.bed()),
        Calibration::embedded(),
    );
    assert_eq!(c.regime, Regime::CollectAndCollide, "{}", c.verdict());
    assert!(c.predicted_b().is_none(), "no law for b here");
    let e = c.block.expect("the block estimate");
    let predicted = e.power_per_mass * d.damper.total_grain_mass();
    let out = runner::run(&runner::plan_in::<Plane>(&d).unwrap(), None, &mut ()).unwrap();
    let simulated = out.measurement.power_contacts;
    eprintln!("power: block {predicted:.2} W, simulated {simulated:.2} W");
    // Within the model's stated uncertainty; the model is an upper estimate.
    assert!(
        (simulated - predicted).abs() <= block::REL_UNCERTAINTY * predicted,
        "block {predicted} W vs simulated {simulated} W (±{} %)",
        100.0 * block::REL_UNCERTAINTY
    );
    // The gas law the map used to give at g = 0 is off by more than an order of magnitude.
    let m = &out.measurement;
    let gas_b = 0.1 * d.operating_point().velocity_amplitude() / d.damper.box_length;
    assert!(m.b > 10.0 * gas_b, "b = {} vs gas law {gas_b}", m.b);
}

#[test]
fn without_a_dense_bed_g0_has_no_law() {
    // No bed known: no b, and the reason says what to give.
    let p = OperatingPoint::new(10.0, 0.02, 0.3, 0.005, 0.0).unwrap();
    let c = classify_with(&p, Calibration::embedded());
    assert_eq!(c.regime, Regime::NoGravity);
    assert!(c.predicted_b().is_none());
    assert!(c
        .prediction
        .as_ref()
        .unwrap_err()
        .reason
        .contains("place the damper"));
    // A sparse bed (20 grains) in the same box: no block, no law.
    let mut d = dense_closed();
    d.damper.grains = 20;
    let c = place(
        &d.operating_point(),
        Some(&d.bed()),
        Calibration::embedded(),
    );
    assert_eq!(c.regime, Regime::NoGravity);
    assert!(c.block.is_none() && c.predicted_b().is_none());
    // The dense bed at a small amplitude (G/A above π): the bed need not collect, no law.
    let mut d = dense_closed();
    d.mechanism.amplitude = 0.01;
    let c = place(
        &d.operating_point(),
        Some(&d.bed()),
        Calibration::embedded(),
    );
    assert!(c.block.is_none(), "G/A = 5.2 is outside the model");
}
