//! Running one design point: plan it (time step, pre-flight refusals), run it (discard,
//! measure, average on towards a tolerance), with progress and observers plugged in from
//! outside; and the benchmark of the engine.
pub mod bench;
mod error;
mod plan;
mod point;
mod record;

pub use error::{OverlapRefusal, RunError, StepBudgetRefusal};
pub use plan::{
    initial_scene, plan, RunPlan, FIELD_SAMPLES_PER_CYCLE, NOMINAL_PARTICLE_STEPS_PER_SECOND,
};
pub use point::{
    next_batch, run, run_observed, Progress, RunOutput, StopReason, BALANCE_WARNING,
    OVERLAP_WARNING,
};
pub use record::Figures;
