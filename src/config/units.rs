//! Quantities with units, as written in design files and on the command line.
//!
//! A quantity is either a bare number, taken in the SI unit of its field, or a string: a number,
//! then a unit expression such as `"20 Hz"`, `"60 cm/s"`, `"7.5e7 dyn/cm^2"`, `"700 dyn s/cm^2"`
//! or `"30 s^-1"`. The expression is a product of base units, each with an optional integer
//! exponent `^n` (also `²`, `³`); factors are joined by spaces, `*` or `·`. One `/` is allowed:
//! every factor after it is in the denominator (`"dyn s/cm^2"` = dyn·s/cm²). `1` is a
//! dimensionless factor, for `"1/s"`.
//!
//! Parsing yields an SI factor and a dimension (exponents of mass, length, time); each field
//! expects one dimension ([`Kind`]), so `"6 mm"` is refused as a frequency. Nothing here panics
//! on user input and nothing is global.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserialize, Deserializer, Visitor};

/// Exponents of (mass, length, time) of a unit.
pub type Dim = [i32; 3];

const MASS: Dim = [1, 0, 0];
const LENGTH: Dim = [0, 1, 0];
const TIME: Dim = [0, 0, 1];
const PER_TIME: Dim = [0, 0, -1];
const NONE: Dim = [0, 0, 0];
const FORCE: Dim = [1, 1, -2];
const PRESSURE: Dim = [1, -1, -2];
const ENERGY: Dim = [1, 2, -2];
const POWER: Dim = [1, 2, -3];

/// The base units: name, SI factor, dimension. Names are case-sensitive (`mm` ≠ `Mm`).
const UNITS: &[(&str, f64, Dim)] = &[
    ("1", 1.0, NONE),
    // length
    ("m", 1.0, LENGTH),
    ("km", 1e3, LENGTH),
    ("cm", 1e-2, LENGTH),
    ("mm", 1e-3, LENGTH),
    ("um", 1e-6, LENGTH),
    ("µm", 1e-6, LENGTH), // micro sign U+00B5
    ("μm", 1e-6, LENGTH), // Greek mu U+03BC
    ("in", 0.0254, LENGTH),
    ("ft", 0.3048, LENGTH),
    // time
    ("s", 1.0, TIME),
    ("ms", 1e-3, TIME),
    ("us", 1e-6, TIME),
    ("µs", 1e-6, TIME),
    ("μs", 1e-6, TIME),
    ("min", 60.0, TIME),
    ("h", 3600.0, TIME),
    // frequency; rpm = revolutions per minute = 1/60 Hz
    ("Hz", 1.0, PER_TIME),
    ("kHz", 1e3, PER_TIME),
    ("rpm", 1.0 / 60.0, PER_TIME),
    // mass
    ("kg", 1.0, MASS),
    ("g", 1e-3, MASS),
    ("mg", 1e-6, MASS),
    // force
    ("N", 1.0, FORCE),
    ("kN", 1e3, FORCE),
    ("dyn", 1e-5, FORCE),
    // pressure; psi = lbf/in² = 4.4482216152605 N / 0.0254² m²
    ("Pa", 1.0, PRESSURE),
    ("kPa", 1e3, PRESSURE),
    ("MPa", 1e6, PRESSURE),
    ("GPa", 1e9, PRESSURE),
    ("psi", 6894.757293168361, PRESSURE),
    // energy, power
    ("J", 1.0, ENERGY),
    ("erg", 1e-7, ENERGY),
    ("W", 1.0, POWER),
];

/// What a field holds; fixes the dimension it accepts and the words of its error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// [m]
    Length,
    /// [Hz]
    Frequency,
    /// [m/s]
    Velocity,
    /// [m/s²]
    Acceleration,
    /// [Pa]
    Pressure,
    /// [kg/m³]
    Density,
    /// [kg]
    Mass,
    /// [s]
    Time,
    /// [Pa·s]
    Viscosity,
    /// [1/s], a rate that is not a frequency of motion (e.g. the shear rate γ_S).
    Rate,
    /// [N]
    Force,
    /// [-], a plain number.
    Dimensionless,
}

impl Kind {
    /// The dimension the field accepts.
    pub fn dim(self) -> Dim {
        match self {
            Kind::Length => LENGTH,
            Kind::Frequency | Kind::Rate => PER_TIME,
            Kind::Velocity => [0, 1, -1],
            Kind::Acceleration => [0, 1, -2],
            Kind::Pressure => PRESSURE,
            Kind::Density => [1, -3, 0],
            Kind::Mass => MASS,
            Kind::Time => TIME,
            Kind::Viscosity => [1, -1, -1],
            Kind::Force => FORCE,
            Kind::Dimensionless => NONE,
        }
    }

    /// The noun with its article, for messages ("a frequency").
    pub fn noun(self) -> &'static str {
        match self {
            Kind::Length => "a length",
            Kind::Frequency => "a frequency",
            Kind::Velocity => "a velocity",
            Kind::Acceleration => "an acceleration",
            Kind::Pressure => "a pressure",
            Kind::Density => "a density",
            Kind::Mass => "a mass",
            Kind::Time => "a time",
            Kind::Viscosity => "a viscosity",
            Kind::Rate => "a rate",
            Kind::Force => "a force",
            Kind::Dimensionless => "a plain number",
        }
    }

    /// The SI unit a bare number is read in.
    pub fn si_unit(self) -> &'static str {
        match self {
            Kind::Length => "m",
            Kind::Frequency => "Hz",
            Kind::Velocity => "m/s",
            Kind::Acceleration => "m/s^2",
            Kind::Pressure => "Pa",
            Kind::Density => "kg/m^3",
            Kind::Mass => "kg",
            Kind::Time => "s",
            Kind::Viscosity => "Pa s",
            Kind::Rate => "1/s",
            Kind::Force => "N",
            Kind::Dimensionless => "",
        }
    }

    /// What the field accepts, as the tail of an error message.
    pub fn allowed(self) -> String {
        let examples = match self {
            Kind::Length => "m, cm, mm, um, km, in, ft",
            Kind::Frequency => "Hz, kHz, 1/s, rpm",
            Kind::Velocity => "m/s, cm/s, mm/s, in/s",
            Kind::Acceleration => "m/s^2, cm/s^2",
            Kind::Pressure => "Pa, kPa, MPa, GPa, psi, N/m^2, dyn/cm^2",
            Kind::Density => "kg/m^3, g/cm^3",
            Kind::Mass => "kg, g, mg",
            Kind::Time => "s, ms, us, min, h",
            Kind::Viscosity => "Pa s, dyn s/cm^2, N s/m^2",
            Kind::Rate => "1/s, s^-1, Hz",
            Kind::Force => "N, kN, dyn",
            Kind::Dimensionless => return "a plain number takes no unit".to_string(),
        };
        format!(
            "{} takes {examples} or a bare number in {}",
            self.noun(),
            self.si_unit()
        )
    }
}

/// Why a quantity could not be read. The caller adds the field name (see [`QuantityError`]).
#[derive(Debug, Clone, PartialEq)]
pub enum UnitError {
    /// No number at the start.
    NoNumber,
    /// The number is NaN or infinite.
    NotFinite,
    /// A token that is no known unit.
    UnknownUnit(String),
    /// A malformed exponent or expression.
    Syntax(String),
    /// Known units, but the wrong dimension for the field.
    WrongDimension {
        /// The unit expression as written.
        unit: String,
        /// Its dimension.
        dim: Dim,
    },
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitError::NoNumber => write!(f, "no number at the start"),
            UnitError::NotFinite => write!(f, "not a finite number"),
            UnitError::UnknownUnit(u) => write!(f, "unknown unit \"{u}\""),
            UnitError::Syntax(s) => write!(f, "{s}"),
            UnitError::WrongDimension { unit, dim } => {
                write!(f, "\"{unit}\" is {}", describe_dim(*dim))
            }
        }
    }
}

/// A unit error tied to the field (or command-line flag) that held it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {error}; {allowed}")]
pub struct QuantityError {
    /// Field path (`mechanism.frequency`) or flag (`--frequency`).
    pub field: String,
    /// The value as written (quoted if it was a string).
    pub value: String,
    /// What went wrong.
    pub error: UnitError,
    /// What the field accepts.
    pub allowed: String,
}

fn describe_dim(dim: Dim) -> String {
    for kind in [
        Kind::Length,
        Kind::Frequency,
        Kind::Velocity,
        Kind::Acceleration,
        Kind::Pressure,
        Kind::Density,
        Kind::Mass,
        Kind::Time,
        Kind::Viscosity,
        Kind::Dimensionless,
    ] {
        if kind.dim() == dim {
            return kind.noun().to_string();
        }
    }
    let named = [("kg", dim[0]), ("m", dim[1]), ("s", dim[2])];
    let parts: Vec<String> = named
        .iter()
        .filter(|(_, e)| *e != 0)
        .map(|(u, e)| {
            if *e == 1 {
                u.to_string()
            } else {
                format!("{u}^{e}")
            }
        })
        .collect();
    format!("of dimension {}", parts.join(" "))
}

/// A parsed unit expression: value in SI = number × `factor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    /// SI factor.
    pub factor: f64,
    /// Exponents of (mass, length, time).
    pub dim: Dim,
}

/// Largest exponent of a unit factor (`m^12`): beyond it a unit is a typing error, and its
/// factor would overflow.
const MAX_EXPONENT: u32 = 12;
/// Longest number accepted in a quantity string.
const MAX_NUMBER_CHARS: usize = 64;
/// Longest echo of a value in a message.
pub const MAX_ECHO_CHARS: usize = 60;

/// A number as a message echoes it: `20`, `0.5`, and `1e-300` or `1e308` in e-notation (not
/// 300 zeros).
pub fn number(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `text` as a message echoes it: a number spelled out in more than 24 characters (as Rust
/// prints `1e-300` in full) in e-notation; anything else, exact integers included, as it is.
pub fn short_number(text: &str) -> String {
    match text.parse::<f64>() {
        Ok(x) if text.len() > 24 => number(x),
        _ => text.to_string(),
    }
}

/// `text`, cut to `max` characters with "…" and the count of the rest: long inputs are echoed
/// short in messages.
pub fn cut(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        None => text.to_string(),
        Some((i, _)) => format!(
            "{}… ({} more characters)",
            &text[..i],
            text[i..].chars().count()
        ),
    }
}

/// Parses a unit expression (`"dyn s/cm^2"`, `"1/s"`, `"s^-1"`); an empty string is
/// dimensionless.
pub fn parse_unit(expr: &str) -> Result<Unit, UnitError> {
    let expr = expr.replace('²', "^2").replace('³', "^3").replace('·', "*");
    let mut unit = Unit {
        factor: 1.0,
        dim: NONE,
    };
    let mut parts = expr.splitn(3, '/');
    let numerator = parts.next().unwrap_or("");
    let denominator = parts.next();
    if parts.next().is_some() {
        return Err(UnitError::Syntax(
            "more than one '/' (every factor after the first '/' is already in the denominator)"
                .to_string(),
        ));
    }
    for (side, sign) in [(Some(numerator), 1), (denominator, -1)] {
        let Some(side) = side else { continue };
        let mut count = 0;
        for token in side
            .split(|c: char| c.is_whitespace() || c == '*')
            .filter(|t| !t.is_empty())
        {
            count += 1;
            let (name, exp) = match token.split_once('^') {
                Some((name, exp)) => {
                    let exp: i32 = exp
                        .parse()
                        .ok()
                        .filter(|e: &i32| e.unsigned_abs() <= MAX_EXPONENT)
                        .ok_or_else(|| {
                            UnitError::Syntax(format!(
                                "bad exponent \"{}\" in \"{}\" (give a whole number from -{MAX_EXPONENT} to {MAX_EXPONENT})",
                                cut(exp, 20),
                                cut(token, 40)
                            ))
                        })?;
                    (name, exp)
                }
                None => (token, 1),
            };
            let Some(&(_, factor, dim)) = UNITS.iter().find(|(n, _, _)| *n == name) else {
                return Err(UnitError::UnknownUnit(cut(name, 40)));
            };
            let e = exp * sign;
            unit.factor *= factor.powi(e);
            for (u, d) in unit.dim.iter_mut().zip(dim) {
                *u += d * e;
            }
        }
        if sign < 0 && count == 0 {
            return Err(UnitError::Syntax("nothing after '/'".to_string()));
        }
    }
    Ok(unit)
}

/// Splits `"7.5e7 dyn/cm^2"` into the number and the unit text: the longest leading run of
/// number characters that parses as a float.
fn split_number(text: &str) -> Result<(f64, &str), UnitError> {
    let text = text.trim();
    let end = text
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '+' | '-' | 'e' | 'E' | '_')))
        .map_or(text.len(), |(i, _)| i);
    // Each cut below parses afresh: a long run of digits would take quadratic time.
    if end > MAX_NUMBER_CHARS {
        return Err(UnitError::Syntax(format!(
            "a number of {end} characters (at most {MAX_NUMBER_CHARS})"
        )));
    }
    for cut in (1..=end).rev() {
        if let Ok(x) = text[..cut].replace('_', "").parse::<f64>() {
            return Ok((x, text[cut..].trim()));
        }
    }
    Err(UnitError::NoNumber)
}

/// Parses a quantity string for a field of the given kind; returns the SI value.
/// A string without a unit is read in the SI unit of the kind.
pub fn parse_quantity(text: &str, kind: Kind) -> Result<f64, UnitError> {
    let (number, unit_text) = split_number(text)?;
    if !number.is_finite() {
        return Err(UnitError::NotFinite);
    }
    if unit_text.is_empty() {
        return Ok(number);
    }
    let unit = parse_unit(unit_text)?;
    // "20 Hz" as a rate and "30 1/s" as a frequency are the same dimension: both fine.
    if unit.dim != kind.dim() {
        return Err(UnitError::WrongDimension {
            unit: cut(unit_text, 40),
            dim: unit.dim,
        });
    }
    let si = number * unit.factor;
    if si.is_finite() {
        Ok(si)
    } else {
        Err(UnitError::NotFinite)
    }
}

/// Parses a command-line value for `flag` (e.g. `"--frequency"`); the error names the flag.
pub fn parse_cli_quantity(flag: &str, text: &str, kind: Kind) -> Result<f64, QuantityError> {
    parse_quantity(text, kind).map_err(|error| QuantityError {
        field: flag.to_string(),
        value: format!("\"{}\"", cut(text, MAX_ECHO_CHARS)),
        error,
        allowed: kind.allowed(),
    })
}

/// Parses a fraction written as `0.05`, `5%` or `5 %`; it must lie in (0, 1). The error says
/// what is allowed (the caller names the flag or field).
pub fn parse_fraction(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let (num, scale) = match t.strip_suffix('%') {
        Some(n) => (n.trim(), 0.01),
        None => (t, 1.0),
    };
    let v: f64 = num
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| "give a fraction (0.05) or a percentage (5%)".to_string())?;
    let v = v * scale;
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err("must lie between 0 and 100 %".to_string())
    }
}

/// Memory units: name, bytes.
const MEMORY_UNITS: &[(&str, f64)] = &[
    ("B", 1.0),
    ("kB", 1e3),
    ("MB", 1e6),
    ("GB", 1e9),
    ("TB", 1e12),
    ("KiB", 1024.0),
    ("MiB", 1048576.0),
    ("GiB", 1073741824.0),
    ("TiB", 1099511627776.0),
];

/// Smallest and largest memory budget [bytes]: 1 MiB to 1 TiB.
pub const MEMORY_RANGE: (f64, f64) = (1048576.0, 1099511627776.0);

/// A memory size as written: a number of bytes or a string such as `"4 GiB"` (B, kB, MB, GB,
/// TB, KiB, MiB, GiB, TiB).
#[derive(Debug, Clone, PartialEq)]
pub struct MemorySize(pub RawQuantity);

impl MemorySize {
    /// The size in bytes, within [`MEMORY_RANGE`]; the error names `field`.
    pub fn bytes(&self, field: &str) -> Result<f64, QuantityError> {
        let allowed =
            "a memory size takes B, kB, MB, GB, KiB, MiB, GiB, TiB (\"4 GiB\") or a bare \
                       number of bytes, from 1 MiB to 1 TiB"
                .to_string();
        let err = |error| QuantityError {
            field: field.to_string(),
            value: self.0.to_string(),
            error,
            allowed: allowed.clone(),
        };
        let x = match &self.0 {
            RawQuantity::Number(x) => *x,
            RawQuantity::Parsed { si, .. } => *si,
            RawQuantity::Text(s) => {
                let (number, unit) = split_number(s).map_err(err)?;
                let factor = if unit.is_empty() {
                    1.0
                } else {
                    MEMORY_UNITS
                        .iter()
                        .find(|(n, _)| *n == unit)
                        .map(|(_, f)| *f)
                        .ok_or_else(|| err(UnitError::UnknownUnit(cut(unit, 40))))?
                };
                number * factor
            }
        };
        if !x.is_finite() {
            return Err(err(UnitError::NotFinite));
        }
        if !(MEMORY_RANGE.0..=MEMORY_RANGE.1).contains(&x) {
            return Err(err(UnitError::Syntax("outside the range".into())));
        }
        Ok(x)
    }
}

impl<'de> Deserialize<'de> for MemorySize {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = MemorySize;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "a memory size: a number of bytes or a string such as \"4 GiB\""
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<MemorySize, E> {
                Ok(MemorySize(RawQuantity::Number(v)))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<MemorySize, E> {
                Ok(MemorySize(RawQuantity::Number(v as f64)))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<MemorySize, E> {
                Ok(MemorySize(RawQuantity::Number(v as f64)))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MemorySize, E> {
                Ok(MemorySize(RawQuantity::Text(v.to_string())))
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// A quantity as written in a file: a bare number (SI) or a string with a unit. Kept raw until
/// validation, so that an error can name the field that held it.
#[derive(Debug, Clone, PartialEq)]
pub enum RawQuantity {
    /// A bare number, in the SI unit of the field.
    Number(f64),
    /// A string such as `"20 Hz"`.
    Text(String),
    /// A string already parsed (a command-line value, checked when it was given): the text as
    /// written and its SI value.
    Parsed {
        /// As written.
        text: String,
        /// In SI.
        si: f64,
    },
}

impl fmt::Display for RawQuantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RawQuantity::Number(x) => write!(f, "{}", number(*x)),
            RawQuantity::Text(s) | RawQuantity::Parsed { text: s, .. } => {
                write!(f, "\"{}\"", cut(s, MAX_ECHO_CHARS))
            }
        }
    }
}

/// Marker of the kind a [`Quantity`] holds.
pub trait QuantityKind {
    /// The kind.
    const KIND: Kind;
}

macro_rules! kinds {
    ($($marker:ident => $alias:ident, $kind:ident, $doc:literal;)*) => {$(
        #[doc = concat!("Marker: ", $doc)]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $marker;
        impl QuantityKind for $marker {
            const KIND: Kind = Kind::$kind;
        }
        #[doc = concat!($doc, ", from a bare number or a unit string")]
        pub type $alias = Quantity<$marker>;
    )*};
}

kinds! {
    LengthKind => Length, Length, "a length [m]";
    FrequencyKind => Frequency, Frequency, "a frequency [Hz]";
    VelocityKind => Velocity, Velocity, "a velocity [m/s]";
    AccelerationKind => Acceleration, Acceleration, "an acceleration [m/s²]";
    PressureKind => Pressure, Pressure, "a pressure [Pa]";
    DensityKind => Density, Density, "a density [kg/m³]";
    MassKind => Mass, Mass, "a mass [kg]";
    TimeKind => Time, Time, "a time [s]";
    ViscosityKind => Viscosity, Viscosity, "a viscosity [Pa·s]";
    RateKind => Rate, Rate, "a rate [1/s]";
    ForceKind => Force, Force, "a force [N]";
}

/// A typed quantity of a design file. Deserializes from a number or a string; the unit is
/// checked by [`Quantity::si`], which knows the field name for the message.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity<K> {
    /// The value as written.
    pub raw: RawQuantity,
    _kind: PhantomData<K>,
}

impl<K: QuantityKind> Quantity<K> {
    /// A quantity given in SI (defaults, command-line overrides already parsed).
    pub fn from_si(value: f64) -> Self {
        Quantity {
            raw: RawQuantity::Number(value),
            _kind: PhantomData,
        }
    }

    /// A quantity given as text, e.g. `"20 Hz"`.
    pub fn from_text(text: impl Into<String>) -> Self {
        Quantity {
            raw: RawQuantity::Text(text.into()),
            _kind: PhantomData,
        }
    }

    /// A command-line value for `flag`, parsed once, now: a unit error names the flag.
    pub fn from_flag(flag: &str, text: &str) -> Result<Self, QuantityError> {
        let si = parse_cli_quantity(flag, text, K::KIND)?;
        Ok(Quantity {
            raw: RawQuantity::Parsed {
                text: text.to_string(),
                si,
            },
            _kind: PhantomData,
        })
    }

    /// The kind of the quantity.
    pub fn kind(&self) -> Kind {
        K::KIND
    }

    /// The SI value; the error names `field`. Only the unit is checked here, not the range.
    pub fn si(&self, field: &str) -> Result<f64, QuantityError> {
        let err = |error| QuantityError {
            field: field.to_string(),
            value: self.raw.to_string(),
            error,
            allowed: K::KIND.allowed(),
        };
        match &self.raw {
            RawQuantity::Number(x) if x.is_finite() => Ok(*x),
            RawQuantity::Number(_) => Err(err(UnitError::NotFinite)),
            RawQuantity::Text(s) => parse_quantity(s, K::KIND).map_err(err),
            RawQuantity::Parsed { si, .. } => Ok(*si),
        }
    }
}

impl<'de, K: QuantityKind> Deserialize<'de> for Quantity<K> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V<K>(PhantomData<K>);
        impl<K: QuantityKind> Visitor<'_> for V<K> {
            type Value = Quantity<K>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(
                    f,
                    "{}: a number (in {}) or a string with a unit",
                    K::KIND.noun(),
                    K::KIND.si_unit()
                )
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                Ok(Quantity::from_si(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                Ok(Quantity::from_si(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                Ok(Quantity::from_si(v as f64))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                Ok(Quantity::from_text(v))
            }
        }
        deserializer.deserialize_any(V(PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_compound_units() {
        let p = |s, k| parse_quantity(s, k).unwrap();
        assert!((p("7.5e7 dyn/cm^2", Kind::Pressure) - 7.5e6).abs() < 1e-6);
        assert!((p("700 dyn s/cm^2", Kind::Viscosity) - 70.0).abs() < 1e-9);
        assert!((p("30 s^-1", Kind::Rate) - 30.0).abs() < 1e-12);
        assert!((p("30 1/s", Kind::Rate) - 30.0).abs() < 1e-12);
    }

    #[test]
    fn unknown_unit_is_named() {
        let e = parse_quantity("20furlongs", Kind::Frequency).unwrap_err();
        assert_eq!(e, UnitError::UnknownUnit("furlongs".into()));
        assert!(matches!(
            parse_quantity("6 mm", Kind::Frequency),
            Err(UnitError::WrongDimension { .. })
        ));
        assert!(matches!(
            parse_quantity("Hz", Kind::Frequency),
            Err(UnitError::NoNumber)
        ));
        assert!(matches!(
            parse_quantity("5 m/s/s", Kind::Acceleration),
            Err(UnitError::Syntax(_))
        ));
    }
}
