//! Softening (issue 3, part 2): `[damper] softening = k` divides `Y*` of grains and walls by `k`
//! and multiplies `a` by `k^{2/5}`, which keeps `ψ = a κ^{2/5} v^{1/5}` and so the restitution at
//! every speed. Expected exactly: the Hertz contact time `∝ (m_eff/ρ)^{2/5}`, `ρ ∝ Y*`, grows by
//! `k^{2/5}`, so the automatic `dt` grows by `k^{2/5}` up to the rounding to whole steps per
//! period (a factor within `1 ± 1/steps_per_cycle`); the Hertz compression grows by `k^{2/5}`.

use granular_damper::config::softening::with_softening;
use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::core::restitution::{dissipation_time_for_restitution, restitution};
use granular_damper::report::tables;
use granular_damper::run as runner;
use granular_damper::studies::softening::check;

fn tiny(material: &str, density: f64, softening: &str, cycles_avg: u32) -> Design {
    let text = format!(
        r#"
[mechanism]
frequency = 20.0
velocity_amplitude = 1.0
[damper]
box_length = 0.1
box_height = "open"
{softening}
[damper.grains]
count = 30
radius = 0.005
density = {density:?}
material = {material}
[run]
cycles_skip = 2
cycles_avg = {cycles_avg}
initial_speed = 0.3
"#
    );
    parse_design(&text, "soft", &Overrides::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn softening_by_k_multiplies_contact_time_and_dt_by_k_to_the_two_fifths() {
    let stiff = tiny("\"steel\"", 7850.0, "", 4);
    let p1 = runner::plan_in::<Plane>(&stiff).unwrap();
    for k in [10.0, 100.0, 1000.0] {
        let soft = tiny("\"steel\"", 7850.0, &format!("softening = {k}"), 4);
        assert_eq!(soft, with_softening(&stiff, k), "file key and helper agree");
        let pk = runner::plan_in::<Plane>(&soft).unwrap();
        let expect = f64::powf(k, 0.4);
        let tc = pk.timestep.contact_time / p1.timestep.contact_time;
        assert!(
            rel(tc, expect) < 1e-12,
            "contact time ×{tc}, expected ×{expect}"
        );
        let dt = pk.timestep.dt / p1.timestep.dt;
        let slack = 1.0 / pk.steps_per_cycle as f64 + 1.0 / p1.steps_per_cycle as f64;
        assert!(
            rel(dt, expect) <= slack,
            "dt ×{dt}, expected ×{expect} ± {slack}"
        );
        let ov = pk.overlap_estimate / p1.overlap_estimate;
        assert!(rel(ov, expect) < 1e-12, "overlap estimate ×{ov}");
        assert_eq!(
            soft.damper.grain_law.y_star,
            stiff.damper.grain_law.y_star / k
        );
        assert_eq!(
            soft.damper.wall_law.y_star,
            stiff.damper.wall_law.y_star / k
        );
        assert_eq!(
            soft.damper.grain_law.gamma_s,
            stiff.damper.grain_law.gamma_s
        );
        assert_eq!(soft.damper.grain_law.mu, stiff.damper.grain_law.mu);
    }
}

#[test]
fn restitution_at_the_reference_speed_is_unchanged() {
    let r = 0.005;
    let m = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    for (material, density, e_ref) in [
        ("\"steel\"", 7850.0, Some(0.9)),
        ("\"glass\"", 2500.0, Some(0.95)),
        ("\"paper\"", 1000.0, None),
    ] {
        let stiff = tiny(material, density, "", 4);
        let (r_eff, m_eff) = (r / 2.0, m * density / 2.0);
        let law0 = stiff.damper.grain_law;
        let e0 = restitution(law0.a, law0.y_star, r_eff, m_eff, 1.0);
        if let Some(e) = e_ref {
            assert!(
                (e0 - e).abs() < 1e-6,
                "{material}: e = {e0} at 1 m/s before softening"
            );
        }
        for k in [10.0, 100.0] {
            let law = with_softening(&stiff, k).damper.grain_law;
            for v in [0.1, 1.0, 10.0] {
                let e1 = restitution(law.a, law.y_star, r_eff, m_eff, v);
                let e = restitution(law0.a, law0.y_star, r_eff, m_eff, v);
                assert!(
                    (e1 - e).abs() < 1e-9,
                    "{material} k = {k}, v = {v}: {e1} vs {e}"
                );
            }
            // For the engineering form this is what re-deriving a for the softened Y* gives.
            if let Some(e) = e_ref {
                let a = dissipation_time_for_restitution(e, 1.0, law.y_star, r_eff, m_eff).unwrap();
                assert!(
                    rel(law.a, a) < 1e-6,
                    "{material} k = {k}: a = {} vs re-derived {a}",
                    law.a
                );
            }
        }
    }
}

#[test]
fn softening_is_validated_reported_and_round_trips() {
    let d = tiny("\"steel\"", 7850.0, "softening = 100", 4);
    assert_eq!(d.damper.softening, 100.0);
    let back = parse_design(&d.to_resolved_toml(), "x", &Overrides::default()).unwrap();
    assert_eq!(back, d, "\n{}", d.to_resolved_toml());
    for bad in ["softening = 0.5", "softening = -1", "softening = nan"] {
        let text = d.to_resolved_toml().replace("softening = 100.0", bad);
        let e = parse_design(&text, "x", &Overrides::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("damper.softening") && e.contains("≥ 1"),
            "{bad}: {e}"
        );
    }
    let out = runner::run(
        &runner::plan_in::<Plane>(&tiny("\"paper\"", 1000.0, "softening = 2", 2)).unwrap(),
        None,
        &mut (),
    )
    .unwrap();
    let j = tables::simulation_json(&tiny("\"paper\"", 1000.0, "softening = 2", 2), &out);
    assert_eq!(j["softening"], 2.0);
    assert_eq!(j["y_star"], 7.5e6 / 2.0);
    assert_eq!(j["y_star_unsoftened"], 7.5e6);
}

#[test]
fn b_stays_within_a_loose_band_when_steel_is_softened() {
    let d = tiny("\"steel\"", 7850.0, "", 6);
    let points = check(&d, &[1.0, 100.0], &mut |_| Box::new(()));
    for p in &points {
        println!(
            "softening {:>5}: dt {:.3e} s, {} steps, b = {:.3} ± {:.3} 1/s, change {:+.1} % (noise {:.1} %), {:.2} s",
            p.factor,
            p.dt.unwrap(),
            p.steps.unwrap(),
            p.b.unwrap(),
            p.b_stderr.unwrap(),
            100.0 * p.rel_change.unwrap(),
            100.0 * p.rel_noise.unwrap(),
            p.wall_seconds
        );
        assert!(p.error.is_none(), "{:?}", p.error);
    }
    let (stiff, soft) = (&points[0], &points[1]);
    assert_eq!(stiff.rel_change, Some(0.0));
    assert!(
        soft.steps.unwrap() * 5 < stiff.steps.unwrap(),
        "100× softer needs ≈ 1/6.3 of the steps"
    );
    let change = soft.rel_change.unwrap().abs();
    let noise = soft.rel_noise.unwrap();
    assert!(
        change < 0.3 || change < 3.0 * noise,
        "b changed by {change} (noise {noise})"
    );
}
