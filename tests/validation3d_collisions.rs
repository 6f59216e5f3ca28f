//! Collisions of spheres in 3D through the engine (`Simulation<Volume>::step`), against the
//! core's `restitution` module (its own converged integration of the one-contact equation) and
//! the tangential relations of the README "The model" (physics.md §5 and §7):
//!
//! * normal: `ε(ψ)` of the clamped viscoelastic Hertz contact, `ψ = a κ^{2/5} v^{1/5}`, for a
//!   grain pair meeting along an oblique line of centres and a grain on the floor, a side wall
//!   and the front wall;
//! * tangential, `k = 1 + m_eff (R_i²/I_i + R_j²/I_j) = 7/2` for equal spheres and a sphere on a
//!   wall: viscous branch `|v_t'|/|v_t| = exp(−k γ_S t_c)`, Coulomb branch
//!   `|v_t'| = |v_t| − k μ (1 + ε) v_n`, the slip keeping its direction in both;
//! * a sphere sliding without spin on the floor ends rolling at `(5/7) v₀`.

mod common3d;

use common3d::{collide, frictionless, paper_law, Target, DENSITY, G, R, TARGETS};
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::math::Vec3;
use granular_damper::core::particles::{sphere_mass, Particles};
use granular_damper::core::restitution::{
    hertz_kappa, restitution, viscoelastic_contact_time, REFERENCE_TABLE,
};
use granular_damper::core::scene::Scene;
use granular_damper::core::simulation::Simulation;
use granular_damper::core::volume::Volume;

/// `k` of equal spheres and of a sphere on a wall.
const K: f64 = 3.5;

#[test]
fn restitution_matches_theory_table_for_grains_and_walls() {
    // Each row of the table at an impact speed of 1 m/s: the dissipation time is chosen so that
    // ψ = a κ^{2/5} v^{1/5} is the row's (0.02 … 1).
    let v: f64 = 1.0;
    for target in TARGETS {
        let (r_eff, m_eff) = target.pair();
        let base = frictionless(paper_law());
        let mut worst = (0.0f64, 0.0f64);
        for row in REFERENCE_TABLE {
            let law = ContactLaw {
                a: row.psi / (hertz_kappa(base.y_star, r_eff, m_eff).powf(0.4) * v.powf(0.2)),
                ..base
            };
            let theory = restitution(law.a, law.y_star, r_eff, m_eff, v);
            // The module reproduces the table to its rounding (±5e-5) plus margin.
            assert!(
                (theory - row.clamped).abs() < 1.5e-4,
                "ψ = {}: module {theory}, table {}",
                row.psi,
                row.clamped
            );
            // Steps per *elastic* contact time: at ψ = 1 the clamped contact lasts ~0.6 of it.
            let e50 = collide(law, target, v, 50.0, Vec3::zeros(), [Vec3::zeros(); 2]);
            let e200 = collide(law, target, v, 200.0, Vec3::zeros(), [Vec3::zeros(); 2]);
            let (d50, d200) = (
                (e50.restitution - theory).abs(),
                (e200.restitution - theory).abs(),
            );
            println!(
                "{target:?} ψ = {:.2}: table {:.4}, module {theory:.6}, engine@50 {:.6} (|Δ| {d50:.1e}), engine@200 {:.6} (|Δ| {d200:.1e})",
                row.psi, row.clamped, e50.restitution, e200.restitution
            );
            // 1e-3 at 50 steps and 2e-4 at 200, as in 2D (observed: up to 6.9e-4 and 4.9e-5, at
            // ψ = 0.5).
            assert!(
                d50 < 1e-3,
                "{target:?} ψ = {}: 50 steps |Δε| = {d50}",
                row.psi
            );
            assert!(
                d200 < 2e-4,
                "{target:?} ψ = {}: 200 steps |Δε| = {d200}",
                row.psi
            );
            worst = (worst.0.max(d50), worst.1.max(d200));
        }
        println!(
            "{target:?}: worst |Δε| {:.1e} at 50, {:.1e} at 200",
            worst.0, worst.1
        );
        assert!(
            worst.1 < worst.0,
            "{target:?}: refining the step did not help"
        );
    }
}

#[test]
fn oblique_impact_viscous_branch() {
    // v_t = 1e-4 m/s against v_n = 0.1 m/s: γ_S |v_t| = 3e-3 m/s² against μ F_N/m_eff of tens of
    // m/s² at the peak, so the viscous branch holds except at the very ends of the contact
    // (the 2D test's scene, here along an oblique tangent with a twist about the normal,
    // which the law must ignore: ω ∥ n̂ moves the contact point along no tangent).
    let law = paper_law();
    let (v_n, v_t) = (0.1, 1e-4);
    for target in TARGETS {
        let (r_eff, m_eff) = target.pair();
        let t_c = viscoelastic_contact_time(law.a, law.y_star, r_eff, m_eff, v_n);
        let expected = (-K * law.gamma_s * t_c).exp();
        let twist = target.normal() * 50.0;
        for steps in [50.0, 200.0] {
            let e = collide(
                law,
                target,
                v_n,
                steps,
                target.tangent() * v_t,
                [twist, -twist],
            );
            let ratio = e.slip_after.norm() / e.slip_before.norm();
            let turn = e.slip_after.normalize().dot(&e.slip_before.normalize());
            let rel = ratio / expected - 1.0;
            println!(
                "{target:?} @{steps}: |v_t'|/|v_t| = {ratio:.7}, exp(−kγ_S t_c) = {expected:.7}, rel {rel:+.2e}, cos(turn) − 1 = {:.1e}",
                turn - 1.0
            );
            // Tolerance k γ_S dt + 1e-4, as in 2D (the scheme applies the shear for a whole
            // number of steps; the Coulomb-capped ends add ~1e-4).
            let tol = K * law.gamma_s * e.dt + 1e-4;
            assert!(
                rel.abs() < tol,
                "{target:?} @{steps}: {ratio} vs {expected}"
            );
            // The slip keeps its direction (the pair's line of centres turns by ~1e-6 rad).
            assert!(turn > 1.0 - 1e-8, "{target:?}: slip turned, cos = {turn}");
            // The twist is untouched: the torques are perpendicular to n̂ (1e-12 relative).
            let w = e.particles.omega[0].dot(&target.normal());
            assert!(
                (w - 50.0).abs() < 1e-12 * 50.0,
                "{target:?}: twist changed to {w}"
            );
        }
    }
}

#[test]
fn oblique_impact_coulomb_branch() {
    // Walls only (as in 2D): v_t = 5 m/s ≫ v_n = 0.1 m/s keeps γ_S m_eff |v_t| above μ F_N
    // throughout the contact. Part of the slip comes from the spin: v_s = v − R ω × n̂.
    let law = paper_law();
    let (v_n, v_t) = (0.1, 5.0);
    for target in [Target::Floor, Target::SideWall, Target::FrontWall] {
        let n = target.normal();
        let t = target.tangent();
        // The spin ω = (t × n̂) (2 m/s)/R contributes −R ω × n̂ = +2 t m/s of the slip
        // ((t × n̂) × n̂ = −t for t ⊥ n̂).
        let spin = t.cross(&n) * (2.0 / R);
        let e = collide(
            law,
            target,
            v_n,
            50.0,
            t * (v_t - 2.0),
            [spin, Vec3::zeros()],
        );
        assert!(
            (e.slip_before - t * v_t).norm() < 1e-12,
            "{target:?}: slip before {:?}",
            e.slip_before
        );
        let drop = K * law.mu * (1.0 + e.restitution) * v_n;
        let after = e.slip_after.norm();
        println!(
            "{target:?}: |v_t'| = {after:.9}, |v_t| − kμ(1+ε)v_n = {:.9}, ε = {:.6}",
            v_t - drop,
            e.restitution
        );
        // Exact in the scheme with the engine's own ε (the same F_N impulse enters the normal
        // and the tangential kicks): 1e-9 relative, as in 2D.
        assert!(
            (after - (v_t - drop)).abs() < 1e-9 * v_t,
            "{target:?}: {after}"
        );
        // Not reversed, not turned.
        assert!(e.slip_after.normalize().dot(&t) > 1.0 - 1e-12);
        // ε untouched by the shear (the module's value to 1e-3, as in 2D).
        let (r_eff, m_eff) = target.pair();
        let theory = restitution(law.a, law.y_star, r_eff, m_eff, v_n);
        assert!((e.restitution - theory).abs() < 1e-3);
    }
}

/// A grain resting on the floor of the open `BIG` box at its static compression, with
/// velocity `v0` (horizontal), stepped for `t_end` [s]; checks every step that the slip never
/// grows nor turns. Returns the final grains.
fn slide_on_floor(v0: Vec3, t_end: f64) -> Particles<Volume> {
    let law = paper_law();
    let m = sphere_mass(R, DENSITY);
    let xi_eq = (1.5 * m * G / (law.y_star * R.sqrt())).powf(2.0 / 3.0);
    let mut p = Particles::<Volume>::new();
    p.push_sphere(Vec3::new(50.0, R - xi_eq, 50.0), v0, R, DENSITY);
    let model = common3d::free_model(law, G);
    let mut scene = Scene::new(p);
    let dt = 1e-5;
    let mut sim = Simulation::new(model, dt, &scene, Limits::default()).unwrap();
    // The tangential (horizontal) slip of the floor contact.
    let slip = |p: &Particles<Volume>| {
        let s = p.vel[0] - (p.omega[0] * R).cross(&Vec3::y());
        Vec3::new(s.x, 0.0, s.z)
    };
    let s0 = slip(&scene.particles);
    for k in 0..(t_end / dt) as u64 {
        sim.step(&mut scene).unwrap();
        let s = slip(&scene.particles);
        let along = s.dot(&s0) / s0.norm();
        let across = (s - s0 * (along / s0.norm())).norm();
        // Never reverses nor turns, never grows: across the initial slip and backwards it is
        // roundoff only (1e-12 of v₀: the slip v − R ω × ŷ is a difference of terms ~v₀).
        assert!(
            across < 1e-12 * s0.norm() && along > -1e-12 * s0.norm(),
            "step {k}: slip {s:?} from {s0:?}"
        );
        assert!(s.norm() <= s0.norm() * (1.0 + 1e-12));
    }
    scene.particles
}

#[test]
fn sliding_sphere_ends_rolling_at_five_sevenths() {
    // Along a diagonal of the floor, so both horizontal components and two spin components
    // take part. 0.4 s: the Coulomb phase (k μ g ≈ 17 m/s²) then the viscous one (k γ_S =
    // 105 /s) bring the slip below 1e-10 v₀ (the 2D test's run).
    for v0 in [
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(-0.3, 0.0, 0.1),
        Vec3::new(0.0, 0.0, -1.0),
    ] {
        let p = slide_on_floor(v0, 0.4);
        let v = Vec3::new(p.vel[0].x, 0.0, p.vel[0].z);
        let rolling = v - (p.omega[0] * R).cross(&Vec3::y());
        println!(
            "v0 = {v0:?}: v/v0 = {:.12}, 5/7 = {:.12}, slip {:.1e}, ω = {:?}",
            v.norm() / v0.norm(),
            5.0 / 7.0,
            rolling.norm(),
            p.omega[0]
        );
        // m R v − I ω is conserved exactly by the scheme (the same F_t kicks both), so the
        // 1 % of the brief is held to 1e-9, as in 2D.
        assert!(
            (v - v0 * (5.0 / 7.0)).norm() < 1e-9 * v0.norm(),
            "v0 = {v0:?}: v = {v:?}"
        );
        assert!(
            rolling.norm() < 1e-9 * v0.norm(),
            "still slipping: {rolling:?}"
        );
        // The spin is horizontal (about the axis ŷ × v) and exactly the rolling one.
        assert!(p.omega[0].y.abs() < 1e-12 * p.omega[0].norm());
    }
}
