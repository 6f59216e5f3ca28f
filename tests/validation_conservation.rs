//! Conservation: with all damping off (a = 0, γ_S = 0), no drive and no gravity, a grain gas
//! in a closed box keeps its total energy (kinetic + rotational + potential + elastic). The
//! engine's velocity Verlet is symplectic for these conservative forces, so the energy error
//! stays bounded (no secular drift) and scales as dt². The √ξ onset of the Hertz force limits
//! the observed order, so both runs are well resolved (100 and 200 steps per contact).

mod common;

use common::reference::hertz_duration;
use granular_damper::core::container::Container;
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::particles::sphere_mass;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;

const GRAINS: usize = 150;
const RADIUS: f64 = 0.01;
const DENSITY: f64 = 1000.0;
const SIDE: f64 = 0.5;

struct Run {
    e0: f64,
    max_dev: f64,
    end_dev: f64,
    contacts: u64,
    steps: u64,
}

fn gas(
    law: ContactLaw,
    steps_per_contact: f64,
    physical_time: Option<f64>,
    steps: u64,
    seed: u64,
) -> (Run, f64) {
    let container = Container {
        length: SIDE,
        height: Some(SIDE),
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
    // dt from the Hertz time of the lightest pair at twice the largest speed present.
    let v_max = particles.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let r_min = particles
        .radius
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let m_min = sphere_mass(r_min, DENSITY);
    let t_c = hertz_duration(law.y_star, 0.5 * r_min, 0.5 * m_min, 2.0 * v_max);
    let dt = t_c / steps_per_contact;
    let steps = match physical_time {
        Some(t) => (t / dt).round() as u64,
        None => steps,
    };
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive: Drive::Fixed,
        gravity: 0.0,
    };
    let mut scene = Scene::new(particles);
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    let e0 = sim.last_record().energy();
    let (mut max_dev, mut contacts) = (0.0f64, 0u64);
    let mut was = 0u32;
    for _ in 0..steps {
        let r = sim.step(&mut scene).unwrap();
        max_dev = max_dev.max((r.energy() - e0).abs());
        let now = r.sums.grain_contacts + r.sums.wall_contacts;
        if now > was {
            contacts += (now - was) as u64;
        }
        was = now;
    }
    let end_dev = sim.last_record().energy() - e0;
    (
        Run {
            e0,
            max_dev,
            end_dev,
            contacts,
            steps,
        },
        dt * steps as f64,
    )
}

fn elastic() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 0.0,
        gamma_s: 0.0,
        mu: 0.0,
    }
}

#[test]
fn grain_gas_conserves_energy() {
    let (run, time) = gas(elastic(), 100.0, None, 100_000, 7);
    println!(
        "100 steps/contact, {} steps ({time:.3} s), {} contacts begun: E0 = {:.6e} J, max |E−E0|/E0 = {:.3e}, end (E−E0)/E0 = {:+.3e}",
        run.steps,
        run.contacts,
        run.e0,
        run.max_dev / run.e0,
        run.end_dev / run.e0
    );
    // Enough collisions for the test to mean something (each grain collides many times).
    assert!(
        run.contacts > 10 * GRAINS as u64,
        "only {} contacts",
        run.contacts
    );
    // 1e-4: with 100 steps per contact a single collision's energy error is ~1e-5 of the
    // pair's energy and returns to ~0 after it (symplectic scheme); a drift beyond 1e-4 of the
    // total after thousands of collisions would mean a non-conservative force or a bias.
    assert!(
        run.end_dev.abs() < 1e-4 * run.e0,
        "energy drifted by {:.3e}",
        run.end_dev / run.e0
    );
    assert!(
        run.max_dev < 1e-4 * run.e0,
        "energy deviated by {:.3e}",
        run.max_dev / run.e0
    );
}

#[test]
fn energy_error_falls_as_dt_squared() {
    // The same physical time (0.2 s, ~10 collisions per grain) at 100 and 200 steps per
    // contact. The gas is chaotic, so after a few collisions the two runs follow different
    // trajectories and the largest deviation is a statistic over many collisions (the worst
    // dominate); it still scales with the per-collision error, ∝ dt². One gas gives ratios
    // between 3.4 and 5.7 (seeds 1–8), so we pool six gases: geometric mean of the ratios.
    let mut log_sum = 0.0;
    let seeds = 1..=6u64;
    let n = seeds.clone().count() as f64;
    for seed in seeds {
        let (coarse, _) = gas(elastic(), 100.0, Some(0.2), 0, seed);
        let (fine, _) = gas(elastic(), 200.0, Some(0.2), 0, seed);
        let ratio = coarse.max_dev / fine.max_dev;
        println!(
            "seed {seed}: max |E−E0|/E0 {:.3e} ({} steps) vs {:.3e} ({} steps): ratio {ratio:.2}",
            coarse.max_dev / coarse.e0,
            coarse.steps,
            fine.max_dev / fine.e0,
            fine.steps
        );
        log_sum += ratio.ln();
    }
    let ratio = (log_sum / n).exp();
    println!("geometric mean ratio {ratio:.2}");
    // Between 3 and 5.5: second order (4) with the √ξ onset; first order would give ~2.
    assert!((3.0..5.5).contains(&ratio), "ratio {ratio}");
}

#[test]
fn with_shear_energy_plus_dissipated_work_is_conserved() {
    // Shear on (paper γ_S = 30 /s, μ = 0.5), normal damping off: energy is no longer conserved,
    // but energy + the work the shear dissipated (trapezoid rule over the steps, as the
    // engine's ledger does) is. 1e-4 of E0, as for the conservative gas (observed 7e-6): the
    // shear dissipates about half of E0 in this run, integrated to second order.
    let law = ContactLaw {
        y_star: 7.5e6,
        a: 0.0,
        gamma_s: 30.0,
        mu: 0.5,
    };
    let container = Container {
        length: SIDE,
        height: Some(SIDE),
    };
    let init = InitialState {
        grains: GRAINS,
        radius: RADIUS,
        radius_spread: 0.1,
        density: DENSITY,
        shape: Default::default(),
        region_height: SIDE,
        speed: 1.0,
        seed: 3,
    };
    let particles = random_bed(&container, &init).unwrap();
    let v_max = particles.vel.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let m_min = sphere_mass(0.9 * RADIUS, DENSITY);
    let dt = hertz_duration(law.y_star, 0.45 * RADIUS, 0.5 * m_min, 2.0 * v_max) / 100.0;
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive: Drive::Fixed,
        gravity: 0.0,
    };
    let mut scene = Scene::new(particles);
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    let e0 = sim.last_record().energy();
    let mut p_prev = sim.last_record().sums.dissipated();
    let (mut work, mut worst) = (0.0, 0.0f64);
    for _ in 0..100_000 {
        let r = sim.step(&mut scene).unwrap();
        assert_eq!(
            r.sums.normal_grain + r.sums.normal_wall,
            0.0,
            "a = 0 but normal damping dissipates"
        );
        work += 0.5 * dt * (p_prev + r.sums.dissipated());
        p_prev = r.sums.dissipated();
        worst = worst.max((r.energy() + work - e0).abs());
    }
    println!(
        "shear dissipated {:.3e} of E0; worst |E + W − E0|/E0 = {:.3e}",
        work / e0,
        worst / e0
    );
    assert!(work > 1e-3 * e0, "the shear did hardly anything: {work}");
    assert!(
        worst < 1e-4 * e0,
        "E + W_diss deviates by {:.3e} E0",
        worst / e0
    );
}
