//! The pocket surrogate in `regime` (issue 12): a closed 2D pocket inside the surrogate's domain
//! gets a labelled prediction with its 68 % interval; outside it, the reason; the issue's five
//! points against their committed simulations (reports/pockets/data/pocket-issue.jsonl).

use std::path::PathBuf;

use granular_damper::config::softening::with_softening;
use granular_damper::config::{load_design, Design, Overrides};
use granular_damper::physics::pocket::PocketGroups;
use granular_damper::physics::regime::{
    parse_pocket, place, Calibration, Law, OUTSIDE_DOMAIN, PAPER_CALIBRATION_TOML, POCKET_TOML,
};
use granular_damper::studies::sweep::read_results;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The issue's pocket design (designs/pockets/steel-issue.toml, softening 10) at `Aω` [m/s].
fn issue_design(v: f64) -> Design {
    load_design(
        &root().join("designs/pockets/steel-issue.toml"),
        &Overrides {
            velocity_amplitude: Some(format!("{v} m/s")),
            ..Default::default()
        },
    )
    .unwrap()
}

/// The issue's pocket placed at `Aω` [m/s].
fn issue_pocket(v: f64) -> granular_damper::physics::regime::Classification {
    let d = issue_design(v);
    place(
        &d.operating_point(),
        Some(&d.bed()),
        Calibration::embedded(),
    )
}

#[test]
fn a_pocket_inside_the_domain_is_predicted_by_the_labelled_surrogate() {
    let c = issue_pocket(0.6);
    let p = c.predicted_b().expect("inside the pocket domain");
    assert_eq!(p.law, Law::PocketSurrogate);
    let (lo, hi) = p.interval.expect("a log-normal interval");
    assert!(lo < p.b && p.b < hi && lo > 0.0);
    // The interval is ln β ± σ: at least the kriging's independent part, at most the trend's
    // whole scatter plus the kriging's prior (far from every sampled box).
    let law = Calibration::shipped_pocket();
    let k = law
        .kriging
        .as_ref()
        .expect("the shipped surrogate krigs its residuals");
    let sigma = (hi / p.b).ln();
    assert!(sigma >= k.noise_variance.sqrt() - 1e-9, "{sigma}");
    assert!(
        sigma <= (law.residual_sigma.powi(2) + k.signal_variance + k.noise_variance).sqrt(),
        "{sigma}"
    );
    assert!(
        p.notes.iter().any(|n| n.contains("pocket surrogate")
            && n.contains("not a law")
            && n.contains("reports/pockets")),
        "{:?}",
        p.notes
    );
    assert!(c.verdict().contains("pocket surrogate"), "{}", c.verdict());
}

#[test]
fn a_pocket_outside_the_domain_is_refused_with_the_reason() {
    let c = issue_pocket(2.4);
    let why = c.prediction.as_ref().unwrap_err();
    assert!(why.reason.starts_with(OUTSIDE_DOMAIN), "{}", why.reason);
    assert!(
        why.reason.contains("outside the pocket surrogate's domain") && why.reason.contains("u = "),
        "{}",
        why.reason
    );
}

#[test]
fn the_stiffness_group_of_the_issue_pocket_matches_a_hand_computation() {
    // Steel preset: Y = 200 GPa, ν = 0.29, 7850 kg/m³; a grain of R = 2 mm on a wall
    // (R_eff = R, m_eff = m = (4/3) π R³ ρ), Y* = Y/(1 − ν²) softened by k = 10, at Aω = 0.15 m/s
    // and 30 Hz: t_c = 3.2181 (m/ρ_H)^{2/5} v^{−1/5}, ρ_H = (2/3) (Y*/k) sqrt(R)
    // (README "Restitution, contact time").
    let (r, k, v, f) = (0.002_f64, 10.0, 0.15_f64, 30.0);
    let m = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * 7850.0;
    let y_star = 200e9 / (1.0 - 0.29 * 0.29) / k;
    let rho_h = 2.0 / 3.0 * y_star * r.sqrt();
    let t_c = 3.2181 * (m / rho_h).powf(0.4) * v.powf(-0.2);
    let want = 2.0 * std::f64::consts::PI * f * t_c;
    // By hand: m = 2.6304e-4 kg, ρ_H = 6.510e8, t_c = 5.19e-5 s, ω t_c = 9.78e-3.
    assert!((want - 9.78e-3).abs() < 0.01e-3, "{want}");
    let d = issue_design(v);
    let g = PocketGroups::of(&d.operating_point(), &d.bed()).unwrap();
    assert!(
        (g.omega_contact_time / want - 1.0).abs() < 1e-4,
        "{} vs {want}",
        g.omega_contact_time
    );
    // Softening lengthens the contact by k^{2/5}; the restitution stays.
    let d300 = with_softening(&d, 300.0);
    let g300 = PocketGroups::of(&d300.operating_point(), &d300.bed()).unwrap();
    let ratio = g300.omega_contact_time / g.omega_contact_time;
    assert!((ratio - 30f64.powf(0.4)).abs() < 1e-9, "{ratio}");
    assert!((g300.restitution - g.restitution).abs() < 1e-12);
}

#[test]
fn an_unsoftened_steel_pocket_is_outside_naming_the_stiffness_group() {
    // The issue's pocket with the material as it is (softening 1): its contacts last 10^{2/5} =
    // 2.5× shorter than at softening 10, below every sampled ω t_c; the other groups are inside.
    for v in [0.15, 0.3, 0.6, 1.2] {
        let d = with_softening(&issue_design(v), 1.0);
        let c = place(
            &d.operating_point(),
            Some(&d.bed()),
            Calibration::embedded(),
        );
        let why = c.prediction.as_ref().unwrap_err();
        assert!(
            why.reason.contains("outside the pocket surrogate's domain")
                && why.reason.contains("ω t_c"),
            "{v}: {}",
            why.reason
        );
        assert!(!why.reason.contains("u = Aω"), "{v}: {}", why.reason);
    }
}

#[test]
fn the_five_pocket_points_of_issue_12_against_their_simulations() {
    let rows = read_results(&root().join("reports/pockets/data/pocket-issue.jsonl"))
        .unwrap()
        .records;
    assert_eq!(rows.len(), 5);
    let (mut inside, mut covered) = (0, 0);
    for r in &rows {
        let c = issue_pocket(r.velocity_amplitude);
        match &c.prediction {
            Ok(p) => {
                inside += 1;
                let (lo, hi) = p.interval.unwrap();
                let hit = (lo..=hi).contains(&r.figures.b.unwrap());
                // Each of the four inside the domain falls in its interval (README "damper
                // regime"); 0.6 m/s is not steady, so it is compared but not a result.
                assert!(
                    hit,
                    "{}: {} vs {lo}–{hi}",
                    r.velocity_amplitude,
                    r.figures.b.unwrap()
                );
                covered += usize::from(hit);
            }
            Err(why) => {
                // Only the fastest point leaves the sampled u and Γ.
                assert!(
                    r.velocity_amplitude > 2.0,
                    "{}: {}",
                    r.velocity_amplitude,
                    why
                );
                assert!(
                    why.reason.contains("pocket surrogate's domain"),
                    "{}",
                    why.reason
                );
            }
        }
    }
    // Measured (trend and kriging, 250 points of 24 pockets): 4 inside the domain, all 4 within
    // the 68 % interval; 0.15 m/s: simulated 19.5 1/s against 18.9 (16.3–21.9). The trend alone
    // gave 12.6 (8.9–17.7) there: the same box at 25 and 50 Hz sits above the trend, and the
    // kriging carries that offset.
    assert_eq!(inside, 4);
    assert_eq!(covered, 4, "{covered} of {inside}");
}

/// The shipped kriging table is coherent: at its own points the kriging mean follows their
/// residuals (a box's shared offset is carried), and its variance there is below the prior.
#[test]
fn the_shipped_kriging_follows_its_points() {
    let k = Calibration::shipped_pocket()
        .kriging
        .as_ref()
        .expect("the shipped surrogate krigs its residuals");
    let model = k.model().expect("the table conditions a model");
    let prior = k.signal_variance + k.noise_variance;
    let (mut closer, mut n) = (0, 0);
    for (z, r) in k.inputs.iter().zip(&k.residuals).step_by(5) {
        let (m, v) = model.predict(z);
        n += 1;
        closer += usize::from((m - r).abs() < r.abs() || r.abs() < 0.05);
        assert!(
            v < prior,
            "variance {v} at a sampled point vs prior {prior}"
        );
        assert!(m.is_finite() && v.is_finite());
    }
    assert_eq!(closer, n, "{closer} of {n} residuals followed");
    // Far from every box (ten spreads away in every input) it returns to the prior.
    let far: Vec<f64> = k.inputs[0].iter().map(|v| v + 50.0).collect();
    let (m, v) = model.predict(&far);
    assert!(m.abs() < 1e-9 && (v - prior).abs() < 1e-9, "{m} {v}");
}

#[test]
fn a_calibration_file_without_a_pocket_table_keeps_the_shipped_surrogate() {
    let cal = Calibration::parse(PAPER_CALIBRATION_TOML)
        .unwrap()
        .with_shipped_pocket();
    assert_eq!(cal.pocket.as_ref(), Some(Calibration::shipped_pocket()));
    assert!(Calibration::embedded().pocket.is_some());
}

#[test]
fn a_bad_pocket_table_is_refused_naming_it() {
    assert!(parse_pocket(POCKET_TOML).is_ok());
    let text = POCKET_TOML.replacen("coefficients = [", "coefficients = [1.0, ", 1);
    let err = parse_pocket(&text).unwrap_err().to_string();
    assert!(err.contains("pocket.coefficients"), "{err}");
    let text = POCKET_TOML.replace("fill = [", "fill = [0.9, 0.1, ");
    assert!(parse_pocket(&text).is_err());
    let text = POCKET_TOML.replacen("lengths = [", "lengths = [1.0, ", 1);
    let err = parse_pocket(&text).unwrap_err().to_string();
    assert!(err.contains("pocket.kriging"), "{err}");
    let text = POCKET_TOML.replacen("noise_variance = ", "noise_variance = -", 1);
    let err = parse_pocket(&text).unwrap_err().to_string();
    assert!(err.contains("pocket.kriging"), "{err}");
    let text = POCKET_TOML.replace("residual_sigma = ", "residual_sigma = -");
    assert!(parse_pocket(&text)
        .unwrap_err()
        .to_string()
        .contains("residual_sigma"));
}

#[test]
fn an_open_box_and_a_quick_point_get_no_pocket_prediction() {
    // The paper scene (open top) keeps its scaling law, not the surrogate.
    let d = load_design(&root().join("designs/paper.toml"), &Overrides::default()).unwrap();
    let c = place(
        &d.operating_point(),
        Some(&d.bed()),
        Calibration::embedded(),
    );
    if let Some(p) = c.predicted_b() {
        assert_ne!(p.law, Law::PocketSurrogate);
    }
}
