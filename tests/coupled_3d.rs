//! The coupled mode in 3D (README "damper response"): the box as the eigenmode's degree of
//! freedom in a cuboid box, at the core (momentum, ledger) and through `damper response`'s run
//! layer (grains riding a slow vertical mode add their mass and no damping, in 2D and in 3D).

use granular_damper::config::{parse_design, Overrides};
use granular_damper::core::container::Cuboid;
use granular_damper::core::drive::{Direction, Drive};
use granular_damper::core::error::CoreError;
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::math::Vec3;
use granular_damper::core::mode::{Mode, ModeState};
use granular_damper::core::observe::Observer;
use granular_damper::core::particles::Particles;
use granular_damper::core::record::StepRecord;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::volume::Volume;
use granular_damper::run::coupled::coupled_response;

/// The paper's material (README "The model"): Y* = 7.5 MPa, a = γ_n/Y*, γ_S = 30 1/s, μ = 0.5.
fn paper_law() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 70.0 / 7.5e6,
        gamma_s: 30.0,
        mu: 0.5,
    }
}

/// A closed cube of side `side` [m], fixed (the mode moves it).
fn model(gravity: f64, side: f64) -> Model<Volume> {
    Model {
        grain_law: paper_law(),
        wall_law: paper_law(),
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

/// `n` spheres of radius 1 cm on a cubic lattice of pitch 2.2 cm from (2, 2, 2) cm, `per_row`
/// a side, with velocities of order `speed` [m/s] from a fixed pattern.
fn grains(n: usize, per_row: usize, speed: f64) -> Particles<Volume> {
    let mut p = Particles::new();
    for k in 0..n {
        let (a, b, c) = (
            k % per_row,
            (k / per_row) % per_row,
            k / (per_row * per_row),
        );
        let at = |i: usize| 0.02 + 0.022 * i as f64;
        let phase = 1.7 * k as f64;
        let vel = Vec3::new(
            speed * phase.cos(),
            speed * phase.sin(),
            speed * (0.6 * phase).cos(),
        );
        p.push_sphere(Vec3::new(at(a), at(b), at(c)), vel, 0.01, 1000.0);
    }
    p
}

#[test]
fn spheres_and_box_conserve_momentum_without_spring() {
    // No spring, no damping, no force, no gravity: the spheres' wall forces along x are the only
    // force on the box, so M V + Σ m v_x stays what it was (to roundoff), while the front and
    // back walls (along z) push the spheres but not the mode.
    let mut mode = Mode::new(0.5, 1.0, 0.0, Direction::Horizontal).unwrap();
    mode.stiffness = 0.0;
    let mut scene = Scene::new(grains(27, 3, 0.8));
    let mut sim = Simulation::coupled(
        model(0.0, 0.12),
        2e-5,
        &scene,
        Limits::default(),
        mode,
        ModeState::at(0.0, -0.3),
    )
    .unwrap();
    let momentum = |sim: &Simulation<Volume>, scene: &Scene<Volume>| {
        let p = &scene.particles;
        let grains: f64 = (0..p.len()).map(|i| p.mass[i] * p.vel[i].x).sum();
        grains + 0.5 * sim.mode().unwrap().1.velocity
    };
    let p0 = momentum(&sim, &scene);
    let mut wall_hits = 0u64;
    for _ in 0..50_000 {
        let r = sim.step(&mut scene).unwrap();
        wall_hits += u64::from(r.sums.wall_contacts > 0 && r.sums.wall_force.abs() > 0.0);
    }
    let p1 = momentum(&sim, &scene);
    assert!(
        wall_hits > 1000,
        "the spheres must hit the walls ({wall_hits} steps with contacts)"
    );
    assert!(
        (p1 - p0).abs() < 1e-12 * (1.0 + p0.abs()),
        "momentum {p0} kg m/s became {p1}"
    );
    assert!((sim.mode().unwrap().1.velocity + 0.3).abs() > 0.01);
}

/// Integrates drive work, modal and contact dissipation by the trapezoid rule.
#[derive(Default)]
struct Books {
    previous: Option<StepRecord>,
    drive: f64,
    modal: f64,
    contacts: f64,
    dt: f64,
}

impl Observer<Volume> for Books {
    fn observe(&mut self, _scene: &Scene<Volume>, r: &StepRecord) -> Result<(), CoreError> {
        if let Some(p) = self.previous {
            let h = 0.5 * self.dt;
            self.drive += h * (p.drive_power + r.drive_power);
            self.modal += h * (p.mode_dissipation + r.mode_dissipation);
            self.contacts += h * (p.sums.dissipated() + r.sums.dissipated());
        }
        self.previous = Some(*r);
        Ok(())
    }
}

#[test]
fn ledger_closes_for_3d_modes_with_spheres() {
    // A forced mode near resonance with 36 spheres in a closed 15 cm cube, for 1.5 s: the
    // energy of mode and spheres changes by the drive's work less the modal and contact
    // dissipation, within 1 % of the dissipated energy (the 2D test's tolerance).
    for (direction, base, force) in [
        (Direction::Horizontal, Drive::Fixed, 3.0),
        (
            Direction::Vertical,
            Drive::sinusoidal(9.5, 0.002).along(Direction::Vertical),
            5.0,
        ),
    ] {
        let dt = 2e-5;
        let particles = grains(36, 4, 0.0);
        let preload = match direction {
            Direction::Vertical => particles.total_mass() * 9.81,
            Direction::Horizontal => 0.0,
        };
        let mode = Mode::new(1.0, 10.0, 0.01, direction)
            .unwrap()
            .forced(force, 9.5, 0.0)
            .with_preload(preload);
        let mut scene = Scene::new(particles);
        let model = Model {
            drive: base,
            ..model(9.81, 0.15)
        };
        let mut sim = Simulation::coupled(
            model,
            dt,
            &scene,
            Limits::default(),
            mode,
            ModeState::default(),
        )
        .unwrap();
        let e0 = sim.last_record().system_energy();
        let mut books = Books {
            previous: Some(*sim.last_record()),
            dt,
            ..Books::default()
        };
        sim.run(&mut scene, (1.5 / dt) as u64, &mut books).unwrap();
        let e1 = sim.last_record().system_energy();
        let dissipated = books.modal + books.contacts;
        let residual = (e1 - e0) - (books.drive - dissipated);
        assert!(
            books.contacts > 0.1 * dissipated,
            "{direction:?}: the spheres must dissipate ({} of {dissipated} J)",
            books.contacts
        );
        assert!(
            residual.abs() < 0.01 * dissipated,
            "{direction:?}: ledger residual {residual} J of {dissipated} J dissipated"
        );
    }
}

/// A vertical 10 Hz mode of 2 kg with ζ_s = 0.05 (its transient dies within the 30 settling
/// cycles) driven to Γ = 0.3 (A = 0.75 mm: the floor never lifts the grains), holding 10 grains
/// of radius 1 cm resting on the floor of a 10 cm box (3D: 5 cm deep).
fn riding_design(dimension: u32) -> String {
    let depth = if dimension == 3 {
        "dimension = 3\nbox_width = \"5 cm\""
    } else {
        ""
    };
    format!(
        r#"
name = "riding"
[mechanism]
frequency = "10 Hz"
acceleration = 0.3
direction = "vertical"
modal_mass = "2 kg"
[damper]
box_length = "10 cm"
box_height = "10 cm"
{depth}
[damper.grains]
count = 10
radius = "1 cm"
material = "paper"
[run]
initial_speed = "0.01 m/s"
[response]
modal_damping = 0.05
frequencies = 3
band = 0.1
settle_cycles = 30
measure_cycles = 4
ringdown_cycles = 4
"#
    )
}

#[test]
fn grains_riding_a_slow_vertical_mode_add_their_mass_and_no_damping_in_2d_and_3d() {
    // Below Γ = 1 the bed rides the floor as a rigid mass: the first harmonic of the mode's
    // motion gives an apparent mass equal to the grain mass and the bare mode's loss factor
    // 2 ζ_s f/f_n (the grains dissipate nothing once settled). Measured (2026-12-25): apparent
    // mass / grain mass 1.016–1.022 in the sweep and 1.013–1.043 in the describing points in
    // 2D, 1.004–1.005 and 1.005 in 3D (the bed on its soft contacts is a little more than a
    // rigid mass); loss factor within 0.03 % of the bare one. Tolerances: 6 % and 1 %.
    for dimension in [2, 3] {
        let text = riding_design(dimension);
        let design = parse_design(&text, "riding", &Overrides::default()).unwrap();
        let r =
            coupled_response(&design, |_, _| {}).unwrap_or_else(|e| panic!("{dimension}D: {e}"));
        assert!(r.grain_mass > 0.0);
        for s in &r.steady_states {
            assert!(
                (s.added_mass / r.grain_mass - 1.0).abs() < 0.06,
                "{dimension}D at {} Hz: apparent mass {} kg, grain mass {} kg",
                s.frequency,
                s.added_mass,
                r.grain_mass
            );
            let bare = 2.0 * r.modal_damping * s.frequency / r.natural_frequency;
            assert!(
                (s.loss_factor / bare - 1.0).abs() < 0.01,
                "{dimension}D at {} Hz: loss factor {}, the bare mode's 2 ζ_s f/f_n = {bare}",
                s.frequency,
                s.loss_factor,
            );
        }
        for p in &r.describing {
            assert!(
                (p.added_mass / r.grain_mass - 1.0).abs() < 0.06,
                "{dimension}D describing point at {} m: m_a {} kg, grain mass {} kg",
                p.amplitude,
                p.added_mass,
                r.grain_mass
            );
        }
    }
}
