//! Head-on collisions through the engine (`Simulation::step`) against the test's own
//! integration of the one-contact equation (tests/common/reference.rs).
//!
//! Physics being checked (Salueña–Pöschel–Esipov normal law, clamped at `F_N ≥ 0`):
//! `m_eff ξ'' + ρ (ξ^{3/2} + (3/2) a √ξ ξ') = 0`, `ρ = (2/3) Y* √R_eff`. The coefficient of
//! restitution depends on the impact speed only through `ψ = a κ^{2/5} v^{1/5}`, `κ = ρ/m_eff`.
//! Published converged values (Schwager & Pöschel 2008 style integration, as tabulated in the
//! project's physics notes) for both ways a contact can end:
//!
//! | ψ    | ε, ends at ξ = 0 | ε, ends at F_N = 0 |
//! |------|------------------|--------------------|
//! | 0.02 | 0.9661 | 0.9661 |
//! | 0.05 | 0.9178 | 0.9181 |
//! | 0.10 | 0.8433 | 0.8451 |
//! | 0.20 | 0.7140 | 0.7221 |
//! | 0.30 | 0.6059 | 0.6236 |
//! | 0.50 | 0.4369 | 0.4788 |
//! | 1.00 | 0.1841 | 0.2811 |
//!
//! Elastic (a = 0) Hertz contact: duration `3.2181 (m_eff/ρ)^{2/5} v^{-1/5}`, largest
//! compression `(5 m_eff v²/(4ρ))^{2/5}`.

mod common;

use common::paper_law;
use common::reference::{
    collision, engine_collision, head_on, hertz_compression, hertz_duration, pair_of, ContactEnd,
    Target,
};
use granular_damper::core::material::ContactLaw;

/// Impact speeds over two decades [m/s].
const SPEEDS: [f64; 6] = [0.1, 0.3, 1.0, 3.0, 5.0, 10.0];

/// The paper material without shear, so that only the normal law acts.
fn frictionless() -> ContactLaw {
    ContactLaw {
        gamma_s: 0.0,
        mu: 0.0,
        ..paper_law()
    }
}

const TABLE: [(f64, f64, f64); 7] = [
    (0.02, 0.9661, 0.9661),
    (0.05, 0.9178, 0.9181),
    (0.10, 0.8433, 0.8451),
    (0.20, 0.7140, 0.7221),
    (0.30, 0.6059, 0.6236),
    (0.50, 0.4369, 0.4788),
    (1.00, 0.1841, 0.2811),
];

#[test]
fn reference_reproduces_published_restitution_table() {
    // Tolerance 1.5e-4: the table is printed to 4 digits (±5e-5 rounding) and came from an
    // independent integration; anything beyond ~1e-4 would mean our reference is wrong.
    for &(psi, eps_overlap, eps_force) in &TABLE {
        let a = collision(psi, ContactEnd::Overlap, 1e-4).restitution;
        let b = collision(psi, ContactEnd::Force, 1e-4).restitution;
        println!(
            "ψ = {psi}: ξ=0 end {a:.6} (table {eps_overlap}), F=0 end {b:.6} (table {eps_force})"
        );
        assert!(
            (a - eps_overlap).abs() < 1.5e-4,
            "ψ = {psi}: ε(ξ=0) = {a}, table {eps_overlap}"
        );
        assert!(
            (b - eps_force).abs() < 1.5e-4,
            "ψ = {psi}: ε(F=0) = {b}, table {eps_force}"
        );
        // Clamping can only raise ε (it removes the attractive end of the force).
        assert!(b >= a - 1e-12);
    }
}

#[test]
fn reference_is_converged_and_matches_elastic_hertz() {
    // Halving the step changes ε by < 1e-10: the reference is far more accurate than the
    // 1e-4-level engine comparisons need (RK4 in √X near onset keeps the full order).
    for psi in [0.0, 0.02, 0.3, 1.0] {
        for end in [ContactEnd::Overlap, ContactEnd::Force] {
            let c1 = collision(psi, end, 2e-4);
            let c2 = collision(psi, end, 1e-4);
            assert!(
                (c1.restitution - c2.restitution).abs() < 1e-10,
                "ψ={psi} {end:?}: {c1:?} vs {c2:?}"
            );
            assert!(
                (c1.duration - c2.duration).abs() < 1e-9,
                "ψ={psi} {end:?}: {c1:?} vs {c2:?}"
            );
        }
    }
    // Elastic: ε = 1, duration 3.2181 τ (the constant is 4-digit rounded: ±5e-5 ⇒ 1e-4 tol.),
    // maximum compression (5/4)^{2/5} in units of v τ (sampling error ~1e-9).
    let e = collision(0.0, ContactEnd::Force, 1e-4);
    assert!((e.restitution - 1.0).abs() < 1e-10, "{e:?}");
    assert!((e.duration - 3.2181).abs() < 1e-4, "{e:?}");
    assert!(
        (e.max_compression - 1.25f64.powf(0.4)).abs() < 1e-8,
        "{e:?}"
    );
}

/// Runs the engine against the reference for one target and returns the largest |Δε| at
/// 50 and at 200 steps per contact.
fn restitution_sweep(target: Target) -> (f64, f64) {
    let law = frictionless();
    let (r_eff, m_eff) = pair_of(target);
    let (mut worst50, mut worst200) = (0.0f64, 0.0f64);
    for &v in &SPEEDS {
        let reference = head_on(&law, r_eff, m_eff, v);
        // 3.37 steps of flight before contact: the onset falls between steps.
        let e50 = engine_collision(law, target, v, 50.0, 3.37, 0.0, 0.0).restitution;
        let e200 = engine_collision(law, target, v, 200.0, 3.37, 0.0, 0.0).restitution;
        let (d50, d200) = (
            (e50 - reference.restitution).abs(),
            (e200 - reference.restitution).abs(),
        );
        println!(
            "{target:?} v = {v:5.2} m/s ψ = {:.5}: reference {:.6}, engine@50 {e50:.6} (|Δ| {d50:.1e}), engine@200 {e200:.6} (|Δ| {d200:.1e})",
            reference.psi, reference.restitution
        );
        // 1e-3 at the engine's default 50 steps per contact: the physics notes' accuracy target
        // ("errors in ε of a few 1e-4 need about 50 steps per contact").
        assert!(
            d50 < 1e-3,
            "{target:?} at {v} m/s, 50 steps: engine {e50}, reference {}",
            reference.restitution
        );
        // At 200 steps the error must be clearly smaller (second order: ~16× in theory; we ask
        // for 2e-4, the sqrt onset and the clamped end make the observed order lower).
        assert!(
            d200 < 2e-4,
            "{target:?} at {v} m/s, 200 steps: engine {e200}, reference {}",
            reference.restitution
        );
        worst50 = worst50.max(d50);
        worst200 = worst200.max(d200);
    }
    println!("{target:?}: worst |Δε| {worst50:.2e} at 50 steps, {worst200:.2e} at 200 steps, ratio {:.1}", worst50 / worst200);
    assert!(worst200 < worst50, "refining the step did not improve ε");
    (worst50, worst200)
}

#[test]
fn grain_grain_restitution_matches_reference() {
    restitution_sweep(Target::Grain);
}

#[test]
fn grain_floor_restitution_matches_reference() {
    restitution_sweep(Target::Floor);
}

#[test]
fn grain_side_wall_restitution_matches_reference() {
    restitution_sweep(Target::LeftWall);
}

#[test]
fn head_on_with_shear_on_is_the_same_collision() {
    // Head-on with the full paper law (shear on): no tangential velocity ⇒ v_rel = 0 ⇒ the
    // shear branch must contribute nothing; ε identical to the frictionless run to 1e-12.
    for target in [Target::Grain, Target::Floor] {
        let a = engine_collision(paper_law(), target, 1.0, 50.0, 3.37, 0.0, 0.0);
        let b = engine_collision(frictionless(), target, 1.0, 50.0, 3.37, 0.0, 0.0);
        assert!(
            (a.restitution - b.restitution).abs() < 1e-12,
            "{target:?}: {} vs {}",
            a.restitution,
            b.restitution
        );
        assert!(a.particles.omega.iter().all(|w| w.abs() < 1e-12));
    }
}

#[test]
fn elastic_contact_duration_and_compression_match_hertz() {
    let elastic = ContactLaw {
        y_star: 7.5e6,
        a: 0.0,
        gamma_s: 0.0,
        mu: 0.0,
    };
    for target in [Target::Grain, Target::Floor, Target::LeftWall] {
        let (r_eff, m_eff) = pair_of(target);
        for &v in &SPEEDS {
            let t_c = hertz_duration(elastic.y_star, r_eff, m_eff, v);
            let xi_max = hertz_compression(elastic.y_star, r_eff, m_eff, v);
            // At 200 steps per contact the step count resolves the duration to 1/200 = 0.5 %,
            // inside the 1 % tolerance.
            let fine = engine_collision(elastic, target, v, 200.0, 3.37, 0.0, 0.0);
            let counted = fine.contact_steps as f64 * fine.dt;
            // At the default 50 steps the count is only good to 1/50 = 2 %, so there the duration
            // comes from the interpolated zero crossings of ξ (linear in t there: O(dt²)).
            let coarse = engine_collision(elastic, target, v, 50.0, 3.37, 0.0, 0.0);
            let e_count = counted / t_c - 1.0;
            let e_interp = coarse.duration_interpolated / t_c - 1.0;
            let e_xi200 = fine.max_compression / xi_max - 1.0;
            let e_xi50 = coarse.max_compression / xi_max - 1.0;
            println!(
                "{target:?} v = {v:5.2}: t_c {t_c:.4e} s; steps×dt@200 {e_count:+.2e}, interpolated@50 {e_interp:+.2e}; ξ_max {xi_max:.4e} m: @200 {e_xi200:+.2e}, @50 {e_xi50:+.2e}; ε@50 {:.7}",
                coarse.restitution
            );
            assert!(
                e_count.abs() < 0.01,
                "{target:?} {v}: duration (count) off by {e_count}"
            );
            assert!(
                e_interp.abs() < 0.01,
                "{target:?} {v}: duration (interpolated) off by {e_interp}"
            );
            // 1 %: the sampled maximum misses the true one by at most (π/N)²/8 ≈ 0.05 % at 50.
            assert!(
                e_xi200.abs() < 0.01 && e_xi50.abs() < 0.01,
                "{target:?} {v}: ξ_max off by {e_xi200} / {e_xi50}"
            );
            // Elastic: velocity Verlet gives back the speed to better than 1e-3 at 50 steps.
            assert!(
                (coarse.restitution - 1.0).abs() < 1e-3,
                "{target:?} {v}: elastic ε = {}",
                coarse.restitution
            );
        }
    }
}
