//! The tangential (shear) law: `F_S = −sign(v_rel) min(γ_S m_eff |v_rel|, μ F_N)`, with
//! `v_rel = (v_i − v_j)·t̂ + R_i Ω_i + R_j Ω_j`, `t̂ = (n_y, −n_x)`, torques `F_S R` on both.
//!
//! Analytic facts checked here (spheres, `I = (2/5) m R²`):
//! * the slip obeys `dv_rel/dt = −k F_S / m_eff`, `k = 1 + m_eff Σ R²/I = 7/2` for two equal
//!   spheres and for a sphere on a wall;
//! * a sphere sliding without spin on a fixed floor ends rolling at `v = (5/7) v₀`
//!   (angular momentum about the contact point is conserved); one spinning without translation
//!   ends at `v = −(2/7) R Ω₀`;
//! * with no tangential spring the slip decays but never reverses;
//! * oblique impact, viscous branch throughout: `v_rel'/v_rel = exp(−k γ_S t_c)`;
//!   Coulomb branch throughout: `|v_rel'| = |v_rel| − k μ (1 + ε) v_n`;
//! * a pair whose contact points move together feels no shear.

mod common;

use common::paper_law;
use common::reference::{
    engine_collision, free_model, head_on, pair_of, EngineCollision, Target, DENSITY, R,
};
use granular_damper::core::contact::{contact, PairConstants};
use granular_damper::core::limits::Limits;
use granular_damper::core::math::{tangent, Vec2};
use granular_damper::core::particles::{sphere_mass, GrainShape, Particles};
use granular_damper::core::plane::Plane;
use granular_damper::core::scene::Scene;
use granular_damper::core::simulation::Simulation;

const G: f64 = 9.81;

/// A grain resting on the floor at its static compression, with velocity `vx` and spin `omega`;
/// steps until `t_end` and checks the slip sign every step. Returns (v_x, Ω, slip) at the end.
fn slide_on_floor(vx: f64, omega: f64, t_end: f64) -> (f64, f64, f64) {
    slide_on_floor_as(GrainShape::Sphere, vx, omega, t_end)
}

/// [`slide_on_floor`] for a grain of `shape`.
fn slide_on_floor_as(shape: GrainShape, vx: f64, omega: f64, t_end: f64) -> (f64, f64, f64) {
    let law = paper_law();
    let m = shape.mass(R, DENSITY);
    // Static compression: (2/3) Y* √R ξ^{3/2} = m g.
    let xi_eq = (1.5 * m * G / (law.y_star * R.sqrt())).powf(2.0 / 3.0);
    let mut p = Particles::of_shape(shape);
    p.push_sphere(Vec2::new(50.0, R - xi_eq), Vec2::new(vx, 0.0), R, DENSITY);
    p.omega[0] = omega;
    let mut scene = Scene::new(p);
    // 1e-5 s: the vertical oscillation on the static contact has a period of ~7 ms and a
    // collision at 1 m/s lasts ~1.9 ms, both resolved by > 100 steps.
    let dt = 1e-5;
    let mut sim = Simulation::new(free_model(law, G), dt, &scene, Limits::default()).unwrap();
    let slip = |p: &Particles| p.vel[0].x + R * p.omega[0];
    let s0 = slip(&scene.particles);
    let steps = (t_end / dt) as u64;
    for k in 0..steps {
        sim.step(&mut scene).unwrap();
        let s = slip(&scene.particles);
        // Never reverses: the slip keeps its sign. Once it has decayed to roundoff level
        // (|slip| ~ 1e-16 v₀, from v_x + RΩ cancelling) its sign is noise, so we allow
        // −1e-12 |v₀|, ten thousand times the roundoff and far below any real reversal.
        assert!(
            s0 == 0.0 || s * s0.signum() > -1e-12 * s0.abs(),
            "step {k}: the slip reversed from {s0} to {s} (v_x = {}, Ω = {})",
            scene.particles.vel[0].x,
            scene.particles.omega[0]
        );
        // Never grows.
        assert!(s.abs() <= s0.abs() * (1.0 + 1e-12));
        assert!(scene.particles.pos[0].y < R, "the grain left the floor");
    }
    let p = &scene.particles;
    (p.vel[0].x, p.omega[0], slip(p))
}

#[test]
fn sliding_sphere_ends_rolling_at_five_sevenths() {
    for v0 in [1.0, -1.0, 0.3] {
        // 0.4 s: Coulomb phase (deceleration of the slip k μ g ≈ 17 m/s²) then the viscous
        // phase (rate k γ_S = 105 /s) bring the slip below 1e-10 v₀.
        let (v, omega, slip) = slide_on_floor(v0, 0.0, 0.4);
        let ratio = v / v0;
        println!(
            "v0 = {v0}: v/v0 = {ratio:.12} (5/7 = {:.12}), Ω = {omega:.6}, slip = {slip:.2e}",
            5.0 / 7.0
        );
        // The requested tolerance is 1 %; in this scheme m R v_x − I Ω is conserved exactly
        // (the same F_S kicks v and Ω), so we hold it to 1e-9.
        assert!(
            (ratio - 5.0 / 7.0).abs() < 1e-9,
            "v0 = {v0}: v/v0 = {ratio}"
        );
        // Rolling: v + R Ω → 0 (Ω is counter-clockwise, so rolling to +x has Ω < 0).
        assert!(slip.abs() < 1e-9 * v0.abs(), "v0 = {v0}: slip {slip}");
    }
}

#[test]
fn sliding_disk_ends_rolling_at_two_thirds() {
    // A disk (I = ½ m R², the 2D model's grain with mass per unit thickness) keeps its angular
    // momentum about the contact point too: m v₀ R = m v R + ½ m R² (v/R), so v = (2/3) v₀.
    // Its mass (π R² t ρ) does not enter the ratio; the thickness is 1 cm.
    for v0 in [1.0, -0.3] {
        let (v, _, slip) = slide_on_floor_as(GrainShape::Disk { thickness: 0.01 }, v0, 0.0, 0.4);
        let ratio = v / v0;
        println!("disk, v0 = {v0}: v/v0 = {ratio:.12} (2/3), slip = {slip:.2e}");
        assert!(
            (ratio - 2.0 / 3.0).abs() < 1e-9,
            "v0 = {v0}: v/v0 = {ratio}"
        );
        assert!(slip.abs() < 1e-9 * v0.abs(), "v0 = {v0}: slip {slip}");
    }
}

#[test]
fn spinning_sphere_set_down_ends_at_two_sevenths() {
    let omega0 = 100.0; // R Ω₀ = 1 m/s
    let (v, omega, slip) = slide_on_floor(0.0, omega0, 0.4);
    println!(
        "Ω0 = {omega0}: v = {v:.12} (−2/7 R Ω0 = {:.12}), Ω = {omega}, slip = {slip:.2e}",
        -2.0 / 7.0 * R * omega0
    );
    // Same exact conservation as above (1e-9 relative).
    assert!((v + 2.0 / 7.0 * R * omega0).abs() < 1e-9 * R * omega0);
    assert!(slip.abs() < 1e-9 * R * omega0);
}

#[test]
fn rolling_sphere_keeps_rolling() {
    // Already rolling: v_rel = 0 exactly ⇒ no shear ⇒ v and Ω unchanged (to roundoff).
    let (v, omega, slip) = slide_on_floor(1.0, -1.0 / R, 0.05);
    assert!(
        (v - 1.0).abs() < 1e-12 && (omega + 1.0 / R).abs() < 1e-10 && slip.abs() < 1e-12,
        "{v} {omega} {slip}"
    );
}

/// Geometry of a touching pair at angle `theta`, overlap `xi`, centred at `c`.
fn pair_geometry(theta: f64, xi: f64) -> (Vec2, Vec2, Vec2, f64) {
    let n = Vec2::new(theta.cos(), theta.sin());
    let d = 2.0 * R - xi;
    let c = Vec2::new(50.0, 50.0);
    (c + n * (0.5 * d), c - n * (0.5 * d), n, d)
}

#[test]
fn co_rotating_pair_feels_no_shear_from_the_contact_function() {
    let law = paper_law();
    let m = sphere_mass(R, DENSITY);
    let pair = PairConstants::grains(&law, R, R, m, m);
    let omega = 10.0;
    for k in 0..12 {
        let theta = 0.1 + k as f64 * std::f64::consts::TAU / 12.0;
        let xi = 1e-5; // 1e-3 R: a typical resting overlap
        let (_, _, n, d) = pair_geometry(theta, xi);
        let t = tangent(n);
        let f_el = 2.0 / 3.0 * pair.k_n * xi.powf(1.5);

        // (a) Contact points co-moving: centre velocities ∓Ω R t̂ with both spins Ω (the pair
        // rolls on itself like two points of one rigid body at the contact arms R): v_rel = 0.
        let c = contact::<true, Plane>(&law, pair, xi, n, t * (-2.0 * omega * R), 2.0 * R * omega);
        // |F_S| < 1e-12 F_N: the slip is zero up to the roundoff of t̂·t̂ = 1.
        assert!(
            c.shear.abs() < 1e-12 * f_el,
            "θ = {theta}: F_S = {} vs F_N = {f_el}",
            c.shear
        );
        assert!((c.force.dot(&n) - f_el).abs() < 1e-12 * f_el);

        // (b) Meshing gears: centres at rest, Ω_i = Ω, Ω_j = −Ω: the surfaces move together.
        let c = contact::<true, Plane>(&law, pair, xi, n, Vec2::zeros(), R * omega + R * -omega);
        assert_eq!(
            c.shear, 0.0,
            "θ = {theta}: meshing gears feel F_S = {}",
            c.shear
        );

        // (c) The rigid rotation about the pair's centre: centre velocities Ω ẑ × (r − c), both
        // spins Ω. With the law's arms R (not R − ξ/2) the slip is Ω ξ, not 0: the shear is
        // −γ_S m_eff Ω ξ, smaller by ξ/(2R) than the slip 2RΩ a sign error in the spin term
        // would produce. We check that it is exactly this residue (relative 1e-8: roundoff of
        // −Ωd + 2RΩ, which cancels to 5e-5 of its terms), and hence ≤ (ξ/2R) of the slip scale.
        let v_i = Vec2::new(-n.y, n.x) * (omega * 0.5 * d);
        let v_j = -v_i;
        let c = contact::<true, Plane>(&law, pair, xi, n, v_i - v_j, R * omega + R * omega);
        let residue = -law.gamma_s * pair.m_eff * omega * xi;
        assert!(
            (c.shear - residue).abs() < 1e-8 * residue.abs(),
            "θ = {theta}: rigid co-rotation F_S = {}, expected the O(ξ) residue {residue}",
            c.shear
        );
        let wrong_sign =
            contact::<true, Plane>(&law, pair, xi, n, v_i - v_j, R * omega - R * omega);
        assert!(
            c.shear.abs() < 0.01 * wrong_sign.shear.abs(),
            "θ = {theta}: {} vs {}",
            c.shear,
            wrong_sign.shear
        );
    }
}

#[test]
fn co_rotating_pair_torques_stay_zero_in_the_engine() {
    let law = paper_law();
    let m = sphere_mass(R, DENSITY);
    let inertia = 0.4 * m * R * R;
    let omega = 10.0;
    let xi: f64 = 1e-5; // 1e-3 R
    let dt = 5e-6;
    let f_n = 2.0 / 3.0 * law.y_star * (0.5 * R).sqrt() * xi.powf(1.5);
    // What one step would do to a spin if the spin term had the wrong sign (slip 2RΩ, so the
    // shear sits at its Coulomb cap μ F_N): the two half kicks of the first step move Ω by
    // μ F_N R dt / I (≈ 1.7e-3 rad/s here); the torques the engine applies are compared with it.
    let wrong_step = law.mu * f_n * R * dt / inertia;

    // (a) Meshing gears through the engine, gravity off: centres at rest, Ω and −Ω, a small
    // overlap that pushes them apart along n̂ (so n̂ never turns). Zero slip ⇒ zero torque ⇒ the
    // spins are exactly what they were, at every step, and no shear power.
    let (ri, rj, _, _) = pair_geometry(0.7, xi);
    let mut p = Particles::default();
    p.push_sphere(ri, Vec2::zeros(), R, DENSITY);
    p.push_sphere(rj, Vec2::zeros(), R, DENSITY);
    p.omega[0] = omega;
    p.omega[1] = -omega;
    let mut scene = Scene::new(p);
    let mut sim = Simulation::new(free_model(law, 0.0), dt, &scene, Limits::default()).unwrap();
    let e0 = sim.last_record().sums.elastic_energy;
    let mut in_contact = 0;
    for step in 0..2000 {
        let r = *sim.step(&mut scene).unwrap();
        if r.sums.grain_contacts > 0 {
            in_contact += 1;
        }
        let p = &scene.particles;
        // Exact up to roundoff: the grains' velocities lie along n̂, whose projection on t̂ is
        // ~1e-17 of them, so the shear is ~1e-20 of the Coulomb scale: Ω unchanged to 1e-15
        // relative, and the energy the shear dissipates per step below 1e-20 of the stored
        // elastic energy at the start (4.4e-8 J).
        assert!(
            (p.omega[0] - omega).abs() <= 1e-15 * omega
                && (p.omega[1] + omega).abs() <= 1e-15 * omega,
            "step {step}: Ω = {:?}",
            p.omega
        );
        assert!(
            r.sums.shear_grain * dt < 1e-20 * e0,
            "step {step}: shear power {}",
            r.sums.shear_grain
        );
    }
    assert!(
        in_contact > 10,
        "the pair was in contact for only {in_contact} steps"
    );

    // (b) Contact points co-moving (centre velocities ∓ΩR t̂, both spins Ω) and (c) the rigid
    // rotation about the pair's centre (centre velocities Ω ẑ × (r − c), both spins Ω). Once
    // the grains move, n̂ turns and the geometry changes, so only the first step is the stated
    // configuration: its torques, measured by the spin change, must be tiny against
    // `wrong_step` — (b) < 1e-6 of it (zero slip; what remains comes from n̂ turning within the
    // step), (c) < 2e-3 of it (the O(ξ) residue γ_S m_eff Ω ξ of the contact-function test,
    // 1.1e-3 of μ F_N here) — and equal on both grains (M_i = M_j = F_S R, to 1e-9 of the
    // change), over the whole run too.
    for (case, bound) in [
        ("co-moving contact points", 1e-6),
        ("rigid co-rotation", 2e-3),
    ] {
        let (ri, rj, n, d) = pair_geometry(0.7, xi);
        let vi = if case == "rigid co-rotation" {
            Vec2::new(-n.y, n.x) * (omega * 0.5 * d)
        } else {
            tangent(n) * (-omega * R)
        };
        let mut p = Particles::default();
        p.push_sphere(ri, vi, R, DENSITY);
        p.push_sphere(rj, -vi, R, DENSITY);
        p.omega[0] = omega;
        p.omega[1] = omega;
        let mut scene = Scene::new(p);
        let mut sim = Simulation::new(free_model(law, 0.0), dt, &scene, Limits::default()).unwrap();
        sim.step(&mut scene).unwrap();
        let (d0, d1) = (
            scene.particles.omega[0] - omega,
            scene.particles.omega[1] - omega,
        );
        println!("{case}: first-step ΔΩ = {d0:.3e}, {d1:.3e} rad/s; wrong-sign step {wrong_step:.3e}; ratio {:.2e}", d0.abs() / wrong_step);
        assert!(d0.abs() < bound * wrong_step, "{case}: ΔΩ = {d0}");
        assert!(
            (d0 - d1).abs() <= 1e-9 * d0.abs() + 1e-15,
            "{case}: unequal torques {d0} vs {d1}"
        );
        for _ in 0..2000 {
            sim.step(&mut scene).unwrap();
            let (d0, d1) = (
                scene.particles.omega[0] - omega,
                scene.particles.omega[1] - omega,
            );
            assert!(
                (d0 - d1).abs() <= 1e-9 * d0.abs() + 1e-15,
                "{case}: unequal torques {d0} vs {d1}"
            );
        }
    }
}

/// Slip `v_rel` of the harness's contact (grain 0 against grain 1 or the wall) just after it
/// ended. For the grain pair the line of centres turns while the grains slide past each other,
/// so `t̂` is taken from the positions rewound to the interpolated end of the overlap (the
/// velocities are constant after it); a flat wall's `t̂` is fixed.
fn slip(target: Target, e: &EngineCollision) -> f64 {
    let p = &e.separated;
    match target {
        Target::Grain => {
            let d =
                (p.pos[0] - p.vel[0] * e.separation_lag) - (p.pos[1] - p.vel[1] * e.separation_lag);
            let t = tangent(d / d.norm());
            (p.vel[0] - p.vel[1]).dot(&t) + R * (p.omega[0] + p.omega[1])
        }
        // n = +y, t̂ = (1, 0).
        Target::Floor => p.vel[0].x + R * p.omega[0],
        // n = +x, t̂ = (0, −1).
        Target::LeftWall => -p.vel[0].y + R * p.omega[0],
    }
}

#[test]
fn oblique_impact_viscous_branch() {
    let law = paper_law();
    let k = 3.5;
    for target in [Target::Grain, Target::Floor, Target::LeftWall] {
        let (r_eff, m_eff) = pair_of(target);
        let (v_n, v_t) = (0.1, 1e-4);
        // v_t = 1e-4 m/s: γ_S |v_rel| = 3e-3 m/s² against μ F_N/m_eff ≈ 60–70 m/s² at the peak, so
        // the viscous branch holds except in the first and last ~0.1 % of the contact, where
        // F_N → 0 and the Coulomb cap holds the shear a little lower. v_n = 0.1 m/s keeps the
        // turn of the pair's line of centres during the contact (∝ v_n t_c / 2R) small.
        let reference = head_on(&law, r_eff, m_eff, v_n);
        let expected = (-k * law.gamma_s * reference.duration).exp();
        for steps in [50.0, 200.0] {
            let e = engine_collision(law, target, v_n, steps, 3.37, v_t, 0.0);
            let ratio = slip(target, &e) / v_t;
            let rel = ratio / expected - 1.0;
            println!("{target:?} @{steps}: v_rel'/v_rel = {ratio:.7}, exp(−kγ_S t_c) = {expected:.7}, rel. diff {rel:+.2e}");
            // Tolerance k γ_S dt (6e-3 at 50 steps, 1.6e-3 at 200): the viscous shear switches on
            // and off within a fraction 1e-3 of a step (the Coulomb cap μ F_N is what smooths
            // it), and the scheme applies it for (steps ending in contact) × dt, which differs
            // from the true duration by less than one step; the capped edges add ~1e-4.
            let tol = k * law.gamma_s * e.dt + 1e-4;
            assert!(
                rel.abs() < tol,
                "{target:?} @{steps}: ratio {ratio}, expected {expected}, tol {tol:.1e}"
            );
            // The normal restitution is untouched by the shear (1e-3 as in the head-on tests).
            assert!((e.restitution - reference.restitution).abs() < 1e-3);
        }
    }
}

#[test]
fn oblique_impact_coulomb_branch() {
    let law = paper_law();
    let k = 3.5;
    // Walls only: on a grain pair a tangential speed 50 times the normal one makes the grains
    // slide a good part of a radius past each other during the contact, so the line of centres
    // turns and the flat-contact formula no longer applies.
    for target in [Target::Floor, Target::LeftWall] {
        let (r_eff, m_eff) = pair_of(target);
        // v_n = 0.1, v_t = 5 m/s: the slip stays above 4.6 m/s, so γ_S m_eff |v_rel| ≥ 138 m_eff N,
        // more than twice μ F_N at its peak (F_N/m_eff ≤ 1.14 v/τ ≈ 123 m/s² on a wall at
        // 0.1 m/s): the Coulomb branch holds throughout.
        let (v_n, v_t) = (0.1, 5.0);
        let reference = head_on(&law, r_eff, m_eff, v_n);
        for sign in [1.0, -1.0] {
            let e = engine_collision(law, target, v_n, 50.0, 3.37, sign * v_t, 0.0);
            let after = slip(target, &e);
            let drop_engine = k * law.mu * (1.0 + e.restitution) * v_n;
            let drop_reference = k * law.mu * (1.0 + reference.restitution) * v_n;
            println!(
                "{target:?} sign {sign}: |v_rel'| = {:.9}, |v_rel| − kμ(1+ε)v_n = {:.9} (engine ε), {:.9} (reference ε)",
                after.abs(),
                v_t - drop_engine,
                v_t - drop_reference
            );
            // Not reversed, same sign.
            assert!(after * sign > 0.0);
            // With the engine's own ε the relation is exact in the scheme (the same F_N
            // impulse enters both the normal and the tangential kicks): 1e-9 relative.
            assert!(
                (after.abs() - (v_t - drop_engine)).abs() < 1e-9 * v_t,
                "{target:?}: {after}"
            );
            // With the reference ε: the ε error (≤ 1e-3) times k μ v_n ⇒ ≤ 1.75e-4 m/s.
            assert!(
                (after.abs() - (v_t - drop_reference)).abs() < 1.75e-4,
                "{target:?}: {after}"
            );
        }
    }
}

#[test]
fn shear_never_increases_slip_in_contact_function() {
    // Random geometries and velocities: F_S opposes v_rel (F_S v_rel ≤ 0), never exceeds the
    // viscous value or the Coulomb cap, and the slip change per unit time −k F_S/m_eff has the
    // opposite sign of v_rel.
    let law = paper_law();
    let m = sphere_mass(R, DENSITY);
    let pair = PairConstants::grains(&law, R, R, m, m);
    let mut seed = 0x1234_5678_u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..10_000 {
        let th = std::f64::consts::PI * rnd();
        let n = Vec2::new(th.cos(), th.sin());
        let xi = 1e-4 * (1.0 + rnd());
        let dv = Vec2::new(rnd(), rnd());
        let spin = rnd();
        let c = contact::<true, Plane>(&law, pair, xi, n, dv, spin);
        let v_rel = dv.dot(&tangent(n)) + spin;
        let f_n = c.force.dot(&n);
        assert!(c.shear * v_rel <= 0.0);
        assert!(c.shear.abs() <= law.gamma_s * pair.m_eff * v_rel.abs() * (1.0 + 1e-12));
        assert!(c.shear.abs() <= law.mu * f_n * (1.0 + 1e-12) + 1e-300);
        assert!(
            (c.power_shear - (c.shear * v_rel).abs()).abs() <= 1e-12 * c.power_shear.abs() + 1e-300
        );
    }
}
