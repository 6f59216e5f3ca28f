//! The tangential law in 3D (physics.md §7), on the contact function and through the engine:
//!
//! * it reduces exactly to the 2D law for motion in the plane with spins about `z`;
//! * a rigidly co-rotating pair (contact points moving together) feels no shear, nor do
//!   meshing gears or a twist about the normal;
//! * the shear never increases the slip: with the torques `−R n̂ × F_t` the slip changes at
//!   `k F_t / m_eff`, `k = 1 + m_eff (R_i²/I_i + R_j²/I_j)`, along the force, against the slip.

mod common3d;

use common3d::{free_model, paper_law, DENSITY, R};
use granular_damper::core::contact::{contact, PairConstants};
use granular_damper::core::limits::Limits;
use granular_damper::core::math::{Vec2, Vec3};
use granular_damper::core::particles::{sphere_mass, Particles};
use granular_damper::core::plane::Plane;
use granular_damper::core::scene::Scene;
use granular_damper::core::simulation::Simulation;
use granular_damper::core::space::Space;
use granular_damper::core::volume::Volume;

/// A xorshift stream of numbers in [−1, 1).
fn stream(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

fn random_unit(rnd: &mut impl FnMut() -> f64) -> Vec3 {
    loop {
        let v = Vec3::new(rnd(), rnd(), rnd());
        let n = v.norm();
        if n > 0.1 && n < 1.0 {
            return v / n;
        }
    }
}

#[test]
fn three_d_law_reduces_to_the_2d_law_in_the_plane() {
    let law = paper_law();
    let m = sphere_mass(R, DENSITY);
    let pair = PairConstants::grains(&law, R, R, m, m);
    let mut rnd = stream(0x2545_f491);
    for _ in 0..10_000 {
        let th = std::f64::consts::PI * rnd();
        let xi = 1e-4 * (1.0 + rnd());
        let (dv, spin) = (Vec2::new(rnd(), rnd()), rnd());
        let n2 = Vec2::new(th.cos(), th.sin());
        let c2 = contact::<true, Plane>(&law, pair, xi, n2, dv, spin);
        let n3 = Vec3::new(n2.x, n2.y, 0.0);
        let c3 = contact::<true, Volume>(
            &law,
            pair,
            xi,
            n3,
            Vec3::new(dv.x, dv.y, 0.0),
            Vec3::new(0.0, 0.0, spin),
        );
        // Same force in the plane and none out of it; torque +F_S R ẑ; same powers. 1e-12
        // relative: the 3D slip is built from a cross product and a projection, the 2D one from
        // t̂, so the roundoff differs.
        let scale = c2.force.norm();
        assert!((c3.force.x - c2.force.x).abs() <= 1e-12 * scale);
        assert!((c3.force.y - c2.force.y).abs() <= 1e-12 * scale);
        assert_eq!(c3.force.z, 0.0);
        let torque = Volume::torque_per_radius(n3, c3.shear) * R;
        assert!((torque.z - c2.shear * R).abs() <= 1e-12 * scale * R);
        assert!(torque.x == 0.0 && torque.y == 0.0);
        // Power: relative to the force times the uncancelled speeds (v_rel may cancel).
        let power_scale = scale * (dv.norm() + spin.abs());
        assert!((c3.power_shear - c2.power_shear).abs() <= 1e-12 * power_scale);
        assert_eq!(c3.power_normal, c2.power_normal);
        assert_eq!(c3.elastic_energy, c2.elastic_energy);
    }
}

#[test]
fn co_rotating_pair_feels_no_shear_from_the_contact_function() {
    let law = paper_law();
    let m = sphere_mass(R, DENSITY);
    let pair = PairConstants::grains(&law, R, R, m, m);
    let mut rnd = stream(0x9e37_79b9);
    let xi: f64 = 1e-5; // 1e-3 R: a typical resting overlap
    for _ in 0..1000 {
        let n = random_unit(&mut rnd);
        let omega = random_unit(&mut rnd) * 10.0;
        let f_el = 2.0 / 3.0 * pair.k_n * xi.powf(1.5);
        // (a) Contact points moving together: spins Ω on both, centre velocities
        // v_i − v_j = 2R Ω × n̂, so v_s = dv − 2R Ω × n̂ = 0: |F_t| at roundoff of F_N.
        let c = contact::<true, Volume>(
            &law,
            pair,
            xi,
            n,
            omega.cross(&n) * (2.0 * R),
            omega * (2.0 * R),
        );
        assert!(c.shear.norm() < 1e-12 * f_el, "F_t = {:?}", c.shear);
        assert!((c.force.dot(&n) - f_el).abs() < 1e-12 * f_el);
        // (b) Meshing gears: centres at rest, spins Ω and −Ω: R Ω + R (−Ω) = 0 exactly.
        let c = contact::<true, Volume>(&law, pair, xi, n, Vec3::zeros(), omega * R + omega * -R);
        assert_eq!(c.shear, Vec3::zeros());
        // (c) A twist about the normal moves no contact point tangentially.
        let c = contact::<true, Volume>(&law, pair, xi, n, Vec3::zeros(), n * (3.0 * R));
        assert!(c.shear.norm() < 1e-12 * f_el);
        // (d) The rigid rotation about the pair's centre, d = 2R − ξ: v_i − v_j = d Ω × n̂,
        // spins Ω. With the law's arms R (not R − ξ/2, as in 2D) the slip is −ξ Ω × n̂: the
        // shear is the viscous γ_S m_eff |Ω × n̂| ξ exactly (1e-6 relative: −d + 2R cancels
        // to 5e-4 of its terms), smaller by ξ/2R than a sign error in the spin term would give.
        let d = 2.0 * R - xi;
        let c = contact::<true, Volume>(&law, pair, xi, n, omega.cross(&n) * d, omega * (2.0 * R));
        let residue = law.gamma_s * pair.m_eff * omega.cross(&n).norm() * xi;
        assert!(
            (c.shear.norm() - residue).abs() < 1e-6 * residue,
            "{} vs {residue}",
            c.shear.norm()
        );
    }
}

#[test]
fn shear_never_increases_slip_and_torques_have_the_right_sign() {
    // Random geometries, velocities and spins of an unequal pair: F_t opposes v_t, never
    // exceeds the viscous value or the Coulomb cap, its power is |F_t||v_t|, and the rate of
    // change of the slip under F_t and the torques −R n̂ × F_t is k F_t/m_eff (along F_t,
    // against v_t): 1e-12 relative.
    let law = paper_law();
    let (r_i, r_j) = (R, 0.7 * R);
    let (m_i, m_j) = (sphere_mass(r_i, DENSITY), sphere_mass(r_j, DENSITY));
    let (i_i, i_j) = (0.4 * m_i * r_i * r_i, 0.4 * m_j * r_j * r_j);
    let pair = PairConstants::grains(&law, r_i, r_j, m_i, m_j);
    let k = 1.0 + pair.m_eff * (r_i * r_i / i_i + r_j * r_j / i_j);
    let mut rnd = stream(0x1234_5678);
    for _ in 0..10_000 {
        let n = random_unit(&mut rnd);
        let xi = 1e-4 * (1.0 + rnd());
        let dv = Vec3::new(rnd(), rnd(), rnd());
        let (w_i, w_j) = (
            Vec3::new(rnd(), rnd(), rnd()) * 100.0,
            Vec3::new(rnd(), rnd(), rnd()) * 100.0,
        );
        let spin = w_i * r_i + w_j * r_j;
        let c = contact::<true, Volume>(&law, pair, xi, n, dv, spin);
        let v_s = dv - spin.cross(&n);
        let v_t = v_s - n * v_s.dot(&n);
        let f_t = c.shear;
        let f_n = c.force.dot(&n);
        assert!(f_t.dot(&v_t) <= 0.0);
        assert!(f_t.dot(&n).abs() <= 1e-12 * f_t.norm());
        assert!(f_t.norm() <= law.gamma_s * pair.m_eff * v_t.norm() * (1.0 + 1e-12));
        assert!(f_t.norm() <= law.mu * f_n * (1.0 + 1e-12) + 1e-300);
        assert!((c.power_shear - f_t.norm() * v_t.norm()).abs() <= 1e-12 * c.power_shear + 1e-300);
        // The tangential force's effect on the slip: grain i feels F_t and τ_i, grain j −F_t and
        // τ_j (both −R n̂ × F_t); v_s = (v_i − v_j) − (R_i ω_i + R_j ω_j) × n̂.
        let arm = Volume::torque_per_radius(n, f_t);
        let (a_i, a_j) = (arm * (r_i / i_i), arm * (r_j / i_j));
        let rate = f_t * (1.0 / m_i + 1.0 / m_j) - (a_i * r_i + a_j * r_j).cross(&n);
        let expected = f_t * (k / pair.m_eff);
        assert!((rate - expected).norm() <= 1e-12 * expected.norm() + 1e-300);
    }
}

#[test]
fn co_moving_contact_points_keep_their_spins_through_the_engine() {
    // Two grains touching along an oblique normal with spins Ω and centre velocities ∓R Ω × n̂
    // (contact points moving together) and no gravity: the first step's torques are tiny against
    // those of the same pair slipping at 4R|Ω × n̂| (centre velocities reversed) — below 2e-5 of
    // them: what remains comes from n̂ turning within the step, by 2 R|Ω × n̂| dt / d ≈ 7.5e-6
    // rad — and equal on both grains (τ_i = τ_j, equal radii), over a whole run.
    let law = paper_law();
    let xi = 1e-5;
    let n = Vec3::new(0.48, 0.6, -0.64);
    let omega = Vec3::new(3.0, -7.0, 2.0);
    let c = Vec3::repeat(50.0);
    let d = 2.0 * R - xi;
    let run = |spins: [Vec3; 2], velocities: [Vec3; 2]| {
        let mut p = Particles::<Volume>::new();
        p.push_sphere(c + n * (0.5 * d), velocities[0], R, DENSITY);
        p.push_sphere(c - n * (0.5 * d), velocities[1], R, DENSITY);
        p.omega = spins.to_vec();
        let mut scene = Scene::new(p);
        let dt = 1e-6;
        let mut sim = Simulation::new(free_model(law, 0.0), dt, &scene, Limits::default()).unwrap();
        sim.step(&mut scene).unwrap();
        let first = [
            scene.particles.omega[0] - spins[0],
            scene.particles.omega[1] - spins[1],
        ];
        for _ in 0..2000 {
            sim.step(&mut scene).unwrap();
            let (d0, d1) = (
                scene.particles.omega[0] - spins[0],
                scene.particles.omega[1] - spins[1],
            );
            assert!(
                (d0 - d1).norm() <= 1e-9 * d0.norm() + 1e-15,
                "unequal torques {d0:?} {d1:?}"
            );
        }
        first
    };
    let v = omega.cross(&n) * R;
    let good = run([omega, omega], [v, -v]);
    let wrong = run([omega, omega], [-v, v]);
    println!(
        "first-step Δω: co-moving {:.2e}, slipping {:.2e}",
        good[0].norm(),
        wrong[0].norm()
    );
    assert!(
        good[0].norm() < 2e-5 * wrong[0].norm(),
        "{good:?} vs {wrong:?}"
    );
    assert!((good[0] - good[1]).norm() <= 1e-9 * good[0].norm() + 1e-15);
}
