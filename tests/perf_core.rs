//! Speed harnesses of the core (ignored: speed is measured, never asserted, in tests).
//!
//! * `dense_2d_callgrind` — the 2D dense scene of `damper bench` (dense-100: the paper preset's
//!   1000 grains at 20 Hz, Aω = 1 m/s), built with the core API only, for instruction counts:
//!   `valgrind --tool=callgrind target/release/deps/perf_core-… --ignored --exact dense_2d_callgrind`.
//! * `speedup` — particle-steps per second of dense 2D and 3D scenes of 10⁵ grains on 1 and 2
//!   threads, and the memory per grain at 2.5·10⁴ … 10⁵ grains:
//!   `nice -n 10 cargo test --release --test perf_core -- --ignored --exact speedup --nocapture`.

use std::time::Instant;

use granular_damper::core::container::{BoxShape, Container, Cuboid};
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{bed_height, random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::space::Space;
use granular_damper::core::timestep::{plan, shortest_contact};
use granular_damper::core::volume::Volume;

/// The paper's material in SI (Y* = 7.5e6 Pa, a = 9.33e-6 s, γ_S = 30 1/s, μ = 0.5).
fn paper_law() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 700.0 / 7.5e7,
        gamma_s: 30.0,
        mu: 0.5,
    }
}

/// The shaken dense bed of both benchmarks: `init` in `container` with the paper law on grains
/// and walls, 20 Hz at Aω = 1 m/s under g, 50 steps per contact for impacts from the largest of
/// Aω, 3 × the start speed and a fall of `fall` [m]: `(model, scene, dt, steps per cycle)`.
fn dense<C: BoxShape>(
    container: C,
    init: &InitialState,
    fall: f64,
) -> (Model<C::Space>, Scene<C::Space>, f64, u64)
where
    C::Space: Space<Container = C>,
{
    let (law, g, f) = (paper_law(), 9.81, 20.0);
    let drive = Drive::sinusoidal(f, 1.0 / (std::f64::consts::TAU * f));
    let impact = drive
        .velocity_amplitude()
        .max(3.0 * init.speed)
        .max((2.0 * g * fall).sqrt());
    let contact = shortest_contact(
        &law,
        &law,
        init.radius * (1.0 - init.radius_spread),
        init.density,
        Default::default(),
        2.0 * impact,
    );
    let ts = plan(contact, 2.0 * impact, 50.0, None, drive.period()).unwrap();
    let scene = Scene::new(random_bed(&container, init).unwrap());
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive,
        gravity: g,
    };
    (model, scene, ts.dt, ts.steps_per_cycle.unwrap())
}

/// dense-100 of `damper bench`: `grains` grains of radius 1 cm (±10 %), 1 g/cm³, in an open box
/// of `grains / 1000` m, 20 Hz at Aω = 1 m/s, 50 steps per contact; the dt rule of the run layer.
fn dense_2d(grains: usize) -> (Model, Scene, f64, u64) {
    let length = grains as f64 / 1000.0;
    let container = Container {
        length,
        height: None,
    };
    let (radius, spread, density, speed) = (0.01, 0.1, 1000.0, 1.0);
    let bed = bed_height(grains, radius, spread, length);
    let init = InitialState {
        grains,
        radius,
        radius_spread: spread,
        density,
        shape: Default::default(),
        region_height: 2.0 * bed,
        speed,
        seed: 1,
    };
    dense(container, &init, 2.0 * bed)
}

/// Instruction counts of the 2D dense step: 1000 grains, 20 000 steps from the random start
/// (the bed falls, collapses and starts to flow; the same trajectory before and after a change).
#[test]
#[ignore]
fn dense_2d_callgrind() {
    let (model, mut scene, dt, per_cycle) = dense_2d(1000);
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    sim.run(&mut scene, 20_000, &mut ()).unwrap();
    let r = sim.last_record();
    println!(
        "dt {dt:.3e} s, {per_cycle} steps per cycle, contacts {}, E = {:.6e} J",
        r.sums.grain_contacts,
        r.energy()
    );
}

/// A dense 3D bed: `grains` paper grains of radius 1 cm (±10 %), 1 g/cm³, in an open box
/// `2 W × W` with the bed about 20 cm deep, on the close-packed start lattice (as low as it
/// goes) at 0.1 m/s, 20 Hz at Aω = 1 m/s, 50 steps per contact (the run layer's dt rule).
fn dense_3d(grains: usize) -> (Model<Volume>, Scene<Volume>, f64) {
    let (radius, spread, density, speed): (f64, f64, f64, f64) = (0.01, 0.1, 1000.0, 0.1);
    let area =
        grains as f64 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * 1.01 / (0.64 * 0.2);
    let width = (area / 2.0).sqrt();
    let container = Cuboid {
        length: 2.0 * width,
        width,
        height: None,
        front_back_law: None,
    };
    let bed = container.bed_height(grains, radius, spread);
    let init = InitialState {
        grains,
        radius,
        radius_spread: spread,
        density,
        shape: Default::default(),
        region_height: 0.0,
        speed,
        seed: 1,
    };
    let (model, scene, dt, _) = dense(container, &init, bed);
    (model, scene, dt)
}

/// Warms `scene` up for `warmup` steps (on 2 threads), then times `steps` steps from the same
/// state on 1 and on 2 threads; returns particle-steps per second for both and the memory of
/// state and workspace per grain [bytes].
fn speeds<S: Space>(
    model: Model<S>,
    mut scene: Scene<S>,
    dt: f64,
    warmup: u64,
    steps: u64,
) -> (f64, f64, f64) {
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    sim.set_threads(2).unwrap();
    sim.run(&mut scene, warmup, &mut ()).unwrap();
    let n = scene.particles.len() as f64;
    let mut rate = [0.0; 2];
    let mut memory = 0.0;
    for (k, threads) in [1usize, 2].into_iter().enumerate() {
        let mut state = scene.clone();
        let mut sim = Simulation::new(model, dt, &state, Limits::default()).unwrap();
        sim.set_threads(threads).unwrap();
        sim.run(&mut state, 20, &mut ()).unwrap();
        let start = Instant::now();
        sim.run(&mut state, steps, &mut ()).unwrap();
        rate[k] = n * steps as f64 / start.elapsed().as_secs_f64();
        memory = (state.particles.memory_bytes() + sim.memory_bytes()) as f64 / n;
        println!(
            "  {threads} thread(s): {:.3e} particle-steps/s, {} contacts, {:.0} bytes per grain",
            rate[k],
            sim.last_record().sums.grain_contacts,
            memory
        );
    }
    (rate[0], rate[1], memory)
}

#[test]
#[ignore]
fn speedup() {
    for n in [25_000usize, 50_000, 100_000] {
        let (model, scene, dt) = dense_3d(n);
        println!("3D, {n} grains, dt {dt:.3e} s:");
        let (one, two, _) = speeds(model, scene, dt, 4000, 300);
        println!("3D, {n} grains: speed-up on 2 threads {:.2}", two / one);
    }
    let (model, scene, dt, _) = dense_2d(100_000);
    println!("2D, 100000 grains, dt {dt:.3e} s:");
    let (one, two, _) = speeds(model, scene, dt, 3000, 1000);
    println!("2D, 100000 grains: speed-up on 2 threads {:.2}", two / one);
}

/// One dense 3D scene of `PERF_GRAINS` (default 10⁵) grains on `PERF_THREADS` (default 1)
/// threads: `PERF_WARMUP` (default 4000) steps to settle, then `PERF_STEPS` (default 500)
/// timed, for a profiler:
/// `PERF_THREADS=2 perf record -g target/release/deps/perf_core-… --ignored --exact dense_3d_profile`.
#[test]
#[ignore]
fn dense_3d_profile() {
    let env = |k: &str, d: usize| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let (model, mut scene, dt) = dense_3d(env("PERF_GRAINS", 100_000));
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    sim.set_threads(env("PERF_THREADS", 1)).unwrap();
    sim.run(&mut scene, env("PERF_WARMUP", 4000) as u64, &mut ())
        .unwrap();
    let (builds, steps) = (sim.neighbor_builds(), env("PERF_STEPS", 500) as u64);
    let start = Instant::now();
    sim.run(&mut scene, steps, &mut ()).unwrap();
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{} contacts, {} rebuilds in {steps} timed steps, {:.3e} particle-steps/s",
        sim.last_record().sums.grain_contacts,
        sim.neighbor_builds() - builds,
        scene.particles.len() as f64 * steps as f64 / wall
    );
}
