//! Measurements over whole driving cycles in steady state (README "Measurements"):
//! dissipated power two ways, its channels, `b` with a batch error, and a steady-state check.

use super::observe::CycleRecord;
use crate::stats;

/// Dissipated power split by channel [W].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Channels {
    /// Normal damping, grain–grain.
    pub normal_grain: f64,
    /// Shear, grain–grain.
    pub shear_grain: f64,
    /// Normal damping, grain–wall.
    pub normal_wall: f64,
    /// Shear, grain–wall.
    pub shear_wall: f64,
}

/// The figures of one run, averaged over the measured cycles. SI units.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Measurement {
    /// Cycles averaged.
    pub cycles: usize,
    /// Effective damping parameter `b = ⟨W_diss⟩ / (2 ⟨Σ m v²⟩)` (paper Eq. 4), lab frame [1/s].
    pub b: f64,
    /// Standard error of `b` from the cycle-to-cycle scatter, corrected for correlation
    /// between cycles from 4 cycles on; `None` from a single cycle [1/s].
    pub b_stderr: Option<f64>,
    /// `b` with velocities relative to the box [1/s].
    pub b_box_frame: f64,
    /// Dissipated power from the contacts' damping work [W].
    pub power_contacts: f64,
    /// Its standard error [W] (`None` from a single cycle).
    pub power_contacts_stderr: Option<f64>,
    /// The same split by channel [W].
    pub channels: Channels,
    /// Share of the contacts' dissipation in contacts compressed beyond 0.1 and 0.3 of the
    /// smaller radius ([`super::forces::DEEP_COMPRESSIONS`]) [-].
    pub deep_dissipation_share: [f64; 2],
    /// Power injected by the moving walls [W].
    pub power_walls: f64,
    /// Rate of change of the grains' mechanical energy over the window [W].
    pub energy_change_rate: f64,
    /// `|P_walls − dE/dt − P_contacts| / P_contacts`: the two ways of measuring disagree by this.
    pub energy_balance_rel_error: f64,
    /// Mean `Σ m v²` (lab frame) [J].
    pub sum_mv2: f64,
    /// Relative change of `Σ m v²` from the first to the second half of the window.
    pub sum_mv2_drift: f64,
    /// Its standard error from the cycle-to-cycle scatter within each half (`None` with a
    /// half of one cycle): what the drift of a steady but noisy bed is, by chance.
    pub sum_mv2_drift_stderr: Option<f64>,
    /// Mean `v_box²` over the window [m²/s²] (for `c_eq = P/⟨v_box²⟩`).
    pub mean_vbox2: f64,
    /// Largest compression seen, as a fraction of the smaller radius.
    pub max_overlap_ratio: f64,
    /// Whether the window looks steady by the power balance and the drift of `Σ m v²` (see
    /// `unsteady_reasons`); the run layer adds its transient test and the centre of mass.
    pub steady: bool,
    /// Why it does not, in words.
    pub unsteady_reasons: Vec<String>,
}

/// Relative mismatch of injected and dissipated power above which a state is called unsteady
/// (README "Protocol": 2 %).
pub const STEADY_POWER_TOLERANCE: f64 = 0.02;
/// Relative drift of `Σ m v²` between the window's halves above which a state is unsteady
/// (README "Protocol": 3 %).
pub const STEADY_DRIFT_TOLERANCE: f64 = 0.03;
/// A drift between the window's halves counts only beyond this many of its standard errors
/// (README "Protocol"): a smaller one is what the cycle-to-cycle noise of a steady bed gives by
/// chance (two standard errors: 5 % of steady windows with Gaussian noise).
pub const DRIFT_SIGNIFICANCE: f64 = 2.0;

/// Whether a drift between the window's halves says the state changes: larger than the
/// tolerance and than [`DRIFT_SIGNIFICANCE`] of its standard errors (without an error, the
/// tolerance alone decides).
pub fn drift_exceeds(drift: f64, stderr: Option<f64>, tolerance: f64) -> bool {
    drift.abs() > tolerance && stderr.is_none_or(|e| drift.abs() > DRIFT_SIGNIFICANCE * e)
}

/// The standard error of `(mean(second) − mean(first)) / scale` from the scatter inside each
/// half ([`error_of_mean`]: correlated from 4 values on), so that a trend across the halves
/// does not count as noise. `None` if a half has fewer than 2 values.
pub fn halves_drift_stderr(first: &[f64], second: &[f64], scale: f64) -> Option<f64> {
    let (a, b) = (error_of_mean(first)?, error_of_mean(second)?);
    (scale != 0.0).then(|| a.hypot(b) / scale.abs())
}

impl Measurement {
    /// Averages `cycles` (the measured ones only; discarded cycles must be left out).
    /// `None` without cycles or without dissipation.
    pub fn from_cycles(cycles: &[CycleRecord]) -> Option<Measurement> {
        let n = cycles.len();
        if n == 0 {
            return None;
        }
        let total_time: f64 = cycles.iter().map(|c| c.duration).sum();
        let diss: Vec<f64> = cycles.iter().map(|c| c.dissipated()).collect();
        let den: Vec<f64> = cycles.iter().map(|c| 2.0 * c.int_mv2).collect();
        let sum = |f: &dyn Fn(&CycleRecord) -> f64| cycles.iter().map(f).sum::<f64>();
        let power_contacts = sum(&|c| c.dissipated()) / total_time;
        // Written so that NaN is refused too.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(power_contacts > 0.0) {
            return None;
        }
        // b as a ratio of means; its error by the delta method on the residuals (stats module).
        let b = diss.iter().sum::<f64>() / den.iter().sum::<f64>();
        let residual: Vec<f64> = diss.iter().zip(&den).map(|(a, d)| a - b * d).collect();
        let mean_den = den.iter().sum::<f64>() / n as f64;
        let b_stderr = error_of_mean(&residual).map(|e| e / mean_den);
        let powers: Vec<f64> = cycles.iter().map(|c| c.dissipated() / c.duration).collect();
        let power_contacts_stderr = error_of_mean(&powers);
        let power_walls = sum(&|c| c.work_walls) / total_time;
        let energy_change_rate = (cycles[n - 1].energy_end - cycles[0].energy_start) / total_time;
        let energy_balance_rel_error =
            (power_walls - energy_change_rate - power_contacts).abs() / power_contacts;
        let mv2: Vec<f64> = cycles.iter().map(|c| c.int_mv2 / c.duration).collect();
        let sum_mv2 = sum(&|c| c.int_mv2) / total_time;
        let half = n / 2;
        let (first, second) = (&mv2[..half.max(1)], &mv2[half..]);
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        let sum_mv2_drift = if n >= 2 {
            (mean(second) - mean(first)) / sum_mv2
        } else {
            0.0
        };
        let sum_mv2_drift_stderr = halves_drift_stderr(first, second, sum_mv2);
        let mut reasons = Vec::new();
        let injected_vs_dissipated = (power_walls - power_contacts).abs() / power_contacts;
        if injected_vs_dissipated > STEADY_POWER_TOLERANCE {
            reasons.push(format!(
                "injected power differs from dissipated power by {:.1} % (limit {:.0} %: the grains' energy is still changing)",
                100.0 * injected_vs_dissipated,
                100.0 * STEADY_POWER_TOLERANCE
            ));
        }
        if drift_exceeds(sum_mv2_drift, sum_mv2_drift_stderr, STEADY_DRIFT_TOLERANCE) {
            reasons.push(format!(
                "Σ m v² drifts by {:+.1} %{} between the halves of the window (limit {:.0} %, and {DRIFT_SIGNIFICANCE} errors)",
                100.0 * sum_mv2_drift,
                noise_words(sum_mv2_drift_stderr),
                100.0 * STEADY_DRIFT_TOLERANCE
            ));
        }
        Some(Measurement {
            cycles: n,
            b,
            b_stderr,
            b_box_frame: sum(&|c| c.dissipated()) / (2.0 * sum(&|c| c.int_mv2_box)),
            power_contacts,
            power_contacts_stderr,
            channels: Channels {
                normal_grain: sum(&|c| c.normal_grain) / total_time,
                shear_grain: sum(&|c| c.shear_grain) / total_time,
                normal_wall: sum(&|c| c.normal_wall) / total_time,
                shear_wall: sum(&|c| c.shear_wall) / total_time,
            },
            deep_dissipation_share: [0, 1]
                .map(|k| sum(&|c| c.deep[k]) / total_time / power_contacts),
            power_walls,
            energy_change_rate,
            energy_balance_rel_error,
            sum_mv2,
            sum_mv2_drift,
            sum_mv2_drift_stderr,
            mean_vbox2: sum(&|c| c.int_vbox2) / total_time,
            max_overlap_ratio: cycles
                .iter()
                .map(|c| c.max_overlap_ratio)
                .fold(0.0, f64::max),
            steady: reasons.is_empty(),
            unsteady_reasons: reasons,
        })
    }
}

/// ` ± 1.2 %` (a drift's standard error in words), or nothing without one.
pub fn noise_words(stderr: Option<f64>) -> String {
    stderr.map_or(String::new(), |e| format!(" ± {:.1} %", 100.0 * e))
}

/// Standard error of the mean of per-cycle values: corrected for autocorrelation from 4 values
/// on (integrated autocorrelation time), plain iid error for 2–3 values, `None` for one.
pub fn error_of_mean(x: &[f64]) -> Option<f64> {
    match x.len() {
        0 | 1 => None,
        2..=3 => stats::std_error_iid(x).ok(),
        _ => stats::std_error_correlated(x).ok(),
    }
}
