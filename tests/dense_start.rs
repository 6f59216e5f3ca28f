//! Full boxes start (issue 14): a closed box filled above what the loose start lattice holds is
//! poured (frictionless, under gravity, or under a compaction gravity towards the floor at
//! g = 0) and closed; a bed that does not fit even poured is refused with the height it reached.

use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::run::{self as runner, RunError};

/// Paper grains of 5 mm in a closed 20 × 8 cm box at 20 Hz, Aω = 1 m/s.
fn full(fill: f64, gravity: &str) -> Design {
    let text = format!(
        r#"
name = "full"
{gravity}
[mechanism]
frequency = "20 Hz"
velocity_amplitude = "1 m/s"
[damper]
box_length = "20 cm"
box_height = "8 cm"
[damper.grains]
fill_fraction = {fill}
radius = "5 mm"
radius_spread = 0.1
material = "paper"
[run]
cycles_skip = 2
cycles_avg = 2
"#
    );
    parse_design(&text, "full", &Overrides::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// The scene is inside the box: every grain between the walls and under the lid, overlaps small.
fn assert_inside(d: &Design, scene: &granular_damper::core::scene::Scene) {
    let (l, h) = (d.damper.box_length, d.damper.box_height.unwrap());
    let p = &scene.particles;
    assert_eq!(p.len(), d.damper.grains);
    for (x, r) in p.pos.iter().zip(&p.radius) {
        // Resting grains press into the walls by a few per cent of their radius at most.
        let slack = 0.05 * r;
        assert!(
            x.x >= r - slack && x.x <= l - r + slack,
            "x = {} (r = {r})",
            x.x
        );
        assert!(
            x.y >= r - slack && x.y <= h - r + slack,
            "y = {} (r = {r})",
            x.y
        );
    }
    assert!(
        p.vel.iter().all(|v| v.x == 0.0 && v.y == 0.0),
        "starts at rest"
    );
}

#[test]
fn fills_up_to_095_start_and_run() {
    for fill in [0.9, 0.95] {
        let d = full(fill, "");
        let plan = runner::plan_in::<Plane>(&d).unwrap_or_else(|e| panic!("fill {fill}: {e}"));
        let scene = runner::initial_scene(&plan).unwrap_or_else(|e| panic!("fill {fill}: {e}"));
        assert_inside(&d, &scene);
        let out = runner::run(&plan, None, &mut ()).unwrap_or_else(|e| panic!("fill {fill}: {e}"));
        assert!(out.measurement.b.is_finite() && out.measurement.b > 0.0);
    }
}

#[test]
fn a_full_box_at_zero_gravity_is_compacted_and_starts() {
    let d = full(0.9, "gravity = 0.0");
    let plan = runner::plan_in::<Plane>(&d).unwrap();
    let scene = runner::initial_scene(&plan).unwrap();
    assert_inside(&d, &scene);
}

#[test]
fn a_loose_fill_keeps_the_lattice_start() {
    // 0.4 fits the lattice: the start is the scattered bed, with its random velocities.
    let d = full(0.4, "");
    let scene = runner::initial_scene(&runner::plan_in::<Plane>(&d).unwrap()).unwrap();
    assert!(scene.particles.vel.iter().any(|v| v.x != 0.0));
}

#[test]
fn an_overfull_box_is_refused_with_the_height_reached() {
    let d = full(1.0, "");
    let plan = runner::plan_in::<Plane>(&d).expect("refused only when poured");
    match runner::initial_scene(&plan) {
        Err(e @ RunError::BedTooHigh { .. }) => {
            assert!(e.is_refusal());
            let msg = e.to_string();
            assert!(
                msg.contains("damper.grains") && msg.contains("above its height 0.08 m"),
                "{msg}"
            );
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("a fill of 1.0 of paper grains should not fit poured"),
    }
}
