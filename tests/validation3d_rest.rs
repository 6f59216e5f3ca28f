//! Rest and neighbours in 3D: a pile poured into a closed cuboid under gravity, without drive,
//! comes to rest and stays there; the cell list (3D cell keys: layers, rows, cells) finds
//! exactly the contacts a brute-force search finds, on the pile as it forms and on a dense
//! random state that blows apart.

mod common3d;

use common3d::{closed_cube, paper_law, DENSITY, G};
use granular_damper::core::container::Cuboid;
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::math::Vec3;
use granular_damper::core::neighbors::{brute_force_contacts, list_contacts};
use granular_damper::core::particles::{sphere_mass, Particles};
use granular_damper::core::record::StepRecord;
use granular_damper::core::restitution::hertz_contact_time;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::volume::Volume;

const RADIUS: f64 = 0.01;
const GRAINS: usize = 150;
const LENGTH: f64 = 0.12;
const WIDTH: f64 = 0.1;
const HEIGHT: f64 = 0.2;

fn pile_model() -> Model<Volume> {
    Model {
        grain_law: paper_law(),
        wall_law: paper_law(),
        container: Cuboid {
            length: LENGTH,
            width: WIDTH,
            height: Some(HEIGHT),
            front_back_law: None,
        },
        drive: Drive::Fixed,
        gravity: G,
    }
}

/// 150 grains scattered over the whole closed 12 × 10 × 20 cm box (the bed at rest is about
/// 8 cm) with small random velocities; dt = Hertz time of the lightest pair at twice the
/// free-fall speed from the lid, / 50 (the default).
fn poured() -> (Scene<Volume>, f64) {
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
    let dt =
        hertz_contact_time(paper_law().y_star, 0.45 * RADIUS, 0.5 * m_min, 2.0 * v_fall) / 50.0;
    (Scene::new(particles), dt)
}

/// The energy guard off: a pile at rest has a kinetic energy at roundoff level (the 2D test).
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
    let ke = |r: &StepRecord| (r.kinetic + r.rotational) / scale;
    let every = (0.25 / dt).round() as u64;
    let mut t = 0.0;
    let mut last = f64::NAN;
    // Phase 1: 2.5 s to settle.
    for _ in 0..10 {
        sim.run(&mut scene, every, &mut ()).unwrap();
        t += every as f64 * dt;
        last = ke(sim.last_record());
        println!(
            "t = {t:.2} s: KE/(N m g R) = {last:.3e}, contacts {} + {} on walls",
            sim.last_record().sums.grain_contacts,
            sim.last_record().sums.wall_contacts
        );
    }
    // At rest: below 1e-6 m g R per grain (speeds ~ 4e-4 m/s, 1e-4 of the fall speed), the 2D
    // test's threshold.
    assert!(
        last < 1e-6,
        "not at rest after 2.5 s: KE = {last:.3e} m g R per grain"
    );
    // Phase 2: one more second. It stays at rest: never above 10× its value at 2.5 s nor the
    // threshold.
    let mut worst = 0.0f64;
    for _ in 0..4 {
        sim.run(&mut scene, every, &mut ()).unwrap();
        t += every as f64 * dt;
        let k = ke(sim.last_record());
        println!("t = {t:.2} s: KE/(N m g R) = {k:.3e}");
        worst = worst.max(k);
    }
    assert!(
        worst < 1e-6 && worst < 10.0 * last,
        "the pile did not stay at rest: KE rose to {worst:.3e} m g R per grain"
    );
    // A bed: its top grain near the estimate of the bed height (8.3 cm at random close
    // packing, `Cuboid::bed_height`): between 6 and 11 cm (observed 9.1 cm).
    let top = scene.particles.pos.iter().map(|p| p.y).fold(0.0, f64::max);
    println!("top grain at y = {top:.4} m");
    assert!((0.06..0.11).contains(&top), "top grain at y = {top}");
    assert_eq!(
        list_contacts(sim.neighbors(), &scene.particles),
        brute_force_contacts(&scene.particles)
    );
}

#[test]
fn neighbour_list_matches_brute_force_on_the_pile_throughout() {
    // Every 50 steps of the first 0.8 s of the pour: exactly the brute-force contacts.
    let (mut scene, dt) = poured();
    let mut sim = Simulation::new(pile_model(), dt, &scene, no_guard()).unwrap();
    let (mut checks, mut max_contacts) = (0, 0);
    while scene.time < 0.8 {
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
        "too few rebuilds ({})",
        sim.neighbor_builds()
    );
    assert!(max_contacts > GRAINS, "too few contacts ({max_contacts})");
}

/// Polydisperse grains placed at random in a cube of side `side`, overlaps allowed up to 40 %
/// of the smaller radius (rejection sampling), with random velocities of a few m/s.
fn dense_random(n: usize, side: f64, seed: u64) -> Particles<Volume> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut p = Particles::<Volume>::new();
    let mut tries = 0;
    while p.len() < n {
        tries += 1;
        assert!(tries < 10_000_000, "could not place {n} grains");
        let r = RADIUS * (0.8 + 0.4 * rnd());
        let mut at = || r + (side - 2.0 * r) * rnd();
        let pos = Vec3::new(at(), at(), at());
        let ok = (0..p.len())
            .all(|j| (p.pos[j] - pos).norm() > p.radius[j] + r - 0.4 * r.min(p.radius[j]));
        if ok {
            let vel = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 4.0;
            p.push_sphere(pos, vel, r, DENSITY);
        }
    }
    p
}

#[test]
fn neighbour_list_matches_brute_force_on_a_dense_random_state() {
    // 600 spheres at a packing fraction of ~0.5 with overlaps: many contacts, then every step of
    // a violent expansion (rebuilds every few steps).
    let side = 0.16;
    let particles = dense_random(600, side, 42);
    let model = closed_cube(paper_law(), 0.0, side);
    let mut scene = Scene::new(particles);
    let m_min = sphere_mass(0.8 * RADIUS, DENSITY);
    let dt = hertz_contact_time(paper_law().y_star, 0.4 * RADIUS, 0.5 * m_min, 30.0) / 50.0;
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    let initial = brute_force_contacts(&scene.particles);
    println!("dense state: {} contacts among 600 grains", initial.len());
    assert!(initial.len() > 600, "not dense: {} contacts", initial.len());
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
