//! Command-line overrides: the one path by which a flag replaces a value of a design file.
//!
//! Every flag that changes a design (the operating point, the run, the fidelity, the softening,
//! and the quick point of `damper regime` without a file) is written into the raw spec before
//! validation, and remembered in [`Origins`], so that the one validation of [`super::validate`]
//! checks it like the file's value and its error names both the field and the flag
//! (`mechanism.frequency (from --frequency) = "-5": must be positive; …`).

use crate::config::error::{conflict, invalid, DesignError};
use std::fmt::Display;

use crate::config::fidelity::Fidelity;
use crate::config::ranges;
use crate::config::spec::{DesignSpec, MechanismSpec};
use crate::config::units::{
    number, parse_fraction, Acceleration, Frequency, Length, MemorySize, Quantity, QuantityKind,
    RawQuantity, Velocity,
};
use crate::config::validate::DEFAULT_GRAVITY;
use crate::physics::operating::{self, OperatingPoint};

/// Command-line flag names used in messages about overrides.
pub mod flags {
    /// Overrides `mechanism.frequency`.
    pub const FREQUENCY: &str = "--frequency";
    /// Overrides the amplitude form with `mechanism.amplitude`.
    pub const AMPLITUDE: &str = "--amplitude";
    /// Overrides the amplitude form with `mechanism.velocity_amplitude`.
    pub const VELOCITY_AMPLITUDE: &str = "--velocity-amplitude";
    /// Overrides `run.cycles_skip`.
    pub const CYCLES_SKIP: &str = "--cycles-skip";
    /// Overrides `run.cycles_avg`.
    pub const CYCLES_AVG: &str = "--cycles-avg";
    /// Overrides `run.seed`.
    pub const SEED: &str = "--seed";
    /// Overrides the grain count form with `damper.grains.count`.
    pub const GRAINS: &str = "--grains";
    /// Overrides `run.fidelity` (and with it `run.tolerance`, `run.steps_per_contact`).
    pub const FIDELITY: &str = "--fidelity";
    /// Overrides `run.tolerance`.
    pub const TOLERANCE: &str = "--tolerance";
    /// Overrides `damper.softening`.
    pub const SOFTENING: &str = "--softening";
    /// The box length of a quick point without a design file (`damper regime`).
    pub const BOX_LENGTH: &str = "--box-length";
    /// The grain radius of a quick point.
    pub const RADIUS: &str = "--radius";
    /// The gravity of a quick point.
    pub const GRAVITY: &str = "--gravity";
    /// Overrides `run.max_memory`.
    pub const MAX_MEMORY: &str = "--max-memory";
    /// Overrides `run.threads`.
    pub const THREADS: &str = "--threads";
}

/// Values given on the command line; each replaces the file's value (the amplitude ones replace
/// whichever amplitude form the file has, `grains` replaces a count or a fill fraction,
/// `fidelity` the file's fidelity, tolerance and steps per contact, then `tolerance` the
/// tolerance). Quantities are unit strings like those of the file (`"20 Hz"`, or a bare number in
/// SI), parsed once, by the validation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `--frequency` [Hz or unit string].
    pub frequency: Option<String>,
    /// `--amplitude` [m or unit string].
    pub amplitude: Option<String>,
    /// `--velocity-amplitude` [m/s or unit string].
    pub velocity_amplitude: Option<String>,
    /// `--cycles-skip`.
    pub cycles_skip: Option<usize>,
    /// `--cycles-avg`.
    pub cycles_avg: Option<usize>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--grains`.
    pub grains: Option<usize>,
    /// `--fidelity`: `draft`, `standard` or `final`.
    pub fidelity: Option<String>,
    /// `--tolerance`: a fraction (`0.05`) or a percentage (`5%`).
    pub tolerance: Option<String>,
    /// `--softening`: the factor `Y*` of grains and walls is divided by (≥ 1).
    pub softening: Option<f64>,
    /// `--box-length` of a quick point (no design file) [m or unit string].
    pub box_length: Option<String>,
    /// `--radius` of a quick point [m or unit string].
    pub radius: Option<String>,
    /// `--gravity` of a quick point [m/s² or unit string] (default 9.81 m/s²).
    pub gravity: Option<String>,
    /// `--max-memory`: the memory budget of a run (`"8 GiB"`, or bytes).
    pub max_memory: Option<String>,
    /// `--threads`: the threads each run steps on.
    pub threads: Option<u64>,
}

/// Which fields came from which flag, so that every check names both.
#[derive(Debug, Default)]
pub struct Origins {
    from_flag: Vec<(&'static str, &'static str)>,
}

impl Origins {
    fn record(&mut self, field: &'static str, flag: &'static str) {
        self.from_flag.push((field, flag));
    }

    /// The field's name in messages: `field (from --flag)` when a flag gave it.
    pub fn name(&self, field: &str) -> String {
        match self.from_flag.iter().find(|(f, _)| *f == field) {
            Some((_, flag)) => format!("{field} (from {flag})"),
            None => field.to_string(),
        }
    }

    /// SI value of a quantity that must be positive and finite.
    pub fn positive<K: QuantityKind>(
        &self,
        field: &str,
        q: &Quantity<K>,
    ) -> Result<f64, DesignError> {
        self.quantity_if(field, q, |x| x > 0.0, "must be positive")
    }

    /// SI value of a quantity that must be zero or positive, and finite.
    pub fn non_negative<K: QuantityKind>(
        &self,
        field: &str,
        q: &Quantity<K>,
    ) -> Result<f64, DesignError> {
        self.quantity_if(field, q, |x| x >= 0.0, "must not be negative")
    }

    /// SI value of a quantity that passes `ok` and its field's range; else `rule` and the
    /// quantity's allowed units name what is wrong.
    fn quantity_if<K: QuantityKind>(
        &self,
        field: &str,
        q: &Quantity<K>,
        ok: impl Fn(f64) -> bool,
        rule: &str,
    ) -> Result<f64, DesignError> {
        let name = self.name(field);
        let x = q.si(&name)?;
        if ok(x) {
            in_range(field, name, &q.raw, x)
        } else {
            Err(invalid(
                name,
                &q.raw,
                format!("{rule}; {}", K::KIND.allowed()),
            ))
        }
    }

    /// A plain number that must be finite and pass `ok`; `allowed` says what is allowed.
    pub fn finite_in(
        &self,
        field: &str,
        x: f64,
        ok: impl Fn(f64) -> bool,
        allowed: &str,
    ) -> Result<f64, DesignError> {
        if x.is_finite() && ok(x) {
            in_range(field, self.name(field), number(x), x)
        } else {
            Err(invalid(self.name(field), number(x), allowed))
        }
    }

    /// A count that must fit this machine's `usize` and the field's range
    /// ([`ranges::count_max`]).
    pub fn to_usize(&self, field: &str, n: u64) -> Result<usize, DesignError> {
        if let Some(max) = ranges::count_max(field).filter(|max| n > *max) {
            return Err(invalid(
                self.name(field),
                n,
                format!("at most {max:.0e} are allowed"),
            ));
        }
        usize::try_from(n).map_err(|_| invalid(self.name(field), n, "too large for this machine"))
    }
}

/// A whole number given on the command line as `text` for `field` (from `flag`): digits
/// (`1000`, `1_000`) or a whole number in e-notation (`1e9`). A negative number, a fraction or
/// anything else is refused, naming the field, the flag and what is allowed.
pub fn count_flag(field: &str, flag: &str, text: &str) -> Result<u64, DesignError> {
    let name = format!("{field} (from {flag})");
    let shown = format!("\"{text}\"");
    let t = text.trim().replace('_', "");
    if let Ok(n) = t.parse::<u64>() {
        return Ok(n);
    }
    let refuse = |why: &str| Err(invalid(name.clone(), &shown, why.to_string()));
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() && x < 0.0 => refuse("must not be negative: give a whole number"),
        Ok(x) if x.is_finite() && x.fract() != 0.0 => refuse("must be a whole number"),
        // Above 2^64 an f64 cannot say which whole number it is; the ranges refuse far earlier.
        Ok(x) if x.is_finite() && x < 1.8e19 => Ok(x as u64),
        Ok(_) => refuse("too large: give a whole number below 1.8e19"),
        Err(_) => refuse("give a whole number, such as 30, 1000 or 1e6"),
    }
}

/// `x` if it lies in the physical range of `field` ([`ranges::of`]); else the error names the
/// field (`name`, with its flag) and the value as written.
fn in_range(field: &str, name: String, raw: impl Display, x: f64) -> Result<f64, DesignError> {
    match ranges::of(field) {
        Some(r) if !r.contains(x) => Err(invalid(
            name,
            raw,
            format!("outside the range this tool accepts: {}", r.describe()),
        )),
        _ => Ok(x),
    }
}

impl Overrides {
    /// The overrides with the softening factor set (one design of a softening study).
    pub fn with_softening(&self, k: f64) -> Overrides {
        Overrides {
            softening: Some(k),
            ..self.clone()
        }
    }

    /// Writes the overrides into the raw spec and returns where each overridden field came from.
    /// Only the flags' forms are checked here (a preset name, a fraction); their ranges are
    /// checked by the validation, like the file's values.
    pub fn apply(&self, spec: &mut DesignSpec) -> Result<Origins, DesignError> {
        let mut origins = Origins::default();
        self.apply_point(&mut spec.mechanism, &mut origins)?;
        let r = &mut spec.run;
        if let Some(n) = self.cycles_skip {
            r.cycles_skip = Some(n as u64);
            origins.record("run.cycles_skip", flags::CYCLES_SKIP);
        }
        if let Some(n) = self.cycles_avg {
            r.cycles_avg = Some(n as u64);
            origins.record("run.cycles_avg", flags::CYCLES_AVG);
        }
        if let Some(seed) = self.seed {
            r.seed = Some(seed);
            origins.record("run.seed", flags::SEED);
        }
        if let Some(text) = &self.fidelity {
            let f = Fidelity::parse(text).map_err(|allowed| {
                invalid(
                    format!("run.fidelity (from {})", flags::FIDELITY),
                    format!("{text:?}"),
                    allowed,
                )
            })?;
            (r.fidelity, r.tolerance, r.steps_per_contact) = (Some(f), None, None);
            origins.record("run.fidelity", flags::FIDELITY);
        }
        if let Some(text) = &self.tolerance {
            let t = parse_fraction(text).map_err(|allowed| {
                invalid(
                    format!("run.tolerance (from {})", flags::TOLERANCE),
                    format!("{text:?}"),
                    allowed,
                )
            })?;
            r.tolerance = Some(t);
            origins.record("run.tolerance", flags::TOLERANCE);
        }
        if let Some(n) = self.grains {
            let g = &mut spec.damper.grains;
            (g.count, g.fill_fraction) = (Some(n as u64), None);
            origins.record("damper.grains.count", flags::GRAINS);
        }
        if let Some(text) = &self.max_memory {
            r.max_memory = Some(MemorySize(RawQuantity::Text(text.clone())));
            origins.record("run.max_memory", flags::MAX_MEMORY);
        }
        if let Some(n) = self.threads {
            r.threads = Some(n);
            origins.record("run.threads", flags::THREADS);
        }
        if let Some(k) = self.softening {
            spec.damper.softening = Some(k);
            origins.record("damper.softening", flags::SOFTENING);
        }
        Ok(origins)
    }

    /// The operating point's flags: the frequency and one amplitude form.
    fn apply_point(&self, m: &mut MechanismSpec, origins: &mut Origins) -> Result<(), DesignError> {
        if let Some(text) = &self.frequency {
            m.frequency = Frequency::from_flag(flags::FREQUENCY, text)?;
            origins.record("mechanism.frequency", flags::FREQUENCY);
        }
        if self.amplitude.is_some() && self.velocity_amplitude.is_some() {
            return Err(conflict(
                "command line",
                format!(
                    "give one of {} and {}, not both",
                    flags::AMPLITUDE,
                    flags::VELOCITY_AMPLITUDE
                ),
            ));
        }
        if let Some(text) = &self.amplitude {
            (m.amplitude, m.velocity_amplitude, m.acceleration) =
                (Some(Length::from_flag(flags::AMPLITUDE, text)?), None, None);
            origins.record("mechanism.amplitude", flags::AMPLITUDE);
        }
        if let Some(text) = &self.velocity_amplitude {
            (m.amplitude, m.velocity_amplitude, m.acceleration) = (
                None,
                Some(Velocity::from_flag(flags::VELOCITY_AMPLITUDE, text)?),
                None,
            );
            origins.record("mechanism.velocity_amplitude", flags::VELOCITY_AMPLITUDE);
        }
        Ok(())
    }

    /// The operating point of `damper regime` without a design file: `--frequency`, one
    /// amplitude form, `--box-length`, `--radius` and optionally `--gravity`, checked like the
    /// same fields of a file (each error names field and flag).
    pub fn quick_point(&self) -> Result<OperatingPoint, DesignError> {
        let missing: Vec<&str> = [
            (flags::FREQUENCY, self.frequency.is_none()),
            (
                "--amplitude or --velocity-amplitude",
                self.amplitude.is_none() && self.velocity_amplitude.is_none(),
            ),
            (flags::BOX_LENGTH, self.box_length.is_none()),
            (flags::RADIUS, self.radius.is_none()),
        ]
        .into_iter()
        .filter(|(_, m)| *m)
        .map(|(f, _)| f)
        .collect();
        if !missing.is_empty() {
            return Err(conflict(
                "command line",
                format!(
                    "give a design file, or a quick point with {} (missing: {})",
                    "--frequency, --amplitude (or --velocity-amplitude), --box-length and --radius",
                    missing.join(", ")
                ),
            ));
        }
        let mut m = MechanismSpec {
            frequency: Frequency::from_si(f64::NAN),
            amplitude: None,
            velocity_amplitude: None,
            acceleration: None,
            modal_mass: None,
            direction: None,
        };
        let mut origins = Origins::default();
        self.apply_point(&mut m, &mut origins)?;
        origins.record("damper.box_length", flags::BOX_LENGTH);
        origins.record("damper.grains.radius", flags::RADIUS);
        origins.record("gravity", flags::GRAVITY);
        let frequency = origins.positive("mechanism.frequency", &m.frequency)?;
        let amplitude = match (&m.amplitude, &m.velocity_amplitude) {
            (Some(a), _) => origins.positive("mechanism.amplitude", a)?,
            (None, Some(v)) => {
                origins.positive("mechanism.velocity_amplitude", v)? / operating::omega(frequency)
            }
            (None, None) => return Err(conflict("command line", "no amplitude")),
        };
        let text = |t: &Option<String>| t.clone().unwrap_or_default();
        let length = Length::from_flag(flags::BOX_LENGTH, &text(&self.box_length))?;
        let box_length = origins.positive("damper.box_length", &length)?;
        let radius_q = Length::from_flag(flags::RADIUS, &text(&self.radius))?;
        let radius = origins.positive("damper.grains.radius", &radius_q)?;
        let gravity = match &self.gravity {
            None => DEFAULT_GRAVITY,
            Some(g) => {
                let g = Acceleration::from_flag(flags::GRAVITY, g)?;
                origins.non_negative("gravity", &g)?
            }
        };
        if box_length <= 2.0 * radius {
            return Err(invalid(
                origins.name("damper.grains.radius"),
                &radius_q.raw,
                format!(
                    "grains of radius {radius} m ({} m across) do not fit a box of {} = {} \
                     ({box_length} m): give smaller grains or a longer box",
                    2.0 * radius,
                    origins.name("damper.box_length"),
                    length.raw
                ),
            ));
        }
        OperatingPoint::new(frequency, amplitude, box_length, radius, gravity)
            .map_err(|e| conflict("command line", e.to_string()))
    }
}
