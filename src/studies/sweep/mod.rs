//! Sweeps over frequency and velocity amplitude on a base design, with the paper's two protocols
//! (physics.md §3): *fast cooling* (every point from the same random initial state) and *slow
//! cooling* (one chain per frequency, amplitudes descending, each point continuing from the
//! previous point's final state).
//!
//! A sweep file (TOML, unknown keys refused) names a base design and the grid:
//!
//! ```toml
//! base = "../paper.toml"                 # relative to the sweep file
//! protocol = "slow"                      # "fast" or "slow"
//! frequencies = [5, 10, "20 Hz"]         # Hz, or unit strings
//! velocity_amplitude = { from = "3000 cm/s", to = "10 cm/s", factor = 1.2 }
//! # or: velocity_amplitudes = ["10 cm/s", 0.5, "6 m/s"]
//! output = "paper-slow.jsonl"            # optional, relative to the sweep file
//! [overrides]                            # optional, replace the base design's values
//! grains = 150
//! box_length = "15 cm"
//! box_height = "30 cm"                 # or "open"
//! cycles_skip = 10
//! cycles_avg = 10
//! seed = 1
//! steps_per_contact = 50
//! velocity_field = [20, 10]
//! ```
//!
//! Results are JSON lines ([`PointRecord`]), one per finished point, appended as each point
//! finishes, so that an interrupted sweep resumes. Slow-cooling chains also keep the exact final
//! state of their last finished point in a side directory (`<output>.states/`), so that a chain
//! resumes from where it stopped; without a matching state file a chain replays its finished
//! points (without writing their lines again) to rebuild the state.

// `!(x > 0.0)` on purpose: it also refuses NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::HashMap;
use std::fmt::{self, Write as _};
use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::design::Design;
use crate::config::units::{Frequency, Length, QuantityError, Velocity};
use crate::config::{parse_design, DesignError, Overrides};
use crate::core::math::Vec2;
use crate::core::observe::VelocityField;
use crate::core::particles::Particles;
use crate::core::scene::Scene;
use crate::run::{self, Figures, Progress, SeedErrors};

/// The version of the tool, written into every results line.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Relative tolerance when matching a results line to a grid point (JSON round trips of floats
/// may differ in the last digit).
const KEY_TOLERANCE: f64 = 1e-9;

/// The cooling protocol (physics.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// Every point starts from the same random initial state (the base design's seed).
    Fast,
    /// One chain per frequency; amplitudes descending; each point starts from the previous
    /// point's final state.
    Slow,
}

impl Protocol {
    /// The name as written in a sweep file.
    pub fn as_str(self) -> &'static str {
        match self {
            Protocol::Fast => "fast",
            Protocol::Slow => "slow",
        }
    }
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

// ---------------------------------------------------------------------------------------------
// The sweep file
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepSpec {
    base: PathBuf,
    protocol: Protocol,
    frequencies: Vec<Frequency>,
    velocity_amplitudes: Option<Vec<Velocity>>,
    velocity_amplitude: Option<RangeSpec>,
    #[serde(default)]
    overrides: OverridesSpec,
    output: Option<PathBuf>,
    /// Seeds of every point (fast cooling): an ensemble of independent initial beds.
    seeds: Option<u64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSpec {
    from: Velocity,
    to: Velocity,
    factor: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct OverridesSpec {
    grains: Option<u64>,
    box_length: Option<Length>,
    box_height: Option<crate::config::spec::BoxHeight>,
    cycles_skip: Option<u64>,
    cycles_avg: Option<u64>,
    seed: Option<u64>,
    steps_per_contact: Option<f64>,
    velocity_field: Option<[u64; 2]>,
}

/// Values of the sweep's `[overrides]`, replacing the base design's (SI).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepOverrides {
    /// `damper.grains.count` (replaces a count or a fill fraction).
    pub grains: Option<u64>,
    /// `damper.box_length` [m].
    pub box_length: Option<f64>,
    /// `damper.box_height` [m]: `Some(None)` for an open top.
    pub box_height: Option<Option<f64>>,
    /// `run.cycles_skip`.
    pub cycles_skip: Option<u64>,
    /// `run.cycles_avg`.
    pub cycles_avg: Option<u64>,
    /// `run.seed`.
    pub seed: Option<u64>,
    /// `run.steps_per_contact`.
    pub steps_per_contact: Option<f64>,
    /// `run.velocity_field` (columns, rows).
    pub velocity_field: Option<(u64, u64)>,
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Name (the sweep file's stem), written into every results line.
    pub name: String,
    /// The base design file, resolved against the sweep file's folder.
    pub base: PathBuf,
    /// The protocol.
    pub protocol: Protocol,
    /// Frequencies [Hz], ascending, distinct.
    pub frequencies: Vec<f64>,
    /// Velocity amplitudes `Aω` [m/s], descending, distinct.
    pub velocity_amplitudes: Vec<f64>,
    /// The sweep's overrides of the base design.
    pub overrides: SweepOverrides,
    /// Default results file (the sweep's `output`, or `<stem>.jsonl` next to the sweep file).
    pub output: PathBuf,
    /// Every point, ordered by frequency (ascending), then amplitude (descending).
    pub points: Vec<Point>,
    /// Seeds of every point (1: one run; more: an ensemble, fast cooling only).
    pub seeds: usize,
}

/// One point of the grid with its design.
#[derive(Debug, Clone)]
pub struct Point {
    /// Position in [`Sweep::points`].
    pub index: usize,
    /// Index of its frequency (its slow-cooling chain).
    pub chain: usize,
    /// Frequency [Hz].
    pub frequency: f64,
    /// Velocity amplitude `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// The base design at this point.
    pub design: Design,
    /// Fingerprint of the design (FNV-1a of its resolved TOML), so that a results file written
    /// with other settings is not mistaken for this sweep's.
    pub design_hash: String,
}

impl Point {
    /// The seed of the random initial state.
    pub fn seed(&self) -> u64 {
        self.design.run.seed
    }
}

/// Why a sweep could not be loaded, run or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown or missing key, a wrong type (the toml crate's message).
    #[error("{file}: {message}")]
    Toml {
        /// The sweep file.
        file: String,
        /// The message, with line and allowed keys.
        message: String,
    },
    /// A unit string that does not parse or has the wrong dimension.
    #[error("{file}: {source}")]
    Unit {
        /// The sweep file.
        file: String,
        /// The error, naming the field.
        source: Box<QuantityError>,
    },
    /// A value out of range, or keys that exclude each other.
    #[error("{file}: {field}: {reason}")]
    Invalid {
        /// The sweep file.
        file: String,
        /// The field.
        field: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// The base design (with the sweep's values) does not validate.
    #[error("{file}: base design {}{context}: {source}", base.display())]
    Base {
        /// The sweep file.
        file: String,
        /// The base design.
        base: PathBuf,
        /// At which point, with which overrides.
        context: String,
        /// The design error.
        source: Box<DesignError>,
    },
    /// A results file that does not belong to this sweep or is corrupt.
    #[error("{}: {reason}", path.display())]
    Results {
        /// The results file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A bad `--shard`.
    #[error("--shard {text}: {reason}")]
    Shard {
        /// As given.
        text: String,
        /// What is allowed.
        reason: String,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Reads and validates a sweep file: the grid, the overrides, and the base design at every point.
pub fn load_sweep(path: &Path) -> Result<Sweep, SweepError> {
    load_sweep_with(path, &Overrides::default())
}

/// [`load_sweep`] with the command line's overrides (fidelity, tolerance), applied to every
/// point's design like the design file's own values (the design fingerprints follow).
pub fn load_sweep_with(path: &Path, cli: &Overrides) -> Result<Sweep, SweepError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    parse_sweep(&text, path, cli)
}

/// Validates a sweep given as text; `path` is where it lives (relative paths in it are resolved
/// against its folder; its stem names the sweep). The base design is read from disk.
pub fn parse_sweep(text: &str, path: &Path, cli: &Overrides) -> Result<Sweep, SweepError> {
    let file = path.display().to_string();
    let invalid = |field: &str, reason: String| SweepError::Invalid {
        file: file.clone(),
        field: field.to_string(),
        reason,
    };
    let spec: SweepSpec = toml::from_str(text).map_err(|e| SweepError::Toml {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let unit = |e: QuantityError| SweepError::Unit {
        file: file.clone(),
        source: Box::new(e),
    };
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let name = path
        .file_stem()
        .map_or_else(|| "sweep".to_string(), |s| s.to_string_lossy().into_owned());

    // Frequencies: positive, distinct, sorted ascending.
    if spec.frequencies.is_empty() {
        return Err(invalid(
            "frequencies",
            "give at least one frequency, e.g. [5, 10, \"20 Hz\"]".into(),
        ));
    }
    let mut frequencies = Vec::new();
    for (i, q) in spec.frequencies.iter().enumerate() {
        let field = format!("frequencies[{i}]");
        let f = q.si(&field).map_err(unit)?;
        if !(f > 0.0) {
            return Err(invalid(
                &field,
                format!("{} is not positive; a frequency must be > 0 Hz", q.raw),
            ));
        }
        frequencies.push(f);
    }
    sort_distinct(&mut frequencies, false).map_err(|x| {
        invalid(
            "frequencies",
            format!("{x} Hz is listed twice; give each frequency once"),
        )
    })?;

    // Velocity amplitudes: a list or a geometric range, exactly one.
    let mut amplitudes = match (&spec.velocity_amplitudes, &spec.velocity_amplitude) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(invalid(
                "velocity_amplitudes / velocity_amplitude",
                "give exactly one: a list `velocity_amplitudes = [\"10 cm/s\", ...]` or a range \
                 `velocity_amplitude = { from = \"3000 cm/s\", to = \"10 cm/s\", factor = 1.2 }`"
                    .into(),
            ))
        }
        (Some(list), None) => {
            if list.is_empty() {
                return Err(invalid(
                    "velocity_amplitudes",
                    "give at least one velocity amplitude".into(),
                ));
            }
            let mut v = Vec::new();
            for (i, q) in list.iter().enumerate() {
                let field = format!("velocity_amplitudes[{i}]");
                let x = q.si(&field).map_err(unit)?;
                if !(x > 0.0) {
                    return Err(invalid(
                        &field,
                        format!("{} is not positive; Aω must be > 0", q.raw),
                    ));
                }
                v.push(x);
            }
            v
        }
        (None, Some(r)) => {
            let from = r.from.si("velocity_amplitude.from").map_err(unit)?;
            let to = r.to.si("velocity_amplitude.to").map_err(unit)?;
            for (field, q, x) in [
                ("velocity_amplitude.from", &r.from, from),
                ("velocity_amplitude.to", &r.to, to),
            ] {
                if !(x > 0.0) {
                    return Err(invalid(
                        field,
                        format!("{} is not positive; Aω must be > 0", q.raw),
                    ));
                }
            }
            if !(r.factor.is_finite() && r.factor > 1.0) {
                return Err(invalid(
                    "velocity_amplitude.factor",
                    format!("{} is not allowed; the factor between neighbouring amplitudes must be > 1 (the paper: 1.2)", r.factor),
                ));
            }
            geometric(from, to, r.factor).map_err(|n| {
                invalid("velocity_amplitude", format!("{n} amplitudes from {from} to {to} m/s by {}: more than 10000; give a larger factor", r.factor))
            })?
        }
    };
    let amplitude_field = if spec.velocity_amplitudes.is_some() {
        "velocity_amplitudes"
    } else {
        "velocity_amplitude"
    };
    sort_distinct(&mut amplitudes, true).map_err(|x| {
        invalid(
            amplitude_field,
            format!("{x} m/s is listed twice; give each amplitude once"),
        )
    })?;

    // Overrides.
    let o = &spec.overrides;
    let box_length = match &o.box_length {
        Some(q) => {
            let x = q.si("overrides.box_length").map_err(unit)?;
            if !(x > 0.0) {
                return Err(invalid(
                    "overrides.box_length",
                    format!("{} is not positive; give a length > 0", q.raw),
                ));
            }
            Some(x)
        }
        None => None,
    };
    let box_height = match &o.box_height {
        None => None,
        Some(crate::config::spec::BoxHeight::Open) => Some(None),
        Some(crate::config::spec::BoxHeight::Closed(q)) => {
            let x = q.si("overrides.box_height").map_err(unit)?;
            if !(x > 0.0) {
                return Err(invalid(
                    "overrides.box_height",
                    format!("{} is not positive; give a length > 0 or \"open\"", q.raw),
                ));
            }
            Some(Some(x))
        }
    };
    if o.grains == Some(0) {
        return Err(invalid(
            "overrides.grains",
            "0 grains: give at least 1".into(),
        ));
    }
    let overrides = SweepOverrides {
        grains: o.grains,
        box_length,
        box_height,
        cycles_skip: o.cycles_skip,
        cycles_avg: o.cycles_avg,
        seed: o.seed,
        steps_per_contact: o.steps_per_contact,
        velocity_field: o.velocity_field.map(|[c, r]| (c, r)),
    };

    let output = match &spec.output {
        Some(p) if p.as_os_str().is_empty() => {
            return Err(invalid(
                "output",
                "give a file path, or leave it out for <sweep name>.jsonl".into(),
            ))
        }
        Some(p) => dir.join(p),
        None => dir.join(format!("{name}.jsonl")),
    };

    // The base design at every point: validated now, once.
    let base = dir.join(&spec.base);
    let base_text = std::fs::read_to_string(&base).map_err(|source| SweepError::Invalid {
        file: file.clone(),
        field: "base".into(),
        reason: format!(
            "cannot read the base design {}: {source} (the path is relative to the sweep file)",
            base.display()
        ),
    })?;
    let base_value: toml::Table = toml::from_str(&base_text).map_err(|e| SweepError::Base {
        file: file.clone(),
        base: base.clone(),
        context: String::new(),
        source: Box::new(DesignError::Toml {
            file: base.display().to_string(),
            message: e.to_string(),
        }),
    })?;
    let base_name = base.file_stem().map_or_else(
        || "design".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let mut points = Vec::new();
    for (chain, &f) in frequencies.iter().enumerate() {
        for &v in &amplitudes {
            let text = point_design_text(&base_value, &overrides, f, v);
            let design =
                parse_design(&text, &base_name, cli).map_err(|source| SweepError::Base {
                    file: file.clone(),
                    base: base.clone(),
                    context: format!(" with the sweep's [overrides] at f = {f} Hz, Aω = {v} m/s"),
                    source: Box::new(source),
                })?;
            let design_hash = format!("{:016x}", fnv1a(design.to_resolved_toml().as_bytes()));
            points.push(Point {
                index: points.len(),
                chain,
                frequency: f,
                velocity_amplitude: v,
                design,
                design_hash,
            });
        }
    }
    Ok(Sweep {
        name,
        base,
        protocol: spec.protocol,
        frequencies,
        velocity_amplitudes: amplitudes,
        overrides,
        output,
        points,
        seeds: 1,
    })
    .and_then(|sw| sw.with_seeds(spec.seeds.unwrap_or(1) as usize, &file, "seeds"))
}

/// Sorts ascending (or descending) and refuses duplicates (returns the duplicate).
fn sort_distinct(v: &mut [f64], descending: bool) -> Result<(), f64> {
    v.sort_by(|a, b| {
        if descending {
            b.total_cmp(a)
        } else {
            a.total_cmp(b)
        }
    });
    for w in v.windows(2) {
        if same(w[0], w[1]) {
            return Err(w[0]);
        }
    }
    Ok(())
}

/// `from, from/q, from/q², …` down to `to` (or up, multiplying, if `to > from`); `to` is included
/// when the grid lands on it within 1e-9. Err(count) if absurdly long.
fn geometric(from: f64, to: f64, factor: f64) -> Result<Vec<f64>, usize> {
    let n = ((from / to).ln().abs() / factor.ln() + 1e-9).floor() as usize + 1;
    if n > 10_000 {
        return Err(n);
    }
    let step = if to < from { 1.0 / factor } else { factor };
    Ok((0..n).map(|k| from * step.powi(k as i32)).collect())
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= KEY_TOLERANCE * a.abs().max(b.abs())
}

/// FNV-1a, 64 bit: a stable fingerprint (std's hasher may change between releases).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The base design's TOML with the sweep's overrides and the point's frequency and `Aω`.
fn point_design_text(base: &toml::Table, o: &SweepOverrides, f: f64, v: f64) -> String {
    use toml::Value;
    let mut t = base.clone();
    fn section<'a>(t: &'a mut toml::Table, path: &[&str]) -> &'a mut toml::Table {
        let mut cur = t;
        for key in path {
            let entry = cur
                .entry(key.to_string())
                .or_insert_with(|| Value::Table(toml::Table::new()));
            if !entry.is_table() {
                *entry = Value::Table(toml::Table::new());
            }
            cur = entry.as_table_mut().expect("just made a table");
        }
        cur
    }
    let m = section(&mut t, &["mechanism"]);
    m.insert("frequency".into(), Value::Float(f));
    m.remove("amplitude");
    m.remove("acceleration");
    m.insert("velocity_amplitude".into(), Value::Float(v));
    if let Some(n) = o.grains {
        let g = section(&mut t, &["damper", "grains"]);
        g.remove("fill_fraction");
        g.insert(
            "count".into(),
            Value::Integer(n.min(i64::MAX as u64) as i64),
        );
    }
    if let Some(l) = o.box_length {
        section(&mut t, &["damper"]).insert("box_length".into(), Value::Float(l));
    }
    if let Some(h) = o.box_height {
        let h = h.map_or_else(|| Value::String("open".into()), Value::Float);
        section(&mut t, &["damper"]).insert("box_height".into(), h);
    }
    let int = |n: u64| Value::Integer(n.min(i64::MAX as u64) as i64);
    let r = section(&mut t, &["run"]);
    if let Some(n) = o.cycles_skip {
        r.insert("cycles_skip".into(), int(n));
    }
    if let Some(n) = o.cycles_avg {
        r.insert("cycles_avg".into(), int(n));
    }
    if let Some(n) = o.seed {
        r.insert("seed".into(), int(n));
    }
    if let Some(x) = o.steps_per_contact {
        r.insert("steps_per_contact".into(), Value::Float(x));
    }
    if let Some((c, rows)) = o.velocity_field {
        r.insert(
            "velocity_field".into(),
            Value::Array(vec![int(c), int(rows)]),
        );
    }
    toml::to_string(&t).unwrap_or_default()
}

impl Sweep {
    /// The sweep with `n ≥ 1` seeds per point (the sweep file's `seeds`, or `--seeds`): each
    /// point an ensemble of independent initial beds run in parallel, its line the ensemble's
    /// figures with the error parts (`seeds`, `b_stderr_within`, `b_stderr_seeds`, …). The
    /// count is part of each point's fingerprint, so a results file of another count is not
    /// resumed. Slow cooling carries one bed down each chain and takes `n = 1`.
    pub fn with_seeds(mut self, n: usize, file: &str, field: &str) -> Result<Sweep, SweepError> {
        let invalid = |reason: String| SweepError::Invalid {
            file: file.into(),
            field: field.into(),
            reason,
        };
        if n == 0 {
            return Err(invalid("0 seeds: give at least 1".into()));
        }
        if n > 1 && self.protocol == Protocol::Slow {
            return Err(invalid(format!(
                "{n} seeds: slow cooling carries one bed down each chain; run the sweep once per seed \
                 ([overrides] seed = …) and combine the lines, or use fast cooling"
            )));
        }
        self.seeds = n;
        for p in &mut self.points {
            let mut text = p.design.to_resolved_toml();
            if n > 1 {
                text.push_str(&format!("\n# seeds = {n}\n"));
            }
            p.design_hash = format!("{:016x}", fnv1a(text.as_bytes()));
        }
        Ok(self)
    }

    /// The slow-cooling chains: for each frequency, its points in descending amplitude.
    pub fn chains(&self) -> Vec<Vec<&Point>> {
        let mut chains: Vec<Vec<&Point>> = vec![Vec::new(); self.frequencies.len()];
        for p in &self.points {
            chains[p.chain].push(p);
        }
        chains
    }

    /// The points a shard runs: fast cooling, points with `index mod N = K − 1`; slow cooling,
    /// whole chains with `chain mod N = K − 1`.
    pub fn shard_points(&self, shard: Option<Shard>) -> Vec<&Point> {
        self.points
            .iter()
            .filter(|p| match shard {
                None => true,
                Some(s) => {
                    let unit = match self.protocol {
                        Protocol::Fast => p.index,
                        Protocol::Slow => p.chain,
                    };
                    unit % s.count == s.index - 1
                }
            })
            .collect()
    }

    /// The results file of a shard by default: `results.jsonl` → `results.shard-K-of-N.jsonl`.
    pub fn default_output(&self, shard: Option<Shard>) -> PathBuf {
        match shard {
            None => self.output.clone(),
            Some(s) => shard_path(&self.output, s),
        }
    }
}

/// `results.jsonl` → `results.shard-K-of-N.jsonl`.
pub fn shard_path(output: &Path, s: Shard) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or_else(|| "results".into(), |x| x.to_string_lossy().into_owned());
    let ext = output
        .extension()
        .map_or_else(|| "jsonl".into(), |x| x.to_string_lossy().into_owned());
    output.with_file_name(format!("{stem}.shard-{}-of-{}.{ext}", s.index, s.count))
}

/// `--shard K/N`: this is shard `K` (1 ≤ K ≤ N) of `N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// K, from 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let err = |reason: &str| SweepError::Shard {
            text: s.to_string(),
            reason: reason.to_string(),
        };
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| err("give K/N, e.g. 2/4 (shard K of N, K from 1 to N)"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| err("K must be a whole number from 1 to N"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| err("N must be a whole number ≥ 1"))?;
        if n == 0 {
            return Err(err("N must be at least 1"));
        }
        if k == 0 || k > n {
            return Err(err(
                "K counts from 1 to N (for a 0-based Slurm array use --array=1-N)",
            ));
        }
        Ok(Shard { index: k, count: n })
    }
}

// ---------------------------------------------------------------------------------------------
// Results lines
// ---------------------------------------------------------------------------------------------

/// Whether a point ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Measured.
    Ok,
    /// Refused or stopped (unstable); see `error`.
    Failed,
}

/// One line of a results file: a finished point. SI units. Measured values are `null` for a
/// failed point (and for errors that one cycle cannot give).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// The sweep's name (the sweep file's stem).
    pub sweep: String,
    /// Key: the protocol.
    pub protocol: Protocol,
    /// Key: frequency `f` [Hz].
    pub frequency: f64,
    /// Key: velocity amplitude `Aω` [m/s].
    pub velocity_amplitude: f64,
    /// Key: seed of the random initial state.
    pub seed: u64,
    /// Displacement amplitude `A` [m].
    pub amplitude: f64,
    /// `Γ = A ω² / g` (`null` without gravity).
    pub gamma: Option<f64>,
    /// "ok" or "failed".
    pub status: Status,
    /// Why it failed.
    pub error: Option<String>,
    /// What the point measured (`null`s for a failed point).
    #[serde(flatten)]
    pub figures: Figures,
    /// The cycle-averaged velocity field itself (box frame), if sampled; absent in lines written
    /// before it was recorded (and for points without `velocity_field`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_field: Option<FieldRecord>,
    /// Inner box length `L` [m] of the point's design; absent in older lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub box_length: Option<f64>,
    /// Mean grain radius `R` [m] of the point's design; absent in older lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Grains.
    pub grains: usize,
    /// Time step [s].
    pub dt: Option<f64>,
    /// Steps taken (planned, for a failed point that was planned).
    pub steps: Option<u64>,
    /// Cycles discarded.
    pub cycles_skip: usize,
    /// Cycles averaged.
    pub cycles_avg: usize,
    /// Slow cooling: `Aω` [m/s] of the point whose final state this point started from;
    /// `null` for the random initial state.
    pub started_from: Option<f64>,
    /// Wall-clock time of the point [s].
    pub wall_seconds: f64,
    /// Fingerprint of the point's resolved design.
    pub design_hash: String,
    /// Version of the tool that wrote the line.
    pub version: String,
    /// The tolerance on the relative error of `b`, if the point averaged towards one.
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// With a tolerance: whether it was met.
    #[serde(default)]
    pub tolerance_met: Option<bool>,
    /// Why the averaging stopped (`tolerance_met`, `max_cycles`, … or `cycles_avg`).
    #[serde(default)]
    pub stopped_because: Option<String>,
    /// With `seeds > 1`: the ensemble's error parts (`seeds`, `b_stderr_within`,
    /// `b_stderr_seeds`, …); the figures above are then the ensemble's. Absent for one seed.
    #[serde(flatten, default)]
    pub ensemble: SeedErrors,
}

/// A cycle-averaged velocity field as stored in a results line: mean grain velocity relative to
/// the box [m/s] on a `columns × rows` grid over `[0, length] × [0, height]`, row-major with row 0
/// at the floor (`vx[row * columns + column]`); `null` where grains (almost) never were.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldRecord {
    /// Columns of the grid.
    pub columns: usize,
    /// Rows of the grid.
    pub rows: usize,
    /// Box length covered [m].
    pub length: f64,
    /// Height covered [m].
    pub height: f64,
    /// x components [m/s].
    pub vx: Vec<Option<f64>>,
    /// y components [m/s].
    pub vy: Vec<Option<f64>>,
}

impl FieldRecord {
    /// Copies a sampled field.
    pub fn from_field(f: &VelocityField) -> Self {
        let mut vx = Vec::with_capacity(f.columns * f.rows);
        let mut vy = Vec::with_capacity(f.columns * f.rows);
        for r in 0..f.rows {
            for c in 0..f.columns {
                let v = f.velocity(c, r);
                vx.push(v.and_then(|v| fin(v.x)));
                vy.push(v.and_then(|v| fin(v.y)));
            }
        }
        FieldRecord {
            columns: f.columns,
            rows: f.rows,
            length: f.length,
            height: f.height,
            vx,
            vy,
        }
    }
}

impl PointRecord {
    fn matches(&self, protocol: Protocol, p: &Point) -> bool {
        self.protocol == protocol
            && self.seed == p.seed()
            && same(self.frequency, p.frequency)
            && same(self.velocity_amplitude, p.velocity_amplitude)
    }

    /// Whether two lines are the same point (same key).
    pub fn same_key(&self, other: &PointRecord) -> bool {
        self.protocol == other.protocol
            && self.seed == other.seed
            && same(self.frequency, other.frequency)
            && same(self.velocity_amplitude, other.velocity_amplitude)
    }

    /// Whether two lines hold the same numbers (everything but the wall time and the version).
    pub fn same_numbers(&self, other: &PointRecord) -> bool {
        let strip = |r: &PointRecord| PointRecord {
            wall_seconds: 0.0,
            version: String::new(),
            ..r.clone()
        };
        strip(self) == strip(other)
    }

    /// Deterministic order: protocol, frequency ascending, amplitude descending, seed.
    pub fn order(&self, other: &PointRecord) -> std::cmp::Ordering {
        self.protocol
            .cmp(&other.protocol)
            .then(self.frequency.total_cmp(&other.frequency))
            .then(other.velocity_amplitude.total_cmp(&self.velocity_amplitude))
            .then(self.seed.cmp(&other.seed))
            .then(self.sweep.cmp(&other.sweep))
    }

    /// A one-line summary for logs.
    pub fn summary(&self) -> String {
        match self.status {
            Status::Ok => format!(
                "f = {} Hz, Aω = {:.4} m/s: b = {:.4}{} 1/s, balance {:.1e}{} ({:.1} s)",
                self.frequency,
                self.velocity_amplitude,
                self.figures.b.unwrap_or(f64::NAN),
                self.figures
                    .b_stderr
                    .map_or_else(String::new, |e| format!(" ± {e:.2}")),
                self.figures.energy_balance_rel_error.unwrap_or(f64::NAN),
                if self.figures.steady == Some(false) {
                    ", not steady"
                } else {
                    ""
                },
                self.wall_seconds
            ),
            Status::Failed => format!(
                "f = {} Hz, Aω = {:.4} m/s: FAILED: {}",
                self.frequency,
                self.velocity_amplitude,
                self.error.as_deref().unwrap_or("?")
            ),
        }
    }
}

fn fin(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn record(
    sweep: &Sweep,
    p: &Point,
    result: Result<(run::RunPlan, run::Ensemble), (Option<run::RunPlan>, String)>,
    started_from: Option<f64>,
    wall_seconds: f64,
) -> PointRecord {
    let d = &p.design;
    let mut r = PointRecord {
        sweep: sweep.name.clone(),
        protocol: sweep.protocol,
        frequency: p.frequency,
        velocity_amplitude: p.velocity_amplitude,
        seed: p.seed(),
        amplitude: d.mechanism.amplitude,
        gamma: d.operating_point().gamma(),
        status: Status::Ok,
        error: None,
        figures: Figures::default(),
        velocity_field: None,
        box_length: Some(d.damper.box_length),
        radius: Some(d.damper.radius),
        grains: d.damper.grains,
        dt: None,
        steps: None,
        cycles_skip: d.run.cycles_skip,
        cycles_avg: d.run.cycles_avg,
        started_from,
        wall_seconds,
        design_hash: p.design_hash.clone(),
        version: TOOL_VERSION.to_string(),
        tolerance: d.run.tolerance,
        tolerance_met: None,
        stopped_because: None,
        ensemble: SeedErrors::default(),
    };
    match result {
        Ok((_, ens)) => {
            let out = &ens.runs[0];
            let m = &out.measurement;
            r.figures = if ens.runs.len() > 1 {
                r.ensemble = ens.seed_errors(d);
                ens.figures()
            } else {
                Figures::of(out)
            };
            r.velocity_field = out.field.as_ref().map(FieldRecord::from_field);
            r.grains = out.grains;
            r.dt = fin(out.timestep.dt);
            r.steps = Some(ens.steps());
            r.cycles_avg = m.cycles;
            r.tolerance_met = out.tolerance_met;
            r.stopped_because = Some(out.stopped_because.as_str().to_string());
        }
        Err((plan, error)) => {
            r.status = Status::Failed;
            r.error = Some(error);
            if let Some(plan) = plan {
                r.dt = fin(plan.timestep.dt);
                r.steps = Some(plan.total_steps());
            }
        }
    }
    r
}

/// The complete lines of a results file.
#[derive(Debug, Clone, Default)]
pub struct ResultsFile {
    /// The records, in file order.
    pub records: Vec<PointRecord>,
    /// The lines as written (same order), for a byte-exact merge.
    pub lines: Vec<String>,
    /// Bytes of a trailing partial line (a killed run's), if any.
    pub partial_bytes: usize,
}

/// Reads a results file (missing file: empty). A trailing line without its newline is a killed
/// run's partial line: it is reported in `partial_bytes` and not parsed. A complete line that is
/// not a record is an error.
pub fn read_results(path: &Path) -> Result<ResultsFile, SweepError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(ResultsFile::default()),
        Err(e) => return Err(io_err(path)(e)),
    };
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let text = std::str::from_utf8(&bytes[..complete]).map_err(|_| SweepError::Results {
        path: path.to_path_buf(),
        reason: "not UTF-8 text: not a results file".into(),
    })?;
    let mut out = ResultsFile {
        partial_bytes: bytes.len() - complete,
        ..Default::default()
    };
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let r: PointRecord = serde_json::from_str(line).map_err(|e| SweepError::Results {
            path: path.to_path_buf(),
            reason: format!(
                "line {} is not a sweep result ({e}); is this a results file of `damper sweep`?",
                i + 1
            ),
        })?;
        out.records.push(r);
        out.lines.push(line.to_string());
    }
    Ok(out)
}

/// Appends whole lines to a results file, one `write_all` per line behind a mutex.
struct Sink {
    path: PathBuf,
    file: Mutex<File>,
}

impl Sink {
    fn append(&self, r: &PointRecord) -> Result<(), SweepError> {
        let mut line = serde_json::to_string(r).map_err(|e| SweepError::Results {
            path: self.path.clone(),
            reason: format!("cannot encode a result: {e}"),
        })?;
        line.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(line.as_bytes()).map_err(io_err(&self.path))?;
        f.flush().map_err(io_err(&self.path))
    }
}

// ---------------------------------------------------------------------------------------------
// Slow-cooling state files
// ---------------------------------------------------------------------------------------------

/// The exact final state of a chain's last finished point (floats as their bit patterns).
#[derive(Debug, Serialize, Deserialize)]
struct ChainState {
    frequency: f64,
    /// The last point of the chain that has its results line.
    last_done: f64,
    /// Its design fingerprint.
    design_hash: String,
    /// `Aω` of the point whose final state `particles` is (differs from `last_done` when that
    /// point failed); `None`: no state yet (all points so far failed).
    state_of: Option<f64>,
    particles: Option<[Vec<u64>; 9]>,
    /// The grains' stable ids in column order (absent in older files: `0..N`).
    #[serde(default)]
    ids: Option<Vec<u32>>,
}

/// Folder of the slow-cooling states of a results file: `<output>.states/`.
pub fn states_dir(output: &Path) -> PathBuf {
    let mut s = output.as_os_str().to_owned();
    s.push(".states");
    PathBuf::from(s)
}

fn state_path(output: &Path, frequency: f64) -> PathBuf {
    states_dir(output).join(format!("f-{frequency:?}.json"))
}

fn encode(p: &Particles) -> [Vec<u64>; 9] {
    let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    [
        p.pos.iter().map(|v| v.x.to_bits()).collect(),
        p.pos.iter().map(|v| v.y.to_bits()).collect(),
        p.vel.iter().map(|v| v.x.to_bits()).collect(),
        p.vel.iter().map(|v| v.y.to_bits()).collect(),
        b(&p.omega),
        b(&p.radius),
        b(&p.mass),
        b(&p.inv_mass),
        b(&p.inv_inertia),
    ]
}

fn decode(c: &[Vec<u64>; 9]) -> Option<Particles> {
    let n = c[0].len();
    if c.iter().any(|v| v.len() != n) {
        return None;
    }
    let f = |v: &[u64]| v.iter().map(|&x| f64::from_bits(x)).collect::<Vec<f64>>();
    let pair = |x: &[u64], y: &[u64]| {
        x.iter()
            .zip(y)
            .map(|(&a, &b)| Vec2::new(f64::from_bits(a), f64::from_bits(b)))
            .collect()
    };
    Some(Particles {
        pos: pair(&c[0], &c[1]),
        vel: pair(&c[2], &c[3]),
        omega: f(&c[4]),
        radius: f(&c[5]),
        mass: f(&c[6]),
        inv_mass: f(&c[7]),
        inv_inertia: f(&c[8]),
        id: (0..n as u32).collect(),
    })
}

/// The decoded state with its stored ids, if they fit.
fn decode_state(state: &ChainState) -> Option<Particles> {
    let mut p = decode(state.particles.as_ref()?)?;
    if let Some(ids) = &state.ids {
        if ids.len() != p.len() {
            return None;
        }
        p.id = ids.clone();
    }
    Some(p)
}

fn write_state(path: &Path, state: &ChainState) -> Result<(), SweepError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let tmp = path.with_extension("json.tmp");
    let text = serde_json::to_string(state).map_err(|e| SweepError::Results {
        path: path.to_path_buf(),
        reason: format!("cannot encode the chain state: {e}"),
    })?;
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

fn read_state(path: &Path) -> Option<ChainState> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

// ---------------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------------

/// How to run a sweep.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The results file (default: [`Sweep::default_output`]).
    pub output: Option<PathBuf>,
    /// Run only this shard.
    pub shard: Option<Shard>,
    /// Threads (default: rayon's, i.e. `RAYON_NUM_THREADS` or all cores).
    pub jobs: Option<usize>,
}

/// What the sweep reports while it runs. Work is counted in particle-steps (grains × steps), so
/// that an ETA weighs expensive points (low frequency, high speed) correctly.
pub trait SweepProgress: Sync {
    /// The sweep starts: `points` points to run, `work` particle-steps in total.
    fn start(&self, points: usize, work: u64);
    /// `work` more particle-steps are done.
    fn advance(&self, work: u64);
    /// A point finished (its line is written).
    fn point_done(&self, record: &PointRecord);
    /// A message (resume, replay), for a log.
    fn note(&self, message: &str);
}

impl SweepProgress for () {
    fn start(&self, _: usize, _: u64) {}
    fn advance(&self, _: u64) {}
    fn point_done(&self, _: &PointRecord) {}
    fn note(&self, _: &str) {}
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// The results file.
    pub output: PathBuf,
    /// Points of this shard.
    pub points: usize,
    /// Points run now.
    pub ran: usize,
    /// Points already in the file (skipped).
    pub skipped: usize,
    /// Points run now that failed.
    pub failed: usize,
    /// Bytes of a partial last line that was dropped.
    pub dropped_partial_bytes: usize,
    /// Slow cooling: finished points re-run (not re-written) to rebuild a chain's state.
    pub replayed: usize,
    /// This shard's records in the file, in the deterministic order.
    pub records: Vec<PointRecord>,
}

/// Steps (planned) × grains of a point; 0 if it cannot be planned.
fn work_of(p: &Point) -> u64 {
    run::plan(&p.design).map_or(0, |plan| plan.total_steps() * p.design.damper.grains as u64)
}

/// Forwards a run's step progress as particle-steps.
struct Work<'a> {
    progress: &'a dyn SweepProgress,
    grains: u64,
    reported: u64,
}

impl Progress for Work<'_> {
    fn advance(&mut self, done: u64, _total: u64) {
        let w = done * self.grains;
        if w > self.reported {
            self.progress.advance(w - self.reported);
            self.reported = w;
        }
    }
}

/// Runs one point from `start` (or its random initial state).
fn run_point(
    sweep: &Sweep,
    p: &Point,
    start: Option<Scene>,
    started_from: Option<f64>,
    progress: &dyn SweepProgress,
) -> (PointRecord, Option<Scene>) {
    let t0 = Instant::now();
    let expected = work_of(p);
    let mut work = Work {
        progress,
        grains: p.design.damper.grains as u64,
        reported: 0,
    };
    let result = match run::plan(&p.design) {
        Err(e) => Err((None, e.to_string())),
        Ok(plan) if sweep.seeds > 1 => {
            // An ensemble (fast cooling): the seeds' progress is not forwarded one by one.
            match run::run_ensemble(&p.design, sweep.seeds, |_| Box::new(())) {
                Ok(ens) => Ok((plan, ens)),
                Err(e) => Err((Some(plan), e.to_string())),
            }
        }
        Ok(plan) => {
            // A slow-cooling point continues the previous point's bed: the drive ramps from
            // the previous amplitude (same frequency), so the box velocity does not jump.
            let plan_run = match (&start, started_from) {
                (Some(_), Some(v)) => plan.continuing(v / p.design.mechanism.omega()),
                _ => plan.clone(),
            };
            let t_run = Instant::now();
            match run::run(&plan_run, start, &mut work) {
                Ok(out) => Ok((
                    plan,
                    run::Ensemble {
                        seeds: vec![p.seed()],
                        runs: vec![out],
                        wall_seconds: t_run.elapsed().as_secs_f64(),
                    },
                )),
                Err(e) => Err((Some(plan), e.to_string())),
            }
        }
    };
    if expected > work.reported {
        progress.advance(expected - work.reported);
    }
    let scene = result
        .as_ref()
        .ok()
        .map(|(_, ens)| ens.runs[0].final_scene.clone());
    let rec = record(sweep, p, result, started_from, t0.elapsed().as_secs_f64());
    (rec, scene)
}

/// Runs a sweep (or one shard of it), resuming from the results file: points with a line are
/// skipped, a partial last line is truncated away and its point re-run. Each point's line is
/// appended as soon as it finishes. A failed point is recorded, not fatal.
pub fn run_sweep(
    sweep: &Sweep,
    opts: &RunOptions,
    progress: &dyn SweepProgress,
) -> Result<SweepOutcome, SweepError> {
    let output = opts
        .output
        .clone()
        .unwrap_or_else(|| sweep.default_output(opts.shard));
    let mine = sweep.shard_points(opts.shard);

    // Resume: read the file, drop a partial last line, match lines to points.
    let existing = read_results(&output)?;
    if existing.partial_bytes > 0 {
        let len = std::fs::metadata(&output).map_err(io_err(&output))?.len();
        let f = OpenOptions::new()
            .write(true)
            .open(&output)
            .map_err(io_err(&output))?;
        f.set_len(len - existing.partial_bytes as u64)
            .map_err(io_err(&output))?;
        progress.note(&format!(
            "dropped a partial last line ({} bytes, a killed run's) from {}; its point runs again",
            existing.partial_bytes,
            output.display()
        ));
    }
    let mut done: HashMap<usize, PointRecord> = HashMap::new();
    for r in &existing.records {
        let Some(p) = mine.iter().find(|p| r.matches(sweep.protocol, p)) else {
            continue;
        };
        if r.design_hash != p.design_hash {
            return Err(SweepError::Results {
                path: output.clone(),
                reason: format!(
                    "it holds the point f = {} Hz, Aω = {} m/s ({} cooling, seed {}) computed with other settings \
                     (design fingerprint {} ≠ {}: base design, overrides or grid changed); \
                     give another --output or delete the file to start over",
                    r.frequency, r.velocity_amplitude, r.protocol, r.seed, r.design_hash, p.design_hash
                ),
            });
        }
        done.insert(p.index, r.clone());
    }
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&output)
        .map_err(io_err(&output))?;
    let sink = Sink {
        path: output.clone(),
        file: Mutex::new(file),
    };

    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(j) = opts.jobs {
            b = b.num_threads(j.max(1));
        }
        b.build().map_err(|e| SweepError::Results {
            path: output.clone(),
            reason: format!("cannot start threads: {e}"),
        })?
    };

    let write_error: Mutex<Option<SweepError>> = Mutex::new(None);
    let keep_error = |e: SweepError| {
        let mut slot = write_error.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    };
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let failed = std::sync::atomic::AtomicUsize::new(0);
    let replayed = std::sync::atomic::AtomicUsize::new(0);
    let finish = |rec: &PointRecord| {
        if let Err(e) = sink.append(rec) {
            keep_error(e);
            return;
        }
        ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        if rec.status == Status::Failed {
            failed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        progress.point_done(rec);
    };

    match sweep.protocol {
        Protocol::Fast => {
            // The most expensive points first (they bound the wall time), one point per task.
            let mut todo: Vec<(&Point, u64)> = mine
                .iter()
                .copied()
                .filter(|p| !done.contains_key(&p.index))
                .map(|p| (p, work_of(p)))
                .collect();
            todo.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.index.cmp(&b.0.index)));
            progress.start(todo.len(), todo.iter().map(|t| t.1).sum());
            pool.install(|| {
                todo.par_iter().with_max_len(1).for_each(|&(p, _)| {
                    let (rec, _) = run_point(sweep, p, None, None, progress);
                    finish(&rec);
                })
            });
        }
        Protocol::Slow => {
            let chains: Vec<Vec<&Point>> = sweep
                .chains()
                .into_iter()
                .map(|c| {
                    c.into_iter()
                        .filter(|p| mine.iter().any(|m| m.index == p.index))
                        .collect::<Vec<_>>()
                })
                .filter(|c| !c.is_empty())
                .collect();
            // Where each chain starts: after its finished prefix if the state file matches it,
            // else from its beginning (finished points are replayed without a new line).
            let mut plans = Vec::new();
            for chain in &chains {
                let prefix = chain
                    .iter()
                    .take_while(|p| done.contains_key(&p.index))
                    .count();
                if prefix == chain.len() {
                    continue;
                }
                let path = state_path(&output, chain[0].frequency);
                let mut start = (0usize, None::<Scene>, None::<f64>);
                if prefix > 0 {
                    let last = chain[prefix - 1];
                    match read_state(&path) {
                        Some(s)
                            if same(s.last_done, last.velocity_amplitude)
                                && same(s.frequency, last.frequency)
                                && s.design_hash == last.design_hash =>
                        {
                            let scene = decode_state(&s).map(Scene::new);
                            if s.particles.is_some() && scene.is_none() {
                                progress.note(&format!("{}: unreadable state, the chain replays", path.display()));
                            } else {
                                start = (prefix, scene, s.state_of);
                            }
                        }
                        _ => progress.note(&format!(
                            "f = {} Hz: {} points done but no matching state in {}; the chain replays them \
                             (without writing their lines again) to rebuild its state",
                            last.frequency,
                            prefix,
                            path.display()
                        )),
                    }
                }
                plans.push((chain.clone(), start, path));
            }
            let todo_points: usize = plans
                .iter()
                .map(|(c, s, _)| {
                    c[s.0..]
                        .iter()
                        .filter(|p| !done.contains_key(&p.index))
                        .count()
                })
                .sum();
            let work: u64 = plans
                .iter()
                .map(|(c, s, _)| c[s.0..].iter().map(|p| work_of(p)).sum::<u64>())
                .sum();
            progress.start(todo_points, work);
            pool.install(|| {
                plans.into_par_iter().with_max_len(1).for_each(|(chain, (first, mut scene, mut from), path)| {
                    for p in &chain[first..] {
                        let (rec, next) = run_point(sweep, p, scene.clone(), from, progress);
                        match done.get(&p.index) {
                            Some(old) => {
                                replayed.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                                if !old.same_numbers(&rec) {
                                    progress.note(&format!(
                                        "replayed point f = {} Hz, Aω = {} m/s differs from its line (kept the line)",
                                        p.frequency, p.velocity_amplitude
                                    ));
                                }
                            }
                            None => finish(&rec),
                        }
                        if let Some(next) = next {
                            scene = Some(next);
                            from = Some(p.velocity_amplitude);
                        }
                        let state = ChainState {
                            frequency: p.frequency,
                            last_done: p.velocity_amplitude,
                            design_hash: p.design_hash.clone(),
                            state_of: from,
                            particles: scene.as_ref().map(|s| encode(&s.particles)),
                            ids: scene.as_ref().map(|s| s.particles.id.clone()),
                        };
                        if let Err(e) = write_state(&path, &state) {
                            keep_error(e);
                        }
                    }
                })
            });
        }
    }
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let mut records: Vec<PointRecord> = read_results(&output)?
        .records
        .into_iter()
        .filter(|r| mine.iter().any(|p| r.matches(sweep.protocol, p)))
        .collect();
    records.sort_by(|a, b| a.order(b));
    let ran = ran.into_inner();
    Ok(SweepOutcome {
        output,
        points: mine.len(),
        skipped: done.len(),
        ran,
        failed: failed.into_inner(),
        dropped_partial_bytes: existing.partial_bytes,
        replayed: replayed.into_inner(),
        records,
    })
}

// ---------------------------------------------------------------------------------------------
// Merging shards
// ---------------------------------------------------------------------------------------------

/// What a merge did.
#[derive(Debug, Clone)]
pub struct MergeOutcome {
    /// Lines written.
    pub points: usize,
    /// Identical duplicates dropped.
    pub duplicates: usize,
    /// Partial last lines ignored (per input file with one).
    pub partial_inputs: Vec<PathBuf>,
}

/// Merges results files into `out` (written whole, then renamed into place), ordered by
/// protocol, frequency (ascending), then amplitude (descending). A point in two files with the
/// same numbers is kept once; with different numbers the merge is refused. Lines are copied
/// byte for byte.
pub fn merge(out: &Path, inputs: &[PathBuf]) -> Result<MergeOutcome, SweepError> {
    if inputs.is_empty() {
        return Err(SweepError::Results {
            path: out.to_path_buf(),
            reason: "nothing to merge: give the shard files".into(),
        });
    }
    let mut all: Vec<(PointRecord, String, &Path)> = Vec::new();
    let mut partial_inputs = Vec::new();
    for path in inputs {
        if !path.exists() {
            return Err(SweepError::Results {
                path: path.clone(),
                reason: "no such results file".into(),
            });
        }
        let f = read_results(path)?;
        if f.partial_bytes > 0 {
            partial_inputs.push(path.clone());
        }
        for (r, l) in f.records.into_iter().zip(f.lines) {
            all.push((r, l, path.as_path()));
        }
    }
    all.sort_by(|a, b| a.0.order(&b.0));
    let mut kept: Vec<(PointRecord, String, &Path)> = Vec::new();
    let mut duplicates = 0;
    for item in all {
        if let Some(prev) = kept.last().filter(|k| k.0.same_key(&item.0)) {
            if prev.0.same_numbers(&item.0) {
                duplicates += 1;
                continue;
            }
            return Err(SweepError::Results {
                path: item.2.to_path_buf(),
                reason: format!(
                    "the point f = {} Hz, Aω = {} m/s ({} cooling, seed {}) is also in {} with different numbers; refusing to merge",
                    item.0.frequency,
                    item.0.velocity_amplitude,
                    item.0.protocol,
                    item.0.seed,
                    prev.2.display()
                ),
            });
        }
        kept.push(item);
    }
    let mut text = String::new();
    for (_, line, _) in &kept {
        let _ = writeln!(text, "{line}");
    }
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, out).map_err(io_err(out))?;
    Ok(MergeOutcome {
        points: kept.len(),
        duplicates,
        partial_inputs,
    })
}
