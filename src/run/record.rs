//! The figures of one run as every record of it shows them: `damper simulate --json`, a sweep's
//! results line and each run of the design job flatten this one struct (`#[serde(flatten)]`), so
//! the same quantity has the same key everywhere. SI units; `null` where a run failed or a value
//! is not finite.

use serde::{Deserialize, Serialize};

use super::point::{RunOutput, BALANCE_WARNING, OVERLAP_WARNING};
use crate::format::sig;

/// What a run measured (over its averaged cycles).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Figures {
    /// Effective damping parameter `b` [1/s] (lab frame).
    pub b: Option<f64>,
    /// Standard error of `b` [1/s] (`null` from one averaged cycle).
    pub b_stderr: Option<f64>,
    /// `b` with velocities relative to the box [1/s].
    pub b_box_frame: Option<f64>,
    /// Dissipated power from the contacts [W].
    pub power_contacts: Option<f64>,
    /// Its standard error [W].
    pub power_contacts_stderr: Option<f64>,
    /// Power injected by the walls [W].
    pub power_walls: Option<f64>,
    /// `|P_walls − dE/dt − P_contacts| / P_contacts`.
    pub energy_balance_rel_error: Option<f64>,
    /// Whether the measured window looked steady.
    pub steady: Option<bool>,
    /// Why not, in words.
    #[serde(default)]
    pub unsteady_reasons: Vec<String>,
    /// Cycles discarded: the minimum `run.cycles_skip` and the rest of the start-up transient
    /// (MSER, README "Protocol").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discarded_cycles: Option<usize>,
    /// Their duration [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub discarded_seconds: Option<f64>,
    /// The transient test: `passed`, `failed` (MSER's minimum at the end of its search) or
    /// `too_short` (fewer measured cycles than it needs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transient_test: Option<String>,
    /// `|P_walls − P_contacts| / P_contacts` over the window (steady: ≤ 2 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_mismatch: Option<f64>,
    /// Relative change of `Σ m v²` between the window's halves (steady: ≤ 3 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sum_mv2_drift: Option<f64>,
    /// Relative change of the centre of mass's height between the halves (steady: ≤ 5 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com_drift: Option<f64>,
    /// The standard error of `sum_mv2_drift` from the scatter within the halves (a drift
    /// counts only beyond 2 of them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sum_mv2_drift_stderr: Option<f64>,
    /// The same for `com_drift`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com_drift_stderr: Option<f64>,
    /// Largest compression over the smaller radius.
    pub max_overlap_ratio: Option<f64>,
    /// Share of the dissipation in contacts compressed beyond 0.1 of the smaller radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dissipation_share_beyond_0_1r: Option<f64>,
    /// Share of the dissipation in contacts compressed beyond 0.3 of the smaller radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dissipation_share_beyond_0_3r: Option<f64>,
    /// Largest cell speed `V` of the cycle-averaged velocity field [m/s], if sampled.
    pub max_convective_speed: Option<f64>,
}

fn fin(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Figures {
    /// The figures of a finished run.
    pub fn of(out: &RunOutput) -> Self {
        let m = &out.measurement;
        Figures {
            b: fin(m.b),
            b_stderr: m.b_stderr.and_then(fin),
            b_box_frame: fin(m.b_box_frame),
            power_contacts: fin(m.power_contacts),
            power_contacts_stderr: m.power_contacts_stderr.and_then(fin),
            power_walls: fin(m.power_walls),
            energy_balance_rel_error: fin(m.energy_balance_rel_error),
            steady: Some(m.steady),
            unsteady_reasons: m.unsteady_reasons.clone(),
            discarded_cycles: Some(out.steadiness.discarded_cycles),
            discarded_seconds: fin(out.steadiness.discarded_seconds),
            transient_test: Some(out.steadiness.transient_test.as_str().to_string()),
            power_mismatch: fin(out.steadiness.power_mismatch),
            sum_mv2_drift: fin(out.steadiness.sum_mv2_drift),
            com_drift: fin(out.steadiness.com_drift),
            sum_mv2_drift_stderr: out.steadiness.sum_mv2_drift_stderr.and_then(fin),
            com_drift_stderr: out.steadiness.com_drift_stderr.and_then(fin),
            max_overlap_ratio: fin(m.max_overlap_ratio),
            dissipation_share_beyond_0_1r: fin(m.deep_dissipation_share[0]),
            dissipation_share_beyond_0_3r: fin(m.deep_dissipation_share[1]),
            max_convective_speed: out.field.as_ref().and_then(|f| fin(f.max_speed())),
        }
    }
}

/// How a run was driven, for the advice of its warnings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunShape {
    /// Driving frequency [Hz].
    pub frequency: f64,
    /// Cycles discarded.
    pub cycles_skip: usize,
    /// Cycles averaged.
    pub cycles_avg: usize,
}

/// Physical time the paper's protocol discards before measuring [s]: 30 cycles at 20 Hz.
pub const PAPER_SETTLING_TIME: f64 = 1.5;

impl Figures {
    /// Warnings these figures deserve, each with what to change: not steady, overlaps outside
    /// the Hertz range, a poor energy balance. Every console and report that shows the numbers
    /// shows these (simulate, sweep, design).
    pub fn warnings(&self, shape: &RunShape) -> Vec<String> {
        let mut w = Vec::new();
        if !self.unsteady_reasons.is_empty() {
            let skipped = shape.cycles_skip as f64 / shape.frequency;
            let advice = if skipped < PAPER_SETTLING_TIME {
                format!(
                    "the {} discarded cycles at {} Hz last only {} s, the paper's protocol \
                     discards {PAPER_SETTLING_TIME} s (30 cycles at 20 Hz): give about \
                     --cycles-skip {} (run.cycles_skip)",
                    shape.cycles_skip,
                    sig(shape.frequency, 4),
                    sig(skipped, 2),
                    (PAPER_SETTLING_TIME * shape.frequency).ceil()
                )
            } else {
                format!(
                    "discard more cycles (--cycles-skip, now {}) or average more (--cycles-avg, \
                     now {}, or a --tolerance)",
                    shape.cycles_skip, shape.cycles_avg
                )
            };
            w.push(format!(
                "not steady: {}; {advice}",
                self.unsteady_reasons.join("; ")
            ));
        }
        if let Some(o) = self.max_overlap_ratio.filter(|o| *o > OVERLAP_WARNING) {
            w.push(format!(
                "grains were compressed by up to {:.0} % of their radius: the Hertz contact model \
                 is meant for small overlaps (< {:.0} %), so the numbers at this drive are outside \
                 its range; lower the drive (Aω), use stiffer grains or a smaller \
                 damper.softening",
                100.0 * o,
                100.0 * OVERLAP_WARNING
            ));
        }
        if let Some(e) = self
            .energy_balance_rel_error
            .filter(|e| *e > BALANCE_WARNING)
        {
            w.push(format!(
                "the two measurements of the dissipated power disagree by {:.2} %: raise \
                 run.steps_per_contact (or --fidelity final)",
                100.0 * e
            ));
        }
        w
    }
}
