//! The coupled objective of `damper design` (`[tune] objective = "peak_reduction"`, README
//! "damper design with the coupled objective"): the resonance peak of the mode with the damper
//! under the design's force, searched with the describing function and confirmed with coupled
//! runs.
//!
//! * Search: at each x the tuner asks for, each seed's describing function (six prescribed-motion
//!   runs at `f_n`, [`run::coupled::predict_peak`]) predicts the peak over the sweep's
//!   frequencies; the tuner maximises the peak reduction `peak without / peak with` (the bare
//!   peak does not depend on x, so this is the lowest peak). The seeds' predictions are combined
//!   as every ensemble ([`Estimate::combine`]: the seeds' spread against the prediction's own
//!   error from the describing points' errors).
//! * Confirmation: at the optimum, a coupled stepped-sine sweep per seed on fresh seeds
//!   ([`run::coupled::sweep_peak`]) gives the peak simulated; the untreated mode is simulated
//!   once (empty box, [`run::coupled::untreated_peak`]) against its analytic peak.
//! * The prediction and the confirmation agree when they differ by at most
//!   [`AGREEMENT_ERRORS`] combined errors; else the outcome says they disagree, by how much, and
//!   where the confirmation's sweep left the describing function's amplitudes or was not steady.

use serde::Serialize;

use crate::config::design::Design;
use crate::design::outcome::Estimate;
use crate::run::coupled::{self, Peak, UntreatedCheck};
use crate::run::{self, RunError};

/// Combined errors within which the predicted and the confirmed peak agree.
pub const AGREEMENT_ERRORS: f64 = 2.0;

/// A peak over the seeds of an ensemble, predicted or simulated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeakEstimate {
    /// The peak amplitude with the damper over the seeds [m].
    pub amplitude: Estimate,
    /// The peak reduction factor `peak without / peak with` over the seeds [-].
    pub reduction: Estimate,
    /// The bare mode's analytic peak under the same force [m].
    pub amplitude_without: f64,
    /// Each seed's peak, in seed order.
    pub per_seed: Vec<Peak>,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Whether every seed's sweep was steady (a prediction is).
    pub steady: bool,
    /// Whether every seed's peak is known between the swept frequencies (a prediction's is).
    pub resolved: bool,
    /// Whether every seed's peak state is confirmed by its recheck (a prediction's is).
    pub settled: bool,
    /// Wall time of the ensemble [s].
    pub wall_seconds: f64,
}

impl PeakEstimate {
    /// Combines one peak per seed (`None` if a value is not finite).
    pub fn of(seeds: Vec<u64>, per_seed: Vec<Peak>, wall_seconds: f64) -> Option<PeakEstimate> {
        let a: Vec<f64> = per_seed.iter().map(|p| p.amplitude).collect();
        let ae: Vec<Option<f64>> = per_seed.iter().map(|p| Some(p.amplitude_stderr)).collect();
        let (q, qe): (Vec<f64>, Vec<Option<f64>>) = per_seed
            .iter()
            .map(|p| {
                let (q, e) = p.reduction();
                (q, Some(e))
            })
            .unzip();
        Some(PeakEstimate {
            amplitude: Estimate::combine(&a, &ae)?,
            reduction: Estimate::combine(&q, &qe)?,
            amplitude_without: per_seed.first()?.amplitude_without,
            steady: per_seed.iter().all(|p| p.steady),
            resolved: per_seed.iter().all(|p| p.resolved),
            settled: per_seed.iter().all(|p| p.settled),
            per_seed,
            seeds,
            wall_seconds,
        })
    }
}

fn none_to_combine(design: &Design) -> RunError {
    RunError::Stopped {
        core: crate::core::CoreError::InvalidMode {
            reason: format!(
                "{}: a peak that is not finite in every seed cannot be combined",
                design.name
            ),
        },
    }
}

/// The describing function's predicted peak of `design` over `seeds` seeds (in parallel).
pub fn predicted(design: &Design, seeds: usize) -> Result<PeakEstimate, RunError> {
    let (s, peaks, wall) = run::par_seeds(design, seeds, |_, d| {
        coupled::predict_peak(d).map(|(p, _)| p)
    })?;
    PeakEstimate::of(s, peaks, wall).ok_or_else(|| none_to_combine(design))
}

/// The coupled sweep's peak of `design` over `seeds` seeds (in parallel).
pub fn confirmed(design: &Design, seeds: usize) -> Result<PeakEstimate, RunError> {
    let (s, peaks, wall) = run::par_seeds(design, seeds, |_, d| {
        coupled::sweep_peak(d).map(|(p, ..)| p)
    })?;
    PeakEstimate::of(s, peaks, wall).ok_or_else(|| none_to_combine(design))
}

/// What the coupled objective found at the recommended design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoupledOutcome {
    /// The force amplitude `F` [N].
    pub force: f64,
    /// The swept frequencies of prediction and confirmation [Hz].
    pub frequencies: Vec<f64>,
    /// The describing function's prediction at the point (the tuning's ensemble at the best x).
    pub predicted: PeakEstimate,
    /// The coupled sweeps at the point, on fresh seeds.
    pub confirmed: PeakEstimate,
    /// `(predicted − confirmed) / sqrt(err_p² + err_c²)` of the peak amplitude.
    pub difference_in_errors: Option<f64>,
    /// `confirmed / predicted − 1` of the peak amplitude [-].
    pub rel_difference: f64,
    /// Whether they agree within [`AGREEMENT_ERRORS`] combined errors.
    pub agree: bool,
    /// In words: agree, or where and how they disagree.
    pub verdict: String,
    /// The untreated mode simulated against its analytic peak.
    pub untreated: UntreatedCheck,
}

/// How a prediction and its confirmation compare.
#[derive(Debug, Clone, PartialEq)]
pub struct Judgement {
    /// `(predicted − confirmed) / sqrt(err_p² + err_c²)` of the peak amplitude.
    pub difference_in_errors: Option<f64>,
    /// `confirmed / predicted − 1` [-].
    pub rel_difference: f64,
    /// Within [`AGREEMENT_ERRORS`] combined errors.
    pub agree: bool,
    /// In words.
    pub verdict: String,
}

/// Compares the predicted with the confirmed peak; `top` is the describing function's largest
/// amplitude [m] (beyond it the prediction holds the end values).
pub fn judge(predicted: &PeakEstimate, confirmed: &PeakEstimate, top: f64) -> Judgement {
    let (p, c) = (&predicted.amplitude, &confirmed.amplitude);
    let difference_in_errors = match (p.err, c.err) {
        (Some(a), Some(b)) if a.hypot(b) > 0.0 => Some((p.mean - c.mean) / a.hypot(b)),
        _ => None,
    };
    let rel_difference = c.mean / p.mean - 1.0;
    let agree = difference_in_errors.is_some_and(|d| d.abs() <= AGREEMENT_ERRORS);
    let mm = |x: f64| format!("{:.3} mm", 1e3 * x);
    let err = |e: Option<f64>| e.map_or("–".to_string(), |e| format!("{:.3}", 1e3 * e));
    let freq = |e: &PeakEstimate| {
        let f: Vec<String> = e
            .per_seed
            .iter()
            .map(|p| format!("{:.2}", p.frequency))
            .collect();
        f.join(", ")
    };
    let mut verdict = format!(
        "predicted peak {} ± {} mm (at {} Hz), confirmed by coupled sweeps {} ± {} mm (at {} Hz): {:+.1} %, ",
        mm(p.mean),
        err(p.err),
        freq(predicted),
        mm(c.mean),
        err(c.err),
        freq(confirmed),
        100.0 * rel_difference
    );
    match difference_in_errors {
        Some(d) if agree => verdict.push_str(&format!(
            "{:.1} combined errors: they agree (within {AGREEMENT_ERRORS})",
            d.abs()
        )),
        Some(d) => verdict.push_str(&format!(
            "{:.1} combined errors: they DISAGREE (more than {AGREEMENT_ERRORS}); the describing \
             function keeps one amplitude per frequency and misses branch jumps and states the \
             prescribed-motion runs do not reach",
            d.abs()
        )),
        None => verdict.push_str("no errors to compare them with: not judged"),
    }
    if !confirmed.steady {
        verdict.push_str(
            "; some confirming sweep states are not steady (drift rule: 3 % and 2 errors)",
        );
    }
    if !confirmed.settled {
        verdict.push_str(
            "; a confirming sweep's peak is not settled (its state, continued for another \
             settling, changed beyond 2 errors and 1 %): raise response.settle_cycles",
        );
    }
    if !confirmed.resolved {
        verdict.push_str(
            "; a confirming sweep's peak is not resolved between its frequencies (at a band \
             edge, or the 1/X² parabola still more than 1 % above the largest amplitude \
             measured): raise response.frequencies or widen response.band",
        );
    }
    if c.mean > top {
        verdict.push_str(&format!(
            "; the confirmed peak lies above the describing function's largest amplitude ({}), \
             where it is held at its end value",
            mm(top)
        ));
    }
    Judgement {
        difference_in_errors,
        rel_difference,
        agree,
        verdict,
    }
}

/// Compares the prediction with the confirmation ([`judge`]) and checks the untreated mode.
pub fn outcome(
    design: &Design,
    predicted: PeakEstimate,
    confirmed: PeakEstimate,
) -> Result<CoupledOutcome, RunError> {
    let untreated = coupled::untreated_peak(design)?;
    let (bare, force) = coupled::bare_mode(design)?;
    let j = judge(
        &predicted,
        &confirmed,
        coupled::describing_top(design, &bare),
    );
    Ok(CoupledOutcome {
        force,
        frequencies: coupled::sweep_frequencies(design),
        predicted,
        confirmed,
        difference_in_errors: j.difference_in_errors,
        rel_difference: j.rel_difference,
        agree: j.agree,
        verdict: j.verdict,
        untreated,
    })
}
