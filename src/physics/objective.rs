//! What a damper is judged by: the objectives a design can maximise, each with its name (as in
//! design files and reports), its unit, what it means, and how it follows from a run's response.
//! A new objective is one more variant here; the tuner, the job and the report use these.

use serde::{Deserialize, Serialize};

/// What the tuner maximises and the job reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Dissipated power averaged over a cycle [W].
    Power,
    /// The paper's effective damping parameter `b` [1/s].
    B,
    /// Equivalent viscous coefficient `c_eq = P / ⟨v_box²⟩` [N·s/m].
    CEq,
    /// Added damping ratio `ζ = c_eq / (2 M ω)` [-]; needs the modal mass `M`.
    Zeta,
    /// Peak reduction factor of the mode under the design's force (README "damper design with
    /// the coupled objective"): the bare mode's resonance peak over the peak with the damper [-].
    /// Not a property of one prescribed-motion run: the design job searches it with the
    /// describing function and confirms it with coupled runs (`run::coupled`).
    PeakReduction,
}

/// The response of a damper in one run, from which every objective follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// `b` [1/s].
    pub b: f64,
    /// Its standard error [1/s].
    pub b_stderr: Option<f64>,
    /// Power dissipated in the contacts [W].
    pub power: f64,
    /// Its standard error [W].
    pub power_stderr: Option<f64>,
    /// `⟨v_box²⟩` [m²/s²].
    pub mean_vbox2: f64,
    /// Angular frequency of the mode `ω` [rad/s].
    pub omega: f64,
    /// Modal mass `M` [kg], if known.
    pub modal_mass: Option<f64>,
}

impl Objective {
    /// The prescribed-motion objectives (one run gives each), in the order reports list them.
    pub const ALL: [Objective; 4] = [
        Objective::Power,
        Objective::B,
        Objective::CEq,
        Objective::Zeta,
    ];

    /// The name as written in a design file.
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Power => "power",
            Objective::B => "b",
            Objective::CEq => "c_eq",
            Objective::Zeta => "zeta",
            Objective::PeakReduction => "peak_reduction",
        }
    }

    /// Its symbol in reports (`ζ`, not the file's `zeta`).
    pub fn symbol(self) -> &'static str {
        match self {
            Objective::Power => "P",
            Objective::B => "b",
            Objective::CEq => "c_eq",
            Objective::Zeta => "ζ",
            Objective::PeakReduction => "peak reduction",
        }
    }

    /// Its unit (`-` for a plain number).
    pub fn unit(self) -> &'static str {
        match self {
            Objective::Power => "W",
            Objective::B => "1/s",
            Objective::CEq => "kg/s",
            Objective::Zeta | Objective::PeakReduction => "-",
        }
    }

    /// What it means, in a sentence for the report.
    pub fn description(self) -> &'static str {
        match self {
            Objective::Power => {
                "mean power dissipated in the grain contacts over the measured cycles [W]."
            }
            Objective::B => "the paper's damping parameter ⟨W_diss⟩/(2⟨Σ m v²⟩) [1/s].",
            Objective::CEq => {
                "the equivalent viscous coefficient P/⟨v_box²⟩ [kg/s]: a dashpot of this \
                 coefficient on the mode dissipates the same power."
            }
            Objective::Zeta => "the added damping ratio c_eq/(2 M ω) of a mode of modal mass M.",
            Objective::PeakReduction => {
                "the bare mode's resonance peak over the peak with the damper under the design's \
                 force ([response] force), predicted by the describing function (prescribed-motion \
                 runs at a few amplitudes) and confirmed by coupled runs."
            }
        }
    }

    /// Whether it needs the mode's modal mass.
    pub fn needs_modal_mass(self) -> bool {
        matches!(self, Objective::Zeta | Objective::PeakReduction)
    }

    /// Whether it is an objective of the mode with the damper (coupled), not of one
    /// prescribed-motion run.
    pub fn is_coupled(self) -> bool {
        matches!(self, Objective::PeakReduction)
    }

    /// The prescribed-motion objective the job reports beside it at every point: itself, or `ζ`
    /// for a coupled objective.
    pub fn prescribed(self) -> Objective {
        if self.is_coupled() {
            Objective::Zeta
        } else {
            self
        }
    }

    /// Its value and standard error in a run (`NaN` for ζ without a modal mass, and for a
    /// coupled objective, which no single run gives: the job never asks for it).
    pub fn evaluate(self, r: &Response) -> (f64, Option<f64>) {
        match self {
            Objective::Power => (r.power, r.power_stderr),
            Objective::B => (r.b, r.b_stderr),
            Objective::CEq => (
                r.power / r.mean_vbox2,
                r.power_stderr.map(|e| e / r.mean_vbox2),
            ),
            Objective::Zeta => match r.modal_mass {
                Some(mm) => {
                    let (c, e) = Objective::CEq.evaluate(r);
                    (
                        c / (2.0 * mm * r.omega),
                        e.map(|e| e / (2.0 * mm * r.omega)),
                    )
                }
                None => (f64::NAN, None),
            },
            Objective::PeakReduction => (f64::NAN, None),
        }
    }
}

impl std::fmt::Display for Objective {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}
