//! Conservation and bookkeeping in 3D:
//!
//! * with all damping off, no drive and no gravity, a gas of spheres in a closed cuboid keeps
//!   its energy, and the error falls as `dt²` (velocity Verlet; the `√ξ` onset of the Hertz
//!   force limits the observed order, so both runs are well resolved, 100 and 200 steps per
//!   contact);
//! * with shear on (normal damping off), energy plus the shear's dissipated work is conserved:
//!   the 3D torques and the rotational energy are consistent;
//! * in a shaken box the dissipated power measured two ways (the contacts' damping work; the
//!   walls' work minus the grains' energy change) agrees to 1 %, cycle by cycle;
//! * the same seed gives bit-identical runs, another seed another state, and a cloned scene
//!   continues exactly as the original.

mod common3d;

use common3d::{measure, run_cycles, shaken, DENSITY};
use granular_damper::core::container::Cuboid;
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::particles::sphere_mass;
use granular_damper::core::restitution::hertz_contact_time;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::volume::Volume;

const GRAINS: usize = 120;
const RADIUS: f64 = 0.01;
const SIDE: f64 = 0.25;

fn elastic(gamma_s: f64, mu: f64) -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 0.0,
        gamma_s,
        mu,
    }
}

/// A gas of `GRAINS` spheres (1 m/s rms) in a closed `SIDE³` box without gravity, with `dt`
/// the Hertz time of the lightest pair at twice the fastest grain's speed over
/// `steps_per_contact`.
fn gas(law: ContactLaw, steps_per_contact: f64, seed: u64) -> (Simulation<Volume>, Scene<Volume>) {
    let container = Cuboid {
        length: SIDE,
        width: SIDE,
        height: Some(SIDE),
        front_back_law: None,
    };
    let init = InitialState {
        grains: GRAINS,
        radius: RADIUS,
        radius_spread: 0.1,
        density: DENSITY,
        shape: Default::default(),
        region_height: SIDE,
        speed: 1.0,
        seed,
    };
    let particles = random_bed(&container, &init).unwrap();
    let v_max = particles.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let m_min = sphere_mass(0.9 * RADIUS, DENSITY);
    let dt =
        hertz_contact_time(law.y_star, 0.45 * RADIUS, 0.5 * m_min, 2.0 * v_max) / steps_per_contact;
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive: Drive::Fixed,
        gravity: 0.0,
    };
    let scene = Scene::new(particles);
    let sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    (sim, scene)
}

/// Largest `|E − E0|` over `time` [s] of the gas, with `E0`, the steps and the contacts begun.
fn energy_error(steps_per_contact: f64, time: f64, seed: u64) -> (f64, f64, u64, u64) {
    let (mut sim, mut scene) = gas(elastic(0.0, 0.0), steps_per_contact, seed);
    let e0 = sim.last_record().energy();
    let steps = (time / sim.dt()).round() as u64;
    let (mut worst, mut begun, mut was) = (0.0f64, 0u64, 0u32);
    for _ in 0..steps {
        let r = sim.step(&mut scene).unwrap();
        worst = worst.max((r.energy() - e0).abs());
        let now = r.sums.grain_contacts + r.sums.wall_contacts;
        begun += u64::from(now.saturating_sub(was));
        was = now;
    }
    (worst, e0, steps, begun)
}

#[test]
fn sphere_gas_conserves_energy() {
    let (worst, e0, steps, begun) = energy_error(100.0, 1.0, 7);
    println!(
        "{steps} steps, {begun} contacts begun: max |E−E0|/E0 = {:.3e}",
        worst / e0
    );
    // Enough collisions to mean something (each grain collides a dozen times or more).
    assert!(begun > 10 * GRAINS as u64, "only {begun} contacts");
    // 1e-4 of E0, as in 2D: a single collision's error at 100 steps per contact is ~1e-5 of
    // the pair's energy and returns to ~0 after it (symplectic scheme).
    assert!(worst < 1e-4 * e0, "energy deviated by {:.3e}", worst / e0);
}

#[test]
fn energy_error_falls_as_dt_squared() {
    // The same physical time (0.2 s) at 100 and 200 steps per contact, pooled over six gases
    // (the largest deviation is a statistic over chaotic collisions): geometric mean ratio.
    let mut log_sum = 0.0;
    for seed in 1..=6u64 {
        let (coarse, e0, _, _) = energy_error(100.0, 0.2, seed);
        let (fine, _, _, _) = energy_error(200.0, 0.2, seed);
        println!(
            "seed {seed}: max |E−E0|/E0 {:.3e} vs {:.3e}: ratio {:.2}",
            coarse / e0,
            fine / e0,
            coarse / fine
        );
        log_sum += (coarse / fine).ln();
    }
    let ratio = (log_sum / 6.0).exp();
    println!("geometric mean ratio {ratio:.2}");
    // Between 3 and 5.5, as in 2D: second order (4) with the √ξ onset; first order gives ~2.
    assert!((3.0..5.5).contains(&ratio), "ratio {ratio}");
}

#[test]
fn with_shear_energy_plus_dissipated_work_is_conserved() {
    // Shear on (γ_S = 30 /s, μ = 0.5), normal damping off: E + the shear's work (trapezoid, as
    // the ledger does) stays E0 to 1e-4 of E0, as in 2D, while the shear dissipates a good
    // part of E0 and spins the grains up.
    let (mut sim, mut scene) = gas(elastic(30.0, 0.5), 100.0, 3);
    let e0 = sim.last_record().energy();
    let dt = sim.dt();
    let mut p_prev = sim.last_record().sums.dissipated();
    let (mut work, mut worst, mut spin) = (0.0, 0.0f64, 0.0f64);
    for _ in 0..(1.0 / dt) as u64 {
        let r = sim.step(&mut scene).unwrap();
        assert_eq!(r.sums.normal_grain + r.sums.normal_wall, 0.0);
        work += 0.5 * dt * (p_prev + r.sums.dissipated());
        p_prev = r.sums.dissipated();
        worst = worst.max((r.energy() + work - e0).abs());
        spin = spin.max(r.rotational);
    }
    println!(
        "shear dissipated {:.3e} of E0, rotational energy up to {:.3e} of E0; worst |E + W − E0|/E0 = {:.3e}",
        work / e0,
        spin / e0,
        worst / e0
    );
    assert!(work > 1e-2 * e0, "the shear did hardly anything: {work}");
    assert!(spin > 1e-3 * e0, "the grains hardly spun: {spin}");
    assert!(worst < 1e-4 * e0, "E + W deviates by {:.3e} E0", worst / e0);
}

/// A 20 × 10 cm open box with 300 grains, 20 Hz at `Aω` [m/s].
fn shaken_box(velocity_amplitude: f64, seed: u64) -> common3d::Shaken {
    let container = Cuboid {
        length: 0.2,
        width: 0.1,
        height: None,
        front_back_law: None,
    };
    shaken(container, 300, 20.0, velocity_amplitude, seed)
}

#[test]
fn shaken_box_closes_the_energy_ledger() {
    for aw in [1.0, 3.0] {
        let s = shaken_box(aw, 4);
        let cycles = run_cycles(&s, 4, None);
        let m = measure(&cycles, 1);
        let ch = m.channels;
        println!(
            "Aω = {aw} m/s: b = {:.4} /s, P_contacts {:.4e} W, P_walls {:.4e} W, dE/dt {:+.4e} W, balance error {:.2e}; channels {ch:?}",
            m.b, m.power_contacts, m.power_walls, m.energy_change_rate, m.energy_balance_rel_error
        );
        // 1 %: both ways integrate the same step records, so they differ by the integrator's
        // energy error (~1e-4 at 50 steps per contact).
        assert!(
            m.energy_balance_rel_error < 0.01,
            "{}",
            m.energy_balance_rel_error
        );
        for (k, c) in cycles.iter().enumerate() {
            let rel = c.balance_residual().abs() / c.dissipated();
            println!(
                "cycle {k}: dissipated {:.4e} J, residual {rel:.2e} of it",
                c.dissipated()
            );
            assert!(rel < 0.01, "cycle {k}: residual {rel}");
        }
        // Every channel dissipates; grains meet each other and the walls (the front and back
        // walls included: they hold a third of the wall area).
        for c in [
            ch.normal_grain,
            ch.shear_grain,
            ch.normal_wall,
            ch.shear_wall,
        ] {
            assert!(c > 0.0 && c.is_finite());
        }
        assert!(m.b > 0.0 && m.b.is_finite());
    }
}

#[test]
fn same_seed_gives_bit_identical_runs_and_clones_continue_exactly() {
    let s = shaken_box(1.5, 9);
    let (a, b) = (run_cycles(&s, 2, None), run_cycles(&s, 2, None));
    assert_eq!(a, b);
    assert_eq!(measure(&a, 0).b.to_bits(), measure(&b, 0).b.to_bits());
    let other = run_cycles(&shaken_box(1.5, 10), 2, None);
    assert_ne!(a, other);
    // The initial state of another seed: every grain elsewhere.
    let (s9, s10) = (&s.scene.particles, &shaken_box(1.5, 10).scene.particles);
    let same = s9.pos.iter().zip(&s10.pos).filter(|(p, q)| p == q).count();
    assert!(same < 5, "{same} grains start at the same place");
    // A snapshot mid-run continues exactly as the run it was taken from.
    let mut scene = s.scene.clone();
    let mut sim = Simulation::new(s.model, s.dt, &scene, Limits::default()).unwrap();
    sim.run(&mut scene, s.steps_per_cycle, &mut ()).unwrap();
    let (mut sim2, mut scene2) = (sim.clone(), scene.clone());
    sim.run(&mut scene, 1000, &mut ()).unwrap();
    sim2.run(&mut scene2, 1000, &mut ()).unwrap();
    assert_eq!(scene, scene2);
    assert_eq!(sim.last_record(), sim2.last_record());
}
