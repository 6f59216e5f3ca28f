//! Speed harnesses of the core (ignored: speed is measured, never asserted, in tests).
//!
//! * `dense_2d_callgrind` — the 2D dense scene of `damper bench` (dense-100: the paper preset's
//!   1000 grains at 20 Hz, Aω = 1 m/s), built with the core API only, for instruction counts:
//!   `valgrind --tool=callgrind target/release/deps/perf_core-… --ignored --exact dense_2d_callgrind`.

use granular_damper::core::container::Container;
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{bed_height, random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::timestep::{plan, shortest_contact};

/// The paper's material in SI (Y* = 7.5e6 Pa, a = 9.33e-6 s, γ_S = 30 1/s, μ = 0.5).
fn paper_law() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 700.0 / 7.5e7,
        gamma_s: 30.0,
        mu: 0.5,
    }
}

/// dense-100 of `damper bench`: `grains` grains of radius 1 cm (±10 %), 1 g/cm³, in an open box
/// of `grains / 1000` m, 20 Hz at Aω = 1 m/s, 50 steps per contact; the dt rule of the run layer.
fn dense_2d(grains: usize) -> (Model, Scene, f64, u64) {
    let law = paper_law();
    let length = grains as f64 / 1000.0;
    let container = Container {
        length,
        height: None,
    };
    let (radius, spread, density, g, speed) = (0.01, 0.1, 1000.0, 9.81, 1.0);
    let bed = bed_height(grains, radius, spread, length);
    let init = InitialState {
        grains,
        radius,
        radius_spread: spread,
        density,
        region_height: 2.0 * bed,
        speed,
        seed: 1,
    };
    let f = 20.0;
    let drive = Drive::sinusoidal(f, 1.0 / (std::f64::consts::TAU * f));
    let impact = drive
        .velocity_amplitude()
        .max(3.0 * speed)
        .max((2.0 * g * 2.0 * bed).sqrt());
    let contact = shortest_contact(&law, &law, radius * (1.0 - spread), density, 2.0 * impact);
    let ts = plan(contact, 2.0 * impact, 50.0, None, drive.period()).unwrap();
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive,
        gravity: g,
    };
    let scene = Scene::new(random_bed(&container, &init).unwrap());
    (model, scene, ts.dt, ts.steps_per_cycle.unwrap())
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
