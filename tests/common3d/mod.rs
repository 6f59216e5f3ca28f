//! Helpers of the 3D validation tests: scenes built directly with the core API (the layers
//! above do not know 3D yet), an isolated-collision harness, and a shaken-box runner.
#![allow(dead_code)]

use granular_damper::core::container::{BoxShape, Cuboid};
use granular_damper::core::drive::Drive;
use granular_damper::core::init::{random_bed, InitialState};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::math::Vec3;
use granular_damper::core::measure::Measurement;
use granular_damper::core::observe::{CycleRecord, CycleRecorder};
use granular_damper::core::particles::{sphere_mass, Particles};
use granular_damper::core::restitution::hertz_contact_time;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::timestep::{plan, shortest_contact};
use granular_damper::core::volume::Volume;

/// Grain radius of the isolated-collision tests [m] (1 cm, the paper scene's mean).
pub const R: f64 = 0.01;
/// Grain density [kg/m³] (the paper preset).
pub const DENSITY: f64 = 1000.0;
/// Side of the huge box that keeps the walls away [m].
pub const BIG: f64 = 100.0;
/// Gravity [m/s²].
pub const G: f64 = 9.81;

/// The paper's material in SI: Y* = 7.5e6 Pa, a = 9.333e-6 s, γ_S = 30 1/s, μ = 0.5.
pub fn paper_law() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 700.0 / 7.5e7,
        gamma_s: 30.0,
        mu: 0.5,
    }
}

/// `law` without shear.
pub fn frictionless(law: ContactLaw) -> ContactLaw {
    ContactLaw {
        gamma_s: 0.0,
        mu: 0.0,
        ..law
    }
}

/// A fixed open `BIG³` box without drive.
pub fn free_model(law: ContactLaw, gravity: f64) -> Model<Volume> {
    Model {
        grain_law: law,
        wall_law: law,
        container: Cuboid {
            length: BIG,
            width: BIG,
            height: None,
            front_back_law: None,
        },
        drive: Drive::Fixed,
        gravity,
    }
}

/// A fixed closed cube of side `side` [m], all six walls of `law`, without drive.
pub fn closed_cube(law: ContactLaw, gravity: f64, side: f64) -> Model<Volume> {
    Model {
        grain_law: law,
        wall_law: law,
        container: Cuboid {
            length: side,
            width: side,
            height: Some(side),
            front_back_law: None,
        },
        drive: Drive::Fixed,
        gravity,
    }
}

/// Which collision the harness sets up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Two equal grains meeting along an oblique line of centres.
    Grain,
    /// A grain falling onto the floor (`y = 0`).
    Floor,
    /// A grain flying into the left side wall (`x = 0`).
    SideWall,
    /// A grain flying into the front wall (`z = 0`).
    FrontWall,
}

/// All targets.
pub const TARGETS: [Target; 4] = [
    Target::Grain,
    Target::Floor,
    Target::SideWall,
    Target::FrontWall,
];

impl Target {
    /// The contact normal, from the partner to grain 0.
    pub fn normal(self) -> Vec3 {
        match self {
            // An oblique unit vector, none of its components small.
            Target::Grain => Vec3::new(0.48, 0.6, -0.64),
            Target::Floor => Vec3::new(0.0, 1.0, 0.0),
            Target::SideWall => Vec3::new(1.0, 0.0, 0.0),
            Target::FrontWall => Vec3::new(0.0, 0.0, 1.0),
        }
    }

    /// A unit tangent of the contact (perpendicular to the normal, oblique in the tangent plane).
    pub fn tangent(self) -> Vec3 {
        let n = self.normal();
        let a = Vec3::new(0.3, -0.5, 0.8);
        let t = a - n * a.dot(&n);
        t / t.norm()
    }

    /// `(R_eff, m_eff)` of the contact.
    pub fn pair(self) -> (f64, f64) {
        let m = sphere_mass(R, DENSITY);
        match self {
            Target::Grain => (0.5 * R, 0.5 * m),
            _ => (R, m),
        }
    }
}

/// What a collision through the engine gave.
#[derive(Debug, Clone)]
pub struct Collision {
    /// Time step [s].
    pub dt: f64,
    /// `−v_n'/v_n` along the initial normal.
    pub restitution: f64,
    /// Tangential slip of the contact points before [m/s].
    pub slip_before: Vec3,
    /// Tangential slip just after the contact ended [m/s].
    pub slip_after: Vec3,
    /// Steps with `ξ > 0`.
    pub contact_steps: u64,
    /// The grains at the end.
    pub particles: Particles<Volume>,
}

/// The slip `v_t` of grain 0's contact with its partner (grain 1 or the target's wall).
pub fn contact_slip(target: Target, p: &Particles<Volume>) -> Vec3 {
    let (n, v_s) = match target {
        Target::Grain => {
            let d = p.pos[0] - p.pos[1];
            let n = d / d.norm();
            (
                n,
                (p.vel[0] - p.vel[1]) - (p.omega[0] * R + p.omega[1] * R).cross(&n),
            )
        }
        _ => {
            let n = target.normal();
            (n, p.vel[0] - (p.omega[0] * R).cross(&n))
        }
    };
    v_s - n * v_s.dot(&n)
}

/// The compression of grain 0's contact.
fn overlap(target: Target, p: &Particles<Volume>) -> f64 {
    match target {
        Target::Grain => 2.0 * R - (p.pos[0] - p.pos[1]).norm(),
        Target::Floor => R - p.pos[0].y,
        Target::SideWall => R - p.pos[0].x,
        Target::FrontWall => R - p.pos[0].z,
    }
}

/// One isolated collision at normal speed `v_n` [m/s] with tangential relative velocity
/// `tangential` (perpendicular to the normal) and spins `spin` of the grains, no gravity,
/// `steps_per_contact` steps per elastic Hertz contact time; 3.37 steps of flight before it.
pub fn collide(
    law: ContactLaw,
    target: Target,
    v_n: f64,
    steps_per_contact: f64,
    tangential: Vec3,
    spin: [Vec3; 2],
) -> Collision {
    let (r_eff, m_eff) = target.pair();
    let dt = hertz_contact_time(law.y_star, r_eff, m_eff, v_n) / steps_per_contact;
    let gap = 3.37 * v_n * dt;
    let n = target.normal();
    let c = Vec3::repeat(0.5 * BIG);
    let mut p = Particles::<Volume>::new();
    match target {
        Target::Grain => {
            let v = n * (-v_n) + tangential;
            p.push_sphere(c + n * (R + 0.5 * gap), v * 0.5, R, DENSITY);
            p.push_sphere(c - n * (R + 0.5 * gap), v * -0.5, R, DENSITY);
        }
        _ => {
            let mut pos = c;
            let axis = n.iamax();
            pos[axis] = R + gap;
            p.push_sphere(pos, n * (-v_n) + tangential, R, DENSITY);
        }
    }
    p.omega[0] = spin[0];
    if target == Target::Grain {
        p.omega[1] = spin[1];
    }
    let rel_normal = |p: &Particles<Volume>| match target {
        Target::Grain => (p.vel[0] - p.vel[1]).dot(&n),
        _ => p.vel[0].dot(&n),
    };
    let before = rel_normal(&p);
    let slip_before = contact_slip(target, &p);
    let mut scene = Scene::new(p);
    let mut sim = Simulation::new(free_model(law, 0.0), dt, &scene, Limits::default()).unwrap();
    let (mut contact_steps, mut after_steps) = (0u64, 0);
    let mut slip_after = None;
    let max_steps = (20.0 * steps_per_contact) as u64 + 1000;
    for _ in 0..max_steps {
        sim.step(&mut scene).unwrap();
        if overlap(target, &scene.particles) > 0.0 {
            contact_steps += 1;
        } else if contact_steps > 0 {
            // Velocities and spins are constant after the contact: the first free state.
            slip_after.get_or_insert_with(|| contact_slip(target, &scene.particles));
            after_steps += 1;
            if after_steps >= 5 {
                break;
            }
        }
    }
    let slip_after = slip_after.expect("the collision ended");
    Collision {
        dt,
        restitution: -rel_normal(&scene.particles) / before,
        slip_before,
        slip_after,
        contact_steps,
        particles: scene.particles,
    }
}

/// A shaken closed or open 3D box: its model, initial scene, dt and steps per cycle.
pub struct Shaken {
    /// The model.
    pub model: Model<Volume>,
    /// The initial state.
    pub scene: Scene<Volume>,
    /// Time step [s].
    pub dt: f64,
    /// Steps per driving cycle.
    pub steps_per_cycle: u64,
}

/// `grains` paper-material grains of radius 1 cm ± 10 %, 1 g/cm³, in `container`, shaken at
/// `frequency` [Hz] with `Aω = velocity_amplitude` [m/s] under gravity, 50 steps per contact
/// (the run layer's rule for dt: twice the largest of Aω, 3 × the initial rms speed and the
/// fall from the top of the initial region). Amplitude ramp over one cycle.
pub fn shaken(
    container: Cuboid,
    grains: usize,
    frequency: f64,
    velocity_amplitude: f64,
    seed: u64,
) -> Shaken {
    let law = paper_law();
    let (radius, spread, speed) = (0.01, 0.1, 0.5);
    let bed = container.bed_height(grains, radius, spread);
    let region = container.height.map_or(2.0 * bed, |h| (2.0 * bed).min(h));
    let init = InitialState {
        grains,
        radius,
        radius_spread: spread,
        density: DENSITY,
        shape: Default::default(),
        region_height: region,
        speed,
        seed,
    };
    let drive = Drive::sinusoidal(
        frequency,
        velocity_amplitude / (std::f64::consts::TAU * frequency),
    )
    .with_ramp(1.0 / frequency);
    let impact = velocity_amplitude
        .max(3.0 * speed)
        .max((2.0 * G * region).sqrt());
    let contact = shortest_contact(
        &law,
        &law,
        radius * (1.0 - spread),
        DENSITY,
        Default::default(),
        2.0 * impact,
    );
    let ts = plan(contact, 2.0 * impact, 50.0, None, drive.period()).unwrap();
    let model = Model {
        grain_law: law,
        wall_law: law,
        container,
        drive,
        gravity: G,
    };
    let scene = Scene::new(random_bed(&container, &init).unwrap());
    Shaken {
        model,
        scene,
        dt: ts.dt,
        steps_per_cycle: ts.steps_per_cycle.unwrap(),
    }
}

/// Runs `cycles` driving cycles of `s` (optionally on `threads` threads) and returns every
/// cycle's record.
pub fn run_cycles(s: &Shaken, cycles: usize, threads: Option<usize>) -> Vec<CycleRecord> {
    let mut scene = s.scene.clone();
    let mut sim = Simulation::new(s.model, s.dt, &scene, Limits::default()).unwrap();
    if let Some(t) = threads {
        sim.set_threads(t).unwrap();
    }
    let mut rec = CycleRecorder::new(s.steps_per_cycle, s.dt, *sim.last_record(), cycles);
    sim.run(&mut scene, s.steps_per_cycle * cycles as u64, &mut rec)
        .unwrap();
    rec.cycles
}

/// `b` and the rest measured over `cycles[skip..]`.
pub fn measure(cycles: &[CycleRecord], skip: usize) -> Measurement {
    Measurement::from_cycles(&cycles[skip..]).expect("dissipation")
}
