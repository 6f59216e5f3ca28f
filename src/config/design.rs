//! The validated design: SI values only, built once from a design file (see `spec`), trusted
//! everywhere inside.

use std::fmt::Write as _;
use std::path::PathBuf;

use serde::Deserialize;

use crate::core::material::ContactLaw;
pub use crate::core::particles::GrainShape;
use crate::format::shortest as num;
use crate::physics::domain::Bed;
use crate::physics::objective::Objective;
use crate::physics::operating::{self, OperatingPoint};

/// Packing fraction φ of a random close packing of 2D polydisperse disks, used for the bed
/// height at rest: `fill = N ⟨π R²⟩ / (φ L H)`.
pub const RANDOM_CLOSE_PACKING_2D: f64 = 0.82;
/// Packing fraction φ of a random close packing of spheres (3D boxes; Scott & Kilgour 1969),
/// `fill = N ⟨(4/3) π R³⟩ / (φ L W H)`; the core's bed height at rest uses the same value.
pub const RANDOM_CLOSE_PACKING_3D: f64 =
    <crate::core::volume::Volume as crate::core::space::Space>::RESTING_PACKING;

/// The dimension of the simulated box (`damper.dimension`, README "3D boxes").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dimension {
    /// The paper's scene: grains move in a plane, one layer deep (masses and powers are those
    /// of that layer).
    #[default]
    Two,
    /// Spheres in a box `L × W × H`: masses and powers are those of the whole box.
    Three,
}

/// In JSON a dimension is its number, `2` or `3`, as in a design file.
impl serde::Serialize for Dimension {
    fn serialize<Z: serde::Serializer>(&self, serializer: Z) -> Result<Z::Ok, Z::Error> {
        serializer.serialize_u8(self.number())
    }
}

impl Dimension {
    /// `2` or `3`, as written in a design file.
    pub fn number(self) -> u8 {
        match self {
            Dimension::Two => 2,
            Dimension::Three => 3,
        }
    }

    /// `"2D"` or `"3D"`, for reports.
    pub fn label(self) -> &'static str {
        match self {
            Dimension::Two => "2D",
            Dimension::Three => "3D",
        }
    }
}

/// A validated design. Every field is in SI units and has passed validation.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Name of the design (file stem unless given); names the report folder.
    pub name: String,
    /// The mechanism's eigenmode the damper is fixed to.
    pub mechanism: Mechanism,
    /// The damper: box, grains, material.
    pub damper: Damper,
    /// Gravitational acceleration [m/s²], pointing down (−y). 0 for dampers in space.
    pub gravity: f64,
    /// Simulation settings.
    pub run: RunSettings,
    /// What to tune, if the design asks for tuning.
    pub tune: Option<TuneSettings>,
    /// Where reports go.
    pub report: ReportSettings,
    /// The coupled response (`damper response`).
    pub response: ResponseSettings,
}

/// The target eigenmode: the box moves as `x(t) = A sin(ωt)` along its direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mechanism {
    /// Frequency `f` [Hz]; `ω = 2π f`.
    pub frequency: f64,
    /// Displacement amplitude `A` [m] (resolved from amplitude, velocity amplitude or Γ).
    pub amplitude: f64,
    /// Modal mass `M` [kg] of the mode, if known (for the added damping ratio).
    pub modal_mass: Option<f64>,
    /// The axis the box shakes along (README "Mode direction"; default horizontal).
    pub direction: crate::core::drive::Direction,
}

/// The coupled response's settings (`[response]`, README "damper response"), SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResponseSettings {
    /// Modal damping ratio `ζ_s` of the bare structure [-].
    pub modal_damping: f64,
    /// Amplitude of the harmonic force [N], if given (else `2 ζ_s k A`).
    pub force: Option<f64>,
    /// Frequencies of the stepped sine.
    pub frequencies: usize,
    /// Half-width of the band over `f_n` [-].
    pub band: f64,
    /// `response.settle_cycles` as given: cycles run before measuring, at each frequency of the
    /// sweep and in each describing-function run and before the ring-down; `None`: the defaults
    /// of [`Self::bed_settle_cycles`] and [`Self::sweep_settle_cycles`].
    pub settle_cycles: Option<usize>,
    /// Cycles measured at each frequency.
    pub measure_cycles: usize,
    /// Cycles of the ring-down.
    pub ringdown_cycles: usize,
}

impl Default for ResponseSettings {
    fn default() -> Self {
        ResponseSettings {
            modal_damping: 0.02,
            force: None,
            frequencies: 9,
            band: 0.3,
            settle_cycles: None,
            measure_cycles: 10,
            ringdown_cycles: 30,
        }
    }
}

/// Settling cycles of the bed when `settle_cycles` is not given (the describing function's
/// runs, the ring-down) and the fewest of the sweep's.
pub const BED_SETTLE_CYCLES: usize = 20;

/// The most settling cycles the sweep takes by default (ζ_s ≥ 0.0022 reach
/// [`SWEEP_TRANSIENT_LEFT`] within them; a lighter mode gets a warning, or `settle_cycles`).
pub const MAX_DEFAULT_SWEEP_SETTLE_CYCLES: usize = 500;

/// What is left of a step's transient in the bare mode when the sweep's default settling ends.
pub const SWEEP_TRANSIENT_LEFT: f64 = 1e-3;

/// Whether a sweep that leaves `transient_left` of each step ([`ResponseSettings::
/// sweep_transient_left`]) settled too briefly: more than [`SWEEP_TRANSIENT_LEFT`] (with room
/// for the rounding of the default's whole cycles). The report and the design job warn then.
pub fn settles_short(transient_left: f64) -> bool {
    transient_left > SWEEP_TRANSIENT_LEFT * (1.0 + 1e-9)
}

impl ResponseSettings {
    /// Cycles the bed settles before each describing-function run and the ring-down: as given,
    /// else [`BED_SETTLE_CYCLES`].
    pub fn bed_settle_cycles(&self) -> usize {
        self.settle_cycles.unwrap_or(BED_SETTLE_CYCLES)
    }

    /// Cycles the stepped sine settles at each frequency (twice at the first): as given, else
    /// [`Self::mode_settle_cycles`], at least [`BED_SETTLE_CYCLES`].
    pub fn sweep_settle_cycles(&self) -> usize {
        self.settle_cycles.unwrap_or_else(|| {
            self.mode_settle_cycles()
                .clamp(BED_SETTLE_CYCLES, MAX_DEFAULT_SWEEP_SETTLE_CYCLES)
        })
    }

    /// The share of a step's transient the bare mode still carries when the sweep's settling
    /// ends, `exp(−2π ζ_s n)` [-]: above [`SWEEP_TRANSIENT_LEFT`] the report warns.
    pub fn sweep_transient_left(&self) -> f64 {
        (-std::f64::consts::TAU * self.modal_damping * self.sweep_settle_cycles() as f64).exp()
    }

    /// Cycles in which the bare mode's transient decays to [`SWEEP_TRANSIENT_LEFT`] of its
    /// start, `ln(1/left) / (2π ζ_s)`: after a frequency step the amplitude still carries that
    /// share of the step (the grains only damp it faster). 55 at ζ_s = 0.02, where 20 cycles
    /// leave 8 % and biased the 3D pocket's peak by 4 % (README "damper response", "In 3D").
    pub fn mode_settle_cycles(&self) -> usize {
        let zeta = self.modal_damping.max(1e-6);
        ((1.0 / SWEEP_TRANSIENT_LEFT).ln() / (std::f64::consts::TAU * zeta)).ceil() as usize
    }
}

/// The damper: a rectangular box partly filled with grains.
#[derive(Debug, Clone, PartialEq)]
pub struct Damper {
    /// Inner length `L` of the box along the shaking direction [m].
    pub box_length: f64,
    /// Inner width `W` of a 3D box (its depth, across the shaking direction and gravity) [m];
    /// `None` for the 2D scene ([`Damper::dimension`]).
    pub box_width: Option<f64>,
    /// Inner height [m]; `None` for an open top (side walls without end).
    pub box_height: Option<f64>,
    /// Number of grains (resolved from a count or a fill fraction).
    pub grains: usize,
    /// Mean grain radius [m].
    pub radius: f64,
    /// Relative half-width of the uniform radius distribution: radii in `[R(1−s), R(1+s)]`.
    pub radius_spread: f64,
    /// Grain density [kg/m³].
    pub density: f64,
    /// Spheres (`m = (4/3)π R³ ρ`, `I = (2/5) m R²`) or disks of a thickness
    /// (`m = π R² t ρ`, `I = ½ m R²`).
    pub shape: GrainShape,
    /// Material name (preset name or "custom"), for reports.
    pub material_name: String,
    /// Contact law grain–grain.
    pub grain_law: ContactLaw,
    /// Contact law grain–wall (wall = grain of infinite radius and mass).
    pub wall_law: ContactLaw,
    /// Softening factor `k` (1 = none): `grain_law` and `wall_law` are the material's laws with
    /// `Y*/k` and `a·k^{2/5}` (same restitution), see `design::softening`.
    pub softening: f64,
    /// The grain–grain law before softening (as the material gives it).
    pub grain_law_unsoftened: ContactLaw,
    /// The grain–wall law before softening.
    pub wall_law_unsoftened: ContactLaw,
}

/// Settings of a simulation run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// Driving cycles discarded before measuring.
    pub cycles_skip: usize,
    /// Driving cycles averaged.
    pub cycles_avg: usize,
    /// Seed of the random initial state.
    pub seed: u64,
    /// Time steps per Hertz contact time of the lightest pair at twice the largest impact speed.
    pub steps_per_contact: f64,
    /// Explicit time step [s], if given (must be at least 20 steps per contact).
    pub dt: Option<f64>,
    /// RMS speed of the random initial velocities [m/s].
    pub initial_speed: f64,
    /// Grid (columns, rows) of the cycle-averaged velocity field, if it is to be sampled.
    pub velocity_field: Option<(usize, usize)>,
    /// Cycles over which the drive amplitude grows linearly from zero at the start (within the
    /// discarded cycles; 0 = the paper's instantaneous start).
    pub ramp_cycles: f64,
    /// Compression, as a fraction of the smaller radius, at which a run stops with an error.
    pub max_overlap: f64,
    /// The fidelity preset named in the file, if any (its values are in `tolerance` and
    /// `steps_per_contact`).
    pub fidelity: Option<crate::config::fidelity::Fidelity>,
    /// Relative error of `b` at which averaging stops (`None`: exactly `cycles_avg` cycles).
    pub tolerance: Option<f64>,
    /// With a tolerance: most averaged cycles.
    pub max_cycles: usize,
    /// With a tolerance: wall-clock budget of the averaging [s].
    pub max_wall_time: Option<f64>,
    /// Most time steps a run may plan; longer runs are refused before they start.
    pub max_steps: u64,
    /// Most memory a run may plan [bytes]; larger runs are refused before they allocate.
    pub max_memory: f64,
    /// Threads each run steps on: from 10⁴ grains on a run with more than one steps in
    /// parallel, bit-identical for a given count (the seeds of an ensemble share the cores too).
    pub threads: usize,
}

/// The variable(s) the tuner changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TuneVariable {
    /// The fill fraction of a closed box (grain count follows).
    FillFraction,
    /// The box length `L` (grain count fixed).
    BoxLength,
    /// Both at once.
    Both,
}

impl TuneVariable {
    /// The name as written in a design file.
    pub fn as_str(self) -> &'static str {
        match self {
            TuneVariable::FillFraction => "fill_fraction",
            TuneVariable::BoxLength => "box_length",
            TuneVariable::Both => "both",
        }
    }

    /// Whether the fill fraction is tuned.
    pub fn tunes_fill(self) -> bool {
        matches!(self, TuneVariable::FillFraction | TuneVariable::Both)
    }

    /// Whether the box length is tuned.
    pub fn tunes_length(self) -> bool {
        matches!(self, TuneVariable::BoxLength | TuneVariable::Both)
    }
}

/// What stays fixed while only the box length is tuned (`[tune] hold`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Held {
    /// The grain count (the default when the design gives `count`): the fill fraction changes
    /// with `L`.
    Count,
    /// The fill fraction of a closed box (the default when the design gives `fill_fraction`):
    /// the count follows `L`.
    FillFraction,
}

impl Held {
    /// The name as written in a design file.
    pub fn as_str(self) -> &'static str {
        match self {
            Held::Count => "count",
            Held::FillFraction => "fill_fraction",
        }
    }
}

/// Tuning settings, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSettings {
    /// What is tuned.
    pub variable: TuneVariable,
    /// What stays fixed when only the box length is tuned (when the fill fraction is tuned the
    /// count follows it and this is [`Held::FillFraction`]).
    pub hold: Held,
    /// Bounds of the fill fraction (lo < hi, both in (0, 1]), when it is tuned.
    pub fill_fraction_bounds: Option<(f64, f64)>,
    /// Bounds of the box length [m] (0 < lo < hi), when it is tuned.
    pub box_length_bounds: Option<(f64, f64)>,
    /// What is maximised.
    pub objective: Objective,
    /// Upper limit of the total grain mass over the modal mass [-], if any.
    pub max_added_mass_ratio: Option<f64>,
    /// Most simulations the tuner may run.
    pub max_simulations: usize,
    /// Wall-clock budget of the tuner [s], if any.
    pub max_wall_time: Option<f64>,
}

/// Where the reports go.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSettings {
    /// Report folder (default `reports/<name>`).
    pub dir: PathBuf,
}

impl Mechanism {
    /// Angular frequency `ω = 2π f` [rad/s].
    pub fn omega(&self) -> f64 {
        operating::omega(self.frequency)
    }
}

impl Design {
    /// The operating point of the design (mean grain radius): where Γ, Aω and the regime map's
    /// coordinates are computed.
    pub fn operating_point(&self) -> OperatingPoint {
        OperatingPoint {
            frequency: self.mechanism.frequency,
            amplitude: self.mechanism.amplitude,
            box_length: self.damper.box_length,
            radius: self.damper.radius,
            gravity: self.gravity,
        }
    }

    /// The bed as the regime map's domain check sees it (open or closed, L/R, depth).
    pub fn bed(&self) -> Bed {
        let d = &self.damper;
        let w = &d.wall_law_unsoftened;
        let bed = Bed::new(d.box_length, d.box_height, d.grains, d.radius).with_wall_contact(
            crate::physics::domain::WallContact {
                y_star: w.y_star,
                a: w.a,
                mu: w.mu,
                radius: d.radius,
                mass: d.shape.mass(d.radius, d.density),
                softening: d.softening,
            },
        );
        match d.box_width {
            None => bed,
            Some(w) => bed.in_depth(w, d.box_height, d.grains, d.radius, d.radius_spread),
        }
        .shaken(self.mechanism.direction)
    }
}

impl Damper {
    /// 2D or 3D: a box with a width is 3D.
    pub fn dimension(&self) -> Dimension {
        match self.box_width {
            None => Dimension::Two,
            Some(_) => Dimension::Three,
        }
    }

    /// Mean grain area `⟨π R²⟩ = π R² (1 + s²/3)` [m²] of radii uniform in `[R(1−s), R(1+s)]`.
    pub fn mean_grain_area(&self) -> f64 {
        mean_disk_area(self.radius, self.radius_spread)
    }

    /// Mean grain mass [kg], radii uniform as above: spheres `⟨m⟩ = (4/3) π ρ R³ (1 + s²)`,
    /// disks `⟨m⟩ = ρ t ⟨π R²⟩`.
    pub fn mean_grain_mass(&self) -> f64 {
        match self.shape {
            GrainShape::Sphere => {
                4.0 / 3.0
                    * std::f64::consts::PI
                    * self.density
                    * self.radius.powi(3)
                    * (1.0 + self.radius_spread * self.radius_spread)
            }
            GrainShape::Disk { thickness } => self.density * thickness * self.mean_grain_area(),
        }
    }

    /// Total grain mass [kg] (expected value over the random radii).
    pub fn total_grain_mass(&self) -> f64 {
        self.grains as f64 * self.mean_grain_mass()
    }

    /// Bed height at rest over box height, `N ⟨π R²⟩ / (φ L H)` (2D) or
    /// `N ⟨(4/3) π R³⟩ / (φ L W H)` (3D); `None` for an open box.
    pub fn fill_fraction(&self) -> Option<f64> {
        self.box_height.map(|h| {
            fill_fraction(
                self.grains,
                self.radius,
                self.radius_spread,
                self.box_length,
                self.box_width,
                h,
            )
        })
    }

    /// Bed height at rest [m] of these grains in this box (open or not), at the packing of
    /// the dimension: the height `fill_fraction` divides by the box height.
    pub fn bed_height(&self) -> f64 {
        self.grains as f64 * grain_measure(self.radius, self.radius_spread, self.box_width)
            / packed_floor(self.box_length, self.box_width)
    }
}

/// `⟨(4/3) π R³⟩ = (4/3) π R³ (1 + s²)` [m³] for radii uniform in `[R(1−s), R(1+s)]`.
pub fn mean_sphere_volume(radius: f64, spread: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * (1.0 + spread * spread)
}

/// What one grain fills of a bed at rest before packing: its mean area `⟨π R²⟩` [m²] in 2D
/// (`width` `None`), its mean volume `⟨(4/3) π R³⟩` [m³] in a 3D box of that width.
pub fn grain_measure(radius: f64, spread: f64, width: Option<f64>) -> f64 {
    match width {
        None => mean_disk_area(radius, spread),
        Some(_) => mean_sphere_volume(radius, spread),
    }
}

/// The floor of a box times the random close packing of its dimension: `φ₂ L` [m] in 2D
/// (`width` `None`), `φ₃ L W` [m²] in 3D; a bed at rest of height `h` holds
/// `packed_floor · h / grain_measure` grains.
pub fn packed_floor(length: f64, width: Option<f64>) -> f64 {
    match width {
        None => RANDOM_CLOSE_PACKING_2D * length,
        Some(w) => RANDOM_CLOSE_PACKING_3D * length * w,
    }
}

/// Grains a closed box `L (× W) × H` [m] holds at fill fraction 1 (bed at rest as high as the
/// box): `φ L H / ⟨π R²⟩` (2D) or `φ L W H / ⟨(4/3) π R³⟩` (3D).
pub fn capacity(radius: f64, spread: f64, length: f64, width: Option<f64>, height: f64) -> f64 {
    packed_floor(length, width) * height / grain_measure(radius, spread, width)
}

/// `⟨π R²⟩ = π R² (1 + s²/3)` [m²] for radii uniform in `[R(1−s), R(1+s)]`.
pub fn mean_disk_area(radius: f64, spread: f64) -> f64 {
    std::f64::consts::PI * radius * radius * (1.0 + spread * spread / 3.0)
}

/// Fill fraction [-] of `n` grains in a closed box `L × H` (2D, `width` `None`) or
/// `L × W × H` (3D) [m]: `N ⟨π R²⟩ / (φ₂ L H)` or `N ⟨(4/3) π R³⟩ / (φ₃ L W H)`.
pub fn fill_fraction(
    n: usize,
    radius: f64,
    spread: f64,
    length: f64,
    width: Option<f64>,
    height: f64,
) -> f64 {
    n as f64 * grain_measure(radius, spread, width) / (packed_floor(length, width) * height)
}

fn quoted(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn law_table(name: Option<&str>, law: &ContactLaw) -> String {
    let name = name
        .map(|n| format!("name = {}, ", quoted(n)))
        .unwrap_or_default();
    format!(
        "{{ {name}y_star = {}, a = {}, gamma_s = {}, mu = {} }}",
        num(law.y_star),
        num(law.a),
        num(law.gamma_s),
        num(law.mu)
    )
}

impl Design {
    /// The design hash: the fingerprint of [`Design::to_resolved_toml`], as results lines and
    /// reports record it (the same design gives the same hash, whatever file it came from).
    pub fn hash(&self) -> String {
        crate::format::fingerprint(self.to_resolved_toml().as_bytes())
    }

    /// The `[response]` section of the resolved file, when it differs from the defaults (a
    /// design without one resolves, and hashes, as before).
    fn write_response(&self, t: &mut String) {
        let r = &self.response;
        if *r == ResponseSettings::default() {
            return;
        }
        let _ = writeln!(t, "\n[response]");
        let _ = writeln!(t, "modal_damping = {}", num(r.modal_damping));
        if let Some(f) = r.force {
            let _ = writeln!(t, "force = {} # N", num(f));
        }
        let _ = writeln!(t, "frequencies = {}", r.frequencies);
        let _ = writeln!(t, "band = {}", num(r.band));
        match r.settle_cycles {
            Some(n) => {
                let _ = writeln!(t, "settle_cycles = {n}");
            }
            None => {
                let _ = writeln!(
                    t,
                    "# settle_cycles not given: {} for the bed, {} at each frequency of the sweep",
                    r.bed_settle_cycles(),
                    r.sweep_settle_cycles()
                );
            }
        }
        let _ = writeln!(t, "measure_cycles = {}", r.measure_cycles);
        let _ = writeln!(t, "ringdown_cycles = {}", r.ringdown_cycles);
    }

    /// The design as a design file in SI, every default and derived value written out (the
    /// "inputs as resolved" of a report). Reading it back gives an equal `Design`.
    pub fn to_resolved_toml(&self) -> String {
        let mut t = String::new();
        let m = &self.mechanism;
        let d = &self.damper;
        let r = &self.run;
        // Writing to a String cannot fail.
        let _ = writeln!(
            t,
            "# Design \"{}\" as resolved: SI units, defaults written out.",
            self.name
        );
        let _ = writeln!(t, "name = {}", quoted(&self.name));
        let _ = writeln!(t, "gravity = {} # m/s^2", num(self.gravity));
        let _ = writeln!(t, "\n[mechanism]");
        let _ = writeln!(t, "frequency = {} # Hz", num(m.frequency));
        let _ = writeln!(
            t,
            "amplitude = {} # m (velocity amplitude A ω = {} m/s, Γ = A ω²/g = {})",
            num(m.amplitude),
            m.amplitude * m.omega(),
            if self.gravity > 0.0 {
                format!("{}", m.amplitude * m.omega().powi(2) / self.gravity)
            } else {
                "∞".into()
            }
        );
        if let Some(mm) = m.modal_mass {
            let _ = writeln!(t, "modal_mass = {} # kg", num(mm));
        }
        // Horizontal, the default, is not written (the resolved file, and hash, are as before).
        if m.direction != crate::core::drive::Direction::Horizontal {
            let _ = writeln!(t, "direction = {}", quoted(m.direction.as_str()));
        }
        let _ = writeln!(t, "\n[damper]");
        // 2D designs write no dimension (their resolved file, and hash, are as before 3D).
        if let Some(w) = d.box_width {
            let _ = writeln!(t, "dimension = 3");
            let _ = writeln!(t, "box_width = {} # m", num(w));
        }
        let _ = writeln!(t, "box_length = {} # m", num(d.box_length));
        match d.box_height {
            Some(h) => {
                let _ = writeln!(t, "box_height = {} # m", num(h));
            }
            None => {
                let _ = writeln!(t, "box_height = \"open\"");
            }
        }
        let _ = writeln!(
            t,
            "wall_material = {} # Pa, s, 1/s, - (before softening)",
            law_table(None, &d.wall_law_unsoftened)
        );
        let _ = writeln!(
            t,
            "softening = {} # Y* divided by it, a multiplied by its 2/5 power (effective Y* = {} Pa)",
            num(d.softening),
            d.grain_law.y_star
        );
        let _ = writeln!(t, "\n[damper.grains]");
        match d.fill_fraction() {
            Some(f) => {
                let _ = writeln!(t, "count = {} # fill fraction {f}", d.grains);
            }
            None => {
                let _ = writeln!(t, "count = {}", d.grains);
            }
        }
        let _ = writeln!(t, "radius = {} # m", num(d.radius));
        let _ = writeln!(t, "radius_spread = {}", num(d.radius_spread));
        let _ = writeln!(t, "density = {} # kg/m^3", num(d.density));
        if let GrainShape::Disk { thickness } = d.shape {
            let _ = writeln!(t, "thickness = {} # m (disks)", num(thickness));
        }
        let _ = writeln!(
            t,
            "material = {} # Pa, s, 1/s, - (before softening)",
            law_table(Some(&d.material_name), &d.grain_law_unsoftened)
        );
        let _ = writeln!(t, "\n[run]");
        let _ = writeln!(t, "cycles_skip = {}", r.cycles_skip);
        let _ = writeln!(t, "cycles_avg = {}", r.cycles_avg);
        let _ = writeln!(t, "seed = {}", r.seed);
        let _ = writeln!(t, "steps_per_contact = {}", num(r.steps_per_contact));
        if let Some(dt) = r.dt {
            let _ = writeln!(t, "dt = {} # s", num(dt));
        }
        let _ = writeln!(t, "initial_speed = {} # m/s", num(r.initial_speed));
        if let Some((c, rows)) = r.velocity_field {
            let _ = writeln!(t, "velocity_field = [{c}, {rows}] # columns, rows");
        }
        let _ = writeln!(t, "ramp_cycles = {}", num(r.ramp_cycles));
        let _ = writeln!(t, "max_overlap = {}", num(r.max_overlap));
        if let Some(f) = r.fidelity {
            let _ = writeln!(t, "fidelity = {}", quoted(f.as_str()));
        }
        if let Some(tol) = r.tolerance {
            let _ = writeln!(t, "tolerance = {} # relative error of b", num(tol));
        }
        let _ = writeln!(t, "max_cycles = {}", r.max_cycles);
        if let Some(w) = r.max_wall_time {
            let _ = writeln!(t, "max_wall_time = {} # s", num(w));
        }
        let _ = writeln!(t, "max_steps = {}", r.max_steps);
        let _ = writeln!(t, "max_memory = {} # bytes", num(r.max_memory));
        // One thread, the default, is not written (the resolved file, and hash, are as before).
        if r.threads != 1 {
            let _ = writeln!(t, "threads = {}", r.threads);
        }
        if let Some(tu) = &self.tune {
            let _ = writeln!(t, "\n[tune]");
            let _ = writeln!(t, "variable = {}", quoted(tu.variable.as_str()));
            if let Some((lo, hi)) = tu.fill_fraction_bounds {
                let _ = writeln!(t, "fill_fraction_bounds = [{}, {}]", num(lo), num(hi));
            }
            if let Some((lo, hi)) = tu.box_length_bounds {
                let _ = writeln!(t, "box_length_bounds = [{}, {}] # m", num(lo), num(hi));
            }
            if tu.variable == TuneVariable::BoxLength {
                let _ = writeln!(t, "hold = {}", quoted(tu.hold.as_str()));
            }
            let _ = writeln!(t, "objective = {}", quoted(tu.objective.as_str()));
            if let Some(x) = tu.max_added_mass_ratio {
                let _ = writeln!(t, "max_added_mass_ratio = {}", num(x));
            }
            let _ = writeln!(t, "max_simulations = {}", tu.max_simulations);
            if let Some(x) = tu.max_wall_time {
                let _ = writeln!(t, "max_wall_time = {} # s", num(x));
            }
        }
        self.write_response(&mut t);
        let _ = writeln!(t, "\n[report]");
        let _ = writeln!(t, "dir = {}", quoted(&self.report.dir.to_string_lossy()));
        t
    }
}
