//! Rest: a pile poured into a closed box under gravity, without drive, comes to rest and stays
//! there; and the neighbour list finds exactly the contacts a brute-force search finds.

mod common;

use common::paper_law;
use common::reference::hertz_duration;
use granular_damper::core::container::Container;
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::math::Vec2;
use granular_damper::core::neighbors::{brute_force_contacts, list_contacts};
use granular_damper::core::particles::{sphere_mass, Particles};
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;

const G: f64 = 9.81;
const RADIUS: f64 = 0.01;
const DENSITY: f64 = 1000.0;
const GRAINS: usize = 200;
const LENGTH: f64 = 0.5;
const HEIGHT: f64 = 0.4;

fn pile_model() -> Model {
    Model {
        grain_law: paper_law(),
        wall_law: paper_law(),
        container: Container {
            length: LENGTH,
            height: Some(HEIGHT),
        },
        drive: Drive::Fixed,
        gravity: G,
    }
}

/// 200 grains scattered over the whole closed 0.5 m × 0.4 m box (the bed at rest is ~0.15 m) with small random velocities; dt = Hertz
/// time of the lightest pair at twice the free-fall speed from the lid, / 50 (the default).
fn poured() -> (Scene, f64) {
    let model = pile_model();
    let init = InitialState {
        grains: GRAINS,
        radius: RADIUS,
        radius_spread: 0.1,
        density: DENSITY,
        shape: Default::default(),
        region_height: HEIGHT,
        speed: 0.1,
        seed: 5,
    };
    let particles = random_bed(&model.container, &init).unwrap();
    let v_fall = (2.0 * G * HEIGHT).sqrt();
    let m_min = sphere_mass(0.9 * RADIUS, DENSITY);
    let dt = hertz_duration(paper_law().y_star, 0.45 * RADIUS, 0.5 * m_min, 2.0 * v_fall) / 50.0;
    (Scene::new(particles), dt)
}

/// The engine's energy guard switched off (see `resting_grains_do_not_trip_the_energy_guard`:
/// it reports a pile at rest as unstable once its kinetic energy is ~1e-13 J).
fn no_guard() -> Limits {
    Limits {
        ledger_window: u64::MAX,
        ..Limits::default()
    }
}

#[test]
fn poured_pile_comes_to_rest_and_stays() {
    let (mut scene, dt) = poured();
    let mut sim = Simulation::new(pile_model(), dt, &scene, no_guard()).unwrap();
    let m = sphere_mass(RADIUS, DENSITY);
    // Kinetic energy (translation + rotation) per grain in units of m g R.
    let scale = GRAINS as f64 * m * G * RADIUS;
    let ke = |r: &granular_damper::core::record::StepRecord| (r.kinetic + r.rotational) / scale;
    let every = (0.25 / dt).round() as u64;
    let mut t = 0.0;
    let mut history = Vec::new();
    // Phase 1: 2.5 s to settle.
    for _ in 0..10 {
        sim.run(&mut scene, every, &mut ()).unwrap();
        t += every as f64 * dt;
        let k = ke(sim.last_record());
        history.push((t, k));
        println!(
            "t = {t:.2} s: KE/(N m g R) = {k:.3e}, contacts {}",
            sim.last_record().sums.grain_contacts
        );
    }
    let at_rest = history.last().unwrap().1;
    // At rest within 2.5 s: below 1e-6 m g R per grain (a speed ~ 4e-4 m/s, 1e-4 of the fall
    // speed). The pile's vibrations decay at about a ω₀²/2 ≈ 4 /s in amplitude on the resting
    // contacts (observed: KE falls ×3.5 every 0.25 s once settled, 1e-6 is crossed at ~1.7 s
    // and 5e-9 is reached at 2.5 s).
    assert!(
        at_rest < 1e-6,
        "not at rest after 2.5 s: KE = {at_rest:.3e} m g R per grain"
    );
    // Phase 2: 1 more second. It stays at rest: the kinetic energy never climbs above 10× its
    // value at t = 2.5 s nor above the rest threshold (a creeping or self-exciting pile would).
    let mut worst = 0.0f64;
    for _ in 0..4 {
        sim.run(&mut scene, every, &mut ()).unwrap();
        t += every as f64 * dt;
        let k = ke(sim.last_record());
        println!("t = {t:.2} s: KE/(N m g R) = {k:.3e}");
        worst = worst.max(k);
    }
    assert!(
        worst < 1e-6 && worst < 10.0 * at_rest,
        "the pile did not stay at rest: KE rose to {worst:.3e} m g R per grain"
    );
    // What is left (observed: ~4.5e-8 m g R per grain, constant from t ≈ 3 s) is a rattler: one
    // grain rolling without slip on the floor in a cavity of the pile at ~1 mm/s (the model
    // has no rolling resistance, and at such speeds ε → 1). Printed for the record.
    let p = &scene.particles;
    let fastest = (0..p.len())
        .max_by(|&a, &b| p.vel[a].norm().total_cmp(&p.vel[b].norm()))
        .unwrap();
    println!(
        "fastest grain {fastest}: pos {:?} vel {:?} R Ω {:.3e}",
        p.pos[fastest],
        p.vel[fastest],
        p.omega[fastest] * p.radius[fastest]
    );
    // The grains are in the lower part of the box, none above half the height.
    let top = scene.particles.pos.iter().map(|p| p.y).fold(0.0, f64::max);
    assert!(top < 0.5 * HEIGHT, "a grain rests at y = {top}");
    // The neighbour list on the pile.
    assert_eq!(
        list_contacts(sim.neighbors(), &scene.particles),
        brute_force_contacts(&scene.particles)
    );
}

#[test]
fn neighbour_list_matches_brute_force_on_the_pile_throughout() {
    // Every 50 steps of the first second of the pour (the list is rebuilt hundreds of times,
    // the pile forms), the list's contacts are exactly the brute-force contacts: not a
    // superset, not a subset.
    let (mut scene, dt) = poured();
    let mut sim = Simulation::new(pile_model(), dt, &scene, no_guard()).unwrap();
    let mut checks = 0;
    let mut max_contacts = 0;
    for _ in 0..1000 {
        sim.run(&mut scene, 50, &mut ()).unwrap();
        let brute = brute_force_contacts(&scene.particles);
        assert_eq!(
            list_contacts(sim.neighbors(), &scene.particles),
            brute,
            "at step {}",
            scene.step
        );
        max_contacts = max_contacts.max(brute.len());
        checks += 1;
    }
    println!(
        "{checks} checks, up to {max_contacts} contacts, {} rebuilds",
        sim.neighbor_builds()
    );
    assert!(
        sim.neighbor_builds() > 50,
        "too few rebuilds ({}) to test them",
        sim.neighbor_builds()
    );
    assert!(max_contacts > GRAINS, "too few contacts ({max_contacts})");
}

/// A random dense state: polydisperse grains placed at random with overlaps allowed up to 40 %
/// of the smaller radius (rejection sampling), in a closed box, with random velocities.
fn dense_random(n: usize, side: f64, seed: u64) -> Particles {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut p = Particles::default();
    let mut tries = 0;
    while p.len() < n {
        tries += 1;
        assert!(tries < 10_000_000, "could not place {n} grains");
        let r = RADIUS * (0.8 + 0.4 * rnd());
        let pos = Vec2::new(r + (side - 2.0 * r) * rnd(), r + (side - 2.0 * r) * rnd());
        let ok = (0..p.len())
            .all(|j| (p.pos[j] - pos).norm() > p.radius[j] + r - 0.4 * r.min(p.radius[j]));
        if ok {
            let vel = Vec2::new(rnd() - 0.5, rnd() - 0.5) * 4.0;
            p.push_sphere(pos, vel, r, DENSITY);
        }
    }
    p
}

#[test]
fn neighbour_list_matches_brute_force_on_a_dense_random_state() {
    // 500 grains at packing fraction ~0.7 with overlaps: many contacts at once, and then every
    // step of a violent expansion (speeds of metres per second, rebuilds every few steps).
    let side = 0.45;
    let particles = dense_random(500, side, 42);
    let model = Model {
        grain_law: paper_law(),
        wall_law: paper_law(),
        container: Container {
            length: side,
            height: Some(side),
        },
        drive: Drive::Fixed,
        gravity: 0.0,
    };
    let mut scene = Scene::new(particles);
    let m_min = sphere_mass(0.8 * RADIUS, DENSITY);
    let dt = hertz_duration(paper_law().y_star, 0.4 * RADIUS, 0.5 * m_min, 30.0) / 50.0;
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    let initial = brute_force_contacts(&scene.particles);
    println!("dense state: {} contacts among 500 grains", initial.len());
    assert!(initial.len() > 400, "not dense: {} contacts", initial.len());
    assert_eq!(list_contacts(sim.neighbors(), &scene.particles), initial);
    for _ in 0..1500 {
        sim.step(&mut scene).unwrap();
        assert_eq!(
            list_contacts(sim.neighbors(), &scene.particles),
            brute_force_contacts(&scene.particles),
            "at step {}",
            scene.step
        );
    }
    println!("{} rebuilds in 1500 steps", sim.neighbor_builds());
    assert!(
        sim.neighbor_builds() > 20,
        "too few rebuilds ({})",
        sim.neighbor_builds()
    );
}

#[test]
fn resting_grains_do_not_trip_the_energy_guard() {
    // Regression (found by this suite, fixed with a roundoff floor): the energy-ledger guard in `Simulation::check` compares
    // `change − budget` with `0.1 · scale + 1e-300`, `scale = |W_walls| + W_diss + 0.01 (K + K_rot)`.
    // For grains at rest every term of `scale` is ~0 while `change` (the difference of two
    // total energies of order m g y) carries floating-point roundoff of ~1e-16 |E|, so a state
    // at rest is reported as "Unstable" at the first window whose roundoff is positive. Seen on
    // the poured pile at t = 4.45 s (KE ~ 1e-12 m g R per grain): "the grains gained -3.997e-15 J
    // in 1000 steps while the walls injected only -4.790e-15 J net of dissipation".
    // Here: a row of ten grains resting on the floor at their static compression, default
    // limits: at step 1000 (the first window) the engine reports "the grains gained 0.000e0 J in
    // 1000 steps while the walls injected only -1.285e-31 J net of dissipation" — the change is
    // exactly zero, the budget is minus a roundoff-level dissipation, and 0.1·scale ≈ 1e-32.
    // Fix suggestion: give `scale` a roundoff floor, e.g. `+ 1e-12 * (|potential| + elastic +
    // kinetic + rotational)`, or compare with `<=` plus such a floor.
    let law = paper_law();
    let m = sphere_mass(RADIUS, DENSITY);
    let xi_eq = (1.5 * m * G / (law.y_star * RADIUS.sqrt())).powf(2.0 / 3.0);
    let mut p = Particles::default();
    for k in 0..10 {
        p.push_sphere(
            Vec2::new(0.02 + 0.03 * k as f64, RADIUS - xi_eq),
            Vec2::zeros(),
            RADIUS,
            DENSITY,
        );
    }
    let mut scene = Scene::new(p);
    let mut sim = Simulation::new(pile_model(), 2e-5, &scene, Limits::default()).unwrap();
    let result = sim.run(&mut scene, 20_000, &mut ());
    assert!(
        result.is_ok(),
        "grains at rest were reported unstable: {result:?}"
    );
    let k = sim.last_record().kinetic;
    assert!(k < 1e-20, "the resting row moved: KE = {k:.3e} J");
}
