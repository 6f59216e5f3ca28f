//! Results lines: one JSON line per finished point ([`PointRecord`]), read back and appended.

use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

use super::file::{Point, Sweep};
use super::{same, Protocol, SweepError, TOOL_VERSION};
use crate::config::FileError;
use crate::core::math::Vec2;
use crate::core::observe::{FieldPart, VelocityField};
use crate::run::{self, Figures, SeedErrors};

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
    /// The same over the first and the second half of the window ([x, y] components; their
    /// difference is the field's noise). Absent in files written before they were recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub halves: Option<[[Vec<Option<f64>>; 2]; 2]>,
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
        let part = |part: FieldPart| {
            let cells = || (0..f.rows).flat_map(|r| (0..f.columns).map(move |c| (c, r)));
            let v: Vec<Option<Vec2>> = cells().map(|(c, r)| f.velocity_of(part, c, r)).collect();
            [
                v.iter().map(|v| v.and_then(|v| fin(v.x))).collect(),
                v.iter().map(|v| v.and_then(|v| fin(v.y))).collect(),
            ]
        };
        let halves = f
            .is_split()
            .then(|| [part(FieldPart::FirstHalf), part(FieldPart::SecondHalf)]);
        FieldRecord {
            halves,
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
    pub(crate) fn matches(&self, protocol: Protocol, p: &Point) -> bool {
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

pub(crate) fn record(
    sweep: &Sweep,
    p: &Point,
    result: Result<(run::Plan, run::Ensemble), (Option<run::Plan>, String)>,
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
                r.dt = fin(plan.timestep().dt);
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
        Err(e) => return Err(FileError::read(path)(e).into()),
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
pub(crate) struct Sink {
    pub(crate) path: PathBuf,
    pub(crate) file: Mutex<File>,
}

impl Sink {
    pub(crate) fn append(&self, r: &PointRecord) -> Result<(), SweepError> {
        let mut line = serde_json::to_string(r).map_err(|e| SweepError::Results {
            path: self.path.clone(),
            reason: format!("cannot encode a result: {e}"),
        })?;
        line.push('\n');
        let mut f = self.file.lock().unwrap_or_else(|p| p.into_inner());
        f.write_all(line.as_bytes())
            .map_err(FileError::write(&self.path))?;
        Ok(f.flush().map_err(FileError::write(&self.path))?)
    }
}
