//! Honest uncertainty: MSER on series with a known transient, the combined error of synthetic
//! ensembles, the steadiness criteria, the ramped start, the tuner under noise, and a bias check
//! of short against long ensembles on a small scene.

use granular_damper::config::{parse_design, Overrides};
use granular_damper::core::drive::Drive;
use granular_damper::core::measure::Measurement;
use granular_damper::core::observe::CycleRecord;
use granular_damper::core::plane::Plane;
use granular_damper::design::tune::{maximize, Stage, TuneProblem};
use granular_damper::run as runner;
use granular_damper::run::{judge, TransientCut, TransientTest};
use granular_damper::stats;

type Never = std::convert::Infallible;

/// A reproducible stream of standard normal numbers (PCG-like LCG + Box–Muller).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

// ---------------------------------------------------------------------------------------------
// MSER

/// An exponential transient `2 e^{−i/5}` over unit-mean noise of σ = 0.05: the transient falls
/// below the noise after 5 ln(40) ≈ 18 values. MSER cuts there (within the noise of the rule).
#[test]
fn mser_cuts_a_known_transient() {
    let mut cuts = Vec::new();
    for seed in 0..20 {
        let mut g = Normal(seed);
        let x: Vec<f64> = (0..100)
            .map(|i| 1.0 + 2.0 * (-(i as f64) / 5.0).exp() + 0.05 * g.next())
            .collect();
        let m = stats::mser(&x).unwrap();
        assert!(!m.at_limit);
        cuts.push(m.truncation);
    }
    let mean = cuts.iter().sum::<usize>() as f64 / cuts.len() as f64;
    eprintln!("MSER cuts {cuts:?}, mean {mean}");
    assert!(cuts.iter().all(|&d| (8..=40).contains(&d)), "{cuts:?}");
    assert!((12.0..=28.0).contains(&mean), "mean cut {mean}");
}

/// On stationary noise MSER cuts little; on a trend that lasts the whole series it cannot find
/// the end and says so (`at_limit`); too short a series is refused.
#[test]
fn mser_on_stationary_noise_and_on_a_trend() {
    let mut g = Normal(7);
    let mut small = 0;
    for _ in 0..50 {
        let x: Vec<f64> = (0..60).map(|_| 1.0 + 0.05 * g.next()).collect();
        let m = stats::mser(&x).unwrap();
        if m.truncation <= 15 {
            small += 1;
        }
    }
    assert!(
        small >= 40,
        "{small} of 50 stationary series cut by ≤ 15 of 60"
    );
    let trend: Vec<f64> = (0..40)
        .map(|i| 2.0 - 0.02 * i as f64 + 0.005 * g.next())
        .collect();
    assert!(stats::mser(&trend).unwrap().at_limit);
    assert!(stats::mser(&[1.0; 5]).is_err());
}

// ---------------------------------------------------------------------------------------------
// Combined error of ensembles

#[test]
fn t_quantiles_match_closed_forms() {
    let p = stats::ONE_SIGMA;
    // ν = 1: tan(π(p − ½)); ν = 2: (2p − 1)/sqrt(2p(1 − p)).
    let t1 = (std::f64::consts::PI * (p - 0.5)).tan();
    let t2 = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
    assert!((stats::t_quantile(p, 1.0).unwrap() - t1).abs() < 1e-6);
    assert!((stats::t_quantile(p, 2.0).unwrap() - t2).abs() < 1e-6);
    assert!((stats::t_quantile(p, 1000.0).unwrap() - 1.0).abs() < 2e-3);
}

/// Synthetic ensembles of 3 runs: each run's value is the truth plus a bed offset (σ_seed)
/// plus its own noise (σ_run, which the run states). The stated ±1 error covers the truth in
/// about 68 % of 4000 ensembles — whether the seeds or the runs dominate — and the reported
/// spread/run-error ratio is ≈ 1 when the beds do not differ and ≫ 1 when they do.
#[test]
fn combined_error_covers_the_truth_of_synthetic_ensembles() {
    for (sigma_seed, sigma_run) in [(0.0, 1.0), (3.0, 1.0), (1.0, 1.0)] {
        let mut g = Normal(42);
        let (mut covered, mut ratio, n) = (0, 0.0, 4000);
        for _ in 0..n {
            let values: Vec<f64> = (0..3)
                .map(|_| 10.0 + sigma_seed * g.next() + sigma_run * g.next())
                .collect();
            let e = stats::ensemble_mean(&values, Some(&[sigma_run; 3])).unwrap();
            let err = e.stderr.unwrap();
            assert!(err >= e.stderr_within.unwrap() && err >= e.stderr_seeds.unwrap());
            if (e.mean - 10.0).abs() <= err {
                covered += 1;
            }
            ratio += e.ratio.unwrap() / n as f64;
        }
        let coverage = covered as f64 / n as f64;
        eprintln!(
            "σ_seed {sigma_seed}, σ_run {sigma_run}: coverage {coverage:.3}, mean ratio {ratio:.2}"
        );
        assert!((0.64..=0.80).contains(&coverage), "coverage {coverage}");
        if sigma_seed == 0.0 {
            assert!((0.75..=1.1).contains(&ratio), "ratio {ratio}");
        }
        if sigma_seed == 3.0 {
            assert!(ratio > 2.0, "ratio {ratio}");
        }
    }
    // One run: the within-run error alone, no between-seed part.
    let one = stats::ensemble_mean(&[2.0], Some(&[0.1])).unwrap();
    assert_eq!(one.stderr, Some(0.1));
    assert_eq!(one.stderr_seeds, None);
    assert_eq!(one.dominated_by(), Some("run"));
}

// ---------------------------------------------------------------------------------------------
// Steadiness criteria

/// A cycle dissipating `p` W and injecting `w` W, with `Σ m v²` = `mv2` J, over 0.05 s.
fn cycle(p: f64, w: f64, mv2: f64) -> CycleRecord {
    let d = 0.05;
    CycleRecord {
        duration: d,
        normal_grain: p * d,
        work_walls: w * d,
        energy_start: 1.0,
        energy_end: 1.0,
        int_mv2: mv2 * d,
        int_mv2_box: mv2 * d,
        int_vbox2: d,
        steps: 100,
        ..Default::default()
    }
}

fn verdict(cycles: &[CycleRecord], heights: &[f64], test: TransientTest) -> runner::Steadiness {
    let m = Measurement::from_cycles(cycles).unwrap();
    judge(&m, cycles, heights, 0, TransientCut { extra: 0, test })
}

#[test]
fn steadiness_criteria_and_their_limits() {
    let flat = vec![cycle(1.0, 1.0, 2.0); 20];
    let h = vec![0.05; 20];
    let v = verdict(&flat, &h, TransientTest::Passed);
    assert!(v.steady, "{:?}", v.reasons);

    // Injected power 1.5 % above the dissipated: steady; 2.5 %: not.
    let near = vec![cycle(1.0, 1.015, 2.0); 20];
    assert!(verdict(&near, &h, TransientTest::Passed).steady);
    let off = vec![cycle(1.0, 1.025, 2.0); 20];
    let v = verdict(&off, &h, TransientTest::Passed);
    assert!(
        !v.steady && v.reasons[0].contains("injected power"),
        "{:?}",
        v.reasons
    );

    // Σ m v² 2.5 % higher in the second half: steady; 3.5 %: not.
    let drift = |r: f64| -> Vec<CycleRecord> {
        (0..20)
            .map(|i| cycle(1.0, 1.0, if i < 10 { 2.0 } else { 2.0 * (1.0 + r) }))
            .collect()
    };
    assert!(verdict(&drift(0.025), &h, TransientTest::Passed).steady);
    let v = verdict(&drift(0.035), &h, TransientTest::Passed);
    assert!(
        !v.steady && v.reasons[0].contains("Σ m v²"),
        "{:?}",
        v.reasons
    );

    // The centre of mass 4 % higher in the second half: steady; 6 %: not.
    let com = |r: f64| -> Vec<f64> {
        (0..20)
            .map(|i| if i < 10 { 0.05 } else { 0.05 * (1.0 + r) })
            .collect()
    };
    assert!(verdict(&flat, &com(0.04), TransientTest::Passed).steady);
    let v = verdict(&flat, &com(0.06), TransientTest::Passed);
    assert!(
        !v.steady && v.reasons[0].contains("centre of mass"),
        "{:?}",
        v.reasons
    );

    // Never steady when the transient test fails or cannot be made.
    for t in [TransientTest::Failed, TransientTest::TooShort] {
        let v = verdict(&flat, &h, t);
        assert!(!v.steady);
        assert!(v.reasons[0].contains("transient"), "{:?}", v.reasons);
    }
}

/// `n` cycles whose `Σ m v²` is `2 (1 + trend·i/n + cv·AR(1))`, the AR(1) noise of unit
/// variance and correlation `rho` from one cycle to the next (a bed's bursts last a few cycles).
fn noisy(n: usize, cv: f64, rho: f64, trend: f64, rng: &mut Normal) -> Vec<CycleRecord> {
    let mut e = rng.next();
    (0..n)
        .map(|i| {
            e = rho * e + (1.0 - rho * rho).sqrt() * rng.next();
            let mv2 = 2.0 * (1.0 + trend * i as f64 / n as f64 + cv * e);
            cycle(1.0, 1.0, mv2)
        })
        .collect()
}

/// The drift test judges a drift against its noise (README "Protocol"): windows of a steady
/// but noisy bed (30 cycles, 20 % cycle-to-cycle scatter correlated over ≈ 3 cycles, as the
/// 40-grain examples measure) are flagged by chance about as often as two errors say (5 % for
/// Gaussian errors; 39 of 400 here, the halves' errors coming from 15 correlated values each;
/// limit 12 %), where the tolerance alone flags 320 of them; a real trend is
/// still caught when the noise is below it, and a quiet drift just above 3 % too.
#[test]
fn a_drift_counts_only_beyond_its_noise() {
    let h = vec![0.05; 30];
    let mut rng = Normal(7);
    let (mut flagged, mut beyond_tolerance) = (0, 0);
    let trials = 400;
    for _ in 0..trials {
        let c = noisy(30, 0.2, 0.5, 0.0, &mut rng);
        let v = verdict(&c, &h, TransientTest::Passed);
        let m = Measurement::from_cycles(&c).unwrap();
        assert!(m.sum_mv2_drift_stderr.unwrap() > 0.0);
        beyond_tolerance += usize::from(m.sum_mv2_drift.abs() > 0.03);
        flagged += usize::from(v.reasons.iter().any(|r| r.contains("Σ m v²")));
    }
    eprintln!("steady noisy windows: {beyond_tolerance} of {trials} beyond 3 %, {flagged} flagged");
    assert!(
        beyond_tolerance > trials / 2,
        "the tolerance alone flags {beyond_tolerance} of {trials}"
    );
    assert!(
        flagged < trials * 12 / 100,
        "{flagged} of {trials} steady windows flagged"
    );
    // A 20 % rise over the window with 2 % noise: a drift of ≈ 10 %, flagged (the rise inside
    // each half reads as correlated scatter and raises its error to ≈ 3 %, still well below it).
    let v = verdict(
        &noisy(30, 0.02, 0.5, 0.2, &mut rng),
        &h,
        TransientTest::Passed,
    );
    assert!(
        v.reasons.iter().any(|r| r.contains("Σ m v²")),
        "{:?}",
        v.reasons
    );
    assert!(
        v.sum_mv2_drift > 0.08 && v.sum_mv2_drift_stderr.unwrap() < 0.045,
        "{v:?}"
    );
    // A 4 % step between quiet halves (0.1 % noise): beyond the tolerance and the noise.
    let c: Vec<CycleRecord> = (0..30)
        .map(|i| {
            let e = 0.001 * rng.next();
            cycle(1.0, 1.0, 2.0 * (1.0 + e + if i < 15 { 0.0 } else { 0.04 }))
        })
        .collect();
    assert!(!verdict(&c, &h, TransientTest::Passed).steady);
    // The centre of mass the same way: a 10 % drift in 1 % noise is flagged, the same scatter
    // without a drift is not.
    let com = |trend: f64, rng: &mut Normal| -> Vec<f64> {
        (0..30)
            .map(|i| 0.05 * (1.0 + trend * (i >= 15) as u8 as f64 + 0.01 * rng.next()))
            .collect()
    };
    let flat = vec![cycle(1.0, 1.0, 2.0); 30];
    let v = verdict(&flat, &com(0.1, &mut rng), TransientTest::Passed);
    assert!(
        v.reasons.iter().any(|r| r.contains("centre of mass")),
        "{:?}",
        v.reasons
    );
    assert!(verdict(&flat, &com(0.0, &mut rng), TransientTest::Passed).steady);
}

// ---------------------------------------------------------------------------------------------
// The ramped start

/// The default ramp (2 whole cycles) starts the box at rest and has no velocity jump at its
/// end; a continuing run starts at the previous amplitude's velocity.
#[test]
fn ramped_start_has_no_velocity_jump() {
    let f = 20.0;
    let (a, period) = (0.01, 1.0 / f);
    let d = Drive::sinusoidal(f, a).with_ramp(2.0 * period);
    assert_eq!(d.velocity(0.0), 0.0);
    assert_eq!(d.position(0.0), 0.0);
    let (t, h) = (2.0 * period, 1e-9);
    let jump = (d.velocity(t + h) - d.velocity(t - h)).abs();
    assert!(jump < 1e-6 * a * std::f64::consts::TAU * f, "jump {jump}");
    // The largest step of the box velocity between two time steps of 1e-5 s stays of order
    // A ω² dt (no jump anywhere in the first 3 cycles).
    let dt = 1e-5;
    let omega = std::f64::consts::TAU * f;
    let worst = (0..(3.0 * period / dt) as usize)
        .map(|k| (d.velocity((k + 1) as f64 * dt) - d.velocity(k as f64 * dt)).abs())
        .fold(0.0, f64::max);
    assert!(
        worst <= 1.5 * a * omega * omega * dt,
        "largest step {worst}"
    );

    // A design with the default ramp: the drive starts at rest.
    let design = parse_design(&scene(), "scene", &Overrides::default()).unwrap();
    assert_eq!(design.run.ramp_cycles, 2.0);
    let plan = runner::plan_in::<Plane>(&design).unwrap();
    assert_eq!(plan.model.drive.velocity(0.0), 0.0);
    // Continuing a run at 1.2 × the amplitude: the box starts at the previous run's velocity.
    let cont = plan.continuing(1.2 * design.mechanism.amplitude);
    let v0 = cont.model.drive.velocity(0.0);
    let previous = 1.2 * plan.model.drive.velocity_amplitude();
    assert!(
        (v0 - previous).abs() < 1e-12 * previous,
        "{v0} vs {previous}"
    );
}

// ---------------------------------------------------------------------------------------------
// The tuner under noise

/// A noisy stand-in: `1 − 4 (x − 0.37)²` with Gaussian noise of σ = 0.01 (stated). Over 20
/// noise realisations the interval contains the true optimum every time, and every evaluation
/// after the scan was justified by a difference above the noise.
#[test]
fn tuner_under_noise_returns_an_interval_holding_the_optimum() {
    let sigma = 0.01;
    let mut hits = 0;
    for seed in 0..20 {
        let mut g = Normal(1000 + seed);
        let p = TuneProblem::one("fill_fraction", 0.1, 0.9).with_max_evaluations(12);
        let r = maximize(&p, |x: &[f64]| {
            Ok::<_, Never>((1.0 - 4.0 * (x[0] - 0.37).powi(2) + sigma * g.next(), sigma))
        })
        .unwrap();
        let (lo, hi) = r.interval[0];
        if lo <= 0.37 && 0.37 <= hi {
            hits += 1;
        }
        assert!(lo <= r.best.x[0] && r.best.x[0] <= hi);
        assert!(hi - lo < 0.4, "interval [{lo}, {hi}] too wide");
        for e in r.evaluations.iter().filter(|e| e.stage == Stage::Optimizer) {
            assert!(e.above_noise.is_some_and(|a| a > 1.0), "{e:?}");
        }
    }
    assert!(hits >= 19, "interval held the optimum in {hits} of 20");
}

/// Noise far above the objective's variation: the scan cannot tell its points apart, so the
/// tuner spends nothing beyond it and the interval is the whole range.
#[test]
fn tuner_spends_nothing_below_the_noise() {
    let mut g = Normal(5);
    let p = TuneProblem::one("fill_fraction", 0.1, 0.9).with_max_evaluations(20);
    let r = maximize(&p, |x: &[f64]| {
        Ok::<_, Never>((0.01 * x[0] + 0.1 * g.next() * 0.1, 0.5))
    })
    .unwrap();
    assert_eq!(r.evaluations.len(), 5, "{:?}", r.evaluations);
    assert_eq!(r.interval[0], (0.1, 0.9));
}

/// A failed evaluation (−∞) is logged and penalised, and the tuning goes on.
#[test]
fn tuner_goes_on_after_a_failed_evaluation() {
    let p = TuneProblem::one("fill_fraction", 0.1, 0.9);
    let r = maximize(&p, |x: &[f64]| {
        if x[0] > 0.8 {
            Ok::<_, Never>((f64::NEG_INFINITY, 0.0))
        } else {
            Ok((1.0 - (x[0] - 0.5).powi(2), 0.001))
        }
    })
    .unwrap();
    assert!(r.evaluations.iter().any(|e| e.failed));
    assert!(!r.best.failed && (r.best.x[0] - 0.5).abs() < 0.05);
    assert!(
        r.notes.iter().any(|n| n.contains("failed")),
        "{:?}",
        r.notes
    );
}

// ---------------------------------------------------------------------------------------------
// Bias: short against long ensembles on a small scene

/// The scene of the coverage check (`reports/uncertainty/scene.toml`): 40 paper grains of
/// 5 mm in a closed 10 × 8 cm box, 20 Hz, Aω = 1 m/s (a convective fluid).
fn scene() -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/uncertainty/scene.toml");
    std::fs::read_to_string(p).expect("reports/uncertainty/scene.toml")
}

fn ensemble(skip: usize, avg: usize, seed: u64, seeds: usize) -> (f64, f64) {
    let o = Overrides {
        cycles_skip: Some(skip),
        cycles_avg: Some(avg),
        seed: Some(seed),
        ..Overrides::default()
    };
    let d = parse_design(&scene(), "scene", &o).unwrap();
    let e = runner::run_ensemble(&d, seeds, |_| Box::new(())).unwrap();
    let b = e.combine(|o| (o.measurement.b, o.measurement.b_stderr));
    (b.mean.unwrap(), b.stderr.unwrap())
}

/// Short ensembles (3 seeds, 5 + 10 cycles) against a long one (4 other seeds, 10 + 50
/// cycles): each short mean lies within twice the combined stated error of the long, and at
/// least two of three within one. (The full check, 40 short ensembles against 8 seeds of
/// 20 + 200 cycles, is `reports/uncertainty/coverage.sh`; README "Seed ensembles".)
#[test]
fn short_ensembles_agree_with_a_long_one_within_their_errors() {
    let (long, long_err) = ensemble(10, 50, 100, 4);
    let mut within_one = 0;
    for k in 0..3 {
        let (short, err) = ensemble(5, 10, 1 + 3 * k, 3);
        let sigma = (err * err + long_err * long_err).sqrt();
        eprintln!(
            "short {short:.3} ± {err:.3}, long {long:.3} ± {long_err:.3}: {:.2} σ",
            (short - long) / sigma
        );
        assert!((short - long).abs() <= 2.0 * sigma);
        if (short - long).abs() <= sigma {
            within_one += 1;
        }
    }
    assert!(within_one >= 2, "{within_one} of 3 within 1 σ");
}
