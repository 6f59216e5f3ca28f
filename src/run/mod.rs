//! Running one design point: plan it (time step, pre-flight refusals), run it (discard,
//! measure, average on towards a tolerance), with progress and observers plugged in from
//! outside (frame samplers for pictures, trajectory writers: [`frames`], [`trajectory`]); and the
//! benchmark of the engine.
pub mod bench;
pub mod coupled;
mod dimension;
mod ensemble;
mod error;
pub mod frames;
pub mod host;
mod plan;
mod point;
pub mod pour;
mod record;
mod steady;
pub mod trajectory;

pub use dimension::{in_space, plan, AnyScene, Plan, RunSpace};
pub use ensemble::{
    par_seeds, response, run_ensemble, seeds_of, with_seed, Ensemble, SeedErrors, SeedMean,
};
pub use error::{MemoryRefusal, OverlapRefusal, RunError, StepBudgetRefusal};
pub use plan::{
    initial_scene, plan_in, ResourceEstimate, RunPlan, BYTES_PER_GRAIN, FIELD_SAMPLES_PER_CYCLE,
    MAX_GRAINS, NOMINAL_PARTICLE_STEPS_PER_SECOND,
};
pub use point::{
    next_batch, run, run_observed, Progress, RunOutput, StopReason, BALANCE_WARNING,
    OVERLAP_WARNING,
};
pub use record::{Figures, RunShape, PAPER_SETTLING_TIME};
pub use steady::{
    judge, transient_cut, CentreOfMass, Steadiness, TransientCut, TransientTest,
    COM_SAMPLES_PER_CYCLE, STEADY_COM_TOLERANCE,
};
