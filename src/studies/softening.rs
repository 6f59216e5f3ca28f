//! The softening study: the same design at several softening factors (same seed, same
//! settings), to show what the saving in steps costs in `b` (see [`crate::config::softening`]).

use serde::Serialize;

use crate::config::softening::with_softening;
use crate::config::Design;
use crate::run::{self, Progress};

/// One factor of the softening check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SofteningPoint {
    /// The factor.
    pub factor: f64,
    /// Effective grain `Y*` [Pa].
    pub y_star: f64,
    /// The time step [s] (also for a refused run).
    pub dt: Option<f64>,
    /// Steps of the run (planned, for a refused run).
    pub steps: Option<u64>,
    /// `b` [1/s].
    pub b: Option<f64>,
    /// Its error [1/s].
    pub b_stderr: Option<f64>,
    /// `(b − b_ref) / b_ref`, the reference being the smallest factor that ran.
    pub rel_change: Option<f64>,
    /// Combined statistical error of that change, relative to `b_ref`.
    pub rel_noise: Option<f64>,
    /// Largest compression over the radius.
    pub max_overlap_ratio: Option<f64>,
    /// Energy-balance error.
    pub energy_balance_rel_error: Option<f64>,
    /// Wall time [s].
    pub wall_seconds: f64,
    /// Why it did not run, if it did not.
    pub error: Option<String>,
}

/// The factors in the order a study runs them: ascending, each once.
pub fn distinct_factors(factors: &[f64]) -> Vec<f64> {
    let mut factors = factors.to_vec();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    factors
}

/// Runs the design at each softening factor (same seed, same settings) and reports `b ± error`,
/// `dt`, steps and run time per factor; the smallest factor that ran is the reference.
pub fn check(
    design: &Design,
    factors: &[f64],
    on_run: &mut dyn FnMut(&str) -> Box<dyn Progress>,
) -> Vec<SofteningPoint> {
    let designs: Vec<Design> = distinct_factors(factors)
        .into_iter()
        .map(|k| with_softening(design, k))
        .collect();
    compare(&designs, on_run)
}

/// Runs each design (the same design at ascending softening factors, e.g. loaded with
/// `--softening` overrides) and compares their `b`; the first that ran is the reference.
pub fn compare(
    designs: &[Design],
    on_run: &mut dyn FnMut(&str) -> Box<dyn Progress>,
) -> Vec<SofteningPoint> {
    let mut out: Vec<SofteningPoint> = designs
        .iter()
        .map(|d| {
            let k = d.damper.softening;
            let started = std::time::Instant::now();
            let mut p = SofteningPoint {
                factor: k,
                y_star: d.damper.grain_law.y_star,
                dt: None,
                steps: None,
                b: None,
                b_stderr: None,
                rel_change: None,
                rel_noise: None,
                max_overlap_ratio: None,
                energy_balance_rel_error: None,
                wall_seconds: 0.0,
                error: None,
            };
            match run::plan(d) {
                Err(e) => p.error = Some(e.to_string()),
                Ok(plan) => {
                    p.dt = Some(plan.timestep().dt);
                    p.steps = Some(plan.total_steps());
                    let mut bar = on_run(&format!("softening {k}"));
                    match plan.run(None, &mut *bar) {
                        Err(e) => p.error = Some(e.to_string()),
                        Ok(o) => {
                            let m = &o.measurement;
                            p.b = Some(m.b);
                            p.b_stderr = m.b_stderr;
                            p.steps = Some(o.steps);
                            p.max_overlap_ratio = Some(m.max_overlap_ratio);
                            p.energy_balance_rel_error = Some(m.energy_balance_rel_error);
                        }
                    }
                }
            }
            p.wall_seconds = started.elapsed().as_secs_f64();
            p
        })
        .collect();
    if let Some(r) = out.iter().find(|p| p.b.is_some()).cloned() {
        let (b_ref, s_ref) = (r.b.unwrap_or(f64::NAN), r.b_stderr.unwrap_or(f64::NAN));
        for p in &mut out {
            if let Some(b) = p.b {
                p.rel_change = Some((b - b_ref) / b_ref.abs());
                let s = p.b_stderr.unwrap_or(f64::NAN);
                p.rel_noise = Some(if p.factor == r.factor {
                    0.0
                } else {
                    (s * s + s_ref * s_ref).sqrt() / b_ref.abs()
                });
            }
        }
    }
    out
}
