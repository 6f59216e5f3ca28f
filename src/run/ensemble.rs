//! Seed ensembles (README "Seed ensembles"): one design point run from `N` independent initial
//! beds (seeds `s, s+1, …, s+N−1` from the design's `run.seed`), in parallel on the cores. The
//! value of each output is the ensemble mean; its error combines the between-seed spread
//! (t-scaled for few seeds) and the runs' own errors ([`stats::ensemble_mean`]).

use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::design::Design;
use crate::physics::objective::{Objective, Response};
use crate::stats::{self, EnsembleMean};

use super::error::RunError;
use super::point::{Progress, RunOutput};
use super::record::Figures;

/// An output of an ensemble: mean, stated error and its two parts.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SeedMean {
    /// Mean over the seeds.
    pub mean: Option<f64>,
    /// Stated error: the larger of `stderr_seeds` and `stderr_within`.
    pub stderr: Option<f64>,
    /// From the runs' own errors, `sqrt(Σσ²)/N`.
    pub stderr_within: Option<f64>,
    /// From the spread between seeds, `t(N−1) s/√N` (`None` for one seed).
    pub stderr_seeds: Option<f64>,
    /// `(s/√N) / stderr_within`: ≈ 1 when the runs' errors explain the spread.
    pub seeds_ratio: Option<f64>,
}

impl SeedMean {
    /// Combines one value and error per seed; `None` errors (one averaged cycle) leave the
    /// within-run part out.
    pub fn of(values: &[f64], errors: &[Option<f64>]) -> SeedMean {
        let errs: Option<Vec<f64>> = errors.iter().copied().collect();
        match stats::ensemble_mean(values, errs.as_deref()) {
            Ok(e) => SeedMean::from(e),
            Err(_) => SeedMean::default(),
        }
    }

    /// Which part sets the stated error: `"seeds"` or `"run"`.
    pub fn dominated_by(&self) -> Option<&'static str> {
        crate::stats::dominated_by(self.stderr_seeds, self.stderr_within)
    }
}

impl From<EnsembleMean> for SeedMean {
    fn from(e: EnsembleMean) -> Self {
        let fin = |x: Option<f64>| x.filter(|v| v.is_finite());
        SeedMean {
            mean: Some(e.mean).filter(|v| v.is_finite()),
            stderr: fin(e.stderr),
            stderr_within: fin(e.stderr_within),
            stderr_seeds: fin(e.stderr_seeds),
            seeds_ratio: fin(e.ratio),
        }
    }
}

/// The ensemble's error parts with the keys every record shows (flattened beside the
/// [`Figures`], whose `b`, `b_stderr`, `power_contacts`, … are then the ensemble's). Empty
/// parts are left out of a serialised record (lines of one seed keep their old keys).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SeedErrors {
    /// Seeds in the ensemble.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub seeds: usize,
    /// The seeds, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seed_list: Vec<u64>,
    /// `b` from each seed [1/s].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub b_per_seed: Vec<Option<f64>>,
    /// Error of `b` from the runs' own errors [1/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_stderr_within: Option<f64>,
    /// Error of `b` from the spread between seeds, t-scaled [1/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_stderr_seeds: Option<f64>,
    /// Spread of `b` between seeds over the within-run error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_seeds_ratio: Option<f64>,
    /// What sets the error of `b`: `seeds` or `run`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_error_from: Option<String>,
    /// Error of the contacts' power from the runs' own errors [W].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_contacts_stderr_within: Option<f64>,
    /// Error of the contacts' power from the spread between seeds [W].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_contacts_stderr_seeds: Option<f64>,
    /// `c_eq = P/⟨v_box²⟩` [kg/s], ensemble mean.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_eq: Option<f64>,
    /// Its stated error [kg/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_eq_stderr: Option<f64>,
    /// Its within-run part [kg/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_eq_stderr_within: Option<f64>,
    /// Its between-seed part [kg/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_eq_stderr_seeds: Option<f64>,
    /// `ζ = c_eq/(2Mω)`, with a modal mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta: Option<f64>,
    /// Its stated error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta_stderr: Option<f64>,
    /// Its within-run part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta_stderr_within: Option<f64>,
    /// Its between-seed part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta_stderr_seeds: Option<f64>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// What an ensemble produced.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// The seeds, in order.
    pub seeds: Vec<u64>,
    /// One run per seed, in the seeds' order.
    pub runs: Vec<RunOutput>,
    /// Wall time of the whole ensemble (the runs overlap) [s].
    pub wall_seconds: f64,
}

/// The response of one run, for the objectives.
pub fn response(design: &Design, out: &RunOutput) -> Response {
    let m = &out.measurement;
    Response {
        b: m.b,
        b_stderr: m.b_stderr,
        power: m.power_contacts,
        power_stderr: m.power_contacts_stderr,
        mean_vbox2: m.mean_vbox2,
        omega: design.mechanism.omega(),
        modal_mass: design.mechanism.modal_mass,
    }
}

/// Seeds `s, s+1, …` of an ensemble of `n` from the design's seed.
pub fn seeds_of(design: &Design, n: usize) -> Vec<u64> {
    (0..n as u64).map(|k| design.run.seed + k).collect()
}

/// The design with another seed.
pub fn with_seed(design: &Design, seed: u64) -> Design {
    let mut d = design.clone();
    d.run.seed = seed;
    d
}

/// Runs `each` on `design` from `n ≥ 1` seeds in parallel (rayon's pool: all cores unless the
/// caller installed a smaller one): the seeds, one result per seed in their order, and the wall
/// time [s]. `each(k, design)` gets the seed's index and the design with that seed. The first
/// failing seed (in seed order) fails the ensemble. Every ensemble of the crate runs through here.
pub fn par_seeds<T, F>(
    design: &Design,
    n: usize,
    each: F,
) -> Result<(Vec<u64>, Vec<T>, f64), RunError>
where
    T: Send,
    F: Fn(usize, &Design) -> Result<T, RunError> + Sync,
{
    let seeds = seeds_of(design, n.max(1));
    let started = Instant::now();
    let results: Vec<Result<T, RunError>> = seeds
        .par_iter()
        .enumerate()
        .map(|(k, &seed)| each(k, &with_seed(design, seed)))
        .collect();
    let out = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok((seeds, out, started.elapsed().as_secs_f64()))
}

/// Runs `design` from `n ≥ 1` seeds in parallel ([`par_seeds`]). `progress(k)` gives the
/// progress sink of the `k`-th seed.
pub fn run_ensemble<'p, F>(design: &Design, n: usize, progress: F) -> Result<Ensemble, RunError>
where
    F: Fn(usize) -> Box<dyn Progress + Send + 'p> + Sync,
{
    let (seeds, runs, wall_seconds) = par_seeds(design, n, |k, d| {
        let plan = super::plan(d)?;
        let mut p = progress(k);
        plan.run(None, p.as_mut())
    })?;
    Ok(Ensemble {
        seeds,
        runs,
        wall_seconds,
    })
}

impl Ensemble {
    /// The ensemble's figures: means with stated errors where a mean makes sense (`b`, powers,
    /// balance and overlap as the worst seed's, steady only if every seed is), each seed's
    /// reasons labelled with its seed.
    pub fn figures(&self) -> Figures {
        let each: Vec<Figures> = self.runs.iter().map(Figures::of).collect();
        let b = self.combine(|o| (o.measurement.b, o.measurement.b_stderr));
        let p = self.combine(|o| {
            (
                o.measurement.power_contacts,
                o.measurement.power_contacts_stderr,
            )
        });
        let mean = |f: &dyn Fn(&Figures) -> Option<f64>| -> Option<f64> {
            let v: Option<Vec<f64>> = each.iter().map(f).collect();
            v.map(|v| v.iter().sum::<f64>() / v.len() as f64)
        };
        let worst = |f: &dyn Fn(&Figures) -> Option<f64>| -> Option<f64> {
            each.iter()
                .filter_map(f)
                .map(f64::abs)
                .fold(None, |a: Option<f64>, x| Some(a.map_or(x, |a| a.max(x))))
        };
        let mut reasons = Vec::new();
        for (s, f) in self.seeds.iter().zip(&each) {
            for r in &f.unsteady_reasons {
                reasons.push(format!("seed {s}: {r}"));
            }
        }
        Figures {
            b: b.mean,
            b_stderr: b.stderr,
            b_box_frame: mean(&|f| f.b_box_frame),
            power_contacts: p.mean,
            power_contacts_stderr: p.stderr,
            power_walls: mean(&|f| f.power_walls),
            energy_balance_rel_error: worst(&|f| f.energy_balance_rel_error),
            steady: Some(each.iter().all(|f| f.steady == Some(true))),
            unsteady_reasons: reasons,
            discarded_cycles: each.iter().filter_map(|f| f.discarded_cycles).max(),
            discarded_seconds: worst(&|f| f.discarded_seconds),
            transient_test: Some(
                if each
                    .iter()
                    .all(|f| f.transient_test.as_deref() == Some("passed"))
                {
                    "passed"
                } else if each
                    .iter()
                    .any(|f| f.transient_test.as_deref() == Some("failed"))
                {
                    "failed"
                } else {
                    "too_short"
                }
                .to_string(),
            ),
            power_mismatch: worst(&|f| f.power_mismatch),
            sum_mv2_drift: worst(&|f| f.sum_mv2_drift),
            com_drift: worst(&|f| f.com_drift),
            sum_mv2_drift_stderr: worst(&|f| f.sum_mv2_drift_stderr),
            com_drift_stderr: worst(&|f| f.com_drift_stderr),
            max_overlap_ratio: worst(&|f| f.max_overlap_ratio),
            dissipation_share_beyond_0_1r: worst(&|f| f.dissipation_share_beyond_0_1r),
            dissipation_share_beyond_0_3r: worst(&|f| f.dissipation_share_beyond_0_3r),
            max_convective_speed: mean(&|f| f.max_convective_speed),
        }
    }

    /// The error parts of every output, for `design` (its modal mass and ω give `c_eq`, `ζ`).
    pub fn seed_errors(&self, design: &Design) -> SeedErrors {
        let b = self.combine(|o| (o.measurement.b, o.measurement.b_stderr));
        let p = self.combine(|o| {
            (
                o.measurement.power_contacts,
                o.measurement.power_contacts_stderr,
            )
        });
        let c = self.combine(|o| Objective::CEq.evaluate(&response(design, o)));
        let z = design
            .mechanism
            .modal_mass
            .map(|_| self.combine(|o| Objective::Zeta.evaluate(&response(design, o))))
            .unwrap_or_default();
        SeedErrors {
            seeds: self.runs.len(),
            seed_list: self.seeds.clone(),
            b_per_seed: self
                .runs
                .iter()
                .map(|o| Some(o.measurement.b).filter(|v| v.is_finite()))
                .collect(),
            b_stderr_within: b.stderr_within,
            b_stderr_seeds: b.stderr_seeds,
            b_seeds_ratio: b.seeds_ratio,
            b_error_from: b.dominated_by().map(str::to_string),
            power_contacts_stderr_within: p.stderr_within,
            power_contacts_stderr_seeds: p.stderr_seeds,
            c_eq: c.mean,
            c_eq_stderr: c.stderr,
            c_eq_stderr_within: c.stderr_within,
            c_eq_stderr_seeds: c.stderr_seeds,
            zeta: z.mean,
            zeta_stderr: z.stderr,
            zeta_stderr_within: z.stderr_within,
            zeta_stderr_seeds: z.stderr_seeds,
        }
    }

    /// One output over the seeds.
    pub fn combine(&self, f: impl Fn(&RunOutput) -> (f64, Option<f64>)) -> SeedMean {
        let (v, e): (Vec<f64>, Vec<Option<f64>>) = self.runs.iter().map(f).unzip();
        SeedMean::of(&v, &e)
    }

    /// Steps of all runs.
    pub fn steps(&self) -> u64 {
        self.runs.iter().map(|o| o.steps).sum()
    }

    /// Wall time of the runs added up (core-seconds) [s].
    pub fn run_seconds(&self) -> f64 {
        self.runs.iter().map(|o| o.wall_seconds).sum()
    }
}
