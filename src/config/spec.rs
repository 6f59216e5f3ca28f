//! The raw types of a design file, exactly as written (serde, unknown keys refused). Quantities
//! stay raw ([`Quantity`](crate::config::units::Quantity)) until `load` validates them, so every error can name its field.
//! See `designs/paper.toml` for a full example.

use std::fmt;
use std::path::PathBuf;

use serde::de::{self, Deserialize, Deserializer, MapAccess, Visitor};

use crate::config::design::{Held, TuneVariable};
use crate::config::units::{
    Acceleration, Density, Force, Frequency, Length, Mass, Pressure, Rate, Time, Velocity,
    Viscosity,
};
use crate::physics::objective::Objective;

/// A whole design file.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// Design name (default: the file stem); names the report folder.
    pub name: Option<String>,
    /// Gravitational acceleration (default 9.81 m/s²; 0 for space).
    pub gravity: Option<Acceleration>,
    /// The vibrating mechanism.
    pub mechanism: MechanismSpec,
    /// The damper.
    pub damper: DamperSpec,
    /// Simulation settings (all optional).
    #[serde(default)]
    pub run: RunSpec,
    /// Tuning, if wanted.
    pub tune: Option<TuneSpec>,
    /// Report settings.
    pub report: Option<ReportSpec>,
    /// The coupled response (`damper response`).
    pub response: Option<ResponseSpec>,
}

/// `[mechanism]`: the eigenmode `x(t) = A sin(2π f t)`. Exactly one amplitude form.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismSpec {
    /// Frequency `f` [Hz].
    pub frequency: Frequency,
    /// Displacement amplitude `A` [m].
    pub amplitude: Option<Length>,
    /// Velocity amplitude `A ω` [m/s].
    pub velocity_amplitude: Option<Velocity>,
    /// Dimensionless acceleration `Γ = A ω² / g` [-].
    pub acceleration: Option<f64>,
    /// Modal mass `M` [kg] (for the added damping ratio and the added-mass limit).
    pub modal_mass: Option<Mass>,
    /// The axis the box shakes along: `"horizontal"` (its length, the default) or
    /// `"vertical"` (along gravity).
    pub direction: Option<crate::core::drive::Direction>,
}

/// `[response]`: the coupled mode of `damper response` (all optional; README "damper response").
#[derive(Debug, Clone, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResponseSpec {
    /// Modal damping ratio `ζ_s` of the structure without the damper [-] (default 0.02).
    pub modal_damping: Option<f64>,
    /// Amplitude of the harmonic force `F` [N] (default: `2 ζ_s k A`, the force that drives
    /// the bare mode to the mechanism's amplitude `A` at resonance).
    pub force: Option<Force>,
    /// Frequencies of the stepped sine (default 9).
    pub frequencies: Option<u64>,
    /// Half-width of the swept band over `f_n` [-] (default 0.3: 0.7 f_n to 1.3 f_n).
    pub band: Option<f64>,
    /// Cycles run before measuring: at each frequency of the sweep (twice at the first), in
    /// each describing-function run and before the ring-down. Default: 20, and for the sweep
    /// the cycles in which the bare mode's transient falls to 1e-3 if more (55 at ζ_s = 0.02).
    pub settle_cycles: Option<u64>,
    /// Cycles measured at each frequency (default 10).
    pub measure_cycles: Option<u64>,
    /// Cycles of the ring-down (default 30).
    pub ringdown_cycles: Option<u64>,
}

/// `box_height`: a length, or `"open"` for side walls without end.
#[derive(Debug, Clone, PartialEq)]
pub enum BoxHeight {
    /// No lid.
    Open,
    /// A lid at this height.
    Closed(Length),
}

impl<'de> Deserialize<'de> for BoxHeight {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = BoxHeight;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "a length (number in m or a string such as \"30 cm\") or \"open\""
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<BoxHeight, E> {
                Ok(BoxHeight::Closed(Length::from_si(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<BoxHeight, E> {
                Ok(BoxHeight::Closed(Length::from_si(v as f64)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<BoxHeight, E> {
                Ok(BoxHeight::Closed(Length::from_si(v as f64)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<BoxHeight, E> {
                if v.trim() == "open" {
                    Ok(BoxHeight::Open)
                } else {
                    Ok(BoxHeight::Closed(Length::from_text(v)))
                }
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// `[damper]`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperSpec {
    /// `2` (the default: the paper's plane, grains one layer deep) or `3` (spheres in a box
    /// `L × W × H`, which needs `box_width`).
    pub dimension: Option<i64>,
    /// Inner box length `L` along the shaking direction [m].
    pub box_length: Length,
    /// Inner box width `W` [m]: the depth across the shaking direction and gravity (3D only).
    pub box_width: Option<Length>,
    /// Inner box height [m] or "open".
    pub box_height: BoxHeight,
    /// Material of the walls, floor and lid for the grain–wall contact (default: the grains').
    pub wall_material: Option<MaterialSpec>,
    /// `[damper.grains]`.
    pub grains: GrainsSpec,
    /// Divide `Y*` of grains and walls by this factor (≥ 1; default 1 = none), keeping the
    /// restitution (the standard DEM remedy for stiff materials; see `design::softening`).
    pub softening: Option<f64>,
}

/// `[damper.grains]`: exactly one of `count` and `fill_fraction`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainsSpec {
    /// Number of grains.
    pub count: Option<u64>,
    /// Bed height at rest over box height, in (0, 1]; closed boxes only.
    pub fill_fraction: Option<f64>,
    /// Mean radius `R` [m].
    pub radius: Length,
    /// Relative half-width `s` of the uniform radius distribution, `0 ≤ s < 1` (default 0.1).
    pub radius_spread: Option<f64>,
    /// Grain density [kg/m³] (default: the material's).
    pub density: Option<Density>,
    /// Disk thickness [m]: grains are disks of this thickness (`m = π R² t ρ`, `I = ½ m R²`,
    /// the 2D model's mass per unit thickness) instead of spheres. 2D only.
    pub thickness: Option<Length>,
    /// A preset name or an inline table.
    pub material: MaterialSpec,
}

/// A material: a preset name or an inline table.
#[derive(Debug, Clone, PartialEq)]
pub enum MaterialSpec {
    /// One of `materials::PRESET_NAMES`.
    Preset(String),
    /// An inline table in the paper's or the engineering form.
    Inline(Box<InlineMaterial>),
}

impl<'de> Deserialize<'de> for MaterialSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = MaterialSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a material preset name or a table")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MaterialSpec, E> {
                Ok(MaterialSpec::Preset(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MaterialSpec, A::Error> {
                InlineMaterial::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|m| MaterialSpec::Inline(Box::new(m)))
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// An inline material. Paper form: `y_star`, one of `gamma_n`/`a`, `gamma_s`, `mu`.
/// Engineering form: `youngs_modulus`, `poisson_ratio`, `restitution`, optional
/// `restitution_speed` (1 m/s), `mu`, optional `gamma_s` (30 1/s). Either may add `density`
/// and a `name` for reports.
#[derive(Debug, Clone, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InlineMaterial {
    /// Name shown in reports (default "custom").
    pub name: Option<String>,
    /// Reduced modulus `Y*` [Pa] (paper form).
    pub y_star: Option<Pressure>,
    /// Normal damping `γ_n = a Y*` [Pa·s] (paper form).
    pub gamma_n: Option<Viscosity>,
    /// Dissipation time `a` [s] (paper form).
    pub a: Option<Time>,
    /// Viscous shear rate `γ_S` [1/s].
    pub gamma_s: Option<Rate>,
    /// Coulomb friction `μ` [-].
    pub mu: Option<f64>,
    /// Young's modulus `Y` [Pa] (engineering form).
    pub youngs_modulus: Option<Pressure>,
    /// Poisson ratio `ν` [-] (engineering form).
    pub poisson_ratio: Option<f64>,
    /// Restitution `e` [-] (engineering form).
    pub restitution: Option<f64>,
    /// Impact speed of `restitution` [m/s] (engineering form).
    pub restitution_speed: Option<Velocity>,
    /// Density [kg/m³].
    pub density: Option<Density>,
}

/// `[run]`: all optional.
#[derive(Debug, Clone, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Cycles discarded (30).
    pub cycles_skip: Option<u64>,
    /// Cycles averaged (30).
    pub cycles_avg: Option<u64>,
    /// Least time discarded [s]: `cycles_skip` grows to cover it at every frequency (a transient
    /// lasts a time, not a number of cycles).
    pub skip_time: Option<Time>,
    /// Least time averaged [s]: `cycles_avg` grows to cover it at every frequency.
    pub avg_time: Option<Time>,
    /// Seed of the initial state (1).
    pub seed: Option<u64>,
    /// Time steps per contact (50).
    pub steps_per_contact: Option<f64>,
    /// Explicit time step [s].
    pub dt: Option<Time>,
    /// RMS initial speed [m/s] (1 m/s).
    pub initial_speed: Option<Velocity>,
    /// Velocity-field grid `[columns, rows]`.
    pub velocity_field: Option<[u64; 2]>,
    /// Cycles over which the drive amplitude grows from zero (0), within the discarded ones.
    pub ramp_cycles: Option<f64>,
    /// Compression (fraction of the smaller radius) at which a run stops (1.0).
    pub max_overlap: Option<f64>,
    /// A fidelity preset: `"draft"`, `"standard"` or `"final"` (sets `tolerance` and
    /// `steps_per_contact` unless they are given too).
    pub fidelity: Option<crate::config::fidelity::Fidelity>,
    /// Relative error of `b` to reach by averaging more cycles (e.g. 0.05).
    pub tolerance: Option<f64>,
    /// With a tolerance: most averaged cycles (8 × cycles_avg).
    pub max_cycles: Option<u64>,
    /// With a tolerance: wall-clock budget of the averaging [s] (none).
    pub max_wall_time: Option<Time>,
    /// Most time steps a run may plan (1e8); a longer run is refused before it starts.
    pub max_steps: Option<u64>,
    /// Most memory a run may plan (`"4 GiB"`, or a number of bytes); a larger run is refused
    /// before it allocates anything.
    pub max_memory: Option<crate::config::units::MemorySize>,
    /// Threads each run steps on (1): a run of 10⁴ grains or more then steps in parallel,
    /// bit-identical for a given count, not across counts (README "3D boxes").
    pub threads: Option<u64>,
}

/// `[tune]`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuneSpec {
    /// What is tuned.
    pub variable: TuneVariable,
    /// What stays fixed while the box length is tuned: `"count"` or `"fill_fraction"`
    /// (default: whichever `[damper.grains]` gives).
    pub hold: Option<Held>,
    /// `[lo, hi]` of the fill fraction.
    pub fill_fraction_bounds: Option<[f64; 2]>,
    /// `[lo, hi]` of the box length.
    pub box_length_bounds: Option<[Length; 2]>,
    /// What is maximised.
    pub objective: Objective,
    /// Grain mass over modal mass, at most.
    pub max_added_mass_ratio: Option<f64>,
    /// Most simulations (20).
    pub max_simulations: Option<u64>,
    /// Wall-clock budget [s].
    pub max_wall_time: Option<Time>,
}

/// `[report]`.
#[derive(Debug, Clone, PartialEq, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// Report folder (default `reports/<name>`).
    pub dir: Option<PathBuf>,
}
