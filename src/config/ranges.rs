//! The physical range of every number a design file or a flag may give: what the model can
//! describe and this tool can run. Validation checks each value against its range once, at the
//! edge, so nothing inside meets an infinity, a NaN or a count that overflows (issue 16).
//!
//! The ranges are wide on purpose: they refuse what no damper is (a frequency of 1e308 Hz, a
//! grain of 1e-300 m), not what is merely unusual. What a range allows can still be refused by
//! the plan when it is too costly (the step and memory budgets, `run::plan`).

/// The range of one kind of field, in the SI unit of the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest value allowed (or 0 excluded, when `lo_open`).
    pub lo: f64,
    /// Whether `lo` itself is excluded (`x > lo` rather than `x ≥ lo`).
    pub lo_open: bool,
    /// Whether 0 is allowed too, below `lo` (gravity: 0 in space, else at least `lo`).
    pub or_zero: bool,
    /// Largest value allowed.
    pub hi: f64,
    /// The SI unit, for messages.
    pub unit: &'static str,
    /// Why these bounds, in a few words.
    pub why: &'static str,
}

impl Range {
    const fn new(lo: f64, lo_open: bool, hi: f64, unit: &'static str, why: &'static str) -> Self {
        Range {
            lo,
            lo_open,
            or_zero: false,
            hi,
            unit,
            why,
        }
    }

    /// Whether `x` lies in the range (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        if self.or_zero && x == 0.0 {
            return true;
        }
        let above = if self.lo_open {
            x > self.lo
        } else {
            x >= self.lo
        };
        above && x <= self.hi
    }

    /// The range in words: "from 0.001 to 1e5 Hz", "above 0 and at most 1e4 m/s^2".
    pub fn describe(&self) -> String {
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let lo = if self.or_zero {
            format!("0, or from {}", short(self.lo))
        } else if self.lo_open {
            format!("above {}", short(self.lo))
        } else {
            format!("from {}", short(self.lo))
        };
        let to = if self.lo_open { "and at most" } else { "to" };
        format!("{lo} {to} {}{unit} ({})", short(self.hi), self.why)
    }
}

/// A bound in messages: `0.001`, `1e5`, `1e-6`.
fn short(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e5).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Driving frequency `f` [Hz].
pub const FREQUENCY: Range = Range::new(1e-3, false, 1e5, "Hz", "slow structures to ultrasound");
/// Displacement amplitude `A` [m].
pub const AMPLITUDE: Range = Range::new(1e-9, false, 10.0, "m", "a nanometre to ten metres");
/// Velocity amplitude `Aω` [m/s], however the amplitude is given: faster shaking would crush or
/// melt any grain, and no contact law here holds.
pub const VELOCITY_AMPLITUDE: Range =
    Range::new(1e-6, false, 1e3, "m/s", "faster impacts crush any grain");
/// Forcing acceleration `Γ = Aω²/g` [-].
pub const ACCELERATION: Range = Range::new(1e-6, false, 1e6, "", "a plain number Γ = A ω²/g");
/// Gravitational acceleration `g` [m/s²]; 0 in space.
pub const GRAVITY: Range = Range {
    or_zero: true,
    ..Range::new(
        1e-6,
        false,
        1e4,
        "m/s^2",
        "0 in space; from microgravity up to about 1000 g in a centrifuge",
    )
};
/// Modal mass `M` [kg].
pub const MODAL_MASS: Range = Range::new(1e-6, false, 1e9, "kg", "a milligram to a million tonnes");
/// Box length and height, and the bounds of a tuned box length [m].
pub const BOX_SIZE: Range = Range::new(1e-5, false, 100.0, "m", "ten micrometres to 100 m");
/// Grain radius `R` [m]: below a micrometre cohesion and the surrounding air dominate, which the
/// model leaves out.
pub const RADIUS: Range = Range::new(
    1e-6,
    false,
    1.0,
    "m",
    "below a micrometre cohesion and air take over",
);
/// Grain (or material) density [kg/m³].
pub const DENSITY: Range = Range::new(
    1.0,
    false,
    1e5,
    "kg/m^3",
    "aerogel to beyond osmium's 22 590 kg/m^3",
);
/// Elastic moduli `Y*`, `Y` [Pa].
pub const MODULUS: Range = Range::new(
    1.0,
    false,
    1e13,
    "Pa",
    "foam-soft to beyond diamond's 1.2e12 Pa",
);
/// Normal damping `γ_n = a Y*` [Pa s].
pub const NORMAL_DAMPING: Range = Range::new(0.0, false, 1e12, "Pa s", "0 for elastic grains");
/// Dissipation time `a` [s].
pub const DISSIPATION_TIME: Range = Range::new(
    0.0,
    false,
    1e-2,
    "s",
    "0 for elastic grains; 1e-5 s is very lossy",
);
/// Viscous shear rate `γ_S` [1/s].
pub const SHEAR_RATE: Range = Range::new(0.0, false, 1e9, "1/s", "0 for no viscous shear");
/// Coulomb friction `μ` [-].
pub const FRICTION: Range = Range::new(0.0, false, 10.0, "", "0 for frictionless grains");
/// Speeds of the run (`run.initial_speed`, a material's `restitution_speed`) [m/s].
pub const SPEED: Range = Range::new(0.0, false, 1e3, "m/s", "faster impacts crush any grain");
/// An explicit time step [s].
pub const TIME_STEP: Range = Range::new(1e-15, false, 1.0, "s", "from 1 fs to 1 s");
/// Wall-clock budgets [s].
pub const WALL_TIME: Range = Range::new(0.0, true, 3.2e7, "s", "at most about a year");
/// The softening factor `k` [-].
pub const SOFTENING: Range = Range::new(
    1.0,
    false,
    1e6,
    "",
    "1 = none; 10…1000 are usual for steel or glass",
);
/// Time steps per contact [-].
pub const STEPS_PER_CONTACT: Range = Range::new(
    crate::core::limits::MIN_STEPS_PER_CONTACT,
    false,
    1e4,
    "",
    "at least 20 for a stable contact; about 50 keep restitution errors at a few 1e-4",
);
/// The added mass over the modal mass [-].
pub const ADDED_MASS_RATIO: Range =
    Range::new(0.0, true, 100.0, "", "the grain mass over the modal mass");

/// Driving cycles of a run (`run.cycles_skip`, `run.cycles_avg`, `run.max_cycles`).
pub const MAX_CYCLES: u64 = 100_000_000;
/// Time steps of a run (`run.max_steps`): 1e13 steps are years of computing.
pub const MAX_STEPS: u64 = 10_000_000_000_000;
/// Columns or rows of the velocity-field grid.
pub const MAX_FIELD_CELLS_PER_SIDE: u64 = 10_000;
/// Simulations of the tuner (`tune.max_simulations`).
pub const MAX_SIMULATIONS: u64 = 100_000;

/// The range of a quantity field, by the last part of its path (`mechanism.frequency` →
/// `frequency`, `damper.grains.material.y_star` → `y_star`); `None` for a field with no range
/// of its own here.
pub fn of(field: &str) -> Option<&'static Range> {
    let key = field.rsplit('.').next().unwrap_or(field);
    Some(match key {
        "frequency" => &FREQUENCY,
        "amplitude" => &AMPLITUDE,
        "velocity_amplitude" => &VELOCITY_AMPLITUDE,
        "acceleration" => &ACCELERATION,
        "gravity" => &GRAVITY,
        "modal_mass" => &MODAL_MASS,
        "box_length" | "box_width" | "box_height" | "box_length_bounds" => &BOX_SIZE,
        "radius" => &RADIUS,
        "density" => &DENSITY,
        "y_star" | "youngs_modulus" => &MODULUS,
        "gamma_n" => &NORMAL_DAMPING,
        "a" => &DISSIPATION_TIME,
        "gamma_s" => &SHEAR_RATE,
        "mu" => &FRICTION,
        "initial_speed" | "restitution_speed" => &SPEED,
        "dt" => &TIME_STEP,
        "max_wall_time" => &WALL_TIME,
        "softening" => &SOFTENING,
        "steps_per_contact" => &STEPS_PER_CONTACT,
        "max_added_mass_ratio" => &ADDED_MASS_RATIO,
        _ => return None,
    })
}

/// The largest count a count field may hold, by the last part of its path.
pub fn count_max(field: &str) -> Option<u64> {
    let key = field.rsplit('.').next().unwrap_or(field);
    let key = key.split(' ').next().unwrap_or(key);
    Some(match key {
        "cycles_skip" | "cycles_avg" | "max_cycles" => MAX_CYCLES,
        "max_steps" => MAX_STEPS,
        "velocity_field" => MAX_FIELD_CELLS_PER_SIDE,
        "max_simulations" => MAX_SIMULATIONS,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_refuse_the_extremes_and_nan() {
        for r in [
            &FREQUENCY,
            &AMPLITUDE,
            &VELOCITY_AMPLITUDE,
            &GRAVITY,
            &RADIUS,
            &MODULUS,
        ] {
            assert!(!r.contains(1e308) && !r.contains(1e-300) || r.lo == 0.0);
            assert!(!r.contains(f64::NAN) && !r.contains(f64::INFINITY));
            assert!(!r.contains(-1.0));
        }
        assert!(GRAVITY.contains(0.0) && !WALL_TIME.contains(0.0));
        assert_eq!(
            FREQUENCY.describe(),
            "from 0.001 to 1e5 Hz (slow structures to ultrasound)"
        );
        assert!(!GRAVITY.contains(1e-300) && GRAVITY.contains(9.81));
        assert_eq!(of("damper.grains.material.y_star"), Some(&MODULUS));
        assert_eq!(of("mechanism.frequency"), Some(&FREQUENCY));
        assert_eq!(count_max("run.cycles_skip"), Some(MAX_CYCLES));
    }
}
