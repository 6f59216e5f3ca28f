//! The damping regime of an operating point and the damping parameter `b` the scaling laws
//! predict there — instantly, without a simulation.
//!
//! # The regime map
//! Salueña, Pöschel & Esipov (Phys. Rev. E 59, 4422, 1999; "the paper") find three regimes
//! ("phases") of a horizontally shaken box of grains in the plane of amplitude `A` and angular
//! frequency `ω`, told apart by how the effective damping parameter `b` behaves:
//!
//! * **Glassy solid**, `Γ = A ω²/g ≲ 1`: the shaking cannot lift grains against gravity; the
//!   bed is trapped in whatever arrangement it started from, and `b` depends on that history
//!   (the paper's fast-cooling data scatter strongly, slow-cooling data stay smooth; Fig. 3b).
//!   Boundary: the *glass line* `Γ = 1`.
//! * **Non-glassy solid**, `Γ ≳ 1` but `A ω` below the *onset of convection* `(A ω)_cr`: no
//!   organised flow. The paper measures `(A ω)_cr ≈ 60 cm/s` for grains of about 1 cm (Fig. 2)
//!   and argues that it scales as `sqrt(R g)`; we write `(A ω)_cr = k_cr sqrt(R g)` with `k_cr`
//!   from the calibration file (paper: 1.9).
//! * **Convective fluid**, `(A ω)_cr ≲ A ω ≲ (A ω)_G`: convection rolls, and the law
//!   `b = C_l g / (A ω)` (paper Eq. 7; `C_l = 0.45`).
//! * **Gas**, `A ω ≳ (A ω)_G`: grains fly across the box, gravity no longer matters, and
//!   `b = C_g A ω / L` (paper Eq. 6; `C_g = 0.1`). The *fluid–gas boundary* is where the two
//!   laws meet, which is also the minimum of their sum:
//!   `(A ω)_G = sqrt(C_l/C_g) sqrt(L g)` (paper: 2.1 `sqrt(L g)`; its order-of-magnitude estimate
//!   `L/(A ω) = A ω/g`, Eq. 5, gives `sqrt(L g)`).
//! * The **triple point** lies roughly at `(A, ω) = (L, sqrt(g/L))` (paper, Fig. 4). For
//!   amplitudes above it, `A > L`, the bed *sublimates*: at `Γ ≈ 1` it goes straight from the
//!   solid to the gas, without a convective fluid in between.
//!
//! Without gravity (`g = 0`) none of these boundaries exists: a damper in space is a gas
//! whenever it is shaken ([`Regime::NoGravity`]); the gas law, which does not contain `g`, is the
//! only estimate of `b`.
//!
//! In the solid (glassy or not) no scaling law exists; the prediction is refused with the reason
//! rather than extrapolated. The boundaries are blurred in reality (the paper sharpens them in
//! its schematic Fig. 4b): each margin says whether the point lies within the boundary's
//! uncertainty.
//!
//! The constants live in `designs/calibration.toml`, compiled in, each with its uncertainty and
//! its source.

use std::sync::OnceLock;

use serde::Deserialize;

use crate::format::sig;

use crate::physics::block;
use crate::physics::domain::{Bed, Domain};
use crate::physics::operating::OperatingPoint;
use crate::physics::pocket::{PocketGroups, PocketLaw};

/// The calibration file as shipped, compiled in: the constants `regime` uses by default.
pub const CALIBRATION_TOML: &str = include_str!("../../designs/calibration.toml");
/// The pocket surrogate as shipped (`designs/calibration-pocket.toml`, a `[pocket]` table written
/// by `damper pockets`), compiled in: used by every calibration that has no `[pocket]` of its own.
pub const POCKET_TOML: &str = include_str!("../../designs/calibration-pocket.toml");
/// The paper's own constants, compiled in for comparison and tests.
pub const PAPER_CALIBRATION_TOML: &str = include_str!("../../designs/calibration-paper.toml");

/// A constant of the regime map with its uncertainty and source.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Constant {
    /// The value [-].
    pub value: f64,
    /// Relative uncertainty (one standard deviation, a fraction: 0.3 is ±30 %).
    pub rel_uncertainty: f64,
    /// Where the value comes from.
    pub source: String,
}

/// The constants of the regime map and of the scaling laws.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Where the constants as a whole come from.
    pub source: String,
    /// Fluid law `b = C_l g/(A ω)`.
    pub c_l: Constant,
    /// Gas law `b = C_g A ω/L`.
    pub c_g: Constant,
    /// Onset of convection `(A ω)_cr = k_cr sqrt(R g)`.
    pub k_cr: Constant,
    /// Glass line `Γ = Γ_glass`.
    pub glass_gamma: Constant,
    /// Amplitude of the triple point in box lengths, `A_t / L`.
    pub triple_amplitude: Constant,
    /// Where the constants hold; a calibration without one is trusted everywhere (and says so).
    #[serde(default)]
    pub domain: Option<Domain>,
    /// The pocket surrogate for closed 2D pockets ([`crate::physics::pocket`]), if calibrated.
    #[serde(default)]
    pub pocket: Option<PocketLaw>,
}

/// Why a calibration file was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    /// TOML syntax, unknown or missing keys.
    #[error("calibration file: {0}")]
    Toml(String),
    /// A value out of range.
    #[error("calibration file: {name}: {reason}")]
    Invalid {
        /// The constant.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
}

impl Calibration {
    /// Parses and checks a calibration file (every value positive and finite, every uncertainty
    /// zero or positive and finite).
    pub fn parse(text: &str) -> Result<Self, CalibrationError> {
        let cal: Calibration =
            toml::from_str(text).map_err(|e| CalibrationError::Toml(e.to_string()))?;
        for (name, c) in cal.constants() {
            if !(c.value.is_finite() && c.value > 0.0) {
                return Err(CalibrationError::Invalid {
                    name,
                    reason: format!("value = {} must be positive and finite", c.value),
                });
            }
            if !(c.rel_uncertainty.is_finite() && c.rel_uncertainty >= 0.0) {
                return Err(CalibrationError::Invalid {
                    name,
                    reason: format!(
                        "rel_uncertainty = {} must be zero or positive and finite",
                        c.rel_uncertainty
                    ),
                });
            }
        }
        if let Some(d) = &cal.domain {
            d.check().map_err(|reason| CalibrationError::Invalid {
                name: "domain",
                reason,
            })?;
        }
        if let Some(p) = &cal.pocket {
            p.check().map_err(|reason| CalibrationError::Invalid {
                name: "pocket",
                reason,
            })?;
        }
        Ok(cal)
    }

    /// The paper's constants (`designs/calibration-paper.toml`).
    pub fn paper() -> &'static Calibration {
        static CAL: OnceLock<Calibration> = OnceLock::new();
        CAL.get_or_init(|| {
            Calibration::parse(PAPER_CALIBRATION_TOML)
                .expect("designs/calibration-paper.toml is valid")
        })
    }

    /// The shipped calibration (`designs/calibration.toml` with the shipped pocket surrogate,
    /// compiled in).
    pub fn embedded() -> &'static Calibration {
        static CAL: OnceLock<Calibration> = OnceLock::new();
        CAL.get_or_init(|| {
            // The files are part of the source and a test parses them; failing here is a build bug.
            Calibration::parse(CALIBRATION_TOML)
                .expect("designs/calibration.toml is valid")
                .with_shipped_pocket()
        })
    }

    /// The shipped pocket surrogate (`designs/calibration-pocket.toml`).
    pub fn shipped_pocket() -> &'static PocketLaw {
        static LAW: OnceLock<PocketLaw> = OnceLock::new();
        LAW.get_or_init(|| {
            parse_pocket(POCKET_TOML).expect("designs/calibration-pocket.toml is valid")
        })
    }

    /// This calibration, with the shipped pocket surrogate if it has none of its own.
    pub fn with_shipped_pocket(mut self) -> Self {
        if self.pocket.is_none() {
            self.pocket = Some(Calibration::shipped_pocket().clone());
        }
        self
    }

    /// The constants by their names in the file.
    pub fn constants(&self) -> [(&'static str, &Constant); 5] {
        [
            ("c_l", &self.c_l),
            ("c_g", &self.c_g),
            ("k_cr", &self.k_cr),
            ("glass_gamma", &self.glass_gamma),
            ("triple_amplitude", &self.triple_amplitude),
        ]
    }

    /// `sqrt(C_l/C_g)` and its relative uncertainty (C_l and C_g taken as independent:
    /// `½ sqrt(u_l² + u_g²)`).
    pub fn fluid_gas_factor(&self) -> (f64, f64) {
        let factor = (self.c_l.value / self.c_g.value).sqrt();
        let u = 0.5 * self.c_l.rel_uncertainty.hypot(self.c_g.rel_uncertainty);
        (factor, u)
    }
}

/// Parses and checks a file holding a `[pocket]` table (`designs/calibration-pocket.toml`).
pub fn parse_pocket(text: &str) -> Result<PocketLaw, CalibrationError> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        pocket: PocketLaw,
    }
    let f: File = toml::from_str(text).map_err(|e| CalibrationError::Toml(e.to_string()))?;
    f.pocket
        .check()
        .map_err(|reason| CalibrationError::Invalid {
            name: "pocket",
            reason,
        })?;
    Ok(f.pocket)
}

/// Fluid law, paper Eq. (7): `b = C_l g / (A ω)` [1/s].
pub fn fluid_b(c_l: f64, gravity: f64, velocity_amplitude: f64) -> f64 {
    c_l * gravity / velocity_amplitude
}

/// Gas law, paper Eq. (6): `b = C_g A ω / L` [1/s].
pub fn gas_b(c_g: f64, velocity_amplitude: f64, box_length: f64) -> f64 {
    c_g * velocity_amplitude / box_length
}

/// Where the two laws meet, which is also the minimum of their sum:
/// `(A ω)_G = sqrt(C_l/C_g) sqrt(L g)` [m/s].
pub fn fluid_gas_velocity(c_l: f64, c_g: f64, box_length: f64, gravity: f64) -> f64 {
    (c_l / c_g).sqrt() * (box_length * gravity).sqrt()
}

/// Onset of convection `(A ω)_cr = k_cr sqrt(R g)` [m/s].
pub fn convection_onset_velocity(k_cr: f64, radius: f64, gravity: f64) -> f64 {
    k_cr * (radius * gravity).sqrt()
}

/// A damping regime.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// `Γ < 1`: glassy solid, `b` depends on the history.
    SolidGlassy,
    /// `Γ ≥ 1` but `A ω` below the onset of convection: non-glassy solid.
    Solid,
    /// Convection rolls: `b = C_l g/(A ω)`.
    ConvectiveFluid,
    /// Airborne grains: `b = C_g A ω/L`.
    Gas,
    /// `g = 0`: the gravity-based boundaries do not apply, and the bed decides (a dilute bed is
    /// a gas, a dense closed one collects and collides).
    NoGravity,
    /// `g = 0`, a dense bed in a closed box: it gathers into a block that crosses the box and hits
    /// the walls as a whole ([`crate::physics::block`]).
    CollectAndCollide,
}

impl Regime {
    /// Machine name (JSON).
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::SolidGlassy => "solid_glassy",
            Regime::Solid => "solid",
            Regime::ConvectiveFluid => "convective_fluid",
            Regime::Gas => "gas",
            Regime::NoGravity => "no_gravity",
            Regime::CollectAndCollide => "collect_and_collide",
        }
    }

    /// Name in words.
    pub fn label(self) -> &'static str {
        match self {
            Regime::SolidGlassy => "glassy solid",
            Regime::Solid => "non-glassy solid",
            Regime::ConvectiveFluid => "convective fluid",
            Regime::Gas => "gas",
            Regime::NoGravity => "no gravity",
            Regime::CollectAndCollide => "collect and collide (g = 0)",
        }
    }

    /// One sentence on what the bed does and what it means for `b`.
    pub fn description(self) -> &'static str {
        match self {
            Regime::SolidGlassy => {
                "the shaking cannot lift grains against gravity (Γ < 1): the bed is trapped in its \
                 arrangement and b depends on its history"
            }
            Regime::Solid => {
                "Γ ≥ 1 but the shaking is too slow for convection: a non-glassy solid without \
                 organised flow"
            }
            Regime::ConvectiveFluid => {
                "convection rolls; b falls as 1/(Aω) towards its minimum at the fluid–gas boundary"
            }
            Regime::Gas => {
                "grains fly across the box and hit the walls; gravity no longer matters and b \
                 grows as Aω"
            }
            Regime::NoGravity => {
                "g = 0: the gravity-based boundaries do not apply; a dilute bed is a gas, a dense \
                 bed in a closed box collects and collides"
            }
            Regime::CollectAndCollide => {
                "g = 0, a dense bed in a closed box: the grains gather into a block that crosses \
                 the box and hits the walls as a whole, losing its speed relative to the wall"
            }
        }
    }
}

/// A boundary of the regime map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// `Γ = 1` between the glassy solid and the rest.
    GlassLine,
    /// `A ω = (A ω)_cr = k_cr sqrt(R g)` between the solid and the convective fluid.
    OnsetOfConvection,
    /// `A ω = (A ω)_G = sqrt(C_l/C_g) sqrt(L g)` between the convective fluid and the gas.
    FluidGas,
    /// `A = L` (the triple point's amplitude): above it the bed sublimates at `Γ ≈ 1`.
    TriplePoint,
}

impl Boundary {
    /// All boundaries, in the order they are reported.
    pub const ALL: [Boundary; 4] = [
        Boundary::GlassLine,
        Boundary::OnsetOfConvection,
        Boundary::FluidGas,
        Boundary::TriplePoint,
    ];

    /// Machine name (JSON).
    pub fn as_str(self) -> &'static str {
        match self {
            Boundary::GlassLine => "glass_line",
            Boundary::OnsetOfConvection => "onset_of_convection",
            Boundary::FluidGas => "fluid_gas",
            Boundary::TriplePoint => "triple_point",
        }
    }

    /// Name in words.
    pub fn label(self) -> &'static str {
        match self {
            Boundary::GlassLine => "glass line",
            Boundary::OnsetOfConvection => "onset of convection",
            Boundary::FluidGas => "fluid–gas boundary",
            Boundary::TriplePoint => "triple-point amplitude",
        }
    }

    /// The controlling quantity, machine name.
    pub fn quantity(self) -> &'static str {
        match self {
            Boundary::GlassLine => "gamma",
            Boundary::OnsetOfConvection | Boundary::FluidGas => "velocity_amplitude",
            Boundary::TriplePoint => "amplitude",
        }
    }

    /// The controlling quantity as a symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Boundary::GlassLine => "Γ",
            Boundary::OnsetOfConvection | Boundary::FluidGas => "Aω",
            Boundary::TriplePoint => "A",
        }
    }

    /// SI unit of the controlling quantity.
    pub fn unit(self) -> &'static str {
        match self {
            Boundary::GlassLine => "",
            Boundary::OnsetOfConvection | Boundary::FluidGas => "m/s",
            Boundary::TriplePoint => "m",
        }
    }

    /// The boundary as a formula.
    pub fn formula(self) -> &'static str {
        match self {
            Boundary::GlassLine => "Γ = 1",
            Boundary::OnsetOfConvection => "(Aω)_cr = k_cr sqrt(R g)",
            Boundary::FluidGas => "(Aω)_G = sqrt(C_l/C_g) sqrt(L g)",
            Boundary::TriplePoint => "A = L (triple point at (L, sqrt(g/L)))",
        }
    }

    /// Where the boundary comes from.
    pub fn source(self) -> &'static str {
        match self {
            Boundary::GlassLine => "paper Fig. 3b, 4: b scatters in fast cooling below Γ ≈ 1",
            Boundary::OnsetOfConvection => {
                "paper Fig. 2: rolls vanish below (Aω)_cr ≈ 60 cm/s at R ≈ 1 cm, argued ∝ sqrt(R g)"
            }
            Boundary::FluidGas => "paper Eqs. 5–7: minimum of b where the two laws meet, 2.1 sqrt(L g)",
            Boundary::TriplePoint => {
                "paper Fig. 4: triple point roughly at (L, sqrt(g/L)); sublimation at Γ ≈ 1 above it"
            }
        }
    }
}

/// Where the point lies relative to one boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryMargin {
    /// The boundary.
    pub boundary: Boundary,
    /// The point's value of the controlling quantity (SI).
    pub value: f64,
    /// The boundary's value of it (SI).
    pub boundary_value: f64,
    /// Relative uncertainty of the boundary value.
    pub boundary_rel_uncertainty: f64,
    /// `value / boundary_value`: above 1 the point is on the high side.
    pub ratio: f64,
    /// `log10(ratio)`: the distance on the log-log phase diagram.
    pub log10_ratio: f64,
    /// Whether crossing this boundary (alone) would change the regime.
    pub borders_regime: bool,
}

impl BoundaryMargin {
    /// Whether the point lies within one uncertainty of the boundary:
    /// `1/(1+u) < ratio < 1+u`.
    pub fn within_uncertainty(&self) -> bool {
        self.ratio.ln().abs() < self.boundary_rel_uncertainty.ln_1p()
    }

    /// The margin as a factor: "1.8× above the onset of convection" or "0.40× of the
    /// fluid–gas boundary".
    pub fn phrase(&self) -> String {
        if self.ratio >= 1.0 {
            format!(
                "{}× above the {}",
                sig(self.ratio, 2),
                self.boundary.label()
            )
        } else {
            format!("{}× of the {}", sig(self.ratio, 2), self.boundary.label())
        }
    }

    /// The margin in a sentence with the quantity: "Aω is 1.8× above the onset of convection".
    pub fn sentence(&self) -> String {
        let mut s = format!("{} is {}", self.boundary.symbol(), self.phrase());
        if self.within_uncertainty() {
            s.push_str(&format!(
                " (within its ±{:.0} % uncertainty)",
                100.0 * self.boundary_rel_uncertainty
            ));
        }
        s
    }
}

/// Which scaling law a prediction uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// `b = C_l g/(A ω)`.
    Fluid,
    /// `b = C_g A ω/L`.
    Gas,
    /// The pocket surrogate of a closed 2D pocket ([`crate::physics::pocket`]): an
    /// interpolating fit over the sampled groups, not a law.
    PocketSurrogate,
}

impl Law {
    /// Machine name (JSON).
    pub fn as_str(self) -> &'static str {
        match self {
            Law::Fluid => "fluid",
            Law::Gas => "gas",
            Law::PocketSurrogate => "pocket_surrogate",
        }
    }

    /// The law as a formula.
    pub fn formula(self) -> &'static str {
        match self {
            Law::Fluid => "b = C_l g/(Aω)",
            Law::Gas => "b = C_g Aω/L",
            Law::PocketSurrogate => {
                "pocket surrogate ln β(u, Γ, fill, H/L, L/R, e), β = b sqrt(L/g)"
            }
        }
    }
}

/// The damping parameter a scaling law predicts.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The law used.
    pub law: Law,
    /// `b` [1/s].
    pub b: f64,
    /// Its standard error [1/s], from the uncertainty of the law's constant (the pocket
    /// surrogate: half the width of its 68 % interval).
    pub stderr: f64,
    /// The 68 % interval of `b` [1/s] when it is not symmetric (the pocket surrogate's is
    /// log-normal); `None` for the scaling laws (`b ± stderr`).
    pub interval: Option<(f64, f64)>,
    /// Caveats (near a boundary, constant fitted under gravity, ...).
    pub notes: Vec<String>,
}

/// Why no scaling law predicts `b` at a point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct NoPrediction {
    /// The reason, in words.
    pub reason: String,
}

/// The regime of an operating point, its distance to each boundary and the predicted `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Classification {
    /// The point.
    pub point: OperatingPoint,
    /// The regime.
    pub regime: Regime,
    /// One margin per boundary (empty without gravity).
    pub margins: Vec<BoundaryMargin>,
    /// The nearest boundary (in log distance) of those that border the regime.
    pub nearest: Option<BoundaryMargin>,
    /// The scaling-law prediction of `b`, or why there is none.
    pub prediction: Result<Prediction, NoPrediction>,
    /// The inelastic-block estimate of the dissipated power, in the collect-and-collide regime.
    pub block: Option<BlockEstimate>,
}

/// The inelastic-block model's dissipated power for a dense bed at `g = 0`
/// ([`crate::physics::block`]): `P = Φ(G/A) m A² ω³`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockEstimate {
    /// Free length of the box over the amplitude, `G/A` [-].
    pub gap_over_amplitude: f64,
    /// `Φ(G/A)` [-].
    pub phi: f64,
    /// Dissipated power per kilogram of grains, `Φ A² ω³` [W/kg].
    pub power_per_mass: f64,
    /// Its relative uncertainty (one standard deviation) [-].
    pub rel_uncertainty: f64,
}

impl Classification {
    /// The predicted `b`, if a law applies.
    pub fn predicted_b(&self) -> Option<&Prediction> {
        self.prediction.as_ref().ok()
    }

    /// The margin to one boundary.
    pub fn margin(&self, boundary: Boundary) -> Option<&BoundaryMargin> {
        self.margins.iter().find(|m| m.boundary == boundary)
    }

    /// The margins of the boundaries that border the regime, nearest first.
    pub fn bordering(&self) -> Vec<&BoundaryMargin> {
        let mut v: Vec<&BoundaryMargin> =
            self.margins.iter().filter(|m| m.borders_regime).collect();
        v.sort_by(|a, b| a.log10_ratio.abs().total_cmp(&b.log10_ratio.abs()));
        v
    }

    /// Why the point cannot be placed on the map: the first of its numbers (a margin's ratio,
    /// the predicted `b` or its error) that is not finite, in words; `None` when every number
    /// is finite. A verdict is only given for a point that can be placed.
    pub fn unplaceable(&self) -> Option<String> {
        for m in &self.margins {
            if !(m.value.is_finite() && m.boundary_value.is_finite() && m.log10_ratio.is_finite()) {
                return Some(format!(
                    "its distance to the {} cannot be computed (the point's value {:e} against \
                     the boundary's {:e})",
                    m.boundary.label(),
                    m.value,
                    m.boundary_value
                ));
            }
        }
        match &self.prediction {
            Ok(p) if !(p.b.is_finite() && p.stderr.is_finite()) => {
                Some("the scaling law's b is not a finite number there".to_string())
            }
            _ => None,
        }
    }

    /// A one-line verdict: "convective fluid, 1.8× above the onset of convection and 0.15× of
    /// the fluid–gas boundary: expect b ≈ 4.4 ± 1.3 1/s".
    pub fn verdict(&self) -> String {
        let mut s = self.regime.label().to_string();
        let near: Vec<String> = self
            .bordering()
            .iter()
            .take(2)
            .map(|m| {
                if m.within_uncertainty() {
                    format!(
                        "{} (within its uncertainty: either side is possible)",
                        m.phrase()
                    )
                } else {
                    m.phrase()
                }
            })
            .collect();
        if !near.is_empty() {
            s.push_str(", ");
            s.push_str(&near.join(" and "));
        }
        match &self.prediction {
            Ok(p) => match p.interval {
                Some((lo, hi)) => s.push_str(&format!(
                    ": outside the map's calibrated domain, but a closed 2D pocket inside the \
                     pocket surrogate's: expect b ≈ {} 1/s (68 %: {}–{} 1/s, pocket surrogate)",
                    sig(p.b, 2),
                    sig(lo, 2),
                    sig(hi, 2)
                )),
                None => s.push_str(&format!(
                    ": expect b ≈ {} ± {} 1/s",
                    sig(p.b, 2),
                    sig(p.stderr, 2)
                )),
            },
            Err(_) if self.block.is_some() => {
                let e = self.block.as_ref().expect("checked");
                s.push_str(&format!(
                    ": no law for b; expect a dissipated power of {} ± {} W per kg of grains \
                     (inelastic block)",
                    sig(e.power_per_mass, 2),
                    sig(e.power_per_mass * e.rel_uncertainty, 2)
                ))
            }
            Err(e) if e.reason.starts_with(OUTSIDE_DOMAIN) => s.push_str(
                ": outside the calibrated domain of the map, no scaling law for b: simulate it \
                 (damper simulate)",
            ),
            Err(_) => s.push_str(": no scaling law for b here, simulate it (damper simulate)"),
        }
        s
    }
}

/// Classifies with the shipped calibration.
pub fn classify(point: &OperatingPoint) -> Classification {
    classify_with(point, Calibration::embedded())
}

/// How the reason of a point outside the calibration's domain begins.
pub const OUTSIDE_DOMAIN: &str = "outside the calibrated domain";

/// Classifies a point for a bed, inside the calibration's domain only: outside it (a closed box,
/// g = 0, another L/R or bed depth) the regime is still named but no law predicts `b`, and the
/// reason says why. Without a bed (a quick point) the prediction notes that it assumes a bed
/// like the calibration's.
pub fn place(point: &OperatingPoint, bed: Option<&Bed>, cal: &Calibration) -> Classification {
    let mut c = classify_with(point, cal);
    if point.gravity <= 0.0 {
        if let Some(bed) = bed {
            place_without_gravity(&mut c, bed);
            return c;
        }
    }
    let Some(domain) = &cal.domain else {
        return c;
    };
    match bed {
        Some(bed) => {
            let why = domain.outside(point, bed);
            if !why.is_empty() {
                c.prediction = match place_pocket(point, bed, cal) {
                    Ok(p) => Ok(p),
                    Err(pocket) => Err(NoPrediction {
                        reason: format!(
                            "{OUTSIDE_DOMAIN} ({}): {}{pocket}",
                            domain.source,
                            why.join("; ")
                        ),
                    }),
                };
            }
        }
        None => {
            if let Ok(p) = &mut c.prediction {
                p.notes.push(format!(
                    "no bed given: this assumes a bed like the calibration's ({})",
                    domain.source
                ));
            }
        }
    }
    c
}

/// The pocket surrogate's prediction for a closed 2D pocket inside its domain, or why there is
/// none (a phrase to append to the map's reason, empty when the calibration has no surrogate).
fn place_pocket(
    point: &OperatingPoint,
    bed: &Bed,
    cal: &Calibration,
) -> Result<Prediction, String> {
    let Some(law) = &cal.pocket else {
        return Err(String::new());
    };
    let Some(groups) = PocketGroups::of(point, bed) else {
        return Err(
            if bed.open_top || bed.three_d || bed.vertical || point.gravity <= 0.0 {
                String::new()
            } else {
                "; the pocket surrogate needs the grains' material (give a design file)".into()
            },
        );
    };
    let why = law.outside(&groups);
    if !why.is_empty() {
        return Err(format!(
            "; and outside the pocket surrogate's domain ({}): {}",
            law.source,
            why.join("; ")
        ));
    }
    let p = law.predict(&groups);
    let b = p.b(point.box_length, point.gravity);
    let (lo, hi) = p.interval(point.box_length, point.gravity);
    Ok(Prediction {
        law: Law::PocketSurrogate,
        b,
        stderr: 0.5 * (hi - lo),
        interval: Some((lo, hi)),
        notes: vec![
            format!(
                "pocket surrogate (an interpolating fit, not a law), 68 % interval {}–{} 1/s                  (ln β ± {}); calibration: {}",
                sig(lo, 2),
                sig(hi, 2),
                sig(p.sigma, 2),
                law.source
            ),
            format!(
                "closed 2D pocket: u = {}, Γ = {}, fill {}, H/L = {}, L/R = {}, e = {}",
                sig(groups.u, 3),
                sig(groups.gamma, 3),
                sig(groups.fill, 2),
                sig(groups.height_over_length, 2),
                sig(groups.length_over_radius, 3),
                sig(groups.restitution, 2)
            ),
        ],
    })
}

/// A point at `g = 0` with its bed: collect and collide where the inelastic-block model applies
/// (a closed box, a block of at least [`block::MIN_BLOCK_DIAMETERS`] diameters, `G/A` within
/// its range), with its power; otherwise no law, and the reason.
fn place_without_gravity(c: &mut Classification, bed: &Bed) {
    let p = &c.point;
    let why = match (bed.free_length, bed.block_diameters) {
        _ if bed.vertical => "shaken vertically (the block model is for shaking along the box \
                              length)"
            .to_string(),
        (None, _) => "an open box".to_string(),
        (Some(gap), _) if gap <= 0.0 => "the bed fills the box length".to_string(),
        (_, Some(d)) if d < block::MIN_BLOCK_DIAMETERS => format!(
            "the bed would be a block of only {} grain diameters (at least {} make one)",
            sig(d, 2),
            block::MIN_BLOCK_DIAMETERS
        ),
        (Some(gap), _) => {
            let ratio = gap / p.amplitude;
            if (block::MIN_GAP_OVER_AMPLITUDE..=block::MAX_GAP_OVER_AMPLITUDE).contains(&ratio) {
                let phi = block::inelastic_block(ratio).power;
                let w = p.omega();
                c.regime = Regime::CollectAndCollide;
                c.block = Some(BlockEstimate {
                    gap_over_amplitude: ratio,
                    phi,
                    power_per_mass: phi * p.amplitude * p.amplitude * w * w * w,
                    rel_uncertainty: block::REL_UNCERTAINTY,
                });
                c.prediction = Err(NoPrediction {
                    reason: format!(
                        "collect and collide (g = 0, dense closed bed, G/A = {}): no law for b \
                         (it divides by Σ m v², which includes the grains' motion inside the \
                         block), but the inelastic-block model gives the dissipated power \
                         P = Φ m A²ω³ with Φ = {} (± {:.0} %)",
                        sig(ratio, 3),
                        sig(phi, 3),
                        100.0 * block::REL_UNCERTAINTY
                    ),
                });
                return;
            }
            format!(
                "the free length G = {} m is {}× the amplitude, outside [{}, π] where the bed \
                 collects and collides as one block",
                sig(gap, 3),
                sig(ratio, 3),
                block::MIN_GAP_OVER_AMPLITUDE
            )
        }
    };
    c.prediction = Err(NoPrediction {
        reason: format!(
            "{OUTSIDE_DOMAIN} (g = 0): {why}; the gravity-based map does not apply and no law \
             gives b here: simulate it"
        ),
    });
}

/// The four sides of the boundaries a point is on.
#[derive(Debug, Clone, Copy)]
struct Sides {
    above_glass: bool,
    above_triple: bool,
    above_onset: bool,
    above_fluid_gas: bool,
}

impl Sides {
    /// The regime map: Γ below the glass line is glassy; above it, amplitudes above the triple
    /// point sublimate to gas; otherwise Aω decides between solid, fluid and gas.
    fn regime(self) -> Regime {
        if !self.above_glass {
            Regime::SolidGlassy
        } else if self.above_triple {
            Regime::Gas
        } else if !self.above_onset {
            Regime::Solid
        } else if !self.above_fluid_gas {
            Regime::ConvectiveFluid
        } else {
            Regime::Gas
        }
    }

    fn flipped(mut self, b: Boundary) -> Sides {
        match b {
            Boundary::GlassLine => self.above_glass = !self.above_glass,
            Boundary::OnsetOfConvection => self.above_onset = !self.above_onset,
            Boundary::FluidGas => self.above_fluid_gas = !self.above_fluid_gas,
            Boundary::TriplePoint => self.above_triple = !self.above_triple,
        }
        self
    }
}

/// Classifies with a given calibration.
pub fn classify_with(point: &OperatingPoint, cal: &Calibration) -> Classification {
    let v = point.velocity_amplitude();
    let Some(gamma) = point.gamma() else {
        return Classification {
            point: *point,
            regime: Regime::NoGravity,
            margins: Vec::new(),
            nearest: None,
            prediction: Err(NoPrediction {
                reason: format!(
                    "g = 0: no law for b without knowing the bed. A dilute bed is a gas (the gas \
                     law would give {} 1/s, but C_g was fitted under gravity, unconfirmed in \
                     space); a dense bed in a closed box collects and collides instead, with a b \
                     far above it: place the damper (box height and grains) or simulate it",
                    sig(gas_b(cal.c_g.value, v, point.box_length), 2)
                ),
            }),
            block: None,
        };
    };
    let g = point.gravity;
    let (fg_factor, fg_u) = cal.fluid_gas_factor();
    let v_cr = convection_onset_velocity(cal.k_cr.value, point.radius, g);
    let v_g = fg_factor * point.sqrt_lg();
    let a_t = cal.triple_amplitude.value * point.box_length;
    let raw = [
        (
            Boundary::GlassLine,
            gamma,
            cal.glass_gamma.value,
            cal.glass_gamma.rel_uncertainty,
        ),
        (
            Boundary::OnsetOfConvection,
            v,
            v_cr,
            cal.k_cr.rel_uncertainty,
        ),
        (Boundary::FluidGas, v, v_g, fg_u),
        (
            Boundary::TriplePoint,
            point.amplitude,
            a_t,
            cal.triple_amplitude.rel_uncertainty,
        ),
    ];
    let sides = Sides {
        above_glass: gamma >= cal.glass_gamma.value,
        above_onset: v >= v_cr,
        above_fluid_gas: v >= v_g,
        above_triple: point.amplitude > a_t,
    };
    let regime = sides.regime();
    let margins: Vec<BoundaryMargin> = raw
        .iter()
        .map(|&(boundary, value, boundary_value, u)| {
            let ratio = value / boundary_value;
            BoundaryMargin {
                boundary,
                value,
                boundary_value,
                boundary_rel_uncertainty: u,
                ratio,
                log10_ratio: ratio.log10(),
                borders_regime: sides.flipped(boundary).regime() != regime,
            }
        })
        .collect();
    let nearest = margins
        .iter()
        .filter(|m| m.borders_regime)
        .min_by(|a, b| a.log10_ratio.abs().total_cmp(&b.log10_ratio.abs()))
        .copied();
    let prediction = predict(point, regime, cal, nearest.as_ref());
    Classification {
        point: *point,
        regime,
        margins,
        nearest,
        prediction,
        block: None,
    }
}

fn predict(
    point: &OperatingPoint,
    regime: Regime,
    cal: &Calibration,
    nearest: Option<&BoundaryMargin>,
) -> Result<Prediction, NoPrediction> {
    let v = point.velocity_amplitude();
    let (law, b, u) = match regime {
        Regime::ConvectiveFluid => (
            Law::Fluid,
            fluid_b(cal.c_l.value, point.gravity, v),
            cal.c_l.rel_uncertainty,
        ),
        // predict() is reached with gravity only; the g = 0 regimes have no law for b.
        Regime::Gas | Regime::NoGravity | Regime::CollectAndCollide => (
            Law::Gas,
            gas_b(cal.c_g.value, v, point.box_length),
            cal.c_g.rel_uncertainty,
        ),
        Regime::SolidGlassy => {
            return Err(NoPrediction {
                reason: "glassy solid (Γ < 1): b depends on the bed's history and scatters \
                         strongly; no scaling law exists, simulate it (slow cooling gives the \
                         smoother branch)"
                    .into(),
            })
        }
        Regime::Solid => {
            return Err(NoPrediction {
                reason: "non-glassy solid (Γ ≥ 1, Aω below the onset of convection): no scaling \
                         law exists, simulate it"
                    .into(),
            })
        }
    };
    let mut notes = Vec::new();
    if let Some(m) = nearest.filter(|m| m.within_uncertainty()) {
        notes.push(format!(
            "within the uncertainty of the {}: the regime and the law may be the other side's",
            m.boundary.label()
        ));
    }
    Ok(Prediction {
        law,
        b,
        stderr: b * u,
        interval: None,
        notes,
    })
}
