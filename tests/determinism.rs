//! Determinism: the same design and seed give bit-identical results; another seed does not.

mod common;

use granular_damper::core::plane::Plane;
use granular_damper::run as runner;

fn run(seed: u64) -> runner::RunOutput {
    let mut d = common::paper_design(20.0, 1.5, 400);
    d.run.cycles_skip = 1;
    d.run.cycles_avg = 2;
    d.run.seed = seed;
    let plan = runner::plan_in::<Plane>(&d).unwrap();
    runner::run(&plan, None, &mut ()).unwrap()
}

#[test]
fn same_seed_gives_bit_identical_results() {
    let (a, b) = (run(7), run(7));
    // `==` on f64 throughout: not "close", identical.
    assert_eq!(a.measurement, b.measurement);
    assert_eq!(a.measurement.b.to_bits(), b.measurement.b.to_bits());
    assert_eq!(a.cycles, b.cycles);
    assert_eq!(a.final_scene, b.final_scene);
    assert_eq!(a.neighbor_builds, b.neighbor_builds);
    // The initial state alone too.
    let mut d = common::paper_design(20.0, 1.5, 400);
    d.run.seed = 7;
    let plan = runner::plan_in::<Plane>(&d).unwrap();
    assert_eq!(
        runner::initial_scene(&plan).unwrap(),
        runner::initial_scene(&plan).unwrap()
    );
}

#[test]
fn different_seed_gives_a_different_state() {
    let (a, b) = (run(7), run(8));
    assert_ne!(
        a.final_scene.as_plane().unwrap().particles.pos,
        b.final_scene.as_plane().unwrap().particles.pos
    );
    assert_ne!(a.measurement.b, b.measurement.b);
    let mut d = common::paper_design(20.0, 1.5, 400);
    d.run.seed = 7;
    let s7 = runner::initial_scene(&runner::plan_in::<Plane>(&d).unwrap()).unwrap();
    d.run.seed = 8;
    let s8 = runner::initial_scene(&runner::plan_in::<Plane>(&d).unwrap()).unwrap();
    // Every grain starts somewhere else (not just a permutation of one grain).
    let same = s7
        .particles
        .pos
        .iter()
        .zip(&s8.particles.pos)
        .filter(|(p, q)| p == q)
        .count();
    assert!(
        same < 5,
        "{same} of 400 grains start at the same place for seeds 7 and 8"
    );
}
