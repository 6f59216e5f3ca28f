//! The figures of one run as every record of it shows them: `damper simulate --json`, a sweep's
//! results line and each run of the design job flatten this one struct (`#[serde(flatten)]`), so
//! the same quantity has the same key everywhere. SI units; `null` where a run failed or a value
//! is not finite.

use serde::{Deserialize, Serialize};

use super::point::RunOutput;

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
    /// Largest compression over the smaller radius.
    pub max_overlap_ratio: Option<f64>,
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
            max_overlap_ratio: fin(m.max_overlap_ratio),
            max_convective_speed: out.field.as_ref().and_then(|f| fin(f.max_speed())),
        }
    }
}
