//! The bed at the design's points, for the report's snapshots and animation: the first seed's
//! confirmatory run at the operating point and at the optimum, run once more with frame
//! samplers plugged in. Same design, same seed, so the same run: its `b` is checked against the
//! confirmatory record of that seed (a mismatch is said in the report, not hidden).

use crate::config::design::Design;
use crate::config::{parse_design, Overrides};
use crate::run::frames::{FrameRequest, Frames};
use crate::run::{self, Progress};

use super::error::JobError;
use super::outcome::{DesignOutcome, PointResult};

/// The frames of one point.
#[derive(Debug, Clone)]
pub struct PointFrames {
    /// "operating point" or "optimum".
    pub label: String,
    /// File stem of its pictures (`bed_operating_point`, `bed_optimum`).
    pub stem: String,
    /// The seed of the run.
    pub seed: u64,
    /// `b` of this run [1/s].
    pub b: f64,
    /// `b` of the confirmatory record of the same seed [1/s], if there is one.
    pub b_confirmatory: Option<f64>,
    /// The frames.
    pub frames: Frames,
}

impl PointFrames {
    /// Whether the picture run reproduced the confirmatory run of its seed (same `b`).
    pub fn reproduced(&self) -> bool {
        self.b_confirmatory == Some(self.b)
    }
}

/// The frames at the operating point and, when tuned, at the optimum. `progress` is called
/// with each point's label for a progress sink.
pub fn bed_frames(
    design: &Design,
    outcome: &DesignOutcome,
    request: &FrameRequest,
    progress: &mut dyn FnMut(&str) -> Box<dyn Progress + Send>,
) -> Result<Vec<PointFrames>, JobError> {
    let mut points = vec![(
        "operating point",
        "bed_operating_point",
        design.clone(),
        &outcome.operating,
    )];
    if let (Some(text), Some(p)) = (&outcome.optimum_toml, &outcome.optimum) {
        let d = parse_design(
            text,
            &format!("{}-optimum", design.name),
            &Overrides::default(),
        )
        .map_err(|e| JobError::BadInput(format!("the optimum's design file: {e}")))?;
        points.push(("optimum", "bed_optimum", d, p));
    }
    points
        .into_iter()
        .map(|(label, stem, d, result)| one(label, stem, &d, result, request, progress))
        .collect()
}

fn one(
    label: &str,
    stem: &str,
    design: &Design,
    result: &PointResult,
    request: &FrameRequest,
    progress: &mut dyn FnMut(&str) -> Box<dyn Progress + Send>,
) -> Result<PointFrames, JobError> {
    let seed = run::seeds_of(design, 1)[0];
    let err = |source| JobError::Run {
        label: format!("pictures at the {label}"),
        source,
    };
    let plan = run::plan(&run::with_seed(design, seed)).map_err(err)?;
    let mut p = progress(label);
    let (out, frames) = plan.run_with_frames(p.as_mut(), request).map_err(err)?;
    let b_confirmatory = result
        .runs
        .iter()
        .find(|r| r.seed == seed)
        .and_then(|r| r.figures.b);
    Ok(PointFrames {
        label: label.into(),
        stem: stem.into(),
        seed,
        b: out.measurement.b,
        b_confirmatory,
        frames,
    })
}
