//! The protocol's steady-state tests (README "Protocol: start, transient, steadiness"): where the
//! start-up transient ends (MSER on the per-cycle series), and whether the measured window is
//! steady — injected and dissipated power within 2 %, `Σ m v²` and the centre of mass drifting
//! by at most 3 % and 5 % between the window's halves, and never when the transient test fails.

use serde::{Deserialize, Serialize};

use crate::core::math::Vector;
use crate::core::measure::{
    drift_exceeds, halves_drift_stderr, noise_words, Measurement, DRIFT_SIGNIFICANCE,
};
use crate::core::observe::{CycleRecord, Observer};
use crate::core::record::StepRecord;
use crate::core::scene::Scene;
use crate::core::space::Space;
use crate::core::CoreError;
use crate::stats;

/// Relative drift of the centre of mass's height between the window's halves above which a
/// state is unsteady.
pub const STEADY_COM_TOLERANCE: f64 = 0.05;
/// Samples of the centre of mass per driving cycle.
pub const COM_SAMPLES_PER_CYCLE: u64 = 32;

/// Records the mean height of the grains' centre of mass over each driving cycle [m] (sampled
/// [`COM_SAMPLES_PER_CYCLE`] times a cycle: a pass over the grains, no cost worth measuring).
#[derive(Debug, Clone)]
pub struct CentreOfMass {
    steps_per_cycle: u64,
    every: u64,
    step: u64,
    sum: f64,
    samples: u64,
    /// One mean height per finished cycle [m].
    pub heights: Vec<f64>,
}

impl CentreOfMass {
    /// A recorder for cycles of `steps_per_cycle` steps, counted from the run's first step.
    pub fn new(steps_per_cycle: u64, capacity: usize) -> Self {
        CentreOfMass {
            steps_per_cycle,
            every: (steps_per_cycle / COM_SAMPLES_PER_CYCLE).max(1),
            step: 0,
            sum: 0.0,
            samples: 0,
            heights: Vec::with_capacity(capacity),
        }
    }
}

impl<S: Space> Observer<S> for CentreOfMass {
    fn observe(&mut self, scene: &Scene<S>, _: &StepRecord) -> Result<(), CoreError> {
        self.step += 1;
        if self.step.is_multiple_of(self.every) {
            let p = &scene.particles;
            let (mut my, mut m) = (0.0, 0.0);
            for i in 0..p.len() {
                my += p.mass[i] * p.pos[i].height();
                m += p.mass[i];
            }
            if m > 0.0 {
                self.sum += my / m;
                self.samples += 1;
            }
        }
        if self.step.is_multiple_of(self.steps_per_cycle) {
            self.heights.push(if self.samples > 0 {
                self.sum / self.samples as f64
            } else {
                0.0
            });
            self.sum = 0.0;
            self.samples = 0;
        }
        Ok(())
    }
}

/// The outcome of the transient test on a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransientTest {
    /// MSER found the end of the transient inside the series.
    Passed,
    /// MSER's minimum sat at the end of its search: the transient may not be over.
    Failed,
    /// Fewer measured cycles than MSER needs ([`stats::MSER_MIN_POINTS`]): not tested.
    TooShort,
}

impl TransientTest {
    /// The name in JSON and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            TransientTest::Passed => "passed",
            TransientTest::Failed => "failed",
            TransientTest::TooShort => "too_short",
        }
    }
}

/// Where MSER puts the end of the transient in the cycles after the minimum discard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransientCut {
    /// Cycles to discard beyond the minimum (`run.cycles_skip`).
    pub extra: usize,
    /// The test's outcome.
    pub test: TransientTest,
}

/// The per-cycle series the transient test looks at: dissipated power, `Σ m v²` and the centre
/// of mass's height (the slowest of them decides).
fn series(cycles: &[CycleRecord], heights: &[f64]) -> [Vec<f64>; 3] {
    [
        cycles.iter().map(|c| c.dissipated() / c.duration).collect(),
        cycles.iter().map(|c| c.int_mv2 / c.duration).collect(),
        heights.to_vec(),
    ]
}

/// MSER ([`stats::mser`]) on each series of the cycles from `skip` on; the largest truncation
/// wins, and the test fails if any series' minimum sits at the end of the search.
pub fn transient_cut(cycles: &[CycleRecord], heights: &[f64], skip: usize) -> TransientCut {
    let c = &cycles[skip.min(cycles.len())..];
    let h = &heights[skip.min(heights.len())..];
    let mut cut = TransientCut {
        extra: 0,
        test: TransientTest::Passed,
    };
    for s in series(c, h) {
        if s.len() < c.len() {
            continue; // no centre-of-mass record (it covers every cycle when present)
        }
        match stats::mser(&s) {
            Ok(m) => {
                cut.extra = cut.extra.max(m.truncation);
                if m.at_limit {
                    cut.test = TransientTest::Failed;
                }
            }
            Err(stats::StatsError::TooFewPoints { .. }) => {
                return TransientCut {
                    extra: 0,
                    test: TransientTest::TooShort,
                }
            }
            // A constant or degenerate series has no transient.
            Err(_) => {}
        }
    }
    cut
}

/// The protocol's verdict on a run's measured window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Steadiness {
    /// Cycles discarded in all (the minimum `run.cycles_skip` plus what MSER added).
    pub discarded_cycles: usize,
    /// Their duration [s].
    pub discarded_seconds: f64,
    /// Cycles MSER discarded beyond the minimum.
    pub transient_extra_cycles: usize,
    /// The transient test (`passed`, `failed`, `too_short`).
    pub transient_test: TransientTest,
    /// `|P_walls − P_contacts| / P_contacts` over the window.
    pub power_mismatch: f64,
    /// Relative change of `Σ m v²` between the window's halves.
    pub sum_mv2_drift: f64,
    /// Relative change of the centre of mass's height between the window's halves.
    pub com_drift: f64,
    /// The standard errors of `sum_mv2_drift` and `com_drift` from the scatter within each
    /// half (a drift counts only beyond [`DRIFT_SIGNIFICANCE`] of them).
    pub sum_mv2_drift_stderr: Option<f64>,
    /// See `sum_mv2_drift_stderr`.
    pub com_drift_stderr: Option<f64>,
    /// Whether the window is steady by every test.
    pub steady: bool,
    /// Why not, in words.
    pub reasons: Vec<String>,
}

/// Judges the window `cycles[skip..]`: the measurement's own tests (power balance, drift of
/// `Σ m v²`), the drift of the centre of mass and the transient test.
pub fn judge(
    m: &Measurement,
    cycles: &[CycleRecord],
    heights: &[f64],
    skip: usize,
    cut: TransientCut,
) -> Steadiness {
    let h = &heights[skip.min(heights.len())..];
    let (com_drift, com_drift_stderr) = halves_drift(h);
    let mut reasons = m.unsteady_reasons.clone();
    if drift_exceeds(com_drift, com_drift_stderr, STEADY_COM_TOLERANCE) {
        reasons.push(format!(
            "the centre of mass moves by {:+.1} %{} of its height between the halves of the window (limit {:.0} %, and {DRIFT_SIGNIFICANCE} errors)",
            100.0 * com_drift,
            noise_words(com_drift_stderr),
            100.0 * STEADY_COM_TOLERANCE
        ));
    }
    match cut.test {
        TransientTest::Passed => {}
        TransientTest::Failed => reasons.push(format!(
            "the start-up transient has not ended: MSER would discard half of the {} measured cycles; \
             raise run.cycles_skip or run.max_cycles",
            cycles.len().saturating_sub(skip)
        )),
        TransientTest::TooShort => reasons.push(format!(
            "{} measured cycles are too few to test for the start-up transient (MSER needs {}); raise run.cycles_avg",
            cycles.len().saturating_sub(skip),
            stats::MSER_MIN_POINTS
        )),
    }
    let discarded = &cycles[..skip.min(cycles.len())];
    Steadiness {
        discarded_cycles: discarded.len(),
        discarded_seconds: discarded.iter().map(|c| c.duration).sum(),
        transient_extra_cycles: cut.extra,
        transient_test: cut.test,
        power_mismatch: (m.power_walls - m.power_contacts).abs() / m.power_contacts,
        sum_mv2_drift: m.sum_mv2_drift,
        com_drift,
        sum_mv2_drift_stderr: m.sum_mv2_drift_stderr,
        com_drift_stderr,
        steady: reasons.is_empty(),
        reasons,
    }
}

/// `(mean of the second half − mean of the first) / mean` (0 for fewer than 2 values), and its
/// standard error from the scatter within the halves.
fn halves_drift(x: &[f64]) -> (f64, Option<f64>) {
    let n = x.len();
    if n < 2 {
        return (0.0, None);
    }
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let all = mean(x);
    if all == 0.0 {
        return (0.0, None);
    }
    let (first, second) = (&x[..n / 2], &x[n / 2..]);
    (
        (mean(second) - mean(first)) / all.abs(),
        halves_drift_stderr(first, second, all),
    )
}
