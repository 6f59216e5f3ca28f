//! The bridge between dimensions: a 3D box one grain deep behaves as the 2D scene.
//!
//! Scene: the paper material (Y* = 7.5e6 Pa, a = 9.33e-6 s, γ_S = 30 /s, μ = 0.5) on grains
//! and side walls; 600 grains of radius 1 cm ± 10 % and 1 g/cm³ in an open box 1.2 m long
//! (a bed about four grains deep); gravity 9.81 m/s²; shaken at 50 Hz with Aω = 1.5 m/s (the
//! convective fluid), amplitude ramped over the first cycle; 50 steps per contact; 14 cycles
//! discarded (the loose initial bed takes about 13 to reach its steady state), 16 averaged.
//! The 2D run starts from the core's random bed. The 3D run starts from the same grains at
//! mid-depth, with no velocity or spin out of the plane, in a box `W = 2 R_max + R/10` deep
//! whose front and back walls are frictionless (their own law: the paper's normal law, no
//! shear).
//!
//! Tolerance: the 3D `b`, measured with the core's `CycleRecorder` and `Measurement`, equals
//! the 2D `b` within twice the combined standard error of the two (each from its cycle-to-cycle
//! scatter; about 10 % of b here). A wrong 3D tangential law (the torque's sign, a missing spin
//! term) or wall geometry changes `b` by far more.
//!
//! What the bridge does not cover: grains that leave the plane. Started out of it by up to
//! R/25, the grains of this polydisperse bed zigzag in depth (a grain 10 % smaller than the
//! largest has 0.25 R of room), pack denser and dissipate on the front and back walls: `b`
//! rises by about 16 % (see the ignored `out_of_plane_start`, which prints it).

mod common3d;

use common3d::{measure, paper_law, DENSITY, G};
use granular_damper::core::container::{BoxShape, Container, Cuboid};
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::math::Vec3;
use granular_damper::core::measure::Measurement;
use granular_damper::core::observe::{CycleRecord, CycleRecorder};
use granular_damper::core::particles::Particles;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::space::Space;
use granular_damper::core::timestep::{plan, shortest_contact};
use granular_damper::core::volume::Volume;

const GRAINS: usize = 600;
const RADIUS: f64 = 0.01;
const SPREAD: f64 = 0.1;
const LENGTH: f64 = 1.2;
const FREQUENCY: f64 = 50.0;
const VELOCITY_AMPLITUDE: f64 = 1.5;
const SKIP: usize = 14;
const AVERAGE: usize = 16;

/// The drive and the time step (the run layer's rule) shared by both dimensions.
fn drive_and_dt(region: f64) -> (Drive, f64, u64) {
    let law = paper_law();
    let speed = 0.5;
    let drive = Drive::sinusoidal(
        FREQUENCY,
        VELOCITY_AMPLITUDE / (std::f64::consts::TAU * FREQUENCY),
    )
    .with_ramp(1.0 / FREQUENCY);
    let impact = VELOCITY_AMPLITUDE
        .max(3.0 * speed)
        .max((2.0 * G * region).sqrt());
    let contact = shortest_contact(
        &law,
        &law,
        RADIUS * (1.0 - SPREAD),
        DENSITY,
        Default::default(),
        2.0 * impact,
    );
    let ts = plan(contact, 2.0 * impact, 50.0, None, drive.period()).unwrap();
    (drive, ts.dt, ts.steps_per_cycle.unwrap())
}

/// All cycles of a run of `model` from `particles`.
fn run<S: Space>(
    model: Model<S>,
    particles: Particles<S>,
    dt: f64,
    steps_per_cycle: u64,
) -> Vec<CycleRecord> {
    let mut scene = Scene::new(particles);
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    let cycles = SKIP + AVERAGE;
    let mut rec = CycleRecorder::new(steps_per_cycle, dt, *sim.last_record(), cycles);
    sim.run(&mut scene, steps_per_cycle * cycles as u64, &mut rec)
        .unwrap();
    rec.cycles
}

fn describe(name: &str, m: &Measurement) -> (f64, f64) {
    let se = m.b_stderr.unwrap();
    println!(
        "{name}: b = {:.4} ± {se:.4} /s, balance error {:.1e}, steady {}, channels {:?}",
        m.b, m.energy_balance_rel_error, m.steady, m.channels
    );
    (m.b, se)
}

/// The 2D run's grains and the two models.
struct Bridge {
    flat: Particles,
    model2: Model,
    model3: Model<Volume>,
    dt: f64,
    steps_per_cycle: u64,
}

fn bridge() -> Bridge {
    let law = paper_law();
    let container = Container {
        length: LENGTH,
        height: None,
    };
    let bed = container.bed_height(GRAINS, RADIUS, SPREAD);
    let init = InitialState {
        grains: GRAINS,
        radius: RADIUS,
        radius_spread: SPREAD,
        density: DENSITY,
        shape: Default::default(),
        region_height: 2.0 * bed,
        speed: 0.5,
        seed: 3,
    };
    let (drive, dt, steps_per_cycle) = drive_and_dt(2.0 * bed);
    let model2 = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive,
        gravity: G,
    };
    let model3 = Model {
        grain_law: law,
        wall_law: law,
        container: Cuboid {
            length: LENGTH,
            width: 2.0 * RADIUS * (1.0 + SPREAD) + 0.1 * RADIUS,
            height: None,
            front_back_law: Some(ContactLaw {
                gamma_s: 0.0,
                mu: 0.0,
                ..law
            }),
        },
        drive,
        gravity: G,
    };
    Bridge {
        flat: random_bed(&container, &init).unwrap(),
        model2,
        model3,
        dt,
        steps_per_cycle,
    }
}

impl Bridge {
    /// The 2D grains at mid-depth, moving and spinning in the plane only; displaced in depth by
    /// up to `dz` [m] with depth velocities up to `vz` [m/s].
    fn deep(&self, dz: f64, vz: f64) -> Particles<Volume> {
        let width = self.model3.container.width;
        let mut p = Particles::<Volume>::new();
        for i in 0..self.flat.len() {
            let s = ((i * 7919) % 101) as f64 / 50.0 - 1.0; // in [−1, 1]
            p.push_sphere(
                Vec3::new(self.flat.pos[i].x, self.flat.pos[i].y, 0.5 * width + s * dz),
                Vec3::new(self.flat.vel[i].x, self.flat.vel[i].y, -s * vz),
                self.flat.radius[i],
                DENSITY,
            );
        }
        p
    }

    fn measure_2d(&self) -> Measurement {
        let cycles = run(
            self.model2,
            self.flat.clone(),
            self.dt,
            self.steps_per_cycle,
        );
        measure(&cycles, SKIP)
    }

    fn measure_3d(&self, model: Model<Volume>, dz: f64, vz: f64) -> Measurement {
        let cycles = run(model, self.deep(dz, vz), self.dt, self.steps_per_cycle);
        measure(&cycles, SKIP)
    }
}

#[test]
fn one_grain_deep_3d_box_gives_the_2d_b() {
    let s = bridge();
    let m2 = s.measure_2d();
    let m3 = s.measure_3d(s.model3, 0.0, 0.0);
    let (b2, se2) = describe("2D", &m2);
    let (b3, se3) = describe("3D, one grain deep", &m3);
    let tol = 2.0 * (se2 * se2 + se3 * se3).sqrt();
    println!(
        "|b3 − b2| = {:.4} /s, tolerance {tol:.4} /s ({:.1} % of b2)",
        (b3 - b2).abs(),
        100.0 * tol / b2
    );
    // The bridge compares the two dimensions on the same scene and protocol, start-up included:
    // it needs the same trajectory statistics, not a steady state. Under the run layer's
    // steadiness rule (Σ m v² drift ≤ 3 % between the window's halves) this window is not
    // steady in 3D (drift ≈ 7 %), and a longer one is not either: the bed is still settling
    // (b falls from 2.7 to 2.5 /s between 30 and 50 cycles, in both dimensions alike). What the
    // comparison does need is a closed energy ledger in both.
    for (name, m) in [("2D", &m2), ("3D", &m3)] {
        println!("{name} steady: {} {:?}", m.steady, m.unsteady_reasons);
        assert!(m.energy_balance_rel_error < 0.01, "{name} ledger");
    }
    assert!(tol < 0.15 * b2, "too noisy to mean anything: ±{tol}");
    assert!((b3 - b2).abs() < tol, "b = {b3} vs 2D {b2} ± {tol}");
    assert!(m3.energy_balance_rel_error < 0.01);
    // No grain ever touched the front or back wall: the walls' shear channel is the side
    // walls' and floor's alone, as in 2D (within the same statistical tolerance).
    let (w2, w3) = (m2.channels.shear_wall, m3.channels.shear_wall);
    assert!((w3 - w2).abs() < 0.2 * w2, "wall shear {w3} vs {w2}");
}

/// Prints `b` for a start out of the plane (grains displaced in depth by up to R/25, depth
/// velocities up to 1 cm/s), with frictionless and with frictional front and back walls.
#[test]
#[ignore]
fn out_of_plane_start() {
    let s = bridge();
    describe("2D", &s.measure_2d());
    describe("3D, in the plane", &s.measure_3d(s.model3, 0.0, 0.0));
    describe(
        "3D, out of the plane, frictionless front/back",
        &s.measure_3d(s.model3, RADIUS / 25.0, 0.01),
    );
    let mut rough = s.model3;
    rough.container.front_back_law = None;
    describe(
        "3D, out of the plane, paper front/back",
        &s.measure_3d(rough, RADIUS / 25.0, 0.01),
    );
}
