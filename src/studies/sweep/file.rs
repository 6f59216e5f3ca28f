//! The sweep file: its raw types, its validation into a [`Sweep`] (the grid, the overrides, the
//! base design at every point), and the shards of a sweep.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{same, Protocol, SweepError};
use crate::config::design::Design;
use crate::config::units::{Frequency, Length, Quantity, QuantityError, QuantityKind, Velocity};
use crate::config::{parse_design, DesignError, FileError, Overrides};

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
    skip_time: Option<crate::config::units::Time>,
    avg_time: Option<crate::config::units::Time>,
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
    /// `run.skip_time` [s].
    pub skip_time: Option<f64>,
    /// `run.avg_time` [s].
    pub avg_time: Option<f64>,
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

/// Reads and validates a sweep file: the grid, the overrides, and the base design at every point.
pub fn load_sweep(path: &Path) -> Result<Sweep, SweepError> {
    load_sweep_with(path, &Overrides::default())
}

/// [`load_sweep`] with the command line's overrides (fidelity, tolerance), applied to every
/// point's design like the design file's own values (the design fingerprints follow).
pub fn load_sweep_with(path: &Path, cli: &Overrides) -> Result<Sweep, SweepError> {
    let text = std::fs::read_to_string(path).map_err(FileError::read(path))?;
    parse_sweep(&text, path, cli)
}

/// Validates a sweep given as text; `path` is where it lives (relative paths in it are resolved
/// against its folder; its stem names the sweep). The base design is read from disk.
pub fn parse_sweep(text: &str, path: &Path, cli: &Overrides) -> Result<Sweep, SweepError> {
    let cx = Fields {
        file: path.display().to_string(),
    };
    let spec: SweepSpec = toml::from_str(text).map_err(|e| FileError::toml(&cx.file, e))?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let name = path
        .file_stem()
        .map_or_else(|| "sweep".to_string(), |s| s.to_string_lossy().into_owned());
    let frequencies = cx.frequencies(&spec)?;
    let amplitudes = cx.amplitudes(&spec)?;
    let overrides = cx.overrides(&spec.overrides)?;
    let output = match &spec.output {
        Some(p) if p.as_os_str().is_empty() => {
            return Err(cx.invalid(
                "output",
                "give a file path, or leave it out for <sweep name>.jsonl".into(),
            ))
        }
        Some(p) => dir.join(p),
        None => dir.join(format!("{name}.jsonl")),
    };

    let (base, points) = cx.points(
        &dir.join(&spec.base),
        &frequencies,
        &amplitudes,
        &overrides,
        cli,
    )?;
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
    .and_then(|sw| {
        sw.with_seeds(
            spec.seeds.unwrap_or(1) as usize,
            &path.display().to_string(),
            "seeds",
        )
    })
}

/// The sweep file's name for its errors.
struct Fields {
    file: String,
}

impl Fields {
    fn invalid(&self, field: &str, reason: String) -> SweepError {
        SweepError::Invalid {
            file: self.file.clone(),
            field: field.to_string(),
            reason,
        }
    }

    fn unit(&self, e: QuantityError) -> FileError {
        FileError::Unit {
            file: Some(self.file.clone()),
            error: Box::new(e),
        }
    }

    /// Each quantity of `list` in SI, the `i`-th named `name[i]` in errors; each must be > 0
    /// (`rule` says so in the error).
    fn positive_list<K: QuantityKind>(
        &self,
        name: &str,
        list: &[Quantity<K>],
        rule: &str,
    ) -> Result<Vec<f64>, SweepError> {
        let mut v = Vec::with_capacity(list.len());
        for (i, q) in list.iter().enumerate() {
            let field = format!("{name}[{i}]");
            let x = q.si(&field).map_err(|e| self.unit(e))?;
            if !(x > 0.0) {
                return Err(self.invalid(&field, format!("{} is not positive; {rule}", q.raw)));
            }
            v.push(x);
        }
        Ok(v)
    }

    /// The frequencies: positive, distinct, sorted ascending.
    fn frequencies(&self, spec: &SweepSpec) -> Result<Vec<f64>, SweepError> {
        if spec.frequencies.is_empty() {
            return Err(self.invalid(
                "frequencies",
                "give at least one frequency, e.g. [5, 10, \"20 Hz\"]".into(),
            ));
        }
        let mut frequencies = self.positive_list(
            "frequencies",
            &spec.frequencies,
            "a frequency must be > 0 Hz",
        )?;
        sort_distinct(&mut frequencies, false).map_err(|x| {
            self.invalid(
                "frequencies",
                format!("{x} Hz is listed twice; give each frequency once"),
            )
        })?;
        Ok(frequencies)
    }

    /// The velocity amplitudes, a list or a geometric range (exactly one): positive, distinct,
    /// sorted descending.
    fn amplitudes(&self, spec: &SweepSpec) -> Result<Vec<f64>, SweepError> {
        let mut amplitudes = match (&spec.velocity_amplitudes, &spec.velocity_amplitude) {
            (Some(_), Some(_)) | (None, None) => return Err(self.invalid(
                "velocity_amplitudes / velocity_amplitude",
                "give exactly one: a list `velocity_amplitudes = [\"10 cm/s\", ...]` or a range \
                 `velocity_amplitude = { from = \"3000 cm/s\", to = \"10 cm/s\", factor = 1.2 }`"
                    .into(),
            )),
            (Some(list), None) => {
                if list.is_empty() {
                    return Err(self.invalid(
                        "velocity_amplitudes",
                        "give at least one velocity amplitude".into(),
                    ));
                }
                self.positive_list("velocity_amplitudes", list, "Aω must be > 0")?
            }
            (None, Some(r)) => {
                let from = r
                    .from
                    .si("velocity_amplitude.from")
                    .map_err(|e| self.unit(e))?;
                let to = r.to.si("velocity_amplitude.to").map_err(|e| self.unit(e))?;
                for (field, q, x) in [
                    ("velocity_amplitude.from", &r.from, from),
                    ("velocity_amplitude.to", &r.to, to),
                ] {
                    if !(x > 0.0) {
                        return Err(self
                            .invalid(field, format!("{} is not positive; Aω must be > 0", q.raw)));
                    }
                }
                if !(r.factor.is_finite() && r.factor > 1.0) {
                    return Err(self.invalid(
                    "velocity_amplitude.factor",
                    format!("{} is not allowed; the factor between neighbouring amplitudes must be > 1 (the paper: 1.2)", r.factor),
                ));
                }
                geometric(from, to, r.factor).map_err(|n| {
                self.invalid("velocity_amplitude", format!("{n} amplitudes from {from} to {to} m/s by {}: more than 10000; give a larger factor", r.factor))
            })?
            }
        };
        let amplitude_field = if spec.velocity_amplitudes.is_some() {
            "velocity_amplitudes"
        } else {
            "velocity_amplitude"
        };
        sort_distinct(&mut amplitudes, true).map_err(|x| {
            self.invalid(
                amplitude_field,
                format!("{x} m/s is listed twice; give each amplitude once"),
            )
        })?;
        Ok(amplitudes)
    }

    /// The sweep's `[overrides]`, checked.
    fn overrides(&self, o: &OverridesSpec) -> Result<SweepOverrides, SweepError> {
        let box_length = match &o.box_length {
            Some(q) => {
                let x = q.si("overrides.box_length").map_err(|e| self.unit(e))?;
                if !(x > 0.0) {
                    return Err(self.invalid(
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
                let x = q.si("overrides.box_height").map_err(|e| self.unit(e))?;
                if !(x > 0.0) {
                    return Err(self.invalid(
                        "overrides.box_height",
                        format!("{} is not positive; give a length > 0 or \"open\"", q.raw),
                    ));
                }
                Some(Some(x))
            }
        };
        let time = |q: &Option<crate::config::units::Time>, field: &str| match q {
            None => Ok(None),
            Some(q) => {
                let x = q.si(field).map_err(|e| self.unit(e))?;
                if !(x > 0.0) {
                    return Err(self.invalid(
                        field,
                        format!("{} is not positive; give a time > 0 (e.g. \"5 s\")", q.raw),
                    ));
                }
                Ok(Some(x))
            }
        };
        let skip_time = time(&o.skip_time, "overrides.skip_time")?;
        let avg_time = time(&o.avg_time, "overrides.avg_time")?;
        if o.grains == Some(0) {
            return Err(self.invalid("overrides.grains", "0 grains: give at least 1".into()));
        }
        Ok(SweepOverrides {
            grains: o.grains,
            box_length,
            box_height,
            cycles_skip: o.cycles_skip,
            cycles_avg: o.cycles_avg,
            skip_time,
            avg_time,
            seed: o.seed,
            steps_per_contact: o.steps_per_contact,
            velocity_field: o.velocity_field.map(|[c, r]| (c, r)),
        })
    }

    /// The base design at every point, validated now, once.
    fn points(
        &self,
        base: &Path,
        frequencies: &[f64],
        amplitudes: &[f64],
        overrides: &SweepOverrides,
        cli: &Overrides,
    ) -> Result<(PathBuf, Vec<Point>), SweepError> {
        let file = &self.file;
        let base = base.to_path_buf();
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
            error: Box::new(DesignError::File(FileError::toml(
                &base.display().to_string(),
                e,
            ))),
        })?;
        let base_name = base.file_stem().map_or_else(
            || "design".to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
        let mut points = Vec::new();
        for (chain, &f) in frequencies.iter().enumerate() {
            for &v in amplitudes {
                let text = point_design_text(&base_value, overrides, f, v);
                let design =
                    parse_design(&text, &base_name, cli).map_err(|error| SweepError::Base {
                        file: file.clone(),
                        base: base.clone(),
                        context: format!(
                            " with the sweep's [overrides] at f = {f} Hz, Aω = {v} m/s"
                        ),
                        error: Box::new(error),
                    })?;
                let design_hash = design.hash();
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
        Ok((base, points))
    }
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
    if let Some(t) = o.skip_time {
        r.insert("skip_time".into(), Value::Float(t));
    }
    if let Some(t) = o.avg_time {
        r.insert("avg_time".into(), Value::Float(t));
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
            p.design_hash = crate::format::fingerprint(text.as_bytes());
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
        self.output_for(None, shard)
    }

    /// The results file of a run: `output` (`--output`) or the sweep's own, and with a shard
    /// `<stem>.shard-K-of-N.<ext>` beside it, so that shards never share a file.
    pub fn output_for(&self, output: Option<&Path>, shard: Option<Shard>) -> PathBuf {
        let base = output.unwrap_or(&self.output);
        match shard {
            None => base.to_path_buf(),
            Some(s) => shard_path(base, s),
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
