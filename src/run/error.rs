//! Why a design point was refused before it started, or stopped while it ran. The core speaks of
//! physics (a finer time step, stiffer grains); this layer knows the design file and names its
//! keys (`run.steps_per_contact`, `run.max_overlap`, `run.max_steps`, …).

use crate::core::error::Remedy;
use crate::core::limits::MAX_OVERLAP_GEOMETRIC;
use crate::core::CoreError;
use crate::format::duration;

use super::plan::{
    ResourceEstimate, BYTES_BASE, BYTES_PER_GRAIN, MAX_GRAINS, NOMINAL_PARTICLE_STEPS_PER_SECOND,
};
use crate::format::sig;

/// Why a run was refused or stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// Refused before the start: the core cannot run a setting; `key` is the design key that
    /// sets it.
    #[error("{key}: {core}")]
    Setting {
        /// The design key (`run.dt`, `run.steps_per_contact`, `damper.box_length`, …).
        key: &'static str,
        /// The core's refusal.
        core: CoreError,
    },
    /// Refused before the start: the planned impacts would compress the grains past
    /// `run.max_overlap`.
    #[error("{0}")]
    Overlap(OverlapRefusal),
    /// Refused before the start: the run needs more steps than `run.max_steps`.
    #[error("{0}")]
    StepBudget(StepBudgetRefusal),
    /// Refused before anything is allocated: the run needs more memory than `run.max_memory`.
    #[error("{0}")]
    Memory(MemoryRefusal),
    /// Stopped while running by a guard of the core (or by an observer).
    #[error("{core}{}", design_keys(core))]
    Stopped {
        /// The core's error, with step, time, grain and cause.
        core: CoreError,
    },
    /// Refused at the start: the bed, poured into the box, stands higher than the lid
    /// ([`super::pour`]).
    #[error(
        "damper.grains: {grains} grains poured into the {length} m long box reach {reached:.4} m, \
         above its height {height} m: the fill is more than the box holds; lower \
         damper.grains.count or fill_fraction, or raise damper.box_height"
    )]
    BedTooHigh {
        /// Grains poured.
        grains: usize,
        /// Inner box length [m].
        length: f64,
        /// Inner box height [m].
        height: f64,
        /// Highest grain top when the pour ended [m].
        reached: f64,
    },
    /// Refused: this command runs designs of one dimension only (the coupled mode of `damper
    /// response` is 2D), and the design is of the other.
    #[error(
        "damper.dimension = {design}: this command runs {runs}D designs only; give a \
         {runs}D design (README \"3D boxes\")"
    )]
    Dimension {
        /// The design's dimension.
        design: u8,
        /// The dimension this command runs.
        runs: u8,
    },
    /// The measured cycles dissipated no energy: there is nothing to measure.
    #[error(
        "no energy was dissipated in the measured cycles: nothing to measure (is the box shaken?)"
    )]
    NothingDissipated,
}

impl RunError {
    /// Whether the run was refused before it started (a plan that cannot run), rather than
    /// stopped while running.
    pub fn is_refusal(&self) -> bool {
        matches!(
            self,
            RunError::Setting { .. }
                | RunError::Overlap(_)
                | RunError::StepBudget(_)
                | RunError::Memory(_)
                | RunError::BedTooHigh { .. }
                | RunError::Dimension { .. }
        )
    }

    /// A refusal of the core at planning, with the design key that sets what it names.
    pub(crate) fn setting(core: CoreError) -> RunError {
        let key = match &core {
            CoreError::TooFewStepsPerContact { .. } => "run.steps_per_contact",
            CoreError::TimeStepTooCoarse { .. } => "run.dt",
            CoreError::InvalidTimeStep { .. } => "run.dt",
            CoreError::BoxTooShort { .. } => "damper.box_length",
            CoreError::BedDoesNotFit { .. } => "damper.grains",
            _ => return RunError::Stopped { core },
        };
        RunError::Setting { key, core }
    }
}

impl From<CoreError> for RunError {
    /// A core error while running.
    fn from(core: CoreError) -> Self {
        RunError::Stopped { core }
    }
}

/// The design keys that apply the core's remedy of an instability (empty for other errors).
fn design_keys(e: &CoreError) -> &'static str {
    match e.remedy() {
        Some(Remedy::FinerTimeStep) => {
            " In the design file: raise run.steps_per_contact (or give a smaller run.dt)."
        }
        Some(Remedy::StifferOrGentler) => {
            " In the design file: the grains are damper.grains.material and damper.softening, \
             the drive [mechanism], the overlap limit run.max_overlap."
        }
        None => "",
    }
}

/// The pre-flight estimate of the compression of the planned impacts, above `run.max_overlap`.
#[derive(Debug, Clone, PartialEq)]
pub struct OverlapRefusal {
    /// The planned impact speed [m/s] (twice the largest of Aω, 3 × the initial rms speed and
    /// the fall speed).
    pub impact_speed: f64,
    /// Radius of the smallest grains [m].
    pub r_min: f64,
    /// The smaller of the grain and wall `Y*` [Pa].
    pub y_star: f64,
    /// The softening factor of the design.
    pub softening: f64,
    /// Estimated compression over the radius.
    pub estimate: f64,
    /// `run.max_overlap`.
    pub limit: f64,
}

impl std::fmt::Display for OverlapRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (impact, r_min, estimate, limit) =
            (self.impact_speed, self.r_min, self.estimate, self.limit);
        let k_ok = limit / estimate; // ξ ∝ (v²/Y*)^{2/5}
        write!(
            f,
            "the grains would leave the contact model: at the planned impact speed of {impact:.3} m/s (twice the largest of Aω, \
             3 × the initial rms speed and the fall speed) a head-on Hertz collision of the smallest grains (radius {r_min:.3e} m, \
             Y* = {:.3e} Pa{}) compresses them by about {estimate:.2} of their radius, above run.max_overlap = {limit}. \
             Lower Aω (and run.initial_speed) so that the impact speed is at most about {:.3} m/s, use stiffer grains{}, \
             or (outside the Hertz range, at your risk) raise run.max_overlap (at most {})",
            self.y_star,
            if self.softening != 1.0 {
                format!(", softened by {}", self.softening)
            } else {
                String::new()
            },
            impact * k_ok.powf(1.25),
            if self.softening > 1.0 {
                " or less softening"
            } else {
                ""
            },
            MAX_OVERLAP_GEOMETRIC
        )
    }
}

/// A run longer than `run.max_steps`.
#[derive(Debug, Clone, PartialEq)]
pub struct StepBudgetRefusal {
    /// The planned time step [s].
    pub dt: f64,
    /// Its steps per contact.
    pub steps_per_contact: f64,
    /// The contact time it resolves [s].
    pub contact_time: f64,
    /// The impact speed of that contact [m/s].
    pub impact_speed: f64,
    /// The smaller of the grain and wall `Y*` [Pa].
    pub y_star: f64,
    /// Cycles of the run (discarded and averaged).
    pub cycles: u64,
    /// Steps per driving cycle.
    pub steps_per_cycle: u64,
    /// Steps the run needs (counted in f64, so that no count overflows).
    pub planned: f64,
    /// Grains.
    pub grains: usize,
    /// `run.max_steps`.
    pub limit: u64,
    /// The softening factor of the design.
    pub softening: f64,
}

impl std::fmt::Display for StepBudgetRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (cycles, planned) = (self.cycles, self.planned);
        let particle_steps = planned * self.grains as f64;
        let k_more = (planned / self.limit as f64).powf(2.5);
        write!(
            f,
            "too long for the step budget: this run needs dt <= {:.3e} s ({:.0} steps per contact of {:.3e} s at {:.3} m/s, \
             Y* = {:.3e} Pa); at {:.0} steps per contact its {cycles} cycles of {} steps take about {planned:.3e} steps \
             ({particle_steps:.2e} particle-steps, {} at ~{:.0e} particle-steps/s), above run.max_steps = {:.3e}. \
             Soften the grains ([damper] softening = {}: dt grows as k^(2/5)), run fewer cycles, use fewer steps per \
             contact (at least 20), or raise run.max_steps",
            self.dt,
            self.steps_per_contact,
            self.contact_time,
            self.impact_speed,
            self.y_star,
            self.steps_per_contact,
            self.steps_per_cycle,
            duration(particle_steps / NOMINAL_PARTICLE_STEPS_PER_SECOND),
            NOMINAL_PARTICLE_STEPS_PER_SECOND,
            self.limit as f64,
            nice_up(self.softening * k_more),
        )
    }
}

/// A run whose memory estimate is above `run.max_memory`, or with more grains than the core can
/// number.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryRefusal {
    /// The estimate.
    pub estimate: ResourceEstimate,
    /// `run.max_memory` [bytes].
    pub limit: f64,
}

impl std::fmt::Display for MemoryRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let e = &self.estimate;
        let per_grain = BYTES_PER_GRAIN;
        let room = ((self.limit - BYTES_BASE) / per_grain).max(0.0);
        write!(
            f,
            "too large for the memory budget: {} grains (damper.grains.count, or --grains) need \
             about {} ({} bytes per grain, {:.0} cycles recorded), above run.max_memory = {}{}. Use \
             fewer grains (about {} fit), fewer cycles, or raise run.max_memory (--max-memory, \
             at most 1 TiB) if this machine has the memory",
            e.grains,
            bytes(e.bytes),
            per_grain,
            e.cycles,
            bytes(self.limit),
            if e.grains > MAX_GRAINS {
                format!(", and above the {MAX_GRAINS} grains the core can number")
            } else {
                String::new()
            },
            if room >= 1e4 {
                format!("{:.1e}", room.min(MAX_GRAINS as f64))
            } else {
                format!("{}", room.floor())
            },
        )
    }
}

/// A memory size in words: `512 MiB`, `4 GiB`, `477 GiB`, `4.3e5 TiB`.
fn bytes(b: f64) -> String {
    const GIB: f64 = 1024.0 * 1024.0 * 1024.0;
    if b < GIB {
        format!("{} MiB", sig(b / (1024.0 * 1024.0), 3))
    } else if b < 1024.0 * GIB {
        format!("{} GiB", sig(b / GIB, 3))
    } else {
        format!("{} TiB", sig(b / (1024.0 * GIB), 3))
    }
}

/// The next of 1, 2, 5, 10, 20, 50, … at or above `x` (`x` itself when not finite).
fn nice_up(x: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    let mut k = 1.0;
    loop {
        for m in [1.0, 2.0, 5.0] {
            if k * m >= x {
                return k * m;
            }
        }
        k *= 10.0;
    }
}
