use granular_damper::format::with_error as fmt_with_error;
use granular_damper::stats::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn normal(rng: &mut Pcg64) -> f64 {
    loop {
        let u: f64 = rng.random();
        if u > 0.0 {
            let v: f64 = rng.random();
            return (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos();
        }
    }
}

fn ar1(rng: &mut Pcg64, phi: f64, n: usize, mu: f64) -> Vec<f64> {
    let mut x = normal(rng) / (1.0 - phi * phi).sqrt();
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        out.push(mu + x);
        x = phi * x + normal(rng);
    }
    out
}

fn exact_se_ar1(phi: f64, n: usize) -> f64 {
    let s2 = 1.0 / (1.0 - phi * phi);
    let nf = n as f64;
    let mut sum = 1.0;
    for t in 1..n {
        sum += 2.0 * (1.0 - t as f64 / nf) * phi.powi(t as i32);
    }
    (s2 / nf * sum).sqrt()
}

fn assert_close(a: f64, b: f64, tol: f64) {
    assert!(
        (a - b).abs() <= tol * (1.0 + b.abs()),
        "{a} vs {b} (tol {tol})"
    );
}

// ----- 1. moments -------------------------------------------------------------------------

#[test]
fn moments_hand_example() {
    let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
    assert_close(mean(&x).unwrap(), 5.0, 1e-15);
    assert_close(variance(&x).unwrap(), 32.0 / 7.0, 1e-15);
    assert_close(
        std_error_iid(&x).unwrap(),
        (32.0 / 7.0 / 8.0f64).sqrt(),
        1e-15,
    );
}

#[test]
fn moments_reject_bad_input() {
    assert_eq!(
        mean(&[]),
        Err(StatsError::TooFewPoints { needed: 1, got: 0 })
    );
    assert_eq!(
        variance(&[1.0]),
        Err(StatsError::TooFewPoints { needed: 2, got: 1 })
    );
    assert_eq!(mean(&[1.0, f64::NAN]), Err(StatsError::NonFinite));
    assert_eq!(variance(&[1.0, f64::INFINITY]), Err(StatsError::NonFinite));
    assert!(tau_int(&[1.0, 2.0, 3.0]).is_err());
    assert!(matches!(
        tau_int(&[3.0; 10]),
        Err(StatsError::Degenerate(_))
    ));
    // A constant series has zero error, not NaN.
    let s = mean_with_error(&[3.0; 10]).unwrap();
    assert_eq!((s.mean, s.stderr, s.tau_int), (3.0, 0.0, 0.5));
    assert_eq!(std_error_correlated(&[3.0; 10]).unwrap(), 0.0);
}

// ----- 2. correlated errors ---------------------------------------------------------------

/// Root-mean-square estimated error over replicas divided by the observed spread of the
/// replica means (and by the exact AR(1) value).
fn se_ratio(phi: f64, n: usize, reps: usize, seed: u64, est: impl Fn(&[f64]) -> f64) -> (f64, f64) {
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut means = Vec::with_capacity(reps);
    let mut se2 = 0.0;
    for _ in 0..reps {
        let x = ar1(&mut rng, phi, n, 1.0);
        means.push(mean(&x).unwrap());
        let s = est(&x);
        se2 += s * s;
    }
    let rms = (se2 / reps as f64).sqrt();
    let spread = variance(&means).unwrap().sqrt();
    (rms / spread, rms / exact_se_ar1(phi, n))
}

#[test]
fn correlated_error_matches_true_spread_ar1() {
    for (k, &phi) in [0.0, 0.6].iter().enumerate() {
        for (j, &n) in [30usize, 100].iter().enumerate() {
            let (r_obs, r_exact) = se_ratio(phi, n, 4000, 100 + 10 * k as u64 + j as u64, |x| {
                std_error_correlated(x).unwrap()
            });
            eprintln!("phi={phi} n={n}: est/obs = {r_obs:.3}, est/exact = {r_exact:.3}");
            assert!(
                (0.75..=1.25).contains(&r_obs),
                "phi={phi} n={n}: est/obs = {r_obs}"
            );
            assert!(
                (0.75..=1.25).contains(&r_exact),
                "phi={phi} n={n}: est/exact = {r_exact}"
            );
        }
    }
}

#[test]
fn naive_error_fails_on_correlated_data() {
    // The test above can fail: the iid error is far too small for phi = 0.6 (true factor 1/2).
    let (r, _) = se_ratio(0.6, 100, 2000, 7, |x| std_error_iid(x).unwrap());
    assert!(r < 0.6, "iid error / true spread = {r}");
}

#[test]
fn geyer_window_also_matches() {
    for &phi in &[0.0, 0.6] {
        let (r, _) = se_ratio(phi, 100, 3000, 5, |x| {
            let t = tau_int_with(x, Window::GeyerIps).unwrap();
            (variance(x).unwrap() / x.len() as f64 * 2.0 * t.tau).sqrt()
        });
        assert!((0.75..=1.25).contains(&r), "phi={phi}: {r}");
    }
}

#[test]
fn tau_int_long_ar1() {
    for &phi in &[0.0, 0.6, 0.8] {
        let mut rng = Pcg64::seed_from_u64(11);
        let x = ar1(&mut rng, phi, 50_000, 0.0);
        let t = tau_int(&x).unwrap();
        let truth = (1.0 + phi) / (2.0 * (1.0 - phi));
        assert!(
            (t.tau / truth - 1.0).abs() < 0.1,
            "phi={phi}: tau={} truth={truth}",
            t.tau
        );
        assert!(!t.window_capped);
        assert!(t.window as f64 >= SOKAL_C * t.tau);
    }
}

#[test]
fn tau_int_short_correlated_series_flags_capped_window() {
    let mut rng = Pcg64::seed_from_u64(3);
    let x = ar1(&mut rng, 0.98, 12, 0.0);
    let t = tau_int(&x).unwrap();
    assert!(t.window <= 3);
    assert!(t.tau >= 0.5 && t.tau.is_finite());
}

#[test]
fn autocorrelation_of_ar1() {
    let mut rng = Pcg64::seed_from_u64(12);
    let x = ar1(&mut rng, 0.6, 50_000, 0.0);
    let rho = autocorrelation(&x, 3).unwrap();
    assert_eq!(rho[0], 1.0);
    assert_eq!(rho.len(), 4);
    for (t, r) in rho.iter().enumerate().skip(1) {
        assert!((r - 0.6f64.powi(t as i32)).abs() < 0.02, "rho({t}) = {r}");
    }
}

#[test]
fn blocking_long_series() {
    let mut rng = Pcg64::seed_from_u64(13);
    let n = 1 << 16;
    let x = ar1(&mut rng, 0.6, n, 0.0);
    let b = blocking(&x).unwrap();
    assert!(b.plateau_reached);
    assert_eq!(b.levels[0].block_size, 1);
    assert_eq!(b.levels[0].n_blocks, n);
    assert_close(b.levels[0].stderr, std_error_iid(&x).unwrap(), 1e-12);
    let truth = exact_se_ar1(0.6, n);
    assert!(
        (b.stderr() / truth - 1.0).abs() < 0.15,
        "blocking {} vs {truth}",
        b.stderr()
    );
    let se = std_error_correlated(&x).unwrap();
    assert!((se / truth - 1.0).abs() < 0.1, "tau-based {se} vs {truth}");

    // A short, strongly correlated series: the blocked errors keep rising.
    let mut rng = Pcg64::seed_from_u64(14);
    let x = ar1(&mut rng, 0.95, 32, 0.0);
    let b = blocking(&x).unwrap();
    assert_eq!(
        b.levels.iter().map(|l| l.n_blocks).collect::<Vec<_>>(),
        vec![32, 16, 8, 4, 2]
    );
    assert!(!b.plateau_reached);
    assert!(b.stderr() < exact_se_ar1(0.95, 32));
    // Uncorrelated data: the plateau starts at once.
    let x = ar1(&mut rng, 0.0, 64, 0.0);
    let b = blocking(&x).unwrap();
    assert!(b.plateau_reached);
    assert!(b.chosen <= 1, "chosen {}", b.chosen);
}

// ----- 3. ratio estimator -----------------------------------------------------------------

#[test]
fn ratio_estimator_coverage() {
    // den = 5 + u, num = 2 + 0.8 u + 0.5 v with u, v independent AR(1) (phi = 0.6): R = 0.4,
    // num and den strongly correlated, both autocorrelated.
    for &(n, seed) in &[(30usize, 21u64), (100, 22)] {
        let mut rng = Pcg64::seed_from_u64(seed);
        let reps = 3000;
        let mut hits = 0;
        for _ in 0..reps {
            let u = ar1(&mut rng, 0.6, n, 0.0);
            let v = ar1(&mut rng, 0.6, n, 0.0);
            let den: Vec<f64> = u.iter().map(|a| 5.0 + a).collect();
            let num: Vec<f64> = u
                .iter()
                .zip(&v)
                .map(|(a, b)| 2.0 + 0.8 * a + 0.5 * b)
                .collect();
            let r = ratio_estimate(&num, &den).unwrap();
            assert_eq!(r.n, n);
            assert!(r.stderr > 0.0 && r.tau_int >= 0.5);
            if (r.value - 0.4).abs() <= r.stderr {
                hits += 1;
            }
        }
        let cov = hits as f64 / reps as f64;
        eprintln!("ratio n={n}: coverage {cov:.3}");
        assert!((0.55..=0.80).contains(&cov), "n={n}: coverage {cov}");
    }
}

#[test]
fn ratio_exact_and_degenerate() {
    let den = [1.0, 2.0, 3.0, 4.0, 5.0];
    let num: Vec<f64> = den.iter().map(|d| 0.25 * d).collect();
    let r = ratio_estimate(&num, &den).unwrap();
    assert_close(r.value, 0.25, 1e-15);
    assert!(r.stderr < 1e-15);
    assert!(matches!(
        ratio_estimate(&num, &[1.0, -1.0, 2.0, -2.0, 0.0]),
        Err(StatsError::Degenerate(_))
    ));
    assert_eq!(
        ratio_estimate(&num, &den[..4]),
        Err(StatsError::LengthMismatch(5, 4))
    );
}

// ----- 4. drift ---------------------------------------------------------------------------

#[test]
fn drift_detects_trend_not_noise() {
    let mut rng = Pcg64::seed_from_u64(31);
    let reps = 1000;
    let mut false_alarms = 0;
    let mut detections = 0;
    for _ in 0..reps {
        let x = ar1(&mut rng, 0.6, 60, 10.0);
        if is_drifting(&x, 0.0, 2.0).unwrap() {
            false_alarms += 1;
        }
        // Same noise with a 50 % ramp across the run (halves differ by ≈ 4 combined errors).
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(k, v)| v + 5.0 * k as f64 / 60.0)
            .collect();
        if is_drifting(&y, 0.05, 2.0).unwrap() {
            detections += 1;
        }
    }
    let fa = false_alarms as f64 / reps as f64;
    let det = detections as f64 / reps as f64;
    eprintln!("drift: false alarms {fa:.3}, detections {det:.3}");
    assert!(fa < 0.12, "false alarm rate {fa}");
    assert!(det > 0.8, "detection rate {det}");
}

#[test]
fn drift_values() {
    // Ramp 1..=8 plus a small alternating wiggle: halves 2.5 and 6.5, mean 4.5.
    let x: Vec<f64> = (1..=8)
        .map(|k| k as f64 + if k % 2 == 0 { 0.1 } else { -0.1 })
        .collect();
    let d = drift_test(&x).unwrap();
    assert_close(d.mean_first, 2.5, 1e-14);
    assert_close(d.mean_second, 6.5, 1e-14);
    assert_close(d.rel_diff, 4.0 / 4.5, 1e-14);
    assert!(d.n_sigma > 5.0, "{}", d.n_sigma);
    assert!(is_drifting(&x, 0.1, 3.0).unwrap());
    // Large tolerance: not flagged despite significance.
    assert!(!is_drifting(&x, 1.0, 3.0).unwrap());
    assert!(drift_test(&x[..7]).is_err());
    let flat = [2.0; 10];
    assert_eq!(drift_test(&flat).unwrap().n_sigma, 0.0);
    assert!(!is_drifting(&flat, 0.0, 1.0).unwrap());
}

// ----- 5. fits ----------------------------------------------------------------------------

#[test]
fn linear_fit_unweighted_hand_example() {
    // x̄ = 1.5, ȳ = 3.75, Sxx = 5, Sxy = 9.5 → p1 = 1.9, p0 = 0.9; RSS = 0.7, s² = 0.35.
    let f = linear_fit(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 4.0, 7.0], None).unwrap();
    assert_close(f.p1, 1.9, 1e-14);
    assert_close(f.p0, 0.9, 1e-14);
    assert_close(f.chi2, 0.7, 1e-13);
    assert_eq!(f.dof, 2);
    assert!(!f.cov_from_weights);
    assert_close(f.cov[1][1], 0.07, 1e-13);
    assert_close(f.cov[0][0], 0.245, 1e-13);
    assert_close(f.cov[0][1], -0.105, 1e-13);
    assert_close(f.cov[1][0], -0.105, 1e-13);
    assert_close(f.reduced_chi2().unwrap(), 0.35, 1e-13);
}

#[test]
fn linear_fit_weighted_hand_example() {
    // w = (1, 1, 1/4): Σw = 9/4, x̄w = 2/3, ȳw = 16/9, Sxx = 1, Sxy = 4/3.
    let f = linear_fit(&[0.0, 1.0, 2.0], &[1.0, 2.0, 4.0], Some(&[1.0, 1.0, 2.0])).unwrap();
    assert_close(f.p1, 4.0 / 3.0, 1e-14);
    assert_close(f.p0, 8.0 / 9.0, 1e-14);
    assert_close(f.cov[1][1], 1.0, 1e-14);
    assert_close(f.cov[0][0], 8.0 / 9.0, 1e-14);
    assert_close(f.cov[0][1], -2.0 / 3.0, 1e-14);
    assert!(f.cov_from_weights);
}

#[test]
fn linear_fit_rejects_degenerate() {
    assert!(matches!(
        linear_fit(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0], None),
        Err(StatsError::Degenerate(_))
    ));
    assert!(linear_fit(&[1.0, 2.0], &[1.0, 2.0], None).is_err());
    assert!(linear_fit(&[1.0, 2.0], &[1.0, 2.0], Some(&[0.1, 0.1])).is_ok());
    assert_eq!(
        linear_fit(&[1.0, 2.0], &[1.0, 2.0], Some(&[0.1, 0.0])),
        Err(StatsError::NonPositive("error of y"))
    );
}

const G: f64 = 9.81;

#[test]
fn proportional_fit_exact_data() {
    // b = C g/(Aω) with C = 0.37, and b = C Aω/L with C = 2.5.
    let aw = [0.05, 0.1, 0.2, 0.4, 0.8];
    let l = [0.02, 0.03, 0.05, 0.08, 0.1];
    let b1: Vec<f64> = aw.iter().map(|x| 0.37 * G / x).collect();
    let f1 = fit_proportional_log_with(&aw, &b1, None, |x| G / x).unwrap();
    assert!((f1.c - 0.37).abs() < 1e-12 * 0.37, "{}", f1.c);
    assert!(f1.c_err.unwrap() < 1e-12);
    assert!(f1.note.is_none());
    let fx: Vec<f64> = aw.iter().zip(&l).map(|(a, l)| a / l).collect();
    let b2: Vec<f64> = fx.iter().map(|f| 2.5 * f).collect();
    let f2 = fit_proportional_log(&fx, &b2, Some(&[0.1, 0.2, 0.1, 0.05, 0.3])).unwrap();
    assert!((f2.c - 2.5).abs() < 1e-12 * 2.5, "{}", f2.c);
}

#[test]
fn proportional_fit_coverage_noisy() {
    for &weighted in &[false, true] {
        let mut rng = Pcg64::seed_from_u64(if weighted { 41 } else { 42 });
        let aw = [0.05, 0.08, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0];
        let rel: Vec<f64> = (0..aw.len())
            .map(|i| 0.05 + 0.03 * (i % 4) as f64)
            .collect();
        let reps = 3000;
        let mut hits = 0;
        for _ in 0..reps {
            let b: Vec<f64> = aw
                .iter()
                .zip(&rel)
                .map(|(x, e)| {
                    let s = if weighted { *e } else { 0.1 };
                    0.37 * G / x * (s * normal(&mut rng)).exp()
                })
                .collect();
            let f = fit_proportional_log_with(&aw, &b, weighted.then_some(&rel[..]), |x| G / x)
                .unwrap();
            if (f.c - 0.37).abs() <= f.c_err.unwrap() {
                hits += 1;
            }
        }
        let cov = hits as f64 / reps as f64;
        // ±1 se with 9 degrees of freedom: ≈ 0.66.
        eprintln!("proportional weighted={weighted}: coverage {cov:.3}");
        assert!(
            (0.60..=0.74).contains(&cov),
            "weighted={weighted}: coverage {cov}"
        );
    }
}

#[test]
fn proportional_fit_small_n_and_bad_input() {
    let f = fit_proportional_log(&[2.0], &[6.0], None).unwrap();
    assert_close(f.c, 3.0, 1e-15);
    assert!(f.c_err.is_none() && f.note.is_some());
    let f = fit_proportional_log(&[2.0, 4.0], &[6.0, 13.0], None).unwrap();
    assert!(f.c_err.unwrap() > 0.0 && f.note.is_some());
    assert_eq!(
        fit_proportional_log(&[1.0, 2.0], &[1.0, -2.0], None),
        Err(StatsError::NonPositive("y"))
    );
    assert_eq!(
        fit_proportional_log(&[0.0, 2.0], &[1.0, 2.0], None),
        Err(StatsError::NonPositive("f(x)"))
    );
    assert!(fit_proportional_log_with(&[0.0, 1.0], &[1.0, 2.0], None, |x| 1.0 / x).is_err());
}

#[test]
fn power_law_fit() {
    let x = [1.0, 2.0, 4.0, 8.0, 16.0];
    let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(-1.5)).collect();
    let f = fit_power_law(&x, &y, None).unwrap();
    assert_close(f.c, 3.0, 1e-12);
    assert_close(f.p, -1.5, 1e-12);
    assert!(f.c_err < 1e-10 && f.p_err < 1e-10);

    // Noisy: the true exponent lies within 1 se in roughly 2/3 of replicas.
    let mut rng = Pcg64::seed_from_u64(51);
    let xs: Vec<f64> = (0..12).map(|i| 0.1 * 1.5f64.powi(i)).collect();
    let reps = 2000;
    let (mut hit_p, mut hit_c) = (0, 0);
    for _ in 0..reps {
        let ys: Vec<f64> = xs
            .iter()
            .map(|v| 2.0 * v.powf(0.7) * (0.1 * normal(&mut rng)).exp())
            .collect();
        let f = fit_power_law(&xs, &ys, None).unwrap();
        hit_p += ((f.p - 0.7).abs() <= f.p_err) as usize;
        hit_c += ((f.c.ln() - 2.0f64.ln()).abs() <= f.c_err / f.c) as usize;
    }
    for (name, h) in [("p", hit_p), ("c", hit_c)] {
        let cov = h as f64 / reps as f64;
        eprintln!("power law {name}: coverage {cov:.3}");
        assert!((0.60..=0.75).contains(&cov), "{name}: coverage {cov}");
    }
}

// ----- 6. seeds ---------------------------------------------------------------------------

#[test]
fn combine_seeds_example() {
    let s = combine_seeds(&[1.0, 2.0, 3.0, 4.0], Some(&[0.2, 0.2, 0.2, 0.2])).unwrap();
    assert_close(s.mean, 2.5, 1e-15);
    assert_close(s.scatter_err.unwrap(), (5.0f64 / 3.0 / 4.0).sqrt(), 1e-14);
    assert_close(s.propagated_err.unwrap(), 0.1, 1e-14);
    assert_close(s.err().unwrap(), s.scatter_err.unwrap(), 0.0);
    assert!(s.consistency().unwrap() > 6.0);
    let one = combine_seeds(&[1.5], Some(&[0.3])).unwrap();
    assert!(one.scatter_err.is_none());
    assert_close(one.err().unwrap(), 0.3, 1e-15);
    assert!(combine_seeds(&[1.5], None).unwrap().err().is_none());
    assert!(combine_seeds(&[], None).is_err());
    assert!(combine_seeds(&[1.0, 2.0], Some(&[0.1])).is_err());
}

#[test]
fn combine_seeds_scatter_matches_propagated_for_consistent_errors() {
    // 5 seeds with honest errors: the two error estimates agree on average.
    let mut rng = Pcg64::seed_from_u64(61);
    let reps = 2000;
    let mut ratio2 = 0.0;
    for _ in 0..reps {
        let v: Vec<f64> = (0..5).map(|_| 1.0 + 0.1 * normal(&mut rng)).collect();
        let s = combine_seeds(&v, Some(&[0.1; 5])).unwrap();
        ratio2 += (s.scatter_err.unwrap() / s.propagated_err.unwrap()).powi(2);
    }
    let r = (ratio2 / reps as f64).sqrt();
    assert!((0.9..=1.1).contains(&r), "{r}");
}

// ----- 7. relative error, formatting ------------------------------------------------------

#[test]
fn relative_error_cases() {
    assert_close(relative_error(1.1, 1.0).unwrap(), 0.1, 1e-14);
    assert_close(relative_error(-1.1, -1.0).unwrap(), -0.1, 1e-14);
    assert!(relative_error(1.0, 0.0).is_err());
    assert!(relative_error(f64::NAN, 1.0).is_err());
}

#[test]
fn formatting_examples() {
    assert_eq!(fmt_with_error(1.2345, 0.0321), "1.23 ± 0.03");
    assert_eq!(fmt_with_error(1.2346, 0.0123), "1.235 ± 0.012");
    assert_eq!(fmt_with_error(1.2345, 0.096), "1.23 ± 0.10");
    assert_eq!(fmt_with_error(12345.0, 321.0), "12300 ± 300");
    assert_eq!(fmt_with_error(0.5, 2.0), "1 ± 2");
    assert_eq!(fmt_with_error(-0.001, 0.5), "0.0 ± 0.5");
    assert_eq!(fmt_with_error(1.234e-7, 3.1e-9), "(1.23 ± 0.03)e-7");
    assert_eq!(fmt_with_error(6.02e23, 1.5e21), "(6.020 ± 0.015)e23");
    assert_eq!(fmt_with_error(1.2345, 0.0), "1.2345 ± 0");
    assert_eq!(fmt_with_error(1.234e-7, 0.0), "1.234e-7 ± 0");
    assert_eq!(fmt_with_error(0.0, 0.0), "0 ± 0");
    assert_eq!(fmt_with_error(1.2345, f64::NAN), "1.2345 ± ?");
    assert_eq!(fmt_with_error(1.2345, f64::INFINITY), "1.2345 ± inf");
    assert_eq!(fmt_with_error(f64::NAN, 0.1), "NaN");
    assert_eq!(fmt_with_error(1.2345, -0.0321), "1.23 ± 0.03");
    assert_eq!(fmt_with_error(100.0, 10.0), "100 ± 10");
    let s = Summary {
        mean: 1.2345,
        stderr: 0.0321,
        tau_int: 0.5,
        n: 10,
    };
    assert_eq!(s.to_string(), "1.23 ± 0.03");
}
