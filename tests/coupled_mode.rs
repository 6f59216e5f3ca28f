//! The coupled mode (README "Coupled mode"): the box as a degree of freedom integrated with the
//! grains. Checked against the analytic single-degree-of-freedom response, against momentum
//! conservation (the grains' wall forces act back on the box), and by the energy ledger of
//! grains and mode together (drive work = energy change + modal and contact dissipation). The
//! momentum and ledger checks run in 2D and in 3D (a closed cube of spheres) through the same
//! helpers.

use std::f64::consts::TAU;

mod common3d;

use common3d::closed_cube;

use granular_damper::core::container::Container;
use granular_damper::core::drive::{Direction, Drive};
use granular_damper::core::error::CoreError;
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::math::{Vec2, Vec3, Vector};
use granular_damper::core::mode::{Mode, ModeState};
use granular_damper::core::observe::Observer;
use granular_damper::core::particles::Particles;
use granular_damper::core::record::StepRecord;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;
use granular_damper::core::space::Space;
use granular_damper::core::volume::Volume;

/// The paper's material (README "The model"): Y* = 7.5 MPa, a = γ_n/Y*, γ_S = 30 1/s, μ = 0.5.
fn paper_law() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 70.0 / 7.5e6,
        gamma_s: 30.0,
        mu: 0.5,
    }
}

fn model(gravity: f64, length: f64, height: Option<f64>) -> Model {
    Model {
        grain_law: paper_law(),
        wall_law: paper_law(),
        container: Container { length, height },
        drive: Drive::Fixed,
        gravity,
    }
}

/// `n` grains of radius 1 cm on a square lattice of pitch 2.2 cm from (2 cm, 2 cm), with
/// velocities of order `speed` [m/s] from a fixed pattern.
fn grains(n: usize, per_row: usize, speed: f64) -> Particles {
    let mut p = Particles::new();
    for k in 0..n {
        let (c, r) = ((k % per_row) as f64, (k / per_row) as f64);
        let pos = Vec2::new(0.02 + 0.022 * c, 0.02 + 0.022 * r);
        let phase = 1.7 * k as f64;
        let vel = Vec2::new(speed * phase.cos(), speed * phase.sin());
        p.push_sphere(pos, vel, 0.01, 1000.0);
    }
    p
}

/// `n` spheres of radius 1 cm on a cubic lattice of pitch 2.2 cm from (2, 2, 2) cm, `per_row`
/// a side, with velocities of order `speed` [m/s] from a fixed pattern.
fn spheres(n: usize, per_row: usize, speed: f64) -> Particles<Volume> {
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

/// Largest |X| over the last `cycles` cycles of a forced run of `seconds` [s].
fn steady_amplitude(mode: Mode, dt: f64, seconds: f64, cycles: f64) -> f64 {
    let mut scene = Scene::new(Particles::new());
    let mut sim = Simulation::coupled(
        model(0.0, 0.2, None),
        dt,
        &scene,
        Limits::default(),
        mode,
        ModeState::at(0.0, 0.0),
    )
    .unwrap();
    let steps = (seconds / dt).round() as u64;
    let window = (cycles * TAU / mode.omega / dt).round() as u64;
    let mut peak: f64 = 0.0;
    for k in 0..steps {
        sim.step(&mut scene).unwrap();
        if k >= steps - window {
            peak = peak.max(sim.mode().unwrap().1.position.abs());
        }
    }
    peak
}

#[test]
fn empty_mode_has_the_analytic_sdof_response_within_1_percent() {
    // M = 2 kg, f_n = 10 Hz, ζ_s = 0.05: transients decay as exp(−ζ ω_n t), e^−13 after 4 s.
    let dt = 1e-4;
    for ratio in [0.7, 0.95, 1.0, 1.05, 1.4] {
        let mode = Mode::new(2.0, 10.0, 0.05, Direction::Horizontal)
            .unwrap()
            .forced(5.0, 10.0 * ratio, 0.0);
        let (analytic, _) = mode.linear_steady_state();
        let simulated = steady_amplitude(mode, dt, 4.0, 3.0);
        let rel = (simulated / analytic - 1.0).abs();
        assert!(
            rel < 0.01,
            "f/f_n = {ratio}: {simulated} m simulated, {analytic} m analytic ({rel:.2e})"
        );
    }
}

#[test]
fn empty_mode_rings_down_at_its_damped_frequency_and_rate() {
    // Free decay from X0: X(t) = X0 e^{−ζ ω_n t} (cos ω_d t + …); after whole damped periods the
    // peaks fall by exp(−2π ζ/√(1−ζ²)) each.
    let (zeta, f_n, dt) = (0.02, 5.0, 1e-4);
    let mode = Mode::new(1.0, f_n, zeta, Direction::Vertical).unwrap();
    let mut scene = Scene::new(Particles::new());
    let mut sim = Simulation::coupled(
        model(9.81, 0.2, None),
        dt,
        &scene,
        Limits::default(),
        mode,
        ModeState::at(0.01, 0.0),
    )
    .unwrap();
    let w_d = TAU * f_n * (1.0 - zeta * zeta).sqrt();
    let periods = 10.0;
    let steps = (periods * TAU / w_d / dt).round() as u64;
    sim.run(&mut scene, steps, &mut ()).unwrap();
    let x = sim.mode().unwrap().1.position;
    let t = steps as f64 * dt;
    let decay = (-zeta * TAU * f_n * t).exp();
    let phi = zeta / (1.0 - zeta * zeta).sqrt();
    let expected = 0.01 * decay * ((w_d * t).cos() + phi * (w_d * t).sin());
    assert!(
        (x / expected - 1.0).abs() < 1e-3,
        "{x} m after {periods} damped periods, analytic {expected} m"
    );
}

/// No spring, no damping, no force, no gravity: the grains' wall forces along x are the only
/// force on the box, so M V + Σ m v_x stays what it was (to roundoff); in 3D the front and back
/// walls push the grains along z but not the mode.
fn momentum_is_conserved<S: Space>(
    model: Model<S>,
    particles: Particles<S>,
    threads: usize,
    steps: u64,
) {
    let mut mode = Mode::new(0.5, 1.0, 0.0, Direction::Horizontal).unwrap();
    mode.stiffness = 0.0;
    let mut scene = Scene::new(particles);
    let dt = 2e-5;
    let mut sim = Simulation::coupled(
        model,
        dt,
        &scene,
        Limits::default(),
        mode,
        ModeState::at(0.0, -0.3),
    )
    .unwrap();
    sim.set_threads(threads).unwrap();
    let momentum = |sim: &Simulation<S>, scene: &Scene<S>| {
        let p = &scene.particles;
        let grains: f64 = (0..p.len()).map(|i| p.mass[i] * p.vel[i].x()).sum();
        grains + 0.5 * sim.mode().unwrap().1.velocity
    };
    let p0 = momentum(&sim, &scene);
    let mut wall_hits = 0u64;
    for _ in 0..steps {
        let r = sim.step(&mut scene).unwrap();
        wall_hits += u64::from(r.sums.wall_contacts > 0 && r.sums.wall_force.abs() > 0.0);
    }
    let p1 = momentum(&sim, &scene);
    let d = S::DIMENSION;
    assert!(
        wall_hits > 1000,
        "{d}D: the grains must hit the walls ({wall_hits} steps with contacts)"
    );
    assert!(
        (p1 - p0).abs() < 1e-12 * (1.0 + p0.abs()),
        "{d}D: momentum {p0} kg m/s became {p1}"
    );
    // And the box moved because of them: its velocity changed from −0.3 m/s.
    assert!((sim.mode().unwrap().1.velocity + 0.3).abs() > 0.01);
}

#[test]
fn grains_and_box_conserve_momentum_without_spring() {
    momentum_is_conserved(model(0.0, 0.16, Some(0.16)), grains(30, 6, 0.8), 1, 50_000);
}

#[test]
fn spheres_and_box_conserve_momentum_without_spring_in_3d() {
    momentum_is_conserved(
        closed_cube(paper_law(), 0.0, 0.12),
        spheres(27, 3, 0.8),
        1,
        50_000,
    );
}

#[test]
fn a_large_3d_scene_on_two_threads_conserves_the_momentum_of_spheres_and_box() {
    // 22 × 22 × 21 = 10 164 spheres (above PARALLEL_MIN_GRAINS) step in parallel chunks: the
    // box's share of the wall forces is summed over the chunks, and still M V + Σ m v_x holds.
    let side = 0.02 + 0.022 * 21.0 + 0.02;
    let spheres = spheres(22 * 22 * 21, 22, 0.8);
    assert!(spheres.len() >= granular_damper::core::simulation::PARALLEL_MIN_GRAINS);
    momentum_is_conserved(closed_cube(paper_law(), 0.0, side), spheres, 2, 3_000);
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

impl<S: Space> Observer<S> for Books {
    fn observe(&mut self, _scene: &Scene<S>, r: &StepRecord) -> Result<(), CoreError> {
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

/// Runs a forced mode of 1 kg at 10 Hz (ζ_s = 0.01, forced at 9.5 Hz) holding `particles` in
/// `box_model` under gravity for 1.5 s, and returns (residual, dissipated, by the contacts) [J].
fn ledger<S: Space>(
    box_model: Model<S>,
    particles: Particles<S>,
    direction: Direction,
    base: Drive,
    force: f64,
) -> (f64, f64, f64) {
    let (dt, seconds) = (2e-5, 1.5);
    let weight = particles.total_mass() * 9.81;
    let preload = if direction == Direction::Vertical {
        weight
    } else {
        0.0
    };
    let mode = Mode::new(1.0, 10.0, 0.01, direction)
        .unwrap()
        .forced(force, 9.5, 0.0)
        .with_preload(preload);
    let mut scene = Scene::new(particles);
    let model = Model {
        drive: base,
        gravity: 9.81,
        ..box_model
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
    sim.run(&mut scene, (seconds / dt) as u64, &mut books)
        .unwrap();
    let e1 = sim.last_record().system_energy();
    let dissipated = books.modal + books.contacts;
    (
        (e1 - e0) - (books.drive - dissipated),
        dissipated,
        books.contacts,
    )
}

/// The ledger's checks: the grains dissipate, and the residual is below 1 % of the dissipation.
fn assert_ledger_closes(what: &str, (residual, dissipated, contacts): (f64, f64, f64)) {
    assert!(
        contacts > 0.1 * dissipated,
        "{what}: the grains must dissipate ({contacts} of {dissipated} J)"
    );
    assert!(
        residual.abs() < 0.01 * dissipated,
        "{what}: ledger residual {residual} J of {dissipated} J dissipated"
    );
}

/// The modes of the ledger checks: (axis, base motion, force [N]): a horizontal mode on a fixed
/// base, a vertical one on a base moving at 9.5 Hz, 2 mm.
fn ledger_modes() -> [(Direction, Drive, f64); 2] {
    let moving = Drive::sinusoidal(9.5, 0.002).along(Direction::Vertical);
    [
        (Direction::Horizontal, Drive::Fixed, 3.0),
        (Direction::Vertical, moving, 5.0),
    ]
}

#[test]
fn ledger_closes_for_2d_modes_with_grains() {
    // 40 grains in a closed 20 cm box.
    for (axis, base, force) in ledger_modes() {
        let books = ledger(
            model(9.81, 0.2, Some(0.2)),
            grains(40, 8, 0.0),
            axis,
            base,
            force,
        );
        assert_ledger_closes(&format!("2D, {axis:?}"), books);
    }
}

#[test]
fn ledger_closes_for_3d_modes_with_spheres() {
    // 36 spheres in a closed 15 cm cube.
    for (axis, base, force) in ledger_modes() {
        let books = ledger(
            closed_cube(paper_law(), 9.81, 0.15),
            spheres(36, 4, 0.0),
            axis,
            base,
            force,
        );
        assert_ledger_closes(&format!("3D, {axis:?}"), books);
    }
}

#[test]
fn a_base_moving_another_way_than_the_mode_is_refused() {
    let scene = Scene::new(Particles::new());
    let model = Model {
        drive: Drive::sinusoidal(5.0, 0.01),
        ..model(0.0, 0.2, None)
    };
    let mode = Mode::new(1.0, 5.0, 0.01, Direction::Vertical).unwrap();
    let err = Simulation::coupled(
        model,
        1e-4,
        &scene,
        Limits::default(),
        mode,
        ModeState::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("horizontal"), "{err}");
    assert!(Mode::new(-1.0, 5.0, 0.0, Direction::Vertical).is_err());
    assert!(Mode::new(1.0, f64::NAN, 0.0, Direction::Vertical).is_err());
}
